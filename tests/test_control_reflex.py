"""Reflex laws on synthetic observations, one pathway at a time, against values worked out by hand.

Every expected number below is written from the law in docs/controller.md with the physical scaling of
osim-rl (e.g. GLU_3_PG = 2.0 * p per rad), not read back from the controller.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitsim.control import CONTROL_PARAMS, LEG_MUSCLES, Observation, ReflexController, muscle_index

D = math.radians
PI = math.pi
TARGETS = ("theta_tgt", "c0", "cv", "alpha_delta", "knee_sw_tgt", "knee_tgt", "knee_off_st", "ankle_tgt")
R, L = 0, 1


def params(**values: float) -> np.ndarray:
    """Targets at nominal (p = 1), every gain 0, then ``values`` (normalized)."""
    p = np.array([1.0 if n in TARGETS else 0.0 for n in CONTROL_PARAMS.names])
    for name, v in values.items():
        p[CONTROL_PARAMS.index(name)] = v
    return p


def obs(**fields) -> Observation:
    o = Observation()
    forces = fields.pop("force", {})
    for k, v in fields.items():
        setattr(o, k, list(v) if isinstance(v, tuple) else v)
    for (name, leg), f in forces.items():
        o.muscle_force[muscle_index(name, leg)] = f
    return o


def excitation(u: np.ndarray, name: str, leg: int) -> float:
    return float(u[muscle_index(name, leg)])


def others_silent(u: np.ndarray, *active: tuple[str, int]) -> bool:
    keep = {muscle_index(n, leg) for n, leg in active}
    return all(u[k] == 0.01 for k in range(18) if k not in keep)


def run(p: np.ndarray, first: Observation, *then: Observation, **kw) -> tuple[ReflexController, np.ndarray]:
    ctrl = ReflexController(p, **kw)
    ctrl.reset(first)
    u = ctrl.step(first)
    for o in then:
        u = ctrl.step(o)
    return ctrl, u


# ------------------------------------------------------------------------------------------ basics
def test_output_order_is_right_then_left_in_leg_muscle_order():
    assert LEG_MUSCLES == (
        "iliopsoas", "glut_max", "hamstrings", "rect_fem", "vasti", "bifemsh", "gastroc", "soleus", "tib_ant",
    )  # fmt: skip
    assert muscle_index("iliopsoas", R) == 0
    assert muscle_index("tib_ant", R) == 8
    assert muscle_index("soleus", L) == 16


def test_all_gains_zero_gives_baseline_everywhere():
    _, u = run(params(), obs(load=(1.0, 0.0), theta=0.4, force={("soleus", R): 0.9}))
    assert u.shape == (18,)
    assert np.all(u == 0.01)


@pytest.mark.parametrize("bad", [np.ones(36), np.ones((37, 1)), np.full(37, np.nan)])
def test_rejects_bad_params(bad):
    with pytest.raises(ValueError, match="params"):
        ReflexController(bad)


# ------------------------------------------------------------------- stance: trunk balance (M3)
def test_glu_trunk_balance_in_stance_extends_hip_when_leaning_forward():
    # stance right (load 0.8), theta 0.3 rad forward, dtheta 0.5 rad/s; theta_tgt = 10 deg
    o = obs(load=(0.8, 0.0), theta=0.3, dtheta=0.5)
    _, u = run(params(GLU_3_PG=1.0, GLU_3_DG=1.0), o)
    expected = 0.01 + 0.8 * (2.0 * (0.3 - D(10)) + 0.5 * 0.5)
    assert excitation(u, "glut_max", R) == pytest.approx(expected, rel=1e-12)
    assert others_silent(u, ("glut_max", R))  # the swing leg gets no trunk balance


def test_hamstrings_copy_a_fraction_of_glu_trunk_balance():
    o = obs(load=(1.0, 0.0), theta=0.2)
    _, u = run(params(GLU_3_PG=1.0, HAM_3_GLU=0.5), o)
    glu_3 = 2.0 * (0.2 - D(10))
    assert excitation(u, "glut_max", R) == pytest.approx(0.01 + glu_3)
    assert excitation(u, "hamstrings", R) == pytest.approx(0.01 + 0.5 * glu_3)


def test_hfl_trunk_balance_acts_when_leaning_back():
    o = obs(load=(1.0, 0.0), theta=-0.1, dtheta=-0.2)
    _, u = run(params(HFL_3_PG=1.0, HFL_3_DG=1.0, GLU_3_PG=1.0), o)
    assert excitation(u, "iliopsoas", R) == pytest.approx(0.01 + 2.0 * (0.1 + D(10)) + 1.0 * 0.2)
    assert excitation(u, "glut_max", R) == 0.01  # max(., 0) silences the antagonist


# ------------------------------------------------------------ swing: leg placement (M6) and hold (M10)
def swing_left(**fields) -> Observation:
    """Right foot loaded, left unloaded -> left leg in swing (knee extended: stays in flex_knee)."""
    return obs(load=(1.0, 0.0), **fields)


def test_glu_places_swing_leg_when_it_is_ahead_of_target():
    # left hip flexed 0.3 rad, knee straight: alpha = pi - 0.3 - pi/2; target c0 = 75 deg (v = 0, theta = 0)
    o = swing_left(phi_hip=(PI, PI - 0.3), dphi_hip=(0.0, -0.4))
    _, u = run(params(GLU_6_PG=1.0, GLU_6_DG=1.0, HFL_6_PG=1.0), o)
    e_alpha = (PI / 2 - 0.3) - D(75)
    dalpha = -0.4
    assert excitation(u, "glut_max", L) == pytest.approx(0.01 + (-1.0 * e_alpha - 0.1 * dalpha))
    assert excitation(u, "iliopsoas", L) == 0.01


def test_leg_placement_target_moves_with_speed_and_pitch():
    # alpha_tgt = c0 - cv*v - theta: 75 deg - 2 deg/(m/s)*1.5 m/s - 0.05 rad; HFL pulls a trailing leg forward
    o = swing_left(phi_hip=(PI, PI + 0.2), forward_velocity=1.5, theta=0.05)
    _, u = run(params(HFL_6_PG=0.5), o)
    alpha_tgt = D(75) - D(2) * 1.5 - 0.05
    assert excitation(u, "iliopsoas", L) == pytest.approx(0.01 + 0.5 * ((PI / 2 + 0.2) - alpha_tgt))


# ------------------------------------------------------------------- stance: knee and ankle (M1, M2)
def test_vasti_force_feedback_and_hyperextension_inhibition():
    # straight knee (180 deg) is 5 deg beyond knee_off_st = 175 deg
    o = obs(load=(1.0, 0.0), force={("vasti", R): 0.5})
    _, u = run(params(VAS_1_FG=1.0, VAS_2_PG=1.0), o)
    assert excitation(u, "vasti", R) == pytest.approx(0.01 + 0.5 - 2.0 * D(5))
    o.phi_knee = [PI - 0.3, PI]  # flexed knee: no inhibition
    _, u = run(params(VAS_1_FG=1.0, VAS_2_PG=1.0), o)
    assert excitation(u, "vasti", R) == pytest.approx(0.51)


def test_bfsh_guards_stance_knee_against_hyperextension():
    o = obs(load=(1.0, 0.0))
    _, u = run(params(BFSH_2_PG=1.0), o)
    assert excitation(u, "bifemsh", R) == pytest.approx(0.01 + 2.0 * D(5))
    assert others_silent(u, ("bifemsh", R))


def test_rf_gas_sol_force_feedback_only_in_stance():
    f = {("rect_fem", R): 0.3, ("gastroc", R): 0.4, ("soleus", R): 0.5}
    f.update({(m, L): 0.6 for m in ("rect_fem", "gastroc", "soleus")})
    _, u = run(params(RF_1_FG=1.0, GAS_2_FG=1.0, SOL_1_FG=1.0), obs(load=(1.0, 0.0), force=f))
    assert excitation(u, "rect_fem", R) == pytest.approx(0.01 + 0.3 * 0.3)
    assert excitation(u, "gastroc", R) == pytest.approx(0.01 + 1.2 * 0.4)
    assert excitation(u, "soleus", R) == pytest.approx(0.01 + 1.2 * 0.5)
    assert others_silent(u, ("rect_fem", R), ("gastroc", R), ("soleus", R))


def test_tibialis_lifts_a_plantarflexed_foot_and_soleus_inhibits_it_in_stance():
    # phi_ankle = 100 deg (10 deg plantarflexion), ankle_tgt = 80 deg
    o = obs(load=(1.0, 0.0), phi_ankle=(D(100), D(100)), force={("soleus", R): 0.5})
    _, u = run(params(TA_5_PG=1.0, SOL_1_FG=1.0, TA_5_G_SOL=1.0), o)
    ta_5 = 2.0 * D(20)
    assert excitation(u, "tib_ant", L) == pytest.approx(0.01 + ta_5)  # swing leg: no inhibition
    assert excitation(u, "tib_ant", R) == pytest.approx(0.01 + ta_5 - 0.5 * 1.2 * 0.5)


# ------------------------------------------------------------------- state machine
def test_reset_takes_phases_from_foot_contact():
    ctrl = ReflexController(params())
    ctrl.reset(obs(load=(0.0, 0.5)))
    assert ctrl.phase == ("swing", "stance")
    ctrl.reset(obs(load=(0.3, 0.5)))
    assert ctrl.phase == ("stance", "stance")


def test_reset_in_the_air_puts_the_lower_foot_in_stance():
    ctrl = ReflexController(params())
    # left knee flexed 50 deg (a swing leg), right nearly straight
    ctrl.reset(obs(load=(0.0, 0.0), phi_knee=(PI - 0.1, PI - 0.9)))
    assert ctrl.phase == ("stance", "swing")
    # both knees straight; right leg swung 0.5 rad forward reaches less far down than the vertical left
    ctrl.reset(obs(load=(0.0, 0.0), phi_hip=(PI - 0.5, PI)))
    assert ctrl.phase == ("swing", "stance")
    # same legs, but the pelvis pitched 0.5 rad forward brings the right leg vertical and the left behind
    ctrl.reset(obs(load=(0.0, 0.0), phi_hip=(PI - 0.5, PI), theta=0.5))
    assert ctrl.phase == ("stance", "swing")


def test_stance_and_swing_switch_on_contact_edges_with_threshold_01():
    ctrl = ReflexController(params())
    ctrl.reset(obs(load=(1.0, 0.0)))
    ctrl.step(obs(load=(1.0, 0.1)))  # 0.1 is not contact (strictly greater)
    assert ctrl.phase == ("stance", "swing")
    ctrl.step(obs(load=(0.9, 0.11)))  # left touches down
    assert ctrl.phase == ("stance", "stance")
    ctrl.step(obs(load=(0.05, 0.9)))  # right lifts off
    assert ctrl.phase == ("swing", "stance")
    assert ctrl.legs[R].flex_knee and not ctrl.legs[R].hold_knee


def test_double_support_swings_the_leg_further_behind_and_unloads_its_knee_gate():
    # both loaded; right leg behind (hip extended) -> right is chosen to swing; its VAS force feedback
    # is scaled by (1 - contralateral load); BFSH_7 gets the contralateral load.
    o = obs(
        load=(0.4, 0.7),
        phi_hip=(PI + 0.3, PI - 0.2),
        dphi_hip=(-0.5, 0.0),
        force={("vasti", R): 0.5, ("vasti", L): 0.5},
    )
    ctrl, u = run(params(VAS_1_FG=1.0, BFSH_7_DG_alpha=1.0), o)
    assert ctrl.legs[R].swing_init and not ctrl.legs[L].swing_init
    assert excitation(u, "vasti", R) == pytest.approx(0.01 + (1 - 0.7) * 0.5)
    assert excitation(u, "vasti", L) == pytest.approx(0.01 + 0.5)
    assert excitation(u, "bifemsh", R) == pytest.approx(0.01 + 0.7 * 0.2 * 0.5)
    # HFL_6 with the contralateral load as gate: alpha_R = pi + 0.3 - pi/2 behind the 75 deg target
    _, u = run(params(HFL_6_PG=1.0), o)
    assert excitation(u, "iliopsoas", R) == pytest.approx(0.01 + 0.7 * ((PI / 2 + 0.3) - D(75)))


def swing_sequence(p: np.ndarray, *left_states: dict) -> tuple[ReflexController, np.ndarray]:
    """Right in stance throughout; the left leg passes through the given (phi_hip, phi_knee, rates)."""
    steps = [obs(load=(1.0, 0.0), **_left(s)) for s in left_states]
    return run(p, *steps)


def _left(s: dict) -> dict:
    out = {}
    for k, v in s.items():
        out[k] = (PI if k.startswith("phi_") else 0.0, v) if k != "phi_ankle" else (PI / 2, v)
    return out


def test_swing_subphases_follow_knee_and_leg_angle():
    p = params()
    knee_sw_tgt = D(140)
    alpha_tgt, alpha_delta = D(75), D(5)
    # 1 knee straight: flex_knee; 2 knee flexed below 140 deg: hold_knee
    ctrl, _ = swing_sequence(p, {"phi_knee": PI}, {"phi_knee": knee_sw_tgt - 0.01})
    assert ctrl.legs[L].hold_knee and not ctrl.legs[L].flex_knee
    # 3 leg within alpha_delta of target: stop_leg; hold_knee still on (alpha > target)
    hip_for = lambda alpha, knee: alpha + 0.5 * knee  # noqa: E731  alpha = phi_hip - phi_knee/2
    k = knee_sw_tgt - 0.01
    s3 = {"phi_knee": k, "phi_hip": hip_for(alpha_tgt + alpha_delta - 0.01, k), "dphi_hip": -1.0}
    ctrl, _ = swing_sequence(p, {"phi_knee": PI}, {"phi_knee": k}, s3)
    assert ctrl.legs[L].stop_leg and ctrl.legs[L].hold_knee and not ctrl.legs[L].hold_leg
    # 4 leg past target: hold_knee off; 5 leg retracting (dalpha > 0): hold_leg
    s4 = {"phi_knee": k, "phi_hip": hip_for(alpha_tgt - 0.01, k), "dphi_hip": -1.0}
    s5 = {"phi_knee": k, "phi_hip": hip_for(alpha_tgt - 0.01, k), "dphi_hip": 0.01}  # dalpha just > 0
    s5_not_yet = dict(s5, dphi_hip=-0.01)
    ctrl, _ = swing_sequence(p, {"phi_knee": PI}, {"phi_knee": k}, s3, s4)
    assert not ctrl.legs[L].hold_knee and not ctrl.legs[L].hold_leg
    ctrl, _ = swing_sequence(p, {"phi_knee": PI}, {"phi_knee": k}, s3, s4, s5_not_yet)
    assert not ctrl.legs[L].hold_leg
    ctrl, _ = swing_sequence(p, {"phi_knee": PI}, {"phi_knee": k}, s3, s4, s5)
    assert ctrl.legs[L].hold_leg and ctrl.phase == ("stance", "swing")
    # touch-down clears every swing flag
    ctrl.step(obs(load=(1.0, 0.5)))
    assert ctrl.phase == ("stance", "stance") and not ctrl.legs[L].hold_leg


def test_bfsh_flexes_the_knee_in_early_swing():
    # flex_knee: BFSH_7 = max(-0.2*q*dalpha + 2.0*q*(phi_knee - knee_sw_tgt), 0) with phi_knee = 170 deg
    _, u = swing_sequence(params(BFSH_7_PG=0.5), {"phi_knee": D(170)})
    assert excitation(u, "bifemsh", L) == pytest.approx(0.01 + 1.0 * D(30))


def held_knee(dphi_knee: float, alpha: float) -> list[dict]:
    k = D(130)
    return [{"phi_knee": PI}, {"phi_knee": k, "phi_hip": alpha + 0.5 * k, "dphi_knee": dphi_knee}]


def test_rf_damps_knee_extension_while_knee_is_held():
    ctrl, u = swing_sequence(params(RF_8_DG_knee=1.0), *held_knee(dphi_knee=-2.0, alpha=D(90)))
    assert ctrl.legs[L].hold_knee
    assert excitation(u, "rect_fem", L) == pytest.approx(0.01 + 0.1 * 2.0)


def test_bfsh_8_uses_its_own_pg_gain():
    # hold_knee: BFSH_8 = max(DG*(dphi_knee - knee_off_st) * PG*(alpha - alpha_tgt), 0), knee_off_st 175 deg;
    # knee extending at 4 rad/s with the leg 10 deg behind its 75 deg target
    states = held_knee(dphi_knee=4.0, alpha=D(85))
    product = (4.0 - D(175)) * D(10)
    for dg, pg in ((1.0, 1.0), (1.0, 0.5), (0.5, 1.0), (2.0, 0.25)):
        ctrl, u = swing_sequence(params(BFSH_8_DG=dg, BFSH_8_PG=pg), *states)
        assert ctrl.legs[L].hold_knee
        assert excitation(u, "bifemsh", L) == pytest.approx(0.01 + dg * pg * product, rel=1e-12)
    # osim-rl read BFSH_8_DG for both factors: there PG = 0 would leave the output at DG**2 * product
    _, u = swing_sequence(params(BFSH_8_DG=1.0, BFSH_8_PG=0.0), *states)
    assert excitation(u, "bifemsh", L) == 0.01


def test_bfsh_8_dg_changes_only_the_bfsh_output():
    states = held_knee(dphi_knee=4.0, alpha=D(85))
    base = params(BFSH_8_PG=1.0, RF_8_DG_knee=1.0, GLU_6_PG=1.0, HFL_6_PG=1.0, TA_5_PG=1.0, HFL_3_PG=1.0)
    _, u1 = swing_sequence(base, *states)
    base[CONTROL_PARAMS.index("BFSH_8_DG")] = 1.0
    _, u2 = swing_sequence(base, *states)
    changed = {k for k in range(18) if u1[k] != u2[k]}
    assert changed == {muscle_index("bifemsh", L)}


def test_hamstrings_brake_the_swing_leg_and_drive_bfsh_above_threshold():
    # stop_leg with alpha = 75 deg - 0.1 rad: HAM_9 = 2.0*(alpha_tgt + delta - alpha) = 2*(5 deg + 0.1)
    k = D(130)
    a = D(75) - 0.1
    states = [{"phi_knee": PI}, {"phi_knee": k}, {"phi_knee": k, "phi_hip": a + 0.5 * k, "dphi_hip": -1.0}]
    ctrl, u = swing_sequence(params(HAM_9_PG=1.0, BFSH_9_G_HAM=1.0, BFSH_9_HAM0=1.0), *states)
    assert ctrl.legs[L].stop_leg and not ctrl.legs[L].hold_leg
    ham_9 = 2.0 * (D(5) + 0.1)
    assert excitation(u, "hamstrings", L) == pytest.approx(0.01 + ham_9)
    assert excitation(u, "bifemsh", L) == pytest.approx(0.01 + 2.0 * (ham_9 - 0.3))


def test_late_swing_holds_hip_and_knee_at_their_targets():
    # hold_leg: hip_tgt = alpha_tgt + knee_tgt/2 = 75 + 87.5 deg; knee_tgt = 175 deg
    k = D(130)
    a = D(75) - 0.1
    stop = {"phi_knee": k, "phi_hip": a + 0.5 * k, "dphi_hip": -1.0}
    retract = {"phi_knee": D(165), "phi_hip": D(170), "dphi_hip": 0.5}
    p = params(HFL_10_PG=1.0, GLU_10_PG=1.0, VAS_10_PG=1.0, BFSH_10_PG=1.0)
    ctrl, u = swing_sequence(p, {"phi_knee": PI}, {"phi_knee": k}, stop, retract)
    assert ctrl.legs[L].hold_leg
    hip_err = D(170) - (D(75) + D(87.5))  # > 0: hip extended beyond target -> HFL
    knee_err = D(165) - D(175)  # < 0: knee flexed -> VAS
    assert excitation(u, "iliopsoas", L) == pytest.approx(0.01 + 1.0 * hip_err)
    assert excitation(u, "glut_max", L) == 0.01
    assert excitation(u, "vasti", L) == pytest.approx(0.01 - 0.3 * knee_err)
    assert excitation(u, "bifemsh", L) == 0.01


# ------------------------------------------------------------------- clipping, determinism
def test_excitations_are_clipped_to_001_and_1():
    o = obs(load=(1.0, 0.0), phi_ankle=(D(100), D(100)), force={("soleus", R): 5.0, ("vasti", R): 3.0})
    _, u = run(params(SOL_1_FG=1.0, TA_5_PG=1.0, TA_5_G_SOL=3.0, VAS_1_FG=1.0), o)
    assert excitation(u, "soleus", R) == 1.0
    assert excitation(u, "vasti", R) == 1.0
    assert excitation(u, "tib_ant", R) == 0.01  # 0.71 - 1.5*6 clipped


def test_a_nan_sensor_never_reaches_the_muscles():
    o = obs(load=(1.0, 0.0), force={("soleus", R): float("nan")})
    _, u = run(params(SOL_1_FG=1.0, TA_5_PG=1.0, TA_5_G_SOL=1.0), o)
    assert np.all(np.isfinite(u))
    assert excitation(u, "soleus", R) == 0.01


def test_random_observations_stay_within_bounds_and_are_deterministic():
    rng = np.random.default_rng(7)
    p = CONTROL_PARAMS.lower + rng.random(37) * (CONTROL_PARAMS.upper - CONTROL_PARAMS.lower)
    seq = []
    for _ in range(200):
        o = Observation(
            theta=rng.normal(0, 0.3),
            dtheta=rng.normal(0, 2),
            forward_velocity=rng.normal(1.2, 0.5),
            load=list(rng.uniform(0, 1.5, 2)),
            phi_hip=list(PI + rng.normal(0, 0.5, 2)),
            phi_knee=list(PI - rng.uniform(0, 1.5, 2)),
            phi_ankle=list(PI / 2 + rng.normal(0, 0.3, 2)),
            dphi_hip=list(rng.normal(0, 3, 2)),
            dphi_knee=list(rng.normal(0, 5, 2)),
        )
        o.muscle_force[:] = rng.uniform(0, 1.5, 18)
        seq.append(o)
    outs = []
    for delays in (False, True, False, True):
        ctrl = ReflexController(p, delays=delays)
        ctrl.reset(seq[0])
        outs.append(np.array([ctrl.step(o) for o in seq]))
    for u in outs:
        assert u.min() >= 0.01 and u.max() <= 1.0
        assert u.max() == 1.0 and np.mean(u > 0.01) > 0.2  # the laws did act
    np.testing.assert_array_equal(outs[0], outs[2])
    np.testing.assert_array_equal(outs[1], outs[3])
    assert not np.array_equal(outs[0], outs[1])


# ------------------------------------------------------------------------------- stance_bias option
def test_stance_bias_adds_its_pre_stimulation_in_stance_only():
    from gaitsim.control.parameters import STANCE_BIAS_PARAMS, controller_params

    table = controller_params(stance_bias=True)
    assert table.names[:37] == CONTROL_PARAMS.names and table.names[37:] == STANCE_BIAS_PARAMS.names
    p = np.concatenate([params(), [0.2, 0.3, 0.15]])  # VAS, SOL, GAS pre-stimulation
    # right foot loaded (single stance), left in the air: the bias acts on the right leg only
    ctrl, u = run(p, obs(load=(1.0, 0.0)), stance_bias=True)
    assert excitation(u, "vasti", R) == pytest.approx(0.01 + 0.2)
    assert excitation(u, "soleus", R) == pytest.approx(0.01 + 0.3)
    assert excitation(u, "gastroc", R) == pytest.approx(0.01 + 0.15)
    assert others_silent(u, ("vasti", R), ("soleus", R), ("gastroc", R))
    assert ctrl.physical("SOL_0_ST") == pytest.approx(0.3)
    # without the option the same 37 gains give no bias, and 40 values are refused
    _, u0 = run(params(), obs(load=(1.0, 0.0)))
    assert others_silent(u0)
    with pytest.raises(ValueError, match="expected shape"):
        ReflexController(p)


# --------------------------------------------------------------------------- ta_late_swing option
def test_ta_late_swing_moves_the_servo_target_in_the_hold_phase_only():
    from gaitsim.control.parameters import TA_LATE_SWING_PARAMS, controller_params

    table = controller_params(ta_late_swing=True)
    assert table.names[37:] == TA_LATE_SWING_PARAMS.names == ("TA_10_OFF",)
    assert controller_params(ta_stance=True, ta_late_swing=True).names[-2:] == ("TA_5_ST", "TA_10_OFF")
    # the left leg swings through stop_leg into hold_leg (as in the sub-phase test) with its ankle at
    # 100 deg (10 deg plantarflexion); ankle_tgt nominal = 80 deg, TA_10_OFF p = 1.5 -> +15 deg in hold
    k, alpha_tgt, alpha_delta = D(140) - 0.01, D(75), D(5)
    hip = lambda alpha: alpha + 0.5 * k  # noqa: E731
    ankle = {"phi_ankle": D(100)}
    s3 = {"phi_knee": k, "phi_hip": hip(alpha_tgt + alpha_delta - 0.01), "dphi_hip": -1.0, **ankle}
    s4 = {"phi_knee": k, "phi_hip": hip(alpha_tgt - 0.01), "dphi_hip": -1.0, **ankle}
    s5 = dict(s4, dphi_hip=0.01)
    early = ({"phi_knee": PI, **ankle}, {"phi_knee": k, **ankle}, s3, s4)
    gains = np.concatenate([params(TA_5_PG=1.0), [1.5]])
    right_stance_ankle = {"phi_ankle": (D(100), D(100))}

    def steps(*states):
        return [obs(load=(1.0, 0.0), **{**_left(st), **right_stance_ankle}) for st in states]

    ctrl, u = run(gains, *steps(*early), ta_late_swing=True)
    assert not ctrl.legs[L].hold_leg
    assert excitation(u, "tib_ant", L) == pytest.approx(0.01 + 2.0 * D(20))  # before hold: ankle_tgt
    ctrl, u = run(gains, *steps(*early, s5), ta_late_swing=True)
    assert ctrl.legs[L].hold_leg and ctrl.physical("TA_10_OFF") == pytest.approx(D(15))
    assert excitation(u, "tib_ant", L) == pytest.approx(0.01 + 2.0 * D(5))  # 100 - (80 + 15) deg
    assert excitation(u, "tib_ant", R) == pytest.approx(0.01 + 2.0 * D(20))  # the stance leg: unchanged
    # at its nominal 0 the option is the paper's law, bit for bit
    _, u0 = run(np.concatenate([params(TA_5_PG=1.0), [0.0]]), *steps(*early, s5), ta_late_swing=True)
    _, u_paper = run(params(TA_5_PG=1.0), *steps(*early, s5))
    np.testing.assert_array_equal(u0, u_paper)
    with pytest.raises(ValueError, match="expected shape"):
        ReflexController(params(), ta_late_swing=True)


# ---------------------------------------------------------------------------- gas_preswing option
def test_gas_preswing_drives_the_trailing_legs_gastrocnemius_in_swing_initiation_only():
    from gaitsim.control.parameters import GAS_PRESWING_PARAMS, controller_params

    table = controller_params(gas_preswing=True)
    assert table.names[37:] == GAS_PRESWING_PARAMS.names == ("GAS_0_PS",)
    assert controller_params(ta_stance=True, ta_late_swing=True, gas_preswing=True).names[-3:] == (
        "TA_5_ST",
        "TA_10_OFF",
        "GAS_0_PS",
    )
    # double support with the right leg behind: right is in swing initiation, left in plain stance
    # (the same state as the double-support test above); GAS force feedback 0.5 on both legs
    o = obs(
        load=(0.4, 0.7),
        phi_hip=(PI + 0.3, PI - 0.2),
        dphi_hip=(-0.5, 0.0),
        force={("gastroc", R): 0.5, ("gastroc", L): 0.5},
    )
    gains = params(GAS_2_FG=1.0)
    ctrl, u = run(np.concatenate([gains, [0.3]]), o, gas_preswing=True)
    assert ctrl.legs[R].swing_init and not ctrl.legs[L].swing_init
    assert ctrl.physical("GAS_0_PS") == pytest.approx(0.3)
    feedback = ctrl.physical("GAS_2_FG") * 0.5
    assert excitation(u, "gastroc", R) == pytest.approx(0.01 + feedback + 0.3)  # feedback + the drive
    assert excitation(u, "gastroc", L) == pytest.approx(0.01 + feedback)  # stance, not pre-swing: unchanged
    # single stance (no leg in swing initiation): no drive
    _, u = run(
        np.concatenate([gains, [0.3]]), obs(load=(1.0, 0.0), force={("gastroc", R): 0.5}), gas_preswing=True
    )
    assert excitation(u, "gastroc", R) == pytest.approx(0.01 + feedback)
    # at its nominal 0 the option is the paper's law, bit for bit
    _, u0 = run(np.concatenate([gains, [0.0]]), o, gas_preswing=True)
    _, u_paper = run(gains, o)
    np.testing.assert_array_equal(u0, u_paper)
    with pytest.raises(ValueError, match="expected shape"):
        ReflexController(gains, gas_preswing=True)


# ----------------------------------------------------------------------------- late_stance option
def test_late_stance_drives_the_calf_once_the_stance_leg_is_behind_the_vertical():
    from gaitsim.control.parameters import LATE_STANCE_PARAMS, controller_params

    table = controller_params(late_stance=True)
    assert table.names[37:] == LATE_STANCE_PARAMS.names == ("LS_ANGLE", "SOL_0_LS", "GAS_0_LS")
    assert controller_params(gas_preswing=True, late_stance=True).names[-4:] == (
        "GAS_0_PS",
        "LS_ANGLE",
        "SOL_0_LS",
        "GAS_0_LS",
    )
    gains = params(SOL_1_FG=1.0, GAS_2_FG=1.0)
    late = np.concatenate([gains, [1.0, 0.2, 0.3]])  # late stance 10 deg behind the vertical
    force = {("soleus", R): 0.5, ("gastroc", R): 0.5}
    sol_fb, gas_fb = 1.2 * 0.5, 1.2 * 0.5  # SOL_1_FG, GAS_2_FG = 1.2 * p per unit force
    # single stance, the right leg (knee straight) 15 deg behind the vertical: leg angle 105 deg > 100
    ctrl, u = run(late, obs(load=(1.0, 0.0), phi_hip=(PI + D(15), PI), force=force), late_stance=True)
    assert ctrl.physical("LS_ANGLE") == pytest.approx(D(10))
    assert excitation(u, "soleus", R) == pytest.approx(0.01 + sol_fb + 0.2)
    assert excitation(u, "gastroc", R) == pytest.approx(0.01 + gas_fb + 0.3)
    # 5 deg behind: still early stance, no drive
    _, u = run(late, obs(load=(1.0, 0.0), phi_hip=(PI + D(5), PI), force=force), late_stance=True)
    assert excitation(u, "soleus", R) == pytest.approx(0.01 + sol_fb)
    assert excitation(u, "gastroc", R) == pytest.approx(0.01 + gas_fb)
    # the angle is the world's: the same hip with the trunk pitched 8 deg forward is 103 deg
    o = obs(load=(1.0, 0.0), phi_hip=(PI + D(5), PI), theta=D(8), force=force)
    _, u = run(late, o, late_stance=True)
    assert excitation(u, "soleus", R) == pytest.approx(0.01 + sol_fb + 0.2)
    # swing initiation (double support, the right leg behind) is gas_preswing's phase, not late stance's
    o = obs(load=(0.4, 0.7), phi_hip=(PI + D(20), PI - D(10)), force=force)
    ctrl, u = run(late, o, late_stance=True)
    assert ctrl.legs[R].swing_init
    assert excitation(u, "soleus", R) == pytest.approx(0.01 + sol_fb)
    # at its nominal zeros the option is the paper's law, bit for bit
    nominal = np.concatenate([gains, [1.0, 0.0, 0.0]])
    o = obs(load=(1.0, 0.0), phi_hip=(PI + D(15), PI), force=force)
    np.testing.assert_array_equal(run(nominal, o, late_stance=True)[1], run(gains, o)[1])
    with pytest.raises(ValueError, match="expected shape"):
        ReflexController(gains, late_stance=True)


# ------------------------------------------------------------------------------ trunk_limit option
def test_trunk_limit_clips_the_stance_trunk_servo_s_pitch_error():
    from gaitsim.control.parameters import TRUNK_LIMIT_PARAMS, controller_params

    table = controller_params(late_stance=True, trunk_limit=True)
    assert table.names[-1] == TRUNK_LIMIT_PARAMS.names[0] == "TRUNK_LIM" and len(table) == 41
    gains = params(HFL_3_PG=1.0, HFL_3_DG=1.0, GLU_3_PG=1.0, HAM_3_GLU=0.5)  # 2 per rad; target 10 deg
    lim5 = np.concatenate([gains, [0.5]])  # 5 deg
    # leaning back 15.7 deg short of the target: the proportional part sees 5 deg, the rate part is whole
    ctrl, u = run(lim5, obs(load=(1.0, 0.0), theta=-0.1, dtheta=-0.2), trunk_limit=True)
    assert ctrl.physical("TRUNK_LIM") == pytest.approx(D(5))
    assert excitation(u, "iliopsoas", R) == pytest.approx(0.01 + 2.0 * D(5) + 1.0 * 0.2)
    # leaning forward 7.2 deg past it: GLU (and the hamstrings' copy of it) see 5 deg
    _, u = run(lim5, obs(load=(1.0, 0.0), theta=0.3), trunk_limit=True)
    assert excitation(u, "glut_max", R) == pytest.approx(0.01 + 2.0 * D(5))
    assert excitation(u, "hamstrings", R) == pytest.approx(0.01 + 0.5 * 2.0 * D(5))
    # an error inside the limit is the paper's law, bit for bit, and so is every error under a wide limit
    for theta, lim in ((D(12), 0.5), (-0.1, 3.0), (0.3, 3.0)):
        o = obs(load=(1.0, 0.0), theta=theta, dtheta=-0.2)
        limited = run(np.concatenate([gains, [lim]]), o, trunk_limit=True)[1]
        np.testing.assert_array_equal(limited, run(gains, o)[1])
    with pytest.raises(ValueError, match="expected shape"):
        ReflexController(gains, trunk_limit=True)


# ------------------------------------------------------------------------ stance_extensors option
def test_stance_extensors_feed_glu_and_ham_back_their_own_force_in_stance_only():
    from gaitsim.control.parameters import STANCE_EXTENSORS_PARAMS, controller_params

    table = controller_params(late_stance=True, stance_extensors=True)
    assert table.names[-2:] == STANCE_EXTENSORS_PARAMS.names == ("GLU_1_FG", "HAM_2_FG") and len(table) == 42
    p = np.concatenate([params(), [0.5, 0.8]])  # gains are physical as given (per Fmax)
    force = {("glut_max", R): 0.4, ("hamstrings", R): 0.3, ("glut_max", L): 0.6, ("hamstrings", L): 0.5}
    # right leg in single stance, left in swing: the right's own forces feed back, the swing leg's do not
    _, u = run(p, obs(load=(1.0, 0.0), force=force), stance_extensors=True)
    assert excitation(u, "glut_max", R) == pytest.approx(0.01 + 0.5 * 0.4)
    assert excitation(u, "hamstrings", R) == pytest.approx(0.01 + 0.8 * 0.3)
    assert others_silent(u, ("glut_max", R), ("hamstrings", R))
    # double support, the right leg behind (swing initiation): its feedback fades with the left's load
    # (0.7 of body weight -> 30 % left), while the leading left leg keeps all of its own
    o = obs(load=(0.4, 0.7), phi_hip=(PI + D(20), PI - D(10)), force=force)
    ctrl, u = run(p, o, stance_extensors=True)
    assert ctrl.legs[R].swing_init and not ctrl.legs[L].swing_init
    assert excitation(u, "glut_max", R) == pytest.approx(0.01 + 0.3 * 0.5 * 0.4)
    assert excitation(u, "hamstrings", R) == pytest.approx(0.01 + 0.3 * 0.8 * 0.3)
    assert excitation(u, "glut_max", L) == pytest.approx(0.01 + 0.5 * 0.6)
    assert excitation(u, "hamstrings", L) == pytest.approx(0.01 + 0.8 * 0.5)
    # the other leg carrying more than body weight ends the fading leg's feedback (no negative drive)
    o = obs(load=(0.2, 1.3), phi_hip=(PI + D(20), PI - D(10)), force=force)
    assert excitation(run(p, o, stance_extensors=True)[1], "glut_max", R) == 0.01
    # at its nominal zeros the option is the paper's law, bit for bit, with every other pathway on
    gains = params(GLU_3_PG=1.0, HAM_3_GLU=0.5, VAS_1_FG=1.0, SOL_1_FG=1.0, HFL_6_PG=1.0)
    o = obs(load=(1.0, 0.3), theta=D(15), phi_hip=(PI + D(20), PI - D(10)), force=force)
    nominal = np.concatenate([gains, STANCE_EXTENSORS_PARAMS.nominal])
    np.testing.assert_array_equal(run(nominal, o, stance_extensors=True)[1], run(gains, o)[1])
    with pytest.raises(ValueError, match="expected shape"):
        ReflexController(gains, stance_extensors=True)


# ------------------------------------------------------------------------------- swing_rf option
def test_swing_rf_checks_the_swing_knee_through_rf_beyond_its_angle():
    from gaitsim.control.parameters import SWING_RF_PARAMS, controller_params

    table = controller_params(stance_extensors=True, swing_rf=True)
    assert table.names[-2:] == SWING_RF_PARAMS.names == ("RF_SW_PG", "RF_SW_ANGLE") and len(table) == 41
    p = np.concatenate([params(), [2.0, 1.0]])  # 2 per rad beyond 50 + 1 * 10 = 60 deg of knee flexion
    straight, flexed = {"phi_knee": PI}, {"phi_knee": PI - D(75)}
    steps = [obs(load=(1.0, 0.0), **_left(s)) for s in (straight, flexed)]  # left leg swinging
    ctrl, u = run(p, *steps, swing_rf=True)
    assert ctrl.legs[L].swing
    assert excitation(u, "rect_fem", L) == pytest.approx(0.01 + 2.0 * D(15))
    assert others_silent(u, ("rect_fem", L))
    # flexed less than the angle: nothing; a stance knee flexed as far: nothing (swing only)
    less = [obs(load=(1.0, 0.0), **_left(s)) for s in (straight, {"phi_knee": PI - D(55)})]
    assert excitation(run(p, *less, swing_rf=True)[1], "rect_fem", L) == 0.01
    stance = obs(load=(1.0, 0.0), phi_knee=(PI - D(75), PI))
    assert excitation(run(p, stance, swing_rf=True)[1], "rect_fem", R) == 0.01
    # at its nominal zero gain the option is the paper's law, bit for bit, with the other knee pathways on
    gains = params(RF_8_DG_knee=1.0, BFSH_7_PG=0.5, VAS_1_FG=1.0, RF_1_FG=1.0)
    moving = [obs(load=(1.0, 0.0), **_left(s)) for s in (straight, {**flexed, "dphi_knee": -2.0})]
    nominal = np.concatenate([gains, SWING_RF_PARAMS.nominal])
    np.testing.assert_array_equal(run(nominal, *moving, swing_rf=True)[1], run(gains, *moving)[1])
    with pytest.raises(ValueError, match="expected shape"):
        ReflexController(gains, swing_rf=True)


# ------------------------------------------------------------------------------- ta_stance option
def test_ta_stance_scales_the_tibialis_servo_in_stance_only():
    from gaitsim.control.parameters import TA_STANCE_PARAMS, controller_params

    table = controller_params(ta_stance=True)
    assert table.names[:37] == CONTROL_PARAMS.names and table.names[37:] == TA_STANCE_PARAMS.names
    both = controller_params(stance_bias=True, ta_stance=True)
    assert both.names[-1] == "TA_5_ST" and len(both) == 41
    # phi_ankle = 100 deg (10 deg plantarflexion), ankle_tgt = 80 deg: the servo asks 2 * 20 deg
    o = obs(load=(1.0, 0.0), phi_ankle=(D(100), D(100)), force={("soleus", R): 0.5})
    gains = params(TA_5_PG=1.0, SOL_1_FG=1.0, TA_5_G_SOL=1.0)
    ta_5, inhibition = 2.0 * D(20), 0.5 * 1.2 * 0.5
    ctrl, u = run(np.concatenate([gains, [0.75]]), o, ta_stance=True)
    assert ctrl.physical("TA_5_ST") == pytest.approx(0.75)
    assert excitation(u, "tib_ant", R) == pytest.approx(0.01 + 0.75 * ta_5 - inhibition)  # stance leg
    assert excitation(u, "tib_ant", L) == pytest.approx(0.01 + ta_5)  # swing leg: the paper's servo
    # at its nominal 1 the option is the paper's law, bit for bit
    _, u1 = run(np.concatenate([gains, [1.0]]), o, ta_stance=True)
    _, u0 = run(gains, o)
    np.testing.assert_array_equal(u1, u0)
    with pytest.raises(ValueError, match="expected shape"):
        ReflexController(gains, ta_stance=True)


# ------------------------------------------------------------------------------- ham_hold option
def test_ham_hold_scales_the_hamstrings_brake_once_the_leg_retracts():
    from gaitsim.control.parameters import HAM_HOLD_PARAMS, controller_params

    table = controller_params(swing_rf=True, ham_hold=True)
    assert table.names[-1:] == HAM_HOLD_PARAMS.names == ("HAM_9_HOLD",) and len(table) == 40
    # the left leg braked (alpha 0.1 rad inside alpha_tgt + alpha_delta, still swinging forward), then
    # retracting at the same angle (dalpha > 0): the hold phase
    k, a = D(130), D(75) - 0.1
    stop = {"phi_knee": k, "phi_hip": a + 0.5 * k, "dphi_hip": -1.0}
    retract = dict(stop, dphi_hip=0.5)
    states = [obs(load=(1.0, 0.0), **_left(s)) for s in ({"phi_knee": PI}, {"phi_knee": k}, stop)]
    gains = params(HAM_9_PG=1.0)
    ham_9 = 2.0 * (D(5) + 0.1)  # HAM_9_PG 1 -> 2 per rad, times the leg's 5 deg + 0.1 rad inside the margin
    p = np.concatenate([gains, [0.4]])
    ctrl, u = run(p, *states, ham_hold=True)
    assert ctrl.legs[L].stop_leg and not ctrl.legs[L].hold_leg
    assert excitation(u, "hamstrings", L) == pytest.approx(0.01 + ham_9)  # braking: the whole brake
    ctrl, u = run(p, *states, obs(load=(1.0, 0.0), **_left(retract)), ham_hold=True)
    assert ctrl.legs[L].hold_leg
    assert excitation(u, "hamstrings", L) == pytest.approx(0.01 + 0.4 * ham_9)  # retracting: 0.4 of it
    assert others_silent(u, ("hamstrings", L))
    # at its nominal 1 the option is the paper's law, bit for bit, with the other swing pathways on
    gains = params(
        HAM_9_PG=1.0, BFSH_9_G_HAM=1.0, BFSH_9_HAM0=1.0, VAS_10_PG=1.0, GLU_10_PG=1.0, HFL_6_PG=1.0
    )
    moving = [*states, obs(load=(1.0, 0.0), **_left(retract))]
    nominal = np.concatenate([gains, HAM_HOLD_PARAMS.nominal])
    np.testing.assert_array_equal(run(nominal, *moving, ham_hold=True)[1], run(gains, *moving)[1])
    with pytest.raises(ValueError, match="expected shape"):
        ReflexController(gains, ham_hold=True)


# ------------------------------------------------------------------------------- swing_hip option
def test_swing_hip_places_the_swing_leg_on_a_share_of_the_hip_angle_error():
    from gaitsim.control.parameters import SWING_HIP_PARAMS, controller_params

    table = controller_params(ham_hold=True, swing_hip=True)
    assert table.names[-2:] == ("HAM_9_HOLD", "HIP_6_SHARE") and len(table) == 39
    assert SWING_HIP_PARAMS.names == ("HIP_6_SHARE",)
    # left leg swinging, hip flexed 0.3 rad, knee flexed 0.6 rad (still flexing: flex_knee), hip flexing at
    # 0.4 rad/s while the knee flexes at 1 rad/s: alpha = (pi - 0.3) - (pi - 0.6)/2 = pi/2
    o = swing_left(
        phi_hip=(PI, PI - 0.3), phi_knee=(PI, PI - 0.6), dphi_hip=(0.0, -0.4), dphi_knee=(0.0, -1.0)
    )
    e_alpha = PI / 2 - D(75)  # c0 = 75 deg at v = 0, theta = 0: the leg is behind its target
    e_hip = (PI - 0.3) - (D(75) + 0.5 * D(175))  # hip_tgt = alpha_tgt + knee_tgt / 2
    dalpha = -0.4 - 0.5 * -1.0
    gains = params(HFL_6_PG=1.0, HFL_6_DG=1.0)  # 1 per rad, 0.1 s per rad
    ctrl, u = run(np.concatenate([gains, [0.4]]), o, swing_hip=True)
    assert ctrl.legs[L].swing and ctrl.physical("HIP_6_SHARE") == pytest.approx(0.4)
    e_place = 0.6 * e_alpha + 0.4 * e_hip
    d_place = dalpha + 0.4 * (-0.4 - dalpha)  # the same share of the hip's own rate
    assert excitation(u, "iliopsoas", L) == pytest.approx(0.01 + e_place + 0.1 * d_place)
    assert excitation(u, "iliopsoas", L) < excitation(
        run(gains, o)[1], "iliopsoas", L
    )  # flexed knee: less pull
    assert others_silent(u, ("iliopsoas", L))
    # at its nominal 0 the option is the paper's law, bit for bit, with the placement and hold pathways on
    gains = params(HFL_6_PG=1.0, HFL_6_DG=1.0, GLU_6_PG=1.0, GLU_6_DG=1.0, GLU_10_PG=1.0, HAM_9_PG=1.0)
    moving = [o, swing_left(phi_hip=(PI, PI - 0.9), phi_knee=(PI, PI - 0.3), dphi_hip=(0.0, -2.0))]
    nominal = np.concatenate([gains, SWING_HIP_PARAMS.nominal])
    np.testing.assert_array_equal(run(nominal, *moving, swing_hip=True)[1], run(gains, *moving)[1])
    with pytest.raises(ValueError, match="expected shape"):
        ReflexController(gains, swing_hip=True)
