"""The objective: one candidate in, its reward and what the walk did out. A plain picklable function.

With ``optimizer.evaluations > 1`` a candidate walks several times from initial states perturbed by
a generation-wide set of offsets (common random numbers: every candidate of a generation faces the
same perturbations, so their ranking is fair) and scores the mean — a gait that survives only from
one exact state is a lottery ticket, not a solution (FINDINGS: the dynamics are chaotic). The
perturbed walks may also carry excitation noise and one pelvis push at a random time
(``optimizer.excitation_noise``, ``optimizer.push_force``), the disturbances ``gaitsim robustness`` tests.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitsim.scenario import Scenario
from gaitsim.simulation.perturbation import Perturbation, Push
from gaitsim.simulation.rollout import run_episode
from gaitsim.walking import mean_speed


@dataclass(frozen=True)
class Trial:
    """One of a candidate's walks: an additive initial-state offset (12,) and the disturbances during it."""

    offset: np.ndarray
    perturbation: Perturbation | None = None


@dataclass(frozen=True)
class Candidate:
    """Everything a worker needs to evaluate one individual (small, picklable)."""

    scenario: Scenario
    params: np.ndarray  #: (37,) controller parameters
    init_state: np.ndarray  #: (12,) initial-state values
    trials: tuple[Trial, ...]  #: the walks it is scored over (the first one unperturbed)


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
        """Mean forward speed (m/s): mean distance over mean duration."""
        return mean_speed(self.distance, self.duration)


def generation_trials(
    scenario: Scenario, generation: int, span: np.ndarray, count: int | None = None
) -> tuple[Trial, ...]:
    """The walks every candidate of ``generation`` is scored over (common random numbers).

    Trial 0 is unperturbed; each further trial starts from an initial state offset by up to
    ``perturbation`` of each value's range ``span`` (12,) and, where configured, has excitation noise and
    one push of ``push_force`` N (random sign) at a random time in the middle of the horizon.
    ``count`` trials in all (default ``optimizer.evaluations``).
    """
    o = scenario.optimizer
    trials = [Trial(np.zeros(span.size))]
    rng = np.random.default_rng([o.seed, generation, 7919])
    horizon = scenario.task.duration
    for _ in range(1, o.evaluations if count is None else count):
        offset = o.perturbation * span * rng.uniform(-1, 1, size=span.size)
        pushes: tuple[Push, ...] = ()
        if o.push_force > 0.0:
            sign = 1.0 if rng.random() < 0.5 else -1.0
            pushes = (Push(time=float(rng.uniform(0.25, 0.75) * horizon), force=sign * o.push_force),)
        perturbation = None
        if pushes or o.excitation_noise > 0.0:
            perturbation = Perturbation(
                excitation_noise=o.excitation_noise, pushes=pushes, seed=int(rng.integers(2**31))
            )
        trials.append(Trial(offset, perturbation))
    return tuple(trials)


def evaluate(candidate: Candidate) -> Evaluation:
    """Walk ``candidate`` once per offset row; return the mean reward and diagnostics."""
    outs = [
        run_episode(
            candidate.scenario,
            candidate.params,
            candidate.init_state + trial.offset,
            perturbation=trial.perturbation,
        )
        for trial in candidate.trials
    ]
    n = len(outs)
    keys = outs[0].weighted.keys()
    return Evaluation(
        reward=float(sum(o.reward for o in outs) / n),
        duration=float(sum(o.duration for o in outs) / n),
        distance=float(sum(o.distance for o in outs) / n),
        n_steps=float(sum(o.n_steps for o in outs) / n),
        falls=sum(o.fell for o in outs),
        components={k: float(sum(o.weighted[k] for o in outs) / n) for k in keys},
        fall_reason=outs[0].fall_reason,
    )
