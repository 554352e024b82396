"""The compliant-tendon muscles against OpenSim 4.6's Thelen2003Muscle on the same states.

States: 6 poses (hip, knee, ankle of both legs; pelvis still) x activation 0.05 / 0.5 / 1.0 x normalized
fibre length 0.6 ... 1.4 x joint speeds zero or 2 rad/s, all 18 muscles. OpenSim's MTU length is the input
(path errors are docs/model.md's muscle-path table), so the comparison isolates the muscle model. Run with
``-s`` to see the numbers. Skipped unless ``opensim`` is installed (``pip install opensim``).
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

from gaitsim.model import compliant as C
from gaitsim.model.gaitmodel import muscle_specs
from gaitsim.model.names import MUSCLE_NAMES

osim = pytest.importorskip("opensim")
pytestmark = pytest.mark.opensim

OSIM_FILE = Path(__file__).resolve().parents[2] / "shared" / "reference" / "models" / "gait9dof18musc.osim"
POSES = [  # hip_flexion, knee_angle, ankle_angle (rad, OpenSim signs)
    (0.0, 0.0, 0.0),
    (0.5, -0.8, 0.2),
    (-0.3, -0.1, -0.3),
    (0.9, -1.5, 0.3),
    (0.2, -0.3, -0.1),
    (-0.1, -1.0, 0.25),
]
ACTIVATIONS = (0.05, 0.5, 1.0)
FIBRE_LENGTHS = (0.6, 0.8, 1.0, 1.2, 1.4)
SPEEDS = (0.0, 2.0)  # rad/s on every leg joint


@pytest.fixture(scope="module")
def opensim_model():
    if not OSIM_FILE.exists():
        pytest.skip("reference .osim not available")
    osim.Logger.setLevelString("error")
    model = osim.Model(str(OSIM_FILE))
    state = model.initSystem()
    muscles = [osim.Thelen2003Muscle.safeDownCast(model.getMuscles().get(n)) for n in MUSCLE_NAMES]
    return model, state, muscles


def _pose(model, state, pose, speed: float) -> None:
    coords = model.getCoordinateSet()
    for side in "rl":
        for joint, value in zip(("hip_flexion", "knee_angle", "ankle_angle"), pose, strict=True):
            coords.get(f"{joint}_{side}").setValue(state, value)
            coords.get(f"{joint}_{side}").setSpeedValue(state, speed)


@pytest.fixture(scope="module")
def states(opensim_model):
    """(state, muscle, 5): activation, fibre length / L_opt, MTU length (m), OpenSim F_T (N), v (m/s)."""
    model, state, muscles = opensim_model
    rows = []
    for pose, a, lf, speed in itertools.product(POSES, ACTIVATIONS, FIBRE_LENGTHS, SPEEDS):
        _pose(model, state, pose, speed)
        for m in muscles:
            m.setActivation(state, a)
            m.setFiberLength(state, lf * m.getOptimalFiberLength())
        model.realizeDynamics(state)
        for m in muscles:
            rows.append((a, lf, m.getLength(state), m.getTendonForce(state), m.getFiberVelocity(state)))
    return np.array(rows).reshape(-1, 18, 5)


@pytest.fixture(scope="module")
def params():
    return C.ThelenParams.from_specs(muscle_specs())


def test_tendon_force_and_fibre_velocity_equal_opensims(states, params):
    a, lf, mtu, ft_os, v_os = (states[..., k] for k in range(5))
    along, cos = C.pennation_geometry(lf, params.sin_pennation)
    ft, _ = C.tendon_force_length(
        (mtu - params.lopt * along - params.lslack) / params.lslack, params.tendon_strain
    )
    fal, _ = C.active_force_length(lf, params.kshape_active)
    fpe, _ = C.passive_force_length(lf, params.kshape_passive, params.muscle_strain)
    v = C.thelen_fibre_velocity(a, fal, ft / cos - fpe, params.af, params.flen)  # v_max units
    force_err = ft - ft_os / params.fmax
    vel_err = v - v_os / (params.vmax * params.lopt)
    gait = ft_os / params.fmax <= 1.5
    print(
        f"\n{force_err.size} muscle states ({gait.sum()} with F_T <= 1.5 F_max): tendon force error rms "
        f"{np.sqrt(np.mean(force_err**2)):.1e}, max {np.abs(force_err).max():.1e} F_max; fibre velocity "
        f"error rms {np.sqrt(np.mean(vel_err[gait] ** 2)):.1e}, max {np.abs(vel_err[gait]).max():.1e} v_max"
    )
    assert np.abs(force_err).max() < 1e-9
    assert np.abs(vel_err[gait]).max() < 1e-9
    assert np.abs(vel_err).max() / np.abs(v_os / (params.vmax * params.lopt)).max() < 1e-9


def test_backward_euler_step_recovers_opensims_state(states, params):
    """From l_prev = l - v_OpenSim dt, one implicit step must land on OpenSim's l and tendon force.

    Over the states a walk reaches: taut tendon up to 1.5 F_max, |v| <= v_max (the grid's arbitrary fibre
    lengths also give 10 v_max lengthening, or slack tendons with passive fibres shortening at 8 v_max).
    """
    a, lf, mtu, ft_os, v_os = (states[..., k] for k in range(5))
    v_norm = v_os / (params.vmax * params.lopt)
    reached = (ft_os > 0) & (ft_os / params.fmax <= 1.5) & (np.abs(v_norm) <= 1.0)
    dt = 0.0025
    length_err, force_err = [], []
    for k in range(len(states)):
        mus = C.CompliantMuscles(params, dt, iterations=10)
        mus.reset(mtu[k], a[k])
        mus.fibre_length[:] = lf[k] - v_os[k] / params.lopt * dt
        mus.update(mtu[k])
        length_err.extend((mus.fibre_length - lf[k])[reached[k]])
        force_err.extend((mus.tendon_force / params.fmax - ft_os[k] / params.fmax)[reached[k]])
    length_err, force_err = np.array(length_err), np.array(force_err)
    print(
        f"\nimplicit step on {len(length_err)} OpenSim states: fibre length error max "
        f"{np.abs(length_err).max():.1e} L_opt, tendon force error max {np.abs(force_err).max():.1e} F_max"
    )
    assert np.abs(length_err).max() < 1e-7
    assert np.abs(force_err).max() < 1e-6


def test_static_equilibrium_equals_opensims(opensim_model, params):
    """Fibre lengths of OpenSim's equilibrateMuscles (speeds zero) against static_equilibrium, in L_opt."""
    model, state, muscles = opensim_model
    errors = []
    for pose, a in itertools.product(POSES, ACTIVATIONS):
        _pose(model, state, pose, 0.0)
        for m in muscles:
            m.setActivation(state, a)
        model.equilibrateMuscles(state)
        model.realizeDynamics(state)
        mtu = np.array([m.getLength(state) for m in muscles])
        expected = np.array([m.getNormalizedFiberLength(state) for m in muscles])
        errors.append(C.static_equilibrium(params, np.full(18, a), mtu) - expected)
    errors = np.array(errors)
    print(f"\nstatic equilibrium, {errors.size} muscle states: max {np.abs(errors).max():.1e} L_opt")
    assert np.abs(errors).max() < 1e-6
