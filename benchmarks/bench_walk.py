"""Speed of a controlled walk and of one CMA-ES generation, on this machine.

Prints, for a shipped solution (default: the free-speed one):
- real-time factor of one controlled walk (10 s by default) on one core, best of 3;
- the split between MuJoCo's own stepping (the same excitations replayed open loop) and the
  control loop around it (sensors, reflexes, reward, checks);
- wall time of one generation (popsize walks) on the local process pool (all cores), and the
  1000-generation wall time that implies if every individual walked the full horizon.

    python benchmarks/bench_walk.py [--solution PATH] [--seconds 10] [--workers N] [--popsize 16]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from gaitsim.optimize.evaluate import Candidate, evaluate
from gaitsim.optimize.executors import default_workers, make_executor
from gaitsim.paths import reference_file
from gaitsim.results import read_results
from gaitsim.scenario import scenario_from_toml
from gaitsim.simulation.episode import Episode
from gaitsim.simulation.rollout import model_for, run_episode


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--solution", type=Path, default=None)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--workers", type=int, default=default_workers())
    ap.add_argument("--popsize", type=int, default=16)
    args = ap.parse_args()
    solution = args.solution or sorted(reference_file("solutions").glob("free_speed*.h5"))[0]
    src = read_results(solution)
    scenario = scenario_from_toml(src.scenario_toml).replace(task={"duration": args.seconds})
    gm = model_for(scenario)
    print(f"solution {solution.name}; timestep {gm.model.opt.timestep * 1e3:.1f} ms, control 10 ms")

    walls = []
    for _ in range(3):
        t0 = time.perf_counter()
        out = run_episode(scenario, src.params, src.init_state)
        walls.append(time.perf_counter() - t0)
    wall = min(walls)
    rec = run_episode(scenario, src.params, src.init_state, record=True).trajectory
    print(
        f"controlled walk : {out.duration:.1f} s simulated in {wall * 1e3:.1f} ms -> "
        f"{out.duration / wall:.0f}x real time (1 core, best of 3){'  [fell]' if out.fell else ''}"
    )

    # The same excitations, open loop: MuJoCo's stepping alone.
    ep = Episode(gm, control_dt=scenario.task.control_dt)
    ep.reset(src.init_state)
    ep.set_activation(rec.excitation[0])
    t0 = time.perf_counter()
    for u in rec.excitation[:-1]:
        ep.step(u)
    physics = time.perf_counter() - t0
    share = physics / wall
    print(
        f"  MuJoCo stepping: {physics * 1e3:.1f} ms ({100 * share:.0f} %), control loop around it: "
        f"{(wall - physics) * 1e3:.1f} ms ({100 * (1 - share):.0f} %), "
        f"{(wall - physics) / rec.time.size * 1e6:.1f} us per control step"
    )

    offsets = np.zeros((1, src.init_state.size))
    cands = [Candidate(scenario, src.params, src.init_state, offsets)] * args.popsize
    with make_executor(workers=args.workers) as ex:
        list(ex.map(evaluate, cands[: args.workers]))  # warm the workers (model build)
        t0 = time.perf_counter()
        evals = list(ex.map(evaluate, cands))
        gen = time.perf_counter() - t0
    sim = sum(e.duration for e in evals)
    print(
        f"one generation  : {args.popsize} walks x {args.seconds:.0f} s on {args.workers} workers in "
        f"{gen:.2f} s ({sim / gen:.0f} simulated s per wall s)"
    )
    print(f"1000 generations: {1000 * gen / 60:.1f} min if every walk lasted the full {args.seconds:.0f} s")


if __name__ == "__main__":
    main()
