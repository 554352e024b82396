"""``gaitsim quality``: a simulated walk measured against normal adults (the human-like-walk checks)."""

from __future__ import annotations

import json
import tempfile
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from gaitsim.analysis import load_cycles
from gaitsim.analysis.human_likeness import assess_human_likeness
from gaitsim.results import read_results
from gaitsim.simulation.replay import replay_file


def quality_cmd(
    results: Annotated[Path, typer.Argument(help="Results file (.h5); a solution-only file is replayed.")],
    duration: Annotated[
        float, typer.Option(help="Horizon of the replay of a solution-only file (s).")
    ] = 20.0,
    json_out: Annotated[bool, typer.Option("--json", help="Print JSON on stdout.")] = False,
) -> None:
    """Speed, cadence, stance knee, heel strike, hip range, vGRF shape, push-off timing, R/RMSE vs normal."""
    with tempfile.TemporaryDirectory() as tmp:
        source = results
        if read_results(results).trajectory is None:
            source = replay_file(results, Path(tmp) / "replay.h5", duration=duration)
        h = assess_human_likeness(load_cycles(source))
    if json_out:
        typer.echo(json.dumps(h.as_dict(), indent=2))
    else:
        table = Table(title=f"{results.name}: {h.speed:.2f} m/s vs Schwartz 2008 {h.normative_class}")
        for col in ("side", "R hip/knee/ankle", "RMSE (deg)", "offset (deg)", "cadence", "stance knee min"):
            table.add_column(col)
        table.add_column("heel-first")
        table.add_column("vGRF peak/dip/peak (BW)")
        for side, q in h.sides.items():
            table.add_row(
                side,
                "/".join(f"{q.r.get(k, float('nan')):.2f}" for k in ("hip", "knee", "ankle")),
                "/".join(f"{q.rmse.get(k, float('nan')):.1f}" for k in ("hip", "knee", "ankle")),
                "/".join(f"{q.offset.get(k, float('nan')):+.1f}" for k in ("hip", "knee", "ankle")),
                f"{q.cadence:.0f}",
                f"{q.stance_knee_min:.1f} deg",
                f"{q.heel_first_pct:.0f} %",
                f"{q.vgrf_peak1:.2f}/{q.vgrf_dip:.2f}/{q.vgrf_peak2:.2f}",
            )
        console = Console()
        console.print(table)
        console.print("human-like: yes" if h.passed else "not yet human-like: " + "; ".join(h.misses))
    if not h.passed:
        raise typer.Exit(1)


def register(app: typer.Typer) -> None:
    app.command("quality")(quality_cmd)
