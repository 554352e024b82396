"""`gaitsim candidates`: a run's generation bests replayed and ranked by the human-likeness rules."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from gaitsim.analysis import load_cycles
from gaitsim.analysis.candidates import checkpoint_candidates, rank_candidates
from gaitsim.analysis.human_likeness import assess_human_likeness
from gaitsim.optimize.cmaes import read_checkpoint
from gaitsim.optimize.executors import InlineExecutor
from gaitsim.optimize.job import optimize_to_results
from gaitsim.paths import reference_file
from gaitsim.results import read_results
from gaitsim.scenario import scenario_from_toml
from gaitsim.simulation.replay import replay_file
from gaitsim.simulation.rollout import run_episode
from gaitsim_cli.app import app

runner = CliRunner()
REPLAY_S = 6.0  #: long enough for complete gait cycles of each side


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """Three generations around the shipped free-speed walk, wide enough that some candidates fall."""
    src = read_results(reference_file("solutions", "free_speed.h5"))
    scenario = scenario_from_toml(src.scenario_toml).replace(
        name="candidates-smoke",
        task={"duration": 3.0},
        optimizer={
            "start": str(reference_file("solutions", "free_speed.h5")),
            "popsize": 5,
            "generations": 3,
            "sigma0": 0.08,
            "evaluations": 1,
            "selection_trials": 0,
            "seed": 3,
        },
    )
    d = tmp_path_factory.mktemp("cand")
    optimize_to_results(scenario, d / "run.h5", executor=InlineExecutor())
    return d


def test_every_generation_best_is_measured_and_the_order_is_falls_then_misses_then_reward(run_dir):
    scenario, cands = checkpoint_candidates(run_dir / "run.h5.ckpt")
    state = read_checkpoint(run_dir / "run.h5.ckpt")
    assert [c.generation for c in cands] == [1, 2, 3] == [g.generation for g in state.generation_bests]
    ranked = rank_candidates(scenario, cands, InlineExecutor(), duration=REPLAY_S)
    assert sorted(q.candidate.generation for q in ranked) == [1, 2, 3]
    keys = [(q.fell, q.misses, -q.candidate.reward) for q in ranked]
    assert keys == sorted(keys)
    for q in ranked:
        # recomputed independently: the candidate's own episode, and the rules on a replay file
        ep = run_episode(scenario.replace(task={"duration": REPLAY_S}), q.candidate.params, q.candidate.init)
        assert q.fell == ep.fell and q.duration == pytest.approx(ep.duration)
        if q.quality is not None:
            assert q.misses == len(q.quality.misses) and q.quality.speed == q.speed


def test_the_command_writes_the_first_ranked_walk_and_reports_json(run_dir, tmp_path):
    out = tmp_path / "best.h5"
    r = runner.invoke(
        app, ["candidates", str(run_dir / "run.h5"), "--duration", str(REPLAY_S), "--json", "-o", str(out)]
    )
    assert r.exit_code == 0, r.output
    rows = json.loads(r.stdout)["candidates"]
    assert len(rows) == 3
    first = rows[0]
    best = read_results(out)
    assert best.provenance["kind"] == "candidate" and best.provenance["generation"] == first["generation"]
    assert best.duration == pytest.approx(first["duration_s"])
    cand = {c.generation: c for c in checkpoint_candidates(run_dir / "run.h5.ckpt")[1]}[first["generation"]]
    np.testing.assert_array_equal(best.params, cand.params)
    # the written walk is a replayable solution whose measured misses are the row's
    again = replay_file(out, tmp_path / "again.h5")
    if first["misses"] is not None:
        assert assess_human_likeness(load_cycles(again)).misses == first["misses"]


def test_a_file_that_is_no_checkpoint_is_one_line_error(tmp_path):
    junk = tmp_path / "run.h5.ckpt"
    junk.write_bytes(b"not a pickle")
    r = runner.invoke(app, ["candidates", str(junk)])
    assert r.exit_code == 2
    assert r.output.strip().splitlines() == [f"gaitsim: error: {junk}: damaged checkpoint (UnpicklingError)"]
    missing = tmp_path / "none.h5"
    r = runner.invoke(app, ["candidates", str(missing)])
    assert r.exit_code == 2
    assert r.output.strip().splitlines() == [f"gaitsim: error: {missing}: no checkpoint found"]


def test_a_target_speed_run_counts_a_walk_off_its_target_as_a_miss(tmp_path):
    """The shipped 1.45 m/s walk judged as a candidate of a 1.45, a 1.80 and a free-speed run: the same
    walk and human-likeness rules, one more miss only where its last 10 s (1.43 m/s) miss the target band."""
    from gaitsim.analysis.candidates import Candidate, measure_candidate
    from gaitsim.walking import TARGET_SPEED_BAND, final_speed

    src = read_results(reference_file("solutions", "speed_1.45.h5"))
    cand = Candidate(0, float("nan"), src.params, src.init_state)
    judged = {
        v: measure_candidate((src.scenario.replace(task={"target_speed": v}), cand, 12.0))
        for v in (1.45, 1.8, 0.0)
    }
    rules = len(judged[1.45].quality.misses)
    assert [len(q.quality.misses) for q in judged.values()] == [rules] * 3
    assert [q.off_target for q in judged.values()] == [False, True, False]
    assert [q.misses for q in judged.values()] == [rules, rules + 1, rules]
    # the rule's speed, recomputed from the replay's pelvis
    from gaitsim.model.names import COORDINATES

    walk = replay_file(reference_file("solutions", "speed_1.45.h5"), tmp_path / "w.h5", duration=12.0)
    tr = read_results(walk).trajectory
    final = final_speed(tr.time, tr.qpos[:, COORDINATES.index("pelvis_tx")], 12.0)
    assert abs(final - 1.45) <= TARGET_SPEED_BAND < abs(final - 1.8)
