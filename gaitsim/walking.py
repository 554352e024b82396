"""Strides and walking speed: one definition each, for simulated and measured walks.

A stride runs from one foot strike to the next strike of the same foot. Walking speed is forward
displacement over elapsed time; it is measured over a whole walk, over a window at its end (the start
of a simulated walk is a transient), over each stride, or, for lab trials whose pelvis position is
noisy or has gaps, as the least-squares slope of the pelvis' forward position. Which strides an
analysis keeps is its own rule (:func:`gaitsim.analysis.plausibility.keep_strides`).
"""

from __future__ import annotations

import numpy as np


def mean_speed(distance: float, duration: float) -> float:
    """Mean speed (m/s) of ``distance`` (m) covered in ``duration`` (s); 0 when no time has passed."""
    return distance / duration if duration > 0 else 0.0


def window_speed(time: np.ndarray, x: np.ndarray, *, start: float | None = None) -> float | None:
    """Mean forward speed (m/s) from the first sample at or after ``start`` (s) to the last sample.

    ``time`` (T,) s, increasing; ``x`` (T,) forward position (m). ``start=None`` measures the whole
    series. None when the window holds no elapsed time.
    """
    time = np.asarray(time, dtype=float)
    x = np.asarray(x, dtype=float)
    inside = np.flatnonzero(time >= start) if start is not None else np.arange(time.size)
    if not inside.size:
        return None
    first = int(inside[0])
    elapsed = time[-1] - time[first]
    return float((x[-1] - x[first]) / elapsed) if elapsed > 0 else None


#: m/s: how far a target-speed walk's final speed may lie from its target (the human-like-walk issue's
#: acceptance); the sweep's stage tolerance and the candidates' speed rule
TARGET_SPEED_BAND = 0.05


def on_target(speed: float, target: float, band: float = TARGET_SPEED_BAND) -> bool:
    """Whether a final speed (m/s) lies within ``band`` of its ``target``; a NaN speed (no window, a fall
    judged as one) never does."""
    return abs(speed - target) <= band


def final_speed(time: np.ndarray, x: np.ndarray, end: float, window: float = 10.0) -> float:
    """The speed a simulated walk settles at (m/s): mean forward speed over the last ``window`` s before
    ``end`` (its simulated duration, s), the start being a transient; what a target speed is judged by.
    NaN when the window holds no elapsed time."""
    speed = window_speed(time, x, start=max(0.0, end - window))
    return float("nan") if speed is None else speed


def fitted_speed(time: np.ndarray, x: np.ndarray, *, min_samples: int = 2) -> float | None:
    """Forward speed (m/s) of a lab trial: |least-squares slope| of ``x`` (T,) m over ``time`` (T,) s.

    Non-finite samples are left out; None with fewer than ``min_samples`` finite ones. The magnitude,
    because labs point their forward axis either way.
    """
    time = np.asarray(time, dtype=float)
    x = np.asarray(x, dtype=float)
    good = np.isfinite(x)
    if good.sum() < max(min_samples, 2):
        return None
    return float(abs(np.polyfit(time[good], x[good], 1)[0]))


def stride_pairs(strikes: np.ndarray) -> np.ndarray:
    """(n, 2) start and end times (s) of every stride: consecutive strikes of one foot, in time order."""
    strikes = np.sort(np.asarray(strikes, dtype=float))
    if strikes.size < 2:
        return np.empty((0, 2))
    return np.stack([strikes[:-1], strikes[1:]], axis=1)


def stride_times(strikes: np.ndarray) -> np.ndarray:
    """(n,) durations (s) of the strides between consecutive strikes of one foot."""
    pairs = stride_pairs(strikes)
    return pairs[:, 1] - pairs[:, 0]


def stride_lengths(pairs: np.ndarray, time: np.ndarray, x: np.ndarray) -> np.ndarray:
    """(n,) signed forward displacement (m) of ``x`` (T,) over each stride of ``pairs`` (n, 2) s.

    ``x`` is interpolated at the stride ends over its finite samples; NaN for a stride that ends
    outside them, or when fewer than two are finite.
    """
    pairs = np.asarray(pairs, dtype=float).reshape(-1, 2)
    time = np.asarray(time, dtype=float)
    x = np.asarray(x, dtype=float)
    good = np.isfinite(x)
    if good.sum() < 2:
        return np.full(len(pairs), np.nan)
    at = np.interp(pairs, time[good], x[good], left=np.nan, right=np.nan)
    return at[:, 1] - at[:, 0]


def stride_speeds(pairs: np.ndarray, time: np.ndarray, x: np.ndarray) -> np.ndarray:
    """(n,) mean forward speed (m/s, signed) over each stride of ``pairs`` (n, 2) s."""
    pairs = np.asarray(pairs, dtype=float).reshape(-1, 2)
    return stride_lengths(pairs, time, x) / (pairs[:, 1] - pairs[:, 0])
