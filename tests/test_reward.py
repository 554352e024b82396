"""The paper's reward, Eq. (1), against hand-computed episodes."""

from __future__ import annotations

import numpy as np
import pytest

from gaitsim.scenario import RewardConfig
from gaitsim.simulation.reward import PaperReward

DT = 0.01


def _walk(reward: PaperReward, contacts: list[tuple[int, int]], *, vx=1.0, tilt=0.1, e=0.2, foot_x=None):
    """Feed control steps; ``contacts`` holds (right, left) contact flags per step."""
    exc = np.full(18, e)
    for k, (r, lft) in enumerate(contacts):
        fx = np.array([0.3, 0.0]) if foot_x is None else np.asarray(foot_x[k])
        reward.update(
            time=(k + 1) * DT,
            forward_velocity=vx,
            pelvis_tilt=tilt,
            excitation=exc,
            loads=np.array([r * 1.0, lft * 1.0]),
            foot_x=fx,
        )


def test_alive_only_while_standing_still():
    rw = PaperReward(RewardConfig(), target_speed=0.0, dt=DT)
    rw.reset(np.array([1.0, 1.0]))
    _walk(rw, [(1, 1)] * 100)
    assert rw.terms.alive == pytest.approx(1.0)  # 100 steps x 0.01
    assert rw.terms.n_steps == 0
    assert rw.total(free_speed=True) == pytest.approx(1.0)


def test_one_footstep_terms_by_hand():
    # 50 steps with the right foot in the air, then it lands: one footstep of 0.5 s.
    rw = PaperReward(RewardConfig(), target_speed=1.3, dt=DT)
    rw.reset(np.array([0.0, 1.0]))
    _walk(rw, [(0, 1)] * 49 + [(1, 1)], vx=1.0, tilt=0.1, e=0.2)
    t = rw.terms
    assert t.n_steps == 1
    assert t.steps == pytest.approx(0.5)
    assert t.vel == pytest.approx(abs((1.0 - 1.3) * 0.5))  # |sum (v - v_tgt) dt|
    assert t.pel == pytest.approx(0.1**2 * 0.5)
    assert t.mul == pytest.approx(18 * 0.2**2 * 0.5)
    expected = 0.5 + 10 * 0.5 - 60 * 0.15 - 20 * 0.005 - 1 * 0.36
    assert rw.total(free_speed=False) == pytest.approx(expected)
    # free speed drops J_vel only
    assert rw.total(free_speed=True) == pytest.approx(expected + 60 * 0.15)


def _eq1_from_trajectory(scenario, tr, body_weight, heel_x):
    """Eq. (1) with the scenario's footstep rules, recomputed from a recorded walk alone.

    The reward at control step k (k >= 1) sees the state after it and the excitation held during it,
    i.e. the one recorded at step k - 1. A footstep runs between two counted landings: a load rising
    above the contact threshold, by the other foot than the last counted one, landing at least
    ``min_step_length`` ahead of the other foot.
    """
    cfg, v_tgt = scenario.reward, scenario.task.target_speed
    dt = scenario.task.control_dt
    v = tr.qvel[1:, 0]  # pelvis_tx rate, m/s
    tilt = tr.qpos[1:, 2]  # pelvis_tilt, rad (only its square enters)
    e2 = (tr.excitation[:-1] ** 2).sum(axis=1)
    loaded = tr.grf[:, :, 1] / body_weight > cfg.contact_threshold  # (T, 2)
    landings = [
        (k, side)
        for k in range(1, len(tr.time))
        for side in (0, 1)
        if loaded[k, side] and not loaded[k - 1, side]
    ]
    counted, last = [], -1
    for k, side in landings:
        if side == last or heel_x[k, side] - heel_x[k, 1 - side] < cfg.min_step_length:
            continue
        counted.append(k)
        last = side
    terms = {"alive": cfg.alive * (len(tr.time) - 1), "steps": 0.0, "vel": 0.0, "pel": 0.0, "mul": 0.0}
    start = 0  # index into the per-step arrays (step k is row k - 1)
    for k in counted:
        rows = slice(start, k)
        terms["steps"] += min((k - start) * dt, cfg.max_step_time)
        terms["vel"] += abs(((v[rows] - v_tgt) * dt).sum())
        terms["pel"] += (tilt[rows] ** 2 * dt).sum()
        terms["mul"] += (e2[rows] * dt).sum()
        start = k
    return terms, len(counted)


def test_reward_terms_recomputed_from_the_recorded_walk():
    """Every Eq. (1) term of a real walk, from its trajectory (pelvis speed, tilt, excitations, loads)."""
    import mujoco

    from gaitsim.model import COORDINATES
    from gaitsim.paths import reference_file
    from gaitsim.results import read_results
    from gaitsim.scenario import scenario_from_toml
    from gaitsim.simulation.rollout import model_for, run_episode

    sol = read_results(reference_file("solutions") / "free_speed_paper.h5")
    # a target speed (the walk is the same, J_vel now counts) and the shipped footstep rules
    sc = scenario_from_toml(sol.scenario_toml).replace(task={"duration": 4.0, "target_speed": 1.2})
    out = run_episode(sc, sol.params, sol.init_state, record=True)
    tr = out.trajectory
    assert not out.fell
    gm = model_for(sc)
    # heel (foot-body origin) positions from the recorded coordinates, by the model's kinematics
    data = mujoco.MjData(gm.model)
    feet = [mujoco.mj_name2id(gm.model, mujoco.mjtObj.mjOBJ_BODY, f"foot_{s}") for s in ("r", "l")]
    heel_x = np.zeros((len(tr.time), 2))
    adr = [gm.qpos_adr[c] for c in COORDINATES]
    for k, q in enumerate(tr.qpos):
        data.qpos[adr] = q
        mujoco.mj_kinematics(gm.model, data)
        heel_x[k] = data.xpos[feet, 0]
    expected, n_steps = _eq1_from_trajectory(sc, tr, gm.body_weight, heel_x)
    assert n_steps >= 4  # a walk, so the footstep rules are exercised
    raw = out.terms if isinstance(out.terms, dict) else out.terms.as_dict()  # the unweighted terms
    assert raw["n_steps"] == n_steps
    for name, value in expected.items():
        assert raw[name] == pytest.approx(value, rel=1e-9, abs=1e-12), name
    cfg = sc.reward
    total = (
        expected["alive"]
        + cfg.w_steps * expected["steps"]
        - cfg.w_vel * expected["vel"]
        - cfg.w_pel * expected["pel"]
        - cfg.w_mul * expected["mul"]
    )
    assert out.reward == pytest.approx(total, rel=1e-9)


def test_min_step_length_is_the_distance_to_the_other_foot():
    cfg = RewardConfig(min_step_length=0.2)
    rw = PaperReward(cfg, target_speed=0.0, dt=DT)
    rw.reset(np.array([0.0, 1.0]))
    # right foot taps down twice beside the left foot (0.05 m ahead): no footstep
    contacts = [(0, 1)] * 10 + [(1, 1)] * 5 + [(0, 1)] * 10 + [(1, 1)] * 5
    _walk(rw, contacts, foot_x=[(0.05, 0.0)] * len(contacts))
    assert rw.terms.n_steps == 0
    # landing 0.3 m ahead of the left foot counts; the footstep ran from t = 0 to this landing
    _walk(rw, [(0, 1)] * 5 + [(1, 1)], foot_x=[(0.3, 0.0)] * 6)
    assert rw.terms.n_steps == 1
    assert rw.terms.steps == pytest.approx(0.36)
    # a step landing behind the other foot does not count
    _walk(rw, [(1, 0)] * 5 + [(1, 1)], foot_x=[(0.3, 0.1)] * 6)
    assert rw.terms.n_steps == 1
    # the left foot landing 0.35 m ahead of the right counts
    _walk(rw, [(1, 0)] * 5 + [(1, 1)], foot_x=[(0.3, 0.65)] * 6)
    assert rw.terms.n_steps == 2


def test_costs_are_paid_per_completed_footstep_only():
    rw = PaperReward(RewardConfig(), target_speed=0.0, dt=DT)
    rw.reset(np.array([1.0, 1.0]))
    _walk(rw, [(1, 1)] * 20, tilt=0.5, e=1.0)
    assert rw.terms.pel == 0.0 and rw.terms.mul == 0.0


def test_alternate_feet_ignores_a_hop_on_the_same_leg():
    cfg = RewardConfig(min_step_length=0.2, alternate_feet=True)
    rw = PaperReward(cfg, target_speed=0.0, dt=DT)
    rw.reset(np.array([0.0, 1.0]))
    _walk(rw, [(0, 1)] * 5 + [(1, 1)], foot_x=[(0.3, 0.0)] * 6)  # right lands ahead: counts
    assert rw.terms.n_steps == 1
    _walk(rw, [(0, 1)] * 5 + [(1, 1)], foot_x=[(0.8, 0.0)] * 6)  # right again, further ahead: a hop
    assert rw.terms.n_steps == 1
    _walk(rw, [(1, 0)] * 5 + [(1, 1)], foot_x=[(0.8, 1.2)] * 6)  # then left, 0.4 m ahead: counts
    assert rw.terms.n_steps == 2


def test_max_step_time_caps_a_long_footstep():
    cfg = RewardConfig(max_step_time=1.0)
    rw = PaperReward(cfg, target_speed=0.0, dt=DT)
    rw.reset(np.array([0.0, 1.0]))
    _walk(rw, [(0, 1)] * 299 + [(1, 1)])  # stands 3 s, then one step
    assert rw.terms.steps == pytest.approx(1.0)  # not 3.0
    _walk(rw, [(1, 0)] * 59 + [(1, 1)])  # a 0.6 s step is paid in full
    assert rw.terms.steps == pytest.approx(1.6)
    # costs still cover the whole time
    assert rw.terms.mul == pytest.approx(18 * 0.2**2 * 3.6)


def test_charge_open_footstep_makes_standing_pay_the_velocity_cost():
    for charge, expected_vel in ((False, 0.0), (True, 1.3 * 2.0)):
        rw = PaperReward(RewardConfig(charge_open_footstep=charge), target_speed=1.3, dt=DT)
        rw.reset(np.array([1.0, 1.0]))
        _walk(rw, [(1, 1)] * 200, vx=0.0)  # stands 2 s, never a new contact
        rw.finish()
        assert rw.terms.n_steps == 0 and rw.terms.steps == 0.0
        assert rw.terms.vel == pytest.approx(expected_vel)  # |sum (0 - 1.3) dt| over the open footstep
