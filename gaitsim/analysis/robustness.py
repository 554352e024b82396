"""Robustness of a walk as a measured property: how often it survives being disturbed.

Three tests, each a set of replays of one solution (``gaitsim robustness``):

* ``initial_state``: ``trials`` replays from initial states scaled by ``1 + noise·N(0, 1)`` per value;
* ``push``: a pelvis push of ±``push`` N for ``push_duration`` s at ``push_phases`` phases spread evenly over
  one stride (right foot strike to right foot strike, the first one after ``settle`` s of the nominal
  replay; :mod:`gaitsim.simulation.stride_pushes`), each phase in both directions;
* ``excitation_noise``: ``trials`` replays with multiplicative excitation noise of relative SD
  ``excitation_noise``, a different noise seed each.

A replay survives when it walks the whole ``duration`` without falling. Everything is seeded from ``seed``,
so the same call gives the same numbers; trials run on any ``concurrent.futures`` executor.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import asdict, dataclass, field

import numpy as np

from gaitsim.errors import ConfigError
from gaitsim.scenario import Scenario
from gaitsim.simulation.perturbation import Perturbation
from gaitsim.simulation.rollout import run_episode
from gaitsim.simulation.stride_pushes import SETTLE_S, StrideNotFound, phase_pushes, walk_stride


@dataclass(frozen=True)
class RobustnessSettings:
    trials: int = 50  #: replays per noise test
    noise: float = 1e-3  #: relative SD of the initial-state noise
    push: float = 100.0  #: N, pelvis push magnitude
    push_duration: float = 0.1  #: s
    push_phases: int = 20  #: phases of a stride pushed at (each in both directions)
    excitation_noise: float = 0.05  #: relative SD of multiplicative excitation noise
    duration: float = 20.0  #: s each replay must walk
    settle: float = SETTLE_S  #: s of the nominal walk before the pushed stride starts
    seed: int = 0

    def validate(self) -> None:
        checks = [
            (self.trials >= 1, "--trials must be >= 1"),
            (self.noise >= 0, "--noise must be >= 0"),
            (self.push >= 0, "--push must be >= 0 N"),
            (self.push_duration > 0, "--push-duration must be > 0 s"),
            (self.push_phases >= 1, "--push-phases must be >= 1"),
            (self.excitation_noise >= 0, "--excitation-noise must be >= 0"),
            (self.duration > self.settle + 1.0, "--duration must exceed the 5 s settling time by 1 s"),
        ]
        for ok, message in checks:
            if not ok:
                raise ConfigError(message)


@dataclass(frozen=True)
class TrialSpec:
    """One disturbed replay (picklable, for executors)."""

    test: str
    scenario: Scenario
    params: np.ndarray
    init_state: np.ndarray
    duration: float
    perturbation: Perturbation | None = None


@dataclass(frozen=True)
class TrialOutcome:
    test: str
    survived: bool
    duration: float  #: s walked
    speed: float  #: m/s, mean forward pelvis speed over the replay


@dataclass
class TestSummary:
    """Survival of one test."""

    test: str
    trials: int
    survived: int
    fall_times: list[float] = field(default_factory=list)  #: s, of the replays that fell
    speed_mean: float = float("nan")  #: m/s over the survivors
    speed_sd: float = float("nan")

    @property
    def fraction(self) -> float:
        return self.survived / self.trials if self.trials else 0.0

    def as_dict(self) -> dict:
        d = asdict(self)
        d["fraction"] = self.fraction
        return d


def run_trial(spec: TrialSpec) -> TrialOutcome:
    out = run_episode(
        spec.scenario, spec.params, spec.init_state, duration=spec.duration, perturbation=spec.perturbation
    )
    return TrialOutcome(spec.test, not out.fell, out.duration, out.speed)


def plan_trials(
    scenario: Scenario, params: np.ndarray, init_state: np.ndarray, settings: RobustnessSettings
) -> list[TrialSpec]:
    """All disturbed replays of the three tests (a test with zero magnitude is left out)."""
    settings.validate()
    rng = np.random.default_rng([settings.seed, 31337])
    specs: list[TrialSpec] = []
    d = settings.duration
    if settings.noise > 0:
        for _ in range(settings.trials):
            init = init_state * (1.0 + settings.noise * rng.standard_normal(init_state.shape))
            specs.append(TrialSpec("initial_state", scenario, params, init, d))
    if settings.push > 0:
        try:
            stride = walk_stride(scenario, params, init_state, duration=d, settle=settings.settle)
        except StrideNotFound as exc:
            raise ConfigError(str(exc)) from None
        for push in phase_pushes(stride, settings.push_phases, settings.push, settings.push_duration):
            specs.append(TrialSpec("push", scenario, params, init_state, d, Perturbation(pushes=(push,))))
    if settings.excitation_noise > 0:
        for _ in range(settings.trials):
            pert = Perturbation(excitation_noise=settings.excitation_noise, seed=int(rng.integers(2**31)))
            specs.append(TrialSpec("excitation_noise", scenario, params, init_state, d, pert))
    return specs


def summarize(outcomes: list[TrialOutcome]) -> list[TestSummary]:
    tests: dict[str, list[TrialOutcome]] = {}
    for o in outcomes:
        tests.setdefault(o.test, []).append(o)
    out = []
    for name, rows in tests.items():
        speeds = [o.speed for o in rows if o.survived]
        out.append(
            TestSummary(
                test=name,
                trials=len(rows),
                survived=len(speeds),
                fall_times=[round(o.duration, 2) for o in rows if not o.survived],
                speed_mean=float(np.mean(speeds)) if speeds else float("nan"),
                speed_sd=float(np.std(speeds)) if speeds else float("nan"),
            )
        )
    return out


def measure_robustness(
    scenario: Scenario,
    params: np.ndarray,
    init_state: np.ndarray,
    settings: RobustnessSettings,
    executor: Executor,
    *,
    on_trial: Callable[[TrialOutcome], None] | None = None,
    on_plan: Callable[[int], None] | None = None,
) -> list[TestSummary]:
    """Run the three tests on ``executor``; deterministic for given settings."""
    specs = plan_trials(scenario, params, init_state, settings)
    if on_plan is not None:
        on_plan(len(specs))
    outcomes = []
    for o in executor.map(run_trial, specs):
        outcomes.append(o)
        if on_trial is not None:
            on_trial(o)
    return summarize(outcomes)
