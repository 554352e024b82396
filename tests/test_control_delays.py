"""Neural delays: an impulse in one sensor reaches its muscle exactly the delay later, no sooner."""

from __future__ import annotations

import math

import pytest
from test_control_reflex import params  # targets nominal, gains zero

from gaitsim.control import Observation, ReflexController, delay_steps, muscle_index


@pytest.mark.parametrize(
    ("delay", "dt", "steps"),
    [
        (0.005, 0.01, 1),  # hip at the paper's 100 Hz: rounded up to 10 ms
        (0.010, 0.01, 1),
        (0.020, 0.01, 2),
        (0.005, 0.005, 1),
        (0.020, 0.005, 4),
        (0.010, 0.001, 10),  # 0.01/0.001 is 10.000000000000002 in floats: must not become 11
        (0.005, 0.002, 3),
        (0.0, 0.01, 0),
    ],
)
def test_delay_steps_round_up(delay, dt, steps):
    assert delay_steps(delay, dt) == steps


def impulse_response(p, make_obs, muscle: str, *, delays: bool, dt: float, k: int = 5) -> list[int]:
    """Steps at which ``muscle`` (right leg) leaves baseline when the sensor pulses at step ``k`` only."""
    ctrl = ReflexController(p, delays=delays, control_dt=dt)
    ctrl.reset(make_obs(False))
    active = []
    for i in range(30):
        u = ctrl.step(make_obs(i == k))
        if u[muscle_index(muscle, 0)] > 0.01:
            active.append(i)
    return active


def stance_obs(pulse: bool, *, theta: float = 0.0, force: tuple[str, float] | None = None) -> Observation:
    o = Observation(load=[1.0, 0.0], theta=theta if pulse else 0.0)
    if pulse and force is not None:
        o.muscle_force[muscle_index(force[0], 0)] = force[1]
    return o


@pytest.mark.parametrize(
    ("gain", "muscle", "pulse", "dt", "expected_delay_steps"),
    [
        ("SOL_1_FG", "soleus", {"force": ("soleus", 0.5)}, 0.01, 2),  # ankle 20 ms
        ("GAS_2_FG", "gastroc", {"force": ("gastroc", 0.5)}, 0.005, 4),
        ("VAS_1_FG", "vasti", {"force": ("vasti", 0.5)}, 0.01, 1),  # knee 10 ms
        ("RF_1_FG", "rect_fem", {"force": ("rect_fem", 0.5)}, 0.001, 10),
        ("GLU_3_PG", "glut_max", {"theta": 0.5}, 0.01, 1),  # hip 5 ms -> one 10 ms step
        ("GLU_3_PG", "glut_max", {"theta": 0.5}, 0.005, 1),
        ("GLU_3_PG", "glut_max", {"theta": 0.5}, 0.001, 5),
    ],
)
def test_impulse_appears_exactly_after_the_delay(gain, muscle, pulse, dt, expected_delay_steps):
    p = params(**{gain: 1.0})

    def make(on: bool) -> Observation:
        return stance_obs(on, **pulse)

    assert impulse_response(p, make, muscle, delays=True, dt=dt) == [5 + expected_delay_steps]
    assert impulse_response(p, make, muscle, delays=False, dt=dt) == [5]


def test_hamstrings_follow_the_hip_delay_through_glu():
    p = params(GLU_3_PG=1.0, HAM_3_GLU=1.0)
    response = impulse_response(p, lambda on: stance_obs(on, theta=0.5), "hamstrings", delays=True, dt=0.005)
    assert response == [6]


def test_delayed_reflexes_keep_the_state_machine_current():
    # lift-off is seen at once; only the reflex inputs are old
    ctrl = ReflexController(params(SOL_1_FG=1.0), delays=True)
    stand = Observation(load=[1.0, 1.0])
    stand.muscle_force[muscle_index("soleus", 0)] = 0.5
    ctrl.reset(stand)
    ctrl.step(stand)
    lifted = Observation(load=[0.0, 1.0])
    lifted.muscle_force[muscle_index("soleus", 0)] = 0.5
    u = ctrl.step(lifted)
    assert ctrl.phase == ("swing", "stance")
    assert u[muscle_index("soleus", 0)] == 0.01  # stance-gated: off in swing at once


def test_delay_line_starts_filled_with_the_reset_observation():
    o = Observation(load=[1.0, 0.0])
    o.muscle_force[muscle_index("soleus", 0)] = 0.5
    ctrl = ReflexController(params(SOL_1_FG=1.0), delays=True)
    ctrl.reset(o)
    assert ctrl.step(o)[muscle_index("soleus", 0)] == pytest.approx(0.01 + 1.2 * 0.5)
    assert ctrl.delay_steps == {"hip": 1, "knee": 1, "ankle": 2}
    assert math.isclose(ctrl.control_dt, 0.01)
