"""CONTROL_PARAMS: names/order, normalized scaling and bounds against osim-rl's published values."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from gaitsim.control import CONTROL_PARAMS
from gaitsim.paths import reference_file

# osim-rl LocoCtrl.cp_keys[:37], typed from the project's shared/reference/README.md.
CP_KEYS = (
    "theta_tgt c0 cv alpha_delta knee_sw_tgt knee_tgt knee_off_st ankle_tgt "
    "HFL_3_PG HFL_3_DG HFL_6_PG HFL_6_DG HFL_10_PG GLU_3_PG GLU_3_DG GLU_6_PG GLU_6_DG GLU_10_PG "
    "HAM_3_GLU HAM_9_PG RF_1_FG RF_8_DG_knee VAS_1_FG VAS_2_PG VAS_10_PG "
    "BFSH_2_PG BFSH_7_DG_alpha BFSH_7_PG BFSH_8_DG BFSH_8_PG BFSH_9_G_HAM BFSH_9_HAM0 BFSH_10_PG "
    "GAS_2_FG SOL_1_FG TA_5_PG TA_5_G_SOL"
).split()


def _shipped() -> np.ndarray:
    return np.loadtxt(reference_file("controller", "osim-rl_params_2D.txt"))


def test_names_follow_osim_rl_order():
    assert CONTROL_PARAMS.names == tuple(CP_KEYS)


@pytest.mark.parametrize(
    ("name", "p", "expected"),
    [
        # osim-rl set_control_params_RL, in degrees or plain gains
        ("theta_tgt", 1.0, math.radians(10.0)),
        ("c0", 1.0, math.radians(75.0)),
        ("c0", 0.0, math.radians(55.0)),
        ("cv", 1.0, math.radians(2.0)),
        ("alpha_delta", 2.0, math.radians(10.0)),
        ("knee_sw_tgt", 1.0, math.radians(140.0)),
        ("knee_tgt", 1.0, math.radians(175.0)),
        ("knee_off_st", 0.5, math.radians(170.0)),
        ("ankle_tgt", 1.0, math.radians(80.0)),
        ("HFL_6_DG", 1.0, 0.1),
        ("GLU_10_PG", 2.0, 1.0),
        ("RF_1_FG", 1.0, 0.3),
        ("VAS_10_PG", 1.0, 0.3),
        ("BFSH_8_PG", 3.0, 3.0),
        ("BFSH_9_HAM0", 1.0, 0.3),
        ("GAS_2_FG", 1.0, 1.2),
        ("TA_5_G_SOL", 1.0, 0.5),
    ],
)
def test_physical_scaling(name, p, expected):
    vec = np.ones(len(CONTROL_PARAMS))
    vec[CONTROL_PARAMS.index(name)] = p
    assert CONTROL_PARAMS.to_physical(vec)[CONTROL_PARAMS.index(name)] == pytest.approx(expected, rel=1e-12)


def test_bounds_are_proper_and_contain_nominal():
    assert np.all(CONTROL_PARAMS.lower < CONTROL_PARAMS.upper)
    assert np.all(CONTROL_PARAMS.lower <= CONTROL_PARAMS.nominal)
    assert np.all(CONTROL_PARAMS.nominal <= CONTROL_PARAMS.upper)
    assert np.all(CONTROL_PARAMS.nominal == 1.0)


def test_shipped_osim_rl_vector_lies_within_bounds():
    p = _shipped()
    assert p.shape == (37,)
    rows = zip(CP_KEYS, p, CONTROL_PARAMS.lower, CONTROL_PARAMS.upper, strict=True)
    outside = [n for n, v, lo, hi in rows if not lo <= v <= hi]
    assert outside == []


def test_shipped_vector_breaks_osim_rl_par_space_exactly_where_bounds_were_widened():
    # osim-rl par_space: gains 0..3; the shipped vector leaves it in 5 places (FINDINGS.md).
    p = _shipped()
    gains = slice(8, 37)
    breaking = {CP_KEYS[8 + k] for k, v in enumerate(p[gains]) if not 0.0 <= v <= 3.0}
    assert breaking == {"GLU_6_PG", "HAM_9_PG", "BFSH_2_PG", "BFSH_8_DG", "BFSH_10_PG"}
    bounds = zip(CP_KEYS[8:], CONTROL_PARAMS.lower[gains], CONTROL_PARAMS.upper[gains], strict=True)
    widened = {n for n, lo, hi in bounds if (lo, hi) != (0.0, 3.0)}
    assert widened == breaking


def test_angle_bounds_are_physiological_in_degrees():
    def deg(name: str) -> tuple[float, float]:
        i = CONTROL_PARAMS.index(name)
        lo = np.ones(37)
        hi = np.ones(37)
        lo[i], hi[i] = CONTROL_PARAMS.lower[i], CONTROL_PARAMS.upper[i]
        return (
            math.degrees(CONTROL_PARAMS.to_physical(lo)[i]),
            math.degrees(CONTROL_PARAMS.to_physical(hi)[i]),
        )

    assert deg("knee_tgt") == pytest.approx((120.0, 180.0))  # never beyond full extension
    assert deg("knee_off_st") == pytest.approx((150.0, 180.0))
    assert deg("c0") == pytest.approx((35.0, 90.0))  # foot placed ahead of or below the hip
    assert deg("theta_tgt") == pytest.approx((-10.0, 30.0))


def test_parameter_table_in_docs_matches_the_code():
    doc = (Path(__file__).resolve().parents[1] / "docs" / "controller.md").read_text()
    rows = [
        line.split("|") for line in doc.splitlines() if line.startswith("| ") and "`" in line.split("|")[2]
    ]
    table = {r[2].strip().strip("`"): r[4].strip() for r in rows if r[1].strip().isdigit()}
    assert list(table) == list(CP_KEYS)
    for name, bounds in table.items():
        lo, hi = (float(v) for v in bounds.split("…"))
        i = CONTROL_PARAMS.index(name)
        assert (lo, hi) == pytest.approx((CONTROL_PARAMS.lower[i], CONTROL_PARAMS.upper[i]), abs=1e-3)
