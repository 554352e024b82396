"""Contact events, one debounced rule for simulated and measured walks, on the trial clock."""

from __future__ import annotations

import numpy as np
import pytest

from gaitsim.contact import ContactDebouncer, contact_events


def test_bounces_and_taps_are_not_events():
    t = np.arange(0, 3, 0.01)
    f = np.zeros_like(t)
    f[(t >= 0.50) & (t < 1.10)] = 500.0  # a stance phase 0.50-1.10 s ...
    f[(t >= 0.62) & (t < 0.65)] = 0.0  # ... with a 30 ms bounce inside it
    f[(t >= 1.50) & (t < 1.55)] = 500.0  # a 50 ms tap
    f[(t >= 2.00) & (t < 2.80)] = 500.0  # the next stance
    strikes, offs = contact_events(t, f, 20.0)
    assert strikes == pytest.approx([0.495, 1.995], abs=0.006)  # interpolated threshold crossings
    assert offs == pytest.approx([1.095, 2.795], abs=0.006)


def test_loaded_at_start_is_not_a_strike():
    t = np.arange(0, 1, 0.01)
    f = np.where(t < 0.4, 600.0, 0.0)
    strikes, offs = contact_events(t, f, 20.0)
    assert strikes.size == 0
    assert offs == pytest.approx([0.395], abs=0.006)


def test_a_crossing_hidden_by_missing_samples_gives_no_event():
    t = np.arange(0, 3, 0.01)
    f = np.zeros_like(t)
    f[(t >= 0.50) & (t < 1.10)] = 500.0  # first contact, its end lost in a gap without a plate ...
    f[(t >= 1.00) & (t < 1.80)] = np.nan
    f[(t >= 2.00) & (t < 2.60)] = 500.0  # ... then a whole second contact
    strikes, offs = contact_events(t, f, 20.0)
    assert strikes == pytest.approx([0.495, 1.995], abs=0.006)  # two contacts, not one merged
    assert offs == pytest.approx([2.595], abs=0.006)  # the hidden foot off is not invented


def test_measured_grf_events_use_the_same_debounced_rule():
    from gaitsim.analysis.events import grf_events
    from gaitsim.gaitdata import GaitTrial

    t = np.arange(0, 3, 0.01)
    f = np.zeros_like(t)
    f[(t >= 0.50) & (t < 1.10)] = 500.0
    f[(t >= 0.62) & (t < 0.65)] = 0.0  # a bounce on the plate
    f[(t >= 2.00) & (t < 2.80)] = 500.0
    grf = {"right": np.column_stack([np.zeros_like(f), f])}
    trial = GaitTrial(source="plate", kind="c3d", time=t, grf=grf, grf_time=t)
    events = grf_events(trial, "r", 20.0)
    assert events.strikes == pytest.approx(contact_events(t, f, 20.0)[0])
    assert len(events.strikes) == 2


def _online(time, loaded, **rules):
    """ContactDebouncer fed sample by sample, then flushed: (strikes, offs)."""
    contact = ContactDebouncer(bool(loaded[0]), **rules)
    events = [e for t, on in zip(time[1:], loaded[1:], strict=True) for e in contact.update(t, bool(on))]
    events += contact.flush()
    return [t for kind, t in events if kind == "strike"], [t for kind, t in events if kind == "off"]


def test_the_online_debouncer_settles_what_contact_events_finds():
    """Random loaded/unloaded sequences: the same strikes and offs as the offline rule, with the crossings
    on the samples (contact_events interpolates a 0/1 step to half a sample earlier)."""
    rng = np.random.default_rng(7)
    dt = 0.01
    rules = {"min_swing": 0.055, "min_stance": 0.075}  # off the sample grid: no rounding at a boundary
    compared = 0
    for _ in range(300):
        # runs of random length, so that bounces, taps, stances and swings all occur
        lengths = rng.integers(1, 16, size=12)
        loaded = np.concatenate([np.full(n, i % 2 == 0) for i, n in enumerate(lengths)])
        if rng.random() < 0.5:
            loaded = ~loaded
        time = dt * np.arange(len(loaded))
        strikes, offs = contact_events(time, loaded.astype(float), 0.5, **rules)
        online_strikes, online_offs = _online(time, loaded, **rules)
        np.testing.assert_allclose(online_strikes, np.asarray(strikes) + dt / 2, atol=1e-12)
        np.testing.assert_allclose(online_offs, np.asarray(offs) + dt / 2, atol=1e-12)
        compared += len(strikes) + len(offs)
    assert compared > 1000


def test_the_online_debouncer_reports_late_with_the_time_it_happened():
    dt = 0.01
    time = dt * np.arange(60)
    loaded = np.zeros(60, bool)
    loaded[5:7] = True  # a 20 ms tap
    loaded[20:45] = True  # a stance with a 30 ms bounce
    loaded[30:33] = False
    contact = ContactDebouncer(False)
    settled = {}
    for t, on in zip(time[1:], loaded[1:], strict=True):
        for kind, when in contact.update(t, bool(on)):
            settled[kind] = (round(when, 6), round(t, 6))
    # the tap began at 0.05 s and is known once the foot has stayed unloaded MIN_SWING_S after it; the
    # strike happened at 0.20 s and is known once the contact has lasted MIN_STANCE_S; the foot off
    # happened at 0.45 s and is known once the foot has stayed unloaded MIN_SWING_S
    assert settled == {"tap": (0.05, 0.17), "strike": (0.20, 0.30), "off": (0.45, 0.55)}
