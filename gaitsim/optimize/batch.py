"""Batches of conditions (speeds x weakness x seeds) from one TOML file: the paper's experiments as one run.

A batch file names a base scenario and the conditions to optimize on it::

    name = "weakness_set"
    scenario = "reference_data/scenarios/walk_target.toml"  # the base scenario
    start = "reference_data/solutions/speed_1.45.h5"         # seed of every condition
    speeds = [1.45]                                          # m/s, 0 = free speed
    seeds = [1]
    weakness = [{SOL = 0.8}, {SOL = 0.6, GAS = 0.6}]         # muscle groups or names, as --weak

    [set]                                                    # scenario overrides, as --set
    optimizer = {generations = 20}

    [[condition]]                                            # more conditions
    weakness = {SOL = 0.3, GAS = 0.3}
    start = "@SOL0.6_GAS0.6"                                 # from the output of another condition
    set = {optimizer = {evaluations = 3}}                    # overrides for these conditions only

``start``, ``speeds``, ``seeds`` and ``weakness`` left out mean the base scenario's value.

The conditions are every speed x weakness x seed, then each ``[[condition]]``: a smaller grid in which each of
``weakness``, ``speed``, ``seed`` it gives replaces the batch's list by that one value. ``start = "@REF"``
seeds a condition from the output of another one, which then runs first: REF is that condition's name, or
its weakness (``SOL0.6_GAS0.6``, ``none``) at the same speed and seed. A condition's ``set`` applies on top
of the batch's ``[set]``, to that condition only, so one file records how each condition was run. Files are
found relative to the batch file, else to the current directory, else in the shipped data.

Each condition is named by :func:`gaitsim.optimize.defaults.condition_name` (``_s<seed>`` appended when the
batch has several seeds) and is an ordinary :func:`gaitsim.optimize.job.optimize_to_results` run writing
``<out_dir>/<name>.h5`` with its own checkpoint (:func:`gaitsim.optimize.job.run_or_reuse`), so an
interrupted batch resumes where it stopped and finished conditions are read, not run again.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gaitsim.errors import ConfigError, GaitsimError
from gaitsim.model import parse_weakness
from gaitsim.model.weakness import resolve_weakness
from gaitsim.optimize.defaults import condition_name, resolve_start
from gaitsim.optimize.job import is_finished, run_or_reuse
from gaitsim.results import Results
from gaitsim.scenario import Scenario, load_scenario, read_toml_file

#: starts that are not files (:func:`gaitsim.optimize.job.start_point`)
_START_WORDS = ("random", "nominal")
_TOP_KEYS: dict[str, type] = {
    "name": str,
    "scenario": str,
    "start": str,
    "speeds": list,
    "seeds": list,
    "weakness": list,
    "set": dict,
    "condition": list,
}
_CONDITION_KEYS: dict[str, type] = {"weakness": dict, "speed": float, "seed": int, "start": str, "set": dict}
_KIND = {str: "a string", list: "a list", dict: "a table", float: "a number", int: "an integer"}
#: a weakness written as in condition names: SOL0.6_GAS0.6, soleus_r0.6
_LABEL = re.compile(r"(?:_?[A-Za-z][A-Za-z_]*?\d+(?:\.\d+)?)+")
_LABEL_ITEM = re.compile(r"_?([A-Za-z][A-Za-z_]*?)(\d+(?:\.\d+)?)")


@dataclass(frozen=True)
class ConditionSpec:
    """One ``[[condition]]``: what it leaves out (None) takes every value the batch lists."""

    weakness: dict[str, float] | None = None  #: muscle group or name -> factor on Fmax
    speed: float | None = None  #: m/s; 0 = free speed
    seed: int | None = None
    start: str | None = None  #: a solution file, "random", "nominal" or "@REF" (another condition's output)
    #: scenario overrides of this condition (section -> values), on top of the batch's ``[set]``
    overrides: dict[str, dict[str, Any]] = field(default_factory=dict)


@dataclass(frozen=True)
class Batch:
    """A batch file as plain data; empty lists mean the base scenario's value."""

    scenario: Scenario  #: the base scenario, ``[set]`` applied
    name: str = "batch"
    start: str | None = None  #: seed solution of every condition; None = the scenario's ``optimizer.start``
    speeds: tuple[float, ...] = ()  #: m/s; 0 = free speed
    seeds: tuple[int, ...] = ()
    weakness: tuple[dict[str, float], ...] = ()
    conditions: tuple[ConditionSpec, ...] = ()
    source: Path | None = None  #: the batch file, named by every error about it


@dataclass(frozen=True)
class BatchCondition:
    """One planned condition: its full scenario, its output and the condition it starts from."""

    name: str
    scenario: Scenario
    output: Path
    after: str | None = None  #: name of the condition whose output seeds this one

    @property
    def finished(self) -> bool:
        """Whether its results are written and no checkpoint is left (it will be read, not run)."""
        return is_finished(self.output)


def find_file(text: str, base_dir: Path) -> str | None:
    """A path named in a batch file, as an absolute path (the same whatever the current directory, so a
    checkpointed condition resumes from anywhere): relative to ``base_dir`` (the batch file's folder), else
    to the current directory, else inside the shipped data; None when it is in none of them."""
    near = base_dir / text
    found = near if near.exists() else Path(resolve_start(text))
    return str(found.resolve()) if found.exists() else None


def load_batch(path: str | Path) -> Batch:
    """Read and check a batch file; any problem is a one-line :class:`ConfigError` naming the file."""
    path = Path(path)
    data = read_toml_file(path, "batch")
    try:
        return _batch_from_dict(data, path)
    except GaitsimError as exc:
        raise ConfigError(str(exc), path) from None


def _checked_table(data: dict[str, Any], keys: dict[str, type], where: str) -> None:
    unknown = sorted(set(data) - set(keys))
    if unknown:
        place = f" in {where}" if where else ""
        raise ConfigError(f"unknown key(s) {unknown}{place}; valid: {', '.join(keys)}")
    for key, value in data.items():
        _checked_value(value, keys[key], f"{where} {key}".strip())


def _checked_value(value: Any, kind: type, where: str) -> Any:
    if kind is float:
        ok = isinstance(value, int | float) and not isinstance(value, bool)
    elif kind is int:
        ok = isinstance(value, int) and not isinstance(value, bool)
    else:
        ok = isinstance(value, kind)
    if not ok:
        raise ConfigError(f"{where} must be {_KIND[kind]}, got {value!r}")
    return value


def _start(text: str | None, base_dir: Path, where: str = "") -> str | None:
    if text is None or text in _START_WORDS or text.startswith("@"):
        return text
    found = find_file(text, base_dir)
    if found is None:
        raise ConfigError(f"{where + ': ' if where else ''}start solution not found: {text}")
    return found


def _weakness(table: dict[str, Any], where: str) -> dict[str, float]:
    return {str(k): float(_checked_value(v, float, f"{where} {k}")) for k, v in table.items()}


def _batch_from_dict(data: dict[str, Any], path: Path) -> Batch:
    _checked_table(data, _TOP_KEYS, "")
    if "scenario" not in data:
        raise ConfigError('no base scenario: add scenario = "FILE.toml"')
    scenario_file = find_file(data["scenario"], path.parent)
    if scenario_file is None:
        raise ConfigError(f"scenario file not found: {data['scenario']}")
    base = load_scenario(scenario_file)
    if data.get("start", "").startswith("@"):
        raise ConfigError("start: '@NAME' (another condition's output) belongs in a [[condition]]")
    base = _overridden(base, data.get("set", {}), "[set]")
    conditions = []
    for i, entry in enumerate(data.get("condition", []), 1):
        where = f"[[condition]] {i}"
        _checked_value(entry, dict, where)
        _checked_table(entry, _CONDITION_KEYS, where)
        weak = entry.get("weakness")
        conditions.append(
            ConditionSpec(
                weakness=None if weak is None else _weakness(weak, f"{where} weakness"),
                speed=None if "speed" not in entry else float(entry["speed"]),
                seed=entry.get("seed"),
                start=_start(entry.get("start"), path.parent, where),
                overrides=entry.get("set", {}),
            )
        )
        _overridden(base, entry.get("set", {}), f"{where} set")  # a bad value is named here
    return Batch(
        scenario=base,
        name=data.get("name", path.stem),
        start=_start(data.get("start"), path.parent),
        speeds=tuple(float(_checked_value(v, float, "speeds item")) for v in data.get("speeds", [])),
        seeds=tuple(_checked_value(v, int, "seeds item") for v in data.get("seeds", [])),
        weakness=tuple(
            _weakness(_checked_value(w, dict, "weakness item"), "weakness") for w in data.get("weakness", [])
        ),
        conditions=tuple(conditions),
        source=path,
    )


def _overridden(scenario: Scenario, overrides: dict[str, Any], where: str) -> Scenario:
    """``scenario`` with a ``set`` table (section -> values) applied; problems name ``where``."""
    for section, values in overrides.items():
        _checked_value(values, dict, f"{where} {section}")
    try:
        return scenario.replace(**overrides)
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc.problem}") from None


def _specs(batch: Batch) -> list[ConditionSpec]:
    """Every condition of the batch, one value each, in file order."""
    base = batch.scenario
    speeds = batch.speeds or (base.task.target_speed,)
    seeds = batch.seeds or (base.optimizer.seed,)
    weakness = batch.weakness or (base.model.weakness,)
    start = batch.start or base.optimizer.start
    grid = [ConditionSpec(w, v, s, start) for v in speeds for w in weakness for s in seeds]
    for c in batch.conditions:
        grid += [
            ConditionSpec(w, v, s, c.start or start, c.overrides)
            for v in (speeds if c.speed is None else (c.speed,))
            for w in (weakness if c.weakness is None else (c.weakness,))
            for s in (seeds if c.seed is None else (c.seed,))
        ]
    return grid


def _check_spec(spec: ConditionSpec) -> None:
    if not 0.0 <= spec.speed < 5.0:
        raise ConfigError(f"speeds must be in [0, 5) m/s (0 = free speed), got {spec.speed:g}")
    if spec.seed < 0:
        raise ConfigError(f"seeds must be >= 0, got {spec.seed}")
    parse_weakness(f"{m}={f}" for m, f in spec.weakness.items())  # names and factors as --weak checks them
    start = spec.start
    if start not in _START_WORDS and not start.startswith("@") and not Path(resolve_start(start)).exists():
        raise ConfigError(f"start solution not found: {start}")


def _label_weakness(label: str) -> dict[str, float] | None:
    """``SOL0.6_GAS0.6`` -> ``{"SOL": 0.6, "GAS": 0.6}``; ``none`` -> ``{}``; None when not a weakness."""
    if label.lower() == "none":
        return {}
    if not _LABEL.fullmatch(label):
        return None
    return {m: float(f) for m, f in _LABEL_ITEM.findall(label)}


def _same_weakness(a: dict[str, float], b: dict[str, float]) -> bool:
    try:
        return resolve_weakness(a) == resolve_weakness(b)
    except ConfigError:  # not muscle names: no match
        return False


def _referenced(ref: str, c: BatchCondition, planned: Sequence[BatchCondition]) -> BatchCondition | None:
    """The condition ``@ref`` names for ``c``: by name, else by weakness at ``c``'s speed and seed."""
    for other in planned:
        if other.name == ref:
            return other
    weak = _label_weakness(ref)
    if weak is None:
        return None
    task, opt = c.scenario.task, c.scenario.optimizer
    for other in planned:
        s = other.scenario
        if (s.task.target_speed, s.optimizer.seed) == (task.target_speed, opt.seed) and _same_weakness(
            s.model.weakness, weak
        ):
            return other
    return None


def _dependencies_first(planned: Sequence[BatchCondition]) -> list[BatchCondition]:
    """File order, except that a condition comes after the one it starts from."""
    by_name = {c.name: c for c in planned}
    ordered: list[BatchCondition] = []
    placed: set[str] = set()

    def place(c: BatchCondition, chain: tuple[str, ...]) -> None:
        if c.name in placed:
            return
        if c.name in chain:
            raise ConfigError(f"conditions start from each other's output: {' -> '.join((*chain, c.name))}")
        if c.after is not None:
            place(by_name[c.after], (*chain, c.name))
        placed.add(c.name)
        ordered.append(c)

    for c in planned:
        place(c, ())
    return ordered


def plan_batch(batch: Batch, out_dir: str | Path) -> list[BatchCondition]:
    """The conditions of ``batch`` with their scenarios and outputs ``out_dir/<name>.h5``, each after the
    condition it starts from. Raises :class:`ConfigError` naming the batch file for a bad value, a
    condition listed twice or a start that names no condition."""
    try:
        return _plan(batch, Path(out_dir))
    except GaitsimError as exc:
        if batch.source is None:
            raise
        raise ConfigError(str(exc), batch.source) from None


def _plan(batch: Batch, out_dir: Path) -> list[BatchCondition]:
    specs = _specs(batch)
    if not specs:
        raise ConfigError("the batch lists no condition (an empty speeds, seeds or weakness list)")
    several_seeds = len({s.seed for s in specs}) > 1
    planned: list[BatchCondition] = []
    refs: dict[str, str] = {}
    for spec in specs:
        _check_spec(spec)
        file_start = spec.start if not spec.start.startswith("@") else batch.scenario.optimizer.start
        scenario = batch.scenario.replace(**spec.overrides).replace(
            task={"target_speed": spec.speed},
            model={"weakness": dict(spec.weakness)},
            optimizer={"seed": spec.seed, "start": file_start},
        )
        name = condition_name(scenario) + (f"_s{spec.seed}" if several_seeds else "")
        if any(c.name == name for c in planned):
            raise ConfigError(f"condition {name} is listed twice")
        planned.append(BatchCondition(name, scenario.replace(name=name), out_dir / f"{name}.h5"))
        if spec.start.startswith("@"):
            refs[name] = spec.start[1:]
    linked = []
    for c in planned:
        if c.name not in refs:
            linked.append(c)
            continue
        parent = _referenced(refs[c.name], c, planned)
        if parent is None:
            names = ", ".join(p.name for p in planned)
            raise ConfigError(f"start '@{refs[c.name]}' of {c.name} names none of the conditions ({names})")
        scenario = c.scenario.replace(optimizer={"start": str(parent.output.resolve())})
        linked.append(BatchCondition(c.name, scenario, c.output, after=parent.name))
    return _dependencies_first(linked)


def run_batch(
    conditions: Sequence[BatchCondition],
    *,
    executor: Executor,
    on_condition: Callable[[BatchCondition, Results], None] | None = None,
    **progress,
) -> list[Results]:
    """Optimize the conditions in order on ``executor`` (one for the whole batch); finished ones are read,
    checkpointed ones resume. ``progress``: ``on_start`` / ``on_generation`` of every optimization."""
    done: list[Results] = []
    for c in conditions:
        c.output.parent.mkdir(parents=True, exist_ok=True)
        res = run_or_reuse(c.scenario, c.output, executor=executor, **progress)
        done.append(res)
        if on_condition is not None:
            on_condition(c, res)
    return done
