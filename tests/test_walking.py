"""Strides and walking speed (gaitsim.walking): the one definition every caller uses."""

from __future__ import annotations

import numpy as np
import pytest

from gaitsim.walking import (
    final_speed,
    fitted_speed,
    mean_speed,
    stride_lengths,
    stride_pairs,
    stride_speeds,
    stride_times,
    window_speed,
)


def test_strides_join_consecutive_strikes_in_time_order():
    pairs = stride_pairs(np.array([2.1, 0.5, 1.3]))
    np.testing.assert_array_equal(pairs, [[0.5, 1.3], [1.3, 2.1]])
    np.testing.assert_allclose(stride_times([0.5, 1.3, 2.1]), [0.8, 0.8])
    assert stride_pairs(np.array([0.5])).shape == (0, 2)
    assert stride_times([0.5]).size == 0


def test_speed_is_distance_over_time_and_zero_before_time_passes():
    assert mean_speed(3.0, 2.0) == 1.5
    assert mean_speed(0.4, 0.0) == 0.0


def test_window_speed_measures_from_the_first_sample_in_the_window():
    t = np.linspace(0.0, 10.0, 101)
    x = np.where(t < 5.0, 0.2 * t, 1.0 + 1.2 * (t - 5.0))  # slow start, then 1.2 m/s
    assert window_speed(t, x, start=5.0) == pytest.approx(1.2)
    assert window_speed(t, x) == pytest.approx(x[-1] / 10.0)
    assert window_speed(t, x, start=11.0) is None
    assert window_speed(t, x, start=10.0) is None  # one sample: no time elapsed


def test_final_speed_is_the_last_10_s_before_the_end_and_nan_without_time():
    t = np.linspace(0.0, 20.0, 201)
    x = np.where(t < 10.0, 0.5 * t, 5.0 + 1.4 * (t - 10.0))  # 10 s transient at 0.5, then 1.4 m/s
    assert final_speed(t, x, 20.0) == pytest.approx(1.4)
    assert final_speed(t, x, 20.0, window=20.0) == pytest.approx(x[-1] / 20.0)  # the whole walk
    short = t <= 4.0  # a walk shorter than the window is measured whole
    assert final_speed(t[short], x[short], 4.0) == pytest.approx(0.5)
    assert np.isnan(final_speed(t[:1], x[:1], 0.0))


def test_fitted_speed_ignores_gaps_and_the_lab_axis_direction():
    t = np.linspace(0.0, 4.0, 41)
    x = -1.3 * t + 0.01 * np.sin(7 * t)
    x[10:15] = np.nan
    assert fitted_speed(t, x) == pytest.approx(1.3, abs=0.01)
    assert fitted_speed(t, x, min_samples=40) is None


def test_stride_length_and_speed_follow_the_position_and_are_nan_outside_it():
    t = np.linspace(0.0, 3.0, 301)
    x = 1.1 * t
    x[:20] = np.nan  # no position before 0.2 s
    pairs = np.array([[0.1, 1.1], [1.1, 2.1], [2.1, 3.5]])
    lengths = stride_lengths(pairs, t, x)
    assert np.isnan(lengths[0]) and np.isnan(lengths[2])
    assert lengths[1] == pytest.approx(1.1)
    assert stride_speeds(pairs, t, -x)[1] == pytest.approx(-1.1)  # signed: backwards is negative
    assert np.isnan(stride_lengths(pairs, t, np.full(t.size, np.nan))).all()
