"""Song & Geyer (2015) reflex controller in its 2D form (osim-rl's 37-parameter variant).

Per leg, a stance/swing state machine gates ten reflex modules; a supraspinal layer sets the trunk
pitch target, the leg-placement target ``alpha_tgt = c0 - cv * v - theta`` (pelvis frame) and, in
double support, which leg starts to swing. Laws and their differences from osim-rl are in
docs/controller.md. The hot path uses plain floats and lists: it runs at 100 Hz for every candidate of
every CMA-ES generation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gaitsim.control.observation import CONTACT_LOAD, N_LEG_MUSCLES, Observation
from gaitsim.control.parameters import CONTROL_PARAMS, controller_params

MIN_EXCITATION = 0.01
"""Lower clip of every excitation and the baseline ('pre-stimulation') of every muscle."""
MAX_EXCITATION = 1.0

NEURAL_DELAYS_S: dict[str, float] = {"hip": 0.005, "knee": 0.010, "ankle": 0.020}
"""Sensor-to-muscle delays (Song & Geyer 2015) by the joint a muscle's reflexes serve:
hip = iliopsoas, glut_max, hamstrings; knee = rect_fem, vasti, bifemsh; ankle = gastroc, soleus, tib_ant."""

# Layout of one sensed sample (a flat list of floats, so the delay line stores it cheaply).
_THETA, _DTHETA, _VEL = 0, 1, 2
_LEG0 = 3
(_LOAD, _ALPHA, _DALPHA, _PHI_HIP, _PHI_KNEE, _DPHI_KNEE, _PHI_ANKLE,
 _F_RF, _F_VAS, _F_GAS, _F_SOL, _F_GLU, _F_HAM) = range(13)  # fmt: skip
_PER_LEG = 13
# Muscle-force columns of the right leg in MUSCLE_NAMES order (rect_fem, vasti, gastroc, soleus, glut_max,
# hamstrings); the left leg is 9 further on.
_FORCE_COLUMNS = (3, 4, 6, 7, 1, 2)


def delay_steps(delay_s: float, control_dt: float) -> int:
    """Control steps that realize ``delay_s``, rounded *up* so no reflex is faster than physiology.

    At the paper's 10 ms control step this makes the 5 ms hip delay one step (10 ms); use
    ``control_dt=0.005`` or finer for exact hip delays.
    """
    return max(0, math.ceil(delay_s / control_dt - 1e-9))


def foot_reach(obs: Observation, leg: int) -> float:
    """How far below the hip the ankle of ``leg`` reaches, in thigh lengths / 2 (equal segments).

    Hip-ankle distance is ``2 l sin(phi_knee / 2)``; its angle from the forward horizontal in the
    world is ``alpha + theta``. Used only to pick the stance leg of a start with both feet in the air.
    """
    return math.sin(0.5 * obs.phi_knee[leg]) * math.sin(obs.leg_angle(leg) + obs.theta)


@dataclass(slots=True)
class LegPhase:
    """State-machine flags of one leg. Stance sub-flag ``swing_init``; swing sub-flags in order of use."""

    in_contact: bool = False
    """Contact seen at the previous step (edges of it switch stance/swing)."""
    stance: bool = False
    swing_init: bool = False
    """In stance and chosen by the supraspinal layer to swing next (double support)."""
    swing: bool = False
    flex_knee: bool = False
    """Early swing: flex the knee until it is below knee_sw_tgt."""
    hold_knee: bool = False
    """Knee flexed: hold it until the leg angle passes alpha_tgt."""
    stop_leg: bool = False
    """Leg within alpha_delta of its target: brake it (hamstrings)."""
    hold_leg: bool = False
    """Leg braked and starting to retract: hold hip and knee at their targets."""

    def enter_stance(self) -> None:
        self.stance = True
        self.swing = self.flex_knee = self.hold_knee = self.stop_leg = self.hold_leg = False

    def enter_swing(self) -> None:
        self.stance = self.swing_init = False
        self.swing = self.flex_knee = True


class ReflexController:
    """Maps an :class:`Observation` to 18 muscle excitations every ``control_dt`` seconds.

    ``params`` are the 37 normalized values of :data:`CONTROL_PARAMS` (all-ones is nominal). With
    ``delays=True`` each muscle's reflexes read sensors ``NEURAL_DELAYS_S`` old (rounded up to whole
    control steps, see :func:`delay_steps`); the state machine and supraspinal layer always use the
    newest sample. Deterministic: the output depends only on params and the observation history.
    """

    def __init__(
        self,
        params: np.ndarray,
        *,
        delays: bool = False,
        control_dt: float = 0.01,
        stance_bias: bool = False,
        ta_stance: bool = False,
        ta_late_swing: bool = False,
        gas_preswing: bool = False,
        late_stance: bool = False,
        trunk_limit: bool = False,
        stance_extensors: bool = False,
        swing_rf: bool = False,
        ham_hold: bool = False,
        swing_hip: bool = False,
    ) -> None:
        p = np.asarray(params, dtype=float)
        table = controller_params(
            stance_bias=stance_bias,
            ta_stance=ta_stance,
            ta_late_swing=ta_late_swing,
            gas_preswing=gas_preswing,
            late_stance=late_stance,
            trunk_limit=trunk_limit,
            stance_extensors=stance_extensors,
            swing_rf=swing_rf,
            ham_hold=ham_hold,
            swing_hip=swing_hip,
        )
        if p.shape != (len(table),):
            raise ValueError(f"params: expected shape ({len(table)},), got {p.shape}")
        if not np.all(np.isfinite(p)):
            raise ValueError("params: every controller parameter must be finite")
        if not control_dt > 0.0:
            raise ValueError(f"control_dt: must be > 0 s, got {control_dt}")
        self.params = p.copy()
        self.control_dt = float(control_dt)
        self.delays = bool(delays)
        self._physical = tuple(float(v) for v in table.to_physical(p))
        n = len(CONTROL_PARAMS)
        self._gains = self._physical[:n]
        #: stance pre-stimulation (VAS, SOL, GAS) of the ``stance_bias`` option; zeros without it
        self._bias = self._physical[n : n + 3] if stance_bias else (0.0, 0.0, 0.0)
        #: fraction of TA's ankle servo acting in stance (``ta_stance`` option); 1 = the paper's law, and
        #: multiplying by 1.0 is exact, so without the option the law is unchanged bit for bit
        self._ta_stance = self._physical[table.index("TA_5_ST")] if ta_stance else 1.0
        #: late-swing shift of TA's servo target toward plantarflexion (``ta_late_swing`` option), rad
        self._ta_late = self._physical[table.index("TA_10_OFF")] if ta_late_swing else 0.0
        #: GAS excitation added in swing initiation (``gas_preswing`` option); adding 0.0 to an excitation
        #: (>= 0.01) is exact, so without the option the law is unchanged bit for bit
        self._gas_ps = self._physical[table.index("GAS_0_PS")] if gas_preswing else 0.0
        #: late single stance (``late_stance`` option): the world leg angle (rad from the forward horizontal)
        #: beyond which SOL and GAS get their added excitation; without the option no leg angle reaches it
        if late_stance:
            self._ls_angle = 0.5 * math.pi + self._physical[table.index("LS_ANGLE")]
            self._sol_ls = self._physical[table.index("SOL_0_LS")]
            self._gas_ls = self._physical[table.index("GAS_0_LS")]
        else:
            self._ls_angle, self._sol_ls, self._gas_ls = math.inf, 0.0, 0.0
        #: rad, the largest trunk-pitch error the stance trunk servo sees (``trunk_limit`` option); clipping
        #: to +-inf is exact, so without the option the law is unchanged bit for bit
        self._trunk_lim = self._physical[table.index("TRUNK_LIM")] if trunk_limit else math.inf
        #: stance force feedback gains of GLU and HAM (``stance_extensors`` option, Song & Geyer 2015's M1/M2
        #: hip-extensor pathways); None without it, and the law then skips them (the paper's, bit for bit)
        self._extensors = (
            (self._physical[table.index("GLU_1_FG")], self._physical[table.index("HAM_2_FG")])
            if stance_extensors
            else None
        )
        #: RF's swing knee check (``swing_rf`` option): gain per rad of knee flexion and the flexion (rad) it
        #: acts beyond; None without it, and the law then skips it (the paper's, bit for bit)
        self._swing_rf = (
            (self._physical[table.index("RF_SW_PG")], self._physical[table.index("RF_SW_ANGLE")])
            if swing_rf
            else None
        )
        #: share of HAM's swing brake acting in the hold phase (``ham_hold`` option); multiplying by 1.0 is
        #: exact, so without the option the law is unchanged bit for bit
        self._ham_hold = self._physical[table.index("HAM_9_HOLD")] if ham_hold else 1.0
        #: share of the hip-angle error in the swing placement servo (``swing_hip`` option); at 0 (or
        #: without the option) the servo is the paper's leg-angle one and the law skips the blend
        self._swing_hip = self._physical[table.index("HIP_6_SHARE")] if swing_hip else 0.0
        self._table = table
        if self.delays:
            self.delay_steps = {j: delay_steps(d, self.control_dt) for j, d in NEURAL_DELAYS_S.items()}
        else:
            self.delay_steps = dict.fromkeys(NEURAL_DELAYS_S, 0)
        self._k_hip = self.delay_steps["hip"]
        self._k_knee = self.delay_steps["knee"]
        self._k_ankle = self.delay_steps["ankle"]
        self._n_slots = max(self.delay_steps.values()) + 1
        self._history: list[list[float]] | None = None
        self._head = 0
        self.legs = (LegPhase(), LegPhase())

    def physical(self, name: str) -> float:
        """Physical value (rad, or gain) of parameter ``name`` as the controller uses it."""
        return self._physical[self._table.index(name)]

    @property
    def phase(self) -> tuple[str, str]:
        """``("stance"|"swing", ...)`` for (right, left), for logging."""
        right, left = self.legs
        return ("stance" if right.stance else "swing", "stance" if left.stance else "swing")

    # ------------------------------------------------------------------------------------------------
    def reset(self, obs: Observation) -> None:
        """Start a new trial from ``obs``: loaded feet start in stance, unloaded feet in swing.

        If neither foot is loaded (a model dropped onto the ground), the leg whose foot reaches lower
        starts in stance and the other in swing; see :func:`foot_reach`. The delay lines are filled
        with ``obs`` (a constant past).
        """
        s = self._sense(obs)
        contact = [s[_LEG0 + _LOAD] > CONTACT_LOAD, s[_LEG0 + _PER_LEG + _LOAD] > CONTACT_LOAD]
        stance = list(contact)
        if not any(contact):
            stance[0 if foot_reach(obs, 0) >= foot_reach(obs, 1) else 1] = True
        self.legs = (LegPhase(), LegPhase())
        for leg, st, c in zip(self.legs, stance, contact, strict=True):
            if st:
                leg.enter_stance()
            else:
                leg.enter_swing()
            leg.in_contact = c
        self._history = [s] * self._n_slots
        self._head = 0

    def step(self, obs: Observation) -> np.ndarray:
        """One control step -> excitations (18,) in MUSCLE_NAMES order, clipped to [0.01, 1] (never NaN).

        Calls :meth:`reset` first if it has not been called.
        """
        if self._history is None:
            self.reset(obs)
        s = self._sense(obs)
        hist = self._history
        if self._n_slots > 1:
            n = self._n_slots
            head = (self._head + 1) % n
            hist[head] = s
            self._head = head
            s_hip = hist[(head - self._k_hip) % n]
            s_knee = hist[(head - self._k_knee) % n]
            s_ankle = hist[(head - self._k_ankle) % n]
        else:
            s_hip = s_knee = s_ankle = s

        g = self._gains
        c0, cv, alpha_delta, knee_sw_tgt = g[1], g[2], g[3], g[4]
        alpha_tgt = c0 - cv * s[_VEL] - s[_THETA]
        r, left = _LEG0, _LEG0 + _PER_LEG
        contact_r = s[r + _LOAD] > CONTACT_LOAD
        contact_l = s[left + _LOAD] > CONTACT_LOAD
        # Supraspinal swing-leg choice in double support: the leg further behind its target swings.
        init_r = init_l = False
        if contact_r and contact_l:
            if s[r + _ALPHA] > s[left + _ALPHA]:
                init_r = True
            else:
                init_l = True
        leg_r, leg_l = self.legs
        _update_phase(leg_r, contact_r, init_r, s, r, alpha_tgt, alpha_delta, knee_sw_tgt)
        _update_phase(leg_l, contact_l, init_l, s, left, alpha_tgt, alpha_delta, knee_sw_tgt)

        u: list[float] = []
        self._leg_excitations(leg_r, 0, s_hip, s_knee, s_ankle, u)
        self._leg_excitations(leg_l, 1, s_hip, s_knee, s_ankle, u)
        # clip; a NaN (from a NaN sensor) fails both tests and becomes MIN_EXCITATION
        return np.array(
            [
                MAX_EXCITATION if x > MAX_EXCITATION else x if x >= MIN_EXCITATION else MIN_EXCITATION
                for x in u
            ]
        )

    # ------------------------------------------------------------------------------------------------
    @staticmethod
    def _sense(obs: Observation) -> list[float]:
        """Flatten what the laws read into one list: body signals, then 13 per leg (right, left)."""
        f = obs.muscle_force.tolist()
        ld, ph, pk, pa = obs.load, obs.phi_hip, obs.phi_knee, obs.phi_ankle
        dh, dk = obs.dphi_hip, obs.dphi_knee
        c_rf, c_vas, c_gas, c_sol, c_glu, c_ham = _FORCE_COLUMNS
        s = [obs.theta, obs.dtheta, obs.forward_velocity]
        for leg in (0, 1):
            k = leg * N_LEG_MUSCLES
            s += (
                ld[leg],
                ph[leg] - 0.5 * pk[leg],
                dh[leg] - 0.5 * dk[leg],
                ph[leg],
                pk[leg],
                dk[leg],
                pa[leg],
                f[c_rf + k],
                f[c_vas + k],
                f[c_gas + k],
                f[c_sol + k],
                f[c_glu + k],
                f[c_ham + k],
            )
        return s

    def _leg_excitations(
        self, ph: LegPhase, leg: int, sh: list[float], sk: list[float], sa: list[float], out: list[float]
    ) -> None:
        """Append the 9 unclipped excitations of one leg; hip/knee/ankle muscles read sh/sk/sa."""
        (
            theta_tgt, c0, cv, alpha_delta, knee_sw_tgt, knee_tgt, knee_off_st, ankle_tgt,
            hfl_3_pg, hfl_3_dg, hfl_6_pg, hfl_6_dg, hfl_10_pg,
            glu_3_pg, glu_3_dg, glu_6_pg, glu_6_dg, glu_10_pg,
            ham_3_glu, ham_9_pg,
            rf_1_fg, rf_8_dg_knee,
            vas_1_fg, vas_2_pg, vas_10_pg,
            bfsh_2_pg, bfsh_7_dg_alpha, bfsh_7_pg, bfsh_8_dg, bfsh_8_pg,
            bfsh_9_g_ham, bfsh_9_ham0, bfsh_10_pg,
            gas_2_fg, sol_1_fg, ta_5_pg, ta_5_g_sol,
        ) = self._gains  # fmt: skip
        i = _LEG0 + leg * _PER_LEG
        c = _LEG0 + (1 - leg) * _PER_LEG  # contralateral leg
        stance, init, swing = ph.stance, ph.swing_init, ph.swing
        hold_leg, stop_leg = ph.hold_leg, ph.stop_leg
        base = MIN_EXCITATION

        # ---- hip muscles: trunk balance in stance (M3), leg placement in swing (M6, M10), braking (M9)
        alpha_tgt = c0 - cv * sh[_VEL] - sh[_THETA]
        hip_tgt = alpha_tgt + 0.5 * knee_tgt
        e_theta, dtheta = sh[_THETA] - theta_tgt, sh[_DTHETA]
        lim = self._trunk_lim  # inf without the trunk_limit option: neither test is then ever true
        if e_theta > lim:
            e_theta = lim
        elif e_theta < -lim:
            e_theta = -lim
        e_alpha, dalpha = sh[i + _ALPHA] - alpha_tgt, sh[i + _DALPHA]
        e_hip = sh[i + _PHI_HIP] - hip_tgt
        trunk_gate = sh[i + _LOAD] if stance else 0.0
        place_gate = (sh[c + _LOAD] if init else 0.0) + (1.0 if swing else 0.0)
        hfl = base
        glu_3 = 0.0
        if trunk_gate != 0.0:
            hfl += trunk_gate * max(-hfl_3_pg * e_theta - hfl_3_dg * dtheta, 0.0)
            glu_3 = trunk_gate * max(glu_3_pg * e_theta + glu_3_dg * dtheta, 0.0)
        glu = base + glu_3
        if place_gate != 0.0:
            e_place, d_place = e_alpha, dalpha
            w = self._swing_hip
            if w:
                # swing_hip: part of the error on the hip angle itself (phi_hip = alpha + phi_knee/2, so
                # the hip's error minus the leg's is half the knee's distance from knee_tgt)
                e_place = e_alpha + w * (e_hip - e_alpha)
                d_place = dalpha + w * 0.5 * sh[i + _DPHI_KNEE]
            hfl += place_gate * max(hfl_6_pg * e_place + hfl_6_dg * d_place, 0.0)
            glu += place_gate * max(-glu_6_pg * e_place - glu_6_dg * d_place, 0.0)
        if hold_leg:
            hfl += max(hfl_10_pg * e_hip, 0.0)
            glu += max(-glu_10_pg * e_hip, 0.0)
        ham = base + ham_3_glu * glu_3
        if self._extensors is not None and stance:
            # M1/M2 (stance_extensors): the loaded leg's hip extensors hold on their own force, fading in
            # swing initiation as the other leg takes the load (as VAS's force feedback does)
            glu_1_fg, ham_2_fg = self._extensors
            gate = max(1.0 - sh[c + _LOAD], 0.0) if init else 1.0
            glu += gate * max(glu_1_fg * sh[i + _F_GLU], 0.0)
            ham += gate * max(ham_2_fg * sh[i + _F_HAM], 0.0)
        if stop_leg:
            # ham_hold: once the braked leg retracts (hold phase) only a share of the brake acts on
            ham += max(-ham_9_pg * (e_alpha - alpha_delta), 0.0) * (self._ham_hold if hold_leg else 1.0)

        # ---- knee muscles: compliant stance knee (M1, M2), swing knee flexion and hold (M7, M8, M10)
        alpha_tgt_k = c0 - cv * sk[_VEL] - sk[_THETA]
        e_alpha_k, dalpha_k = sk[i + _ALPHA] - alpha_tgt_k, sk[i + _DALPHA]
        phi_knee, dphi_knee = sk[i + _PHI_KNEE], sk[i + _DPHI_KNEE]
        load_c = sk[c + _LOAD]
        knee_gate = ((1.0 - load_c) if init else 1.0) if stance else 0.0
        rf = vas = bfsh = base
        if knee_gate != 0.0:
            e_off = phi_knee - knee_off_st  # > 0: knee extended beyond knee_off_st
            rf += knee_gate * max(rf_1_fg * sk[i + _F_RF], 0.0)
            vas += knee_gate * (
                self._bias[0] + max(vas_1_fg * sk[i + _F_VAS], 0.0) - max(vas_2_pg * e_off, 0.0)
            )
            bfsh += knee_gate * max(bfsh_2_pg * e_off, 0.0)
        flex_gate = (load_c if init else 0.0) + (1.0 if ph.flex_knee else 0.0)
        if flex_gate != 0.0:
            bfsh += flex_gate * max(-bfsh_7_dg_alpha * dalpha_k + bfsh_7_pg * (phi_knee - knee_sw_tgt), 0.0)
        if ph.hold_knee:
            rf += max(-rf_8_dg_knee * dphi_knee, 0.0)
            bfsh += max(bfsh_8_dg * (dphi_knee - knee_off_st) * bfsh_8_pg * e_alpha_k, 0.0)
        ham_9_k = max(-ham_9_pg * (e_alpha_k - alpha_delta), 0.0) if stop_leg else 0.0
        bfsh += max(bfsh_9_g_ham * (ham_9_k - bfsh_9_ham0), 0.0)
        if swing and self._swing_rf is not None:
            rf_sw_pg, rf_sw_angle = self._swing_rf
            rf += max(rf_sw_pg * ((math.pi - phi_knee) - rf_sw_angle), 0.0)  # knee flexion = pi - phi_knee
        if hold_leg:
            vas += max(-vas_10_pg * (phi_knee - knee_tgt), 0.0)
            bfsh += max(bfsh_10_pg * (phi_knee - knee_tgt), 0.0)

        # ---- ankle muscles: stance force feedback (M1, M2), toe clearance (M5)
        gas = sol = base
        sol_1 = 0.0
        if stance:
            gas += self._bias[2] + max(gas_2_fg * sa[i + _F_GAS], 0.0)
            sol_1 = max(sol_1_fg * sa[i + _F_SOL], 0.0)
            sol += self._bias[1] + sol_1
            if init:  # gas_preswing: the trailing leg's push-off
                gas += self._gas_ps
            elif sa[i + _ALPHA] + sa[_THETA] > self._ls_angle:  # late_stance: single stance, leg behind
                gas += self._gas_ls
                sol += self._sol_ls
        # ta_late_swing: in the hold phase the target moves toward plantarflexion (hold_leg is swing only);
        # without the option the target is ankle_tgt itself, so the paper's law is unchanged bit for bit
        servo_tgt = ankle_tgt + self._ta_late if hold_leg else ankle_tgt
        ta_servo = max(ta_5_pg * (sa[i + _PHI_ANKLE] - servo_tgt), 0.0)
        if stance:
            ta = base + self._ta_stance * ta_servo - max(ta_5_g_sol * sol_1, 0.0)
        else:
            ta = base + ta_servo

        out += (hfl, glu, ham, rf, vas, bfsh, gas, sol, ta)


def _update_phase(
    ph: LegPhase,
    contact: bool,
    swing_init: bool,
    s: list[float],
    i: int,
    alpha_tgt: float,
    alpha_delta: float,
    knee_sw_tgt: float,
) -> None:
    """Advance one leg's state machine on the newest sample (osim-rl's order of checks)."""
    if contact and not ph.in_contact:  # touch-down
        ph.enter_stance()
    if ph.stance:
        ph.swing_init = swing_init
    if ph.in_contact and not contact:  # lift-off
        ph.enter_swing()
    if ph.swing:
        alpha = s[i + _ALPHA]
        if ph.flex_knee:
            if s[i + _PHI_KNEE] < knee_sw_tgt:
                ph.flex_knee = False
                ph.hold_knee = True
        else:
            if ph.hold_knee and alpha < alpha_tgt:
                ph.hold_knee = False
            if alpha < alpha_tgt + alpha_delta:
                ph.stop_leg = True
            if ph.stop_leg and s[i + _DALPHA] > 0.0:
                ph.hold_leg = True
    ph.in_contact = contact
