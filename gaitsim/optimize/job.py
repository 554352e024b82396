"""Scenario -> optimized results file: the job behind ``gaitsim simulate``.

Runs (or resumes) CMA-ES with a checkpoint beside the output, then replays the best solution with
recording and writes one results file holding the walk and the optimization history.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from concurrent.futures import Executor
from pathlib import Path

import numpy as np

import gaitsim
from gaitsim.control.parameters import controller_table
from gaitsim.errors import ConfigError
from gaitsim.optimize.cmaes import GenerationSummary, OptimizationState, Optimizer, optimize
from gaitsim.optimize.defaults import resolve_start
from gaitsim.optimize.selection import Judge, Selection, select_robust
from gaitsim.optimize.space import SearchSpace, nominal_start
from gaitsim.results import Results, read_results, write_results
from gaitsim.scenario import Scenario, scenario_from_toml
from gaitsim.simulation.replay import outcome_to_results
from gaitsim.simulation.rollout import run_episode


def checkpoint_path(out: str | Path) -> Path:
    """Where the checkpoint of the run writing ``out`` lives."""
    out = Path(out)
    return out.with_name(out.name + ".ckpt")


def load_start(path: str | Path, space: SearchSpace | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(params, init_state) of a solution or results file, for ``--init``; with ``space``, the controller
    values mapped onto its table by name (the file's own scenario says which options they belong to)."""
    res = read_results(path)
    if space is None:
        return res.params, res.init_state
    names = controller_table(scenario_from_toml(res.scenario_toml, source=str(path)).controller).names
    return space.fit(res.params, names), res.init_state


def start_point(start: str, space: SearchSpace | None = None) -> tuple[np.ndarray, np.ndarray] | None:
    """``optimizer.start`` -> (params, init_state): None for "random", the field's start for "nominal"
    (:func:`gaitsim.optimize.space.nominal_start`), else a solution file's values."""
    if start == "random":
        return None
    if start == "nominal":
        return nominal_start(space)
    return load_start(resolve_start(start), space)


def optimize_to_results(
    scenario: Scenario,
    out: str | Path,
    *,
    executor: Executor,
    resume: bool = False,
    on_generation: Callable[[GenerationSummary], None] | None = None,
    on_start: Callable[[Optimizer], None] | None = None,
    judge: Judge | None = None,
) -> Results:
    """Optimize ``scenario`` (checkpoint ``out``.ckpt each generation) and write the best walk to ``out``.

    Evaluations go to ``executor``, which the caller opens and closes
    (:func:`gaitsim.optimize.executors.make_executor`), so one pool or Dask client serves many jobs.
    ``judge`` counts a walk's missed human-likeness rules for ``optimizer.selection_rank =
    "human_likeness"`` (:data:`gaitsim.optimize.selection.Judge`).
    """
    out = Path(out)
    ckpt = checkpoint_path(out)
    if resume:
        opt = Optimizer.resume(ckpt, scenario)
    else:
        if ckpt.exists():
            raise ConfigError(
                f"a checkpoint of an earlier run exists ({ckpt.name}); add --resume to continue it "
                "or delete it to start over",
                ckpt,
            )
        start = start_point(scenario.optimizer.start, SearchSpace.for_scenario(scenario))
        opt = Optimizer(scenario, start=start)
    if on_start is not None:
        on_start(opt)
    state = optimize(opt, executor, checkpoint=ckpt, on_generation=on_generation)
    if scenario.optimizer.selection_trials > 0 and state.selection is None:
        state.selection = select_robust(opt, executor, judge)
        opt.save(ckpt)
    res = best_to_results(scenario, state)
    write_results(out, res)
    return res


def is_finished(out: str | Path) -> bool:
    """Whether the run writing ``out`` has finished: its results file exists and no checkpoint is left."""
    return Path(out).exists() and not checkpoint_path(out).exists()


def run_or_reuse(scenario: Scenario, out: str | Path, *, executor: Executor, **progress) -> Results:
    """One condition of a sweep or batch: read ``out`` when finished (:func:`is_finished`), else optimize
    it (resuming its checkpoint when there is one) and drop the checkpoint once the results are written.

    ``progress`` are :func:`optimize_to_results`'s ``on_start`` / ``on_generation``.
    """
    if is_finished(out):
        return read_results(out)
    ckpt = checkpoint_path(out)
    res = optimize_to_results(scenario, out, executor=executor, resume=ckpt.exists(), **progress)
    ckpt.unlink(missing_ok=True)
    return res


def best_to_results(scenario: Scenario, state: OptimizationState) -> Results:
    """Replay the best solution of an optimization with recording, history attached."""
    if state.best_params is None or state.best_init is None:
        raise ConfigError("the optimization has not evaluated any generation yet")
    params, init = state.best_params, state.best_init
    selection: Selection | None = state.selection
    if selection is not None:
        params, init = selection.winner.params, selection.winner.init
    outcome = run_episode(scenario, params, init, record=True)
    history = {k: np.asarray(v, dtype=float) for k, v in state.history.items()}
    provenance = {
        "kind": "optimization",
        "generations": state.generation,
        "best_generation": state.best_generation,
        "best_reward_during_optimization": state.best_reward,
        "wall_seconds": round(state.wall_seconds, 3),
        "gaitsim_version": gaitsim.__version__,
        "start": scenario.optimizer.start,
    }
    if selection is not None:  # which candidate ships, and how the pool scored
        provenance["selected"] = selection.winner.label
        provenance["selection_trials"] = selection.trials
        provenance["selection"] = [
            {"label": m.label, "reward": round(m.reward, 3), "falls": m.falls, "speed": round(m.speed, 4)}
            | ({} if m.misses is None else {"misses": m.misses})
            for m in selection.pool
        ]
    seed_file = resolve_start(scenario.optimizer.start)
    if Path(seed_file).is_file():  # the walk it was seeded from, named and fingerprinted
        provenance["seeded_from"] = scenario.optimizer.start
        provenance["seeded_from_sha256"] = hashlib.sha256(Path(seed_file).read_bytes()).hexdigest()
    return outcome_to_results(scenario, params, init, outcome, optimization=history, provenance=provenance)
