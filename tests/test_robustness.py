"""Disturbances (pushes, excitation noise) and ``gaitsim robustness`` on smoke-size runs."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from gaitsim.analysis.robustness import RobustnessSettings, plan_trials
from gaitsim.paths import reference_file
from gaitsim.results import read_results
from gaitsim.scenario import scenario_from_toml
from gaitsim.simulation.perturbation import Perturbation, Push
from gaitsim.simulation.rollout import run_episode
from gaitsim_cli.app import app

SOLUTION = reference_file("solutions", "free_speed_paper.h5")


@pytest.fixture(scope="module")
def solution():
    src = read_results(SOLUTION)
    return scenario_from_toml(src.scenario_toml).replace(task={"duration": 3.0}), src.params, src.init_state


def test_a_zero_perturbation_changes_nothing(solution):
    sc, p, x0 = solution
    a = run_episode(sc, p, x0, record=True)
    b = run_episode(sc, p, x0, record=True, perturbation=Perturbation(pushes=(Push(1.0, 0.0),)))
    assert np.array_equal(a.trajectory.qpos, b.trajectory.qpos)


def test_a_push_acts_only_from_its_start_and_moves_the_pelvis_its_way(solution):
    sc, p, x0 = solution
    ref = run_episode(sc, p, x0, record=True).trajectory
    t = ref.time
    for force in (150.0, -150.0):
        pushed = run_episode(sc, p, x0, record=True, perturbation=Perturbation(pushes=(Push(1.5, force),)))
        tr = pushed.trajectory
        before = t <= 1.5 + 1e-9
        assert np.array_equal(tr.qpos[before], ref.qpos[before])  # nothing happens before the push
        k = int(np.searchsorted(t, 1.6 - 1e-9))  # end of the 0.1 s push
        dv = tr.qvel[k, 0] - ref.qvel[k, 0]  # pelvis_tx speed change
        # impulse 15 N s on 80 kg is ~0.19 m/s if the body moved rigidly; contact and joints take part of it
        assert np.sign(dv) == np.sign(force) and 0.03 < abs(dv) < 0.3


def test_excitation_noise_is_seeded(solution):
    sc, p, x0 = solution
    runs = [
        run_episode(sc, p, x0, record=True, perturbation=Perturbation(excitation_noise=0.05, seed=s))
        for s in (1, 1, 2)
    ]
    assert np.array_equal(runs[0].trajectory.qpos, runs[1].trajectory.qpos)
    assert not np.array_equal(runs[0].trajectory.qpos, runs[2].trajectory.qpos)


def test_plan_has_pushes_at_evenly_spread_phases_both_ways(solution):
    sc, p, x0 = solution
    settings = RobustnessSettings(trials=3, push_phases=4, duration=9.0)
    specs = plan_trials(sc, p, x0, settings)
    counts = {
        name: sum(s.test == name for s in specs) for name in ("initial_state", "push", "excitation_noise")
    }
    assert counts == {"initial_state": 3, "push": 8, "excitation_noise": 3}
    times = sorted({s.perturbation.pushes[0].time for s in specs if s.test == "push"})
    gaps = np.diff(times)
    assert times[0] >= settings.settle and np.allclose(gaps, gaps[0])  # a quarter stride apart
    stride = 4 * gaps[0]
    assert 1.5 < stride < 2.2  # the shipped walk's stride is ~1.87 s
    noisy = [s.init_state for s in specs if s.test == "initial_state"]
    rel = np.abs(noisy[0][x0 != 0] / x0[x0 != 0] - 1)
    assert 0 < rel.max() < 5 * settings.noise


def test_robustness_cli_smoke_json_is_deterministic():
    args = ["robustness", str(SOLUTION), "--trials", "2", "--push-phases", "1", "--duration", "9"]
    args += ["--workers", "1", "--json"]
    first = CliRunner().invoke(app, args)
    assert first.exit_code == 0, first.output
    out = json.loads(first.output)
    tests = {t["test"]: t for t in out["tests"]}
    assert {k: v["trials"] for k, v in tests.items()} == {
        "initial_state": 2,
        "push": 2,
        "excitation_noise": 2,
    }
    for t in tests.values():
        assert t["survived"] + len(t["fall_times"]) == t["trials"]
    again = CliRunner().invoke(app, args)
    assert json.loads(again.output) == out


def test_robustness_cli_rejects_bad_settings():
    res = CliRunner().invoke(app, ["robustness", str(SOLUTION), "--trials", "0"])
    assert res.exit_code == 2
    assert "--trials must be >= 1" in res.output
