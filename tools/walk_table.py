"""One row per optimization result: does it walk 20 s and 60 s, and how human-like is it.

python tools/walk_table.py runs/exp/H2_s1.h5 runs/exp/H2_s2.h5 ...   (results files of `gaitsim simulate`)

For each file: best generation, replay of 20 s and of 60 s (fell at?), speed over the last 10 s of the
20 s replay, and the human-likeness figures of `gaitsim quality` (right side; left in brackets).
"""

from __future__ import annotations

import sys
from pathlib import Path

from gaitsim.analysis.human_likeness import assess_human_likeness
from gaitsim.analysis.sources import results_cycles
from gaitsim.model import COORDINATES
from gaitsim.results import read_results
from gaitsim.simulation.replay import replay
from gaitsim.walking import final_speed


def row(path: str) -> str:
    src = read_results(path)
    best = src.provenance.get("best_generation", "?")
    r20 = replay(path, duration=20.0)
    r60 = replay(path, duration=60.0)
    walked = "20 s" if not r20.fell else f"fell {r20.duration:.1f} s"
    walked60 = "60 s" if not r60.fell else f"fell {r60.duration:.1f} s"
    tr = r20.trajectory
    x = tr.qpos[:, COORDINATES.index("pelvis_tx")]
    speed = final_speed(tr.time, x, r20.duration)
    out = f"{Path(path).name}: best gen {best}; {walked}; {walked60}; {speed:.2f} m/s"
    cycles = None if r20.fell or r20.duration < 6 else results_cycles(r20)
    if cycles is None:
        return out
    h = assess_human_likeness(cycles)
    q, ql = h.sides["r"], h.sides["l"]
    out += (
        f"; cadence {q.cadence:.0f}; stance knee {q.stance_knee_min:.0f} ({ql.stance_knee_min:.0f}) deg;"
        f" heel-first {q.heel_first_pct:.0f} %; hip range {q.hip_range:.0f} deg;"
        f" vGRF {q.vgrf_peak1:.2f}/{q.vgrf_dip:.2f}/{q.vgrf_peak2:.2f};"
        f" SOL/GAS late {q.solgas_late_pct:.0f} %; R {q.r.get('hip', 0):.2f}/{q.r.get('knee', 0):.2f}/"
        f"{q.r.get('ankle', 0):.2f}; misses {len(h.misses)}"
    )
    return out


def main(paths: list[str]) -> None:
    for p in paths:
        print(row(p), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
