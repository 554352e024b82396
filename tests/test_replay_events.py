"""Contact events of simulated walks: debounced, on the trial clock."""

from __future__ import annotations

import numpy as np
import pytest

from gaitsim.simulation.replay import contact_events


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
