"""The measure-based objective: a walk's cost as named gait measures, each logged (SCONE's composite measure).

    cost = w_fall·fall + w_speed·speed + w_effort·effort + w_knee·knee + w_grf·grf + w_heel·heel
           + w_pelvis·pelvis + w_cadence·cadence + w_hip·hip + w_knee_flexion·knee_flexion + w_ankle·ankle
           + w_toeoff·toeoff + w_pushoff·pushoff + w_crouch·crouch + w_landing·landing + w_scuff·scuff

* ``fall``: fraction of the horizon lost to a fall (0 for a full walk);
* ``speed``: time-weighted mean over completed footsteps of ``min(1, (e / speed_scale)²)``, ``e`` the
  footstep's speed outside the window (m/s); the window is ``target ± speed_tolerance``, or
  ``[min_speed, ∞)`` at free speed; a footstep's speed is the pelvis displacement between two foot strikes
  over their interval, and the start and the end of the walk close the first and the last footstep (so a
  model that stands still pays for its whole stand). Bounded at 1 per second so that stumbling on is never
  charged more than falling (with ``w_speed <= w_fall``);
* ``effort``: muscle metabolic energy per kg body mass per metre walked, J/(kg·m) (:mod:`energetics`); the
  distance is floored at 1 m so a fall on the spot does not look cheap per metre;
* ``knee``: time mean over both knees of the squared hyperextension beyond ``knee_limit`` (deg²);
* ``grf``: time mean over both feet of the squared vertical GRF above ``grf_limit`` (BW²);
* ``heel``: mean over foot strikes of the squared ankle plantarflexion beyond ``heel_limit`` (deg²): a
  toe-first landing is charged;
* ``pelvis``: time mean of the squared pelvis tilt away from ``pelvis_target`` (rad²; the trunk's forward
  pitch, = −OpenSim ``pelvis_tilt``: the model's pelvis and trunk are one body, so its hip angles read as
  adults' only with the pelvis tilted as theirs);
* ``cadence``: time-weighted mean over footsteps between two foot strikes (either foot) of
  ``min(1, (e / CADENCE_SCALE)²)``, ``e`` the footstep's cadence (60 / its duration, steps/min) outside
  ``[cadence_min, cadence_max]``: the human-like-walk issue's 100–125 steps/min, which the effort measure
  alone does not give (it chose 92 steps/min and 1.9 m strides at 1.45 m/s);
* ``hip``: time mean over both hips of the squared hip flexion (deg, relative to the pelvis) outside
  ``[hip_min, hip_max]`` (deg²): SCONE's DofLimit on the hip, against over-long strides;
* ``knee_flexion``: time mean over both knees of the squared knee flexion beyond ``knee_max`` (deg²):
  against a swing knee folded far past the ~60–65° of adults;
* ``ankle``: time mean over both ankles of the squared dorsiflexion beyond ``ankle_max`` (deg²): against a
  foot held dorsiflexed by tibialis anterior through stance;
* ``toeoff``: mean over toe-offs of the squared ankle dorsiflexion beyond ``toeoff_limit`` (deg²) when the
  foot unloads (its first unloading after a strike): a foot that leaves the ground without plantarflexing
  has not pushed off.
* ``pushoff``: mean over stances (foot strike to toe-off) of the squared shortfall of the late-stance vertical
  GRF peak (the foot's highest load in the second half of its stance) below ``pushoff_grf`` (BW²): the
  second hump of adults' vGRF (1.1–1.2 BW) is the calf's push-off, which the ankle terms above do not ask for;
* ``crouch``: mean over stances of the squared excess of the stance's least knee flexion over
  ``crouch_limit`` (deg²): a stance knee that never straightens (run H1: +25°) is a crouch.
* ``landing``: mean over foot strikes of the squared knee flexion beyond ``landing_knee_max`` plus the
  squared ankle dorsiflexion beyond ``landing_ankle_max`` (deg²): adults land on a nearly straight knee
  (~5°) and a neutral ankle; the push-off walks land at 22° and 11° and stay flexed through loading
  response (most of their joint-angle RMSE is that offset).
* ``scuff``: the swing feet's taps (contacts shorter than ``MIN_STANCE_S``: a toe catching the ground)
  per second of the horizon (1/s): a foot that does not clear the ground trips the walk as soon as the
  swing ankle is held nearer neutral (session 15: the `ankle_tgt` 1.0 edit of the 1.45 m/s walk).

Time means are taken over the whole horizon, so time not walked (after a fall) counts as zero in them and is
charged by ``fall`` instead. Foot strikes and foot offs are :mod:`gaitsim.contact`'s, debounced as a
replay's events are: the foot's load above the controller's contact threshold, unloaded gaps shorter than
``MIN_SWING_S`` bounces within one contact, contacts shorter than ``MIN_STANCE_S`` taps (a swing foot's
scuff is not a stance, a footstep or a toe-off).
"""

from __future__ import annotations

import math

import numpy as np

from gaitsim.contact import CONTACT_LOAD, ContactDebouncer
from gaitsim.control.observation import Observation
from gaitsim.model import GaitModel
from gaitsim.scenario import ObjectiveConfig
from gaitsim.simulation.energetics import MuscleEnergetics

_RAD2DEG = 180.0 / math.pi
CADENCE_SCALE = 20.0  #: steps/min of footstep cadence error at which the cadence measure saturates
TERMS = (
    "fall",
    "speed",
    "effort",
    "knee",
    "grf",
    "heel",
    "pelvis",
    "cadence",
    "hip",
    "knee_flexion",
    "ankle",
    "toeoff",
    "pushoff",
    "crouch",
    "landing",
    "scuff",
)


def _excess_sq(excess: float) -> float:
    """The square of an excess beyond a limit; 0 where the limit is kept (``excess <= 0``)."""
    return excess * excess if excess > 0.0 else 0.0


def _dorsiflexion(obs: Observation, leg: int) -> float:
    """Ankle dorsiflexion (deg, + dorsiflexion) = pi/2 - phi_ankle."""
    return (0.5 * math.pi - obs.phi_ankle[leg]) * _RAD2DEG


class GaitMeasures:
    """Accumulates the measures one control step at a time; :meth:`weighted` sums to :meth:`total`."""

    def __init__(
        self, cfg: ObjectiveConfig, *, target_speed: float, dt: float, horizon: float, gait_model: GaitModel
    ) -> None:
        self.cfg = cfg
        self.target_speed = float(target_speed)
        self.dt = float(dt)
        self.horizon = float(horizon)
        self.body_mass = float(gait_model.body_mass)
        self._pelvis_target = math.radians(cfg.pelvis_target)  # rad, forward pitch (obs.theta's frame)
        self.energetics = MuscleEnergetics(gait_model.muscles)
        self.step_times: list[float] = []

    def reset(self, obs: Observation, *, forward_position: float) -> None:
        self._contacts = [ContactDebouncer(obs.load[leg] > CONTACT_LOAD) for leg in (0, 1)]
        #: each foot's samples (time, pelvis x, load BW, knee flexion deg, dorsiflexion deg) since its
        #: contact began, kept while it may be (or is) a stance: events are settled late (ContactDebouncer)
        self._samples: list[list[tuple[float, float, float, float, float]]] = [[], []]
        self._struck = [False, False]  # the open stance began with a counted strike (not at the start)
        self._last_strike = (0.0, forward_position)  # (time, pelvis x); the start opens the first footstep
        self._x0 = forward_position
        self._x = forward_position
        self._time = 0.0
        self.step_times = []
        self._speed_sum = 0.0  # sum over footsteps of squared excess * footstep time
        self._energy = 0.0  # J
        self._knee = self._grf = self._pelvis = 0.0  # integrals (unit^2 * s)
        self._heel_sum = 0.0
        self._strikes = 0
        self._cadence_sum = 0.0  # sum over footsteps of the bounded squared cadence error * footstep time
        self._hip = self._knee_flexion = self._ankle = 0.0  # integrals (deg^2 * s)
        self._toeoff_sum = 0.0
        self._toeoffs = 0
        self._pushoff_sum = self._crouch_sum = self._landing_sum = 0.0
        self._taps = 0
        self._survived = 0.0

    def update(self, obs: Observation, excitation: np.ndarray, activation: np.ndarray, x: float) -> None:
        """Account one survived control step; ``x`` is the pelvis forward position (m)."""
        cfg, dt = self.cfg, self.dt
        self._time += dt
        t = self._time
        self._x = x
        self._energy += dt * self.energetics.power(
            excitation, activation, obs.muscle_length, obs.muscle_velocity, obs.muscle_force
        )
        for leg in (0, 1):
            knee = (math.pi - obs.phi_knee[leg]) * _RAD2DEG  # knee flexion (deg, + flexion)
            if knee < cfg.knee_limit:
                self._knee += (cfg.knee_limit - knee) ** 2 * dt
            elif knee > cfg.knee_max:
                self._knee_flexion += (knee - cfg.knee_max) ** 2 * dt
            hip = (math.pi - obs.phi_hip[leg]) * _RAD2DEG  # hip flexion (deg, + flexion)
            out = max(cfg.hip_min - hip, hip - cfg.hip_max, 0.0)
            self._hip += out * out * dt
            dorsi = _dorsiflexion(obs, leg)
            if dorsi > cfg.ankle_max:
                self._ankle += (dorsi - cfg.ankle_max) ** 2 * dt
            load = obs.load[leg]
            over = load - cfg.grf_limit
            if over > 0.0:
                self._grf += over * over * dt
            contact = self._contacts[leg]
            events = contact.update(t, load > CONTACT_LOAD)
            samples = self._samples[leg]
            samples.append((t, x, load, knee, dorsi))
            if events:
                self._settle(leg, events)
            if not contact.engaged:
                samples.clear()  # swing, or a tap just settled: nothing here can become a stance
        tilt = obs.theta - self._pelvis_target
        self._pelvis += tilt * tilt * dt

    def _settle(self, leg: int, events: list[tuple[str, float]]) -> None:
        """Account a foot's settled events with the samples at the times they happened."""
        samples = self._samples[leg]
        for kind, when in events:
            if kind == "tap":
                self._taps += 1
            elif kind == "strike":  # the samples begin where its contact began (kept from there)
                self._strike(leg, *samples[0])
            else:  # a foot off
                stance = [s for s in samples if s[0] < when]
                at_off = next(s for s in samples if s[0] == when)
                if self._struck[leg] and stance:
                    self._toeoff(stance, at_off[4])
                self._struck[leg] = False
        since = self._contacts[leg].candidate_since
        if since is not None:  # an off or a tap settled as a new contact began: keep only the new one
            samples[:] = [s for s in samples if s[0] >= since]

    def _strike(self, leg: int, t: float, x: float, load: float, knee: float, dorsi: float) -> None:
        cfg = self.cfg
        self._heel_sum += _excess_sq(cfg.heel_limit - dorsi)
        self._landing_sum += _excess_sq(knee - cfg.landing_knee_max) + _excess_sq(
            dorsi - cfg.landing_ankle_max
        )
        self._strikes += 1
        self._struck[leg] = True
        if self.step_times and t < self.step_times[-1]:
            return  # settled after a later strike of the other foot (a long bounce): no footstep of its own
        # a footstep for cadence runs from the previous strike (the start opens none); both feet in one
        # control step are one footstep
        if self.step_times and t > self.step_times[-1]:
            step_time = t - self.step_times[-1]
            cadence = 60.0 / step_time
            excess = max(self.cfg.cadence_min - cadence, cadence - self.cfg.cadence_max, 0.0)
            self._cadence_sum += min(1.0, (excess / CADENCE_SCALE) ** 2) * step_time
        self._charge_speed(t, x)
        self._last_strike = (t, x)
        self.step_times.append(t)

    def _toeoff(self, stance: list[tuple[float, float, float, float, float]], dorsi_at_off: float) -> None:
        """Account a stance (its samples, strike to the last loaded one) and the ankle as the foot unloads."""
        self._toeoff_sum += _excess_sq(dorsi_at_off - self.cfg.toeoff_limit)
        self._toeoffs += 1
        loads = [s[2] for s in stance]
        self._pushoff_sum += _excess_sq(self.cfg.pushoff_grf - max(loads[len(loads) // 2 :]))
        self._crouch_sum += _excess_sq(min(s[3] for s in stance) - self.cfg.crouch_limit)

    def _charge_speed(self, t: float, x: float) -> None:
        """Speed measure of the footstep from the last strike (or the start) to time ``t`` at ``x``."""
        t0, x0 = self._last_strike
        if t <= t0:  # both feet in one control step: one strike
            return
        step_time = t - t0
        v = (x - x0) / step_time
        if self.target_speed > 0.0:
            excess = max(abs(v - self.target_speed) - self.cfg.speed_tolerance, 0.0)
        else:
            excess = max(self.cfg.min_speed - v, 0.0)
        self._speed_sum += min(1.0, (excess / self.cfg.speed_scale) ** 2) * step_time

    def finish(self, survived: float) -> None:
        self._survived = float(survived)
        for leg in (0, 1):  # what the end of the walk settles (a contact still loaded is a strike)
            self._settle(leg, self._contacts[leg].flush())
        self._charge_speed(self._time, self._x)  # the open footstep: standing still is charged too

    # -- results ----------------------------------------------------------------------------------
    @property
    def n_steps(self) -> int:
        return max(self._strikes - 1, 0)

    def raw(self) -> dict[str, float]:
        """Unweighted measures (units in the module docstring)."""
        T = self.horizon
        distance = self._x - self._x0
        return {
            "fall": max(0.0, 1.0 - self._survived / T),
            "speed": self._speed_sum / T,
            "effort": self._energy / (self.body_mass * max(distance, 1.0)),
            "knee": self._knee / T,
            "grf": self._grf / T,
            "heel": self._heel_sum / self._strikes if self._strikes else 0.0,
            "pelvis": self._pelvis / T,
            "cadence": self._cadence_sum / T,
            "hip": self._hip / T,
            "knee_flexion": self._knee_flexion / T,
            "ankle": self._ankle / T,
            "toeoff": self._toeoff_sum / self._toeoffs if self._toeoffs else 0.0,
            "pushoff": self._pushoff_sum / self._toeoffs if self._toeoffs else 0.0,
            "crouch": self._crouch_sum / self._toeoffs if self._toeoffs else 0.0,
            "landing": self._landing_sum / self._strikes if self._strikes else 0.0,
            "scuff": self._taps / T,
        }

    def weighted(self) -> dict[str, float]:
        """Signed contributions to the fitness (-w·measure); they sum to :meth:`total`."""
        c = self.cfg
        w = {
            "fall": c.w_fall,
            "speed": c.w_speed,
            "effort": c.w_effort,
            "knee": c.w_knee,
            "grf": c.w_grf,
            "heel": c.w_heel,
            "pelvis": c.w_pelvis,
            "cadence": c.w_cadence,
            "hip": c.w_hip,
            "knee_flexion": c.w_knee_flexion,
            "ankle": c.w_ankle,
            "toeoff": c.w_toeoff,
            "pushoff": c.w_pushoff,
            "crouch": c.w_crouch,
            "landing": c.w_landing,
            "scuff": c.w_scuff,
        }
        return {k: -w[k] * v for k, v in self.raw().items()}

    def total(self) -> float:
        return sum(self.weighted().values())
