"""Robustness across seeds: for each optimization results file, when it first walked the horizon and how.

python tools/seed_report.py runs/free_s1.h5 runs/free_s2.h5 runs/free_s3.h5
"""

from __future__ import annotations

import sys

import numpy as np

from gaitsim.analysis.walk_check import assess_walk
from gaitsim.results import read_results
from gaitsim.scenario import scenario_from_toml


def main(paths: list[str]) -> None:
    print(
        f"{'file':28s} {'seed':>4s} {'gens':>5s} {'1st full':>8s} {'best gen':>8s} {'reward':>8s} "
        f"{'speed':>6s} {'CV %':>6s} {'steps':>5s}  verdict"
    )
    for p in paths:
        res = read_results(p)
        horizon = scenario_from_toml(res.scenario_toml).task.duration
        dur = np.asarray(res.optimization.get("best_duration", []))
        full = np.flatnonzero(dur >= horizon - 1e-9)
        first = int(full[0]) + 1 if full.size else -1
        a = assess_walk(res)
        print(
            f"{p:28s} {res.seed:4d} {dur.size:5d} {first:8d} {res.provenance.get('best_generation', -1):8d} "
            f"{res.reward['total']:8.2f} {a.speed:6.2f} {100 * a.stride_speed_cv:6.1f} {a.footsteps:5d}"
            f"  {a.verdict}"
        )


if __name__ == "__main__":
    main(sys.argv[1:])
