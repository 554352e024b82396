"""``gaitsim robustness``: replay a solution under disturbances and report survival per test."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from gaitsim.analysis.robustness import RobustnessSettings, measure_robustness
from gaitsim.errors import InputFileError
from gaitsim.optimize.executors import make_executor
from gaitsim.results import read_results
from gaitsim.scenario import scenario_from_toml
from gaitsim_cli.options import JsonOption, QuietOption, WorkersOption


def robustness_cmd(
    solution: Annotated[Path, typer.Argument(help="Solution or results file (.h5).")],
    trials: Annotated[int, typer.Option(help="Replays per noise test.")] = 50,
    noise: Annotated[float, typer.Option(help="Relative SD of initial-state noise (0 = skip).")] = 1e-3,
    push: Annotated[float, typer.Option(help="Pelvis push magnitude, N (0 = skip).")] = 100.0,
    push_duration: Annotated[float, typer.Option(help="Push duration, s.")] = 0.1,
    push_phases: Annotated[int, typer.Option(help="Phases of a stride pushed at, each both ways.")] = 20,
    excitation_noise: Annotated[
        float, typer.Option(help="Relative SD of multiplicative excitation noise (0 = skip).")
    ] = 0.05,
    duration: Annotated[float, typer.Option(help="Seconds each replay must walk.")] = 20.0,
    seed: Annotated[int, typer.Option(help="Seed of all the noise.")] = 0,
    workers: WorkersOption = None,
    json_out: JsonOption = False,
    quiet: QuietOption = False,
) -> None:
    """Survival, fall times and speed spread under initial-state noise, pushes and excitation noise."""
    src = read_results(solution)
    if src.params is None or src.init_state is None:
        raise InputFileError("holds no solution (controller parameters and initial state)", solution)
    scenario = scenario_from_toml(src.scenario_toml, source=str(solution))
    settings = RobustnessSettings(
        trials=trials,
        noise=noise,
        push=push,
        push_duration=push_duration,
        push_phases=push_phases,
        excitation_noise=excitation_noise,
        duration=duration,
        seed=seed,
    )
    settings.validate()
    console = Console(stderr=True)
    progress = Progress(
        TextColumn("[bold]robustness"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[fell]} fell"),
        TimeRemainingColumn(),
        console=console,
        disable=quiet or json_out,
    )
    state = {"task": None, "fell": 0}

    def on_plan(n: int) -> None:
        state["task"] = progress.add_task("trials", total=n, fell=0)

    def on_trial(o) -> None:
        state["fell"] += not o.survived
        progress.update(state["task"], advance=1, fell=state["fell"])

    with progress, make_executor(workers=workers) as executor:
        summaries = measure_robustness(
            scenario, src.params, src.init_state, settings, executor, on_trial=on_trial, on_plan=on_plan
        )
    if json_out:
        payload = {
            "solution": str(solution),
            "settings": settings.__dict__,
            "tests": [s.as_dict() for s in summaries],
        }
        typer.echo(json.dumps(payload, indent=2))
        return
    table = Table(title=f"robustness of {solution.name} ({duration:g} s replays)")
    for col in ("test", "survived", "fraction", "fall times (s)", "speed m/s (mean ± SD)"):
        table.add_column(col)
    for s in summaries:
        falls = ", ".join(f"{t:.1f}" for t in s.fall_times[:8]) + (" …" if len(s.fall_times) > 8 else "")
        table.add_row(
            s.test,
            f"{s.survived}/{s.trials}",
            f"{100 * s.fraction:.0f} %",
            falls or "-",
            f"{s.speed_mean:.3f} ± {s.speed_sd:.3f}",
        )
    Console().print(table)


def register(app: typer.Typer) -> None:
    app.command("robustness")(robustness_cmd)
