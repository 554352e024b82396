"""Gait cycles: time normalization, event fallbacks, GRF over stance, ensemble statistics, spatiotemporal."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gaitsim.analysis import GaitCycles, SideCycles, gait_cycles
from gaitsim.analysis.cycles import N_POINTS, PCT, normalize_cycle
from gaitsim.analysis.segment import strides
from gaitsim.contact import crossings
from gaitsim.gaitdata import GaitTrial

G = 9.80665


@settings(max_examples=60, deadline=None)
@given(
    slope=st.floats(-100, 100),
    offset=st.floats(-100, 100),
    start=st.floats(0.0, 4.0),
    length=st.floats(0.3, 2.0),
    rate=st.sampled_from([50.0, 60.0, 100.0, 120.0, 1000.0]),
)
def test_normalizing_a_linear_signal_is_exact(slope, offset, start, length, rate):
    t = np.arange(int(7.0 * rate)) / rate
    row = normalize_cycle(t, slope * t + offset, start, start + length)
    assert row.shape == (N_POINTS,)
    expected = slope * np.linspace(start, start + length, N_POINTS) + offset
    assert np.allclose(row, expected, atol=1e-9 * max(1.0, abs(slope) * 10 + abs(offset)))


@settings(max_examples=40, deadline=None)
@given(start=st.floats(0.0, 2.0), periods=st.integers(1, 3), rate=st.sampled_from([60.0, 100.0, 500.0]))
def test_one_period_of_a_sine_maps_onto_0_to_100_percent(start, periods, rate):
    t = np.arange(int(6.0 * rate)) / rate
    row = normalize_cycle(t, np.sin(2 * np.pi * (t - start)), start, start + 1.0)
    # interpolation error of a sine sampled at `rate` is below (2 pi / rate)^2 / 8
    assert np.allclose(row, np.sin(2 * np.pi * PCT / 100), atol=(2 * np.pi / rate) ** 2 / 8 + 1e-12)


def test_cycles_outside_the_samples_or_mostly_missing_are_nan():
    t = np.arange(100) / 100.0
    assert np.isnan(normalize_cycle(t, t, 0.5, 1.5)).all()  # runs past the last sample
    values = t.copy()
    values[20:60] = np.nan
    assert np.isnan(normalize_cycle(t, values, 0.1, 0.9)).all()  # half the window missing
    values = t.copy()
    values[40:43] = np.nan  # a short gap is bridged
    assert np.allclose(normalize_cycle(t, values, 0.1, 0.9), np.linspace(0.1, 0.9, N_POINTS))


@settings(max_examples=40, deadline=None)
@given(
    threshold=st.floats(5.0, 200.0),
    peak=st.floats(300.0, 1200.0),
    onset=st.floats(0.1, 0.5),
    stance=st.floats(0.4, 0.9),
)
def test_grf_crossings_are_the_analytic_threshold_times(threshold, peak, onset, stance):
    t = np.arange(2000) / 1000.0
    force = np.where((t > onset) & (t < onset + stance), peak * np.sin(np.pi * (t - onset) / stance), 0.0)
    ups, downs = crossings(t, force, threshold)
    delay = stance / np.pi * np.arcsin(threshold / peak)
    assert ups == pytest.approx([onset + delay], abs=2e-3)
    assert downs == pytest.approx([onset + stance - delay], abs=2e-3)


def test_nan_is_never_a_crossing():
    t = np.arange(6.0)
    assert crossings(t, np.array([0, np.nan, 50, 50, np.nan, 0.0]), 20.0)[0].size == 0


def test_strides_skip_gaps_in_the_events():
    pairs = strides(np.array([0.5, 1.5, 2.5, 5.5, 6.5]))
    assert pairs.tolist() == [[0.5, 1.5], [1.5, 2.5], [5.5, 6.5]]


def _trial(with_events: bool = True, with_grf: bool = True, mass: float | None = 70.0) -> GaitTrial:
    """A steady 1 s-stride walk: right strikes 0.2, 1.2, 2.2, 3.2; left 0.7, …; stance 0.62 s; 1.3 m/s."""
    t = np.arange(0, 4.0, 0.01)
    angles, events, grf = {}, {}, {}
    gt = np.arange(0, 4.0, 0.001)
    for side, first in (("r", 0.2), ("l", 0.7)):
        p = np.mod(t - first, 1.0)
        angles[f"hip_{side}"] = 10 + 25 * np.cos(2 * np.pi * p)
        angles[f"knee_{side}"] = 30 - 28 * np.cos(2 * np.pi * p - 0.5)
        strikes = np.arange(first, 4.0, 1.0)
        events[f"foot_strike_{side}"] = strikes
        events[f"foot_off_{side}"] = strikes + 0.62
        gp = np.mod(gt - first, 1.0)
        vertical = np.where(gp < 0.62, 1.1 * 70 * G * np.sin(np.pi * gp / 0.62), 0.0)
        grf["right" if side == "r" else "left"] = np.stack([0.1 * vertical, vertical], axis=1)
    return GaitTrial(
        source="synthetic.c3d",
        kind="c3d",
        time=t,
        angles=angles,
        events=events if with_events else {},
        grf_time=gt if with_grf else None,
        grf=grf if with_grf else {},
        body_mass=mass,
        speed=1.3,
    )


def test_cycles_from_stored_events():
    cycles = gait_cycles(_trial())
    assert isinstance(cycles, GaitCycles)
    right = cycles.side("r")
    assert np.allclose(right.strikes, [[0.2, 1.2], [1.2, 2.2], [2.2, 3.2]])
    assert right.angles["knee"].shape == (3, N_POINTS)
    assert np.allclose(right.toe_off_pct, 62.0)
    st_ = right.spatiotemporal
    assert st_["cadence"] == pytest.approx(120.0)
    assert st_["stride_length"] == pytest.approx(1.3)  # speed x stride time without a pelvis track
    # left foot off 0.12 s after the right strike; left strike 0.5 s after it; right off at 0.62 s
    assert st_["double_support_pct"] == pytest.approx((0.12 + 0.12) * 100)
    mean, sd, n = right.curve("angle", "hip")
    assert n == 3 and np.allclose(mean, 10 + 25 * np.cos(2 * np.pi * PCT / 100), atol=0.05)
    assert np.allclose(sd, 0.0, atol=1e-6)


def test_grf_over_stance_in_body_weights_and_events_from_grf():
    cycles = gait_cycles(_trial(with_events=False))
    assert cycles.meta["event_source"] == {"r": "grf", "l": "grf"}
    right = cycles.side("r")
    vertical, _, _ = right.curve("grf", "vertical")
    assert vertical.max() == pytest.approx(1.1, abs=0.005)
    assert np.argmax(vertical) == 50  # half-sine peaks at mid-stance
    threshold_delay = 0.62 / np.pi * np.arcsin(20.0 / (1.1 * 70 * G))
    assert right.strikes[0, 0] == pytest.approx(0.2 + threshold_delay, abs=1e-3)


def test_body_weight_is_estimated_from_grf_when_the_mass_is_unknown():
    cycles = gait_cycles(_trial(mass=None))
    # mean vertical force of both feet over a stride = 2 x 1.1 BW x 0.62 x 2/pi per stride of 1 s
    expected = 2 * 1.1 * 70 * G * 0.62 * 2 / np.pi
    assert cycles.meta["body_weight_n"] == pytest.approx(expected, rel=0.01)
    assert any("body mass unknown" in note for note in cycles.meta["notes"])


def test_kinematic_fallback_when_there_are_neither_events_nor_grf():
    cycles = gait_cycles(_trial(with_events=False, with_grf=False))
    assert cycles.meta["event_source"]["r"] == "angles"
    right = cycles.side("r")
    assert right.n_cycles >= 2
    assert np.allclose(np.diff(right.strikes, axis=1), 1.0, atol=0.02)
    assert right.grf == {}


def test_summary_sets_answer_curve_like_cycle_sets():
    mean = np.linspace(0, 10, N_POINTS)
    summary = SideCycles(angles={"knee": mean[None]}, summary_sd={"angle": {"knee": np.full(N_POINTS, 2.0)}})
    m, sd, n = summary.curve("angle", "knee")
    assert np.allclose(m, mean) and np.allclose(sd, 2.0) and n == 1
    rows = np.stack([mean - 1, mean + 1, np.full(N_POINTS, np.nan)])
    cycles = SideCycles(angles={"knee": rows}, strikes=np.zeros((3, 2)))
    m, sd, n = cycles.curve("angle", "knee")
    assert n == 2 and np.allclose(m, mean) and np.allclose(sd, np.sqrt(2.0))
    with pytest.raises(KeyError):
        cycles.curve("angle", "hip")
    with pytest.raises(ValueError):
        cycles.curve("moment", "knee")


@pytest.mark.parametrize("name", ["PiG_Motion-FlatFoot-Full.c3d", "FunctionalWalk.c3d", "PlugInC3D.c3d"])
def test_zeni_marker_events_against_the_events_stored_in_the_file(name):
    """Zeni 2008 is the fallback for files without events; measured here against the stored events."""
    from pathlib import Path

    from gaitsim.analysis.events import kinematic_events
    from gaitsim.io import read_trial

    trial = read_trial(Path(__file__).parent / "data" / "c3d" / name)
    for side in ("r", "l"):
        zeni = kinematic_events(trial, side)
        assert zeni.source == "markers (Zeni 2008)"
        for key, found, tolerance in (("foot_strike", zeni.strikes, 0.08), ("foot_off", zeni.offs, 0.04)):
            for t in trial.events[f"{key}_{side}"]:
                if t < 0.1 or t > trial.time[-1] - 0.1:
                    continue  # an extremum at the very edge of the recording cannot be found
                assert np.min(np.abs(found - t)) < tolerance, (side, key, t)


def test_a_flickering_contact_does_not_cut_stance_short():
    trial = _trial()
    gt = trial.grf_time
    right = trial.grf["right"].copy()
    dip = (gt > 0.45) & (gt < 0.452)  # 2 ms below threshold in mid-stance, as a chattering contact gives
    right[dip] = 0.0
    trial.grf = {**trial.grf, "right": right}
    vertical, _, n = gait_cycles(trial).side("r").curve("grf", "vertical")
    assert n == 3
    assert vertical[-1] < 0.1 and vertical[95] > 0.05  # still ends at foot off, not at the dip


@pytest.mark.parametrize("name", ["PiG_Motion-FlatFoot-Full.c3d", "FunctionalWalk.c3d"])
def test_events_found_without_the_stored_ones_match_them(name):
    """Stored events removed: plate contacts and plate-aligned Zeni events land within 30 ms of them."""
    from pathlib import Path

    from gaitsim.io import read_trial

    trial = read_trial(Path(__file__).parent / "data" / "c3d" / name)
    stored, trial.events = trial.events, {}
    cycles = gait_cycles(trial)
    for side in ("r", "l"):
        assert cycles.meta["event_source"][side].startswith(("grf", "markers (Zeni 2008), shifted"))
        found = np.asarray(cycles.meta["events"][side]["strikes"])
        for t in stored[f"foot_strike_{side}"]:
            if found.min() - 0.1 < t < found.max() + 0.1:
                assert np.min(np.abs(found - t)) < 0.03, (side, t)


def test_stride_rule_drops_a_spurious_short_stride_and_the_strides_of_a_fall():
    from gaitsim.analysis.plausibility import keep_strides

    strikes = np.array([0.0, 1.9, 3.8, 4.29, 6.2, 8.1, 10.0])  # one 0.49 s and one 1.91 s "stride"
    pairs = np.stack([strikes[:-1], strikes[1:]], axis=1)
    kept, left_out = keep_strides(pairs)
    assert left_out == 1 and not np.any(np.isclose(kept[:, 1] - kept[:, 0], 0.49))
    # fell at 10.5 s: strides ending after 10.5 - 1.9 s are the fall's
    kept, left_out = keep_strides(pairs, fall_at=10.5)
    assert kept[-1, 1] == pytest.approx(8.1) and left_out == 2


def test_implausible_means_and_a_fall_are_warnings():
    from gaitsim.analysis.cycles import SideCycles
    from gaitsim.analysis.plausibility import plausibility_warnings

    side = SideCycles(strikes=np.array([[0.0, 0.22], [0.22, 0.44]]))
    side.spatiotemporal = {"cadence": 545.0, "stance_pct": 99.0, "speed": 1.0}
    warnings = plausibility_warnings("walk", {"r": side}, fell=True, fall_reason="pelvis below 0.60 m")
    assert any("fall (pelvis below 0.60 m)" in w for w in warnings)
    assert any("cadence 545 steps/min is outside" in w for w in warnings)
    assert any("stance pct 99" in w for w in warnings)
    assert not any("speed" in w for w in warnings)
