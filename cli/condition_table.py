"""The condition table of ``gaitsim sweep`` and ``gaitsim batch`` on the terminal (all columns: the CSV)."""

from __future__ import annotations

import math

from rich.console import Console
from rich.table import Table

from gaitsim.analysis.conditions import TABLE_REPLAY_S


def json_row(row: dict) -> dict:
    """A table row for ``--json``: unmeasured (NaN) cells become null, so the output is strict JSON."""
    return {k: None if isinstance(v, float) and not math.isfinite(v) else v for k, v in row.items()}


def fallen_conditions(rows: list[dict]) -> list[str]:
    """Conditions whose walk falls before the end of the table's replay (not solutions: flagged)."""
    return [str(row["condition"]) for row in rows if not row["walked_s"] >= TABLE_REPLAY_S]


def print_condition_table(rows: list[dict], title: str) -> None:
    """The main columns of a condition table (every column is in the CSV)."""
    table = Table(title=title)
    cols = {
        "condition": ("condition", "{}"),
        "speed": ("speed m/s", "{:.2f}"),
        "walked_s": ("walked s", "{:.1f}"),
        "stance_pct": ("stance %", "{:.1f}"),
        "stride_length": ("stride m", "{:.2f}"),
        "cadence": ("cadence", "{:.0f}"),
        "hip_range": ("hip ROM", "{:.0f}"),
        "knee_range": ("knee ROM", "{:.0f}"),
        "ankle_range": ("ankle ROM", "{:.0f}"),
        "vgrf_peak1": ("vGRF pk1", "{:.2f}"),
        "vgrf_dip": ("dip", "{:.2f}"),
        "vgrf_peak2": ("pk2", "{:.2f}"),
        "survival_push": ("push surv.", "{:.0%}"),
    }
    for title_, _ in cols.values():
        table.add_column(title_)
    for row in rows:
        cells = []
        for key, (_, fmt) in cols.items():
            v = row.get(key)
            cell = "-" if v is None or (isinstance(v, float) and v != v) else fmt.format(v)
            if key == "walked_s" and isinstance(v, float) and v < TABLE_REPLAY_S:
                cell = f"[red]fell at {v:.1f}[/red]"  # a fallen walk is flagged, not shown as if fine
            cells.append(cell)
        table.add_row(*cells)
    Console().print(table)
