"""Quick look at a results file: walk checks plus a PNG of stick figures and joint angles (for eyes).

python tools/look_at_walk.py sim.h5 out.png
"""

from __future__ import annotations

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import mujoco

from gaitsim.analysis.walk_check import assess_walk
from gaitsim.model import build_model
from gaitsim.results import COORDINATE_NAMES, read_results


def main(path: str, png: str) -> None:
    res = read_results(path)
    a = assess_walk(res)
    for k, v in a.as_dict().items():
        print(f"{k:24s} {v}")
    tr = res.trajectory
    gm = build_model()
    d = mujoco.MjData(gm.model)
    fig, (ax0, ax1) = plt.subplots(2, 1, figsize=(14, 8))
    bodies = [gm.model.body(i).name for i in range(1, gm.model.nbody)]
    for k in range(0, tr.time.size, 10):
        for j, name in enumerate(COORDINATE_NAMES):
            d.qpos[gm.qpos_adr[name]] = tr.qpos[k, j]
        mujoco.mj_kinematics(gm.model, d)
        for side, color in (("r", "C0"), ("l", "C3")):
            chain = ["pelvis", f"femur_{side}", f"tibia_{side}", f"foot_{side}"]
            ids = [gm.model.body(n).id for n in chain if n in bodies]
            xy = d.xpos[ids][:, :2]
            ax0.plot(xy[:, 0], xy[:, 1], color=color, lw=0.6)
    ax0.set_aspect("equal")
    ax0.set_title(f"{path}: {a.verdict}, {a.speed:.2f} m/s")
    ang = tr.clinical_angles()
    for key in ("hip_r", "knee_r", "ankle_r", "pelvis_tilt"):
        ax1.plot(tr.time, ang[key], label=key)
    for t in res.events.get("foot_strike_r", []):
        ax1.axvline(t, color="k", lw=0.3)
    ax1.legend()
    fig.savefig(png, dpi=80)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
