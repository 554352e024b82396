"""Disturbances during a walk: excitation noise and pelvis pushes (robustness tests and robust fitness).

SCONE-style perturbations: a push is a horizontal force on the pelvis held for a short time; excitation
noise multiplies each of the 18 excitations by ``1 + noise·N(0, 1)`` every control step (clipped to the
controller's range). Random numbers come from the perturbation's own seeded Generator, so a perturbed walk
is as reproducible as an unperturbed one.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from gaitsim.control.reflex import MAX_EXCITATION, MIN_EXCITATION


@dataclass(frozen=True)
class Push:
    """A horizontal force on the pelvis: ``force`` N (+ forward) from ``time`` s for ``duration`` s."""

    time: float
    force: float
    duration: float = 0.1


@dataclass(frozen=True)
class Perturbation:
    """What disturbs one rollout; the default disturbs nothing."""

    excitation_noise: float = 0.0  #: relative SD of multiplicative excitation noise per control step
    pushes: tuple[Push, ...] = ()
    seed: int = 0  #: seeds the excitation noise

    @property
    def active(self) -> bool:
        return self.excitation_noise > 0.0 or bool(self.pushes)


class Disturber:
    """Applies a :class:`Perturbation` inside the rollout loop (one per rollout)."""

    def __init__(self, perturbation: Perturbation, *, model: mujoco.MjModel, control_dt: float) -> None:
        self.p = perturbation
        self.rng = np.random.default_rng([perturbation.seed, 104729])
        self.body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "pelvis")
        if self.body < 0:
            raise ValueError("the model has no body named 'pelvis' to push")
        # pushes as control-step windows [start, end)
        self.windows = [
            (round(push.time / control_dt), round((push.time + push.duration) / control_dt), push.force)
            for push in perturbation.pushes
        ]

    def excitation(self, u: np.ndarray) -> np.ndarray:
        """The excitation the muscles receive when the controller asks for ``u``."""
        if self.p.excitation_noise <= 0.0:
            return u
        noisy = u * (1.0 + self.p.excitation_noise * self.rng.standard_normal(u.shape))
        return np.clip(noisy, MIN_EXCITATION, MAX_EXCITATION)

    def apply_forces(self, data, step: int) -> None:
        """Set the pelvis push force for control step ``step`` (0 = the first interval)."""
        fx = 0.0
        for start, end, force in self.windows:
            if start <= step < end:
                fx += force
        data.xfrc_applied[self.body, 0] = fx
