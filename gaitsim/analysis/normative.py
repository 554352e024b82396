"""Schwartz et al. 2008 normative gait (five speed classes) as :class:`GaitCycles`, and the class rule.

Class rule: the dimensionless speed ``v / sqrt(g L)`` (L = leg length in m; adult default 0.90 m,
``schwartz2008_classes.json``) picks the class whose published dimensionless speed is nearest
(VerySlow 0.17, Slow 0.29, Free 0.43, Fast 0.56, VeryFast 0.69). The published GRF covers the whole
gait cycle; here it is re-sampled over stance (0 to the class's foot off) like every other GRF.

Spatiotemporal normal values come from the published class means of dimensionless cadence c* and step
length s* (Hof 1996 scaling, sheet ANOVA of the original spreadsheet), scaled with the leg length L:
cadence = 60 c* sqrt(g / L) steps/min, stride length = 2 s* L m, stride time = 120 / cadence s.
"""

from __future__ import annotations

import json
import math
from functools import lru_cache

import numpy as np

from gaitsim.analysis.cycles import PCT, GaitCycles, SideCycles
from gaitsim.errors import ConfigError
from gaitsim.paths import reference_file

G = 9.80665
CLASS_NAMES: tuple[str, ...] = ("VerySlow", "Slow", "Free", "Fast", "VeryFast")
TABLES = {"angle": "angles", "grf": "grf", "excitation": "excitations"}


@lru_cache(maxsize=1)
def class_table() -> dict:
    """The class definitions (dimensionless speed, event timing, default leg length) as shipped."""
    return json.loads(reference_file("normative", "schwartz2008_classes.json").read_text(encoding="utf-8"))


def dimensionless_speed(speed: float, leg_length: float | None = None) -> float:
    """``v / sqrt(g L)`` with L in m (default: the adult leg length of the class table)."""
    length = leg_length or class_table()["default_leg_length_m"]
    return float(speed / math.sqrt(G * length))


def speed_class(speed: float, leg_length: float | None = None) -> str:
    """Name of the class nearest in dimensionless speed to ``speed`` (m/s)."""
    if not (speed > 0 and math.isfinite(speed)):
        raise ConfigError(f"walking speed must be a positive number of m/s, not {speed}")
    target = dimensionless_speed(speed, leg_length)
    classes = class_table()["classes"]
    return min(CLASS_NAMES, key=lambda name: abs(classes[name]["dimensionless_speed"] - target))


def canonical_class(name: str) -> str:
    """Case-insensitive class name -> canonical spelling; ConfigError lists the valid ones."""
    for candidate in CLASS_NAMES:
        if candidate.lower() == name.strip().lower().replace("_", "").replace("-", ""):
            return candidate
    raise ConfigError(
        f"unknown Schwartz 2008 class {name!r}; choose one of {', '.join(CLASS_NAMES)}, or auto"
    )


@lru_cache(maxsize=1)
def _curves():
    import pandas as pd

    return pd.read_csv(reference_file("normative", "schwartz2008_curves.csv"), comment="#")


def normative_cycles(name: str, leg_length: float | None = None) -> GaitCycles:
    """One class as a summary set: each curve one row (the mean) plus its SD, both sides alike."""
    name = canonical_class(name)
    info = class_table()["classes"][name]
    frame = _curves()
    frame = frame[(frame["speed_class"] == name) & frame["quantity"].isin(TABLES)]
    foot_off = float(info["foot_off_pct"])
    tables: dict[str, dict[str, np.ndarray]] = {"angle": {}, "grf": {}, "excitation": {}}
    sds: dict[str, dict[str, np.ndarray]] = {"angle": {}, "grf": {}, "excitation": {}}
    for (quantity, key), group in frame.groupby(["quantity", "key"]):
        mean, sd = _resampled(group, PCT * foot_off / 100.0 if quantity == "grf" else PCT)
        tables[quantity][key] = mean[None, :]
        sds[quantity][key] = sd
    length = leg_length or class_table()["default_leg_length_m"]
    speed = info["dimensionless_speed"] * math.sqrt(G * length)
    cadence = 60.0 * info["dimensionless_cadence"] * math.sqrt(G / length)
    spatio = {
        "speed": speed,
        "cadence": cadence,
        "stride_length": 2.0 * info["dimensionless_step_length"] * length,
        "stride_time": 120.0 / cadence,
        "stance_pct": foot_off,
        "double_support_pct": float(info["double_support_pct"]),
    }

    def side() -> SideCycles:
        return SideCycles(
            angles={k: v.copy() for k, v in tables["angle"].items()},
            grf={k: v.copy() for k, v in tables["grf"].items()},
            excitations={k: v.copy() for k, v in tables["excitation"].items()},
            toe_off_pct=np.array([foot_off]),
            spatiotemporal=dict(spatio),
            summary_sd={q: {k: v.copy() for k, v in d.items()} for q, d in sds.items()},
            summary_n=None,
        )

    return GaitCycles(
        source=f"schwartz2008:{name}",
        label=f"Schwartz 2008 {name}",
        kind="normative",
        speed=speed,
        sides={"r": side(), "l": side()},
        meta={
            "dimensionless_speed": info["dimensionless_speed"],
            "leg_length_m": length,
            "speed_note": "speed = dimensionless speed x sqrt(g L) for the leg length used",
            "source": class_table()["source"],
            "licence": class_table()["licence"],
        },
    )


#: quantities of the curves file that are joint kinetics (not :class:`GaitCycles` curves)
KINETICS = ("moment", "power")


def normative_kinetics(name: str) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """``"<joint>_moment"`` (N·m/kg; hip and knee extensor +, ankle plantarflexor +) and ``"<joint>_power"``
    (W/kg, generation +) of one class: ``(mean, sd)`` over 0..100 % of the gait cycle (101 points)."""
    frame = _curves()
    frame = frame[(frame["speed_class"] == canonical_class(name)) & frame["quantity"].isin(KINETICS)]
    return {
        f"{key}_{quantity}": _resampled(group, PCT)
        for (quantity, key), group in frame.groupby(["quantity", "key"])
    }


def _resampled(group, where: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One curve's published (mean, sd), sampled every 2 % of the cycle, interpolated at ``where`` (%)."""
    group = group.sort_values("pct_cycle")
    pct = group["pct_cycle"].to_numpy(float)
    return np.interp(where, pct, group["mean"].to_numpy(float)), np.interp(
        where, pct, group["sd"].to_numpy(float)
    )


def emg_on_off() -> dict[str, list[tuple[float, float]]]:
    """Normative EMG on/off windows (% gait cycle) per paper abbreviation (ILPSO, GMAX, …, TA)."""
    data = json.loads(reference_file("normative", "emg_on_off.json").read_text(encoding="utf-8"))
    return {k: [(float(a), float(b)) for a, b in v] for k, v in data["muscles"].items()}
