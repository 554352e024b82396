"""Speed sweeps: outward order from the seed speed, each step seeded from its neighbour, resumable."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from counting_executor import CountingExecutor

from gaitsim.optimize.executors import InlineExecutor
from gaitsim.optimize.job import optimize_to_results
from gaitsim.optimize.sweep import achieved_speed, plan_sweep, run_sweep, stage_path
from gaitsim.results import read_results
from gaitsim.scenario import Scenario


def test_plan_goes_outward_from_the_seed_speed(tmp_path):
    steps = plan_sweep([1.1, 1.8, 1.27, 1.45, 1.62], 1.45, Path("free.h5"), tmp_path)
    assert [s.speed for s in steps] == [1.45, 1.62, 1.8, 1.27, 1.1]
    starts = {s.speed: s.start.name for s in steps}
    assert starts == {
        1.45: "free.h5",
        1.62: "speed_1.45.h5",
        1.8: "speed_1.62.h5",
        1.27: "free.h5",
        1.1: "speed_1.27.h5",
    }


def test_smoke_sweep_seeds_each_speed_and_reuses_finished_ones(tmp_path):
    base = Scenario().replace(task={"duration": 0.5}, optimizer={"popsize": 4, "generations": 1, "seed": 2})
    seed = tmp_path / "seed.h5"
    optimize_to_results(base, seed, executor=InlineExecutor())
    steps = plan_sweep([1.2, 1.4], 1.3, seed, tmp_path / "sweep")
    executor = CountingExecutor()
    outcomes = run_sweep(base, steps, executor=executor)
    results = [o.results for o in outcomes]
    assert executor.calls == 2 * 4  # both speeds evaluated on the one executor passed in
    assert [r.target_speed for r in results] == [1.4, 1.2]
    assert [o.output for o in outcomes] == [s.output for s in steps] and {o.stages for o in outcomes} == {1}
    for step in steps:
        res = read_results(step.output)
        assert "[task]" in res.scenario_toml and f"target_speed = {step.speed}" in res.scenario_toml
        assert str(step.start) in res.scenario_toml  # seeded from its neighbour / the seed
    mtime = steps[0].output.stat().st_mtime_ns
    again = run_sweep(base, steps, executor=executor)  # finished speeds are not run again
    assert executor.calls == 2 * 4
    assert steps[0].output.stat().st_mtime_ns == mtime
    assert np.array_equal(again[0].results.params, results[0].params)


def test_a_speed_short_of_its_target_runs_further_stages_and_the_next_speed_starts_from_the_last(tmp_path):
    from gaitsim.optimize.defaults import TARGET_SCENARIO
    from gaitsim.paths import reference_file
    from gaitsim.scenario import load_scenario

    base = load_scenario(reference_file(*TARGET_SCENARIO)).replace(
        task={"duration": 0.5},
        optimizer={
            "popsize": 4,
            "generations": 1,
            "evaluations": 1,
            "selection_trials": 0,
            "selection_push_phases": 0,
        },
    )
    seed = reference_file("solutions", "speed_1.45.h5")  # walks: a stage ends on its feet
    steps = plan_sweep([1.0, 0.8], 1.45, seed, tmp_path / "sweep")
    executor = CountingExecutor()
    # half a second from a 1.45 m/s walk is nowhere near 1.0 m/s: each speed runs both stages
    outcomes = run_sweep(base, steps, executor=executor, max_stages=2, tolerance=0.01)
    assert executor.calls == 2 * 2 * 4
    for o in outcomes:
        assert not o.results.fell and o.stages == 2
        assert o.output == stage_path(o.step.output, 2)
        assert o.output.name == f"speed_{o.step.speed:.2f}_stage2.h5"
        assert abs(achieved_speed(o.results) - o.step.speed) > 0.01
        assert o.speed == achieved_speed(o.results)  # the outcome carries the speed it was judged by
        second = read_results(o.output).scenario_toml
        assert f'start = "{o.step.output}"' in second  # stage 2 starts where stage 1 ended ...
        assert f"target_speed = {o.step.speed}" in second
    third = read_results(steps[1].output).scenario_toml
    assert f'start = "{outcomes[0].output}"' in third  # ... and 0.8 starts from 1.0's last stage
    again = run_sweep(base, steps, executor=executor, max_stages=2)  # resumed: nothing runs again
    assert executor.calls == 2 * 2 * 4 and [o.output for o in again] == [o.output for o in outcomes]
    # a tolerance every walk meets stops after one stage
    assert [o.stages for o in run_sweep(base, steps, executor=executor, tolerance=10.0)] == [1, 1]


def test_a_shipped_parameters_only_walk_at_its_target_is_measured_by_replay_not_run_again(tmp_path):
    import shutil

    from gaitsim.paths import reference_file

    shipped = reference_file("solutions", "speed_1.45.h5")  # parameters only: walks 1.43 m/s when replayed
    (tmp_path / "sweep").mkdir()
    shutil.copy(shipped, tmp_path / "sweep" / "speed_1.45.h5")
    steps = plan_sweep([1.45], 1.45, shipped, tmp_path / "sweep")
    executor = CountingExecutor()
    [o] = run_sweep(Scenario(), steps, executor=executor, max_stages=3, tolerance=0.05)
    assert executor.calls == 0 and o.stages == 1 and o.results.trajectory is None
    assert abs(achieved_speed(o.results, o.output) - 1.45) <= 0.05
    assert np.isnan(achieved_speed(o.results))  # without the file a parameters-only result has no speed
