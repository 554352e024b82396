"""Cut a :class:`GaitTrial` into cycles: events, time normalization, GRF over stance, spatiotemporal."""

from __future__ import annotations

from gaitsim.analysis.cycles import GaitCycles
from gaitsim.gaitdata import GaitTrial


def gait_cycles(trial: GaitTrial, *, grf_threshold: float = 20.0) -> GaitCycles:
    """Cut a trial into cycles of each side (foot strike to next ipsilateral foot strike).

    Events come from the trial when it has them; else from the per-foot vertical GRF crossing
    ``grf_threshold`` (N); else from the kinematics (:mod:`gaitsim.analysis.events`).
    """
    raise NotImplementedError
