"""How long the shipped walk search takes to find a walk (issue 10's compute figure).

python benchmarks/bench_walk_search.py [--seed N] [--generations N] [--workers N]

Runs reference_data/scenarios/walk_search.toml (compliant tendons, measure objective, nominal start, 5->20 s
horizon curriculum) and prints, per generation where something changes, the horizon, the best walk and the
wall time; then the generation and wall time of the first candidate that walked the full 20 s, and the
human-likeness figures of the best walk. One run on a shared machine: quote the figures with the machine.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from gaitsim.analysis import load_cycles
from gaitsim.analysis.human_likeness import assess_human_likeness
from gaitsim.optimize.cmaes import Optimizer, optimize
from gaitsim.optimize.executors import make_executor
from gaitsim.optimize.job import best_to_results, start_point
from gaitsim.optimize.space import SearchSpace
from gaitsim.paths import reference_file
from gaitsim.results import write_results
from gaitsim.scenario import load_scenario


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seed", type=int, default=4)
    ap.add_argument("--generations", type=int, default=120)
    ap.add_argument("--workers", type=int, default=1)
    a = ap.parse_args()
    sc = load_scenario(reference_file("scenarios", "walk_search.toml")).replace(
        optimizer={"seed": a.seed, "generations": a.generations}
    )
    opt = Optimizer(sc, start=start_point(sc.optimizer.start, SearchSpace.for_scenario(sc)))
    t0 = time.perf_counter()
    first = {}

    def report(s) -> None:
        if s.best_duration >= sc.task.duration - 1e-9 and s.horizon == sc.task.duration and not first:
            first.update(generation=s.generation, seconds=time.perf_counter() - t0)
        if s.generation % 10 == 0 or first.get("generation") == s.generation:
            print(
                f"gen {s.generation:4d}  horizon {s.horizon:4.1f} s  best {s.best:9.2f}  walked "
                f"{s.best_duration:5.2f} s at {s.best_speed:.2f} m/s  {time.perf_counter() - t0:7.1f} s wall",
                flush=True,
            )

    with make_executor(workers=a.workers) as ex:
        state = optimize(opt, ex, on_generation=report)
    wall = time.perf_counter() - t0
    if first:
        print(f"first 20 s walk: generation {first['generation']}, {first['seconds']:.0f} s wall")
    else:
        print("no 20 s walk within the budget")
    print(f"{state.generation} generations in {wall:.0f} s wall ({a.workers} worker(s))")
    with tempfile.TemporaryDirectory() as tmp:
        res = write_results(Path(tmp) / "best.h5", best_to_results(sc, state))
        h = assess_human_likeness(load_cycles(res))
        q = h.sides["r"]
        print(
            f"best: {h.speed:.2f} m/s, cadence {q.cadence:.0f}, stance knee min {q.stance_knee_min:.1f} deg, "
            f"R hip/knee/ankle {q.r.get('hip', 0):.2f}/{q.r.get('knee', 0):.2f}/{q.r.get('ankle', 0):.2f}, "
            f"{len(h.misses)} misses of the human-like criteria"
        )


if __name__ == "__main__":
    main()
