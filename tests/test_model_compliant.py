"""The compliant-tendon muscle model (gaitsim.model.compliant) and its MuJoCo coupling, without OpenSim.

Expectations are hand-derived (Thelen 2003 curve values, the rigid-tendon limit, MuJoCo's own activation
and actuator forces); tests/test_model_compliant_opensim.py compares with OpenSim's Thelen2003Muscle.
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from gaitsim.errors import ConfigError
from gaitsim.model import build_model
from gaitsim.model import compliant as C
from gaitsim.model.probes import STANDING_POSE, place_on_ground


@pytest.fixture(scope="module")
def rigid():
    return build_model()


@pytest.fixture(scope="module")
def compliant():
    return build_model(muscle_model="compliant")


@pytest.fixture(scope="module")
def params(rigid):
    return C.ThelenParams.of_model(rigid.muscles)


def _pose_lengths(gm, pose) -> np.ndarray:
    data = mujoco.MjData(gm.model)
    place_on_ground(gm, gm.model, data, pose)
    mujoco.mj_forward(gm.model, data)
    return data.actuator_length.copy()


CROUCH = {**STANDING_POSE, "hip_flexion_r": 0.5, "knee_angle_r": -0.9, "ankle_angle_r": 0.2}


# -- curves ------------------------------------------------------------------------------------------
def test_tendon_curve_passes_thelens_points():
    """0 when slack, 0.33 at the toe end (0.6086 eps_0), 1 at eps_0, C1 at the toe end."""
    e0 = np.array([0.049, 0.1])
    toe = 99 * math.e**3 / (166 * math.e**3 - 67) * e0
    assert np.allclose(toe / e0, 0.60862, atol=1e-5)
    f, _ = C.tendon_force_length(np.array([-0.01, -0.01]), e0)
    assert np.array_equal(f, [0.0, 0.0])
    f, _ = C.tendon_force_length(toe, e0)
    assert f == pytest.approx([0.33, 0.33], abs=1e-12)
    f, _ = C.tendon_force_length(e0, e0)
    assert f == pytest.approx([1.0, 1.0], abs=1e-12)
    h = 1e-7 * e0
    left = (C.tendon_force_length(toe, e0)[0] - C.tendon_force_length(toe - h, e0)[0]) / h
    right = (C.tendon_force_length(toe + h, e0)[0] - C.tendon_force_length(toe, e0)[0]) / h
    assert left == pytest.approx(right, rel=1e-5)
    assert right == pytest.approx(0.67 / (e0 - toe), rel=1e-9)


def test_force_velocity_hand_values():
    """f_V(0) = 1, f_V(-1) = 0 (v_max), eccentric f_V = 0.95 flen where extrapolation starts."""
    af, flen = np.full(3, 0.25), np.full(3, 1.4)
    k, u0 = C.fv_constants(af, flen)
    f, _ = C.force_velocity(np.array([0.0, -1.0, u0[0]]), af, flen)
    assert f == pytest.approx([1.0, 0.0, 0.95 * 1.4], abs=1e-12)
    # Thelen's concentric hyperbola at half v_max: (1 - 0.5) / (1 + 0.5 / 0.25) = 1/6
    assert C.force_velocity(np.array([-0.5]), af[:1], flen[:1])[0] == pytest.approx([1 / 6], abs=1e-12)


def test_force_velocity_is_the_inverse_of_opensims_fibre_velocity():
    """A f_V(v(F)) = F over every branch of calcdlceN, extrapolations included."""
    n = 41
    active = np.linspace(-0.3, 1.6, n)  # active force a f_L f_V demanded by the tendon
    for a in (0.05, 0.5, 1.0):
        fal = np.full(n, 0.8)
        af, flen = np.full(n, 0.25), np.full(n, 1.4)
        v = C.thelen_fibre_velocity(np.full(n, a), fal, active * a * 0.8, af, flen)
        u = v / (0.25 + 0.75 * a)
        f, slope = C.force_velocity(u, af, flen)
        assert np.allclose(a * 0.8 * f, active * a * 0.8, atol=1e-12)
        assert np.all(slope > 0)


# -- the fibre step ----------------------------------------------------------------------------------
def test_reset_is_static_equilibrium(rigid, params):
    """After reset, tendon force = fibre force cos(alpha), and fibre force = a f_L + f_PE (no velocity)."""
    for pose in (STANDING_POSE, CROUCH):
        lengths = _pose_lengths(rigid, pose)
        for a in (0.05, 0.5, 1.0):
            mus = C.CompliantMuscles(params, 0.0025)
            mus.reset(lengths, a)
            lf = mus.fibre_length
            _, cos = C.pennation_geometry(lf, params.sin_pennation)
            fal, _ = C.active_force_length(lf, params.kshape_active)
            fpe, _ = C.passive_force_length(lf, params.kshape_passive, params.muscle_strain)
            assert np.allclose(mus.fibre_force, a * fal + fpe, atol=1e-12)
            assert np.allclose(mus.tendon_force / params.fmax, mus.fibre_force * cos, atol=1e-9)


def test_held_length_settles_to_static_equilibrium(rigid, params):
    """From a fibre 0.05 L_opt off equilibrium, 1 s at a fixed MTU length ends in the static equilibrium."""
    lengths = _pose_lengths(rigid, STANDING_POSE)
    mus = C.CompliantMuscles(params, 0.0025)
    mus.reset(lengths, 0.5)
    expected = mus.fibre_length.copy()
    mus.fibre_length += 0.05
    for _ in range(400):
        mus.update(lengths)
    assert np.abs(mus.fibre_length - expected).max() < 1e-6
    assert np.abs(mus.fibre_velocity).max() < 1e-4
    _, cos = C.pennation_geometry(mus.fibre_length, params.sin_pennation)
    assert np.allclose(mus.tendon_force / params.fmax, mus.fibre_force * cos, atol=1e-6)


def test_stiff_tendon_gives_the_rigid_tendon_force(rigid, params):
    """Tendon strain 1e-5 at F_max: force = F_max cos(alpha) (a f_L + f_PE) at the rigid fibre length, and
    MuJoCo's rigid muscle agrees where l is on the plateau, within its curve fit (active f_L max 0.052,
    docs/model.md) plus its fixed pennation (cos(alpha_opt), fibre length (L - L_s)/L_opt)."""
    stiff = dataclasses.replace(params, tendon_strain=np.full(18, 1e-5))
    data = mujoco.MjData(rigid.model)
    for pose in (STANDING_POSE, CROUCH):
        place_on_ground(rigid, rigid.model, data, pose)
        data.act[:] = 1.0
        mujoco.mj_forward(rigid.model, data)
        lengths = data.actuator_length
        mus = C.CompliantMuscles(stiff, 0.0025)
        mus.reset(lengths, 1.0)
        for _ in range(5):
            mus.update(lengths)
        along = (lengths - params.lslack) / params.lopt
        lf = np.sqrt(along**2 + params.sin_pennation**2)
        fal = np.exp(-((lf - 1) ** 2) / 0.45)
        fpe = np.where(lf > 1, (np.exp(params.kshape_passive * (lf - 1) / params.muscle_strain) - 1), 0.0) / (
            np.exp(params.kshape_passive) - 1
        )
        expected = along / lf * (fal + fpe)
        assert np.abs(mus.tendon_force / params.fmax - expected).max() < 2e-3
        plateau = (along > 0.8) & (along < 1.2)
        mujoco_force = -data.actuator_force / params.fmax
        assert np.abs(mus.tendon_force / params.fmax - mujoco_force)[plateau].max() < 0.08


def _prescribed_run(params, dt: float, seconds: float, iterations: int) -> np.ndarray:
    """Tendon force / F_max every 2.5 ms: MTU lengths swinging 0.3 L_opt from rest at 1.5-3.2 Hz,
    excitation switching 0.1 / 0.9 every 0.1 s through the activation dynamics."""
    n_out = int(round(seconds / 0.0025))
    sub = int(round(0.0025 / dt))
    base = params.lslack + params.lopt * 0.9
    omega = 2 * np.pi * (1.5 + 0.1 * np.arange(18))
    mus = C.CompliantMuscles(params, dt, iterations)
    mus.reset(base, 0.1)
    out = np.empty((n_out, 18))
    for k in range(n_out * sub):
        coarse_step = k // sub + 1  # excitation switches on the 2.5 ms grid
        excitation = np.full(18, 0.1 if (coarse_step // 40) % 2 == 0 else 0.9)
        mus.update(base + 0.15 * params.lopt * (1 - np.cos(omega * (k + 1) * dt)))
        mus.activate(excitation)
        if (k + 1) % sub == 0:
            out[(k + 1) // sub - 1] = mus.tendon_force / params.fmax
    return out


def test_step_at_2_5_ms_follows_a_fine_step(params):
    """The default step (2.5 ms, 3 Newton iterations) against 0.25 ms on the same inputs: the error of
    the implicit step at the physics rate, in F_max (measured rms 0.016; max 0.26, glut_max's stiff tendon
    just after an excitation jump, a fibre time constant below the step)."""
    coarse = _prescribed_run(params, 0.0025, 0.4, C.NEWTON_ITERATIONS)
    fine = _prescribed_run(params, 0.00025, 0.4, 4)
    err = coarse - fine
    print(f"2.5 ms vs 0.25 ms: rms {np.sqrt(np.mean(err**2)):.4f}, max {np.abs(err).max():.4f} F_max")
    assert np.sqrt(np.mean(err**2)) < 0.02
    assert np.abs(err).max() < 0.3
    assert np.abs(err[:, [6, 7, 15, 16]]).max() < 0.05  # GAS, SOL: the long, compliant tendons


def test_newton_is_converged_enough(params):
    """The default 3 iterations against 10 on the same inputs (the solver's part of the error), F_max."""
    three = _prescribed_run(params, 0.0025, 0.4, C.NEWTON_ITERATIONS)
    ten = _prescribed_run(params, 0.0025, 0.4, 10)
    err = three - ten
    print(f"3 vs 10 Newton iterations: rms {np.sqrt(np.mean(err**2)):.1e}, max {np.abs(err).max():.1e} F_max")
    assert np.sqrt(np.mean(err**2)) < 1e-3
    assert np.abs(err).max() < 0.02


# -- coupling to MuJoCo ------------------------------------------------------------------------------
def test_activation_is_mujocos_bit_for_bit(rigid, params):
    """The compliant model's activation equals the rigid model's MuJoCo ``act`` under the same excitation."""
    data = mujoco.MjData(rigid.model)
    place_on_ground(rigid, rigid.model, data, STANDING_POSE)
    mus = C.CompliantMuscles(params, rigid.model.opt.timestep)
    rng = np.random.default_rng(1)
    for _ in range(100):
        u = rng.uniform(0.0, 1.0, 18)
        data.ctrl[:] = u
        for _ in range(4):
            mujoco.mj_step(rigid.model, data)
            mus.activate(u)
        assert np.array_equal(mus.activation, data.act)


def test_force_actuator_is_a_tendon_force(rigid, compliant):
    """ctrl = tension (N) gives actuator_force = -tension and the rigid muscle's joint torques."""
    dr, dc = mujoco.MjData(rigid.model), mujoco.MjData(compliant.model)
    place_on_ground(rigid, rigid.model, dr, CROUCH)
    dr.act[:] = 0.7
    mujoco.mj_forward(rigid.model, dr)
    dc.qpos[:] = dr.qpos
    dc.ctrl[:] = -dr.actuator_force
    mujoco.mj_forward(compliant.model, dc)
    assert np.all(dc.ctrl > 0)
    assert np.allclose(dc.actuator_force, dr.actuator_force, rtol=0, atol=1e-9)
    assert np.allclose(dc.qfrc_actuator, dr.qfrc_actuator, rtol=1e-12, atol=1e-9)


def test_compliant_mjcf_differs_only_in_actuators(rigid, compliant):
    def without_actuators(text: str) -> str:
        return text[: text.index("<actuator>")] + text[text.index("</actuator>") :]

    assert without_actuators(rigid.mjcf) == without_actuators(compliant.mjcf)
    assert rigid.mjcf != compliant.mjcf
    assert (compliant.model.nu, compliant.model.na) == (18, 0)
    assert compliant.muscle_model == "compliant" and rigid.muscle_model == "rigid"


def test_unknown_muscle_model_is_rejected():
    with pytest.raises(ConfigError, match="muscle model"):
        build_model(muscle_model="hill")


def test_for_model_needs_the_compliant_build(rigid, compliant):
    with pytest.raises(ValueError, match="compliant"):
        C.CompliantMuscles.for_model(rigid)
    assert C.CompliantMuscles.for_model(compliant).dt == compliant.model.opt.timestep


def test_step_is_deterministic(compliant):
    """Same inputs, same state bit for bit (the optimizer relies on it)."""
    runs = []
    for _ in range(2):
        data = mujoco.MjData(compliant.model)
        place_on_ground(compliant, compliant.model, data, STANDING_POSE)
        mujoco.mj_forward(compliant.model, data)
        mus = C.CompliantMuscles.for_model(compliant)
        mus.reset(data.actuator_length, 0.0)
        rng = np.random.default_rng(7)
        for _ in range(50):
            C.step(compliant.model, data, mus, rng.uniform(0, 1, 18), 4)
        runs.append(np.concatenate([data.qpos, data.qvel, mus.fibre_length, mus.tendon_force]))
    assert np.array_equal(runs[0], runs[1])


# -- the compiled kernel -----------------------------------------------------------------------------
def _random_pair(params, rng, iterations):
    """Two muscle sets in one random state (MTU lengths, activations, fibres off equilibrium, phi)."""
    pair = [C.CompliantMuscles(params, 0.0025, iterations) for _ in range(2)]
    mtu = params.lslack * (1 + rng.uniform(-0.05, 0.08, 18)) + params.lopt * rng.uniform(0.4, 1.5, 18)
    activation = rng.uniform(0.0, 1.0, 18)
    offset, phi = rng.uniform(-0.05, 0.05, 18), rng.uniform(-0.2, 1.4, 18)
    for mus in pair:
        mus.reset(mtu, activation)
        mus.fibre_length[:] += offset
        mus._phi[:] = phi
    return pair, mtu + params.lopt * rng.uniform(-0.03, 0.03, 18)


def test_kernel_equals_the_numpy_reference(params):
    """The compiled step (numba) against update_reference / activate_reference on random states: equal to
    rounding (1e-12 relative), activation bit for bit."""
    if C.CompliantMuscles(params, 0.0025).kernel is None:
        pytest.skip("numba not installed: the numpy reference is the implementation")
    rng = np.random.default_rng(3)
    worst = 0.0
    for trial in range(200):
        (fast, ref), mtu = _random_pair(params, rng, 1 + trial % 5)
        out = np.zeros(18)
        assert fast.update(mtu, out) is fast.tendon_force
        ref.update_reference(mtu)
        assert np.array_equal(out, fast.tendon_force)
        excitation = rng.uniform(0.0, 1.0, 18)
        fast.activate(excitation)
        ref.activate_reference(excitation)
        assert np.array_equal(fast.activation, ref.activation)
        worst = max(worst, (np.abs(fast._state - ref._state) / np.maximum(1.0, np.abs(ref._state))).max())
    assert worst < 1e-12
    (fast, ref), _ = _random_pair(params, rng, 3)
    nan_mtu = np.full(18, np.nan)  # non-finite input gives a non-finite force (Episode's fall reason)
    assert np.isnan(fast.update(nan_mtu)).all() and np.isnan(ref.update_reference(nan_mtu)).all()


def test_numpy_fallback_steps_like_the_kernel(compliant):
    """Without the kernel (numba missing) step() runs the reference and gives the same walk to rounding."""
    runs = []
    for use_kernel in (True, False):
        data = mujoco.MjData(compliant.model)
        place_on_ground(compliant, compliant.model, data, STANDING_POSE)
        mujoco.mj_forward(compliant.model, data)
        mus = C.CompliantMuscles.for_model(compliant)
        if not use_kernel:
            mus.kernel = None
        mus.reset(data.actuator_length, 0.0)
        rng = np.random.default_rng(7)
        for _ in range(20):
            C.step(compliant.model, data, mus, rng.uniform(0, 1, 18), 4)
        assert np.array_equal(data.ctrl, mus.tendon_force)
        runs.append(
            np.concatenate([data.qpos, data.qvel, mus.fibre_length, mus.tendon_force / mus.params.fmax])
        )
    assert np.allclose(runs[0], runs[1], rtol=0, atol=1e-9)
