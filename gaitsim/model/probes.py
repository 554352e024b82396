"""Small physical experiments on the model: quiet standing, a heel strike, a random-excitation run.

They measure what the model must do before any controller is added (contact carries body weight without
chatter, heel strikes are not spikes, stepping never goes unstable) and are shared by the tests, the
benchmark and the numbers in docs/model.md. Joints are "held" by MuJoCo equality constraints, so no Python
runs inside the step loop.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np

from gaitsim.contact import CONTACT_LOAD
from gaitsim.model.gaitmodel import GaitModel

#: Quiet-standing posture (rad, OpenSim signs): upright, feet flat (ankle cancels the pelvis tilt).
STANDING_POSE: dict[str, float] = {
    "pelvis_tilt": -0.05,
    "hip_flexion_r": 0.0,
    "knee_angle_r": 0.0,
    "ankle_angle_r": 0.05,
    "hip_flexion_l": 0.0,
    "knee_angle_l": 0.0,
    "ankle_angle_l": 0.05,
}
#: Heel-strike posture: right leg forward (heel lowest), left leg behind, as at initial contact.
HEEL_STRIKE_POSE: dict[str, float] = {
    "pelvis_tilt": -0.05,
    "hip_flexion_r": 0.3,
    "knee_angle_r": -0.05,
    "ankle_angle_r": 0.0,
    "hip_flexion_l": -0.2,
    "knee_angle_l": -0.4,
    "ankle_angle_l": 0.1,
}


def held_model(gm: GaitModel, pose: Mapping[str, float]) -> mujoco.MjModel:
    """A copy of ``gm.model`` whose joints in ``pose`` are held at those values (equality constraints)."""
    locks = "".join(f'<joint joint1="{j}" polycoef="{v!r} 0 0 0 0"/>' for j, v in pose.items())
    model = mujoco.MjModel.from_xml_string(
        gm.mjcf.replace("</mujoco>", f"<equality>{locks}</equality></mujoco>")
    )
    model.opt.timestep = gm.model.opt.timestep
    return model


def place_on_ground(
    gm: GaitModel,
    model: mujoco.MjModel,
    data: mujoco.MjData,
    pose: Mapping[str, float],
    clearance: float = 0.0,
) -> None:
    """Set ``pose`` and the pelvis height that puts the lowest contact sphere ``clearance`` m above ground."""
    for joint, value in pose.items():
        data.qpos[gm.qpos_adr[joint]] = value
    data.qpos[gm.qpos_adr["pelvis_ty"]] = 1.0
    mujoco.mj_kinematics(model, data)
    data.qpos[gm.qpos_adr["pelvis_ty"]] -= gm.foot_lowest_point(data) - clearance


def warning_count(data: mujoco.MjData) -> int:
    """Total of MuJoCo's warning counters (instability, bad QACC ...): any is a failed simulation."""
    return int(sum(w.number for w in data.warning))


def load_crossings(vertical_bw: np.ndarray, threshold: float = CONTACT_LOAD) -> int:
    """How often a foot's vertical load crosses ``threshold`` (BW), up or down: contact chatter counter."""
    above = vertical_bw > threshold
    return int(np.count_nonzero(above[1:] != above[:-1]))


@dataclass(frozen=True)
class GrfTrace:
    """Ground reaction forces sampled every step: ``time`` (s), ``grf_bw`` (n, 2, 2) in body weights."""

    time: np.ndarray
    grf_bw: np.ndarray
    warnings: int


def _run(gm: GaitModel, model: mujoco.MjModel, data: mujoco.MjData, seconds: float) -> GrfTrace:
    steps = int(round(seconds / model.opt.timestep))
    grf = np.empty((steps, 2, 2))
    time = np.empty(steps)
    for i in range(steps):
        mujoco.mj_step(model, data)
        grf[i] = gm.foot_grf(data)
        time[i] = data.time
    return GrfTrace(time, grf / gm.body_weight, warning_count(data))


def standing(gm: GaitModel, seconds: float = 2.0, drop: float = 0.005) -> GrfTrace:
    """Model with joints held in :data:`STANDING_POSE` dropped from ``drop`` m onto the ground."""
    model = held_model(gm, STANDING_POSE)
    data = mujoco.MjData(model)
    place_on_ground(gm, model, data, STANDING_POSE, drop)
    return _run(gm, model, data, seconds)


def heel_strike(
    gm: GaitModel, forward_speed: float = 1.3, down_speed: float = 0.3, seconds: float = 0.4
) -> GrfTrace:
    """Rigidly held :data:`HEEL_STRIKE_POSE` landing on the right heel at walking speed (m/s)."""
    model = held_model(gm, HEEL_STRIKE_POSE)
    data = mujoco.MjData(model)
    place_on_ground(gm, model, data, HEEL_STRIKE_POSE, 0.001)
    data.qvel[gm.qvel_adr["pelvis_tx"]] = forward_speed
    data.qvel[gm.qvel_adr["pelvis_ty"]] = -down_speed
    return _run(gm, model, data, seconds)


def random_excitation(
    gm: GaitModel, seconds: float, rng: np.random.Generator, hold: float = 0.05
) -> tuple[mujoco.MjData, float]:
    """Free model under random excitations (new uniform [0, 1] values every ``hold`` s), from standing.

    Returns the final data and the largest kinetic energy (J) seen.
    """
    model = gm.model
    data = mujoco.MjData(model)
    place_on_ground(gm, model, data, STANDING_POSE, 0.0)
    per_hold = max(1, int(round(hold / model.opt.timestep)))
    max_kinetic = 0.0
    for _ in range(int(round(seconds / hold))):
        data.ctrl[:] = rng.uniform(0.0, 1.0, model.nu)
        mujoco.mj_step(model, data, per_hold)
        mujoco.mj_energyVel(model, data)
        max_kinetic = max(max_kinetic, float(data.energy[1]))
    return data, max_kinetic


def energy_balance(gm: GaitModel, seconds: float, rng: np.random.Generator, hold: float = 0.01) -> float:
    """Largest energy created (J) during a random-excitation run from standing, beyond the work put in.

    Tracks E = kinetic + gravitational energy against the work of actuators and passive forces (limit
    springs), trapezoidal in time; contact can only remove energy, so a positive residual is energy the
    integrator made up. Returns max over time of E(t) - E(0) - W(t).
    """
    model = gm.model
    data = mujoco.MjData(model)
    place_on_ground(gm, model, data, STANDING_POSE, 0.0)
    mujoco.mj_forward(model, data)
    g = float(np.linalg.norm(model.opt.gravity))

    def mechanical() -> float:
        mujoco.mj_energyVel(model, data)
        return float(data.energy[1]) + g * float(model.body_mass @ data.xipos[:, 1])

    def power() -> float:
        return float(data.actuator_force @ data.actuator_velocity + data.qfrc_passive @ data.qvel)

    start, work, worst = mechanical(), 0.0, -np.inf
    per_hold = max(1, int(round(hold / model.opt.timestep)))
    for step in range(int(round(seconds / model.opt.timestep))):
        if step % per_hold == 0:
            data.ctrl[:] = rng.uniform(0.0, 1.0, model.nu)
        before = power()
        mujoco.mj_step(model, data)
        mujoco.mj_forward(model, data)
        work += 0.5 * (before + power()) * model.opt.timestep
        worst = max(worst, mechanical() - start - work)
    return worst
