"""What a figure draws: one labelled, coloured set of mean ± SD curves over the normalized cycle.

Figures never see cycles, files or statistics; the analysis package computes mean, SD and toe-off and
:func:`trace_from_side` only copies them into this plain shape, so figures can be tested with arrays.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from gaitsim.report.style import ANGLES, EXCITATIONS, GRFS, Quantity


class Curve(NamedTuple):
    """Mean and SD at the normalized cycle points (both shape (101,)) and the number of cycles."""

    mean: np.ndarray
    sd: np.ndarray
    n: int


@dataclass(frozen=True)
class Trace:
    """One line set in a figure: e.g. "simulation, right", "1.40 m/s", "normative (Free)"."""

    label: str
    color: str
    curves: Mapping[tuple[str, str], Curve] = field(default_factory=dict)
    toe_off_pct: float | None = None
    linestyle: str = "-"
    show_sd: bool = True

    def curve(self, q: Quantity) -> Curve | None:
        """The curve for one quantity, or None when this source does not have it.

        A muscle panel (excitation) shows a measured trial's EMG envelope when it has no excitation.
        """
        found = self.curves.get((q.quantity, q.key))
        if found is None and q.quantity == "excitation":
            found = self.curves.get(("emg", q.key))
        return found


#: Measured EMG envelopes of the same muscles (normalized: the mean cycle peaks at 1).
EMG_QUANTITIES: tuple[Quantity, ...] = tuple(
    Quantity("emg", q.key, q.title, "EMG (peak = 1)") for q in EXCITATIONS
)
ALL_QUANTITIES: tuple[Quantity, ...] = ANGLES + GRFS + EXCITATIONS + EMG_QUANTITIES


def trace_from_side(
    side: Any,
    *,
    label: str,
    color: str,
    linestyle: str = "-",
    show_sd: bool = True,
    quantities: Iterable[Quantity] = ALL_QUANTITIES,
) -> Trace:
    """Copy the curves of one side (``gaitsim.analysis`` ``SideCycles``) into a :class:`Trace`.

    A quantity the source lacks (no GRF, no excitations) is left out rather than drawn as zeros.
    """
    curves: dict[tuple[str, str], Curve] = {}
    for q in quantities:
        try:
            got = side.curve(q.quantity, q.key)
        except (KeyError, ValueError, LookupError):
            continue
        if got is None:
            continue
        mean, sd, n = got
        mean = np.asarray(mean, dtype=float)
        if mean.size == 0 or not np.isfinite(mean).any() or int(n) == 0:
            continue
        sd = np.zeros_like(mean) if sd is None else np.nan_to_num(np.asarray(sd, dtype=float))
        curves[(q.quantity, q.key)] = Curve(mean, sd, int(n))
    return Trace(label, color, curves, mean_toe_off(side), linestyle, show_sd)


def mean_toe_off(side: Any) -> float | None:
    """Mean toe-off (% gait cycle) over the side's cycles, or None when it has none."""
    values = np.asarray(getattr(side, "toe_off_pct", ()), dtype=float).ravel()
    values = values[np.isfinite(values)]
    return float(values.mean()) if values.size else None
