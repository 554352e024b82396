"""Spatiotemporal parameters of one side: speed, cadence, stride length and time, stance, double support."""

from __future__ import annotations

import numpy as np

from gaitsim.gaitdata import GaitTrial
from gaitsim.walking import stride_lengths


def _nanmean(values: np.ndarray) -> float:
    values = np.asarray(values, dtype=float)
    good = values[np.isfinite(values)]
    return float(good.mean()) if good.size else float("nan")


def spatiotemporal(trial: GaitTrial, pairs: np.ndarray, toe_off: np.ndarray, other) -> dict[str, float]:
    """Means over the cycles ``pairs`` (n, 2) (s) of one side; ``other`` holds the contralateral events.

    Units: speed m/s, cadence steps/min (two steps per stride), stride_length m, stride_time s,
    stance_pct and double_support_pct % of the gait cycle. NaN where the trial lacks what is needed
    (stride length needs the pelvis' forward position, ``trial.pelvis_x`` in m, or a known speed).
    """
    if not len(pairs):
        return {}
    durations = pairs[:, 1] - pairs[:, 0]
    pelvis_x = trial.pelvis_x
    if pelvis_x is not None and len(pelvis_x) == trial.time.size:
        lengths = np.abs(stride_lengths(pairs, trial.time, pelvis_x))
        if np.nanmax(np.append(lengths, 0.0)) < 0.05:  # pelvis does not travel: treadmill
            lengths = np.full(len(pairs), np.nan)
    else:
        lengths = np.full(len(pairs), np.nan)
    if not np.isfinite(lengths).any() and trial.speed:
        lengths = trial.speed * durations
    stance = (toe_off - pairs[:, 0]) / durations * 100.0
    double = [_double_support(a, b, off, other) for (a, b), off in zip(pairs, toe_off, strict=True)]
    stride_time = _nanmean(durations)
    stride_length = _nanmean(lengths)
    return {
        "speed": _nanmean(lengths / durations),
        "cadence": 120.0 / stride_time,
        "stride_length": stride_length,
        "stride_time": stride_time,
        "stance_pct": _nanmean(stance),
        "double_support_pct": _nanmean(np.asarray(double)),
    }


def _double_support(start: float, end: float, off: float, other) -> float:
    """Initial + terminal double support (% cycle): strike -> opposite foot off, opposite strike -> off."""
    if not np.isfinite(off):
        return np.nan
    opp_off = other.offs[(other.offs > start) & (other.offs < off)]
    opp_strike = other.strikes[(other.strikes > start) & (other.strikes < off)]
    if not opp_off.size or not opp_strike.size:
        return np.nan
    initial = opp_off[0] - start
    terminal = off - opp_strike[-1]
    return float((initial + terminal) / (end - start) * 100.0)
