"""The compliant-tendon muscles in the step loop: Episode, sensor adapter, recorder, scenario switch."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from gaitsim.control import SensorAdapter
from gaitsim.errors import ConfigError
from gaitsim.model import build_model
from gaitsim.model import compliant as C
from gaitsim.model.probes import STANDING_POSE, held_model, place_on_ground
from gaitsim.scenario import Scenario, scenario_from_toml
from gaitsim.simulation.episode import Episode
from gaitsim.simulation.initial_state import INIT_STATE_PARAMS
from gaitsim.simulation.rollout import model_for, run_episode

DEFAULT_INIT_STATE = INIT_STATE_PARAMS.nominal  # a walking instant at 1.2 m/s


@pytest.fixture(scope="module")
def gm():
    return build_model(muscle_model="compliant")


def test_scenario_switch_builds_the_compliant_model():
    s = scenario_from_toml('[model]\nmuscle = "compliant"\n')
    assert s.model.muscle == "compliant"
    assert 'muscle = "compliant"' in s.to_toml()  # stored in every results file with the scenario
    assert model_for(s).muscle_model == "compliant"
    assert model_for(Scenario()).muscle_model == "rigid"
    with pytest.raises(ConfigError, match="model.muscle"):
        scenario_from_toml('[model]\nmuscle = "hill"\n')


def test_episode_steps_the_fibres_at_the_physics_rate(gm):
    """One control interval = 4 physics steps, each a fibre update: the activation after one interval
    equals 4 explicit steps of the activation law, and the applied force is the muscles' tendon force."""
    ep = Episode(gm)
    ep.reset(DEFAULT_INIT_STATE)
    ep.set_activation(np.full(18, 0.2))
    assert np.allclose(ep.activation, 0.2)
    expected = C.CompliantMuscles.for_model(gm)
    expected.activation[:] = 0.2
    for _ in range(4):
        expected.activate(np.full(18, 0.6))
    assert ep.step(np.full(18, 0.6)) is None
    assert np.array_equal(ep.activation, expected.activation)
    assert np.array_equal(-ep.data.actuator_force, ep.muscles.tendon_force)


def test_adapter_reads_the_compliant_fibres(gm):
    ep = Episode(gm)
    ep.reset(DEFAULT_INIT_STATE)
    ep.set_activation(np.full(18, 0.3))
    ep.step(np.full(18, 0.3))
    obs = SensorAdapter(gm, ep.muscles).read(ep.data)
    assert np.array_equal(obs.muscle_length, ep.muscles.fibre_length)
    assert np.array_equal(obs.muscle_velocity, ep.muscles.fibre_velocity)
    assert np.array_equal(obs.muscle_force, ep.muscles.fibre_force)
    assert obs.muscle_length is not ep.muscles.fibre_length  # a sample, not a view of the live state
    with pytest.raises(ValueError, match="compliant"):
        SensorAdapter(gm)


def test_rollout_records_tendon_force_and_activation():
    s = Scenario().replace(model={"muscle": "compliant"}, task={"duration": 0.3})
    out = run_episode(s, np.full(37, 0.5), DEFAULT_INIT_STATE, record=True)
    tr = out.trajectory
    assert tr.force.shape == (len(tr.time), 18) and np.all(tr.force >= 0)
    assert np.all((tr.activation >= 0) & (tr.activation <= 1)) and tr.activation.std() > 0
    again = run_episode(s, np.full(37, 0.5), DEFAULT_INIT_STATE, record=True)
    assert np.array_equal(tr.qpos, again.trajectory.qpos) and np.array_equal(tr.force, again.trajectory.force)


def test_twenty_seconds_of_random_excitation_stay_finite(gm):
    """New uniform excitations every 10 ms for 20 s (the model falls and flails): no numerical failure."""
    ep = Episode(gm, fall_height=-1e9)
    ep.reset(DEFAULT_INIT_STATE)
    rng = np.random.default_rng(0)
    for _ in range(2000):
        assert ep.step(rng.uniform(0.0, 1.0, 18)) is None
    assert np.isfinite(ep.data.qpos).all() and np.isfinite(ep.muscles.fibre_length).all()
    assert np.all(ep.muscles.fibre_length >= ep.muscles.params.min_fibre_length)


def test_passive_drop_stays_finite(gm):
    ep = Episode(gm, fall_height=-1e9)
    ep.reset(DEFAULT_INIT_STATE)
    for _ in range(300):
        assert ep.step(np.zeros(18)) is None
    assert ep.data.qpos[gm.qpos_adr["pelvis_ty"]] < 0.6  # it collapsed, and stayed finite
    assert np.isfinite(ep.muscles.tendon_force).all()


def test_numerical_failure_is_a_fall_with_a_reason(gm):
    ep = Episode(gm)
    ep.reset(DEFAULT_INIT_STATE)
    ep.muscles.fibre_length[3] = np.nan
    assert ep.step(np.full(18, 0.1)) == "numerical failure (non-finite muscle state)"


def test_quiet_standing_holds_static_equilibrium(gm):
    """Joints held standing, activation 0.2, 3 s: tendon forces settle (GAS/SOL's compliant fibres take
    about a second), stay constant, equal the static equilibrium at the held MTU lengths, and the feet
    carry body weight."""
    model = held_model(gm, STANDING_POSE)
    data = mujoco.MjData(model)
    place_on_ground(gm, model, data, STANDING_POSE)
    mujoco.mj_forward(model, data)
    mus = C.CompliantMuscles.for_model(gm)
    mus.reset(data.actuator_length, 0.2)
    forces = []
    for _ in range(300):
        C.step(model, data, mus, np.full(18, 0.2), 4)
        forces.append(mus.tendon_force.copy())
    forces = np.array(forces) / mus.params.fmax
    print(f"quiet standing: drift over the last 0.5 s {np.abs(forces[-50:] - forces[-1]).max():.1e} F_max")
    assert np.abs(forces[-50:] - forces[-1]).max() < 1e-5
    equilibrium = C.CompliantMuscles.for_model(gm)
    equilibrium.reset(data.actuator_length, 0.2)
    assert np.abs(forces[-1] - equilibrium.tendon_force / mus.params.fmax).max() < 1e-4
    vertical = gm.foot_grf(data)[:, 1].sum() / gm.body_weight
    assert vertical == pytest.approx(1.0, abs=0.02)
