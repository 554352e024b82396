"""Thelen 2003 muscle curves and MuJoCo's native muscle curves, and the fit of one to the other.

MuJoCo's muscle (``gaintype/biastype="muscle"``) has piecewise-quadratic active force–length and
force–velocity curves and a cubic-then-linear passive curve, each set by a few shape numbers. The .osim
muscles are Thelen 2003 (Gaussian active curve, exponential passive curve, hyperbolic force–velocity).
The functions here evaluate both, vectorized, so the shape numbers can be fitted once and the fit quality
reported (tools/fit_muscle_curves.py writes reference_data/model/muscle_shapes.json).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

#: Normalized fibre lengths over which the length curves are compared (range the gait grid reaches).
LENGTH_GRID = np.linspace(0.3, 1.8, 151)
#: Normalized fibre velocities (units of v_max; + lengthening) over which force–velocity is compared.
VELOCITY_GRID = np.linspace(-1.0, 1.0, 201)


def thelen_active_length(norm_length: np.ndarray, kshape_active: float = 0.45) -> np.ndarray:
    """Thelen 2003 active force–length: exp(-(l - 1)^2 / gamma)."""
    return np.exp(-((norm_length - 1.0) ** 2) / kshape_active)


def thelen_passive_length(
    norm_length: np.ndarray, kshape_passive: float, strain_at_fmax: float
) -> np.ndarray:
    """Thelen 2003 passive force–length (zero below optimal length, 1 at strain ``strain_at_fmax``)."""
    stretch = np.maximum(norm_length - 1.0, 0.0)
    return (np.exp(kshape_passive * stretch / strain_at_fmax) - 1.0) / (np.exp(kshape_passive) - 1.0)


def thelen_force_velocity(norm_velocity: np.ndarray, af: float = 0.25, flen: float = 1.4) -> np.ndarray:
    """Thelen 2003 force–velocity at full activation; velocity in v_max units, positive lengthening."""
    v = np.asarray(norm_velocity, dtype=float)
    shortening = np.clip(1.0 + v, 0.0, None) / (1.0 - np.minimum(v, 0.0) / af)
    c = np.maximum(v, 0.0) * (2.0 + 2.0 / af)
    lengthening = (c * flen + flen - 1.0) / (flen - 1.0 + c)
    return np.where(v <= 0.0, shortening, lengthening)


def mujoco_active_length(norm_length: np.ndarray, lmin: float, lmax: float) -> np.ndarray:
    """MuJoCo's active force–length bump (same formula as mju_muscleGain)."""
    x = np.asarray(norm_length, dtype=float)
    a = 0.5 * (lmin + 1.0)
    b = 0.5 * (1.0 + lmax)
    out = np.zeros_like(x)
    rise1 = (x >= lmin) & (x <= a)
    rise2 = (x > a) & (x <= 1.0)
    fall1 = (x > 1.0) & (x <= b)
    fall2 = (x > b) & (x <= lmax)
    out[rise1] = 0.5 * ((x[rise1] - lmin) / (a - lmin)) ** 2
    out[rise2] = 1.0 - 0.5 * ((1.0 - x[rise2]) / (1.0 - a)) ** 2
    out[fall1] = 1.0 - 0.5 * ((x[fall1] - 1.0) / (b - 1.0)) ** 2
    out[fall2] = 0.5 * ((lmax - x[fall2]) / (lmax - b)) ** 2
    return out


def mujoco_passive_length(norm_length: np.ndarray, lmax: float, fpmax: float) -> np.ndarray:
    """MuJoCo's passive force (as mju_muscleBias): quadratic from l = 1 to b = (1 + lmax)/2, then linear.

    F/F_max = fpmax * x²/2 with x = (l - 1)/(b - 1) up to b, then fpmax * (1/2 + (l - b)/(b - 1)).
    """
    x = np.asarray(norm_length, dtype=float)
    b = 0.5 * (1.0 + lmax)
    quadratic = 0.5 * fpmax * ((x - 1.0) / (b - 1.0)) ** 2
    linear = fpmax * (0.5 + (x - b) / (b - 1.0))
    return np.where(x <= 1.0, 0.0, np.where(x <= b, quadratic, linear))


def mujoco_force_velocity(norm_velocity: np.ndarray, fvmax: float) -> np.ndarray:
    """MuJoCo's force–velocity curve (velocity in v_max units, positive lengthening)."""
    v = np.asarray(norm_velocity, dtype=float)
    y = fvmax - 1.0
    return np.where(
        v <= -1.0, 0.0, np.where(v <= 0.0, (v + 1.0) ** 2, np.where(v <= y, fvmax - (y - v) ** 2 / y, fvmax))
    )


@dataclass(frozen=True)
class MuJoCoMuscleShape:
    """Shape numbers of one MuJoCo muscle; the active and passive curves get separate ``lmax``.

    ``lmin``/``lmax`` shape the active curve (gainprm), ``passive_lmax``/``fpmax`` the passive one
    (biasprm), ``fvmax`` the eccentric plateau of force–velocity and ``vmax_scale`` the factor on the
    .osim v_max given to MuJoCo (1 unless fitted: 0.72 brings MuJoCo's quadratic concentric curve closer to
    Thelen's hyperbola, but with rigid tendons the fibres already shorten as fast as the whole MTU, so
    the .osim value is kept). Each RMS is in units of F_max.
    """

    lmin: float
    lmax: float
    passive_lmax: float
    fpmax: float
    fvmax: float
    vmax_scale: float
    rms_active: float
    rms_passive: float
    rms_velocity: float


def fit_mujoco_shape(
    kshape_passive: float,
    strain_at_fmax: float,
    *,
    kshape_active: float = 0.45,
    af: float = 0.25,
    flen: float = 1.4,
    fit_vmax: bool = False,
) -> MuJoCoMuscleShape:
    """Least-squares fit of MuJoCo's shape numbers to one Thelen 2003 muscle (unit-free curves).

    With ``fit_vmax`` the v_max factor is fitted too; otherwise MuJoCo uses the .osim v_max.
    """
    lengths = LENGTH_GRID
    active_target = thelen_active_length(lengths, kshape_active)
    # The exponential passive curve is compared up to F_max (l = 1 + strain_at_fmax); beyond it the
    # fibres are far outside any gait posture and the exponential would dominate the fit.
    passive_lengths = lengths[lengths <= 1.0 + strain_at_fmax]
    passive_target = thelen_passive_length(passive_lengths, kshape_passive, strain_at_fmax)
    velocity_target = thelen_force_velocity(VELOCITY_GRID, af, flen)

    active = least_squares(
        lambda p: mujoco_active_length(lengths, p[0], p[1]) - active_target,
        x0=[0.0, 2.0],
        bounds=([-1.0, 1.2], [0.9, 3.5]),
    )
    passive = least_squares(
        lambda p: mujoco_passive_length(passive_lengths, p[0], p[1]) - passive_target,
        x0=[1.6, 1.0],
        bounds=([1.05, 0.01], [4.0, 20.0]),
    )
    if fit_vmax:
        velocity = least_squares(
            lambda p: mujoco_force_velocity(VELOCITY_GRID / p[1], p[0]) - velocity_target,
            x0=[1.4, 1.0],
            bounds=([1.01, 0.3], [3.0, 2.0]),
        )
        vmax_scale = float(velocity.x[1])
    else:
        velocity = least_squares(
            lambda p: mujoco_force_velocity(VELOCITY_GRID, p[0]) - velocity_target,
            x0=[1.4],
            bounds=([1.01], [3.0]),
        )
        vmax_scale = 1.0
    rms = lambda r: float(np.sqrt(np.mean(r**2)))  # noqa: E731
    return MuJoCoMuscleShape(
        lmin=float(active.x[0]),
        lmax=float(active.x[1]),
        passive_lmax=float(passive.x[0]),
        fpmax=float(passive.x[1]),
        fvmax=float(velocity.x[0]),
        vmax_scale=vmax_scale,
        rms_active=rms(active.fun),
        rms_passive=rms(passive.fun),
        rms_velocity=rms(velocity.fun),
    )
