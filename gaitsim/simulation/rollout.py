"""Run one controlled walk: model + reflex controller + reward, optionally recording time series.

This is the objective CMA-ES calls (through an executor) and the engine of ``gaitsim replay``.
The loop is the project's hot path: per 0.01 s it reads sensors, runs the reflexes, accounts the
reward and hands excitations to MuJoCo; keep anything else out of it.
"""

from __future__ import annotations

import functools
import threading
from dataclasses import dataclass, field

import mujoco
import numpy as np

from gaitsim.control import ReflexController, SensorAdapter
from gaitsim.control.parameters import controller_options
from gaitsim.model import COORDINATES, GaitModel, build_model
from gaitsim.scenario import Scenario
from gaitsim.simulation.episode import Episode
from gaitsim.simulation.objectives import make_objective
from gaitsim.simulation.perturbation import Disturber, Perturbation
from gaitsim.simulation.trajectory import Trajectory
from gaitsim.walking import mean_speed


@functools.lru_cache(maxsize=8)
def _cached_model(weakness: tuple[tuple[str, float], ...], timestep: float, muscle: str) -> GaitModel:
    return build_model(dict(weakness) or None, timestep=timestep or None, muscle_model=muscle)


def _model_key(scenario: Scenario) -> tuple:
    m = scenario.model
    return tuple(sorted(m.weakness.items())), m.timestep, m.muscle


_build_lock = threading.Lock()  # threads asking for a new model at once get one model, not two


def model_for(scenario: Scenario) -> GaitModel:
    """The compiled model of a scenario, built once per process (compilation costs ~0.1 s)."""
    with _build_lock:
        return _cached_model(*_model_key(scenario))


_per_thread = threading.local()


def _thread_data(gm: GaitModel) -> mujoco.MjData:
    """This thread's reusable MjData for ``gm`` (allocating one costs ~1 ms): the model is shared
    read-only, a data buffer never is (two threads stepping one MjData corrupt each other's walks)."""
    buffers: dict[int, tuple[GaitModel, mujoco.MjData]] = _per_thread.__dict__.setdefault("data", {})
    held = buffers.get(id(gm))
    if held is None or held[0] is not gm:
        if len(buffers) >= 8:
            buffers.clear()
        held = buffers[id(gm)] = (gm, mujoco.MjData(gm.model))
    return held[1]


@dataclass
class EpisodeOutcome:
    """What one walk achieved."""

    reward: float  #: fitness (higher is better): the paper's reward, or minus the measures' cost
    terms: dict[str, float]  #: unweighted objective terms
    weighted: dict[str, float]  #: signed weighted terms; they sum to ``reward``
    n_steps: int  #: completed footsteps
    duration: float  #: s simulated before the end or the fall
    distance: float  #: m, forward displacement of the pelvis
    fell: bool
    fall_reason: str
    step_times: list[float] = field(default_factory=list)
    trajectory: Trajectory | None = None

    @property
    def speed(self) -> float:
        """Mean forward speed (m/s) over the episode."""
        return mean_speed(self.distance, self.duration)


class _Recorder:
    """Preallocated time-series buffers, filled once per control step."""

    def __init__(self, n: int, gm: GaitModel) -> None:
        nm = gm.model.nu
        self.time = np.zeros(n)
        self.qpos = np.zeros((n, 9))
        self.qvel = np.zeros((n, 9))
        self.grf = np.zeros((n, 2, 2))
        self.excitation = np.zeros((n, nm))
        self.activation = np.zeros((n, nm))
        self.force = np.zeros((n, nm))
        self.k = 0
        self._qa = np.array([gm.qpos_adr[c] for c in COORDINATES])
        self._va = np.array([gm.qvel_adr[c] for c in COORDINATES])

    def record(self, ep: Episode, excitation: np.ndarray) -> None:
        k, d = self.k, ep.data
        self.time[k] = ep.time
        self.qpos[k] = d.qpos[self._qa]
        self.qvel[k] = d.qvel[self._va]
        self.grf[k] = ep.gm.foot_grf(d)
        self.excitation[k] = excitation
        self.activation[k] = ep.activation
        self.force[k] = -d.actuator_force  # muscle force along the tendon (compliant: the tendon's)
        self.k += 1

    def trajectory(self) -> Trajectory:
        k = self.k
        return Trajectory(
            time=self.time[:k].copy(),
            qpos=self.qpos[:k].copy(),
            qvel=self.qvel[:k].copy(),
            grf=self.grf[:k].copy(),
            excitation=self.excitation[:k].copy(),
            activation=self.activation[:k].copy(),
            force=self.force[:k].copy(),
        )


def run_episode(
    scenario: Scenario,
    params: np.ndarray,
    init_state: np.ndarray,
    *,
    record: bool = False,
    duration: float | None = None,
    gm: GaitModel | None = None,
    perturbation: Perturbation | None = None,
) -> EpisodeOutcome:
    """Simulate one walk of ``scenario`` with controller ``params`` (37,) from ``init_state`` (12,).

    ``duration`` overrides the scenario's horizon (s); ``perturbation`` adds excitation noise and pelvis
    pushes. Deterministic: the same inputs give the same outcome bit for bit.
    """
    # The process-wide model comes with one reusable MjData per thread (Episode.reset clears it).
    data = None if gm is not None else _thread_data(gm := model_for(scenario))
    task = scenario.task
    horizon = task.duration if duration is None else float(duration)
    ep = Episode(gm, control_dt=task.control_dt, fall_height=task.fall_height, data=data)
    adapter = SensorAdapter(gm, ep.muscles)
    ctrl = ReflexController(
        np.asarray(params, dtype=float),
        delays=scenario.controller.delays,
        control_dt=ep.control_dt,
        **controller_options(scenario.controller),
    )
    objective = make_objective(scenario, dt=ep.control_dt, horizon=horizon, gait_model=gm)
    disturb = None
    if perturbation is not None and perturbation.active:
        disturb = Disturber(perturbation, model=gm.model, control_dt=ep.control_dt)
    n_steps = int(round(horizon / ep.control_dt))
    rec = _Recorder(n_steps + 1, gm) if record else None

    ep.reset(init_state)
    obs = adapter.read(ep.data)
    ctrl.reset(obs)
    u = ctrl.step(obs)
    ep.set_activation(u)
    objective.start(ep, obs)
    if rec is not None:
        rec.record(ep, u)
    x0 = ep.forward_position

    reason: str | None = None
    for k in range(n_steps):
        if disturb is not None:
            u = disturb.excitation(u)
            disturb.apply_forces(ep.data, k)
        reason = ep.step(u)
        if reason is not None:
            break
        obs = adapter.read(ep.data)
        objective.update(ep, obs, u)
        u = ctrl.step(obs)
        if rec is not None:
            rec.record(ep, u)

    survived = ep.time if reason is None else ep.time - ep.control_dt
    objective.finish(survived)
    distance = ep.forward_position - x0
    if not np.isfinite(distance):
        distance = 0.0
    return EpisodeOutcome(
        reward=objective.total(),
        terms=objective.raw(),
        weighted=objective.weighted(),
        n_steps=objective.n_steps,
        duration=survived,
        distance=float(distance),
        fell=reason is not None,
        fall_reason=reason or "",
        step_times=list(objective.step_times),
        trajectory=rec.trajectory() if rec is not None else None,
    )
