"""Compare two gait sources curve by curve: Pearson R, RMSE, RMSE in SD units, best circular lag, CMC.

All metrics compare ensemble means (101 samples, 0–100 % cycle). Angles in degrees, lag in % cycle.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

from gaitsim.analysis.cycles import GaitCycles

#: Largest circular shift searched (% cycle), both directions.
MAX_LAG_PCT = 50


@dataclass(frozen=True)
class CurveMetrics:
    """How curve A matches reference curve B (both ensemble means over 0–100 %).

    ``rmse`` in the curve's unit (deg for angles, body weights for GRF); ``rmse_sd`` = RMSE divided by
    the mean SD of B over the cycle (None when B has no SD); ``lag`` (% cycle) is the circular shift of
    A that best matches B — positive when A's features occur later than B's — and ``r_at_lag`` the R
    after that shift; ``cmc`` the coefficient of multiple correlation of the two curves (Kadaba 1989 /
    Ferrari 2010 form; NaN where it is undefined).
    """

    r: float
    rmse: float
    rmse_sd: float | None
    lag: float
    r_at_lag: float
    cmc: float
    n_a: int
    n_b: int


@dataclass
class Comparison:
    """Metrics of A against reference B: ``sides[side][key]`` with keys pelvis_tilt/hip/knee/ankle and
    ``grf_vertical``; only curves present in both sources appear."""

    a_label: str
    b_label: str
    side: str  # "r" | "l" | "both"
    sides: dict[str, dict[str, CurveMetrics]] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready nested dict: {"a", "b", "side", "sides": {side: {key: metrics}}, "notes"}."""
        return {
            "a": self.a_label,
            "b": self.b_label,
            "side": self.side,
            "units": {"angles": "deg", "grf_vertical": "body weights", "lag": "% gait cycle"},
            "sides": {
                s: {k: {n: _json_number(v) for n, v in asdict(m).items()} for k, m in metrics.items()}
                for s, metrics in self.sides.items()
            },
            "notes": list(self.notes),
        }

    def to_frame(self):
        """One row per (side, curve): columns side, curve, r, rmse, rmse_sd, lag, r_at_lag, cmc, n_a, n_b."""
        import pandas as pd

        rows = [
            {"side": s, "curve": k, **asdict(m)}
            for s, metrics in self.sides.items()
            for k, m in metrics.items()
        ]
        columns = ["side", "curve", *CurveMetrics.__dataclass_fields__]
        return pd.DataFrame(rows, columns=columns)


def _json_number(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def compare_cycles(a: GaitCycles, b: GaitCycles, *, side: str = "r") -> Comparison:
    """Compare A against reference B on ``side`` ("r", "l" or "both")."""
    raise NotImplementedError
