"""What the reflex controller senses, in Song & Geyer's angle convention, free of any simulator.

Angles follow Song & Geyer (2015) as osim-rl uses them: joint angles are *interior* angles that grow
with extension (``phi_hip = phi_knee = pi`` and ``phi_ankle = pi/2`` standing straight), the trunk
pitch ``theta`` is positive leaning forward. :class:`gaitsim.control.SensorAdapter` fills this from
MuJoCo; tests build it by hand.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from gaitsim.contact import CONTACT_LOAD  # re-exported: the controller's contact rule
from gaitsim.model.names import LEG_MUSCLES as _MODEL_LEG_MUSCLES

LEG_MUSCLES: tuple[str, ...] = tuple(muscle for muscle, _ in _MODEL_LEG_MUSCLES)
"""Muscles of one leg in controller output order = the model's actuator order (one table:
:data:`gaitsim.model.names.LEG_MUSCLES`); outputs are 9 right (``_r``) then 9 left (``_l``)."""

N_LEG_MUSCLES = len(LEG_MUSCLES)
N_MUSCLES = 2 * N_LEG_MUSCLES


def _pair(value: float) -> list[float]:
    return [value, value]


@dataclass(slots=True)
class Observation:
    """One sample of the sensed state. Per-leg lists are ``[right, left]``.

    Units: rad, rad/s, m/s; ``load`` in body weights; muscle arrays (18,) in
    ``gaitsim.model.MUSCLE_NAMES`` order: fibre length in optimal lengths, fibre velocity in optimal
    lengths per second (shortening negative), force as a fraction of the maximum isometric force.
    The default is standing straight and upright, unloaded, with silent muscles.
    """

    theta: float = 0.0
    """Trunk/pelvis pitch, + leaning forward (= -OpenSim pelvis_tilt)."""
    dtheta: float = 0.0
    """Pitch rate, + pitching forward."""
    forward_velocity: float = 0.0
    """Pelvis velocity along the walking direction."""
    load: list[float] = field(default_factory=lambda: _pair(0.0))
    """Vertical ground reaction force / body weight."""
    phi_hip: list[float] = field(default_factory=lambda: _pair(math.pi))
    """pi - OpenSim hip_flexion: decreases as the hip flexes."""
    phi_knee: list[float] = field(default_factory=lambda: _pair(math.pi))
    """pi + OpenSim knee_angle: decreases as the knee flexes."""
    phi_ankle: list[float] = field(default_factory=lambda: _pair(0.5 * math.pi))
    """pi/2 - OpenSim ankle_angle: grows with plantarflexion."""
    dphi_hip: list[float] = field(default_factory=lambda: _pair(0.0))
    dphi_knee: list[float] = field(default_factory=lambda: _pair(0.0))
    dphi_ankle: list[float] = field(default_factory=lambda: _pair(0.0))
    muscle_length: np.ndarray = field(default_factory=lambda: np.ones(N_MUSCLES))
    muscle_velocity: np.ndarray = field(default_factory=lambda: np.zeros(N_MUSCLES))
    muscle_force: np.ndarray = field(default_factory=lambda: np.zeros(N_MUSCLES))

    def contact(self, leg: int) -> bool:
        """Whether foot ``leg`` (0 right, 1 left) carries more than :data:`CONTACT_LOAD` body weights."""
        return self.load[leg] > CONTACT_LOAD

    def leg_angle(self, leg: int) -> float:
        """Song & Geyer leg angle relative to the pelvis: ``alpha = phi_hip - phi_knee / 2``.

        With equal thigh and shank this is the angle of the hip-ankle line from the forward
        horizontal of the pelvis frame: pi/2 for a straight vertical leg, smaller with the foot ahead.
        """
        return self.phi_hip[leg] - 0.5 * self.phi_knee[leg]


def muscle_index(name: str, leg: int) -> int:
    """Index of ``name`` (one of :data:`LEG_MUSCLES`) of ``leg`` (0 right, 1 left) in the 18 outputs."""
    return leg * N_LEG_MUSCLES + LEG_MUSCLES.index(name)
