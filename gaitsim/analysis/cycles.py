"""Gait cycles: a trial cut from foot strike to the next ipsilateral foot strike, time-normalized to 0–100 %.

The shapes here are the contract between analysis and reports: every curve is an array
``(n_cycles, 101)`` sampled at 0, 1, …, 100 % of the cycle (GRF: of stance). Summary sets that carry
only a mean and an SD (normative data) hold one row (the mean) plus the stored SD, so
:meth:`SideCycles.curve` answers identically for both.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from gaitsim.model.names import LEG_MUSCLES

N_POINTS = 101
#: Percent of cycle (or stance) of each normalized sample.
PCT = np.linspace(0.0, 100.0, N_POINTS)
ANGLE_NAMES: tuple[str, ...] = ("pelvis_tilt", "hip", "knee", "ankle")
GRF_NAMES: tuple[str, ...] = ("vertical", "fore_aft")
#: Muscle abbreviations of the paper, in model order.
EXCITATION_NAMES: tuple[str, ...] = tuple(abbreviation for _, abbreviation in LEG_MUSCLES)
#: Spatiotemporal key -> unit.
SPATIOTEMPORAL_UNITS: dict[str, str] = {
    "speed": "m/s",
    "cadence": "steps/min",
    "stride_length": "m",
    "stride_time": "s",
    "stance_pct": "% gait cycle",
    "double_support_pct": "% gait cycle",
}
SPATIOTEMPORAL_KEYS: tuple[str, ...] = tuple(SPATIOTEMPORAL_UNITS)

Quantity = Literal["angle", "grf", "excitation", "emg"]


@dataclass
class SideCycles:
    """All cycles of one side. Curves are ``(n_cycles, 101)``; NaN rows mark cycles without that signal.

    ``summary_sd`` (quantity -> key -> (101,)) is set only for summary sets (normative data): their
    curve dicts then hold a single row, the mean, and ``summary_n`` is the number of subjects.
    ``strikes`` (n_cycles, 2) are the start and end times (s) of each cycle on the trial clock.
    ``emg``: measured EMG envelopes per model muscle, each normalized to the peak of its mean cycle
    (:mod:`gaitsim.analysis.emg`); ``excitations`` are simulated (0..1).
    """

    angles: dict[str, np.ndarray] = field(default_factory=dict)
    grf: dict[str, np.ndarray] = field(default_factory=dict)
    excitations: dict[str, np.ndarray] = field(default_factory=dict)
    emg: dict[str, np.ndarray] = field(default_factory=dict)
    toe_off_pct: np.ndarray = field(default_factory=lambda: np.empty(0))
    spatiotemporal: dict[str, float] = field(default_factory=dict)
    strikes: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))
    summary_sd: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    summary_n: int | None = None

    @property
    def n_cycles(self) -> int:
        """Number of cycles (for a summary set: its number of subjects when known, else 1)."""
        if self.summary_sd:
            return int(self.summary_n or 1)
        return int(len(self.strikes))

    def _table(self, quantity: Quantity) -> dict[str, np.ndarray]:
        tables = {"angle": self.angles, "grf": self.grf, "excitation": self.excitations, "emg": self.emg}
        if quantity not in tables:
            raise ValueError(f"quantity must be one of {sorted(tables)}, not {quantity!r}")
        return tables[quantity]

    def has(self, quantity: Quantity, key: str) -> bool:
        """Whether at least one cycle carries this curve."""
        rows = self._table(quantity).get(key)
        return rows is not None and bool(np.isfinite(rows).all(axis=1).any())

    def curve(self, quantity: Quantity, key: str) -> tuple[np.ndarray, np.ndarray, int]:
        """Ensemble ``(mean (101,), sd (101,), n)`` over the complete cycles of one curve.

        The SD is the sample SD (ddof 1); with a single cycle it is NaN. Raises ``KeyError`` when absent.
        """
        rows = self._table(quantity).get(key)
        if rows is None:
            raise KeyError(f"no {quantity} curve {key!r}")
        stored_sd = self.summary_sd.get(quantity, {}).get(key)
        if stored_sd is not None:
            return rows[0].copy(), stored_sd.copy(), self.n_cycles
        complete = rows[np.isfinite(rows).all(axis=1)]
        n = len(complete)
        if n == 0:
            raise KeyError(f"no complete cycle of {quantity} curve {key!r}")
        mean = complete.mean(axis=0)
        sd = complete.std(axis=0, ddof=1) if n > 1 else np.full(N_POINTS, np.nan)
        return mean, sd, n


@dataclass
class GaitCycles:
    """Cycles of one gait source (simulation, lab trial, normative set), per side ``"r"``/``"l"``."""

    source: str
    label: str
    kind: str  # "simulation" | "c3d" | "opensim" | "normative"
    speed: float | None  # m/s, mean over the cycles when known
    sides: dict[str, SideCycles] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)

    def side(self, side: str) -> SideCycles:
        """Cycles of ``"r"`` or ``"l"``; an empty :class:`SideCycles` when that side has none."""
        return self.sides.get(side, SideCycles())

    @property
    def is_summary(self) -> bool:
        """True for mean ± SD sets (normative data) rather than individual cycles."""
        return any(s.summary_sd for s in self.sides.values())


def normalize_cycle(time: np.ndarray, values: np.ndarray, start: float, end: float) -> np.ndarray:
    """Resample ``values`` (T,) linearly onto 101 points from ``start`` to ``end`` (s).

    Short NaN gaps (a few samples) are bridged by the interpolation; a window that is not covered by
    samples, or that is more than 10 % NaN, gives an all-NaN row, so the cycle is left out of the mean.
    """
    if not end > start:
        raise ValueError(f"cycle end {end} must be after start {start}")
    inside = (time >= start) & (time <= end)
    if time.size < 2 or time[0] > start + 1e-9 or time[-1] < end - 1e-9:
        return np.full(N_POINTS, np.nan)
    window = values[inside]
    if window.size and np.mean(~np.isfinite(window)) > 0.10:
        return np.full(N_POINTS, np.nan)
    good = np.isfinite(values)
    if good.sum() < 2:
        return np.full(N_POINTS, np.nan)
    return np.interp(np.linspace(start, end, N_POINTS), time[good], values[good])
