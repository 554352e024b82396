"""MuJoCo state -> :class:`Observation`: the one place where OpenSim signs become Song & Geyer angles.

Mapping (OpenSim coordinate values as stored in qpos, rad):
``theta = -pelvis_tilt`` (forward lean +), ``phi_hip = pi - hip_flexion``, ``phi_knee = pi + knee_angle``
(OpenSim knee is negative in flexion), ``phi_ankle = pi/2 - ankle_angle`` (plantarflexion +);
rates alike. ``forward_velocity`` is the pelvis_tx rate; ``load`` the vertical foot force over body
weight. Muscle fibre length ``(actuator_length - lslack) / lopt`` (rigid tendon), velocity
``actuator_velocity / lopt``, fibre force ``-actuator_force / (fmax * cos(pennation))``: MuJoCo's muscle
force is negative and acts along the tendon, i.e. it is the fibre force times cos(pennation) (osim-rl
feeds back fibre force / Fmax). ``fmax`` is the built value, after any weakness. With the
compliant-tendon muscles (:class:`gaitsim.model.compliant.CompliantMuscles`) the fibre length, velocity
and force are that model's own state instead.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from gaitsim.control.observation import LEG_MUSCLES, Observation

if TYPE_CHECKING:
    from gaitsim.model import GaitModel
    from gaitsim.model.compliant import CompliantMuscles

_SIDES = ("r", "l")
_PI = math.pi
_HALF_PI = 0.5 * math.pi


class SensorAdapter:
    """Reads one :class:`Observation` from ``mujoco.MjData`` of a :class:`gaitsim.model.GaitModel`.

    Indices and normalization constants are computed once here; :meth:`read` is the 100 Hz hot path.
    """

    def __init__(self, gait_model: GaitModel, muscles: CompliantMuscles | None = None) -> None:
        expected = tuple(f"{m}_{side}" for side in _SIDES for m in LEG_MUSCLES)
        names = tuple(m.name for m in gait_model.muscles)
        if names != expected:
            raise ValueError(f"model muscles must be {expected} in actuator order, got {names}")
        qpos, qvel = gait_model.qpos_adr, gait_model.qvel_adr
        joints = ("pelvis_tilt",) + tuple(
            f"{j}_{side}" for side in _SIDES for j in ("hip_flexion", "knee_angle", "ankle_angle")
        )
        self._qpos_idx = np.array([qpos[j] for j in joints], dtype=np.intp)
        self._qvel_idx = np.array([qvel[j] for j in (*joints, "pelvis_tx")], dtype=np.intp)
        self._lslack = np.array([m.lslack for m in gait_model.muscles], dtype=float)
        self._inv_lopt = 1.0 / np.array([m.lopt for m in gait_model.muscles], dtype=float)
        along_tendon = [m.fmax * math.cos(m.pennation) for m in gait_model.muscles]
        self._neg_inv_fmax = -1.0 / np.array(along_tendon, dtype=float)
        self._inv_weight = 1.0 / float(gait_model.body_weight)
        self._foot_grf = gait_model.foot_grf
        if (muscles is None) != (gait_model.muscle_model == "rigid"):
            raise ValueError(f"a {gait_model.muscle_model!r} model needs muscles only when compliant")
        self._muscles = muscles

    def read(self, data: Any) -> Observation:
        """Sense ``data`` (``mujoco.MjData`` after a step or ``mj_forward``) into a new Observation."""
        t, hr, kr, ar, hl, kl, al = data.qpos[self._qpos_idx].tolist()
        dt, dhr, dkr, dar, dhl, dkl, dal, vx = data.qvel[self._qvel_idx].tolist()
        grf = self._foot_grf(data)
        w = self._inv_weight
        mus = self._muscles
        if mus is None:
            length = (data.actuator_length - self._lslack) * self._inv_lopt
            velocity = data.actuator_velocity * self._inv_lopt
            force = data.actuator_force * self._neg_inv_fmax
        else:
            length, velocity = mus.fibre_length.copy(), mus.fibre_velocity.copy()
            force = mus.fibre_force.copy()
        return Observation(
            theta=-t,
            dtheta=-dt,
            forward_velocity=vx,
            load=[float(grf[0, 1]) * w, float(grf[1, 1]) * w],
            phi_hip=[_PI - hr, _PI - hl],
            phi_knee=[_PI + kr, _PI + kl],
            phi_ankle=[_HALF_PI - ar, _HALF_PI - al],
            dphi_hip=[-dhr, -dhl],
            dphi_knee=[dkr, dkl],
            dphi_ankle=[-dar, -dal],
            muscle_length=length,
            muscle_velocity=velocity,
            muscle_force=force,
        )
