"""Speed sweeps as the paper ran them: from one solved speed, outward to the lowest and highest.

Each target speed is optimized with J_vel active, started from the solution of its neighbour nearer
the seed speed (e.g. 1.45 -> 1.27 -> 1.10 and 1.45 -> 1.62 -> 1.80). Every speed is an ordinary
``optimize_to_results`` run with its own results file and checkpoint, so an interrupted sweep
resumes where it stopped and finished speeds are not run again.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path

from gaitsim.errors import ConfigError
from gaitsim.optimize.job import run_or_reuse
from gaitsim.results import Results
from gaitsim.scenario import Scenario


@dataclass(frozen=True)
class SweepStep:
    """One speed of a sweep: its target, where it starts from and where it writes."""

    speed: float  #: m/s
    start: Path  #: solution it is seeded from
    output: Path


def plan_sweep(
    speeds: Sequence[float], seed_speed: float, seed_solution: Path, out_dir: Path
) -> list[SweepStep]:
    """Order speeds outward from ``seed_speed``; each step starts from its inner neighbour's output."""
    if not speeds:
        raise ConfigError("a sweep needs at least one speed")
    if any(not 0 < v < 5 for v in speeds):
        raise ConfigError(f"sweep speeds must be in (0, 5) m/s, got {list(speeds)}")
    ordered = sorted(set(float(v) for v in speeds))
    lower = sorted((v for v in ordered if v < seed_speed), reverse=True)
    upper = sorted(v for v in ordered if v >= seed_speed)
    steps: list[SweepStep] = []
    for branch in (upper, lower):
        start = seed_solution
        for v in branch:
            out = out_dir / f"speed_{v:.2f}.h5"
            steps.append(SweepStep(v, start, out))
            start = out
    return steps


def run_sweep(
    base: Scenario,
    steps: Sequence[SweepStep],
    *,
    executor: Executor,
    on_step: Callable[[SweepStep, Results], None] | None = None,
    **progress,
) -> list[Results]:
    """Optimize each step in order on ``executor`` (one for the whole sweep); a step whose output exists
    (and has no checkpoint left) is reused."""
    done: list[Results] = []
    for step in steps:
        scenario = base.replace(
            name=f"speed_{step.speed:.2f}",
            task={"target_speed": step.speed},
            optimizer={"start": str(step.start)},
        )
        res = run_or_reuse(scenario, step.output, executor=executor, **progress)
        done.append(res)
        if on_step is not None:
            on_step(step, res)
    return done
