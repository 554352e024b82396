"""Speed sweeps: outward order from the seed speed, each step seeded from its neighbour, resumable."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from counting_executor import CountingExecutor

from gaitsim.optimize.executors import InlineExecutor
from gaitsim.optimize.job import optimize_to_results
from gaitsim.optimize.sweep import plan_sweep, run_sweep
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
    results = run_sweep(base, steps, executor=executor)
    assert executor.calls == 2 * 4  # both speeds evaluated on the one executor passed in
    assert [r.target_speed for r in results] == [1.4, 1.2]
    for step in steps:
        res = read_results(step.output)
        assert "[task]" in res.scenario_toml and f"target_speed = {step.speed}" in res.scenario_toml
        assert str(step.start) in res.scenario_toml  # seeded from its neighbour / the seed
    mtime = steps[0].output.stat().st_mtime_ns
    again = run_sweep(base, steps, executor=executor)  # finished speeds are not run again
    assert executor.calls == 2 * 4
    assert steps[0].output.stat().st_mtime_ns == mtime
    assert np.array_equal(again[0].params, results[0].params)
