"""Time series of one simulated walk, recorded at the control interval (the rollout's output).

Lives with the simulation that produces it; the results file (``gaitsim.results``) stores it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitsim.model.names import COORDINATES
from gaitsim.pelvis_frame import clinical_hip_flexion, clinical_pelvis_tilt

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
        """Sagittal angles (deg) with clinical signs and the clinical pelvis frame.

        Keys ``pelvis_tilt`` (anterior +), ``hip_{r,l}`` (flexion +), ``knee_{r,l}`` (flexion +),
        ``ankle_{r,l}`` (dorsiflexion +). Pelvic tilt and hip flexion are measured from the ASIS–sacrum
        line, not the model's pelvis x axis: both are the OpenSim values plus
        :data:`gaitsim.pelvis_frame.CLINICAL_TILT_OFFSET_DEG` (3.18°). ``qpos`` itself stays in OpenSim
        convention.
        """
        q = self.qpos * _RAD2DEG
        i = {n: k for k, n in enumerate(COORDINATES)}
        out = {"pelvis_tilt": clinical_pelvis_tilt(-q[:, i["pelvis_tilt"]])}
        for s in ("r", "l"):
            out[f"hip_{s}"] = clinical_hip_flexion(q[:, i[f"hip_flexion_{s}"]])
            out[f"knee_{s}"] = -q[:, i[f"knee_angle_{s}"]]
            out[f"ankle_{s}"] = q[:, i[f"ankle_angle_{s}"]]
        return out
