"""The per-condition table of the sweep and weakness experiments, checked on the analytic synthetic walk.

Expected values come from the synthetic walk's formulas (tests/synthetic_walk.py), not from the code
under test: 1 s strides at 1.25 m/s, stance 60 %, hip 10 + 25 cos, knee 30 - 28 cos(. - 0.5),
ankle 2 + 10 sin, 1.2 BW half-sine vGRF, excitations 0.5 + 0.4 sin(2 pi p + j) for the j-th muscle.
"""

from __future__ import annotations

import csv
import io

import numpy as np
import pytest
import synthetic_walk as sw

from gaitsim.analysis import load_cycles
from gaitsim.analysis.conditions import COLUMNS, condition_figures, condition_row, rows_to_csv
from gaitsim.model.names import MUSCLE_NAMES

P = np.linspace(0.0, 1.0, 101)


@pytest.fixture(scope="module")
def cycles(tmp_path_factory):
    return load_cycles(sw.write(tmp_path_factory.mktemp("syn") / "walk.h5"))


def test_spatiotemporal_and_ranges_follow_the_formulas(cycles):
    f = condition_figures(cycles)
    assert f["stance_pct"] == pytest.approx(100 * sw.STANCE / sw.STRIDE, abs=1.0)
    assert f["cadence"] == pytest.approx(120.0 / sw.STRIDE, rel=1e-3)
    assert f["stride_length"] == pytest.approx(sw.SPEED * sw.STRIDE, rel=1e-2)
    assert f["hip_range"] == pytest.approx(50.0, abs=0.5)
    assert f["knee_range"] == pytest.approx(56.0, abs=0.5)
    assert f["ankle_range"] == pytest.approx(20.0, abs=0.5)
    assert f["hip_extension_peak"] == pytest.approx(10.0 - 25.0, abs=0.3)
    # least ankle angle between 50 and 70 % of the cycle: at 70 %, 2 + 10 sin(2 pi 0.7)
    assert f["ankle_preswing"] == pytest.approx(2.0 + 10.0 * np.sin(2 * np.pi * 0.7), abs=0.3)


def test_vgrf_and_excitation_columns(cycles):
    f = condition_figures(cycles)
    for key in ("vgrf_peak1", "vgrf_dip", "vgrf_peak2"):  # a half-sine has one 1.2 BW hump
        assert f[key] == pytest.approx(1.2, abs=0.01), key
    for abbr, name in (("SOL", "soleus"), ("GAS", "gastroc"), ("TA", "tib_ant")):
        # both sides pooled, cycle by cycle: 5 right and 4 left cycles in 6 s
        n = {s: len(sw.events(s)[0]) - 1 for s in ("r", "l")}
        curve = sum(
            n[s] * (0.5 + 0.4 * np.sin(2 * np.pi * P + MUSCLE_NAMES.index(f"{name}_{s}"))) for s in n
        ) / sum(n.values())
        end = int(round(f["stance_pct"]))
        assert f[f"{abbr}_stance"] == pytest.approx(curve[: end + 1].mean(), abs=0.02), abbr
        if abbr != "TA":
            assert f[f"{abbr}_peak_pct"] == pytest.approx(float(np.argmax(curve)), abs=1.5), abbr


def test_row_and_csv_carry_every_column_with_units():
    row = condition_row("synthetic", sw.results())
    assert list(row) == list(COLUMNS)
    assert row["speed"] == pytest.approx(sw.SPEED, rel=1e-3)  # last 10 s (all of this 6 s walk)
    assert row["target_speed"] == sw.SPEED and row["weakness"] == "none"
    assert np.isnan(row["survival_push"])  # not measured: empty, not invented
    table = list(csv.reader(io.StringIO(rows_to_csv([row]))))
    assert table[0][list(COLUMNS).index("speed")] == "speed [m/s]"
    assert table[1][0] == "synthetic" and table[1][-1] == ""
    assert float(table[1][list(COLUMNS).index("cadence")]) == pytest.approx(120.0, rel=1e-3)


def test_row_needs_a_replayed_walk():
    res = sw.results()
    res.trajectory = None
    with pytest.raises(ValueError, match="replayed"):
        condition_row("x", res)
