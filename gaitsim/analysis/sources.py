"""Any gait source the CLI accepts, as cycles: results .h5, .c3d, .mot/.sto, or a normative set."""

from __future__ import annotations

import tempfile
from pathlib import Path

from gaitsim.analysis.cycles import GaitCycles
from gaitsim.analysis.normative import normative_cycles, speed_class
from gaitsim.analysis.segment import gait_cycles
from gaitsim.contact import CONTACT_N
from gaitsim.errors import ConfigError, InputFileError
from gaitsim.results import Results, write_results

NORMATIVE_PREFIX = "schwartz2008:"
SIDES = {"r": ("r",), "l": ("l",), "both": ("r", "l")}


def parse_side(side: str) -> str:
    """ "R", "r", "right" -> "r"; "L" -> "l"; "both" -> "both"."""
    value = str(side).strip().lower()
    value = {"right": "r", "left": "l"}.get(value, value)
    if value not in SIDES:
        raise ConfigError(f"side must be R, L or both, not {side!r}")
    return value


def is_normative(source: str | Path) -> bool:
    return str(source).lower().startswith(NORMATIVE_PREFIX)


def load_cycles(
    source: str | Path,
    *,
    side: str = "both",
    speed: float | None = None,
    leg_length: float | None = None,
    grf_threshold: float = CONTACT_N,
) -> GaitCycles:
    """Cycles of one source, keeping only ``side`` ("r", "l", "both").

    ``source`` is a file path (results ``.h5``, ``.c3d``, ``.mot``, ``.sto``) or a normative set:
    ``"schwartz2008:Free"`` (VerySlow, Slow, Free, Fast, VeryFast), ``"schwartz2008:auto"`` (class
    matched to ``speed`` in m/s with ``leg_length`` in m; Free when no speed is known) or
    ``"schwartz2008:1.3"`` (class matched to 1.3 m/s).
    """
    keep = SIDES[parse_side(side)]
    if is_normative(source):
        cycles = normative_cycles(
            _class_for(str(source)[len(NORMATIVE_PREFIX) :], speed, leg_length), leg_length
        )
    else:
        from gaitsim.io import read_trial

        trial = read_trial(source)
        if not trial.angles and not trial.grf:
            raise InputFileError("nothing to analyse: no sagittal joint angles or GRF recognized", source)
        cycles = gait_cycles(trial, grf_threshold=grf_threshold)
        if not any(s in cycles.sides for s in keep):
            found = "; ".join(
                f"{s.upper()}: {len(cycles.meta['events'][s]['strikes'])} strike(s) from "
                f"{cycles.meta['event_source'][s]}"
                for s in keep
            )
            raise InputFileError(f"no complete gait cycle (two strikes of one foot needed; {found})", source)
    cycles.sides = {s: c for s, c in cycles.sides.items() if s in keep}
    return cycles


def results_cycles(res: Results) -> GaitCycles | None:
    """Cycles of an in-memory replay, read as any results file is (through a temporary file); None when
    it has no complete gait cycle (a walk that fell within a stride)."""
    with tempfile.TemporaryDirectory() as tmp:
        try:
            return load_cycles(write_results(Path(tmp) / "walk.h5", res))
        except InputFileError:
            return None


def _class_for(spec: str, speed: float | None, leg_length: float | None) -> str:
    spec = spec.strip()
    if spec.lower() == "auto":
        if speed is None:
            return "Free"
        return speed_class(speed, leg_length)
    try:
        value = float(spec)
    except ValueError:
        return spec
    return speed_class(value, leg_length)
