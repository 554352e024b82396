"""The search space: 37 controller parameters and 12 initial-state values, seen by CMA-ES as a unit cube.

Each parameter's bound range maps onto [0, 1], so one step size means the same fraction of every
range. Only the optimizer sees these unit coordinates; everything stored or evaluated is the
parameter vector itself (float64), so a replay uses exactly what was evaluated.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from gaitsim.control import CONTROL_PARAMS
from gaitsim.control.parameters import controller_params_of_size, controller_table
from gaitsim.errors import ConfigError
from gaitsim.params import ParamTable
from gaitsim.paths import reference_file
from gaitsim.simulation.initial_state import INIT_STATE_PARAMS

if TYPE_CHECKING:
    from gaitsim.scenario import OptimizerConfig

N_CONTROL = len(CONTROL_PARAMS)
N_INIT = len(INIT_STATE_PARAMS)


@dataclass(frozen=True)
class SearchSpace:
    """Concatenated controller + initial-state tables with unit-cube transforms."""

    control: ParamTable = CONTROL_PARAMS
    init: ParamTable = INIT_STATE_PARAMS

    @property
    def lower(self) -> np.ndarray:
        return np.concatenate([self.control.lower, self.init.lower])

    @property
    def upper(self) -> np.ndarray:
        return np.concatenate([self.control.upper, self.init.upper])

    @property
    def dim(self) -> int:
        return len(self.control) + len(self.init)

    @classmethod
    def for_scenario(cls, scenario) -> SearchSpace:
        """The space a scenario searches: its controller options decide the controller table,
        ``optimizer.wider_upper`` raises named upper bounds above the table's, and ``optimizer.lower``/
        ``upper`` narrow named bounds (e.g. to keep a reflex loop gain below 1) inside what that leaves."""
        o = scenario.optimizer
        control = controller_table(scenario.controller)
        if not o.custom_bounds:
            return cls(control=control)
        known = set(control.names) | set(INIT_STATE_PARAMS.names)
        unknown = sorted((set(o.lower) | set(o.upper) | set(o.wider_upper)) - known)
        if unknown:
            raise ConfigError(f"optimizer.lower/upper/wider_upper: unknown parameter(s) {unknown}")
        return cls(control=_bounded(control, o), init=_bounded(INIT_STATE_PARAMS, o))

    def fit(self, params: np.ndarray, names: tuple[str, ...] | None = None) -> np.ndarray:
        """Controller ``params`` of another configuration made to fit this one: extra options' parameters
        take their nominal values (a 37-value solution seeds a run with ``stance_bias``), or are dropped;
        shared names keep their values whichever options either side has. ``names`` are the values'
        parameter names (from the scenario that found them); without them a vector of this table's length
        is taken to be in its layout, and another length must identify one configuration."""
        p = np.asarray(params, dtype=float)
        if names is None:
            if p.size == len(self.control):
                return p.copy()
            names = controller_params_of_size(p.size).names
        given = dict(zip(names, p, strict=True))
        names, nominal = self.control.names, self.control.nominal
        return np.array([given.get(name, nom) for name, nom in zip(names, nominal, strict=True)])

    def to_unit(self, params: np.ndarray, init_state: np.ndarray) -> np.ndarray:
        x = np.concatenate([np.asarray(params, float), np.asarray(init_state, float)])
        return (x - self.lower) / (self.upper - self.lower)

    def from_unit(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Unit-cube point (49,) -> (controller params (37,), initial state (12,)), clipped to the cube. A
        point on an upper face can map a rounding past the bound (``theta_tgt`` 1.2000000000000002 for 1.2):
        left so, since every optimization so far ran this map, and ``seed_bounds`` reads such a value as on
        the bound."""
        z = np.clip(np.asarray(z, dtype=float), 0.0, 1.0)
        x = self.lower + z * (self.upper - self.lower)
        return x[: len(self.control)].copy(), x[len(self.control) :].copy()

    def random_start(self, rng: np.random.Generator, spread: float = 1.0) -> np.ndarray:
        """A uniform random unit-cube point from the central ``spread`` fraction of each range."""
        return 0.5 + spread * (rng.random(self.dim) - 0.5)

    def contains(self, params: np.ndarray, init_state: np.ndarray) -> bool:
        z = self.to_unit(params, init_state)
        return bool(np.all(z >= 0.0) and np.all(z <= 1.0))


def _bounded(table: ParamTable, o: OptimizerConfig) -> ParamTable:
    """``table`` with a scenario's bounds: each named ``wider_upper`` raises the table's upper bound (never
    lowers it), then ``lower``/``upper`` replace a bound with one inside that range, lower < upper."""
    specs = []
    for spec in table.specs:
        top = o.wider_upper.get(spec.name, spec.upper)
        if top < spec.upper:
            raise ConfigError(
                f"optimizer.wider_upper of {spec.name}: {top:g} must be above the table's {spec.upper:g} "
                "(optimizer.upper narrows)"
            )
        lo, hi = o.lower.get(spec.name, spec.lower), o.upper.get(spec.name, top)
        if not spec.lower <= lo < hi <= top:
            raise ConfigError(
                f"optimizer.lower/upper of {spec.name}: [{lo:g}, {hi:g}] must be an interval inside "
                f"[{spec.lower:g}, {top:g}]"
            )
        specs.append(dataclasses.replace(spec, lower=lo, upper=hi))
    return ParamTable(specs)


def nominal_start(space: SearchSpace | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The field's start: nominal reflex gains (all ones, osim-rl's hand-tuned point) and osim-rl's 2D
    walking initial state (1.7 m/s, mid-stride; reference_data/controller/osim-rl_init_pose_2D.txt)."""
    path = reference_file("controller", "osim-rl_init_pose_2D.txt")
    init = np.loadtxt(path, usecols=1)
    if init.shape != (N_INIT,):
        raise ValueError(f"{path}: expected {N_INIT} initial-state values, got {init.shape}")
    return (space or SearchSpace()).control.nominal.copy(), init
