"""Options that several commands share, declared once (``Annotated`` aliases for Typer)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

OutOption = Annotated[Path, typer.Option("-o", "--output", help="Results file to write (.h5).")]
WeakOption = Annotated[
    list[str] | None,
    typer.Option("--weak", help="Muscle weakness NAME=FACTOR, e.g. SOL=0.6 (both legs) or soleus_r=0.6."),
]
SpeedOption = Annotated[
    str | None, typer.Option("--speed", help="Target speed in m/s, or 'free' (no velocity cost).")
]
HorizonOption = Annotated[
    float | None, typer.Option("--duration", help="Simulated horizon per evaluation (s).")
]
WorkersOption = Annotated[
    int | None, typer.Option("--workers", help="Local worker processes (default: all cores).")
]
SchedulerOption = Annotated[
    str | None,
    typer.Option("--scheduler", help="Dask scheduler address, e.g. tcp://host:8786 (instead of --workers)."),
]
QuietOption = Annotated[bool, typer.Option("--quiet", "-q", help="No progress display.")]
JsonOption = Annotated[bool, typer.Option("--json", help="Print a JSON summary on stdout (implies --quiet).")]
RobustnessTrialsOption = Annotated[
    int, typer.Option(help="Robustness replays per test for the summary table (0 = skip).")
]
SetOption = Annotated[
    list[str] | None, typer.Option("--set", help="Override any scenario field: SECTION.KEY=VALUE.")
]
