"""Simulate a stored solution again: the engine of ``gaitsim replay`` and ``gaitsim demo``.

A solution (or results) file holds the controller parameters, initial state and scenario; replaying
it with recording gives the full time series as a results file. Overrides (horizon, weakness,
target speed) make a new scenario from the stored one, so the new file records what was run.
"""

from __future__ import annotations

import hashlib
import warnings
from pathlib import Path

import numpy as np

from gaitsim.contact import contact_events
from gaitsim.errors import ConfigError, InputFileError
from gaitsim.model.names import COORDINATES
from gaitsim.results import Results, read_results, write_results
from gaitsim.scenario import Scenario, scenario_from_toml
from gaitsim.simulation.rollout import EpisodeOutcome, model_for, run_episode
from gaitsim.walking import final_speed


def outcome_to_results(
    scenario: Scenario,
    params: np.ndarray,
    init_state: np.ndarray,
    outcome: EpisodeOutcome,
    *,
    optimization: dict[str, np.ndarray] | None = None,
    provenance: dict | None = None,
) -> Results:
    """Package a recorded episode as :class:`Results`."""
    gm = model_for(scenario)
    tr = outcome.trajectory
    events: dict[str, np.ndarray] = {}
    if tr is not None:
        thr = scenario.reward.contact_threshold * gm.body_weight
        for s, side in enumerate(("r", "l")):
            strikes, offs = contact_events(tr.time, tr.grf[:, s, 1], thr)
            events[f"foot_strike_{side}"] = strikes
            events[f"foot_off_{side}"] = offs
    provenance = {
        **(provenance or {}),
        "model_sha256": model_fingerprint(scenario),
        "objective": scenario.objective.kind,  # also in the stored scenario; said here for readers
        "muscle_model": scenario.model.muscle,
    }
    reward = dict(outcome.weighted)
    reward.update({f"raw_{k}": v for k, v in outcome.terms.items()})
    reward["total"] = outcome.reward
    return Results(
        scenario_toml=scenario.to_toml(),
        params=np.asarray(params, dtype=np.float64),
        init_state=np.asarray(init_state, dtype=np.float64),
        fell=outcome.fell,
        fall_reason=outcome.fall_reason,
        duration=outcome.duration,
        body_mass=gm.body_mass,
        body_weight=gm.body_weight,
        muscle_names=tuple(m.name for m in gm.muscles),
        reward=reward,
        trajectory=tr,
        events=events,
        optimization=optimization or {},
        provenance=provenance,
    )


def model_fingerprint(scenario: Scenario) -> str:
    """SHA-256 of the scenario's generated MJCF: a replay on another model is not the same walk."""
    return hashlib.sha256(model_for(scenario).mjcf.encode()).hexdigest()


def replay(
    solution: str | Path,
    *,
    duration: float | None = None,
    weakness: dict[str, float] | None = None,
    target_speed: float | None = None,
) -> Results:
    """Simulate a stored solution again (no optimization), with optional overrides.

    ``None`` keeps the stored value; ``target_speed=0.0`` is free speed.
    """
    src = read_results(solution)
    try:
        scenario = scenario_from_toml(src.scenario_toml, source=str(solution))
    except ConfigError as exc:
        raise InputFileError(f"stored scenario is invalid ({exc.problem})", solution) from None
    overrides: dict = {}
    if duration is not None:
        overrides["task"] = {"duration": float(duration)}
    if target_speed is not None:
        overrides.setdefault("task", {})["target_speed"] = float(target_speed)
    if weakness is not None:
        overrides["model"] = {"weakness": dict(weakness)}
    if overrides:
        scenario = scenario.replace(**overrides)
    stored = src.provenance.get("model_sha256")
    if stored and weakness is None and stored != model_fingerprint(scenario):
        warnings.warn(
            f"{solution}: the model differs from the one this solution was found on; "
            "the replay may not reproduce the stored walk",
            stacklevel=2,
        )
    outcome = run_episode(scenario, src.params, src.init_state, record=True)
    provenance = {"kind": "replay", "solution": str(solution), "solution_provenance": src.provenance}
    return outcome_to_results(scenario, src.params, src.init_state, outcome, provenance=provenance)


def recorded_final_speed(res: Results) -> float:
    """:func:`gaitsim.walking.final_speed` of a recorded walk (fallen or not): its last 10 s, m/s."""
    tr = res.trajectory
    return final_speed(tr.time, tr.qpos[:, COORDINATES.index("pelvis_tx")], res.duration)


def achieved_speed(res: Results, path: Path | None = None) -> float:
    """Mean forward pelvis speed over the last 10 s of a walk (m/s); NaN for a fall. A parameters-only
    file (a shipped walk reused as a stage) is replayed from ``path`` to be measured."""
    if res.fell:
        return float("nan")
    if res.trajectory is None:
        if path is None:
            return float("nan")
        res = replay(path)
    return recorded_final_speed(res)


def replay_file(solution: str | Path, out: str | Path, *, duration: float | None = None) -> Path:
    """Replay ``solution`` and write its results file to ``out`` (used by ``gaitsim demo``)."""
    return write_results(out, replay(solution, duration=duration))


def solution_summary(res: Results) -> dict:
    """A small JSON-able summary of a results file (for --json output)."""
    return {
        "fell": res.fell,
        "fall_reason": res.fall_reason,
        "duration_s": res.duration,
        "reward": res.reward.get("total"),
        "target_speed_m_s": res.target_speed,  # 0 = free speed
        "free_speed": res.free_speed,
        "weakness": res.weakness,
        "seed": res.seed,
        "events": {k: len(v) for k, v in res.events.items()},
        "provenance": dict(res.provenance),
    }
