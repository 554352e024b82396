"""Is it walking? Objective checks of a simulated walk, because the best reward is not evidence of it.

Standing, tapping, hopping on one leg and falling forward all score under the paper's reward
(FINDINGS). A walk passes when it lasts the horizon, takes enough footsteps with both legs in a
steady rhythm, and keeps the pelvis upright — the acceptance rules of the shipped solutions.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from gaitsim.results import Results
from gaitsim.walking import stride_pairs, stride_speeds, window_speed


@dataclass(frozen=True)
class WalkCriteria:
    """Thresholds of a walk that counts (the shipped-solution acceptance)."""

    min_footsteps: int = 20
    max_stride_speed_cv: float = 0.05  #: coefficient of variation of per-stride speed (fraction)
    max_pelvis_tilt: float = 15.0  #: deg, either direction
    max_stride_time_asymmetry: float = 0.10  #: |T_right - T_left| / mean (fraction)
    window: float = 10.0  #: s at the end of the walk over which steadiness is judged
    min_speed: float = 0.3  #: m/s; below this it is standing or shuffling


@dataclass(frozen=True)
class WalkAssessment:
    """Measured figures of one walk and the verdict."""

    duration: float  #: s
    fell: bool
    distance: float  #: m
    speed: float  #: m/s, mean over the steadiness window
    footsteps: int  #: foot strikes, both feet
    strides_right: int
    strides_left: int
    stride_time_right: float  #: s, mean over the window
    stride_time_left: float  #: s
    stride_time_asymmetry: float  #: fraction
    stride_speed_cv: float  #: fraction
    pelvis_tilt_min: float  #: deg (anterior +)
    pelvis_tilt_max: float  #: deg
    verdict: str  #: "walking" or the first failed criterion
    passed: bool

    def as_dict(self) -> dict:
        return asdict(self)


def _strides(strikes: np.ndarray, time: np.ndarray, tx: np.ndarray, t_from: float) -> tuple[np.ndarray, ...]:
    """Stride durations (s) and speeds (m/s) between consecutive strikes of one foot after ``t_from``."""
    s = np.asarray(strikes, dtype=float)
    pairs = stride_pairs(s[s >= t_from])
    return pairs[:, 1] - pairs[:, 0], stride_speeds(pairs, time, tx)


def assess_walk(res: Results, criteria: WalkCriteria | None = None) -> WalkAssessment:
    """Measure a recorded walk against ``criteria``."""
    c = criteria or WalkCriteria()
    tr = res.trajectory
    if tr is None or tr.time.size < 2:
        raise ValueError("the results hold no time series; replay the solution first")
    time, tx = tr.time, tr.qpos[:, 0]
    t_end = float(time[-1])
    t_from = max(0.0, t_end - c.window)
    dt_r, v_r = _strides(res.events.get("foot_strike_r", []), time, tx, t_from)
    dt_l, v_l = _strides(res.events.get("foot_strike_l", []), time, tx, t_from)
    speeds = np.concatenate([v_r, v_l])
    cv = float(np.std(speeds) / np.mean(speeds)) if speeds.size >= 2 and np.mean(speeds) > 0 else np.inf
    t_r = float(np.mean(dt_r)) if dt_r.size else np.nan
    t_l = float(np.mean(dt_l)) if dt_l.size else np.nan
    asym = abs(t_r - t_l) / (0.5 * (t_r + t_l)) if dt_r.size and dt_l.size else np.inf
    speed = window_speed(time, tx, start=t_from) or 0.0
    tilt = tr.clinical_angles()["pelvis_tilt"]  # deg, anterior +
    footsteps = len(res.events.get("foot_strike_r", [])) + len(res.events.get("foot_strike_l", []))
    checks = [
        (not res.fell, f"fell at {res.duration:.2f} s ({res.fall_reason})"),
        (speed >= c.min_speed, f"not moving forward ({speed:.2f} m/s)"),
        (footsteps >= c.min_footsteps, f"only {footsteps} footsteps"),
        (dt_r.size >= 2 and dt_l.size >= 2, "one leg does not step"),
        (asym <= c.max_stride_time_asymmetry, f"stride times differ by {100 * asym:.0f} % between legs"),
        (cv < c.max_stride_speed_cv, f"unsteady: stride-speed CV {100 * cv:.1f} %"),
        (np.abs(tilt).max() <= c.max_pelvis_tilt, f"pelvis tilt reaches {np.abs(tilt).max():.0f} deg"),
    ]
    failed = [msg for ok, msg in checks if not ok]
    return WalkAssessment(
        duration=float(res.duration),
        fell=bool(res.fell),
        distance=float(tx[-1] - tx[0]),
        speed=speed,
        footsteps=footsteps,
        strides_right=int(dt_r.size),
        strides_left=int(dt_l.size),
        stride_time_right=t_r,
        stride_time_left=t_l,
        stride_time_asymmetry=float(asym),
        stride_speed_cv=cv,
        pelvis_tilt_min=float(tilt.min()),
        pelvis_tilt_max=float(tilt.max()),
        verdict=failed[0] if failed else "walking",
        passed=not failed,
    )
