"""Muscle metabolic power: Umberger et al. (2003) with the Umberger (2010) / Uchida et al. (2016) rules.

The effort measure of the measure-based objective is a cost of transport, as in SCONE's EffortMeasure and
Ong et al. (2019): metabolic energy of the 18 muscles per kilogram of body mass per metre walked. Per muscle
(mass ``m``, fast-twitch fraction ``f_FT``, activation ``a``, excitation ``u``, normalized fibre length
``l`` (L_opt), fibre velocity ``v`` (L_opt/s, + lengthening), fibre force ``F`` (N)), in W/kg of muscle:

* activation-maintenance ``h_AM = (128 f_FT + 25) A^0.6 S``, times ``(0.4 + 0.6 F_iso)`` beyond L_opt;
* shortening ``-(100/(v_max/2.5) (1 - f_FT) + 153/v_max f_FT) v A^2 S``;
  lengthening ``4·100/(v_max/2.5) v A S`` (both times ``F_iso`` beyond L_opt);
* mechanical work ``-F v L_opt / m`` (negative work included, as Umberger 2003);
* the total heat is raised so that heat + work >= 0 and heat >= 1 W/kg (OpenSim's Umberger2010 probe).

with ``A = u`` when ``u > a`` else ``(u + a)/2``, aerobic scaling ``S = 1.5``, ``F_iso`` the active
force-length factor (Thelen 2003 Gaussian, width 0.45), muscle mass
``F_max / 0.25 MPa · 1059.7 kg/m³ · L_opt`` (nominal F_max: weakness leaves the muscle's mass).
Orderly recruitment (Uchida 2016) is not modelled;
fast-twitch fractions are typical values for each muscle group (Johnson et al. 1973, as tabulated in
Uchida 2016 and Falisse 2019). No basal rate: the measure compares gaits, not whole-body expenditure.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from gaitsim.model.gaitmodel import MuscleSpec
from gaitsim.model.names import LEG_MUSCLES

SPECIFIC_TENSION = 0.25e6  #: Pa
MUSCLE_DENSITY = 1059.7  #: kg/m^3
AEROBIC_SCALE = 1.5

#: fraction of fast-twitch fibres per muscle group (0..1)
FAST_TWITCH: dict[str, float] = {
    "iliopsoas": 0.50,
    "glut_max": 0.45,
    "hamstrings": 0.50,
    "rect_fem": 0.61,
    "vasti": 0.50,
    "bifemsh": 0.47,
    "gastroc": 0.46,
    "soleus": 0.20,
    "tib_ant": 0.27,
}


class MuscleEnergetics:
    """Metabolic power (W) of all muscles from one instant's muscle state; vectorized, for the 100 Hz loop."""

    def __init__(self, muscles: Sequence[MuscleSpec]) -> None:
        """``muscles``: the model's :class:`gaitsim.model.MuscleSpec` tuple, in actuator order."""
        groups = [m.name.rsplit("_", 1)[0] for m in muscles]
        unknown = sorted(set(groups) - {name for name, _ in LEG_MUSCLES})
        if unknown:
            raise ValueError(f"no fast-twitch fraction for muscle group(s) {unknown}")
        lopt = np.array([m.lopt for m in muscles])
        fmax = np.array([m.fmax_nominal for m in muscles])
        self.mass = fmax / SPECIFIC_TENSION * MUSCLE_DENSITY * lopt  #: kg
        self.lopt = lopt
        self.fmax = np.array([m.fmax for m in muscles])  #: N, as built (after weakness)
        ft = np.array([FAST_TWITCH[g] for g in groups])
        vmax = np.array([m.vmax for m in muscles])
        s = AEROBIC_SCALE
        self._h_am = (128.0 * ft + 25.0) * s
        self._c_short = (100.0 / (vmax / 2.5) * (1.0 - ft) + 153.0 / vmax * ft) * s
        self._c_long = 4.0 * 100.0 / (vmax / 2.5) * s

    def power(
        self,
        excitation: np.ndarray,
        activation: np.ndarray,
        length: np.ndarray,
        velocity: np.ndarray,
        force: np.ndarray,
    ) -> float:
        """Total metabolic power (W): shapes (18,); length in L_opt, velocity in L_opt/s, force / F_max."""
        u, a = excitation, activation
        big_a = np.where(u > a, u, 0.5 * (u + a))
        f_iso = np.exp(-((length - 1.0) ** 2) / 0.45)
        beyond = length > 1.0
        scale = np.where(beyond, f_iso, 1.0)
        h_am = self._h_am * big_a**0.6 * np.where(beyond, 0.4 + 0.6 * f_iso, 1.0)
        shortening = velocity < 0.0
        h_sl = np.where(
            shortening, -self._c_short * velocity * big_a * big_a, self._c_long * velocity * big_a
        )
        h_sl = h_sl * scale
        work = -(force * self.fmax) * (velocity * self.lopt) / self.mass  # W/kg, + when shortening
        heat = h_am + h_sl
        heat = np.where(heat + work < 0.0, -work, heat)
        heat = np.maximum(heat, 1.0)
        return float(np.dot(self.mass, heat + work))
