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

At a target speed, members whose trials' mean speed lies outside the target's band
(:data:`gaitsim.walking.TARGET_SPEED_BAND`) rank after all those inside it (session 28, run W29: GAS 0.6's
selection had shipped a walk 0.075 m/s slow because it fell in 2 trials of 56 rather than 4).

Among members that fall equally often, ``optimizer.selection_rank = "human_likeness"`` prefers the one
whose unperturbed walk misses the fewest human-likeness rules (then the higher reward): a few selection
trials do not tell robust walks apart, and the reward is not the judge of a walk. Session 18's run W10
(GAS 0.8): by reward the winner, 0 of 8 falls, missed 13 rules and survived 29 of 40 pushes of
``gaitsim robustness``; generation 12's best, also 0 of 8, missed 8 and survived 39 of 40. The rules are
the analysis layer's (:mod:`gaitsim.analysis.human_likeness`); the caller hands their count in as a
:data:`Judge` (``gaitsim.analysis.candidates.count_misses``), so optimization does not depend on analysis.

With ``optimizer.selection_push_phases`` N each member also walks ``gaitsim robustness``'s push test in
miniature (:func:`member_push_trials`): 2N walks, one push each at N phases of the member's own stride
(:mod:`gaitsim.simulation.stride_pushes`), both ways. Random-time pushes sample the stride's phases by chance:
session 27's run W28 (SOL 0.6) selected a member that fell in 0 of 16 trials and survived 34 of the test's
40 pushes, while generation 8's best, 1 of 16, survived 39. Pushes at fixed times (5 s + 1.2 s·k/N, session
27's first form of the option) took a 38-of-40 member there (W28b) but kept a 36-of-40 one on SOL 0.8
(W28c): the same instant is a different phase for each walk. The selection's phases sit halfway between
the test's ((k + 0.5)/N), so a member is not chosen on the very pushes it is then measured by.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass

import numpy as np

from gaitsim.errors import ConfigError
from gaitsim.optimize.cmaes import Optimizer
from gaitsim.optimize.evaluate import Candidate, Evaluation, Trial, evaluate, generation_trials
from gaitsim.scenario import Scenario, is_free_speed
from gaitsim.simulation.perturbation import Perturbation
from gaitsim.simulation.stride_pushes import SETTLE_S, Stride, StrideNotFound, phase_pushes, walk_stride
from gaitsim.walking import on_target

#: the trials' random stream: a "generation" no optimization reaches, so they are fresh draws
SELECTION_STREAM = 10**9

#: of a phase step: the selection's pushes fall halfway between the robustness test's
PUSH_PHASE_OFFSET = 0.5
#: s: the stride pushed when a member's undisturbed walk has none (it falls or barely steps): about the
#: shipped walks' stride (1.0-1.2 s from 0.8 to 1.8 m/s), so every member walks the same number of trials
FALLBACK_STRIDE = Stride(start=SETTLE_S, period=1.2)

#: (scenario, params, init) -> human-likeness rules its unperturbed walk over the scenario's task misses;
#: a top-level function, so any executor can run it
Judge = Callable[[tuple[Scenario, np.ndarray, np.ndarray]], int]


@dataclass(frozen=True)
class PoolMember:
    """One candidate of the selection and how it scored."""

    label: str  #: "mean", "best" or "generation <n>"
    params: np.ndarray
    init: np.ndarray
    reward: float  #: mean reward over the selection trials
    falls: int  #: of the selection trials
    speed: float  #: m/s, mean over the trials
    #: human-likeness rules its unperturbed walk misses (``selection_rank = "human_likeness"`` only)
    misses: int | None = None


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


def member_push_trials(member: tuple[Scenario, np.ndarray, np.ndarray]) -> tuple[Trial, ...]:
    """``optimizer.selection_push_phases`` pushed walks of one (scenario, params, init) member: one push of
    ``push_force`` N (0.1 s) at each phase of its own undisturbed stride (:data:`FALLBACK_STRIDE` without
    one), forward and backward, from its own initial state with nothing else disturbed; a top-level
    function, so any executor can run it."""
    scenario, params, init = member
    o = scenario.optimizer
    if o.selection_push_phases == 0:
        return ()
    try:
        stride = walk_stride(scenario, params, init, duration=scenario.task.duration)
    except StrideNotFound:
        stride = FALLBACK_STRIDE
    pushes = phase_pushes(stride, o.selection_push_phases, o.push_force, offset=PUSH_PHASE_OFFSET)
    return tuple(Trial(np.zeros(init.size), Perturbation(pushes=(push,))) for push in pushes)


def most_robust(members: Sequence[PoolMember], target_speed: float | None = None) -> int:
    """Index of the member with the fewest falls; among those the fewest human-likeness misses (when
    judged); then the highest mean reward; then the earlier member (so the distribution mean first). With a
    ``target_speed`` (m/s) members whose trials' mean speed lies outside its band
    (:data:`gaitsim.walking.TARGET_SPEED_BAND`) rank after every member inside it: a target-speed run that
    ships a walk off its target has not done its job however rarely that walk falls (session 28, run W29:
    GAS 0.6 chose generation 8's best, 2 of 56 falls at 1.375 m/s, over generation 15's, 4 falls at 1.452)."""

    def key(k: int) -> tuple:
        m = members[k]
        off = target_speed is not None and not on_target(m.speed, target_speed)
        return (off, m.falls, 0 if m.misses is None else m.misses, -m.reward, k)

    return min(range(len(members)), key=key)


def select_robust(optimizer: Optimizer, executor: Executor, judge: Judge | None = None) -> Selection:
    """Score :func:`selection_pool` on ``optimizer.selection_trials`` common trials of the full task (and
    each member's :func:`member_push_trials`) and choose :func:`most_robust`; with ``selection_rank =
    "human_likeness"`` each member is also judged."""
    scenario = optimizer.scenario
    by_likeness = scenario.optimizer.selection_rank == "human_likeness"
    if by_likeness and judge is None:
        raise ConfigError(
            'optimizer.selection_rank = "human_likeness" needs a judge of walks '
            "(gaitsim.analysis.candidates.count_misses) passed to the optimization"
        )
    span = optimizer.space.init.upper - optimizer.space.init.lower
    trials = generation_trials(scenario, SELECTION_STREAM, span, count=scenario.optimizer.selection_trials)
    pool = selection_pool(optimizer)
    pushed = list(executor.map(member_push_trials, [(scenario, p, i) for _, p, i in pool]))
    candidates = [Candidate(scenario, p, i, trials + pt) for (_, p, i), pt in zip(pool, pushed, strict=True)]
    evals: list[Evaluation] = list(executor.map(evaluate, candidates))
    misses: list[int | None] = [None] * len(pool)
    if by_likeness and judge is not None:
        misses = list(executor.map(judge, [(scenario, p, i) for _, p, i in pool]))
    members = tuple(
        PoolMember(label, p, i, e.reward, e.falls, e.speed, m)
        for (label, p, i), e, m in zip(pool, evals, misses, strict=True)
    )
    target = None if is_free_speed(scenario.task.target_speed) else scenario.task.target_speed
    return Selection(len(candidates[0].trials), members, most_robust(members, target))
