"""One episode of the model: a tiny reset/step contract over MuJoCo (gymnasium's shape).

``Episode.reset(init_state)`` poses the model from the paper's 12 initial-state values with its
lowest contact sphere on the ground; ``Episode.step(excitation)`` holds the 18 excitations for one
control interval (0.01 s) while MuJoCo integrates on its finer timestep, and returns why the episode
ended, or ``None``. Numerical failure (NaN, blow-up, MuJoCo's silent state reset) is a fall with a
reason, never an exception. With the compliant-tendon muscles (``muscle_model="compliant"``) the
interval is stepped one physics step at a time, the fibres updated in between
(:func:`gaitsim.model.compliant.step`); ``Episode.muscles`` then holds their state.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from gaitsim.model import GaitModel, compliant
from gaitsim.simulation.initial_state import coordinates_from_init_state

#: joint speeds beyond this (rad/s or m/s) are a numerical blow-up, not a movement
_MAX_SPEED = 200.0


def _quiet_mujoco_warning(message: str) -> None:
    """MuJoCo's instability warnings become fall reasons (Episode._check), not MUJOCO_LOG.TXT files."""


# Only where nobody installed a handler: without one MuJoCo appends to MUJOCO_LOG.TXT in the cwd.
if mujoco.get_mju_user_warning() is None:
    mujoco.set_mju_user_warning(_quiet_mujoco_warning)


def _foot_body(model: mujoco.MjModel, side: str) -> int:
    """Body id of a foot (the model merges calcaneus and toes into ``foot_<side>``)."""
    for name in (f"foot_{side}", f"calcn_{side}"):
        bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        if bid >= 0:
            return bid
    raise ValueError(f"the model has no foot body for side {side!r}")


class Episode:
    """Simulation state of one walk; the controller and the reward live outside it."""

    def __init__(
        self,
        gm: GaitModel,
        *,
        control_dt: float = 0.01,
        fall_height: float = 0.6,
        data: mujoco.MjData | None = None,
    ) -> None:
        self.gm = gm
        self.model = gm.model
        #: ``data`` may be reused across episodes (allocating one costs ~1 ms); reset() clears it fully
        self.data = mujoco.MjData(gm.model) if data is None else data
        timestep = float(gm.model.opt.timestep)
        self.substeps = max(1, round(control_dt / timestep))
        if abs(self.substeps * timestep - control_dt) > 1e-9:
            raise ValueError(f"control_dt {control_dt} s is not a multiple of the timestep {timestep} s")
        self.control_dt = self.substeps * timestep
        self.fall_height = float(fall_height)
        self._ty = gm.qpos_adr["pelvis_ty"]
        self._tx = gm.qpos_adr["pelvis_tx"]
        self._feet = np.array([_foot_body(gm.model, s) for s in ("r", "l")])
        #: the compliant muscles' state (None with MuJoCo's rigid muscles, whose state is ``data.act``)
        self.muscles = compliant.CompliantMuscles.for_model(gm) if gm.muscle_model == "compliant" else None
        self.steps_taken = 0
        warn = self.data.warning
        self._reset_warnings = tuple(
            warn[int(k)]
            for k in (
                mujoco.mjtWarning.mjWARN_BADQPOS,
                mujoco.mjtWarning.mjWARN_BADQVEL,
                mujoco.mjtWarning.mjWARN_BADQACC,
            )
        )

    # -- contract ---------------------------------------------------------------------------------
    def reset(self, init_state: np.ndarray) -> None:
        """Pose the model from 12 initial-state values, feet on the ground, activations at zero."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        q, qd = coordinates_from_init_state(init_state)
        for name, value in q.items():
            d.qpos[self.gm.qpos_adr[name]] = value
        for name, value in qd.items():
            d.qvel[self.gm.qvel_adr[name]] = value
        d.qpos[self._ty] = 0.0
        mujoco.mj_kinematics(m, d)
        d.qpos[self._ty] = -self.gm.foot_lowest_point(d)
        mujoco.mj_forward(m, d)
        self.steps_taken = 0
        if self.muscles is not None:
            self._equilibrate_muscles(0.0)

    def set_activation(self, activation: np.ndarray) -> None:
        """Set muscle activations (e.g. equal to the first excitations, so t = 0 is consistent)."""
        if self.muscles is not None:
            self._equilibrate_muscles(activation)
            return
        self.data.act[:] = activation
        mujoco.mj_forward(self.model, self.data)

    def _equilibrate_muscles(self, activation: np.ndarray | float) -> None:
        """Compliant fibres in static equilibrium at the current pose; their tendon forces applied."""
        self.muscles.reset(self.data.actuator_length, activation)
        self.data.ctrl[:] = self.muscles.tendon_force
        mujoco.mj_forward(self.model, self.data)

    def step(self, excitation: np.ndarray) -> str | None:
        """Advance one control interval with ``excitation`` (18,) held; return a fall reason or None."""
        d = self.data
        if self.muscles is None:
            d.ctrl[:] = excitation
            mujoco.mj_step(self.model, d, nstep=self.substeps)
        else:
            compliant.step(self.model, d, self.muscles, excitation, self.substeps)
        self.steps_taken += 1
        return self._check()

    # -- state ------------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        return self.steps_taken * self.control_dt

    @property
    def activation(self) -> np.ndarray:
        """Muscle activations (18,) in actuator order, of whichever muscle model is built."""
        return self.data.act if self.muscles is None else self.muscles.activation

    @property
    def forward_position(self) -> float:
        return float(self.data.qpos[self._tx])

    def foot_x(self) -> np.ndarray:
        """Forward positions (m) of the right and left foot-body origins (the heels)."""
        return self.data.xpos[self._feet, 0]

    def _check(self) -> str | None:
        d = self.data
        # MuJoCo resets the state on a bad position, velocity or acceleration and counts a warning
        # (its clock then also falls behind ours, except for a reset in the very first interval).
        w = self._reset_warnings
        if w[0].number or w[1].number or w[2].number:
            return "numerical instability (MuJoCo reset the state)"
        ty = d.qpos[self._ty]
        fastest = np.abs(d.qvel).max()
        if not (math.isfinite(ty) and fastest < _MAX_SPEED):  # NaN fails every comparison
            if not (math.isfinite(ty) and math.isfinite(fastest)):
                return "numerical failure (non-finite state)"
            return "numerical blow-up (joint speed beyond 200 rad/s)"
        if self.muscles is not None and not np.isfinite(self.muscles.tendon_force).all():
            return "numerical failure (non-finite muscle state)"
        if ty < self.fall_height:
            return f"pelvis below {self.fall_height:.2f} m"
        return None
