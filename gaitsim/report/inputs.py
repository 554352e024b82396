"""What the report knows about each input: its cycles, file hash, and (for results files) the scenario.

Cycles come from :func:`gaitsim.analysis.load_cycles`; a results file is read once
(:func:`gaitsim.results.read_results`) and gives the cycles, the scenario and the trajectory the model
animation draws. Nothing here computes gait statistics.
"""

from __future__ import annotations

import hashlib
import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gaitsim.analysis import GaitCycles, load_cycles
from gaitsim.errors import InputFileError
from gaitsim.scenario import is_free_speed

_HASH_CHUNK = 1 << 20


@dataclass(frozen=True)
class SimulationInfo:
    """The scenario of a results file, as the report header states it."""

    target_speed: float  # m/s; 0 = free speed (:attr:`free_speed`)
    weakness: dict[str, float]
    seed: int
    duration: float  # s simulated
    fell: bool
    fall_reason: str
    gaitsim_version: str
    scenario_name: str
    best: np.ndarray = field(default_factory=lambda: np.empty(0))  # reward per generation
    mean: np.ndarray = field(default_factory=lambda: np.empty(0))

    @property
    def free_speed(self) -> bool:
        return is_free_speed(self.target_speed)


@dataclass(frozen=True)
class ReportInput:
    """One INPUT of ``gaitsim report``: a results file, a lab trial, or a normative set."""

    source: str
    cycles: GaitCycles
    sha256: str | None  # of the file; None for a named normative set
    simulation: SimulationInfo | None
    trajectory: object | None = None  # gaitsim.results.Trajectory of a results file with time series

    @property
    def name(self) -> str:
        """Short name for tables: the file name, or the normative set's name."""
        return Path(self.source).name if self.sha256 else self.source

    @property
    def speed(self) -> float | None:
        """Mean walking speed (m/s) over the analysed cycles, when known."""
        return self.cycles.speed


def file_sha256(path: Path) -> str:
    """SHA-256 of a file, so a report names exactly which data it shows."""
    digest = hashlib.sha256()
    with path.open("rb") as f:
        while chunk := f.read(_HASH_CHUNK):
            digest.update(chunk)
    return digest.hexdigest()


def load_input(source: str | Path) -> ReportInput:
    """Load one input; every problem with it is an :class:`InputFileError` naming it."""
    source = str(source)
    path = Path(source)
    is_file = path.suffix != "" and ":" not in source.split("/")[-1]
    if is_file and not path.is_file():
        raise InputFileError("no such file", path)
    simulation = trajectory = None
    if is_file and path.suffix.lower() == ".h5":
        from gaitsim.analysis import gait_cycles
        from gaitsim.results import read_results, results_trial

        res = read_results(path)
        cycles = gait_cycles(results_trial(res, path))
        simulation, trajectory = _simulation_info(res), res.trajectory
    else:
        cycles = load_cycles(source)
    if not any(side.n_cycles for side in cycles.sides.values()):
        raise InputFileError("no complete gait cycle found (walk too short or fell too early)", source)
    sha = file_sha256(path) if is_file else None
    return ReportInput(source, cycles, sha, simulation, trajectory)


def _simulation_info(res) -> SimulationInfo:
    opt = res.optimization or _replayed_history(res.provenance)
    return SimulationInfo(
        target_speed=res.target_speed,
        weakness=res.weakness,
        seed=res.seed,
        duration=res.duration,
        fell=res.fell,
        fall_reason=res.fall_reason,
        gaitsim_version=res.gaitsim_version,
        scenario_name=_scenario_name(res.scenario_toml),
        best=np.asarray(opt.get("best", np.empty(0)), dtype=float).ravel(),
        mean=np.asarray(opt.get("mean", np.empty(0)), dtype=float).ravel(),
    )


def _replayed_history(provenance: dict) -> dict:
    """A replay keeps no optimization history; the solution it replayed does, when it is still there."""
    from gaitsim.results import read_results

    solution = provenance.get("solution") if provenance.get("kind") == "replay" else None
    if not solution or not Path(solution).is_file():
        return {}
    try:
        return read_results(solution).optimization or {}
    except InputFileError:
        return {}


def _scenario_name(toml_text: str) -> str:
    try:
        name = tomllib.loads(toml_text).get("name", "")
    except tomllib.TOMLDecodeError:
        return ""
    return name if isinstance(name, str) else ""


def paper_weakness(weakness: dict[str, float]) -> dict[str, float]:
    """Both legs weakened alike, named as the paper does: ``soleus_r`` and ``soleus_l`` at 0.6 -> ``SOL`` 0.6.

    Anything else keeps its muscle names.
    """
    from gaitsim.model.names import LEG_MUSCLES

    rest = dict(weakness)
    named: dict[str, float] = {}
    for muscle, abbreviation in LEG_MUSCLES:
        right, left = rest.get(f"{muscle}_r"), rest.get(f"{muscle}_l")
        if right is not None and right == left:
            named[abbreviation] = rest.pop(f"{muscle}_r")
            del rest[f"{muscle}_l"]
    return {**named, **rest}


def describe_weakness(weakness: dict[str, float]) -> str:
    """Human words for a weakness mapping (factor on Fmax), e.g. ``SOL 50 % Fmax, GAS 50 % Fmax``."""
    if not weakness:
        return "none"
    return ", ".join(f"{k} {100 * v:.0f} % Fmax" for k, v in sorted(paper_weakness(weakness).items()))


def weakness_json(weakness: dict[str, float]) -> str:
    """Canonical text of a weakness mapping, to tell conditions apart."""
    return json.dumps(weakness, sort_keys=True)
