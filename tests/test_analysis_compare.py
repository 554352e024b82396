"""Comparison statistics on analytic curves, and the Schwartz 2008 normative sets and class rule."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gaitsim.analysis import GaitCycles, SideCycles, compare_cycles, load_cycles
from gaitsim.analysis.compare import best_lag, cmc, pearson
from gaitsim.analysis.cycles import N_POINTS, PCT
from gaitsim.analysis.normative import dimensionless_speed, emg_on_off, speed_class
from gaitsim.errors import ConfigError

WAVE = 20 + 25 * np.sin(2 * np.pi * PCT / 100) + 5 * np.cos(4 * np.pi * PCT / 100)


def _set(label: str, curves: dict[str, np.ndarray], sd: float | None = None) -> GaitCycles:
    """One side 'r' holding each curve as a single row (plus a constant SD when given)."""
    side = SideCycles(
        angles={k: v[None] for k, v in curves.items()},
        strikes=np.zeros((1, 2)),
        summary_sd={"angle": {k: np.full(N_POINTS, sd) for k in curves}} if sd else {},
    )
    return GaitCycles(source=label, label=label, kind="test", speed=None, sides={"r": side})


def test_identical_curves():
    result = compare_cycles(_set("a", {"knee": WAVE}), _set("b", {"knee": WAVE}))
    m = result.sides["r"]["knee"]
    assert m.r == pytest.approx(1.0) and m.rmse == pytest.approx(0.0) and m.lag == 0.0
    assert m.cmc == pytest.approx(1.0)
    assert m.rmse_sd is None  # B has a single cycle: no SD


def test_offset_changes_rmse_not_r_and_rmse_sd_uses_the_reference_sd():
    result = compare_cycles(_set("a", {"hip": WAVE + 4.0}), _set("b", {"hip": WAVE}, sd=8.0))
    m = result.sides["r"]["hip"]
    assert m.r == pytest.approx(1.0)
    assert m.rmse == pytest.approx(4.0)
    assert m.offset == pytest.approx(4.0)  # all of it a constant shift
    assert m.rmse_sd == pytest.approx(0.5)
    # CMC by hand: within-frame variance = 2 * 2^2 * 101 / 101 = 8; total = squares about the grand mean
    y = np.stack([WAVE + 4.0, WAVE])
    total = ((y - y.mean()) ** 2).sum() / (2 * N_POINTS - 1)
    assert m.cmc == pytest.approx(math.sqrt(1 - 8.0 / total))


@settings(max_examples=40, deadline=None)
@given(shift=st.integers(-30, 30))
def test_circular_lag_recovers_a_known_shift(shift):
    later = np.append(np.roll(WAVE[:-1], shift), 0.0)
    later[-1] = later[0]
    lag, r = best_lag(later, WAVE)
    assert lag == shift
    assert r == pytest.approx(1.0)


def test_pearson_and_cmc_are_nan_when_undefined():
    flat = np.ones(N_POINTS)
    assert math.isnan(pearson(flat, WAVE))
    assert math.isnan(cmc(WAVE, -WAVE + 200.0))  # opposite curves: ratio above 1


def test_json_and_table_outputs():
    result = compare_cycles(
        _set("a", {"knee": WAVE, "ankle": WAVE / 3}), _set("b", {"knee": WAVE + 1, "hip": WAVE})
    )
    data = json.loads(json.dumps(result.to_dict()))
    assert set(data["sides"]["r"]) == {"knee"}
    assert {"r", "rmse", "offset", "lag", "r_at_lag", "rmse_sd", "cmc"} <= set(data["sides"]["r"]["knee"])
    assert data["sides"]["r"]["knee"]["rmse_sd"] is None
    assert any("ankle" in n for n in data["notes"]) and any("hip" in n for n in data["notes"])
    frame = result.to_frame()
    assert list(frame["curve"]) == ["knee"] and frame.loc[0, "rmse"] == pytest.approx(1.0)
    assert frame.loc[0, "offset"] == pytest.approx(-1.0)  # A is B less 1 deg


def test_rmse_splits_into_offset_and_shape():
    """RMSE^2 = offset^2 + variance of the difference; a shape error alone has no offset."""
    bump = 6.0 * np.sin(2 * np.pi * PCT / 100)  # mean 0 over the 0-100 % samples but for the endpoint
    result = compare_cycles(_set("a", {"knee": WAVE + 3.0 + bump}), _set("b", {"knee": WAVE}))
    m = result.sides["r"]["knee"]
    diff = 3.0 + bump
    assert m.offset == pytest.approx(float(np.mean(diff)))
    assert m.rmse**2 == pytest.approx(m.offset**2 + float(np.var(diff)))
    assert abs(m.offset - 3.0) < 0.1 and m.rmse > 5.0


def test_nothing_in_common_is_a_clear_error():
    with pytest.raises(ConfigError, match="share no curve"):
        compare_cycles(_set("a", {"knee": WAVE}), _set("b", {"hip": WAVE}))


@pytest.mark.parametrize(
    ("speed", "leg", "expected"),
    [
        (0.5, None, "VerySlow"),
        (0.85, None, "Slow"),
        (1.28, None, "Free"),
        (1.6, None, "Fast"),
        (2.1, None, "VeryFast"),
        (1.28, 0.6, "Fast"),
    ],
)
def test_class_rule_uses_dimensionless_speed(speed, leg, expected):
    assert speed_class(speed, leg) == expected


def test_dimensionless_speed_uses_the_stated_adult_leg_length():
    assert dimensionless_speed(1.0) == pytest.approx(1.0 / math.sqrt(9.80665 * 0.90))


def test_normative_curves_are_the_published_values():
    free = load_cycles("schwartz2008:Free")
    assert free.is_summary and free.kind == "normative"
    knee, sd, _ = free.side("r").curve("angle", "knee")
    # schwartz2008_long.csv, Knee Flex/Extension, Free: 70 % -> mean 58.1715, sd 5.62475; 0 % -> 5.5537
    assert knee[70] == pytest.approx(58.1715, abs=1e-4)
    assert sd[70] == pytest.approx(5.62475, abs=1e-4)
    assert knee[0] == pytest.approx(5.5537, abs=1e-4)
    assert knee[71] == pytest.approx(0.5 * (58.1715 + free.side("r").angles["knee"][0][72]), abs=1e-4)
    vertical, _, _ = free.side("l").curve("grf", "vertical")
    # published over the cycle: first peak 1.097 BW at 14 %; Free foot off 59 % -> 14/59 of stance
    assert vertical[round(14 / 59 * 100)] == pytest.approx(1.097, abs=0.02)
    assert free.side("r").spatiotemporal["stance_pct"] == 59.0


def test_normative_spatiotemporal_values_come_from_the_published_dimensionless_ones():
    # Original-Schwartz2008.xls, sheet ANOVA, Free: dimensionless cadence 0.564795, step length 0.759603
    free = load_cycles("schwartz2008:Free", leg_length=0.8).side("r").spatiotemporal
    assert free["cadence"] == pytest.approx(60 * 0.564795 * math.sqrt(9.80665 / 0.8), rel=1e-3)  # 118.6
    assert free["stride_length"] == pytest.approx(2 * 0.759603 * 0.8, rel=1e-3)  # 1.215 m
    assert free["stride_time"] == pytest.approx(120 / free["cadence"])
    # speed = stride length / stride time agrees with the class's own dimensionless speed (0.43)
    assert free["stride_length"] / free["stride_time"] == pytest.approx(free["speed"], rel=0.01)


def test_speed_matched_normative_set():
    assert load_cycles("schwartz2008:auto", speed=0.5).label == "Schwartz 2008 VerySlow"
    assert load_cycles("schwartz2008:auto").label == "Schwartz 2008 Free"
    assert load_cycles("schwartz2008:1.6").label == "Schwartz 2008 Fast"
    with pytest.raises(ConfigError, match="unknown Schwartz 2008 class"):
        load_cycles("schwartz2008:Brisk")


def test_emg_on_off_windows():
    windows = emg_on_off()
    assert windows["SOL"] == [(7.0, 51.0)]
    assert windows["TA"] == [(0.0, 13.0), (56.0, 100.0)]
    assert set(windows) == {"ILPSO", "GMAX", "HAM", "RF", "VAS", "BFSH", "GAS", "SOL", "TA"}


def test_real_trial_against_normative_and_itself():
    from pathlib import Path

    trial = Path(__file__).parent / "data" / "c3d" / "PiG_Motion-FlatFoot-Full.c3d"
    a = load_cycles(trial)
    itself = compare_cycles(a, a, side="both")
    assert all(
        m.r == pytest.approx(1.0) and m.rmse == pytest.approx(0.0)
        for s in itself.sides.values()
        for m in s.values()
    )
    normal = compare_cycles(a, load_cycles("schwartz2008:auto", speed=a.speed), side="both")
    assert set(normal.sides) == {"r", "l"}
    assert normal.sides["r"]["knee"].r > 0.85  # a typical adult knee pattern against typical children
