"""Heel and toe positions of a kinematics-only trial by forward kinematics of gaitsim's model.

An IK ``.mot`` has joint angles but no feet. Posing gaitsim's MuJoCo gait9dof18musc model
(:func:`gaitsim.model.build_model`, the OpenSim model rebuilt) with the file's coordinates gives the
world position of each foot's heel and toe contact spheres (``r_heel``, ``r_toe``, …; geometry of the
generic, unscaled model) and of the pelvis origin. Events then follow Zeni et al. (2008), the rule
gaitsim applies to C3D markers: foot strike at the maxima of heel-forward-of-pelvis, foot off at the
minima of toe-forward-of-pelvis (``gaitsim.analysis.events``).

A file of gaitsim's own model (header ``model=gait9dof18musc``, as ``gaitsim export`` writes) has
exactly these feet, so contact is read from the height of the lowest heel/toe point instead
(:data:`HEIGHT_FRACTION`): the simulated walker retracts its swing leg, so its heel is furthest
forward 0.1–0.3 s before contact and Zeni's rule would be late by that much.

Why Zeni otherwise: the IK's ``pelvis_ty`` places a scaled subject's model, whose feet
need not be at y = 0 on the generic model, and treadmill files barely travel; positions relative to
the pelvis are free of both, and are the same rule as for marker files.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from gaitsim.model.names import COORDINATES

#: The coordinates posed (gait9dof18musc names, OpenSim signs: m, rad): all of the model's.
POSED = COORDINATES
SOURCE = "model foot kinematics (Zeni 2008)"
#: For a file of gaitsim's own (unscaled) model: contact while the lowest heel/toe sphere point is below
#: 5th percentile + HEIGHT_FRACTION x (95th - 5th percentile) of its height over the trial.
HEIGHT_SOURCE = "model foot kinematics (height)"
HEIGHT_FRACTION = 0.3


@lru_cache(maxsize=1)
def _model():
    from gaitsim.model import build_model

    return build_model()


def foot_positions(coordinates: dict[str, np.ndarray]) -> dict[str, dict[str, np.ndarray]]:
    """Forward positions (m, +x forward, world) of heel and toe per side, and the pelvis origin.

    ``coordinates``: gait9dof18musc coordinate name -> (T,) values in OpenSim signs (m for
    translations, rad for rotations); missing ones stay 0. Returns ``{"heel": {"r": (T,), "l": (T,)},
    "toe": {...}, "pelvis": {"x": (T,)}}``; a side without its hip, knee and ankle is left out.
    """
    import mujoco

    gm = _model()
    model = gm.model
    data = mujoco.MjData(model)
    n = len(next(iter(coordinates.values())))
    sides = [
        s
        for s in ("r", "l")
        if all(f"{j}_{s}" in coordinates for j in ("hip_flexion", "knee_angle", "ankle_angle"))
    ]
    geoms = {(part, s): model.geom(f"{s}_{part}").id for part in ("heel", "toe") for s in sides}
    pelvis = model.body("pelvis").id
    out = {
        "heel": {s: np.empty(n) for s in sides},
        "toe": {s: np.empty(n) for s in sides},
        "pelvis": {"x": np.empty(n)},
    }
    lowest = {s: np.full(n, np.inf) for s in sides}  # m, lowest point of the heel/toe spheres
    q = np.zeros((n, model.nq))
    for name, values in coordinates.items():
        if name in gm.qpos_adr:
            q[:, gm.qpos_adr[name]] = values
    for k in range(n):
        data.qpos[:] = q[k]
        mujoco.mj_kinematics(model, data)
        out["pelvis"]["x"][k] = data.xpos[pelvis, 0]
        for (part, s), g in geoms.items():
            out[part][s][k] = data.geom_xpos[g, 0]
            lowest[s][k] = min(lowest[s][k], data.geom_xpos[g, 1] - model.geom_size[g, 0])
    out["lowest"] = lowest
    return out
