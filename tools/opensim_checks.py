"""Optional validation against OpenSim itself (needs ``pip install opensim``; never used at runtime).

1. CoordinateLimitForce torque vs gaitsim.model.joint_limits.osim_limit_torque (the formula the MuJoCo limit
   springs were fitted to);
2. the probes of gaitsim.model.probes run in OpenSim on the .osim: quiet standing and the rigid heel strike
   (joints locked, same postures and speeds), peak vertical GRF in body weights.
Run ``python tools/opensim_checks.py [path/to/gait9dof18musc.osim]``; prints both comparisons.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import opensim as osim

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gaitsim.model import build_model  # noqa: E402
from gaitsim.model.joint_limits import osim_limit_torque  # noqa: E402
from gaitsim.model.probes import HEEL_STRIKE_POSE, STANDING_POSE, heel_strike, standing  # noqa: E402
from gaitsim.model.tables import osim_tables  # noqa: E402

DEFAULT_OSIM = Path("/work/shared/reference/models/gait9dof18musc.osim")
SPHERES = ("r_heel", "r_toe", "l_heel", "l_toe")


def check_limit_torques(path: Path) -> None:
    model = osim.Model(str(path))
    state = model.initSystem()
    forces = model.getForceSet()
    for limit in osim_tables()["coordinate_limits"][::2]:
        force = osim.CoordinateLimitForce.safeDownCast(forces.get(limit["name"]))
        coord = model.getCoordinateSet().get(limit["coordinate"])
        worst = 0.0
        for deg in np.r_[
            limit["lower_limit"] - np.arange(0, 31, 2.5), limit["upper_limit"] + np.arange(0, 31, 2.5)
        ]:
            coord.setValue(state, np.radians(deg))
            coord.setSpeedValue(state, 0.0)
            model.realizeVelocity(state)
            ours = float(osim_limit_torque(np.radians(deg), limit))
            worst = max(worst, abs(force.calcLimitForce(state) - ours))
        print(f"{limit['name']:14s} max |OpenSim - formula| torque {worst:.3g} N·m")


def _lowest_sphere(model: osim.Model, state: osim.State) -> float:
    lowest = np.inf
    for name in SPHERES:
        sphere = osim.ContactSphere.safeDownCast(model.getContactGeometrySet().get(name))
        point = sphere.getFrame().findStationLocationInGround(state, sphere.get_location())
        lowest = min(lowest, point.get(1) - sphere.getRadius())
    return lowest


def opensim_probe(
    path: Path, pose: dict, seconds: float, speeds: tuple[float, float], clearance: float
) -> np.ndarray:
    """Vertical GRF (BW) of (right, left) foot every ms for the locked ``pose``, from ``clearance`` m."""
    model = osim.Model(str(path))
    state = model.initSystem()
    coords = model.getCoordinateSet()
    for i in range(coords.getSize()):
        c = coords.get(i)
        if c.getName() in pose:
            c.setValue(state, pose[c.getName()])
            c.setLocked(state, True)
        elif c.getName() == "lumbar_extension":
            c.setLocked(state, True)
    height = coords.get("pelvis_ty")
    height.setValue(state, 1.0)
    model.realizePosition(state)
    height.setValue(state, 1.0 - _lowest_sphere(model, state) + clearance)
    coords.get("pelvis_tx").setSpeedValue(state, speeds[0])
    height.setSpeedValue(state, -speeds[1])
    feet = [osim.HuntCrossleyForce.safeDownCast(model.getForceSet().get(f"foot_{s}")) for s in "rl"]
    weight = model.getTotalMass(state) * 9.80665
    manager = osim.Manager(model)
    manager.setIntegratorAccuracy(1e-5)
    manager.initialize(state)
    out = []
    for k in range(1, int(round(seconds / 0.001)) + 1):
        state = manager.integrate(k * 0.001)
        model.realizeDynamics(state)
        out.append([-f.getRecordValues(state).get(1) / weight for f in feet])
    return np.array(out)


def main(path: Path = DEFAULT_OSIM) -> None:
    check_limit_torques(path)
    gm = build_model()
    stand_os = opensim_probe(path, STANDING_POSE, 1.5, (0.0, 0.0), 0.005)
    stand_mj = standing(gm, seconds=1.5, drop=0.005).grf_bw[:, :, 1]
    print(f"standing: OpenSim final (R, L) {stand_os[-1].round(3)} BW, MuJoCo {stand_mj[-1].round(3)} BW")
    for down in (0.2, 0.3, 0.5):
        os_peak = opensim_probe(path, HEEL_STRIKE_POSE, 0.4, (1.3, down), 0.001)[:, 0].max()
        mj_peak = heel_strike(gm, down_speed=down).grf_bw[:, 0, 1].max()
        print(
            f"heel strike 1.3 m/s forward, {down} m/s down: peak right vertical GRF OpenSim {os_peak:.2f} BW,"
            f" MuJoCo {mj_peak:.2f} BW"
        )


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT_OSIM)
