"""Compiled (numba) per-physics-step kernels of :class:`gaitsim.model.compliant.CompliantMuscles`.

The same operations, in the same order, as the numpy reference (``CompliantMuscles.update_reference``,
``activate_reference``), written as scalar loops over the muscles: one call per physics step instead of
~40 numpy calls per Newton iteration. Results equal the reference to rounding (``exp`` may differ from
numpy's in the last bit; tests/test_model_compliant.py compares them) and are deterministic. Imported
lazily by :mod:`gaitsim.model.compliant`; without numba the reference runs instead. Compiled once per
machine (``cache=True``: the machine code is kept beside this file, or under ``NUMBA_CACHE_DIR``).

Row layouts of the two arrays the kernels take (built by ``CompliantMuscles.__init__``): ``const``
(compliant's ``_CONST_ROWS``, n) and ``state`` (``_STATE_ROWS``, n); the indices below follow them.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, inline="always")
def _max(a: float, b: float) -> float:
    """np.maximum for a possibly-NaN ``a`` and a finite ``b`` (NaN propagates)."""
    return a if (a >= b or a != a) else b


@njit(cache=True, inline="always")
def _min(a: float, b: float) -> float:
    """np.minimum for a possibly-NaN ``a`` and a finite ``b`` (NaN propagates)."""
    return a if (a <= b or a != a) else b


@njit(cache=True, nogil=True)
def update(const, state, mtu_length, toe_c, min_activation, inv_dt, iterations, out):  # pragma: no cover
    """One backward-Euler fibre step of every muscle (``CompliantMuscles.update_reference``, scalar);
    tendon force (N) into ``state`` and ``out`` (e.g. MuJoCo's ``ctrl``)."""
    n = state.shape[1]
    for i in range(n):
        lmin = const[0, i]
        sin2 = const[1, i]
        lopt_over_ls = const[3, i]
        e_toe = const[4, i]
        toe_k = const[5, i]
        neg_toe_ck_k2 = const[6, i]
        klin = const[7, i]
        neg_inv_gamma = const[8, i]
        kpe_e0 = const[9, i]
        pe_scale = const[10, i]
        dpe_scale = const[11, i]
        phi_max = const[12, i]
        conc_d = const[13, i]
        ecc_dc = const[14, i]
        ecc_dd = const[15, i]
        l_prev = state[1, i]
        a = _max(state[0, i], min_activation)
        dl_du = (0.25 + 0.75 * a) * const[16, i]
        stretch = (mtu_length[i] - const[17, i]) * const[2, i]
        phi = state[5, i]
        lo = -1e6
        hi = 1e6
        dphi = 0.0
        dl = 0.0
        lf = 0.0
        cos = 1.0
        ft = 0.0
        dft_dl = 0.0
        for _ in range(iterations):
            pc = _min(_max(phi, 0.0), phi_max)
            ecc = 1.0 if pc > 1.0 else 0.0
            c = 1.0 + ecc * ecc_dc
            den = c + (conc_d + ecc * ecc_dd) * pc
            du = (c + conc_d + ecc * ecc_dd) / (den * den)
            lf = _max(l_prev + ((pc - 1.0) / den + du * (phi - pc)) * dl_du, lmin)
            dl = du * dl_du
            along = math.sqrt(lf * lf - sin2)
            cos = along / lf
            strain = stretch - lopt_over_ls * along
            # exp(0) = 1 exactly: skipped for a slack tendon (NaN takes the exp and propagates)
            toe_exp = 1.0 if strain <= 0.0 else math.exp(toe_k * _min(strain, e_toe))
            ft = toe_c * toe_exp - toe_c + klin * _max(strain - e_toe, 0.0)
            dft_dl = neg_toe_ck_k2 * toe_exp / cos
            x = lf - 1.0
            acos = a * cos * math.exp(neg_inv_gamma * x * x)
            pe = 1.0 if x <= 0.0 else math.exp(kpe_e0 * x)  # likewise below optimal length
            g = ft - acos * phi - cos * (pe_scale * pe - pe_scale)
            if g > 0.0:
                lo = phi
            else:
                hi = phi
            newton = phi + g / (acos - (dft_dl - cos * dpe_scale * pe) * dl)
            if newton >= lo and newton <= hi:
                dphi = newton - phi
            else:
                dphi = 0.5 * (lo + hi) - phi
            phi = phi + dphi
        dl = dl * dphi
        state[5, i] = phi
        ft = ft + dft_dl * dl
        lf = lf + dl
        force = const[18, i] * ft
        state[4, i] = force
        out[i] = force
        state[3, i] = ft / cos
        state[2, i] = (lf - l_prev) * inv_dt
        state[1, i] = lf


@njit(cache=True, nogil=True)
def activate(const, state, excitation, dt):  # pragma: no cover
    """MuJoCo's activation law, one explicit step (``CompliantMuscles.activate_reference``, scalar)."""
    n = state.shape[1]
    for i in range(n):
        a = state[0, i]
        x = excitation[i] - a
        s = 0.5 + 1.5 * a
        if x > 0.0:
            tau = const[19, i] * s
        else:
            tau = const[20, i] / s
        state[0, i] = a + x / tau * dt
