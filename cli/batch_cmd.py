"""``gaitsim batch``: every condition of a batch file (speeds x weakness x seeds) on one executor."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from gaitsim.analysis.conditions import condition_row, write_condition_table
from gaitsim.errors import ConfigError
from gaitsim.optimize.batch import BatchCondition, load_batch, plan_batch, run_batch
from gaitsim.optimize.cmaes import GenerationSummary, Optimizer
from gaitsim.optimize.executors import make_executor
from gaitsim.results import Results
from gaitsim.simulation.replay import replay
from gaitsim_cli.options import JsonOption, QuietOption, SchedulerOption, WorkersOption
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


def summary_row(c: BatchCondition, res: Results) -> dict[str, float | str]:
    """The condition-table row of one condition's walk (:func:`gaitsim.analysis.conditions.condition_row`)."""
    return condition_row(c.name, res if res.trajectory is not None else replay(c.output))


def _json_row(row: dict, c: BatchCondition, res: Results) -> dict:
    out = {k: None if isinstance(v, float) and not math.isfinite(v) else v for k, v in row.items()}
    out.update(fell=res.fell, fall_reason=res.fall_reason, output=str(c.output))
    return out


def _print_table(title: str, rows: list[dict], results: list[Results]) -> None:
    table = Table(title=title)
    for head in ("condition", "speed m/s", "walked s", "stance %", "cadence"):
        table.add_column(head)

    def cell(value, fmt: str) -> str:
        return "-" if not math.isfinite(value) else format(value, fmt)

    for row, res in zip(rows, results, strict=True):
        walked = f"fell after {res.duration:.2f} s" if res.fell else cell(row["walked_s"], ".1f")
        table.add_row(
            row["condition"],
            cell(row["speed"], ".2f"),
            walked,
            cell(row["stance_pct"], ".1f"),
            cell(row["cadence"], ".0f"),
        )
    Console().print(table)


def _run(
    conditions: list[BatchCondition], display: _BatchDisplay | None, **executor_options
) -> list[Results]:
    """The batch on one executor (:func:`make_executor`), the display stopped however it ends."""
    hooks = {}
    if display is not None:
        hooks = {"on_start": display.start, "on_generation": display.update, "on_condition": display.done}
    try:
        with make_executor(**executor_options) as executor:  # one for every condition
            return run_batch(conditions, executor=executor, **hooks)
    finally:
        if display is not None:
            display.stop()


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
    quiet: QuietOption = False,
    json_out: JsonOption = False,
) -> None:
    """Optimize each condition of a batch in turn; finished ones are skipped, interrupted ones resume."""
    if output.exists() and not output.is_dir():
        raise ConfigError("the output must be a directory", output)
    batch = load_batch(batch_file)
    conditions = plan_batch(batch, output)
    display = None if (quiet or json_out) else _BatchDisplay(Console(stderr=True), conditions)
    try:
        results = _run(conditions, display, workers=workers, scheduler=scheduler)
    except KeyboardInterrupt:
        typer.echo(
            f"gaitsim: interrupted; finished conditions and the checkpoint are kept — run the same command "
            f"again to go on ({output})",
            err=True,
        )
        raise typer.Exit(130) from None
    rows = [summary_row(c, res) for c, res in zip(conditions, results, strict=True)]
    table_path = write_condition_table(output / "summary.csv", rows)
    if json_out:
        rows_out = [_json_row(row, c, res) for row, c, res in zip(rows, conditions, results, strict=True)]
        typer.echo(json.dumps(rows_out, indent=2))
    elif not quiet:
        _print_table(f"{batch.name} ({table_path})", rows, results)
    fallen = [(c, res) for c, res in zip(conditions, results, strict=True) if res.fell]
    for c, res in fallen:
        typer.echo(f"gaitsim: no walk found: {no_walk_statement(c.scenario, res)} ({c.output})", err=True)
    if fallen:
        raise typer.Exit(EXIT_NO_WALK)


def register(app: typer.Typer) -> None:
    """Add ``batch`` to the top-level app."""
    app.command("batch")(batch_cmd)
