"""Pushes at phases of a walk's own stride, defined once for ``gaitsim robustness``'s push test and for the
final selection's miniature of it (``optimizer.selection_push_phases``).

The stride is the undisturbed walk's: it starts at the first right foot strike after ``settle`` s and lasts
the median of the walk's right stride times. Phase ``k`` of ``n`` is pushed at
``start + period·(k + offset)/n``, forward and then backward. A walk's stride phases, not fixed times: the
same instant is mid-stance for one walk and toe-off for another (session 27, run W28c: fixed times spread
over 1.2 s chose a member surviving 36 of the test's 40 pushes).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitsim.contact import CONTACT_LOAD, contact_events
from gaitsim.scenario import Scenario
from gaitsim.simulation.perturbation import Push
from gaitsim.simulation.rollout import model_for, run_episode
from gaitsim.walking import stride_times

#: s of the undisturbed walk before the pushed stride starts: the start's transient is over by then
SETTLE_S = 5.0


class StrideNotFound(ValueError):
    """The undisturbed walk has no stride to push: it falls, or strikes too rarely after settling."""


@dataclass(frozen=True)
class Stride:
    """The stride a push test disturbs."""

    start: float  #: s, the first right foot strike after settling
    period: float  #: s, the median right stride time of the undisturbed walk


def walk_stride(
    scenario: Scenario,
    params: np.ndarray,
    init_state: np.ndarray,
    *,
    duration: float,
    settle: float = SETTLE_S,
) -> Stride:
    """The :class:`Stride` of the undisturbed ``duration``-second walk (:class:`StrideNotFound` without)."""
    nominal = run_episode(scenario, params, init_state, duration=duration, record=True)
    if nominal.fell:
        raise StrideNotFound(
            f"the undisturbed walk falls after {nominal.duration:.2f} s of {duration:g} s; "
            "robustness is measured on walks that survive undisturbed"
        )
    tr = nominal.trajectory
    strikes, _ = contact_events(tr.time, tr.grf[:, 0, 1], CONTACT_LOAD * model_for(scenario).body_weight)
    later = strikes[strikes >= settle]
    if len(later) < 2:
        raise StrideNotFound("the undisturbed walk has fewer than two right foot strikes after settling")
    return Stride(float(later[0]), float(np.median(stride_times(later))))


def phase_pushes(
    stride: Stride, phases: int, force: float, push_duration: float = Push.duration, *, offset: float = 0.0
) -> list[Push]:
    """``2·phases`` pushes of ``force`` N for ``push_duration`` s: each phase forward, then backward."""
    times = [stride.start + stride.period * (k + offset) / phases for k in range(phases)]
    return [Push(time=t, force=sign * force, duration=push_duration) for t in times for sign in (1.0, -1.0)]
