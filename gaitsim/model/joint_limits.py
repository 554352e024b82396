"""Joint-limit torques: the .osim CoordinateLimitForce and its MuJoCo stand-in, a deadband spring.

OpenSim's limit torque rises over a ``transition`` band with a quintic smooth step, then grows linearly with
``stiffness`` (N·m/deg) per degree beyond the limit, and adds ``damping`` (N·m·s/deg) only beyond the limit.
MuJoCo has no such passive element; a fixed tendon on the joint with ``springlength`` = (lower, upper) is a
spring with no torque inside the band and linear torque outside it, computed in C. Its stiffness and band
edges are fitted to the static OpenSim curve (tools/fit_model.py); the beyond-limit damping is not modelled.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np


def _smooth_step(x: np.ndarray, width: float) -> np.ndarray:
    t = np.clip(x / width, 0.0, 1.0)
    return t**3 * (10.0 - 15.0 * t + 6.0 * t**2)


def osim_limit_torque(q: np.ndarray, limit: Mapping[str, float]) -> np.ndarray:
    """Static CoordinateLimitForce torque (N·m, + = towards positive q) at angles ``q`` (rad)."""
    qd = np.degrees(np.asarray(q, dtype=float))
    above = qd - limit["upper_limit"]
    below = limit["lower_limit"] - qd
    width = limit["transition"]
    return limit["lower_stiffness"] * np.maximum(below, 0.0) * _smooth_step(below, width) - limit[
        "upper_stiffness"
    ] * np.maximum(above, 0.0) * _smooth_step(above, width)


def deadband_spring_torque(q: np.ndarray, stiffness: float, lower: float, upper: float) -> np.ndarray:
    """Deadband spring torque (N·m): zero for lower <= q <= upper (rad), linear with ``stiffness`` outside."""
    q = np.asarray(q, dtype=float)
    return stiffness * (np.maximum(lower - q, 0.0) - np.maximum(q - upper, 0.0))
