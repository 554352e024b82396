"""Fit the MuJoCo-side choices of the model and write reference_data/model/fitted_model.json.

What is fitted (each step is one function; run ``python tools/fit_model.py``):
- knee: one fixed pivot replacing the .osim knee's translation splines (tibia origin path fitted);
- muscle paths: site positions in the MuJoCo body frames (see tools/fit_paths.py for the grid fit);
- muscle shapes: MuJoCo muscle curve numbers fitted to Thelen 2003 (gaitsim.model.muscle_curves);
- joint limits: deadband springs fitted to the .osim CoordinateLimitForce torque-angle curves;
- contact: MuJoCo contact parameters (chosen by the standing / heel-strike measurements in docs/model.md).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import least_squares

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gaitsim.model.joint_limits import deadband_spring_torque, osim_limit_torque  # noqa: E402
from gaitsim.model.muscle_curves import fit_mujoco_shape  # noqa: E402
from gaitsim.model.names import LEG_MUSCLES  # noqa: E402
from gaitsim.model.skeleton import placements, rot_z  # noqa: E402
from gaitsim.model.tables import FITTED_TABLES, osim_body, osim_muscle, osim_tables  # noqa: E402

OUT = ROOT / "reference_data" / Path(*FITTED_TABLES)
#: Knee angles (rad, OpenSim sign) over which the pivot is fitted, weighted to the walking range.
KNEE_FIT = np.radians(np.r_[np.linspace(-120, 10, 27), np.linspace(-70, 5, 31)])


def simm_spline(spec: dict) -> CubicSpline:
    """Cubic spline through an .osim SimmSpline's knots (natural end conditions)."""
    return CubicSpline(spec["x"], spec["y"], bc_type="natural")


def tibia_origin_osim(q: np.ndarray) -> np.ndarray:
    """Tibia frame origin in the femur frame from the .osim knee splines, shape (n, 2)."""
    splines = osim_body("tibia_r")["joint"]["translation_splines"]
    return np.column_stack([simm_spline(splines["translation1"])(q), simm_spline(splines["translation2"])(q)])


def fit_knee_pivot() -> dict:
    """Pivot c (femur frame) and tibia origin offset o, origin(q) = c + R(q) o, fitted over KNEE_FIT."""
    target = tibia_origin_osim(KNEE_FIT)

    def residual(p: np.ndarray) -> np.ndarray:
        c, o = p[:2], p[2:]
        rot = np.stack([rot_z(q)[:2, :2] for q in KNEE_FIT])
        return (c + rot @ o - target).ravel()

    fit = least_squares(residual, x0=[0.0, -0.4, 0.0, 0.0])
    err = np.linalg.norm(fit.fun.reshape(-1, 2), axis=1)
    return {
        "pivot_in_femur": fit.x[:2].tolist(),
        "tibia_origin_from_pivot": fit.x[2:].tolist(),
        "origin_error_rms_m": float(np.sqrt(np.mean(err**2))),
        "origin_error_max_m": float(err.max()),
        "note": "pin knee: tibia origin = pivot + R(knee) @ offset, fitted to the .osim translation splines",
    }


def frozen_path(muscle: str, *, all_conditional: bool = False) -> list[dict]:
    """Sites from the .osim points: moving points at knee 0, conditional points kept if active at q = 0
    (or all of them with ``all_conditional``)."""
    place = placements()
    sites = []
    for point in osim_muscle(muscle)["path"]:
        loc = np.array(point["location"], dtype=float)
        if point["kind"] == "ConditionalPathPoint" and not all_conditional:
            lo, hi = point["active_range"]
            if not lo <= 0.0 <= hi:
                continue
        if point["kind"] == "MovingPathPoint":
            loc = np.array([float(simm_spline(point["splines"][a])(0.0)) for a in "xyz"])
        p = place[point["body"]]
        pos = p.apply(loc)
        sites.append({"body": p.mj_body, "pos": pos.tolist(), "from": point["name"]})
    return sites


def fit_muscle_shapes() -> dict:
    """MuJoCo curve shape numbers per muscle (right leg; the left leg is identical)."""
    out = {}
    for muscle, _ in LEG_MUSCLES:
        m = osim_muscle(f"{muscle}_r")
        shape = fit_mujoco_shape(
            m["KshapePassive"],
            m["FmaxMuscleStrain"],
            kshape_active=m["KshapeActive"],
            af=m["Af"],
            flen=m["Flen"],
        )
        out[muscle] = {k: float(v) for k, v in vars(shape).items()}
    return out


def fit_joint_limits() -> list[dict]:
    """Deadband spring (stiffness, deadband) per limited joint, fitted to 0–30° beyond each .osim limit."""
    out = []
    for lim in osim_tables()["coordinate_limits"]:
        lo, hi = np.radians(lim["lower_limit"]), np.radians(lim["upper_limit"])
        excess = np.radians(np.linspace(0.0, 30.0, 61))
        q = np.r_[lo - excess, hi + excess]
        target = osim_limit_torque(q, lim)

        fit = least_squares(
            lambda p, q=q, lo=lo, hi=hi, target=target: (
                deadband_spring_torque(q, p[0], lo - p[1], hi + p[1]) - target
            ),
            x0=[lim["upper_stiffness"] * 180 / np.pi, 0.05],
        )
        k, shift = fit.x
        out.append(
            {
                "joint": lim["coordinate"],
                "stiffness": float(k),
                "deadband": [float(lo - shift), float(hi + shift)],
                "torque_rms_error_Nm": float(np.sqrt(np.mean(fit.fun**2))),
                "torque_max_error_Nm": float(np.max(np.abs(fit.fun))),
                "osim_damping_Nms_per_rad": float(lim["damping"] * 180 / np.pi),
            }
        )
    return out


def main() -> None:
    knee = fit_knee_pivot()
    previous = json.loads(OUT.read_text()) if OUT.exists() else {}
    paths = previous.get("muscle_paths") if "--refreeze" not in sys.argv else None
    paths = paths or {m: frozen_path(f"{m}_r") for m, _ in LEG_MUSCLES}
    fitted = {
        "source": "tools/fit_model.py from osim_tables.json (gait9dof18musc.osim, model credits CC BY 3.0)",
        "units": "m, rad, N, N*m/rad; positions in MuJoCo body frames (x forward, y up, z right)",
        "knee": knee,
        "muscle_paths": paths,
        "muscle_shapes": fit_muscle_shapes(),
        "joint_limits": fit_joint_limits(),
        "path_fit": previous.get("path_fit", {}),
        "joint_armature_kgm2": previous.get("joint_armature_kgm2", 0.002),
        "contact": previous.get("contact")
        or {"friction": 0.8, "solref": [0.02, 1.0], "solimp": [0.9, 0.95, 0.001, 0.5, 2]},
    }
    OUT.write_text(json.dumps(fitted, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {OUT}")
    print("knee pivot:", knee)
    for lim in fitted["joint_limits"]:
        print(lim)


if __name__ == "__main__":
    main()
