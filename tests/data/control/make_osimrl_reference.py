"""Regenerate ``osimrl_reference.npz``: osim-rl's own 2D controller run on random observation sequences.

Needs a copy of osim-rl's ``envs/control/loco_reflex_song2019.py`` (stanfordnmbl/osim-rl, snapshot 610b95c)
in the folder given as the first argument; it is run, not copied. Its known bug (BFSH_8_PG read from the
BFSH_8_DG entry) is patched after construction so the reference is the law as intended.
Usage: ``python make_osimrl_reference.py /path/to/folder_with_loco_reflex_song2019``.
"""

from __future__ import annotations

import math
import sys
import warnings
from pathlib import Path

import numpy as np

from gaitsim.control import CONTROL_PARAMS

N_TRIALS, N_STEPS = 3, 150
FLAGS = ("ph_st", "ph_st_sw0", "ph_sw_flex_k", "ph_sw_hold_k", "ph_sw_stop_l", "ph_sw_hold_l")
FORCES = {"F_RF": 3, "F_VAS": 4, "F_GAS": 6, "F_SOL": 7}  # columns of the right leg; left is +9


def sensor_dict(body: np.ndarray, legs: np.ndarray, force: np.ndarray) -> dict:
    """osim-rl's sensor_data from one sample. body (3,): theta, dtheta, v; legs (2, 7): load, phi_hip,
    phi_knee, phi_ankle, dphi_hip, dphi_knee, dphi_ankle; force (18,)."""
    sd = {"body": {"theta": [0.0, body[0]], "d_pos": [body[2], 0.0], "dtheta": [0.0, body[1]]}}
    for i, leg in enumerate(("r_leg", "l_leg")):
        load, ph, pk, pa, dh, dk, _ = legs[i]
        s = {
            "load_ipsi": load,
            "load_contra": legs[1 - i, 0],
            "contact_ipsi": int(load > 0.1),
            "contact_contra": int(legs[1 - i, 0] > 0.1),
            "phi_hip": ph,
            "phi_knee": pk,
            "phi_ankle": pa,
            "dphi_knee": dk,
            "alpha": ph - 0.5 * pk,
            "dalpha": dh - 0.5 * dk,
            "alpha_f": 0.0,
        }
        s.update({key: force[col + 9 * i] for key, col in FORCES.items()})
        sd[leg] = s
    return sd


def random_walk(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A smooth random state sequence (float32-exact) whose loads switch so every phase is visited."""
    body = np.zeros((N_STEPS, 3))
    legs = np.zeros((N_STEPS, 2, 7))
    force = rng.uniform(0.0, 1.2, (N_STEPS, 18))
    th, dth, v = 0.1, 0.0, 1.2
    hip = np.array([math.pi - 0.3, math.pi + 0.3])
    knee = np.array([math.pi - 0.2, math.pi - 0.8])
    ank = np.array([1.6, 1.5])
    dh, dk, load = np.zeros(2), np.zeros(2), np.array([1.0, 0.0])
    for k in range(N_STEPS):
        dh = 0.8 * dh + rng.normal(0.0, 1.0, 2)
        dk = 0.8 * dk + rng.normal(0.0, 2.0, 2)
        hip = hip + 0.01 * dh
        knee = np.clip(knee + 0.01 * dk, 1.5, math.pi)
        ank = ank + rng.normal(0.0, 0.02, 2)
        dth = 0.9 * dth + rng.normal(0.0, 0.5)
        th += 0.01 * dth
        v += rng.normal(0.0, 0.02)
        if rng.random() < 0.08:
            load[rng.integers(2)] = rng.choice([0.0, 0.05, 0.3, 1.0])
        body[k] = th, dth, v
        legs[k, :, 0] = load
        legs[k, :, 1], legs[k, :, 2], legs[k, :, 3] = hip, knee, ank
        legs[k, :, 4], legs[k, :, 5] = dh, dk
    f32 = np.float32
    return body.astype(f32).astype(float), legs.astype(f32).astype(float), force.astype(f32).astype(float)


def main(osimrl_dir: str) -> None:
    sys.path.insert(0, osimrl_dir)
    warnings.filterwarnings("ignore", category=SyntaxWarning)
    from loco_reflex_song2019 import LocoCtrl

    rng = np.random.default_rng(20150701)
    out = {k: [] for k in ("params", "body", "legs", "force", "excitation", "flags")}
    for _ in range(N_TRIALS):
        p = CONTROL_PARAMS.lower + rng.random(37) * (CONTROL_PARAMS.upper - CONTROL_PARAMS.lower)
        ref = LocoCtrl(0.01, control_dimension=2, params=p)
        for leg in ("r_leg", "l_leg"):
            ref.cp[leg]["BFSH_8_PG"] = p[CONTROL_PARAMS.index("BFSH_8_PG")] * 1.0
        body, legs, force = random_walk(rng)
        u, flags = [], []
        for k in range(N_STEPS):
            u.append(ref.update(sensor_dict(body[k], legs[k], force[k])))
            phase = ref.spinal_control_phase
            flags.append([[bool(phase[leg][f]) for f in FLAGS] for leg in ("r_leg", "l_leg")])
        for key, val in zip(out, (p, body, legs, force, u, flags), strict=True):
            out[key].append(np.asarray(val))
    target = Path(__file__).with_name("osimrl_reference.npz")
    arrays = {k: np.stack(v) for k, v in out.items()}
    arrays["flags"] = arrays["flags"].astype(bool)
    np.savez_compressed(target, **arrays)
    print(f"wrote {target}; flags set at least once: {arrays['flags'].any(axis=(0, 1, 2))}")


if __name__ == "__main__":
    main(sys.argv[1])
