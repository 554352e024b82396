"""Turn an optimization's results file into a small parameters-only solution file for shipping.

    python tools/ship_solution.py runs/free.h5 reference_data/solutions/free_speed.h5

Keeps the root attributes (scenario, seed, version, reward, provenance), the solution and the
optimization history; drops the time series (``gaitsim replay`` brings them back bit for bit).
The reward stored is that of a fresh replay with the current model, which is what tests compare.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

from gaitsim.analysis.walk_check import assess_walk
from gaitsim.results import read_results, write_results
from gaitsim.simulation.replay import replay


def main(src: str, dst: str) -> None:
    res = read_results(src)
    again = replay(src)
    shipped = dataclasses.replace(
        res,
        trajectory=None,
        events={},
        reward=again.reward,
        fell=again.fell,
        fall_reason=again.fall_reason,
        duration=again.duration,
        provenance={
            **res.provenance,
            "model_sha256": again.provenance["model_sha256"],
            "source": Path(src).name,
        },
    )
    write_results(dst, shipped)
    a = assess_walk(again)
    print(f"wrote {dst}: reward {again.reward['total']:.3f}, {a.verdict}, {a.speed:.3f} m/s")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
