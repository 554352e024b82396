"""An analytic 'simulation' for tests: sine joint angles, half-sine GRF, exact events, 1 s strides.

Right foot strikes at 0.5, 1.5, … s, left at 1.0, 2.0, …; each foot is on the ground for 0.6 s
(60 % of the cycle), so double support is 2 x 10 % = 20 %. Speed 1.25 m/s, body mass 80 kg.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitsim.model.names import MUSCLE_NAMES
from gaitsim.pelvis_frame import CLINICAL_TILT_OFFSET_DEG
from gaitsim.results import COORDINATE_NAMES, Results, Trajectory, write_results

RATE = 100.0
DURATION = 6.0
STRIDE = 1.0
STANCE = 0.6
SPEED = 1.25
MASS = 80.0
FIRST_STRIKE = {"r": 0.5, "l": 1.0}
MUSCLES = MUSCLE_NAMES  # the model's actuator order


def phase(t: np.ndarray, side: str) -> np.ndarray:
    """Fraction of the gait cycle (0..1) of ``side`` at times ``t``."""
    return np.mod(t - FIRST_STRIKE[side], STRIDE) / STRIDE


def clinical(t: np.ndarray, side: str) -> dict[str, np.ndarray]:
    """Analytic clinical angles (deg) of one side."""
    p = 2 * np.pi * phase(t, side)
    return {
        "hip": 10.0 + 25.0 * np.cos(p),
        "knee": 30.0 - 28.0 * np.cos(p - 0.5),
        "ankle": 2.0 + 10.0 * np.sin(p),
    }


def pelvis_tilt(t: np.ndarray) -> np.ndarray:
    return 8.0 + 2.0 * np.sin(4 * np.pi * phase(t, "r"))


def vertical_grf(t: np.ndarray, side: str) -> np.ndarray:
    """Half-sine contact force (N), 1.2 body weights peak, during each 0.6 s stance."""
    p = phase(t, side) * STRIDE
    started = t >= FIRST_STRIKE[side]
    return np.where(started & (p < STANCE), 1.2 * MASS * 9.80665 * np.sin(np.pi * p / STANCE), 0.0)


def events(side: str) -> tuple[np.ndarray, np.ndarray]:
    strikes = np.arange(FIRST_STRIKE[side], DURATION - 1e-9, STRIDE)
    offs = strikes + STANCE
    return strikes, offs[offs < DURATION]


def results() -> Results:
    t = np.arange(int(DURATION * RATE)) / RATE
    q = np.zeros((t.size, len(COORDINATE_NAMES)))
    i = {n: k for k, n in enumerate(COORDINATE_NAMES)}
    q[:, i["pelvis_tx"]] = SPEED * t
    q[:, i["pelvis_ty"]] = 0.94
    # clinical() and pelvis_tilt() are in the clinical pelvis frame, qpos in the model's (pelvis_frame)
    q[:, i["pelvis_tilt"]] = -np.radians(pelvis_tilt(t) - CLINICAL_TILT_OFFSET_DEG)
    for s in ("r", "l"):
        a = clinical(t, s)
        q[:, i[f"hip_flexion_{s}"]] = np.radians(a["hip"] - CLINICAL_TILT_OFFSET_DEG)
        q[:, i[f"knee_angle_{s}"]] = -np.radians(a["knee"])
        q[:, i[f"ankle_angle_{s}"]] = np.radians(a["ankle"])
    qvel = np.gradient(q, t, axis=0)
    grf = np.zeros((t.size, 2, 2))
    for k, s in enumerate(("r", "l")):
        grf[:, k, 1] = vertical_grf(t, s)
        grf[:, k, 0] = 0.2 * MASS * 9.80665 * np.sin(2 * np.pi * phase(t, s) / STANCE) * (grf[:, k, 1] > 0)
    excitation = np.stack(
        [0.5 + 0.4 * np.sin(2 * np.pi * phase(t, m[-1]) + j) for j, m in enumerate(MUSCLES)], 1
    )
    ev = {}
    for s in ("r", "l"):
        ev[f"foot_strike_{s}"], ev[f"foot_off_{s}"] = events(s)
    return Results(
        scenario_toml=f'name = "synthetic"\n\n[task]\ntarget_speed = {SPEED}\n\n[optimizer]\nseed = 1\n',
        params=np.ones(37),
        init_state=np.zeros(12),
        duration=DURATION,
        body_mass=MASS,
        body_weight=MASS * 9.80665,
        muscle_names=MUSCLES,
        trajectory=Trajectory(t, q, qvel, grf, excitation, excitation, 1000 * excitation),
        events=ev,
    )


def write(path: Path) -> Path:
    """Write the synthetic walk as a gaitsim results file."""
    return write_results(path, results())
