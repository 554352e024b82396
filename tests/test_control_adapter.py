"""SensorAdapter on the real MuJoCo model: every sign of the observation mapping checked against geometry.

The expectations come from where bodies end up (mj_kinematics), finite differences of the state, and
the physics of the reflex laws -- not from the mapping formulas themselves.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from gaitsim.control import CONTROL_PARAMS, ReflexController, SensorAdapter, muscle_index
from gaitsim.model import build_model

R, L = 0, 1


@pytest.fixture(scope="module")
def gm():
    return build_model()


@pytest.fixture(scope="module")
def adapter(gm):
    return SensorAdapter(gm)


def posed(gm, ground: bool = False, **coords: float) -> mujoco.MjData:
    """Data at the given OpenSim coordinate values; ``ground``: lowest foot point 1 mm into the floor."""
    d = mujoco.MjData(gm.model)
    d.qpos[gm.qpos_adr["pelvis_ty"]] = 1.0
    for name, v in coords.items():
        d.qpos[gm.qpos_adr[name]] = v
    mujoco.mj_kinematics(gm.model, d)
    if ground:
        d.qpos[gm.qpos_adr["pelvis_ty"]] -= gm.foot_lowest_point(d) + 0.001
    mujoco.mj_forward(gm.model, d)
    return d


def xpos(gm, d, body: str) -> np.ndarray:
    return d.xpos[gm.model.body(body).id]


def xipos(gm, d, body: str) -> np.ndarray:
    return d.xipos[gm.model.body(body).id]


def test_rejects_a_model_with_other_muscles(gm):
    class Fake:
        muscles = gm.muscles[::-1]

    with pytest.raises(ValueError, match="actuator order"):
        SensorAdapter(Fake())


def test_neutral_pose_reads_as_standing_straight(gm, adapter):
    o = adapter.read(posed(gm))
    assert o.theta == 0.0
    assert o.phi_hip == [math.pi, math.pi] and o.phi_knee == [math.pi, math.pi]
    assert o.phi_ankle == [math.pi / 2, math.pi / 2]
    assert o.load == [0.0, 0.0]  # in the air


def test_theta_positive_is_forward_lean(gm, adapter):
    d = posed(gm, pelvis_tilt=-0.2)  # OpenSim: negative tilt is anterior
    o = adapter.read(d)
    assert o.theta == pytest.approx(0.2)
    # the upper-body centre of mass (torso is fused into the pelvis) moves ahead of the pelvis origin
    lean = xipos(gm, d, "pelvis")[0] - xpos(gm, d, "pelvis")[0]
    upright = xipos(gm, posed(gm), "pelvis")[0] - xpos(gm, posed(gm), "pelvis")[0]
    assert lean > upright + 0.05


def test_leg_angle_matches_the_hip_ankle_line(gm, adapter):
    # alpha = phi_hip - phi_knee/2 is the hip-ankle line angle from the forward horizontal (pelvis level)
    for hip, knee in ((0.0, 0.0), (0.4, -0.3), (-0.3, -0.8), (0.6, -1.2)):
        d = posed(gm, hip_flexion_r=hip, knee_angle_r=knee)
        o = adapter.read(d)
        line = xpos(gm, d, "foot_r") - xpos(gm, d, "femur_r")
        geometric = math.atan2(-line[1], line[0])  # angle of the downward leg from +x
        assert o.leg_angle(R) == pytest.approx(geometric, abs=math.radians(3.0))
    # hip flexion puts the foot ahead: alpha below 90 deg
    assert adapter.read(posed(gm, hip_flexion_r=0.4)).leg_angle(R) < math.pi / 2


def test_knee_flexion_lowers_phi_knee_and_moves_the_ankle_back(gm, adapter):
    d = posed(gm, knee_angle_l=-0.8)  # OpenSim: negative knee angle is flexion
    o = adapter.read(d)
    assert o.phi_knee[L] == pytest.approx(math.pi - 0.8)
    assert xpos(gm, d, "foot_l")[0] < xpos(gm, d, "tibia_l")[0] - 0.2


def test_plantarflexion_raises_phi_ankle_and_lowers_the_forefoot(gm, adapter):
    d = posed(gm, ankle_angle_r=-0.3)  # OpenSim: negative ankle angle is plantarflexion
    o = adapter.read(d)
    assert o.phi_ankle[R] == pytest.approx(math.pi / 2 + 0.3)
    rise = xipos(gm, d, "foot_r")[1] - xpos(gm, d, "foot_r")[1]
    neutral = posed(gm)
    assert rise < xipos(gm, neutral, "foot_r")[1] - xpos(gm, neutral, "foot_r")[1]


def test_rates_are_time_derivatives_of_the_angles(gm, adapter):
    rng = np.random.default_rng(3)
    d = posed(gm, hip_flexion_r=0.3, knee_angle_r=-0.5, ankle_angle_l=0.1, pelvis_tilt=-0.1)
    d.qvel[:] = rng.normal(0.0, 1.0, gm.model.nv)
    mujoco.mj_forward(gm.model, d)
    before = adapter.read(d)
    h = 1e-6
    d2 = mujoco.MjData(gm.model)
    d2.qpos[:] = d.qpos
    mujoco.mj_integratePos(gm.model, d2.qpos, d.qvel, h)
    mujoco.mj_forward(gm.model, d2)
    after = adapter.read(d2)
    assert before.dtheta == pytest.approx((after.theta - before.theta) / h, rel=1e-4)
    for leg in (R, L):
        for angle, rate in (("phi_hip", "dphi_hip"), ("phi_knee", "dphi_knee"), ("phi_ankle", "dphi_ankle")):
            fd = (getattr(after, angle)[leg] - getattr(before, angle)[leg]) / h
            assert getattr(before, rate)[leg] == pytest.approx(fd, rel=1e-4, abs=1e-6)
    dx = (xpos(gm, d2, "pelvis")[0] - xpos(gm, d, "pelvis")[0]) / h
    assert before.forward_velocity == pytest.approx(dx, rel=1e-4)


def test_muscle_lengths_velocities_and_forces_have_physical_signs(gm, adapter):
    neutral = adapter.read(posed(gm))
    flexed = adapter.read(posed(gm, hip_flexion_r=0.5, knee_angle_r=-0.8, ankle_angle_r=0.3))
    for name in ("glut_max", "vasti", "soleus"):  # hip, knee extensors and plantarflexor stretch
        k = muscle_index(name, R)
        assert flexed.muscle_length[k] > neutral.muscle_length[k] + 0.05
    k = muscle_index("iliopsoas", R)
    assert flexed.muscle_length[k] < neutral.muscle_length[k]
    # velocity: flexing the knee lengthens the vasti -> positive
    d = posed(gm, knee_angle_r=-0.5)
    d.qvel[gm.qvel_adr["knee_angle_r"]] = -1.0
    mujoco.mj_forward(gm.model, d)
    assert adapter.read(d).muscle_velocity[muscle_index("vasti", R)] > 0.1
    # force: fully active muscle near optimal length, at rest -> about 1 Fmax of fibre force
    d = posed(gm)
    d.act[:] = 1.0
    mujoco.mj_forward(gm.model, d)
    o = adapter.read(d)
    near_opt = np.abs(o.muscle_length - 1.0) < 0.1
    assert near_opt.sum() >= 4
    assert np.all((o.muscle_force[near_opt] > 0.8) & (o.muscle_force[near_opt] < 1.2))


def test_load_is_vertical_force_per_body_weight_and_marks_contact(gm, adapter):
    # left hip and knee flexed: only the right foot reaches the floor
    d = posed(gm, ground=True, hip_flexion_l=0.6, knee_angle_l=-0.9)
    o = adapter.read(d)
    assert o.contact(R) and not o.contact(L)
    assert o.load[L] == 0.0
    assert o.load[R] == pytest.approx(gm.foot_grf(d)[0, 1] / gm.body_weight)


def reflex_on_ground(gm, adapter, pelvis_tilt: float = 0.0, **coords):
    """Right foot on the floor, left lifted; hip angles compensate the pelvis tilt so that only the
    upper body leans and the legs keep their place in the world (thigh angle = hip flexion + tilt)."""
    legs = {"hip_flexion_r": -pelvis_tilt, "hip_flexion_l": 0.6 - pelvis_tilt, "knee_angle_l": -0.9}
    d = posed(gm, ground=True, pelvis_tilt=pelvis_tilt, **(legs | coords))
    o = adapter.read(d)
    o.load[R] = max(o.load[R], 1.0)  # full weight on the stance leg, whatever the static contact gives
    ctrl = ReflexController(np.ones(len(CONTROL_PARAMS)))
    ctrl.reset(o)
    u = ctrl.step(o)
    assert ctrl.phase == ("stance", "swing")
    return o, u


def test_forward_lean_on_the_ground_drives_stance_hip_extensors(gm, adapter):
    _, upright = reflex_on_ground(gm, adapter, pelvis_tilt=0.0)
    _, leaning = reflex_on_ground(gm, adapter, pelvis_tilt=-0.4)
    for name in ("glut_max", "hamstrings"):
        assert leaning[muscle_index(name, R)] > upright[muscle_index(name, R)] + 0.1
    assert leaning[muscle_index("iliopsoas", R)] <= upright[muscle_index("iliopsoas", R)]


def test_backward_lean_on_the_ground_drives_stance_hip_flexors(gm, adapter):
    _, upright = reflex_on_ground(gm, adapter, pelvis_tilt=-math.radians(10))  # at theta_tgt
    _, back = reflex_on_ground(gm, adapter, pelvis_tilt=0.3)
    assert back[muscle_index("iliopsoas", R)] > upright[muscle_index("iliopsoas", R)] + 0.1


def test_plantarflexed_swing_foot_excites_tibialis(gm, adapter):
    _, neutral = reflex_on_ground(gm, adapter)
    _, dropped = reflex_on_ground(gm, adapter, ankle_angle_l=-0.4)
    assert dropped[muscle_index("tib_ant", L)] > neutral[muscle_index("tib_ant", L)] + 0.1


def test_closed_loop_runs_finite_and_in_bounds(gm, adapter):
    d = posed(gm, ground=True, hip_flexion_l=0.3, knee_angle_l=-0.5)
    ctrl = ReflexController(np.ones(len(CONTROL_PARAMS)), delays=True)
    ctrl.reset(adapter.read(d))
    per_control = round(0.01 / gm.model.opt.timestep)
    before = ctrl.phase
    for _ in range(30):  # 0.3 s
        o = adapter.read(d)
        u = ctrl.step(o)
        assert np.all(np.isfinite(u)) and u.min() >= 0.01 and u.max() <= 1.0
        for leg in (R, L):
            # a swing leg enters stance exactly when its foot is loaded
            if before[leg] == "swing":
                assert (ctrl.phase[leg] == "stance") == o.contact(leg)
        before = ctrl.phase
        d.ctrl[:] = u
        for _ in range(per_control):
            mujoco.mj_step(gm.model, d)
    assert d.time == pytest.approx(0.3)
    assert sum(w.number for w in d.warning) == 0  # MuJoCo resets the state silently on instability


# osim-rl's 2D initial pose (reference_data/controller/osim-rl_init_pose_2D.txt) as OpenSim coordinates:
# osim-rl sets pelvis_tilt = -trunk_lean, hip_flexion = -hip_flex, knee_angle = knee_extend,
# ankle_angle = -ankle_flex.
OSIM_RL_POSE = {
    "pelvis_tilt": -0.2012303881285583,
    "hip_flexion_r": 0.6952390849304798,
    "knee_angle_r": -0.3231075259785814,
    "ankle_angle_r": -0.1709011708233401,
    "hip_flexion_l": 0.05282323914341899,
    "knee_angle_l": -0.8041966456860847,
    "ankle_angle_l": 0.1745329251994329,
}


@pytest.mark.parametrize("mirror", [False, True])
def test_airborne_start_puts_the_leg_with_the_lower_ankle_in_stance(gm, adapter, mirror):
    pose = dict(OSIM_RL_POSE)
    if mirror:
        for j in ("hip_flexion", "knee_angle", "ankle_angle"):
            pose[f"{j}_r"], pose[f"{j}_l"] = pose[f"{j}_l"], pose[f"{j}_r"]
    d = posed(gm, **pose)  # pelvis 1 m up: both feet in the air
    o = adapter.read(d)
    assert o.load == [0.0, 0.0]
    lower = R if xpos(gm, d, "foot_r")[1] < xpos(gm, d, "foot_l")[1] else L
    assert lower == (L if mirror else R)  # osim-rl starts this pose with the right leg in stance
    ctrl = ReflexController(np.ones(len(CONTROL_PARAMS)))
    ctrl.reset(o)
    assert ctrl.phase[lower] == "stance" and ctrl.phase[1 - lower] == "swing"
