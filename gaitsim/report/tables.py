"""The report's tables as rows of text: inputs, spatiotemporal parameters, curve comparisons.

Both outputs read the same :class:`Table`; numbers are formatted here, once, with their units.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gaitsim.analysis import Comparison
from gaitsim.analysis.cycles import SPATIOTEMPORAL_KEYS, SideCycles
from gaitsim.report.inputs import ReportInput, describe_weakness

DASH = "\u2014"


@dataclass(frozen=True)
class Table:
    """A titled table of text cells; ``note`` says what the numbers mean (units, signs, sources)."""

    title: str
    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    note: str = ""


#: Spatiotemporal parameters: key, label with unit, decimals.
SPATIOTEMPORAL_ROWS: tuple[tuple[str, str, int], ...] = (
    ("speed", "Walking speed (m/s)", 2),
    ("cadence", "Cadence (steps/min)", 1),
    ("stride_length", "Stride length (m)", 2),
    ("stride_time", "Stride time (s)", 3),
    ("stance_pct", "Stance (% gait cycle)", 1),
    ("double_support_pct", "Double support (% gait cycle)", 1),
)
assert tuple(k for k, _, _ in SPATIOTEMPORAL_ROWS) == SPATIOTEMPORAL_KEYS

#: Curves of a comparison, in table order, with the unit of their RMSE.
COMPARED_CURVES: tuple[tuple[str, str, str], ...] = (
    ("pelvis_tilt", "Pelvic tilt", "deg"),
    ("hip", "Hip flexion", "deg"),
    ("knee", "Knee flexion", "deg"),
    ("ankle", "Ankle dorsiflexion", "deg"),
    ("grf_vertical", "Vertical GRF", "BW"),
)


def fmt(value: float | None, decimals: int) -> str:
    """A number with fixed decimals, or a dash when unknown."""
    if value is None or not np.isfinite(value):
        return DASH
    return f"{value:.{decimals}f}"


def inputs_table(inputs: Sequence[ReportInput], labels: Sequence[str]) -> Table:
    """One row per input: what it is, its hash, and for simulations the scenario it ran."""
    rows = []
    for inp, label in zip(inputs, labels, strict=True):
        sim = inp.simulation
        target = DASH
        if sim is not None:
            target = "free" if sim.free_speed else f"{sim.target_speed:.2f}"
        cycles = "/".join(str(inp.cycles.side(s).n_cycles) for s in ("r", "l"))
        outcome = DASH
        if sim is not None:
            outcome = f"fell at {sim.duration:.1f} s" if sim.fell else f"walked {sim.duration:.1f} s"
        rows.append(
            (
                label,
                inp.name,
                inp.cycles.kind,
                (inp.sha256 or DASH)[:16],
                target,
                describe_weakness(sim.weakness) if sim else DASH,
                str(sim.seed) if sim else DASH,
                outcome,
                cycles,
            )
        )
    return Table(
        "Inputs",
        (
            "condition",
            "file",
            "kind",
            "SHA-256 (first 16)",
            "target speed (m/s)",
            "weakness",
            "seed",
            "simulation",
            "cycles R/L",
        ),
        tuple(rows),
        "Weakness is the factor on maximum isometric force (Fmax). Cycles: complete gait cycles analysed "
        "per side (foot strike to next ipsilateral foot strike).",
    )


def spatiotemporal_table(
    columns: Sequence[tuple[str, SideCycles]], normal: SideCycles | None, normal_label: str
) -> Table:
    """Parameters down, sources across (each side of each input), normal values in the last column."""
    header = ("parameter", *(name for name, _ in columns))
    if normal is not None:
        header = (*header, f"normal ({normal_label})")
    rows = []
    for key, label, decimals in SPATIOTEMPORAL_ROWS:
        row = [label, *(fmt(side.spatiotemporal.get(key), decimals) for _, side in columns)]
        if normal is not None:
            row.append(_mean_sd(normal.spatiotemporal, key, decimals))
        rows.append(tuple(row))
    return Table(
        "Spatiotemporal parameters",
        header,
        tuple(rows),
        "Means over the complete cycles of each side. A step is one foot strike to the next of the other "
        "foot; a stride is one full gait cycle.",
    )


def _mean_sd(values: dict[str, float], key: str, decimals: int) -> str:
    mean = values.get(key)
    sd = values.get(f"{key}_sd")
    if sd is None or not np.isfinite(sd):
        return fmt(mean, decimals)
    return f"{fmt(mean, decimals)} \u00b1 {fmt(sd, decimals)}"


def comparison_table(comparisons: Sequence[tuple[str, Comparison]]) -> Table:
    """One row per (input, reference, side, curve): Pearson R, RMSE, RMSE in SD units, lag."""
    rows = []
    for label, comp in comparisons:
        for side, metrics in comp.sides.items():
            for key, title, unit in COMPARED_CURVES:
                m = metrics.get(key)
                if m is None:
                    continue
                rows.append(
                    (
                        label,
                        comp.b_label,
                        side.upper(),
                        title,
                        fmt(m.r, 2),
                        f"{fmt(m.rmse, 2 if unit == 'BW' else 1)} {unit}",
                        f"{'+' if m.offset > 0 else ''}{fmt(m.offset, 2 if unit == 'BW' else 1)} {unit}",
                        fmt(m.rmse_sd, 2),
                        fmt(m.lag, 0),
                        fmt(m.r_at_lag, 2),
                    )
                )
    return Table(
        "Comparison with the references",
        (
            "condition",
            "reference",
            "side",
            "curve",
            "R",
            "RMSE",
            "offset",
            "RMSE / SD",
            "lag (% cycle)",
            "R at lag",
        ),
        tuple(rows),
        "R: Pearson correlation of the mean curves; RMSE: root-mean-square difference (deg; GRF in body "
        "weights); offset: mean difference over the cycle, the part of the RMSE a constant shift explains "
        "(+: more flexed / dorsiflexed / loaded than the reference); RMSE / SD: RMSE over the reference's "
        "mean SD; lag: circular shift (% gait cycle) that best aligns the curves, positive when the "
        "simulated events come later.",
    )
