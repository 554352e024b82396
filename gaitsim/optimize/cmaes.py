"""CMA-ES over the walk: pycma's ask/tell with evaluations sent to any executor, checkpointed per generation.

The loop owns no evaluation and no global state: CMA-ES's Gaussian samples come from a
``numpy.random.Generator`` handed to pycma as its ``randn`` (pickled with the strategy), and the
random start from another seeded generator. A checkpoint holds the pickled strategy and the history,
so an interrupted run resumed from it continues exactly as if it had never stopped.
"""

from __future__ import annotations

import math
import pickle
import time
import warnings
from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import MISSING, dataclass, field, fields
from pathlib import Path

import cma
import numpy as np

from gaitsim.atomic import write_bytes_atomic
from gaitsim.errors import ConfigError, InputFileError
from gaitsim.optimize.evaluate import Candidate, Evaluation, evaluate, generation_trials
from gaitsim.optimize.space import SearchSpace
from gaitsim.scenario import Scenario, scenario_from_toml

CHECKPOINT_VERSION = 1


class GeneratorRandn:
    """pycma's ``randn(lam, N)`` drawn from an explicit Generator (never numpy's global state)."""

    def __init__(self, seed: int) -> None:
        self.rng = np.random.default_rng([seed, 1])

    def __call__(self, *shape: int) -> np.ndarray:
        return self.rng.standard_normal(shape)


@dataclass
class GenerationSummary:
    """What one generation achieved (for progress displays and the history)."""

    generation: int  #: 1-based
    best: float  #: best reward in this generation
    mean: float  #: mean reward of this generation
    best_ever: float
    best_speed: float  #: m/s of this generation's best
    best_duration: float  #: s survived by this generation's best
    sigma: float
    seconds: float  #: wall time of this generation
    horizon: float  #: s each candidate of this generation walked at most


@dataclass(frozen=True)
class GenerationBest:
    """One generation's best candidate (kept for the final robust selection)."""

    generation: int  #: 1-based
    reward: float
    params: np.ndarray  #: (37,)
    init: np.ndarray  #: (12,)


@dataclass
class OptimizationState:
    """Everything a checkpoint holds."""

    scenario_toml: str
    generation: int = 0
    es_pickle: bytes = b""
    history: dict[str, list[float]] = field(default_factory=dict)
    best_reward: float = -math.inf
    best_params: np.ndarray | None = None
    best_init: np.ndarray | None = None
    best_evaluation: Evaluation | None = None
    best_generation: int = 0
    wall_seconds: float = 0.0
    #: s, the evaluation horizon now (the horizon curriculum); 0 = the scenario's task.duration
    horizon: float = 0.0
    #: each generation's best, oldest first (checkpoints from before it lack them)
    generation_bests: list[GenerationBest] = field(default_factory=list)
    #: the final robust selection once made (:mod:`gaitsim.optimize.selection`), else None
    selection: object | None = None


_HISTORY_KEYS = ("best", "mean", "best_ever", "best_speed", "best_duration", "sigma", "seconds", "horizon")


def _scenario_key(toml_text: str) -> dict:
    """A scenario without its generation budget: what must match for a resume to be the same run."""
    data = scenario_from_toml(toml_text).to_dict()
    data["optimizer"].pop("generations")
    return data


class Optimizer:
    """pycma's CMA-ES on :class:`SearchSpace` unit coordinates, maximizing the paper's reward."""

    def __init__(
        self,
        scenario: Scenario,
        *,
        start: tuple[np.ndarray, np.ndarray] | None = None,
        space: SearchSpace | None = None,
        state: OptimizationState | None = None,
    ) -> None:
        self.scenario = scenario
        self.space = space or SearchSpace.for_scenario(scenario)
        if state is not None:
            self.state = state
            self.es = pickle.loads(state.es_pickle)
            return
        o = scenario.optimizer
        if start is None:
            x0 = self.space.random_start(np.random.default_rng([o.seed, 0]), o.start_spread)
        else:
            x0 = self.space.to_unit(self.space.fit(start[0]), start[1])
            if np.any(x0 < 0) or np.any(x0 > 1):
                warnings.warn("start solution lies outside the bounds; clipped into them", stacklevel=2)
            x0 = np.clip(x0, 0.0, 1.0)
        opts = {
            "popsize": o.popsize,
            "bounds": [0.0, 1.0],
            "seed": np.nan,  # no global seeding; samples come from `randn` below
            "randn": GeneratorRandn(o.seed),
            "verbose": -9,
            "verb_disp": 0,
            "verb_log": 0,
            "maxiter": 10**9,  # the generation budget is ours
            "tolfun": 0,
            "tolfunhist": 0,
            "tolflatfitness": 10**9,
            "tolstagnation": 10**9,
            "tolx": 0,
        }
        self.es = cma.CMAEvolutionStrategy(x0, o.sigma0, opts)
        self.state = OptimizationState(
            scenario_toml=scenario.to_toml(), history={k: [] for k in _HISTORY_KEYS}
        )
        if o.start_horizon > 0:
            self.state.horizon = min(o.start_horizon, scenario.task.duration)

    # -- horizon curriculum -----------------------------------------------------------------------
    @property
    def horizon(self) -> float:
        """s each candidate walks at most in the next generation."""
        full = self.scenario.task.duration
        h = self.state.horizon
        return full if h <= 0 or h >= full else h

    def _evaluated_scenario(self) -> Scenario:
        h = self.horizon
        if h == self.scenario.task.duration:
            return self.scenario
        return self.scenario.replace(task={"duration": h})

    # -- ask / tell -------------------------------------------------------------------------------
    def ask(self) -> tuple[list[np.ndarray], list[Candidate]]:
        """Sample one generation; returns the unit points and the candidates to evaluate."""
        zs = self.es.ask()
        span = self.space.init.upper - self.space.init.lower
        scenario = self._evaluated_scenario()
        trials = generation_trials(scenario, self.state.generation + 1, span)
        cands = []
        for z in zs:
            params, init = self.space.from_unit(z)
            cands.append(Candidate(scenario, params, init, trials))
        return zs, cands

    def tell(
        self, zs: list[np.ndarray], cands: list[Candidate], evals: list[Evaluation], seconds: float
    ) -> GenerationSummary:
        """Update the strategy with the rewards (CMA-ES minimizes their negatives)."""
        rewards = np.array([e.reward for e in evals])
        self.es.tell(zs, list(-rewards))
        st = self.state
        st.generation += 1
        st.wall_seconds += seconds
        i = int(np.argmax(rewards))
        best = cands[i]
        st.generation_bests.append(
            GenerationBest(st.generation, float(rewards[i]), best.params.copy(), best.init_state.copy())
        )
        if rewards[i] > st.best_reward:
            st.best_reward = float(rewards[i])
            st.best_params = cands[i].params.copy()
            st.best_init = cands[i].init_state.copy()
            st.best_evaluation = evals[i]
            st.best_generation = st.generation
        summary = GenerationSummary(
            generation=st.generation,
            best=float(rewards[i]),
            mean=float(rewards.mean()),
            best_ever=st.best_reward,
            best_speed=evals[i].speed,
            best_duration=evals[i].duration,
            sigma=float(self.es.sigma),
            seconds=seconds,
            horizon=self.horizon,
        )
        for k in _HISTORY_KEYS:
            st.history.setdefault(k, []).append(getattr(summary, k))
        self._advance_horizon(evals[i])
        st.es_pickle = self.es.pickle_dumps()
        return summary

    def _advance_horizon(self, best: Evaluation) -> None:
        """Double the horizon once a generation's best walked all of it without a fall (multi-fidelity:
        short, cheap walks rank the population until it can walk; the best so far is then re-earned at
        the longer horizon, so the best reward is reset)."""
        h, full = self.horizon, self.scenario.task.duration
        if h < full and best.falls == 0 and best.duration >= h - 1e-9:
            st = self.state
            st.horizon = min(2.0 * h, full)
            st.best_reward = -math.inf
            st.best_generation = st.generation  # patience counts from the switch

    @property
    def done(self) -> bool:
        """Budget spent, or no new best for ``optimizer.patience`` generations."""
        o, st = self.scenario.optimizer, self.state
        if st.generation >= o.generations:
            return True
        return o.patience > 0 and st.generation - st.best_generation >= o.patience

    # -- checkpoints ------------------------------------------------------------------------------
    def save(self, path: str | Path) -> None:
        """Write the checkpoint atomically (after every generation)."""
        if not self.state.es_pickle:
            self.state.es_pickle = self.es.pickle_dumps()
        blob = pickle.dumps({"version": CHECKPOINT_VERSION, "state": self.state})
        write_bytes_atomic(path, blob)

    @classmethod
    def resume(cls, path: str | Path, scenario: Scenario) -> Optimizer:
        """Continue the run saved at ``path``; ``scenario`` must be the same run (budget may grow)."""
        state = read_checkpoint(path)
        if _scenario_key(state.scenario_toml) != _scenario_key(scenario.to_toml()):
            raise ConfigError(
                "checkpoint belongs to a different scenario (only optimizer.generations may change "
                "on --resume)",
                path,
            )
        state.scenario_toml = scenario.to_toml()
        return cls(scenario, state=state)


def read_checkpoint(path: str | Path) -> OptimizationState:
    """The optimization state saved at ``path`` (fields added since it was written at their defaults)."""
    path = Path(path)
    try:
        payload = pickle.loads(path.read_bytes())
        state: OptimizationState = payload["state"]
        version = payload["version"]
    except FileNotFoundError:
        raise InputFileError("no checkpoint found", path) from None
    except Exception as exc:  # pickle raises many types on a damaged file
        raise InputFileError(f"damaged checkpoint ({type(exc).__name__})", path) from None
    if version != CHECKPOINT_VERSION:
        raise InputFileError(f"checkpoint version {version} is not {CHECKPOINT_VERSION}", path)
    _fill_missing_fields(state)
    return state


def _fill_missing_fields(state: OptimizationState) -> None:
    """Give a checkpoint pickled before a field existed that field's default (one place for all of them)."""
    for f in fields(OptimizationState):
        if f.name not in vars(state):
            default = f.default_factory() if f.default_factory is not MISSING else f.default
            setattr(state, f.name, default)


def optimize(
    optimizer: Optimizer,
    executor: Executor,
    *,
    checkpoint: str | Path | None = None,
    on_generation: Callable[[GenerationSummary], None] | None = None,
) -> OptimizationState:
    """Run generations until the budget is spent, checkpointing after each one."""
    while not optimizer.done:
        t0 = time.perf_counter()
        zs, cands = optimizer.ask()
        evals = list(executor.map(evaluate, cands))
        summary = optimizer.tell(zs, cands, evals, time.perf_counter() - t0)
        if checkpoint is not None:
            optimizer.save(checkpoint)
        if on_generation is not None:
            on_generation(summary)
    return optimizer.state
