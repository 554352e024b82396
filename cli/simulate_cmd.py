"""``gaitsim simulate`` (optimize a scenario) and ``gaitsim replay`` (re-simulate a stored solution)."""

from __future__ import annotations

import json
import time
import tomllib
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from gaitsim.analysis.candidates import count_misses
from gaitsim.errors import ConfigError
from gaitsim.model import parse_weakness
from gaitsim.optimize.cmaes import GenerationSummary, Optimizer
from gaitsim.optimize.defaults import condition_name, default_scenario
from gaitsim.optimize.executors import make_executor
from gaitsim.optimize.job import optimize_to_results
from gaitsim.results import write_results
from gaitsim.scenario import Scenario, load_scenario
from gaitsim.simulation.replay import achieved_speed, replay, solution_summary
from gaitsim.walking import TARGET_SPEED_BAND, on_target
from gaitsim_cli.options import (
    HorizonOption,
    JsonOption,
    OutOption,
    QuietOption,
    RobustnessTrialsOption,
    SchedulerOption,
    SetOption,
    SpeedOption,
    WeakOption,
    WorkersOption,
)

#: exit status of an optimization whose best candidate still falls (the file is written, flagged)
EXIT_NO_WALK = 4


def _parse_speed(text: str) -> float:
    if text.strip().lower() == "free":
        return 0.0
    try:
        value = float(text)
    except ValueError:
        raise ConfigError(f"--speed must be a number in m/s or 'free', got {text!r}") from None
    if not 0.0 < value < 5.0:
        raise ConfigError(f"--speed must be in (0, 5) m/s or 'free', got {text!r}")
    return value


def _parse_set(items: list[str]) -> dict[str, dict]:
    """``--set section.key=value`` (value in TOML syntax) -> scenario overrides."""
    out: dict[str, dict] = {}
    for item in items:
        key, sep, value = item.partition("=")
        section, dot, field = key.strip().partition(".")
        if not sep or not dot:
            raise ConfigError(f"--set {item!r} is not SECTION.KEY=VALUE (e.g. reward.min_step_length=0.2)")
        try:
            parsed = tomllib.loads(f"v = {value.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            parsed = value.strip()
        out.setdefault(section, {})[field] = parsed
    return out


def _check_output(out: Path) -> None:
    if out.suffix.lower() not in (".h5", ".hdf5"):
        raise ConfigError("the output must be an HDF5 results file ending in .h5", out)
    if out.exists() and out.is_dir():
        raise ConfigError("output path is a directory", out)


def build_scenario(scenario_file: Path | None, **overrides) -> Scenario:
    """The scenario file, or the default for the condition asked for (:mod:`gaitsim.optimize.defaults`),
    with command-line overrides applied (see :func:`with_overrides`)."""
    if scenario_file:
        return with_overrides(load_scenario(scenario_file), **overrides)
    speed, weak = overrides.get("speed"), overrides.get("weak")
    init = overrides.get("init")
    base = default_scenario(
        target_speed=_parse_speed(speed) if speed is not None else None,
        weakness=parse_weakness(weak) if weak else None,
        # a missing --init file is reported by with_overrides, in the command's own words
        start=init if init is not None and Path(init).is_file() else None,
    )
    scenario = with_overrides(base, **overrides)
    return scenario.replace(name=condition_name(scenario))


def with_overrides(
    scenario: Scenario,
    *,
    speed: str | None = None,
    weak: list[str] | None = None,
    generations: int | None = None,
    popsize: int | None = None,
    duration: float | None = None,
    seed: int | None = None,
    init: Path | None = None,
    sets: list[str] | None = None,
) -> Scenario:
    """``scenario`` with the command-line flags that were given applied (``--set`` first, flags win)."""
    over: dict[str, dict] = _parse_set(sets or [])
    if speed is not None:
        over.setdefault("task", {})["target_speed"] = _parse_speed(speed)
    if duration is not None:
        over.setdefault("task", {})["duration"] = duration
    if weak:
        over.setdefault("model", {})["weakness"] = parse_weakness(weak)
    opt = over.setdefault("optimizer", {})
    for key, value in (("generations", generations), ("popsize", popsize), ("seed", seed)):
        if value is not None:
            opt[key] = value
    if init is not None:
        if not init.is_file():
            raise ConfigError("--init solution file not found", init)
        opt["start"] = str(init)
    return scenario.replace(**{k: v for k, v in over.items() if v})


class _ProgressDisplay:
    """rich progress: generation, best and mean reward, speed of the best, ETA."""

    def __init__(self, console: Console, total: int) -> None:
        self.progress = Progress(
            TextColumn("[bold]CMA-ES"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("best {task.fields[best]:>8.2f}  mean {task.fields[mean]:>8.2f}"),
            TextColumn("{task.fields[speed]:.2f} m/s  {task.fields[dur]:.1f} s"),
            TimeElapsedColumn(),
            TimeRemainingColumn(),
            console=console,
            transient=False,
        )
        self.total = total
        self.task = None

    def start(self, opt: Optimizer) -> None:
        self.progress.start()
        self.task = self.progress.add_task(
            "cma", total=self.total, completed=opt.state.generation, best=0.0, mean=0.0, speed=0.0, dur=0.0
        )

    def update(self, s: GenerationSummary) -> None:
        self.progress.update(
            self.task,
            completed=s.generation,
            best=s.best_ever,
            mean=s.mean,
            speed=s.best_speed,
            dur=s.best_duration,
        )

    def stop(self) -> None:
        self.progress.stop()


def simulate(
    scenario_file: Annotated[
        Path | None,
        typer.Argument(
            help="Scenario TOML file. Default: the walk search at free speed; with --speed or --weak, a "
            "continuation from the nearest shipped walk; the paper's literal recipe is "
            "reference_data/scenarios/paper.toml."
        ),
    ] = None,
    output: OutOption = Path("sim.h5"),
    speed: SpeedOption = None,
    weak: WeakOption = None,
    generations: Annotated[int | None, typer.Option(help="CMA-ES generations (paper: 1000).")] = None,
    popsize: Annotated[int | None, typer.Option(help="CMA-ES population size (paper: 16).")] = None,
    duration: HorizonOption = None,
    seed: Annotated[int | None, typer.Option(help="Seed of the random start and of CMA-ES.")] = None,
    init: Annotated[
        Path | None, typer.Option(help="Start from this solution/results file instead of random values.")
    ] = None,
    workers: WorkersOption = None,
    scheduler: SchedulerOption = None,
    resume: Annotated[bool, typer.Option(help="Continue the run checkpointed beside OUTPUT.")] = False,
    set_: SetOption = None,
    quiet: QuietOption = False,
    json_out: JsonOption = False,
) -> None:
    """Find controller parameters by CMA-ES for a scenario and write the best walk to a results file."""
    _check_output(output)
    scenario = build_scenario(
        scenario_file,
        speed=speed,
        weak=weak,
        generations=generations,
        popsize=popsize,
        duration=duration,
        seed=seed,
        init=init,
        sets=set_,
    )
    console = Console(stderr=True)
    display = None if (quiet or json_out) else _ProgressDisplay(console, scenario.optimizer.generations)
    t0 = time.perf_counter()
    try:
        with make_executor(workers=workers, scheduler=scheduler) as executor:
            res = optimize_to_results(
                scenario,
                output,
                executor=executor,
                resume=resume,
                on_start=display.start if display else None,
                on_generation=display.update if display else None,
                judge=count_misses,
            )
    except KeyboardInterrupt:
        if display:
            display.stop()
        typer.echo(
            f"gaitsim: interrupted; the checkpoint is kept — continue with the same command plus --resume "
            f"({output})",
            err=True,
        )
        raise typer.Exit(130) from None
    finally:
        if display:
            display.stop()
    summary = solution_summary(res)
    summary["output"] = str(output)
    summary["wall_seconds"] = round(time.perf_counter() - t0, 2)
    off_target = _off_target(res, output)
    if off_target is not None:
        summary["final_speed_m_s"] = round(off_target[0], 4)
        summary["on_target"] = off_target[1] is None
    if json_out:
        typer.echo(json.dumps(summary, indent=2))
    elif not quiet:
        _print_outcome(console, res, output)
    if off_target is not None and off_target[1] is not None:
        typer.echo(f"gaitsim: warning: {output}: {off_target[1]}", err=True)
    if res.fell:  # not a solution: say so, keep the file for inspection, fail the command
        typer.echo(f"gaitsim: no walk found: {no_walk_statement(scenario, res)} ({output})", err=True)
        raise typer.Exit(EXIT_NO_WALK)


def _off_target(res, output: Path) -> tuple[float, str | None] | None:
    """(final speed m/s, what is wrong or None) of a target-speed walk; None for a fall or free speed. A
    walk whose last 10 s miss the target band is a result, not the one asked for: the user is told."""
    if res.fell or res.free_speed:
        return None
    final = achieved_speed(res, output)
    target = res.target_speed
    if on_target(final, target):
        return final, None
    return final, (
        f"its last 10 s walk {final:.3f} m/s, {abs(final - target):.3f} m/s from the {target:g} m/s target "
        f"(band +-{TARGET_SPEED_BAND:g}); another stage from it may reach it (--init {output})"
    )


def no_walk_statement(scenario: Scenario, res) -> str:
    """What was tried and how far the best candidate got, in one line."""
    o = scenario.optimizer
    start = o.start if o.start in ("random", "nominal") else f"seeded from {o.start}"
    gens = res.provenance.get("generations", o.generations)
    return (
        f"the best candidate of {scenario.name} fell after {res.duration:.2f} s of "
        f"{scenario.task.duration:g} s "
        f"({res.fall_reason or 'fall'}); tried {gens} generations x {o.popsize} candidates, {start}, "
        f"sigma0 {o.sigma0:g}"
    )


def _print_outcome(console: Console, res, output: Path) -> None:
    reward = res.reward.get("total", float("nan"))
    state = (
        f"fell after {res.duration:.2f} s ({res.fall_reason})" if res.fell else f"walked {res.duration:.1f} s"
    )
    console.print(f"reward {reward:.2f}; {state}; wrote {output}")


def replay_cmd(
    solution: Annotated[Path, typer.Argument(help="Solution or results file (.h5).")],
    output: OutOption = Path("replay.h5"),
    duration: Annotated[float | None, typer.Option(help="Simulated horizon (s); default: as stored.")] = None,
    weak: WeakOption = None,
    speed: SpeedOption = None,
    quiet: QuietOption = False,
    json_out: JsonOption = False,
) -> None:
    """Simulate a stored solution again, without optimizing, and write its time series."""
    _check_output(output)
    if duration is not None and not duration > 0:
        raise ConfigError(f"--duration must be > 0 s, got {duration}")
    res = replay(
        solution,
        duration=duration,
        weakness=parse_weakness(weak) if weak else None,
        target_speed=_parse_speed(speed) if speed is not None else None,
    )
    write_results(output, res)
    if json_out:
        summary = solution_summary(res)
        summary["output"] = str(output)
        typer.echo(json.dumps(summary, indent=2))
    elif not quiet:
        _print_outcome(Console(stderr=True), res, output)


def sweep_cmd(
    solution: Annotated[
        Path | None,
        typer.Argument(help="Solution to seed the sweep from (default: the shipped 1.45 m/s walk)."),
    ] = None,
    output: Annotated[Path, typer.Option("-o", "--output", help="Directory for speed_<v>.h5 files.")] = Path(
        "sweep"
    ),
    speeds: Annotated[
        str, typer.Option(help="Target speeds in m/s, comma separated.")
    ] = "1.1,1.27,1.45,1.62,1.8",
    seed_speed: Annotated[
        float | None, typer.Option(help="Speed the seed solution walks at (default: measured by replay).")
    ] = None,
    scenario_file: Annotated[
        Path | None,
        typer.Option(
            "--scenario", help="Scenario TOML (default: reference_data/scenarios/walk_target.toml)."
        ),
    ] = None,
    generations: Annotated[int | None, typer.Option(help="CMA-ES generations per speed.")] = None,
    max_stages: Annotated[
        int,
        typer.Option(
            help="Stages per speed: a walk further than --tolerance from its target runs another stage "
            "at the same target from where it ended (speed_<v>_stage<k>.h5), up to this many."
        ),
    ] = 3,
    tolerance: Annotated[
        float, typer.Option(help="m/s: a speed is reached when its last 10 s are this close to the target.")
    ] = TARGET_SPEED_BAND,
    duration: HorizonOption = None,
    set_: SetOption = None,
    robustness_trials: RobustnessTrialsOption = 10,
    workers: WorkersOption = None,
    scheduler: SchedulerOption = None,
    quiet: QuietOption = False,
    json_out: JsonOption = False,
) -> None:
    """Speed sweep as in the paper: optimize each target speed seeded from its neighbour's solution."""
    from gaitsim.analysis.conditions import TABLE_REPLAY_S, measure_condition, write_condition_table
    from gaitsim.analysis.walk_check import assess_walk
    from gaitsim.optimize.defaults import TARGET_SCENARIO, nearest_walk
    from gaitsim.optimize.sweep import SweepOutcome, plan_sweep, run_sweep
    from gaitsim.paths import reference_file
    from gaitsim_cli.condition_table import fallen_conditions, json_row, print_condition_table

    try:
        values = [float(v) for v in speeds.split(",") if v.strip()]
    except ValueError:
        raise ConfigError(f"--speeds must be comma-separated numbers in m/s, got {speeds!r}") from None
    if robustness_trials < 0:
        raise ConfigError(f"--robustness-trials must be >= 0, got {robustness_trials}")
    solution = solution or nearest_walk(1.45)
    base = load_scenario(scenario_file or reference_file(*TARGET_SCENARIO))
    base = with_overrides(base, generations=generations, duration=duration, sets=set_)
    if seed_speed is None:
        seed_speed = assess_walk(replay(solution)).speed
    output.mkdir(parents=True, exist_ok=True)
    steps = plan_sweep(values, seed_speed, solution, output)
    console = Console(stderr=True)
    display = None if (quiet or json_out) else _ProgressDisplay(console, base.optimizer.generations)

    def report(o: SweepOutcome) -> None:
        if not (quiet or json_out):
            res = o.results
            state = f"fell after {res.duration:.1f} s" if res.fell else f"walked {res.duration:.0f} s"
            reached = f"{o.speed:.2f} m/s in {o.stages} stage(s)"
            console.print(f"{o.step.speed:.2f} m/s: {state}, {reached} ({o.output})")

    with make_executor(workers=workers, scheduler=scheduler) as executor:  # one for every speed
        outcomes = run_sweep(
            base,
            steps,
            executor=executor,
            max_stages=max_stages,
            tolerance=tolerance,
            on_step=report,
            on_start=display.start if display else None,
            on_generation=display.update if display else None,
            judge=count_misses,
        )
        if display:
            display.stop()
        rows = [  # each speed by its last stage, named for the speed
            measure_condition(
                o.step.output.stem, o.output, executor=executor, robustness_trials=robustness_trials
            )
            for o in sorted(outcomes, key=lambda o: o.step.speed)
        ]
    table_path = write_condition_table(output / "summary.csv", rows)
    if json_out:
        typer.echo(json.dumps([json_row(r) for r in rows], indent=2))
    elif not quiet:
        print_condition_table(rows, f"speed sweep ({table_path})")
    fallen = fallen_conditions(rows)
    if fallen:
        typer.echo(
            f"gaitsim: no walk found: {', '.join(fallen)} fall within {TABLE_REPLAY_S:g} s ({table_path})",
            err=True,
        )
        raise typer.Exit(EXIT_NO_WALK)


def register(app: typer.Typer) -> None:
    """Add ``simulate``, ``replay`` and ``sweep`` to the top-level app."""
    app.command("simulate")(simulate)
    app.command("replay")(replay_cmd)
    app.command("sweep")(sweep_cmd)
