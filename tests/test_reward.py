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
    rw.reset(np.array([1.0, 1.0]), np.zeros(2))
    _walk(rw, [(1, 1)] * 100)
    assert rw.terms.alive == pytest.approx(1.0)  # 100 steps x 0.01
    assert rw.terms.n_steps == 0
    assert rw.total(free_speed=True) == pytest.approx(1.0)


def test_one_footstep_terms_by_hand():
    # 50 steps with the right foot in the air, then it lands: one footstep of 0.5 s.
    rw = PaperReward(RewardConfig(), target_speed=1.3, dt=DT)
    rw.reset(np.array([0.0, 1.0]), np.zeros(2))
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


def test_weighted_components_sum_exactly_to_total():
    rw = PaperReward(RewardConfig(w_steps=3.0, w_pel=7.0), target_speed=1.0, dt=DT)
    rw.reset(np.array([0.0, 0.0]), np.zeros(2))
    pattern = ([(1, 0)] * 30 + [(0, 1)] * 30) * 4
    _walk(rw, pattern, vx=1.2, tilt=-0.05)
    w = rw.terms.weighted(rw.cfg, free_speed=False)
    assert sum(w.values()) == pytest.approx(rw.total(free_speed=False), abs=1e-12)
    assert rw.terms.n_steps == 8  # every alternation is a new contact


def test_min_step_length_is_the_distance_to_the_other_foot():
    cfg = RewardConfig(min_step_length=0.2)
    rw = PaperReward(cfg, target_speed=0.0, dt=DT)
    rw.reset(np.array([0.0, 1.0]), np.array([0.0, 0.0]))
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
    rw.reset(np.array([1.0, 1.0]), np.zeros(2))
    _walk(rw, [(1, 1)] * 20, tilt=0.5, e=1.0)
    assert rw.terms.pel == 0.0 and rw.terms.mul == 0.0


def test_alternate_feet_ignores_a_hop_on_the_same_leg():
    cfg = RewardConfig(min_step_length=0.2, alternate_feet=True)
    rw = PaperReward(cfg, target_speed=0.0, dt=DT)
    rw.reset(np.array([0.0, 1.0]), np.array([0.0, 0.0]))
    _walk(rw, [(0, 1)] * 5 + [(1, 1)], foot_x=[(0.3, 0.0)] * 6)  # right lands ahead: counts
    assert rw.terms.n_steps == 1
    _walk(rw, [(0, 1)] * 5 + [(1, 1)], foot_x=[(0.8, 0.0)] * 6)  # right again, further ahead: a hop
    assert rw.terms.n_steps == 1
    _walk(rw, [(1, 0)] * 5 + [(1, 1)], foot_x=[(0.8, 1.2)] * 6)  # then left, 0.4 m ahead: counts
    assert rw.terms.n_steps == 2


def test_max_step_time_caps_a_long_footstep():
    cfg = RewardConfig(max_step_time=1.0)
    rw = PaperReward(cfg, target_speed=0.0, dt=DT)
    rw.reset(np.array([0.0, 1.0]), np.zeros(2))
    _walk(rw, [(0, 1)] * 299 + [(1, 1)])  # stands 3 s, then one step
    assert rw.terms.steps == pytest.approx(1.0)  # not 3.0
    _walk(rw, [(1, 0)] * 59 + [(1, 1)])  # a 0.6 s step is paid in full
    assert rw.terms.steps == pytest.approx(1.6)
    # costs still cover the whole time
    assert rw.terms.mul == pytest.approx(18 * 0.2**2 * 3.6)


def test_charge_open_footstep_makes_standing_pay_the_velocity_cost():
    for charge, expected_vel in ((False, 0.0), (True, 1.3 * 2.0)):
        rw = PaperReward(RewardConfig(charge_open_footstep=charge), target_speed=1.3, dt=DT)
        rw.reset(np.array([1.0, 1.0]), np.zeros(2))
        _walk(rw, [(1, 1)] * 200, vx=0.0)  # stands 2 s, never a new contact
        rw.finish()
        assert rw.terms.n_steps == 0 and rw.terms.steps == 0.0
        assert rw.terms.vel == pytest.approx(expected_vel)  # |sum (0 - 1.3) dt| over the open footstep
