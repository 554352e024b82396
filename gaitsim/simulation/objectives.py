"""What scores a walk: the paper's reward or the gait measures, behind one small interface for the rollout.

Both accumulate one control step at a time and report unweighted terms (``raw``) and signed weighted terms
(``weighted``) that sum to the fitness (``total``, higher is better). The rollout never branches on the kind.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from gaitsim.control.observation import Observation
from gaitsim.model import GaitModel
from gaitsim.scenario import Scenario
from gaitsim.simulation.episode import Episode
from gaitsim.simulation.measures import GaitMeasures
from gaitsim.simulation.reward import PaperReward


class Objective(Protocol):
    step_times: list[float]

    def start(self, ep: Episode, obs: Observation) -> None: ...
    def update(self, ep: Episode, obs: Observation, excitation: np.ndarray) -> None: ...
    def finish(self, survived: float) -> None: ...
    @property
    def n_steps(self) -> int: ...
    def raw(self) -> dict[str, float]: ...
    def weighted(self) -> dict[str, float]: ...
    def total(self) -> float: ...


class PaperObjective:
    """Eq. (1) of the paper (:class:`PaperReward`) behind the :class:`Objective` interface."""

    def __init__(self, scenario: Scenario, *, dt: float) -> None:
        self.scenario = scenario
        self.reward = PaperReward(scenario.reward, target_speed=scenario.task.target_speed, dt=dt)
        self._free = scenario.task.free_speed

    @property
    def step_times(self) -> list[float]:
        return self.reward.step_times

    def start(self, ep: Episode, obs: Observation) -> None:
        self.reward.reset(np.asarray(obs.load))

    def update(self, ep: Episode, obs: Observation, excitation: np.ndarray) -> None:
        self.reward.update(
            time=ep.time,
            forward_velocity=obs.forward_velocity,
            pelvis_tilt=obs.theta,  # = -pelvis_tilt; only its square enters J_pel
            excitation=excitation,
            loads=obs.load,
            foot_x=ep.foot_x(),
        )

    def finish(self, survived: float) -> None:
        self.reward.finish()

    @property
    def n_steps(self) -> int:
        return self.reward.terms.n_steps

    def raw(self) -> dict[str, float]:
        return self.reward.terms.as_dict()

    def weighted(self) -> dict[str, float]:
        return self.reward.terms.weighted(self.scenario.reward, free_speed=self._free)

    def total(self) -> float:
        return self.reward.total(free_speed=self._free)


class MeasuresObjective:
    """:class:`GaitMeasures` behind the :class:`Objective` interface (fitness = -cost)."""

    def __init__(self, scenario: Scenario, *, dt: float, horizon: float, gait_model: GaitModel) -> None:
        self.measures = GaitMeasures(
            scenario.objective,
            target_speed=scenario.task.target_speed,
            dt=dt,
            horizon=horizon,
            gait_model=gait_model,
        )

    @property
    def step_times(self) -> list[float]:
        return self.measures.step_times

    def start(self, ep: Episode, obs: Observation) -> None:
        self.measures.reset(obs, forward_position=ep.forward_position)

    def update(self, ep: Episode, obs: Observation, excitation: np.ndarray) -> None:
        self.measures.update(obs, excitation, ep.activation, ep.forward_position)

    def finish(self, survived: float) -> None:
        self.measures.finish(survived)

    @property
    def n_steps(self) -> int:
        return self.measures.n_steps

    def raw(self) -> dict[str, float]:
        return self.measures.raw()

    def weighted(self) -> dict[str, float]:
        return self.measures.weighted()

    def total(self) -> float:
        return self.measures.total()


def make_objective(scenario: Scenario, *, dt: float, horizon: float, gait_model: GaitModel) -> Objective:
    """The objective ``scenario.objective.kind`` names."""
    if scenario.objective.kind == "measures":
        return MeasuresObjective(scenario, dt=dt, horizon=horizon, gait_model=gait_model)
    return PaperObjective(scenario, dt=dt)
