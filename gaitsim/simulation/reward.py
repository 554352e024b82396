"""The paper's reward, Eq. (1): an alive bonus per step plus per-footstep terms.

    r = sum_i r_alive + sum_footsteps (w_steps r_steps - w_vel J_vel - w_pel J_pel - w_mul J_mul)

with, within one footstep, r_steps = sum dt (its duration, s), J_vel = |sum (v_pel - v_tgt) dt| (m),
J_pel = sum theta_pel^2 dt (rad^2 s), J_mul = sum_k e_k^2 dt (s). A footstep ends, and its terms are
paid, when a foot makes a new ground contact (load rising above the contact threshold). With
``min_step_length > 0`` a contact counts only if the step is at least that long, i.e. the landing
foot is that far ahead of the other foot (the clinical step length): this is how "not unnecessarily
small steps" is made precise — taps in place and shuffles earn nothing, every step of a walk counts.
With ``alternate_feet`` a counted landing must also be by the other foot than the last one (hopping,
limping on one leg, or tapping the forward foot again earn nothing). With ``max_step_time``
a footstep's r_steps is its duration capped at that many seconds: taken literally, sum r_steps is
just the time of the last counted landing, so one late step after standing or stumbling earns the
whole horizon; capped, only a steady sequence of steps earns it. With ``charge_open_footstep`` the
costs of the footstep still open when the episode ends are charged too (no r_steps for it): taken
literally, a model that stops stepping never pays J_vel. J_vel is dropped at free speed.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from gaitsim.scenario import RewardConfig


@dataclass
class RewardTerms:
    """Accumulated, unweighted reward components of one episode."""

    alive: float = 0.0  #: sum of r_alive over control steps survived
    steps: float = 0.0  #: sum of r_steps over completed footsteps (s)
    vel: float = 0.0  #: sum of J_vel (m)
    pel: float = 0.0  #: sum of J_pel (rad^2 s)
    mul: float = 0.0  #: sum of J_mul (s)
    n_steps: int = 0  #: completed footsteps

    def weighted(self, cfg: RewardConfig, *, free_speed: bool) -> dict[str, float]:
        """The signed contributions to the total; they sum exactly to :meth:`total`."""
        return {
            "alive": self.alive,
            "steps": cfg.w_steps * self.steps,
            "vel": 0.0 if free_speed else -cfg.w_vel * self.vel,
            "pel": -cfg.w_pel * self.pel,
            "mul": -cfg.w_mul * self.mul,
        }

    def total(self, cfg: RewardConfig, *, free_speed: bool) -> float:
        w = self.weighted(cfg, free_speed=free_speed)
        return w["alive"] + w["steps"] + w["vel"] + w["pel"] + w["mul"]

    def as_dict(self) -> dict[str, float]:
        return {k: float(v) for k, v in asdict(self).items()}


class PaperReward:
    """Accumulates Eq. (1) one control step at a time."""

    def __init__(self, cfg: RewardConfig, *, target_speed: float, dt: float) -> None:
        self.cfg = cfg
        self.target_speed = float(target_speed)
        self.dt = float(dt)
        self.terms = RewardTerms()
        self._contact = [False, False]
        self._reset_footstep()
        self.step_times: list[float] = []  #: times (s) at which footsteps completed

    def _reset_footstep(self) -> None:
        self._t_step = 0.0
        self._vel_int = 0.0
        self._pel_int = 0.0
        self._mul_int = 0.0

    def reset(self, loads: np.ndarray) -> None:
        """Start an episode; ``loads`` (2,) are the feet's vertical GRF in body weights (right, left)."""
        self.terms = RewardTerms()
        self._last_foot = -1
        self._reset_footstep()
        self.step_times = []
        thr = self.cfg.contact_threshold
        self._contact = [bool(loads[0] > thr), bool(loads[1] > thr)]

    def update(
        self,
        *,
        time: float,
        forward_velocity: float,
        pelvis_tilt: float,
        excitation: np.ndarray,
        loads: np.ndarray,
        foot_x: np.ndarray,
    ) -> None:
        """Account one survived control step.

        ``pelvis_tilt`` in rad; ``excitation`` (18,); ``loads`` (2,) in body weights; ``foot_x`` (2,)
        forward positions of the feet (m), right then left.
        """
        dt = self.dt
        self.terms.alive += self.cfg.alive
        self._t_step += dt
        self._vel_int += (forward_velocity - self.target_speed) * dt
        self._pel_int += pelvis_tilt * pelvis_tilt * dt
        self._mul_int += float(np.dot(excitation, excitation)) * dt
        thr = self.cfg.contact_threshold
        for side in (0, 1):
            now = bool(loads[side] > thr)
            if now and not self._contact[side]:
                if self._counts(side, foot_x):
                    self._last_foot = side
                    self._close_footstep(time)
            self._contact[side] = now

    def _counts(self, side: int, foot_x) -> bool:
        """Whether a new contact of foot ``side`` is a footstep under the configured rule."""
        cfg = self.cfg
        if cfg.alternate_feet and side == self._last_foot:
            return False
        return cfg.min_step_length <= 0.0 or foot_x[side] - foot_x[1 - side] >= cfg.min_step_length

    def finish(self) -> None:
        """End of episode: charge the open footstep's costs if the scenario says so."""
        if self.cfg.charge_open_footstep and self._t_step > 0.0:
            t = self.terms
            t.vel += abs(self._vel_int)
            t.pel += self._pel_int
            t.mul += self._mul_int
            self._reset_footstep()

    def _close_footstep(self, time: float) -> None:
        t = self.terms
        cap = self.cfg.max_step_time
        t.steps += min(self._t_step, cap) if cap > 0.0 else self._t_step
        t.vel += abs(self._vel_int)
        t.pel += self._pel_int
        t.mul += self._mul_int
        t.n_steps += 1
        self.step_times.append(time)
        self._reset_footstep()

    def total(self, *, free_speed: bool) -> float:
        return self.terms.total(self.cfg, free_speed=free_speed)
