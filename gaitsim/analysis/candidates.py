"""Which of an optimization's candidates walks most like a human: each generation's best, measured.

The reward and the human-like-walk rules disagree inside one run: session 16's run T4 ended on a best
reward whose walk misses 16 of the rules, while its generation 13's best misses 7 (hip and knee within
the issue's R and RMSE limits). The reward is what the search climbs; the rules are how a walk is judged
(:mod:`gaitsim.analysis.human_likeness`), so after a run every generation's best (kept in the checkpoint)
is replayed once, unperturbed, over ``duration`` and measured against normal adults at its own speed. A
run with a target speed also judges the walk's final speed (its last 10 s) against the target, one more
rule (:data:`gaitsim.walking.TARGET_SPEED_BAND`): the human-likeness rules know no target, so without it
a walk one miss better but far from the target would rank first. The ranking: walks that do not fall
first, then fewest misses, then the higher reward (then the earlier generation). Robustness is not
measured here — `gaitsim robustness` judges the chosen walk.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gaitsim.analysis.human_likeness import HumanLikeness, assess_human_likeness
from gaitsim.analysis.sources import results_cycles
from gaitsim.optimize.cmaes import read_checkpoint
from gaitsim.results import Results
from gaitsim.scenario import Scenario, is_free_speed, scenario_from_toml
from gaitsim.simulation.replay import outcome_to_results, recorded_final_speed
from gaitsim.simulation.rollout import run_episode
from gaitsim.walking import on_target


@dataclass(frozen=True)
class Candidate:
    """One generation's best as the checkpoint kept it."""

    generation: int
    reward: float  #: the optimization's fitness of it (mean over its evaluations)
    params: np.ndarray
    init: np.ndarray


@dataclass(frozen=True)
class CandidateQuality:
    """A candidate's unperturbed replay, measured."""

    candidate: Candidate
    fell: bool
    duration: float  #: s walked
    speed: float  #: m/s, as the human-likeness measurement computes it (nan without cycles)
    quality: HumanLikeness | None  #: None when the replay has no complete gait cycle
    #: the final speed lies outside the target-speed band (False without a target speed)
    off_target: bool = False

    @property
    def misses(self) -> int:
        """Failed rules: human-likeness and the target speed (every rule failed for a walk without cycles)."""
        if self.quality is None:
            return 10**6
        return len(self.quality.misses) + int(self.off_target)

    def rank_key(self) -> tuple:
        return (self.fell, self.misses, -self.candidate.reward, self.candidate.generation)


def checkpoint_candidates(checkpoint: str | Path) -> tuple[Scenario, list[Candidate]]:
    """The scenario of a checkpointed run and every generation's best it kept, in generation order."""
    state = read_checkpoint(checkpoint)
    scenario = scenario_from_toml(state.scenario_toml, source=str(checkpoint))
    bests = [Candidate(g.generation, float(g.reward), g.params, g.init) for g in state.generation_bests]
    return scenario, bests


def replay_candidate(scenario: Scenario, candidate: Candidate, duration: float) -> Results:
    """The candidate's unperturbed walk over ``duration`` s, recorded (provenance names its generation)."""
    sc = scenario.replace(task={"duration": float(duration)})
    outcome = run_episode(sc, candidate.params, candidate.init, record=True)
    provenance = {"kind": "candidate", "generation": candidate.generation, "reward": candidate.reward}
    return outcome_to_results(sc, candidate.params, candidate.init, outcome, provenance=provenance)


def measure_candidate(job: tuple[Scenario, Candidate, float]) -> CandidateQuality:
    """Replay one candidate and measure it (a top-level function, so any executor can run it)."""
    scenario, candidate, duration = job
    res = replay_candidate(scenario, candidate, duration)
    cycles = results_cycles(res)  # None: no complete gait cycle, a walk that fell early
    quality = assess_human_likeness(cycles) if cycles is not None else None
    speed = quality.speed if quality is not None else float("nan")
    target = scenario.task.target_speed
    off_target = not is_free_speed(target) and not on_target(recorded_final_speed(res), target)
    return CandidateQuality(
        candidate, bool(res.fell), float(res.duration), float(speed), quality, off_target=off_target
    )


def count_misses(job: tuple[Scenario, np.ndarray, np.ndarray]) -> int:
    """Human-likeness rules missed by the unperturbed walk of (params, init) over the scenario's task: the
    final selection's :data:`gaitsim.optimize.selection.Judge` (a walk without a gait cycle misses all)."""
    scenario, params, init = job
    candidate = Candidate(-1, float("nan"), np.asarray(params), np.asarray(init))
    return measure_candidate((scenario, candidate, scenario.task.duration)).misses


def rank_candidates(
    scenario: Scenario,
    candidates: Iterable[Candidate],
    executor: Executor,
    *,
    duration: float = 20.0,
    on_done: Callable[[CandidateQuality], None] | None = None,
) -> list[CandidateQuality]:
    """Measure every candidate on ``executor`` and return them best first (module docstring)."""
    jobs = [(scenario, c, duration) for c in candidates]
    measured = []
    for q in executor.map(measure_candidate, jobs):
        measured.append(q)
        if on_done is not None:
            on_done(q)
    return sorted(measured, key=CandidateQuality.rank_key)
