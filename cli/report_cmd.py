"""``gaitsim report`` (HTML/PDF gait report of results or lab files) and ``gaitsim demo``."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer


def report(
    inputs: Annotated[
        list[str],
        typer.Argument(
            help="Results .h5 files (or any source `compare` accepts: .c3d, .mot, schwartz2008:Free)."
        ),
    ],
    output: Annotated[
        list[Path],
        typer.Option("-o", "--output", help="Report file, .html or .pdf; repeat for both (built once)."),
    ],
    subject: Annotated[
        str | None, typer.Option("--subject", help="A measured trial (.c3d, .mot) drawn over the simulation.")
    ] = None,
    normative: Annotated[
        str,
        typer.Option(
            "--normative", help="schwartz2008 (speed-matched class), schwartz2008:<Class> (fixed), or none."
        ),
    ] = "schwartz2008",
    title: Annotated[str | None, typer.Option("--title", help="Report title.")] = None,
) -> None:
    """Write a clinician-facing gait report (one self-contained HTML file, or A4 PDF pages)."""
    from gaitsim.report import write_report

    start = time.perf_counter()
    for path in write_report(inputs, output, subject=subject, normative=normative, title=title):
        typer.echo(f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB)")
    typer.echo(f"done in {time.perf_counter() - start:.1f} s")


def demo(
    output: Annotated[
        Path, typer.Option("-o", "--output", help="Folder for the replayed results and the reports.")
    ] = Path("out/demo"),
    showcase: Annotated[
        bool,
        typer.Option(
            "--showcase",
            help="Replay every shipped solution and write the paper's figure set (see reports/).",
        ),
    ] = False,
) -> None:
    """Replay the shipped free-speed solution and write its HTML and PDF report against normative data."""
    from gaitsim.demo import run_demo, run_showcase

    start = time.perf_counter()
    paths = run_showcase(output, echo=typer.echo) if showcase else run_demo(output, echo=typer.echo)
    for path in paths:
        typer.echo(f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB)")
    typer.echo(f"done in {time.perf_counter() - start:.1f} s; open the .html files in a browser")


def register(app: typer.Typer) -> None:
    """Add ``report`` and ``demo`` to the top-level app."""
    app.command("report")(report)
    app.command("demo")(demo)
