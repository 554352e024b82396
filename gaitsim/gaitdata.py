"""The one in-memory shape of a walking trial, whatever file it came from.

Readers (``gaitsim.io``) produce a :class:`GaitTrial`; analysis (``gaitsim.analysis``) cuts it into
cycles; reports draw those. Conventions are fixed here, at the boundary, so nothing downstream
ever converts signs again:

* angles in degrees, clinical signs: pelvis anterior tilt +, hip flexion +, knee flexion +,
  ankle dorsiflexion +;
* GRF in newtons, per foot, columns (fore-aft along the direction of progression +, vertical up +);
* times in seconds on the trial's own clock (0 = first sample of the trial).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass(frozen=True)
class EmgChannels:
    """Raw EMG as stored: ``samples`` (N, E) in ``units`` per channel, sampled at ``rate_hz`` from t = 0 s
    of the trial clock; ``labels`` (E,) as in the file (side prefix included)."""

    rate_hz: float
    labels: tuple[str, ...]
    units: tuple[str, ...]
    samples: np.ndarray

    @property
    def time(self) -> np.ndarray:
        """(N,) sample times (s) on the trial clock."""
        return np.arange(self.samples.shape[0]) / self.rate_hz


#: Angle keys a trial may carry (any subset).
ANGLE_KEYS: tuple[str, ...] = (
    "pelvis_tilt",
    "hip_r",
    "knee_r",
    "ankle_r",
    "hip_l",
    "knee_l",
    "ankle_l",
)
#: Event keys; each maps to a sorted 1-D array of times (s).
EVENT_KEYS: tuple[str, ...] = ("foot_strike_r", "foot_off_r", "foot_strike_l", "foot_off_l")
SIDES: tuple[str, ...] = ("r", "l")


@dataclass
class GaitTrial:
    """A walking trial: sagittal kinematics, per-foot GRF, events and muscle excitations.

    Shapes: ``time`` (T,); each ``angles[k]`` (T,); ``grf_time`` (G,); each ``grf[side]`` (G, 2)
    with side in ``{"right", "left"}``; ``excitations`` (T, M) matching ``excitation_names``.
    """

    source: str
    kind: str  # "simulation" | "c3d" | "opensim" | "normative"
    time: np.ndarray
    angles: dict[str, np.ndarray] = field(default_factory=dict)
    events: dict[str, np.ndarray] = field(default_factory=dict)
    grf_time: np.ndarray | None = None
    grf: dict[str, np.ndarray] = field(default_factory=dict)
    excitation_names: tuple[str, ...] = ()
    excitations: np.ndarray | None = None
    body_mass: float | None = None  # kg
    height: float | None = None  # m
    speed: float | None = None  # m/s, mean forward speed when known
    #: (T,) m, forward position of the pelvis (along the progression): stride lengths and speeds
    pelvis_x: np.ndarray | None = None
    #: side ("r"/"l") -> (T,) m, forward position of the heel (markers or a posed model): Zeni events
    heel_x: dict[str, np.ndarray | None] = field(default_factory=dict)
    #: side -> (T,) m, forward position of the toe
    toe_x: dict[str, np.ndarray | None] = field(default_factory=dict)
    leg_length: float | None = None  # m, the subject's, when the file states it (normative speed class)
    emg: EmgChannels | None = None  # raw EMG channels (C3D analogs recognized as EMG)
    meta: dict[str, Any] = field(default_factory=dict)  # reader details (rates, labels, warnings, …)

    @property
    def rate(self) -> float:
        """Kinematic sampling rate (Hz), from the median sample interval."""
        if self.time.size < 2:
            return float("nan")
        return float(1.0 / np.median(np.diff(self.time)))

    @property
    def body_weight(self) -> float | None:
        """Body weight (N) when the mass is known."""
        return None if self.body_mass is None else float(self.body_mass * 9.80665)
