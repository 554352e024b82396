"""Sagittal joint moments and powers of a simulated walk: the push-off that the vGRF's second hump needs.

A clinical gait lab reads push-off from the ankle's plantarflexor moment and power (adults: moment peak
≈ 1.3 N·m/kg and power burst ≈ 3 W/kg, both at 45–52 % of the cycle; Schwartz 2008). A simulation has no
inverse dynamics to run: the net joint moment is known — the recorded muscle forces through the model's
moment arms at the recorded posture, plus the passive joint-limit torques. Signs are the clinical
internal-moment ones of Schwartz 2008: hip **extensor** +, knee **extensor** +, ankle **plantarflexor** +
(from OpenSim's coordinates: hip flexion +, knee angle + = extension, ankle angle + = dorsiflexion).
Moments are N·m per kg of body mass, powers W/kg (generation +, absorption −).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from gaitsim.analysis.cycles import GaitCycles, normalize_cycle
from gaitsim.analysis.normative import normative_kinetics
from gaitsim.model.names import COORDINATES
from gaitsim.results import Results
from gaitsim.simulation.rollout import model_for

#: joint -> (OpenSim coordinate stem, sign that turns its generalized force into the clinical moment)
JOINT_SIGNS: dict[str, tuple[str, float]] = {
    "hip": ("hip_flexion", -1.0),
    "knee": ("knee_angle", 1.0),
    "ankle": ("ankle_angle", -1.0),
}
JOINTS: tuple[str, ...] = tuple(JOINT_SIGNS)


@dataclass(frozen=True)
class JointKinetics:
    """Time series (T,) per ``"<joint>_<side>"`` key: moment (N·m/kg, clinical sign) and power (W/kg)."""

    time: np.ndarray
    moment: dict[str, np.ndarray]
    muscle_moment: dict[str, np.ndarray]  #: the muscles' share of ``moment`` (the rest is passive)
    power: dict[str, np.ndarray]


def joint_kinetics(res: Results) -> JointKinetics:
    """Moments and powers of every recorded sample of a replayed walk (``res.trajectory`` required)."""
    tr = res.trajectory
    if tr is None or res.scenario is None:
        raise ValueError("joint kinetics need a replayed walk with its scenario")
    gm = model_for(res.scenario)
    model, data = gm.model, mujoco.MjData(gm.model)
    # (key "<joint>_<side>", OpenSim coordinate, clinical sign) of every sagittal leg joint
    joints = [
        (f"{j}_{s}", f"{stem}_{s}", sign) for s in ("r", "l") for j, (stem, sign) in JOINT_SIGNS.items()
    ]
    qa = np.array([gm.qpos_adr[c] for c in COORDINATES])
    va = np.array([gm.qvel_adr[c] for c in COORDINATES])
    dof = np.array([gm.qvel_adr[c] for _, c, _ in joints])
    moment = np.empty((model.nu, model.nv))
    muscle = np.empty((len(tr.time), len(joints)))  # generalized forces, N·m
    passive = np.empty_like(muscle)
    for k in range(len(tr.time)):
        data.qpos[qa] = tr.qpos[k]
        data.qvel[va] = tr.qvel[k]
        mujoco.mj_fwdPosition(model, data)
        mujoco.mj_fwdVelocity(model, data)
        mujoco.mju_sparse2dense(
            moment, data.actuator_moment, data.moment_rownnz, data.moment_rowadr, data.moment_colind
        )
        # actuator_force is minus the recorded tension; qfrc = moment^T · actuator_force
        muscle[k] = -tr.force[k] @ moment[:, dof]
        passive[k] = data.qfrc_passive[dof]
    qdot = tr.qvel[:, [COORDINATES.index(c) for _, c, _ in joints]]
    net = (muscle + passive) / gm.body_mass
    out_m = {key: sign * net[:, j] for j, (key, _, sign) in enumerate(joints)}
    out_mm = {key: sign * muscle[:, j] / gm.body_mass for j, (key, _, sign) in enumerate(joints)}
    out_p = {key: net[:, j] * qdot[:, j] for j, (key, _, _) in enumerate(joints)}
    return JointKinetics(time=tr.time.copy(), moment=out_m, muscle_moment=out_mm, power=out_p)


def cycle_kinetics(kin: JointKinetics, cycles: GaitCycles) -> dict[str, dict[str, np.ndarray]]:
    """Per side ``"r"``/``"l"``: ``"<joint>_moment"`` and ``"<joint>_power"`` curves (n_cycles, 101) cut
    at the cycles' foot strikes (``SideCycles.strikes``) and time-normalized as every other curve."""
    out: dict[str, dict[str, np.ndarray]] = {}
    for side, s in cycles.sides.items():
        curves: dict[str, np.ndarray] = {}
        for joint in JOINTS:
            for what, series in (("moment", kin.moment), ("power", kin.power)):
                values = series[f"{joint}_{side}"]
                curves[f"{joint}_{what}"] = np.array(
                    [normalize_cycle(kin.time, values, a, b) for a, b in s.strikes]
                ).reshape(-1, 101)
        out[side] = curves
    return out


@dataclass(frozen=True)
class PushOff:
    """The ankle's push-off on the mean cycle: plantarflexor moment and generated power, peak and timing."""

    moment_peak: float  #: N·m/kg
    moment_peak_pct: float  #: % of the gait cycle
    power_peak: float  #: W/kg
    power_peak_pct: float  #: % of the gait cycle

    def as_dict(self) -> dict[str, float]:
        return {
            "ankle_moment_peak_Nm_per_kg": round(self.moment_peak, 3),
            "ankle_moment_peak_pct_cycle": round(self.moment_peak_pct, 1),
            "ankle_power_peak_W_per_kg": round(self.power_peak, 3),
            "ankle_power_peak_pct_cycle": round(self.power_peak_pct, 1),
        }


def push_off(moment: np.ndarray, power: np.ndarray) -> PushOff:
    """:class:`PushOff` of mean ankle curves (101,) sampled at 0..100 % of the cycle."""
    pct = np.linspace(0.0, 100.0, len(moment))
    i, k = int(np.nanargmax(moment)), int(np.nanargmax(power))
    return PushOff(float(moment[i]), float(pct[i]), float(power[k]), float(pct[k]))


def walk_push_off(res: Results, cycles: GaitCycles) -> dict[str, PushOff]:
    """Per side, the push-off of the walk's mean cycle (cycles from :func:`gaitsim.analysis.load_cycles`)."""
    curves = cycle_kinetics(joint_kinetics(res), cycles)
    return {
        side: push_off(np.nanmean(c["ankle_moment"], axis=0), np.nanmean(c["ankle_power"], axis=0))
        for side, c in curves.items()
        if len(c["ankle_moment"])
    }


def normal_push_off(speed_class: str) -> PushOff:
    """The push-off of Schwartz 2008's mean cycle at a speed class."""
    curves = normative_kinetics(speed_class)
    return push_off(curves["ankle_moment"][0], curves["ankle_power"][0])
