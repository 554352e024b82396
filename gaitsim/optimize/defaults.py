"""What ``gaitsim simulate`` runs when no scenario file is given, and what a condition is called.

* No target speed and no weakness: the walk search (``walk_search.toml``: free speed from the field's
  nominal start, measure-based objective, compliant tendons).
* A target speed or a weakness: a continuation (``walk_target.toml``: robust fitness, small step size)
  seeded from the shipped normal walk nearest the target speed (1.45 m/s when only a weakness is given) —
  the paper's experiments start from a walk, not from nothing — under that walk's own controller options
  (its parameters are that walk only with them: a ``ta_stance`` walk without the option has TA's full
  stance servo back), and with those of ``walk_target.toml``'s bounds that it meets (:func:`seed_bounds`:
  a walk of an older family is not clipped to a walk nobody found).

The paper's literal recipe (uniform random start, its reward, rigid tendons) is
``reference_data/scenarios/paper.toml``.
"""

from __future__ import annotations

import re
from pathlib import Path

from gaitsim.control.parameters import controller_params_of_size, controller_table
from gaitsim.errors import ConfigError
from gaitsim.model.weakness import weakness_label
from gaitsim.paths import reference_data_dir, reference_file
from gaitsim.results import read_results
from gaitsim.scenario import Scenario, is_free_speed, load_scenario
from gaitsim.simulation.initial_state import INIT_STATE_PARAMS

#: m/s: a weakness without a target speed is simulated at the paper's 1.45 m/s.
WEAKNESS_SPEED = 1.45
SEARCH_SCENARIO = ("scenarios", "walk_search.toml")
TARGET_SCENARIO = ("scenarios", "walk_target.toml")
#: A weakness run's overrides of ``walk_target.toml`` (run D06, docs/optimizer.md session 19): from the
#: 1.45 m/s walk, SOL 0.6 with walk_target.toml as it is ended robust but 0.062 m/s slow (run W13: 1.388);
#: with the speed term doubled, 6 walks per candidate, a smaller step and 16 selection trials, one stage
#: walked 1.432 m/s, 100/100/100 % robust — the recipe the weakness batch's second stages used (run W13b).
#: Since session 29 walk_target.toml's own speed term is 1000 (run SR14's recipe); the weakness recipe keeps
#: it stated, so that it stays what the weakness set ran whatever the target scenario's becomes.
WEAKNESS_RECIPE: dict[str, dict[str, float]] = {
    "objective": {"w_speed": 1000.0},
    "optimizer": {"evaluations": 6, "sigma0": 0.01, "selection_trials": 16},
}
#: normalized units: how far past a bound a value the search left on it may sit (float rounding only)
_ON_BOUND = 1e-9
_SHIPPED_SPEED = re.compile(r"^speed_(\d+(?:\.\d+)?)\.h5$")


def condition_name(s: Scenario) -> str:
    """A name that says the condition, e.g. ``speed_1.45_SOL0.6`` or ``free_speed``."""
    name = "free_speed" if is_free_speed(s.task.target_speed) else f"speed_{s.task.target_speed:.2f}"
    label = weakness_label(s.model.weakness)
    return f"{name}_{label}" if label else name


def shipped_speed_walks() -> dict[float, Path]:
    """Target speed (m/s) -> shipped normal walk ``solutions/speed_<v>.h5``."""
    found = {}
    for path in sorted(reference_file("solutions").glob("speed_*.h5")):
        m = _SHIPPED_SPEED.match(path.name)
        if m:
            found[float(m.group(1))] = path
    return found


def nearest_walk(speed: float) -> Path:
    """The shipped normal walk whose target speed is nearest ``speed``."""
    walks = shipped_speed_walks()
    if not walks:
        raise ConfigError("no shipped target-speed walk (reference_data/solutions/speed_*.h5) to start from")
    return walks[min(walks, key=lambda v: (abs(v - speed), v))]


def resolve_start(start: str) -> str:
    """``optimizer.start`` as a usable path: as given when it exists, else inside the shipped data
    (scenario files name shipped solutions as ``reference_data/solutions/...`` from the repository root)."""
    if start in ("random", "nominal") or Path(start).exists():
        return start
    rel = Path(start)
    if rel.parts and rel.parts[0] == "reference_data":
        rel = Path(*rel.parts[1:])
    shipped = reference_data_dir() / rel
    return str(shipped) if shipped.exists() else start


def default_scenario(
    *,
    target_speed: float | None = None,
    weakness: dict[str, float] | None = None,
    start: str | Path | None = None,
) -> Scenario:
    """The scenario of ``gaitsim simulate`` without a scenario file (see the module docstring); ``start``
    (``--init``) replaces the walk it would start from, and its controller options come with it."""
    weakness = dict(weakness or {})
    free = target_speed is not None and is_free_speed(target_speed)
    if (target_speed is None or free) and not weakness:
        s = load_scenario(reference_file(*SEARCH_SCENARIO))
        if start is None:
            return s
        return s.replace(controller=seed_controller(start), optimizer={"start": str(start)})
    if free:  # a weakness at free speed: from the shipped free walk
        speed, shipped = 0.0, "reference_data/solutions/free_speed.h5"
    else:
        speed = WEAKNESS_SPEED if target_speed is None else float(target_speed)
        shipped = f"reference_data/solutions/{nearest_walk(speed).name}"
    start = shipped if start is None else str(start)
    base = load_scenario(reference_file(*TARGET_SCENARIO))
    seed = resolve_start(start)
    lower, upper = seed_bounds(seed, base.optimizer.lower, base.optimizer.upper)
    if weakness:
        base = base.replace(**WEAKNESS_RECIPE)
    s = base.replace(
        task={"target_speed": speed},
        model={"weakness": weakness},
        controller=seed_controller(seed),
        optimizer={"start": start, "lower": lower, "upper": upper},
    )
    return s.replace(name=condition_name(s))


def seed_bounds(
    path: str | Path, lower: dict[str, float], upper: dict[str, float]
) -> tuple[dict[str, float], dict[str, float]]:
    """The target scenario's ``lower``/``upper`` bounds that the seed walk at ``path`` lies within. The
    bounds keep a family of walks (docs/optimizer.md, sessions 12 and 17); a walk of another family —
    without the bounded option's parameter (``TA_5_ST`` of ``ta_stance``), or outside a bound (a
    session-10 walk leaning past ``theta_tgt`` 1.2) — would be clipped on the first generation to a walk
    nobody found, so its run keeps only the bounds it already meets. A value the search left on a bound meets
    it: mapped back from the unit cube it can sit a rounding past it (``theta_tgt`` 1.2000000000000002 for
    1.2, the severe case's start in session 29)."""
    res = read_results(path)
    stored = res.scenario
    table = controller_table(stored.controller) if stored else controller_params_of_size(res.params.size)
    values = dict(zip(table.names, res.params, strict=True))
    values |= dict(zip(INIT_STATE_PARAMS.names, res.init_state, strict=True))
    kept_lower = {k: v for k, v in lower.items() if k in values and values[k] >= v - _ON_BOUND}
    kept_upper = {k: v for k, v in upper.items() if k in values and values[k] <= v + _ON_BOUND}
    return kept_lower, kept_upper


def seed_controller(path: str | Path) -> dict[str, bool]:
    """The controller options of the scenario stored with a solution (``{}`` when it stores none)."""
    stored = read_results(path).scenario
    return {} if stored is None else dict(vars(stored.controller))
