"""Compare two gait sources curve by curve: Pearson R, RMSE, RMSE in SD units, best circular lag, CMC.

All metrics compare ensemble means (101 samples, 0–100 % cycle). Angles in degrees, lag in % cycle.
The lag (and R at that lag) is given only when both curves span at least :data:`MIN_RANGE_FOR_LAG`
(5 deg for angles, 0.2 body weights for GRF): a near-flat curve's best shift is noise.

EMG: where one source has measured EMG envelopes and the other simulated excitations of the same
muscle, R between their mean cycles; for every muscle with EMG, the on/off agreement (%) with the
normative on/off windows (:mod:`gaitsim.analysis.emg`).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from gaitsim.analysis.cycles import ANGLE_NAMES, N_POINTS, SPATIOTEMPORAL_UNITS, GaitCycles, SideCycles
from gaitsim.analysis.emg import on_off_agreement
from gaitsim.analysis.normative import emg_on_off
from gaitsim.errors import ConfigError

#: Largest circular shift searched (% cycle), both directions.
MAX_LAG_PCT = 50
#: Smallest range (max - min of the mean curve) of both curves for a lag to be reported.
MIN_RANGE_FOR_LAG: dict[str, float] = {"angle": 5.0, "grf": 0.2}


@dataclass(frozen=True)
class CurveMetrics:
    """How curve A matches reference curve B (both ensemble means over 0–100 %).

    ``rmse`` in the curve's unit (deg for angles, body weights for GRF); ``offset`` = the mean of A − B over
    the cycle, the part of the RMSE a constant shift explains (RMSE² = offset² + the variance of A − B:
    a crouched walk is offset, a mistimed one is not); ``rmse_sd`` = RMSE divided by
    the mean SD of B over the cycle (None when B has no SD); ``lag`` (% cycle) is the circular shift of
    A that best matches B — positive when A's features occur later than B's — and ``r_at_lag`` the R
    after that shift (both None when either curve is near-flat, see the module docstring); ``cmc``
    the coefficient of multiple correlation of the two curves (Kadaba 1989 / Ferrari 2010 form; NaN
    where it is undefined).
    """

    r: float
    rmse: float
    offset: float
    rmse_sd: float | None
    lag: float | None
    r_at_lag: float | None
    cmc: float
    n_a: int
    n_b: int


@dataclass(frozen=True)
class EmgMetrics:
    """One muscle's measured EMG (from ``emg_source``): ``on_off_agreement_pct`` with the normative
    on/off windows (None without norms), ``r_excitation`` = R of the mean envelope with the other
    source's mean simulated excitation (None when it has none), ``n_cycles`` of EMG."""

    emg_source: str
    on_off_agreement_pct: float | None
    r_excitation: float | None
    n_cycles: int


@dataclass
class Comparison:
    """Metrics of A against reference B: ``sides[side][key]`` with keys pelvis_tilt/hip/knee/ankle and
    ``grf_vertical``; only curves present in both sources appear."""

    a_label: str
    b_label: str
    side: str  # "r" | "l" | "both"
    sides: dict[str, dict[str, CurveMetrics]] = field(default_factory=dict)
    #: side -> key -> (A's mean, B's mean), units in SPATIOTEMPORAL_UNITS
    spatiotemporal: dict[str, dict[str, tuple[float | None, float | None]]] = field(default_factory=dict)
    emg: dict[str, dict[str, EmgMetrics]] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    #: results that look wrong (a fall, implausible cadence …), from either source
    warnings: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready nested dict: a, b, side, units, sides (curve metrics), spatiotemporal, emg, notes,
        warnings."""
        return {
            "a": self.a_label,
            "b": self.b_label,
            "side": self.side,
            "units": {
                "angles": "deg",
                "grf_vertical": "body weights",
                "lag": "% gait cycle",
                "spatiotemporal": dict(SPATIOTEMPORAL_UNITS),
                "on_off_agreement_pct": "% gait cycle",
            },
            "sides": {
                s: {k: {n: _json_number(v) for n, v in asdict(m).items()} for k, m in metrics.items()}
                for s, metrics in self.sides.items()
            },
            "spatiotemporal": {
                s: {k: {"a": _json_number(a), "b": _json_number(b)} for k, (a, b) in values.items()}
                for s, values in self.spatiotemporal.items()
            },
            "emg": {
                s: {k: {n: _json_number(v) for n, v in asdict(m).items()} for k, m in metrics.items()}
                for s, metrics in self.emg.items()
            },
            "notes": list(self.notes),
            "warnings": list(self.warnings),
        }

    def to_frame(self):
        """One row per (side, curve): side, curve, r, rmse, offset, rmse_sd, lag, r_at_lag, cmc, n_a, n_b."""
        import pandas as pd

        rows = [
            {"side": s, "curve": k, **asdict(m)}
            for s, metrics in self.sides.items()
            for k, m in metrics.items()
        ]
        columns = ["side", "curve", *CurveMetrics.__dataclass_fields__]
        return pd.DataFrame(rows, columns=columns)


def _json_number(value: Any) -> Any:
    if isinstance(value, float | np.floating) and not math.isfinite(value):
        return None
    return float(value) if isinstance(value, np.floating) else value


def pearson(a: np.ndarray, b: np.ndarray) -> float:
    """Pearson R of two curves; NaN when either is constant."""
    a, b = a - a.mean(), b - b.mean()
    denominator = math.sqrt(float(a @ a) * float(b @ b))
    return float(a @ b / denominator) if denominator > 0 else float("nan")


def best_lag(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """(lag in % cycle, R at that lag): the circular shift k of A maximizing R with B.

    The cycle is periodic, so sample 100 % (= 0 % of the next cycle) is dropped before shifting.
    Positive k: A reaches its features k % later than B (A(t) ~ B(t - k)).
    """
    a100, b100 = a[: N_POINTS - 1], b[: N_POINTS - 1]
    best = (0.0, pearson(a100, b100))
    for k in range(-MAX_LAG_PCT, MAX_LAG_PCT + 1):
        r = pearson(np.roll(a100, -k), b100)
        if np.isfinite(r) and (not np.isfinite(best[1]) or r > best[1] + 1e-12):
            best = (float(k), r)
    return best


def cmc(a: np.ndarray, b: np.ndarray) -> float:
    """Coefficient of multiple correlation of two waveforms (Ferrari et al. 2010 form).

    sqrt(1 - within-frame variance / total variance); NaN when the ratio exceeds 1 (curves too unlike).
    """
    y = np.stack([a, b])
    groups, frames = y.shape
    within = float(((y - y.mean(axis=0)) ** 2).sum()) / (frames * (groups - 1))
    total = float(((y - y.mean()) ** 2).sum()) / (frames * groups - 1)
    if total <= 0:
        return float("nan")
    ratio = within / total
    return math.sqrt(1.0 - ratio) if ratio <= 1.0 else float("nan")


def curve_metrics(a: SideCycles, b: SideCycles, quantity: str, key: str) -> CurveMetrics:
    """All metrics of one curve of A against the same curve of reference B."""
    mean_a, _, n_a = a.curve(quantity, key)
    mean_b, sd_b, n_b = b.curve(quantity, key)
    rmse = float(np.sqrt(np.mean((mean_a - mean_b) ** 2)))
    mean_sd = float(np.mean(sd_b)) if np.isfinite(sd_b).all() else float("nan")
    floor = MIN_RANGE_FOR_LAG.get(quantity, 0.0)
    lag: float | None = None
    r_at_lag: float | None = None
    if min(float(np.ptp(mean_a)), float(np.ptp(mean_b))) >= floor:
        lag, r_at_lag = best_lag(mean_a, mean_b)
    return CurveMetrics(
        r=pearson(mean_a, mean_b),
        rmse=rmse,
        offset=float(np.mean(mean_a - mean_b)),
        rmse_sd=rmse / mean_sd if mean_sd > 0 else None,
        lag=lag,
        r_at_lag=r_at_lag,
        cmc=cmc(mean_a, mean_b),
        n_a=n_a,
        n_b=n_b,
    )


def emg_metrics(a: SideCycles, b: SideCycles, a_label: str, b_label: str) -> dict[str, EmgMetrics]:
    """Per muscle with measured EMG in A (else B): on/off agreement with norms, R with excitation."""
    windows = emg_on_off()
    out = {}
    for measured, other, label in ((a, b, a_label), (b, a, b_label)):
        for muscle in measured.emg:
            if muscle in out or not measured.has("emg", muscle):
                continue
            envelope, _, n = measured.curve("emg", muscle)
            r = None
            if other.has("excitation", muscle):
                r = pearson(envelope, other.curve("excitation", muscle)[0])
            agreement = on_off_agreement(envelope, windows[muscle]) if muscle in windows else None
            out[muscle] = EmgMetrics(label, agreement, r, n)
    return out


def compare_cycles(a: GaitCycles, b: GaitCycles, *, side: str = "r") -> Comparison:
    """Compare A against reference B on ``side`` ("r", "l" or "both").

    Joints hip, knee, ankle (pelvis tilt when both carry it) and the vertical GRF, wherever both
    sources have that curve. Raises :class:`ConfigError` when nothing can be compared.
    """
    wanted = {"r": ("r",), "l": ("l",), "both": ("r", "l")}.get(side)
    if wanted is None:
        raise ConfigError(f"side must be r, l or both, not {side!r}")
    result = Comparison(a_label=a.label, b_label=b.label, side=side)
    curves = [("angle", key, key) for key in ANGLE_NAMES] + [("grf", "vertical", "grf_vertical")]
    for s in wanted:
        side_a, side_b = a.side(s), b.side(s)
        metrics = {}
        for quantity, key, name in curves:
            if side_a.has(quantity, key) and side_b.has(quantity, key):
                metrics[name] = curve_metrics(side_a, side_b, quantity, key)
            elif side_a.has(quantity, key) or side_b.has(quantity, key):
                only = a.label if side_a.has(quantity, key) else b.label
                result.notes.append(f"{name} ({s}) only in {only}: not compared")
        if metrics:
            result.sides[s] = metrics
        st_a, st_b = side_a.spatiotemporal, side_b.spatiotemporal
        if st_a or st_b:
            result.spatiotemporal[s] = {
                k: (st_a.get(k), st_b.get(k)) for k in SPATIOTEMPORAL_UNITS if k in st_a or k in st_b
            }
        emg = emg_metrics(side_a, side_b, a.label, b.label)
        if emg:
            result.emg[s] = emg
    for cycles in (a, b):
        result.warnings += [w for w in cycles.meta.get("warnings", []) if w not in result.warnings]
        result.notes += [f"{cycles.label}: {n}" for n in cycles.meta.get("notes", [])]
    if not result.sides:
        raise ConfigError(f"nothing to compare: {a.label} and {b.label} share no curve on side {side}")
    return result
