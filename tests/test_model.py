"""The model's contract: names and order, mass, muscle parameters and normalization, weakness."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from gaitsim.errors import ConfigError
from gaitsim.model import COORDINATES, MUSCLE_NAMES, build_model, parse_weakness
from gaitsim.model.muscle_curves import (
    mujoco_active_length,
    mujoco_force_velocity,
    mujoco_passive_length,
    thelen_active_length,
)
from gaitsim.model.probes import STANDING_POSE, place_on_ground

# Read by hand from gait9dof18musc.osim: sum of <mass> of all 13 bodies (kg).
OSIM_TOTAL_MASS = 11.777 + 2 * (9.3014 + 3.7075 + 0.1 + 1.25 + 0.2166) + 34.2366 + 4.5
# By hand from the .osim, soleus: max_isometric_force, optimal_fiber_length, tendon_slack_length, pennation.
SOLEUS = (7924.996721, 0.044, 0.244, 0.43633231)


@pytest.fixture(scope="module")
def gm():
    return build_model()


def test_compiles_with_nine_dof_and_eighteen_muscles(gm):
    assert (gm.model.nq, gm.model.nv, gm.model.nu) == (9, 9, 18)
    assert gm.model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST


def test_actuator_order_is_the_contract(gm):
    expected = [
        f"{m}_{s}"
        for s in "rl"
        for m in (
            "iliopsoas",
            "glut_max",
            "hamstrings",
            "rect_fem",
            "vasti",
            "bifemsh",
            "gastroc",
            "soleus",
            "tib_ant",
        )
    ]
    assert list(MUSCLE_NAMES) == expected
    assert [gm.model.actuator(i).name for i in range(gm.model.nu)] == expected
    assert [m.name for m in gm.muscles] == expected


def test_coordinates_are_joints_with_addresses(gm):
    # the model's own joints, in qpos order: nine planar coordinates, pelvis first, then right and left leg
    assert COORDINATES == tuple(gm.model.joint(i).name for i in range(gm.model.njnt))
    assert COORDINATES[:3] == ("pelvis_tx", "pelvis_ty", "pelvis_tilt")
    assert [c.replace("_r", "_l") for c in COORDINATES[3:6]] == list(COORDINATES[6:])
    for name in COORDINATES:
        joint = gm.model.joint(name)
        assert gm.qpos_adr[name] == gm.model.jnt_qposadr[joint.id]
        assert gm.qvel_adr[name] == gm.model.jnt_dofadr[joint.id]


def test_total_mass_and_weight_match_the_osim(gm):
    assert gm.body_mass == pytest.approx(OSIM_TOTAL_MASS, abs=1e-9)
    assert gm.body_weight == pytest.approx(OSIM_TOTAL_MASS * 9.80665, rel=1e-12)


def test_muscle_parameters_come_from_the_osim(gm):
    soleus = gm.muscles[MUSCLE_NAMES.index("soleus_l")]
    assert (soleus.fmax, soleus.lopt, soleus.lslack, soleus.pennation) == pytest.approx(SOLEUS)
    assert soleus.fmax_nominal == soleus.fmax
    assert soleus.vmax == 15.0


def test_gravity_is_minus_y(gm):
    np.testing.assert_allclose(gm.model.opt.gravity, [0.0, -9.80665, 0.0])


def test_qpos_is_the_opensim_pelvis_height(gm):
    """pelvis_ty is the pelvis origin height: the hip centre sits 0.0661 m below it (.osim hip offset)."""
    data = mujoco.MjData(gm.model)
    data.qpos[gm.qpos_adr["pelvis_ty"]] = 0.91
    mujoco.mj_kinematics(gm.model, data)
    assert data.xpos[gm.model.body("pelvis").id][1] == pytest.approx(0.91)
    assert data.xpos[gm.model.body("femur_r").id][1] == pytest.approx(0.91 - 0.0661)
    assert data.xpos[gm.model.body("femur_r").id][2] == pytest.approx(0.0835)


def test_normalized_fibre_length_is_the_contract(gm):
    """At full activation and zero velocity, force = -Fmax cos(pennation) (FL + FP) of (L - Lslack)/Lopt."""
    model = gm.model
    data = mujoco.MjData(model)
    place_on_ground(gm, model, data, STANDING_POSE, 0.2)
    data.qpos[gm.qpos_adr["knee_angle_r"]] = -0.8
    data.act[:] = 1.0
    mujoco.mj_forward(model, data)
    for i, spec in enumerate(gm.muscles):
        lnorm = (data.actuator_length[i] - spec.lslack) / spec.lopt
        active = mujoco_active_length(np.array([lnorm]), *model.actuator_gainprm[i, 4:6])[0]
        passive = mujoco_passive_length(
            np.array([lnorm]), model.actuator_biasprm[i, 5], model.actuator_biasprm[i, 7]
        )[0]
        velocity = mujoco_force_velocity(
            np.array([data.actuator_velocity[i] / (spec.lopt * model.actuator_gainprm[i, 6])]),
            model.actuator_gainprm[i, 8],
        )[0]
        expected = spec.fmax * math.cos(spec.pennation) * (active * velocity + passive)
        assert -data.actuator_force[i] == pytest.approx(expected, rel=1e-9), spec.name


def test_curve_formulas_match_mujoco_itself(gm):
    """The numpy curves used for fitting are MuJoCo's own (mju_muscleGain / mju_muscleBias)."""
    model = gm.model
    i = MUSCLE_NAMES.index("gastroc_r")
    gain, bias = model.actuator_gainprm[i, :9].copy(), model.actuator_biasprm[i, :9].copy()
    lr, acc0, force = model.actuator_lengthrange[i], model.actuator_acc0[i], gain[2]
    lopt = gm.muscles[i].lopt
    for lnorm in (0.2, 0.7, 1.0, 1.3, 1.7, 2.1):
        length = gm.muscles[i].lslack + lnorm * lopt
        for vnorm in (-0.8, -0.2, 0.0, 0.3):
            vel = vnorm * lopt * gain[6]
            expected = (
                mujoco_active_length(np.array([lnorm]), gain[4], gain[5])[0]
                * mujoco_force_velocity(np.array([vnorm]), gain[8])[0]
            )
            assert -mujoco.mju_muscleGain(length, vel, lr, acc0, gain) / force == pytest.approx(
                expected, abs=1e-12
            )
        expected_passive = mujoco_passive_length(np.array([lnorm]), bias[5], bias[7])[0]
        assert -mujoco.mju_muscleBias(length, lr, acc0, bias) / force == pytest.approx(
            expected_passive, abs=1e-12
        )


def test_active_force_length_is_close_to_thelen(gm):
    lengths = np.linspace(0.5, 1.5, 101)
    gain = gm.model.actuator_gainprm[0]
    error = mujoco_active_length(lengths, gain[4], gain[5]) - thelen_active_length(lengths)
    assert np.sqrt(np.mean(error**2)) < 0.05
    assert np.max(np.abs(error)) < 0.1


def test_activation_time_constants(gm):
    np.testing.assert_allclose(gm.model.actuator_dynprm[:, :2], [[0.01, 0.04]] * 18)


def test_weakness_scales_fmax_of_both_legs(gm):
    weak = build_model({"SOL": 0.6, "gastroc_l": 0.8})
    by_name = {m.name: m for m in weak.muscles}
    assert by_name["soleus_r"].fmax == pytest.approx(0.6 * SOLEUS[0])
    assert by_name["soleus_l"].fmax == pytest.approx(0.6 * SOLEUS[0])
    assert by_name["soleus_r"].fmax_nominal == pytest.approx(SOLEUS[0])
    assert by_name["gastroc_l"].fmax == pytest.approx(0.8 * by_name["gastroc_r"].fmax)
    i = MUSCLE_NAMES.index("soleus_r")
    assert weak.model.actuator_gainprm[i, 2] == pytest.approx(0.6 * gm.model.actuator_gainprm[i, 2])
    assert weak.model.actuator_biasprm[i, 2] == pytest.approx(0.6 * gm.model.actuator_biasprm[i, 2])
    assert by_name["vasti_r"].fmax == by_name["vasti_r"].fmax_nominal


def test_parse_weakness_forms():
    assert parse_weakness(["SOL=0.6", "gastroc_l=0.8"]) == {
        "soleus_r": 0.6,
        "soleus_l": 0.6,
        "gastroc_l": 0.8,
    }
    assert parse_weakness(["ilpso=1"]) == {"iliopsoas_r": 1.0, "iliopsoas_l": 1.0}
    assert parse_weakness([]) == {}


@pytest.mark.parametrize(
    "item", ["FOO=0.5", "soleus=0.5", "SOL=0", "SOL=1.2", "SOL=-1", "SOL=abc", "SOL", "=0.5"]
)
def test_parse_weakness_rejects_bad_items_in_one_line_listing_names(item):
    with pytest.raises(ConfigError) as err:
        parse_weakness([item])
    message = str(err.value)
    assert "\n" not in message
    if "FOO" in item or "soleus=" in item:
        assert "soleus_r" in message and "SOL" in message


def test_build_model_rejects_bad_weakness_and_timestep():
    with pytest.raises(ConfigError):
        build_model({"soleus_r": 1.5})
    with pytest.raises(ConfigError):
        build_model({"nope": 0.5})
    with pytest.raises(ConfigError):
        build_model(timestep=0.0)


def test_timestep_option(gm):
    assert build_model(timestep=0.002).model.opt.timestep == 0.002
    assert 0.001 <= gm.model.opt.timestep <= 0.005


def test_each_call_returns_an_independent_model():
    a, b = build_model(), build_model()
    a.model.opt.timestep = 0.001
    assert b.model.opt.timestep != 0.001
