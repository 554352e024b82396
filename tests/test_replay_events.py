"""Contact events, one debounced rule for simulated and measured walks, on the trial clock."""

from __future__ import annotations

import numpy as np
import pytest

from gaitsim.contact import contact_events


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
