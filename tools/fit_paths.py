"""Fit muscle path sites (and wrapping cylinders) of the pin-knee model to OpenSim's moment-arm table.

The .osim paths have conditional and moving points and a knee whose centre translates; MuJoCo's fixed sites
on a pin knee cannot follow them 1:1. For every muscle that crosses the knee or has such points, each
candidate representation below is fitted (site x, y and cylinder centre/radius, least squares on MTU length
and moment-arm errors over the table's grid, MuJoCo computing the path) and the best kept. Run
``python tools/fit_paths.py [muscle ...]``; it updates ``muscle_paths`` and ``path_fit`` in
reference_data/model/fitted_model.json and prints each candidate's RMS errors (mm).
"""

from __future__ import annotations

import copy
import json
import sys
from pathlib import Path

import mujoco
import numpy as np
import pandas as pd
from scipy.optimize import least_squares

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tools"))

from fit_model import OUT, frozen_path  # noqa: E402

from gaitsim.model.gaitmodel import assemble, muscle_specs  # noqa: E402
from gaitsim.model.moment_arms import grid_points, lengths_and_moment_arms  # noqa: E402

REFERENCE = ROOT / "tests" / "data" / "moment_arms_gait9dof18musc.csv"
ARM_COLUMNS = ("moment_arm_hip_m", "moment_arm_knee_m", "moment_arm_ankle_m")
#: Bound on how far (m) a fitted site may move from its .osim position, in x and y.
SITE_TRAVEL = 0.04


def reference_for(muscle: str) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """Reference lengths (n,), moment arms (n, 3) and the coordinate columns the muscle spans."""
    ref = pd.read_csv(REFERENCE)
    rows = ref[ref.muscle == f"{muscle}_r"]
    arms = rows[list(ARM_COLUMNS)].to_numpy()
    spanned = [k for k in range(3) if np.abs(arms[:, k]).max() > 1e-6]
    return rows["mtu_length_m"].to_numpy(), arms, spanned


#: Starting (centre x, centre y, radius) of a femoral knee cylinder (m, femur frame) and the side the tendon
#: passes (+1 anterior like the patella, -1 posterior like the condyles); several starts where one stalls.
KNEE_CYLINDER_STARTS = {
    "rect_fem": [(0.0, -0.40, 0.028, +1), (0.005, -0.41, 0.025, +1), (-0.0014, -0.374, 0.033, +1)],
    "vasti": [(0.02, -0.40, 0.025, +1)],
    "gastroc": [(-0.01, -0.40, 0.03, -1), (-0.02, -0.42, 0.02, -1), (-0.015, -0.44, 0.025, -1)],
    "hamstrings": [(-0.01, -0.40, 0.03, -1)],
    "bifemsh": [(-0.01, -0.40, 0.03, -1)],
}


def candidates(muscle: str) -> dict[str, list[dict]]:
    """Named path structures to try: the .osim points as sites, and with a knee wrapping cylinder."""
    out = {}
    for points, label in (("active_at_0", "sites"), ("all", "all_sites")):
        base = frozen_path(f"{muscle}_r", all_conditional=points == "all")
        if label in out or (points == "all" and base == out["sites"]):
            continue
        out[label] = base
        for n, (cx, cy, r, side) in enumerate(KNEE_CYLINDER_STARTS.get(muscle, []), start=1):
            first_tibia = next(i for i, p in enumerate(base) if not p["body"].startswith(("pelvis", "femur")))
            z = base[first_tibia]["pos"][2]
            wrap = {
                "wrap": "cylinder",
                "body": "femur_r",
                "pos": [cx, cy, z],
                "radius": r,
                "side": [cx + side * 3 * r, cy, z],
                "side_sign": side,
            }
            out[f"{label}+knee_cylinder#{n}"] = base[:first_tibia] + [wrap] + base[first_tibia:]
    return out


class PathFit:
    """Fits one muscle's path of a given structure with MuJoCo computing lengths and moment arms."""

    def __init__(self, muscle: str, path: list[dict], fitted: dict) -> None:
        self.muscle = muscle
        self.path = copy.deepcopy(path)
        table = copy.deepcopy(fitted)
        table["muscle_paths"][muscle] = self.path
        self.gm = assemble(muscle_specs(), timestep=0.004, fitted=table)
        self.data = mujoco.MjData(self.gm.model)
        self.actuator = [s.name for s in self.gm.muscles].index(f"{muscle}_r")
        self.points = grid_points()
        self.ref_len, self.ref_arm, self.spanned = reference_for(muscle)
        m = self.gm.model
        self.site_ids = [
            m.site(f"{muscle}_r_p{k}").id if "wrap" not in p else None
            for k, p in enumerate(self.path, start=1)
        ]
        self.x0, lo, hi = [], [], []
        for p in self.path:
            if "wrap" in p:
                self.x0 += [p["pos"][0], p["pos"][1], p["radius"]]
                lo += [p["pos"][0] - 0.05, p["pos"][1] - 0.05, 0.005]
                hi += [p["pos"][0] + 0.05, p["pos"][1] + 0.05, 0.08]
            else:
                self.x0 += p["pos"][:2]
                lo += [p["pos"][0] - SITE_TRAVEL, p["pos"][1] - SITE_TRAVEL]
                hi += [p["pos"][0] + SITE_TRAVEL, p["pos"][1] + SITE_TRAVEL]
        self.bounds = (np.array(lo), np.array(hi))

    def apply(self, x: np.ndarray) -> None:
        """Write parameters into the compiled model and into ``self.path``."""
        m = self.gm.model
        i = 0
        for k, p in enumerate(self.path, start=1):
            if "wrap" in p:
                cx, cy, r = x[i : i + 3]
                i += 3
                geom = m.geom(f"{self.muscle}_r_wrap{k}").id
                m.geom_pos[geom][:2] = (cx, cy)
                m.geom_size[geom][0] = r
                side = m.site(f"{self.muscle}_r_side{k}").id
                m.site_pos[side][:2] = (cx + p["side_sign"] * 3 * r, cy)
                p["pos"][:2] = [float(cx), float(cy)]
                p["radius"] = float(r)
                p["side"][:2] = [float(cx + p["side_sign"] * 3 * r), float(cy)]
            else:
                m.site_pos[self.site_ids[k - 1]][:2] = x[i : i + 2]
                p["pos"][:2] = [float(v) for v in x[i : i + 2]]
                i += 2

    def errors(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Length errors (n,) and moment-arm errors (n, spanned) in mm."""
        self.apply(x)
        lengths, arms = lengths_and_moment_arms(self.gm, self.points, self.data)
        a = self.actuator
        return (lengths[:, a] - self.ref_len) * 1e3, (
            arms[:, a, self.spanned] - self.ref_arm[:, self.spanned]
        ) * 1e3

    def residual(self, x: np.ndarray) -> np.ndarray:
        length_err, arm_err = self.errors(x)
        return np.concatenate([length_err, arm_err.ravel()])

    def rms(self, x: np.ndarray) -> dict[str, float]:
        length_err, arm_err = self.errors(x)
        names = [ARM_COLUMNS[k].removeprefix("moment_arm_").removesuffix("_m") for k in self.spanned]
        out = {"length": float(np.sqrt(np.mean(length_err**2)))}
        out.update({f"arm_{n}": float(np.sqrt(np.mean(arm_err[:, j] ** 2))) for j, n in enumerate(names)})
        return out

    def fit(self) -> tuple[np.ndarray, dict[str, float]]:
        result = least_squares(
            self.residual, self.x0, bounds=self.bounds, x_scale=0.01, diff_step=1e-4, max_nfev=600
        )
        return result.x, self.rms(result.x)


def main(muscles: list[str]) -> None:
    fitted = json.loads(OUT.read_text())
    report = fitted.setdefault("path_fit", {})
    for muscle in muscles:
        results = {}
        for name, path in candidates(muscle).items():
            frozen = PathFit(muscle, path, fitted)
            before = frozen.rms(np.array(frozen.x0))
            x, after = frozen.fit()
            frozen.apply(x)
            results[name] = (max(after.values()), frozen.path, before, after)
            print(f"{muscle:11s} {name:22s} frozen {fmt(before)}  fitted {fmt(after)}", flush=True)
        # Simplest structure within 0.05 mm of the best: an unused cylinder only costs time.
        best_rms = min(r[0] for r in results.values())
        best = min((n for n in results if results[n][0] <= best_rms + 0.05), key=lambda n: len(results[n][1]))
        fitted["muscle_paths"][muscle] = results[best][1]
        report[muscle] = {
            "chosen": best,
            "rms_mm": {n: {"frozen": r[2], "fitted": r[3]} for n, r in results.items()},
        }
        OUT.write_text(json.dumps(fitted, indent=1) + "\n", encoding="utf-8")


def fmt(rms: dict[str, float]) -> str:
    return " ".join(f"{k}={v:5.2f}" for k, v in rms.items())


if __name__ == "__main__":
    main(sys.argv[1:] or ["iliopsoas", "hamstrings", "rect_fem", "vasti", "bifemsh", "gastroc"])
