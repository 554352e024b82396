"""Against osim-rl's own controller: excitations and state-machine flags recorded from its LocoCtrl.

``tests/data/control/osimrl_reference.npz`` holds 3 random parameter vectors and 150-step random
observation sequences with osim-rl's outputs (BFSH_8_PG bug patched); ``make_osimrl_reference.py`` next
to it regenerates the file from osim-rl's source.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gaitsim.control import Observation, ReflexController

DATA = Path(__file__).resolve().parent / "data" / "control" / "osimrl_reference.npz"


@pytest.fixture(scope="module")
def ref():
    with np.load(DATA) as f:
        return {k: f[k] for k in f.files}


def observation(body: np.ndarray, legs: np.ndarray, force: np.ndarray) -> Observation:
    o = Observation(theta=float(body[0]), dtheta=float(body[1]), forward_velocity=float(body[2]))
    cols = ("load", "phi_hip", "phi_knee", "phi_ankle", "dphi_hip", "dphi_knee", "dphi_ankle")
    for j, name in enumerate(cols):
        setattr(o, name, [float(legs[0, j]), float(legs[1, j])])
    o.muscle_force[:] = force
    return o


def test_reference_visits_every_phase(ref):
    # stance, swing_init, flex_knee, hold_knee, stop_leg, hold_leg each set somewhere
    assert ref["flags"].any(axis=(0, 1, 2)).all()
    assert ref["excitation"].shape == (3, 150, 18)


@pytest.mark.parametrize("trial", [0, 1, 2])
def test_matches_osim_rl_step_by_step(ref, trial):
    ctrl = ReflexController(ref["params"][trial])
    ctrl.reset(Observation(load=[1.0, 0.0]))  # osim-rl's start: right stance, left swing (flex knee)
    for k in range(ref["body"].shape[1]):
        u = ctrl.step(observation(ref["body"][trial, k], ref["legs"][trial, k], ref["force"][trial, k]))
        np.testing.assert_allclose(u, ref["excitation"][trial, k], rtol=0, atol=1e-12, err_msg=f"step {k}")
        for leg in (0, 1):
            ph = ctrl.legs[leg]
            flags = [ph.stance, ph.swing_init, ph.flex_knee, ph.hold_knee, ph.stop_leg, ph.hold_leg]
            assert flags == list(ref["flags"][trial, k, leg]), f"step {k} leg {leg}"
