"""``gaitsim quality``: a simulated walk measured against normal adults (the human-like-walk checks)."""

from __future__ import annotations

import json
import tempfile
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from gaitsim.analysis import load_cycles
from gaitsim.analysis.candidates import checkpoint_candidates, rank_candidates, replay_candidate
from gaitsim.analysis.human_likeness import OFFSET_CURVES, assess_human_likeness
from gaitsim.analysis.kinetics import normal_push_off, walk_push_off
from gaitsim.errors import InputFileError
from gaitsim.optimize.executors import make_executor
from gaitsim.optimize.job import checkpoint_path
from gaitsim.results import read_results, write_results
from gaitsim.simulation.replay import replay_file
from gaitsim_cli.options import JsonOption, QuietOption, WorkersOption


def quality_cmd(
    results: Annotated[Path, typer.Argument(help="Results file (.h5); a solution-only file is replayed.")],
    duration: Annotated[
        float, typer.Option(help="Horizon of the replay of a solution-only file (s).")
    ] = 20.0,
    json_out: Annotated[bool, typer.Option("--json", help="Print JSON on stdout.")] = False,
) -> None:
    """Speed, cadence, stance knee, heel strike, hip range, vGRF shape, push-off timing, R/RMSE vs normal."""
    with tempfile.TemporaryDirectory() as tmp:
        source, walk = results, read_results(results)
        if walk.trajectory is None:
            source = replay_file(results, Path(tmp) / "replay.h5", duration=duration)
            walk = read_results(source)
        cycles = load_cycles(source)
        h = assess_human_likeness(cycles)
        pushes = walk_push_off(walk, cycles) if walk.scenario is not None else {}
    normal = normal_push_off(h.normative_class)
    if json_out:
        payload = h.as_dict()
        payload["push_off"] = {side: p.as_dict() for side, p in pushes.items()} | {"normal": normal.as_dict()}
        typer.echo(json.dumps(payload, indent=2))
    else:
        table = Table(title=f"{results.name}: {h.speed:.2f} m/s vs Schwartz 2008 {h.normative_class}")
        for col in ("side", "R hip/knee/ankle", "RMSE (deg)", "cadence", "stance knee min"):
            table.add_column(col)
        table.add_column("heel-first")
        table.add_column("vGRF peak/dip/peak (BW)")
        for side, q in h.sides.items():
            table.add_row(
                side,
                "/".join(f"{q.r.get(k, float('nan')):.2f}" for k in ("hip", "knee", "ankle")),
                "/".join(f"{q.rmse.get(k, float('nan')):.1f}" for k in ("hip", "knee", "ankle")),
                f"{q.cadence:.0f}",
                f"{q.stance_knee_min:.1f} deg",
                f"{q.heel_first_pct:.0f} %",
                f"{q.vgrf_peak1:.2f}/{q.vgrf_dip:.2f}/{q.vgrf_peak2:.2f}",
            )
        offsets = Table(
            title="offset from normal: mean of walk minus norm (deg; flexion, dorsiflexion, anterior tilt +;"
            " hip = thigh in the lab + pelvis)"
        )
        for col in ("side", "part of the cycle", "hip", "knee", "ankle", "pelvis", "thigh"):
            offsets.add_column(col)
        for side, q in h.sides.items():
            for part, values in (("whole", q.offset), ("stance", q.offset_stance), ("swing", q.offset_swing)):
                offsets.add_row(side, part, *(f"{values.get(k, float('nan')):+.1f}" for k in OFFSET_CURVES))
        kinetics = Table(title="push-off: ankle plantarflexor moment and power on the mean cycle")
        for col in ("", "moment peak (N·m/kg)", "at (% cycle)", "power peak (W/kg)", "at (% cycle)"):
            kinetics.add_column(col)
        for side, p in [*pushes.items(), (f"Schwartz {h.normative_class}", normal)]:
            kinetics.add_row(
                side,
                f"{p.moment_peak:.2f}",
                f"{p.moment_peak_pct:.0f}",
                f"{p.power_peak:.2f}",
                f"{p.power_peak_pct:.0f}",
            )
        console = Console()
        console.print(table)
        console.print(offsets)
        console.print(kinetics)
        console.print("human-like: yes" if h.passed else "not yet human-like: " + "; ".join(h.misses))
    if not h.passed:
        raise typer.Exit(1)


def candidates_cmd(
    run: Annotated[
        Path, typer.Argument(help="An optimization's checkpoint (OUT.h5.ckpt), or its OUT.h5 beside it.")
    ],
    duration: Annotated[float, typer.Option(help="Seconds each candidate's replay walks.")] = 20.0,
    top: Annotated[int, typer.Option(help="Rows to show, best first (0 = all).")] = 10,
    output: Annotated[
        Path | None,
        typer.Option("-o", "--output", help="Write the first-ranked candidate's walk here (.h5)."),
    ] = None,
    workers: WorkersOption = None,
    json_out: JsonOption = False,
    quiet: QuietOption = False,
) -> None:
    """Every generation's best of a run, replayed and measured against normal adults, most human-like first
    (no fall, then fewest missed rules, then higher reward): the reward is not the judge of a walk."""
    beside = checkpoint_path(run)
    ckpt = beside if run.suffix != ".ckpt" and beside.exists() else run
    scenario, candidates = checkpoint_candidates(ckpt)
    if not candidates:
        raise InputFileError("holds no finished generation", ckpt)
    progress = Progress(
        TextColumn("[bold]candidates"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeRemainingColumn(),
        console=Console(stderr=True),
        disable=quiet or json_out,
    )
    with progress, make_executor(workers=workers) as executor:
        task = progress.add_task("replays", total=len(candidates))
        ranked = rank_candidates(
            scenario, candidates, executor, duration=duration, on_done=lambda _: progress.advance(task)
        )
    if output is not None:
        write_results(output, replay_candidate(scenario, ranked[0].candidate, duration))
    rows = ranked if top <= 0 else ranked[:top]
    if json_out:
        payload = [
            {
                "generation": q.candidate.generation,
                "reward": q.candidate.reward,
                "fell": q.fell,
                "duration_s": q.duration,
                "speed_m_s": q.speed,
                "misses": list(q.quality.misses) if q.quality is not None else None,
            }
            for q in rows
        ]
        typer.echo(json.dumps({"checkpoint": str(ckpt), "candidates": payload}, indent=2))
        return
    table = Table(title=f"{ckpt.name}: {len(candidates)} generation bests, most human-like first")
    for col in (
        "generation",
        "reward",
        "walked (s)",
        "speed (m/s)",
        "misses",
        "RMSE hip/knee/ankle (deg, right)",
    ):
        table.add_column(col)
    for q in rows:
        side = q.quality.sides.get("r") if q.quality is not None else None
        rmse = (
            "/".join(f"{side.rmse.get(k, float('nan')):.1f}" for k in ("hip", "knee", "ankle"))
            if side
            else "-"
        )
        table.add_row(
            str(q.candidate.generation),
            f"{q.candidate.reward:.1f}",
            f"{q.duration:.1f}" + (" fell" if q.fell else ""),
            f"{q.speed:.2f}",
            str(q.misses) if q.quality is not None else "no cycles",
            rmse,
        )
    console = Console()
    console.print(table)
    if output is not None:
        console.print(f"wrote generation {ranked[0].candidate.generation}'s walk to {output}")


def register(app: typer.Typer) -> None:
    app.command("quality")(quality_cmd)
    app.command("candidates")(candidates_cmd)
