"""``gaitsim compare`` (two gait sources side by side), ``gaitsim inspect`` (what gaitsim sees in a file)
and ``gaitsim export`` (a results file as .mot/.sto/.c3d/.csv)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated

import typer

from gaitsim.contact import CONTACT_N

SideOption = Annotated[str, typer.Option("--side", help="R, L or both.")]
ThresholdOption = Annotated[
    float, typer.Option("--grf-threshold", help="Vertical GRF (N) above which a foot is in contact.")
]


def _fmt(value, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{value:.{digits}f}" if isinstance(value, float) else str(value)


def compare(
    a: Annotated[
        str, typer.Argument(help="Gait source: results .h5, .c3d, IK .mot, or schwartz2008:<Class>.")
    ],
    b: Annotated[
        str, typer.Argument(help="Reference source (same kinds; schwartz2008:auto matches A's speed).")
    ],
    side: SideOption = "R",
    as_json: Annotated[bool, typer.Option("--json", help="Print the metrics as JSON.")] = False,
    output: Annotated[
        Path | None, typer.Option("-o", "--output", help="Also write the table as CSV.")
    ] = None,
    grf_threshold: ThresholdOption = CONTACT_N,
) -> None:
    """Compare A against reference B per joint: Pearson R, RMSE (deg), RMSE in SD units, lag, CMC."""
    from gaitsim.analysis import compare_cycles, load_cycles
    from gaitsim.analysis.cycles import SPATIOTEMPORAL_UNITS
    from gaitsim.analysis.sources import is_normative, parse_side
    from gaitsim.atomic import atomic_path

    which = parse_side(side)
    first, second = (b, a) if is_normative(a) and not is_normative(b) else (a, b)
    loaded = load_cycles(first, side=which, grf_threshold=grf_threshold)
    other = load_cycles(
        second,
        side=which,
        speed=loaded.speed,
        leg_length=loaded.meta.get("leg_length_m"),
        grf_threshold=grf_threshold,
    )
    cycles_a, cycles_b = (other, loaded) if first is b else (loaded, other)
    for cycles in (cycles_a, cycles_b):
        for note in cycles.meta.get("notes", []):
            typer.echo(f"gaitsim: warning: {cycles.source}: {note}", err=True)
    result = compare_cycles(cycles_a, cycles_b, side=which)
    for warning in result.warnings:
        typer.echo(f"gaitsim: warning: {warning}", err=True)
    table = result.to_frame()
    if output is not None:
        with atomic_path(output) as tmp:
            table.to_csv(tmp, index=False, float_format="%.6g")
    if as_json:
        typer.echo(json.dumps(result.to_dict(), indent=2))
        return
    typer.echo(f"A: {cycles_a.label} ({_cycle_counts(cycles_a)})")
    typer.echo(f"B: {cycles_b.label} ({_cycle_counts(cycles_b)})")
    typer.echo(
        "angles in deg (clinical signs), vertical GRF in body weights over stance, lag in % cycle; "
        "offset = mean of A - B (A flexed / dorsiflexed more: +)"
    )
    header = f"{'side':<5}{'curve':<14}{'r':>7}{'rmse':>9}{'offset':>9}{'rmse/SD':>9}"
    header += f"{'lag':>6}{'r@lag':>7}{'cmc':>7}"
    typer.echo(header)
    for row in table.itertuples(index=False):
        typer.echo(
            f"{row.side.upper():<5}{row.curve:<14}{_fmt(row.r):>7}{_fmt(row.rmse, 2):>9}"
            f"{_fmt(row.offset, 2):>9}"
            f"{_fmt(row.rmse_sd, 2):>9}{_fmt(row.lag, 0):>6}{_fmt(row.r_at_lag):>7}{_fmt(row.cmc):>7}"
        )
    for side, values in result.spatiotemporal.items():
        typer.echo(f"spatiotemporal {side.upper()} (A / B):")
        for key, (va, vb) in values.items():
            typer.echo(f"  {key:<20}{_fmt(va, 3):>9} /{_fmt(vb, 3):>9} {SPATIOTEMPORAL_UNITS[key]}")
    for side, muscles in result.emg.items():
        typer.echo(f"EMG {side.upper()}: on/off agreement with normal windows (%), R envelope vs excitation")
        for muscle, m in muscles.items():
            typer.echo(
                f"  {muscle:<6}{_fmt(m.on_off_agreement_pct, 0):>6}{_fmt(m.r_excitation):>8}"
                f"  ({m.n_cycles} cycles of EMG in {m.emg_source})"
            )
    for warning in result.warnings:
        typer.echo(f"WARNING: {warning}")
    if output is not None:
        typer.echo(f"wrote {output}")


def _cycle_counts(cycles) -> str:
    if cycles.is_summary:
        return "normative mean ± SD"
    parts = [f"{s.upper()} {c.n_cycles} cycle(s)" for s, c in cycles.sides.items()]
    speed = f", {cycles.speed:.2f} m/s" if cycles.speed else ""
    return ", ".join(parts) + speed


def inspect(
    source: Annotated[str, typer.Argument(help="A .c3d, .mot, .sto, results .h5, or schwartz2008:<Class>.")],
    grf_threshold: ThresholdOption = CONTACT_N,
) -> None:
    """Show what gaitsim sees in a file: labels, rates, units, events, cycles, spatiotemporal values."""
    from gaitsim_cli.inspect_view import describe

    for line in describe(source, grf_threshold=grf_threshold):
        typer.echo(line)


def export(
    results: Annotated[Path, typer.Argument(help="A gaitsim results file (.h5) with time series.")],
    fmt: Annotated[str, typer.Option("--format", "-f", help="mot, sto, c3d or csv.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="File to write.")],
) -> None:
    """Write a results file as OpenSim .mot (coordinates) / .sto (excitations), C3D or CSV."""
    from gaitsim.io.export import export_results

    path = export_results(results, fmt, output)
    typer.echo(f"wrote {path}")


def register(app: typer.Typer) -> None:
    """Add ``compare``, ``inspect`` and ``export`` to the top-level app."""
    app.command("compare")(compare)
    app.command("inspect")(inspect)
    app.command("export")(export)
