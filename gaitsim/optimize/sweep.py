"""Speed sweeps as the paper ran them: from one solved speed, outward to the lowest and highest.

Each target speed is optimized with J_vel active, started from the solution of its neighbour nearer
the seed speed (e.g. 1.45 -> 1.27 -> 1.10 and 1.45 -> 1.62 -> 1.80). Every speed is an ordinary
``optimize_to_results`` run with its own results file and checkpoint, so an interrupted sweep
resumes where it stopped and finished speeds are not run again.

A walk that ends a stage short of its target (session 13: the push-off family gains only 0.05-0.1 m/s per
30-generation stage upward) may run further stages at the same target, each from the last
(``max_stages``), until its speed over the last 10 s is within ``tolerance``; the next speed starts from
the last stage. Stage ``k > 1`` of ``speed_1.62.h5`` is ``speed_1.62_stage<k>.h5``.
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
from gaitsim.simulation.replay import achieved_speed
from gaitsim.walking import TARGET_SPEED_BAND, on_target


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


@dataclass(frozen=True)
class SweepOutcome:
    """What one speed of a sweep ended with: the last stage run is the walk the speed stands for."""

    step: SweepStep
    output: Path  #: the last stage's results file (``step.output`` unless further stages ran)
    results: Results
    stages: int
    speed: float  #: m/s over the last 10 s of the last stage (NaN for a fall), measured once


def stage_path(output: Path, stage: int) -> Path:
    """Stage 1 writes the step's own file; stage ``k`` writes ``<stem>_stage<k>.h5`` beside it."""
    return output if stage == 1 else output.with_name(f"{output.stem}_stage{stage}{output.suffix}")


def run_sweep(
    base: Scenario,
    steps: Sequence[SweepStep],
    *,
    executor: Executor,
    max_stages: int = 1,
    tolerance: float = TARGET_SPEED_BAND,
    on_step: Callable[[SweepOutcome], None] | None = None,
    **progress,
) -> list[SweepOutcome]:
    """Optimize each step in order on ``executor`` (one for the whole sweep); a stage whose output exists
    (and has no checkpoint left) is reused. A step runs up to ``max_stages`` stages at its target, each
    from the last, stopping at the first whose speed is within ``tolerance`` m/s (or that fell)."""
    if max_stages < 1 or tolerance <= 0:
        raise ConfigError(f"--max-stages must be >= 1 and --tolerance > 0, got {max_stages}, {tolerance}")
    last_stage: dict[Path, Path] = {}  # a step's planned output -> its last stage (the next step's start)
    done: list[SweepOutcome] = []
    for step in steps:
        start = last_stage.get(step.start, step.start)
        for stage in range(1, max_stages + 1):
            out = stage_path(step.output, stage)
            name = f"speed_{step.speed:.2f}" + (f"_stage{stage}" if stage > 1 else "")
            scenario = base.replace(
                name=name, task={"target_speed": step.speed}, optimizer={"start": str(start)}
            )
            res = run_or_reuse(scenario, out, executor=executor, **progress)
            start = out
            speed = achieved_speed(res, out)
            if res.fell or on_target(speed, step.speed, tolerance):
                break
        last_stage[step.output] = out
        done.append(SweepOutcome(step, out, res, stage, speed))
        if on_step is not None:
            on_step(done[-1])
    return done
