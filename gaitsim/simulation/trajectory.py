"""Time series of one simulated walk, recorded at the control interval (the rollout's output).

Lives with the simulation that produces it; the results file (``gaitsim.results``) stores it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitsim.model.names import COORDINATES

_RAD2DEG = 180.0 / np.pi


@dataclass
class Trajectory:
    """Time series recorded at the control interval.

    Shapes: ``time`` (T,) s; ``qpos``/``qvel`` (T, 9) OpenSim coordinates (m, rad; OpenSim signs) in
    :data:`COORDINATES` order; ``grf`` (T, 2, 2) [side right/left, (fore-aft, vertical)] N;
    ``excitation``/``activation`` (T, 18) in [0, 1]; ``force`` (T, 18) muscle tension, N (>= 0).
    """

    time: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    grf: np.ndarray
    excitation: np.ndarray
    activation: np.ndarray
    force: np.ndarray

    def clinical_angles(self) -> dict[str, np.ndarray]:
        """Sagittal angles in degrees with clinical signs (flexion/dorsiflexion/anterior tilt +)."""
        q = self.qpos * _RAD2DEG
        i = {n: k for k, n in enumerate(COORDINATES)}
        out = {"pelvis_tilt": -q[:, i["pelvis_tilt"]]}
        for s in ("r", "l"):
            out[f"hip_{s}"] = q[:, i[f"hip_flexion_{s}"]]
            out[f"knee_{s}"] = -q[:, i[f"knee_angle_{s}"]]
            out[f"ankle_{s}"] = q[:, i[f"ankle_angle_{s}"]]
        return out
