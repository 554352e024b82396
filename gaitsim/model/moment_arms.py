"""MTU lengths and moment arms of the right-leg muscles over OpenSim's validation grid.

The grid and columns are those of the OpenSim reference table (moment_arms_gait9dof18musc.csv): hip flexion
-30…60° step 15, knee angle -100…0° step 10 (OpenSim sign, flexion negative), ankle -30…20° step 10; pelvis
at its default, left leg neutral. Moment arms use OpenSim's sign: positive accelerates the coordinate
positively, i.e. -dL/dq, taken from MuJoCo's actuator moment (dL/dq of the tendon, computed in C).
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from gaitsim.atomic import atomic_path
from gaitsim.model.gaitmodel import GaitModel
from gaitsim.model.tables import osim_tables

HIP_GRID_DEG = np.arange(-30, 61, 15)
KNEE_GRID_DEG = np.arange(-100, 1, 10)
ANKLE_GRID_DEG = np.arange(-30, 21, 10)
LEG_COORDINATES = ("hip_flexion_r", "knee_angle_r", "ankle_angle_r")
COLUMNS = (
    "muscle",
    "hip_flexion_deg",
    "knee_angle_deg",
    "ankle_angle_deg",
    "mtu_length_m",
    "moment_arm_hip_m",
    "moment_arm_knee_m",
    "moment_arm_ankle_m",
)
#: Pelvis pose of the reference table (.osim defaults): tilt (rad), height (m).
PELVIS_DEFAULT = {"pelvis_tilt": -0.05, "pelvis_ty": 0.91}


def table_muscles() -> tuple[str, ...]:
    """Right-leg muscles in the reference table's (= the .osim's) order."""
    return tuple(m["name"] for m in osim_tables()["muscles"] if m["name"].endswith("_r"))


def grid_points() -> np.ndarray:
    """Grid postures (deg), shape (n, 3): hip, knee, ankle; hip outermost, ankle innermost (table order)."""
    hip, knee, ankle = np.meshgrid(HIP_GRID_DEG, KNEE_GRID_DEG, ANKLE_GRID_DEG, indexing="ij")
    return np.column_stack([hip.ravel(), knee.ravel(), ankle.ravel()]).astype(float)


def lengths_and_moment_arms(
    gm: GaitModel, postures_deg: np.ndarray, data: mujoco.MjData | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """MTU length (m), shape (n, 18), and OpenSim-sign moment arms (m), shape (n, 18, 3), of every actuator.

    ``postures_deg`` has shape (n, 3): right hip, knee, ankle in degrees (OpenSim signs).
    """
    model = gm.model
    data = mujoco.MjData(model) if data is None else data
    data.qpos[:] = 0.0
    for name, value in PELVIS_DEFAULT.items():
        data.qpos[gm.qpos_adr[name]] = value
    qadr = [gm.qpos_adr[c] for c in LEG_COORDINATES]
    vadr = [gm.qvel_adr[c] for c in LEG_COORDINATES]
    n = len(postures_deg)
    lengths = np.empty((n, model.nu))
    arms = np.empty((n, model.nu, 3))
    moment = np.empty((model.nu, model.nv))
    for i, posture in enumerate(np.radians(postures_deg)):
        data.qpos[qadr] = posture
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        mujoco.mj_tendon(model, data)
        mujoco.mj_transmission(model, data)
        mujoco.mju_sparse2dense(
            moment, data.actuator_moment, data.moment_rownnz, data.moment_rowadr, data.moment_colind
        )
        lengths[i] = data.actuator_length
        arms[i] = -moment[:, vadr]
    return lengths, arms


def moment_arm_rows(gm: GaitModel) -> list[tuple]:
    """Rows of the reference table's layout, computed from ``gm``."""
    points = grid_points()
    lengths, arms = lengths_and_moment_arms(gm, points)
    index = {s.name: k for k, s in enumerate(gm.muscles)}
    rows = []
    for i, (hip, knee, ankle) in enumerate(points):
        for muscle in table_muscles():
            k = index[muscle]
            rows.append((muscle, int(hip), int(knee), int(ankle), lengths[i, k], *arms[i, k]))
    return rows


def write_moment_arm_csv(gm: GaitModel, target: str | Path) -> int:
    """Write the table (lengths and moment arms in m, OpenSim signs) atomically; return the row count."""
    rows = moment_arm_rows(gm)
    lines = [",".join(COLUMNS)]
    lines += [
        f"{m},{h},{k},{a},{length:.6f},{mh:.6f},{mk:.6f},{ma:.6f}" for m, h, k, a, length, mh, mk, ma in rows
    ]
    with atomic_path(target) as tmp:
        tmp.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return len(rows)
