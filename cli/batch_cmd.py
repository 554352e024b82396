"""``gaitsim batch``: every condition of a batch file (speeds x weakness x seeds) on one executor."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from gaitsim.analysis.candidates import count_misses
from gaitsim.analysis.conditions import TABLE_REPLAY_S, measure_condition, write_condition_table
from gaitsim.errors import ConfigError
from gaitsim.optimize.batch import BatchCondition, load_batch, plan_batch, run_batch
from gaitsim.optimize.cmaes import GenerationSummary, Optimizer
from gaitsim.optimize.executors import make_executor
from gaitsim.results import Results
from gaitsim_cli.condition_table import fallen_conditions, json_row, print_condition_table
from gaitsim_cli.options import (
    JsonOption,
    QuietOption,
    RobustnessTrialsOption,
    SchedulerOption,
    WorkersOption,
)
from gaitsim_cli.simulate_cmd import EXIT_NO_WALK, _ProgressDisplay, no_walk_statement


class _BatchDisplay:
    """simulate's progress bar for each condition optimized, and a line for each condition done."""

    def __init__(self, console: Console, conditions: list[BatchCondition]) -> None:
        self.console = console
        self.place = {c.name: f"[{i}/{len(conditions)}]" for i, c in enumerate(conditions, 1)}
        self.earlier = {c.name for c in conditions if c.finished}  # read, not run
        self.bar: _ProgressDisplay | None = None

    def start(self, opt: Optimizer) -> None:
        name = opt.scenario.name
        self.console.print(f"{self.place[name]} {name}", markup=False, highlight=False)
        self.bar = _ProgressDisplay(self.console, opt.scenario.optimizer.generations)
        self.bar.start(opt)

    def update(self, s: GenerationSummary) -> None:
        if self.bar is not None:
            self.bar.update(s)

    def done(self, c: BatchCondition, res: Results) -> None:
        self.stop()
        state = f"fell after {res.duration:.2f} s" if res.fell else f"walked {res.duration:.1f} s"
        note = ", finished earlier" if c.name in self.earlier else ""
        line = f"{self.place[c.name]} {c.name}: {state}{note} ({c.output})"
        self.console.print(line, markup=False, highlight=False)

    def stop(self) -> None:
        if self.bar is not None:
            self.bar.stop()
            self.bar = None


def _json_row(row: dict, c: BatchCondition, res: Results) -> dict:
    out = json_row(row)
    out.update(fell=res.fell, fall_reason=res.fall_reason, output=str(c.output))
    return out


def batch_cmd(
    batch_file: Annotated[
        Path,
        typer.Argument(help="Batch TOML file: base scenario, speeds, weakness, seeds (docs/optimizer.md)."),
    ],
    output: Annotated[
        Path, typer.Option("-o", "--output", help="Directory for <condition>.h5 and summary.csv.")
    ],
    workers: WorkersOption = None,
    scheduler: SchedulerOption = None,
    robustness_trials: RobustnessTrialsOption = 10,
    quiet: QuietOption = False,
    json_out: JsonOption = False,
) -> None:
    """Optimize each condition of a batch in turn; finished ones are skipped, interrupted ones resume."""
    if output.exists() and not output.is_dir():
        raise ConfigError("the output must be a directory", output)
    if robustness_trials < 0:
        raise ConfigError(f"--robustness-trials must be >= 0, got {robustness_trials}")
    batch = load_batch(batch_file)
    conditions = plan_batch(batch, output)
    display = None if (quiet or json_out) else _BatchDisplay(Console(stderr=True), conditions)
    hooks = {}
    if display is not None:
        hooks = {"on_start": display.start, "on_generation": display.update, "on_condition": display.done}
    try:
        with make_executor(workers=workers, scheduler=scheduler) as executor:  # one for the whole batch
            try:
                results = run_batch(conditions, executor=executor, judge=count_misses, **hooks)
            finally:
                if display is not None:
                    display.stop()
            rows = [
                measure_condition(c.name, c.output, executor=executor, robustness_trials=robustness_trials)
                for c in conditions
            ]
    except KeyboardInterrupt:
        typer.echo(
            f"gaitsim: interrupted; finished conditions and the checkpoint are kept — run the same command "
            f"again to go on ({output})",
            err=True,
        )
        raise typer.Exit(130) from None
    table_path = write_condition_table(output / "summary.csv", rows)
    if json_out:
        rows_out = [_json_row(row, c, res) for row, c, res in zip(rows, conditions, results, strict=True)]
        typer.echo(json.dumps(rows_out, indent=2))
    elif not quiet:
        print_condition_table(rows, f"{batch.name} ({table_path})")
    fallen = set(fallen_conditions(rows))
    for c, res, row in zip(conditions, results, rows, strict=True):
        if c.name not in fallen:
            continue
        why = no_walk_statement(c.scenario, res)
        if not res.fell:
            why = (
                f"{c.name} walks its {c.scenario.task.duration:g} s horizon but falls at "
                f"{row['walked_s']:.1f} s of a {TABLE_REPLAY_S:g} s replay"
            )
        typer.echo(f"gaitsim: no walk found: {why} ({c.output})", err=True)
    if fallen:
        raise typer.Exit(EXIT_NO_WALK)


def register(app: typer.Typer) -> None:
    """Add ``batch`` to the top-level app."""
    app.command("batch")(batch_cmd)
