"""The final robust selection: which of an optimization's good candidates to ship.

The best single sample of a noisy fitness is its luckiest, not its most robust (the winner's curse):
with ``optimizer.evaluations = 2`` a candidate is ranked on one disturbed walk, and the sample that
drew an easy disturbance wins. Session 14 measured it on the 1.62 m/s sweep stage: its best sample
survived 88/67.5/58 % of ``gaitsim robustness``'s three tests, CMA-ES's distribution mean of the same
checkpoint 100/87.5/100 %. So after the last generation a small pool — the best of each of the last
``optimizer.selection_pool`` generations, the best ever, and the distribution mean (pycma's
``xfavorite``) — walks ``optimizer.selection_trials`` fresh trials each (common to the pool, drawn
like the fitness's) and the member that falls least wins, the highest mean reward breaking ties. Falls
rank first because a mean reward can prefer a walk that always falls late over one that rarely falls:
session 15's run C9 (``w_knee`` 15, where walking hyperextended costs nearly as much as a fall)
selected a member that fell in 8 of 8 trials over one that fell in 1 of 8. The pool is re-scored on
the scenario's full task, so the horizon curriculum's short generations compete fairly.
"""

from __future__ import annotations

from collections.abc import Sequence
from concurrent.futures import Executor
from dataclasses import dataclass

import numpy as np

from gaitsim.optimize.cmaes import Optimizer
from gaitsim.optimize.evaluate import Candidate, Evaluation, evaluate, generation_trials

#: the trials' random stream: a "generation" no optimization reaches, so they are fresh draws
SELECTION_STREAM = 10**9


@dataclass(frozen=True)
class PoolMember:
    """One candidate of the selection and how it scored."""

    label: str  #: "mean", "best" or "generation <n>"
    params: np.ndarray
    init: np.ndarray
    reward: float  #: mean reward over the selection trials
    falls: int  #: of the selection trials
    speed: float  #: m/s, mean over the trials


@dataclass(frozen=True)
class Selection:
    """The pool, in the order it was scored, and the winner's index."""

    trials: int
    pool: tuple[PoolMember, ...]
    chosen: int

    @property
    def winner(self) -> PoolMember:
        return self.pool[self.chosen]


def selection_pool(optimizer: Optimizer) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(label, params, init) of the distribution mean, the best ever and the last generations' bests,
    without repeats."""
    st, space = optimizer.state, optimizer.space
    mean_params, mean_init = space.from_unit(np.clip(np.asarray(optimizer.es.mean), 0.0, 1.0))
    pool = [("mean", mean_params, mean_init)]
    if st.best_params is not None and st.best_init is not None:
        pool.append(("best", st.best_params, st.best_init))
    recent = st.generation_bests[-optimizer.scenario.optimizer.selection_pool :]
    for g in reversed(recent):
        if not any(np.array_equal(g.params, p) and np.array_equal(g.init, i) for _, p, i in pool):
            pool.append((f"generation {g.generation}", g.params, g.init))
    return pool


def most_robust(members: Sequence[PoolMember]) -> int:
    """Index of the member with the fewest falls; among those the highest mean reward; then the earlier
    member (so the distribution mean before any sample)."""
    return min(range(len(members)), key=lambda k: (members[k].falls, -members[k].reward, k))


def select_robust(optimizer: Optimizer, executor: Executor) -> Selection:
    """Score :func:`selection_pool` on ``optimizer.selection_trials`` common trials of the full task and
    choose :func:`most_robust`."""
    scenario = optimizer.scenario
    n = scenario.optimizer.selection_trials
    span = optimizer.space.init.upper - optimizer.space.init.lower
    trials = generation_trials(scenario, SELECTION_STREAM, span, count=n)
    pool = selection_pool(optimizer)
    evals: list[Evaluation] = list(
        executor.map(evaluate, [Candidate(scenario, p, i, trials) for _, p, i in pool])
    )
    members = tuple(
        PoolMember(label, p, i, e.reward, e.falls, e.speed)
        for (label, p, i), e in zip(pool, evals, strict=True)
    )
    return Selection(n, members, most_robust(members))
