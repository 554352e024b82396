"""Compliant-tendon muscles: OpenSim's Thelen2003Muscle over the 18 muscles.

The physics-step update runs as a compiled numba kernel (:mod:`gaitsim.model._compliant_kernel`, scalar
loops over the muscles, 10-15x faster than numpy on arrays of 18, whose per-call overhead dominated); the
numpy form of the same operations (:meth:`CompliantMuscles.update_reference`) is its reference in the
tests and runs where numba is not installed. Both are deterministic; they agree to rounding (1e-12).

The .osim muscles have elastic tendons (strain 4.9 % at F_max, 10 % for GAS/SOL); MuJoCo's native muscle
is rigid. Here each muscle carries one more state, the normalized fibre length ``l = l_M / L_opt``, and the
force balance of Thelen (2003) as OpenSim 4 implements it:

* tendon ``F_T / F_max = f_se(eps)``, eps = (L_MTU - l_M cos(alpha) - L_slack) / L_slack, Thelen's
  exponential toe to F = 0.33 then linear through (eps_0, 1), C1 at the joint (OpenSim's constants);
* fibre ``F_M / F_max = a f_L(l) f_V(v) + f_PE(l)`` (Gaussian f_L, exponential f_PE, hyperbolic f_V with
  v_max scaled by 0.25 + 0.75 a and linear extrapolation beyond 0.95 of the eccentric asymptote and below
  zero force, OpenSim's ``fv_linear_extrap_threshold``), ``a`` clamped to OpenSim's minimum 0.01;
* constant-thickness pennation ``l_M sin(alpha) = L_opt sin(alpha_opt)``;
* equilibrium ``F_T = F_M cos(alpha)``.

OpenSim integrates ``dl/dt = v(a, l, L_MTU)`` with a variable step; at MuJoCo's fixed 2.5 ms the stiff
short tendons (glut_max, vasti: fibre time constants of a few ms) need an implicit step, so
:class:`CompliantMuscles` takes one backward-Euler step per physics step: the force balance with fibre
velocity ``(l - l_prev) / dt``, solved by a fixed number of Newton iterations. Being implicit it is stable
at any activation, so no fibre damping (Millard 2012) is added and the model stays OpenSim's. Activation
follows MuJoCo's muscle law, the rigid model's, bit for bit: ``da/dt = (u - a) / tau``, tau = tau_act
(0.5 + 1.5 a) rising, tau_deact / (0.5 + 1.5 a) falling.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from gaitsim.model.tables import osim_muscle

if TYPE_CHECKING:
    from gaitsim.model.gaitmodel import GaitModel, MuscleSpec

#: Thelen 2003 tendon curve as OpenSim's Thelen2003Muscle builds it: exponential toe (shape 3) up to
#: force 0.33 at strain 0.6086 eps_0, then the line through (eps_0, 1) with the toe's end slope.
TOE_SHAPE = 3.0
TOE_FORCE = 0.33
TOE_STRAIN_FRACTION = 99.0 * math.exp(3.0) / (166.0 * math.exp(3.0) - 67.0)
LINEAR_SLOPE_TIMES_STRAIN = (1.0 - TOE_FORCE) / (1.0 - TOE_STRAIN_FRACTION)
#: OpenSim Thelen2003Muscle defaults (not written in the .osim): activation floor, force-velocity
#: extrapolation threshold, pennation cap (rad).
MIN_ACTIVATION = 0.01
FV_EXTRAPOLATION_THRESHOLD = 0.95
MAX_PENNATION = math.acos(0.1)
#: Newton iterations per backward-Euler step, a fixed number (cost and determinism); docs/model.md
#: gives the measured solver error (3 against 10 iterations).
NEWTON_ITERATIONS = 3
#: row layouts of CompliantMuscles' constant and state arrays (gaitsim.model._compliant_kernel's)
_CONST_ROWS = (
    "lmin",
    "sin2",
    "inv_ls",
    "lopt_over_ls",
    "e_toe",
    "toe_k",
    "neg_toe_ck_k2",
    "klin",
    "neg_inv_gamma",
    "kpe_e0",
    "pe_scale",
    "dpe_scale",
    "phi_max",
    "conc_d",
    "ecc_dc",
    "ecc_dd",
    "vmax_dt",
    "lslack",
    "fmax",
    "tau_act",
    "tau_deact",
)
_STATE_ROWS = ("activation", "fibre_length", "fibre_velocity", "fibre_force", "tendon_force", "phi")


@functools.cache
def _kernel_module():
    """The numba kernels, imported on first use (numba's import and compilation cost only the compliant
    model's users), or None where numba is not installed."""
    try:
        from gaitsim.model import _compliant_kernel
    except ImportError:
        return None
    return _compliant_kernel


@dataclass(frozen=True)
class ThelenParams:
    """Per-muscle constants, arrays (n,) in actuator order (SI; ``vmax`` in L_opt/s)."""

    fmax: np.ndarray
    lopt: np.ndarray
    lslack: np.ndarray
    vmax: np.ndarray
    sin_pennation: np.ndarray  #: sin(alpha_opt): fibre "thickness" / L_opt
    tendon_strain: np.ndarray  #: eps_0, tendon strain at F_max
    kshape_passive: np.ndarray
    muscle_strain: np.ndarray  #: passive fibre strain at F_max
    kshape_active: np.ndarray
    af: np.ndarray
    flen: np.ndarray
    tau_act: np.ndarray
    tau_deact: np.ndarray

    @classmethod
    def from_specs(cls, specs: Sequence[MuscleSpec]) -> ThelenParams:
        """Built muscle parameters (weakness applied to ``fmax``) plus the .osim Thelen constants."""
        osim = [osim_muscle(s.name) for s in specs]

        def arr(values: Sequence[float]) -> np.ndarray:
            return np.array(values, dtype=float)

        return cls(
            fmax=arr([s.fmax for s in specs]),
            lopt=arr([s.lopt for s in specs]),
            lslack=arr([s.lslack for s in specs]),
            vmax=arr([s.vmax for s in specs]),
            sin_pennation=np.sin(arr([s.pennation for s in specs])),
            tendon_strain=arr([m["FmaxTendonStrain"] for m in osim]),
            kshape_passive=arr([m["KshapePassive"] for m in osim]),
            muscle_strain=arr([m["FmaxMuscleStrain"] for m in osim]),
            kshape_active=arr([m["KshapeActive"] for m in osim]),
            af=arr([m["Af"] for m in osim]),
            flen=arr([m["Flen"] for m in osim]),
            tau_act=arr([m["activation_time_constant"] for m in osim]),
            tau_deact=arr([m["deactivation_time_constant"] for m in osim]),
        )

    @staticmethod
    @functools.lru_cache(maxsize=16)
    def of_model(muscles: tuple[MuscleSpec, ...]) -> ThelenParams:
        """:meth:`from_specs`, cached per muscle table (one per process and weakness)."""
        return ThelenParams.from_specs(muscles)

    @property
    def min_fibre_length(self) -> np.ndarray:
        """OpenSim's lower bound on l: max(0.01, sin(alpha_opt) / sin(max pennation))."""
        return np.maximum(0.01, self.sin_pennation / math.sin(MAX_PENNATION))


# -- curves (normalized; each returns value and derivative; branch-free, numpy calls are the cost) ------
def tendon_force_length(strain: np.ndarray, e0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Thelen tendon force / F_max and its derivative w.r.t. strain; zero when slack.

    The toe exponential saturates at the toe end, where its slope equals the linear slope (C1), so
    force = toe(min(eps, eps_toe)) + k_lin max(eps - eps_toe, 0) and slope = toe'(min(eps, eps_toe)).
    """
    e_toe = TOE_STRAIN_FRACTION * e0
    s = np.maximum(strain, 0.0)
    c = TOE_FORCE / (math.exp(TOE_SHAPE) - 1.0)
    toe_exp = np.exp(TOE_SHAPE / e_toe * np.minimum(s, e_toe))
    force = c * (toe_exp - 1.0) + LINEAR_SLOPE_TIMES_STRAIN / e0 * np.maximum(s - e_toe, 0.0)
    return force, c * TOE_SHAPE / e_toe * toe_exp * (strain > 0.0)


def active_force_length(lf: np.ndarray, gamma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Thelen Gaussian f_L = exp(-(l - 1)^2 / gamma) and its derivative."""
    f = np.exp(-((lf - 1.0) ** 2) / gamma)
    return f, -2.0 * (lf - 1.0) / gamma * f


def passive_force_length(lf: np.ndarray, kpe: np.ndarray, e0m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Thelen passive f_PE (zero below optimal length, 1 at strain ``e0m``) and its derivative."""
    e = np.exp(kpe * np.maximum(lf - 1.0, 0.0) / e0m)
    scale = 1.0 / (np.exp(kpe) - 1.0)
    return (e - 1.0) * scale, kpe / e0m * e * scale * (lf > 1.0)


def fv_constants(af: np.ndarray, flen: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eccentric shape k = (2 + 2/af) / (flen - 1) and the velocity u0 where extrapolation starts."""
    th = FV_EXTRAPOLATION_THRESHOLD
    k = (2.0 + 2.0 / af) / (flen - 1.0)
    return k, (th * flen - 1.0) / ((1.0 - th) * k * flen)


def force_velocity(u: np.ndarray, af: np.ndarray, flen: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """f_V and df_V/du at u = v / (v_max (0.25 + 0.75 a)) (+ lengthening): the forward form of OpenSim's
    ``Thelen2003Muscle::calcdlceN`` including its linear extrapolations (so every force has a velocity).

    Both hyperbolas are (1 + p u) / (1 + q u): concentric p = 1, q = -1/af on (-1, 0]; eccentric
    p = k flen, q = k on (0, u0); outside they continue along their end tangents.
    """
    k, u0 = fv_constants(af, flen)
    uc = np.clip(u, -1.0, u0)
    ecc = uc > 0.0
    p = 1.0 + ecc * (k * flen - 1.0)
    q = -1.0 / af + ecc * (k + 1.0 / af)
    den = 1.0 + q * uc
    slope = (p - q) / (den * den)
    return (1.0 + p * uc) / den + slope * (u - uc), slope


def thelen_fibre_velocity(
    activation: np.ndarray, fal: np.ndarray, active_force: np.ndarray, af: np.ndarray, flen: np.ndarray
) -> np.ndarray:
    """OpenSim's ``calcdlceN`` verbatim (vectorized): fibre velocity in v_max units from the active force
    ``a f_L f_V`` the tendon demands. Used for validation and the explicit reference integration.
    """
    a = np.clip(activation, MIN_ACTIVATION, 1.0)
    afl = a * fal
    fm = active_force
    th = FV_EXTRAPOLATION_THRESHOLD
    scale = 0.25 + 0.75 * a
    asy_e = afl * flen
    inside = (fm > 0.0) & (fm < asy_e * th)
    ecc_k = (2.0 + 2.0 / af) / (flen - 1.0)
    # Thelen 2003 Eqns 6 and 7
    b_in = np.where(fm <= afl, afl + fm / af, ecc_k * (afl * flen - fm))
    v_in = scale * (fm - afl) / b_in
    # linear extrapolation from the last valid point
    fm0 = np.where(fm <= 0.0, 0.0, th * asy_e)
    b0 = np.where(fm <= 0.0, afl + fm0 / af, ecc_k * (afl * flen - fm0))
    db0 = np.where(fm <= 0.0, 1.0 / af, -ecc_k)
    v0 = scale * (fm0 - afl) / b0
    slope = scale / b0 - scale * (fm0 - afl) / b0**2 * db0
    return np.where(inside, v_in, v0 + slope * (fm - fm0))


def pennation_geometry(lf: np.ndarray, sin_opt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Fibre length along the tendon (L_opt units) and cos(pennation) for constant thickness."""
    along = np.sqrt(np.maximum(lf * lf - sin_opt * sin_opt, 0.0))
    return along, along / lf


def static_equilibrium(
    p: ThelenParams, activation: np.ndarray, mtu_length: np.ndarray, iterations: int = 60
) -> np.ndarray:
    """Normalized fibre length with zero fibre velocity and F_T = F_M cos(alpha), by bisection.

    The residual F_T - F_M cos(alpha) falls with l over the bracket (tendon shortens, fibre lengthens);
    where several roots exist (descending limb, slack tendon) bisection returns one of them.
    """
    a = np.clip(activation, MIN_ACTIVATION, 1.0)
    lo = p.min_fibre_length.copy()
    # at the length where the tendon goes slack the fibre force alone remains: residual < 0
    slack_along = np.maximum((mtu_length - p.lslack) / p.lopt, 0.0)
    hi = np.maximum(lo, np.sqrt(slack_along**2 + p.sin_pennation**2)) + 1e-9
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        r = _balance(p, a, mid, mtu_length, None)[0]
        positive = r > 0.0
        lo = np.where(positive, mid, lo)
        hi = np.where(positive, hi, mid)
    return 0.5 * (lo + hi)


def _balance(
    p: ThelenParams,
    a: np.ndarray,
    lf: np.ndarray,
    mtu_length: np.ndarray,
    u: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Residual F_T/F_max - cos(alpha) F_M/F_max at fibre length ``l``, velocity ``u`` (None: isometric);
    also the tendon force / F_max and the fibre force / F_max."""
    along, cos = pennation_geometry(lf, p.sin_pennation)
    strain = (mtu_length - p.lopt * along - p.lslack) / p.lslack
    ft, _ = tendon_force_length(strain, p.tendon_strain)
    fal, _ = active_force_length(lf, p.kshape_active)
    fpe, _ = passive_force_length(lf, p.kshape_passive, p.muscle_strain)
    fv = 1.0 if u is None else force_velocity(u, p.af, p.flen)[0]
    fm = a * fal * fv + fpe
    return ft - cos * fm, ft, fm


class CompliantMuscles:
    """State and forces of the compliant muscles of one simulation, updated once per physics step.

    Arrays read by the controller's adapter and the recorder (updated in place, actuator order):
    ``activation``; ``fibre_length`` (L_opt); ``fibre_velocity`` (L_opt/s, shortening negative);
    ``fibre_force`` (fibre force / F_max, along the fibre); ``tendon_force`` (N, what MuJoCo applies).
    """

    def __init__(self, params: ThelenParams, timestep: float, iterations: int = NEWTON_ITERATIONS) -> None:
        p = self.params = params
        self.dt = float(timestep)
        if iterations < 1:
            raise ValueError(f"iterations must be >= 1, got {iterations}")
        self.iterations = int(iterations)
        n = p.fmax.shape[0]
        # the state, one row per quantity (the compiled kernel takes it whole); the attributes are views
        self._state = np.zeros((len(_STATE_ROWS), n))
        self.activation, self.fibre_length, self.fibre_velocity, self.fibre_force, self.tendon_force = (
            self._state[:5]
        )
        self._phi = self._state[5]
        self.fibre_length[:] = 1.0
        self._phi[:] = 1.0
        # constants of the Newton step, folded so that each step costs as few operations as possible
        self._lmin = p.min_fibre_length
        self._sin2 = p.sin_pennation**2
        self._inv_ls = 1.0 / p.lslack
        self._lopt_over_ls = p.lopt / p.lslack
        e_toe = TOE_STRAIN_FRACTION * p.tendon_strain
        self._e_toe = e_toe
        self._toe_c = TOE_FORCE / (math.exp(TOE_SHAPE) - 1.0)
        self._toe_k = TOE_SHAPE / e_toe
        self._neg_toe_ck_k2 = -self._toe_c * self._toe_k * self._lopt_over_ls
        self._klin = LINEAR_SLOPE_TIMES_STRAIN / p.tendon_strain
        self._neg_inv_gamma = -1.0 / p.kshape_active
        self._kpe_e0 = p.kshape_passive / p.muscle_strain
        self._pe_scale = 1.0 / (np.exp(p.kshape_passive) - 1.0)
        self._dpe_scale = self._kpe_e0 * self._pe_scale
        k, _ = fv_constants(p.af, p.flen)
        # inverse force-velocity u = (phi - 1) / (c + d phi): concentric c = 1, d = 1/af; eccentric
        # c = k flen, d = -k; linear beyond phi = 0 and phi = threshold * flen (OpenSim's calcdlceN)
        self._phi_max = FV_EXTRAPOLATION_THRESHOLD * p.flen
        self._conc_d = 1.0 / p.af
        self._ecc_dc = k * p.flen - 1.0
        self._ecc_dd = -k - 1.0 / p.af
        self._no_lower, self._no_upper = np.full(n, -1e6), np.full(n, 1e6)  # finite: no inf - inf
        self._vmax_dt = p.vmax * self.dt
        self._inv_dt = 1.0 / self.dt
        self._tau_act = p.tau_act
        self._tau_deact = p.tau_deact
        self._lslack = p.lslack
        self._fmax = p.fmax
        self._const = np.ascontiguousarray(np.stack([getattr(self, f"_{row}") for row in _CONST_ROWS]))
        #: the compiled kernels (gaitsim.model._compliant_kernel), or None: numba missing, numpy reference
        self.kernel = _kernel_module()

    @classmethod
    def for_model(cls, gm: GaitModel) -> CompliantMuscles:
        """Muscles of a model built with ``muscle_model="compliant"``, stepping at its timestep."""
        if gm.muscle_model != "compliant":
            raise ValueError(f"the model was built with muscle_model={gm.muscle_model!r}, not 'compliant'")
        return cls(ThelenParams.of_model(gm.muscles), float(gm.model.opt.timestep))

    def reset(self, mtu_length: np.ndarray, activation: np.ndarray | float = 0.0) -> None:
        """Set activation and put every fibre in static equilibrium with ``mtu_length`` (m)."""
        p = self.params
        self.activation[:] = np.clip(activation, 0.0, 1.0)
        a = np.maximum(self.activation, MIN_ACTIVATION)
        self.fibre_length[:] = static_equilibrium(p, a, np.asarray(mtu_length, dtype=float))
        self.fibre_velocity[:] = 0.0
        self._phi[:] = 1.0
        _, ft, fm = _balance(p, a, self.fibre_length, mtu_length, None)
        self.tendon_force[:] = p.fmax * ft
        self.fibre_force[:] = fm

    def update(self, mtu_length: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """One backward-Euler step of the fibres to the current MTU lengths (m); returns ``tendon_force``,
        also written into ``out`` if given (MuJoCo's ``ctrl``). The compiled kernel where numba is
        installed, else :meth:`update_reference`, the same operations in numpy."""
        kernel = self.kernel
        if kernel is None:
            self.update_reference(mtu_length)
            if out is not None:
                out[:] = self.tendon_force
            return self.tendon_force
        mtu_length = np.ascontiguousarray(mtu_length, dtype=float)
        kernel.update(
            self._const,
            self._state,
            mtu_length,
            self._toe_c,
            MIN_ACTIVATION,
            self._inv_dt,
            self.iterations,
            self.tendon_force if out is None else out,
        )
        return self.tendon_force

    def update_reference(self, mtu_length: np.ndarray) -> np.ndarray:
        """One backward-Euler step of the fibres to the current MTU lengths (m); returns ``tendon_force``.

        The unknown is the force-velocity multiplier phi = f_V(u) of the step, u = (l - l_prev) / (v_max
        (0.25 + 0.75 a) dt): Newton on G(phi) = f_se(l) - cos(alpha) (a f_L(l) phi + f_PE(l)) from the last
        step's phi (in l the forward f_V is S-shaped and plain Newton cycles around v = 0). G falls with
        phi, so each evaluation narrows a bracket and a Newton point outside it is replaced by bisection
        (stiff tendons, e.g. glut_max, otherwise oscillate). The slopes of f_L and cos(alpha) are left out
        of G' (a few per cent; fewer numpy calls, the cost of this step). Forces are linearized to the
        final length.
        """
        l_prev = self.fibre_length
        a = np.maximum(self.activation, MIN_ACTIVATION)
        dl_du = (0.25 + 0.75 * a) * self._vmax_dt
        stretch = (mtu_length - self.params.lslack) * self._inv_ls  # tendon strain with a zero-length fibre
        phi = self._phi
        lo, hi = self._no_lower, self._no_upper  # bracket of the root: G falls with phi
        for _ in range(self.iterations):
            # fibre velocity from phi: both hyperbolas are u = (phi - 1) / (c + d phi); end tangents outside
            pc = np.minimum(np.maximum(phi, 0.0), self._phi_max)
            ecc = pc > 1.0
            c = 1.0 + ecc * self._ecc_dc
            den = c + (self._conc_d + ecc * self._ecc_dd) * pc
            du = (c + self._conc_d + ecc * self._ecc_dd) / (den * den)
            lf = np.maximum(l_prev + ((pc - 1.0) / den + du * (phi - pc)) * dl_du, self._lmin)
            dl = du * dl_du  # dl / dphi
            # tendon (C1 exponential toe + line, see tendon_force_length)
            along = np.sqrt(lf * lf - self._sin2)
            cos = along / lf
            strain = stretch - self._lopt_over_ls * along
            toe_exp = np.exp(self._toe_k * np.minimum(np.maximum(strain, 0.0), self._e_toe))
            ft = self._toe_c * toe_exp - self._toe_c + self._klin * np.maximum(strain - self._e_toe, 0.0)
            dft_dl = self._neg_toe_ck_k2 * toe_exp / cos  # d strain / dl = -(L_opt / L_s) / cos
            # fibre force-length
            x = lf - 1.0
            acos = a * cos * np.exp(self._neg_inv_gamma * x * x)  # a f_L cos
            pe = np.exp(self._kpe_e0 * np.maximum(x, 0.0))
            g = ft - acos * phi - cos * (self._pe_scale * pe - self._pe_scale)
            # safeguarded Newton: bisect where the Newton point leaves the bracket
            above = g > 0.0
            lo = np.where(above, phi, lo)
            hi = np.where(above, hi, phi)
            newton = phi + g / (acos - (dft_dl - cos * self._dpe_scale * pe) * dl)
            step_ok = (newton >= lo) & (newton <= hi)
            dphi = np.where(step_ok, newton, 0.5 * (lo + hi)) - phi
            phi = phi + dphi
        dl = dl * dphi
        self._phi[:] = phi
        ft = ft + dft_dl * dl
        lf = lf + dl
        self.tendon_force[:] = self.params.fmax * ft
        self.fibre_force[:] = ft / cos
        self.fibre_velocity[:] = (lf - l_prev) * self._inv_dt
        self.fibre_length[:] = lf
        return self.tendon_force

    def activate(self, excitation: np.ndarray) -> None:
        """Advance activation one physics step: explicit Euler of MuJoCo's muscle activation law.

        ``excitation`` must lie in [0, 1] (:func:`step` clips it); written as MuJoCo evaluates it
        (act_dot = x / tau, act += act_dot * dt), so activations equal the rigid model's bit for bit.
        Compiled where numba is installed, else :meth:`activate_reference`.
        """
        if self.kernel is None:
            self.activate_reference(excitation)
        else:
            self.kernel.activate(
                self._const, self._state, np.ascontiguousarray(excitation, dtype=float), self.dt
            )

    def activate_reference(self, excitation: np.ndarray) -> None:
        """:meth:`activate` in numpy (the reference of the compiled kernel)."""
        a = self.activation
        x = excitation - a
        s = 0.5 + 1.5 * a
        rising = x > 0.0
        tau = rising * (self._tau_act * s) + ~rising * (self._tau_deact / s)
        a += x / tau * self.dt


def step(
    model: mujoco.MjModel, data: mujoco.MjData, muscles: CompliantMuscles, excitation: np.ndarray, nstep: int
) -> None:
    """``nstep`` physics steps with ``excitation`` held, the fibres updated between steps.

    Per step: positions and velocities (mj_step1), fibre step to the current MTU lengths, tendon force into
    ``ctrl``, then MuJoCo's acceleration and integration (mj_step2), then activation; the order of MuJoCo's
    own muscles (force from the activation at the start of the step).
    """
    ctrl = data.ctrl
    lengths = data.actuator_length
    excitation = np.minimum(np.maximum(excitation, 0.0), 1.0)
    kernel = muscles.kernel
    if kernel is None:
        for _ in range(nstep):
            mujoco.mj_step1(model, data)
            muscles.update(lengths, ctrl)
            mujoco.mj_step2(model, data)
            muscles.activate(excitation)
        return
    # the compiled path with its arguments bound once: per physics step two MuJoCo and two kernel calls
    update, activate, step1, step2 = kernel.update, kernel.activate, mujoco.mj_step1, mujoco.mj_step2
    const, state, dt = muscles._const, muscles._state, muscles.dt
    args = (muscles._toe_c, MIN_ACTIVATION, muscles._inv_dt, muscles.iterations, ctrl)
    for _ in range(nstep):
        step1(model, data)
        update(const, state, lengths, *args)
        step2(model, data)
        activate(const, state, excitation, dt)
