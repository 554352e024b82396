"""The objective: one candidate in, its reward and what the walk did out. A plain picklable function.

With ``optimizer.evaluations > 1`` a candidate walks several times from initial states perturbed by
a generation-wide set of offsets (common random numbers: every candidate of a generation faces the
same perturbations, so their ranking is fair) and scores the mean — a gait that survives only from
one exact state is a lottery ticket, not a solution (FINDINGS: the dynamics are chaotic).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitsim.scenario import Scenario
from gaitsim.simulation.rollout import run_episode


@dataclass(frozen=True)
class Candidate:
    """Everything a worker needs to evaluate one individual (small, picklable)."""

    scenario: Scenario
    params: np.ndarray  #: (37,) controller parameters
    init_state: np.ndarray  #: (12,) initial-state values
    offsets: np.ndarray  #: (evaluations, 12) additive initial-state perturbations (row 0 is zeros)


@dataclass(frozen=True)
class Evaluation:
    """Fitness and diagnostics of one candidate (means over its evaluations)."""

    reward: float
    duration: float  #: s survived
    distance: float  #: m walked
    n_steps: float  #: completed footsteps
    falls: int  #: evaluations that ended in a fall
    components: dict[str, float]  #: weighted reward terms (sum = reward)
    fall_reason: str  #: of the first evaluation, "" if it did not fall

    @property
    def speed(self) -> float:
        return self.distance / self.duration if self.duration > 0 else 0.0


def perturbation_offsets(
    scenario: Scenario, generation: int, span: np.ndarray, *, seed_salt: int = 0
) -> np.ndarray:
    """Initial-state offsets shared by all candidates of ``generation`` (row 0: no perturbation)."""
    n = scenario.optimizer.evaluations
    offsets = np.zeros((n, span.size))
    if n > 1:
        rng = np.random.default_rng([scenario.optimizer.seed, generation, 7919 + seed_salt])
        offsets[1:] = scenario.optimizer.perturbation * span * rng.uniform(-1, 1, size=(n - 1, span.size))
    return offsets


def evaluate(candidate: Candidate) -> Evaluation:
    """Walk ``candidate`` once per offset row; return the mean reward and diagnostics."""
    outs = [
        run_episode(candidate.scenario, candidate.params, candidate.init_state + off)
        for off in candidate.offsets
    ]
    n = len(outs)
    keys = outs[0].weighted.keys()
    return Evaluation(
        reward=float(sum(o.reward for o in outs) / n),
        duration=float(sum(o.duration for o in outs) / n),
        distance=float(sum(o.distance for o in outs) / n),
        n_steps=float(sum(o.terms.n_steps for o in outs) / n),
        falls=sum(o.fell for o in outs),
        components={k: float(sum(o.weighted[k] for o in outs) / n) for k in keys},
        fall_reason=outs[0].fall_reason,
    )
