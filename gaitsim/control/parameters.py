"""The 37 normalized parameters of the 2D reflex controller, in osim-rl ``LocoCtrl.cp_keys`` order.

The optimizer searches normalized values ``p``; all-ones is the nominal point of osim-rl and
``physical = offset + scale * p`` (angles in rad, gains in excitation per unit of the sensed signal).
Bounds are on ``p`` and come from what each parameter means (see docs/controller.md); they contain the
vector osim-rl ships for its 2D model (reference_data/controller/osim-rl_params_2D.txt), so that vector
can be used as a CMA-ES start point.
"""

from __future__ import annotations

import itertools
import math

from gaitsim.params import ParamSpec, ParamTable

_DEG = math.pi / 180.0


def _angle(name: str, scale_deg: float, offset_deg: float, lower: float, upper: float, doc: str) -> ParamSpec:
    """An angle target; the docstring shows the physical range in degrees so bounds can be judged."""
    lo_deg = offset_deg + scale_deg * lower
    hi_deg = offset_deg + scale_deg * upper
    return ParamSpec(
        name=name,
        nominal=1.0,
        lower=lower,
        upper=upper,
        scale=scale_deg * _DEG,
        offset=offset_deg * _DEG,
        unit="rad",
        doc=f"{doc} Physical = {offset_deg:g} deg + p*{scale_deg:g} deg; bounds {lo_deg:g}..{hi_deg:g} deg.",
    )


def _gain(name: str, scale: float, unit: str, doc: str, lower: float = 0.0, upper: float = 3.0) -> ParamSpec:
    """A reflex gain; default bounds 0..3 (osim-rl's par_space), widened only where stated."""
    return ParamSpec(name=name, nominal=1.0, lower=lower, upper=upper, scale=scale, unit=unit, doc=doc)


_WIDE_FOR_OSIMRL = " Bound widened to contain osim-rl's shipped 2D vector."

_SPECS = (
    # --- supraspinal targets -------------------------------------------------------------------------
    _angle("theta_tgt", 10.0, 0.0, -1.0, 3.0, "Target forward pitch of the pelvis/trunk in stance."),
    _angle("c0", 20.0, 55.0, -1.0, 1.75, "Leg-placement angle at zero speed (from forward horizontal)."),
    ParamSpec(
        name="cv",
        nominal=1.0,
        lower=0.0,
        upper=5.0,
        scale=2.0 * _DEG,
        unit="rad*s/m",
        doc="Leg-placement angle reduction per m/s of forward pelvis speed. Physical = p*2 deg/(m/s); "
        "bounds 0..10 deg/(m/s).",
    ),
    _angle("alpha_delta", 5.0, 0.0, 0.0, 3.0, "Margin before the target at which swing-leg braking starts."),
    _angle("knee_sw_tgt", 20.0, 120.0, -1.5, 2.5, "Swing knee angle that ends active knee flexion."),
    _angle("knee_tgt", 15.0, 160.0, -8.0 / 3.0, 4.0 / 3.0, "Knee target held at the end of swing."),
    _angle("knee_off_st", 10.0, 165.0, -1.5, 1.5, "Stance knee angle above which hyperextension guard acts."),
    _angle("ankle_tgt", 20.0, 60.0, 0.0, 3.0, "Ankle angle above which tibialis anterior is excited."),
    # --- hip flexors (HFL = iliopsoas) ---------------------------------------------------------------
    _gain("HFL_3_PG", 2.0, "1/rad", "Stance trunk balance, HFL, proportional on pitch error."),
    _gain("HFL_3_DG", 1.0, "s/rad", "Stance trunk balance, HFL, derivative on pitch rate."),
    _gain("HFL_6_PG", 1.0, "1/rad", "Swing leg placement, HFL, proportional on leg-angle error."),
    _gain("HFL_6_DG", 0.1, "s/rad", "Swing leg placement, HFL, derivative on leg-angle rate."),
    _gain("HFL_10_PG", 1.0, "1/rad", "Late-swing hip hold, HFL, proportional on hip-angle error."),
    # --- hip extensors (GLU = glut_max) --------------------------------------------------------------
    _gain("GLU_3_PG", 2.0, "1/rad", "Stance trunk balance, GLU, proportional on pitch error."),
    _gain("GLU_3_DG", 0.5, "s/rad", "Stance trunk balance, GLU, derivative on pitch rate."),
    _gain("GLU_6_PG", 1.0, "1/rad", "Swing leg placement, GLU, proportional." + _WIDE_FOR_OSIMRL, upper=3.5),
    _gain("GLU_6_DG", 0.1, "s/rad", "Swing leg placement, GLU, derivative on leg-angle rate."),
    _gain("GLU_10_PG", 0.5, "1/rad", "Late-swing hip hold, GLU, proportional on hip-angle error."),
    # --- hamstrings ---------------------------------------------------------------------------------
    _gain("HAM_3_GLU", 1.0, "1", "Stance: HAM co-excitation as a fraction of GLU's trunk-balance term."),
    _gain("HAM_9_PG", 2.0, "1/rad", "Swing braking of the leg, HAM." + _WIDE_FOR_OSIMRL, lower=-0.5),
    # --- rectus femoris -----------------------------------------------------------------------------
    _gain("RF_1_FG", 0.3, "1", "Stance positive force feedback, RF (per normalized RF force)."),
    _gain("RF_8_DG_knee", 0.1, "s/rad", "Swing knee hold, RF, on knee flexion rate."),
    # --- vasti --------------------------------------------------------------------------------------
    _gain("VAS_1_FG", 1.0, "1", "Stance positive force feedback, VAS (per normalized VAS force)."),
    _gain("VAS_2_PG", 2.0, "1/rad", "Stance knee hyperextension guard: VAS inhibition."),
    _gain("VAS_10_PG", 0.3, "1/rad", "Late-swing knee hold, VAS, on knee flexion beyond knee_tgt."),
    # --- biceps femoris short head ------------------------------------------------------------------
    _gain("BFSH_2_PG", 2.0, "1/rad", "Stance knee hyperextension guard." + _WIDE_FOR_OSIMRL, lower=-0.5),
    _gain("BFSH_7_DG_alpha", 0.2, "s/rad", "Early-swing knee flexion, BFSH, on leg-angle rate."),
    _gain("BFSH_7_PG", 2.0, "1/rad", "Early-swing knee flexion, BFSH, on knee angle above knee_sw_tgt."),
    _gain("BFSH_8_DG", 1.0, "s/rad", "Swing knee hold, knee-rate factor." + _WIDE_FOR_OSIMRL, lower=-0.5),
    _gain("BFSH_8_PG", 1.0, "1/rad", "Swing knee hold, BFSH, leg-angle factor (read from its own entry)."),
    _gain("BFSH_9_G_HAM", 2.0, "1", "Swing: BFSH excitation per HAM braking excitation above threshold."),
    _gain("BFSH_9_HAM0", 0.3, "1", "Swing: HAM braking excitation threshold for BFSH_9."),
    _gain("BFSH_10_PG", 2.0, "1/rad", "Late-swing knee hold, BFSH." + _WIDE_FOR_OSIMRL, lower=-0.5),
    # --- ankle --------------------------------------------------------------------------------------
    _gain("GAS_2_FG", 1.2, "1", "Stance positive force feedback, GAS (per normalized GAS force)."),
    _gain("SOL_1_FG", 1.2, "1", "Stance positive force feedback, SOL (per normalized SOL force)."),
    _gain("TA_5_PG", 2.0, "1/rad", "TA excitation on ankle plantarflexion beyond ankle_tgt."),
    _gain("TA_5_G_SOL", 0.5, "1", "Stance: TA inhibition per unit of SOL's force-feedback excitation."),
)

CONTROL_PARAMS = ParamTable(_SPECS)
"""The 37 controller parameters (normalized), osim-rl ``cp_keys[:37]`` order."""

N_CONTROL_PARAMS = len(CONTROL_PARAMS)

STANCE_BIAS_PARAMS = ParamTable(
    [
        ParamSpec(
            name=f"{muscle}_0_ST",
            nominal=0.1,
            lower=0.0,
            upper=0.5,
            unit="1",
            doc=f"Stance pre-stimulation of {muscle} (excitation added in stance, gated like its force "
            "feedback): lets positive force feedback start from a loaded muscle (option stance_bias).",
        )
        for muscle in ("VAS", "SOL", "GAS")
    ]
)
"""Extra searched parameters of the ``stance_bias`` controller option, appended after the 37."""


TA_STANCE_PARAMS = ParamTable(
    [
        ParamSpec(
            name="TA_5_ST",
            nominal=1.0,
            lower=0.0,
            upper=2.0,
            unit="1",
            doc="Fraction of tibialis anterior's ankle servo (TA_5_PG) that acts in stance (option "
            "ta_stance): 1 = the paper's law; < 1 lets the calf push off without TA holding the foot up.",
        )
    ]
)
"""Extra searched parameter of the ``ta_stance`` controller option, appended after the others."""


TA_LATE_SWING_PARAMS = ParamTable(
    [
        ParamSpec(
            name="TA_10_OFF",
            nominal=0.0,
            lower=0.0,
            upper=3.0,
            scale=10.0 * _DEG,
            unit="rad",
            doc="Late swing (the hold phase, M10): tibialis anterior's servo target moved this far toward "
            "plantarflexion from ankle_tgt (option ta_late_swing). 0 = the paper's law; the swing foot is "
            "held up for toe clearance and lowered before it lands. Physical = p*10 deg; bounds 0..30 deg.",
        )
    ]
)
"""Extra searched parameter of the ``ta_late_swing`` controller option, appended after the others."""


def _drive(name: str, doc: str) -> ParamSpec:
    """An excitation an option adds in one phase (0..1); nominal 0, so the option at nominal is the paper's
    law bit for bit."""
    doc = f"{doc} 0 = the paper's law."
    return ParamSpec(name=name, nominal=0.0, lower=0.0, upper=1.0, unit="1", doc=doc)


GAS_PRESWING_PARAMS = ParamTable(
    [
        _drive(
            "GAS_0_PS",
            "Excitation added to the trailing leg's gastrocnemius in swing initiation (double support, "
            "the law's pre-swing; option gas_preswing): the calf's push-off, which its force feedback alone "
            "lets fade as the leg unloads.",
        )
    ]
)
"""Extra searched parameter of the ``gas_preswing`` controller option, appended after the others."""

LATE_STANCE_PARAMS = ParamTable(
    [
        _angle(
            "LS_ANGLE",
            scale_deg=10.0,
            offset_deg=0.0,
            lower=0.0,
            upper=3.0,
            doc="Late stance (option late_stance) begins when the stance leg (hip-ankle line, world frame) "
            "is this far behind the vertical: SCONE's LateStance state, the calf's push-off phase.",
        ),
        _drive("SOL_0_LS", "Excitation added to the soleus in late single stance (late_stance)."),
        _drive("GAS_0_LS", "Excitation added to the gastrocnemius in late single stance (late_stance)."),
    ]
)
"""Extra searched parameters of the ``late_stance`` controller option, appended after the others."""

TRUNK_LIMIT_PARAMS = ParamTable(
    [
        _angle(
            "TRUNK_LIM",
            scale_deg=10.0,
            offset_deg=0.0,
            lower=0.2,
            upper=3.0,
            doc="Largest trunk-pitch error the stance hip's trunk servo (HFL_3, GLU_3) acts on (option "
            "trunk_limit): a target the trunk never reaches otherwise keeps the stance iliopsoas on from "
            "mid-stance into swing (docs/optimizer.md, session 21).",
        )
    ]
)
"""Extra searched parameter of the ``trunk_limit`` controller option, appended after the others."""

STANCE_EXTENSORS_PARAMS = ParamTable(
    [
        ParamSpec(
            name=name,
            nominal=0.0,
            lower=0.0,
            upper=2.0,
            unit="1/Fmax",
            doc=f"{doc} (option stance_extensors; Song & Geyer 2015, absent from osim-rl's 2D law); 0 = the "
            "paper's law.",
        )
        for name, doc in (
            ("GLU_1_FG", "Stance positive force feedback of glut_max (M1, the compliant leg: hip extension)"),
            ("HAM_2_FG", "Stance positive force feedback of the hamstrings (M2, no knee overextension)"),
        )
    ]
)
"""Extra searched parameters of the ``stance_extensors`` controller option, appended after the others."""

SWING_RF_PARAMS = ParamTable(
    [
        ParamSpec(
            name="RF_SW_PG",
            nominal=0.0,
            lower=0.0,
            upper=5.0,
            unit="1/rad",
            doc="RF excitation in swing per radian of knee flexion beyond RF_SW_ANGLE (option swing_rf): "
            "the biarticular knee extensor checks the swing knee while it flexes the hip, so the foot still "
            "clears (a knee extensor alone stops the knee and trips, docs/optimizer.md session 25); 0 = the "
            "paper's law.",
        ),
        _angle(
            "RF_SW_ANGLE",
            scale_deg=10.0,
            offset_deg=50.0,
            lower=-2.0,
            upper=2.0,
            doc="Knee flexion in swing beyond which RF_SW_PG acts (option swing_rf).",
        ),
    ]
)
"""Extra searched parameters of the ``swing_rf`` controller option, appended after the others."""

HAM_HOLD_PARAMS = ParamTable(
    [
        ParamSpec(
            name="HAM_9_HOLD",
            nominal=1.0,
            lower=0.0,
            upper=1.0,
            unit="1",
            doc="Share of the hamstrings' swing-leg brake (HAM_9_PG) that acts once the leg retracts, in the "
            "hold phase (option ham_hold): the brake is a knee flexor too and holds the landing knee flexed "
            "(docs/optimizer.md session 28); 1 = the paper's law.",
        )
    ]
)
"""Extra searched parameter of the ``ham_hold`` controller option, appended after the others."""

SWING_HIP_PARAMS = ParamTable(
    [
        ParamSpec(
            name="HIP_6_SHARE",
            nominal=0.0,
            lower=0.0,
            upper=0.5,
            unit="1",
            doc="Share of the hip-angle error (to the hold phase's hip target) in the swing leg's "
            "placement servo, HFL_6/GLU_6, the rest being the paper's leg-angle error (option swing_hip): "
            "the leg angle reads half the knee's flexion, so a leg that reaches its target with the knee "
            "still flexed has the thigh past the target (docs/optimizer.md session 29); 0 = the paper's law.",
        )
    ]
)
"""Extra searched parameter of the ``swing_hip`` controller option, appended after the others."""

#: the controller options that add searched parameters, in the order their parameters are appended
CONTROLLER_OPTIONS: dict[str, ParamTable] = {
    "stance_bias": STANCE_BIAS_PARAMS,
    "ta_stance": TA_STANCE_PARAMS,
    "ta_late_swing": TA_LATE_SWING_PARAMS,
    "gas_preswing": GAS_PRESWING_PARAMS,
    "late_stance": LATE_STANCE_PARAMS,
    "trunk_limit": TRUNK_LIMIT_PARAMS,
    "stance_extensors": STANCE_EXTENSORS_PARAMS,
    "swing_rf": SWING_RF_PARAMS,
    "ham_hold": HAM_HOLD_PARAMS,
    "swing_hip": SWING_HIP_PARAMS,
}


def controller_params(**options: bool) -> ParamTable:
    """The searched controller table of a controller configuration (keyword flags named as in
    :data:`CONTROLLER_OPTIONS`, each False when left out): the 37, then each option's parameters
    (:data:`CONTROLLER_OPTIONS` order) where that option is on."""
    unknown = sorted(set(options) - set(CONTROLLER_OPTIONS))
    if unknown:
        raise TypeError(f"controller_params: unknown controller option(s) {unknown}")
    if not any(options.values()):
        return CONTROL_PARAMS
    specs = CONTROL_PARAMS.specs
    for option, table in CONTROLLER_OPTIONS.items():
        specs += table.specs if options.get(option) else ()
    return ParamTable(specs)


def controller_options(options: object) -> dict[str, bool]:
    """The parameter-adding option flags of a scenario's ``[controller]`` section (anything with them as
    attributes), as keyword arguments of :func:`controller_params` and :class:`ReflexController`."""
    return {name: bool(getattr(options, name)) for name in CONTROLLER_OPTIONS}


def controller_table(options: object) -> ParamTable:
    """The table of a scenario's ``[controller]`` section: one place that knows which options add
    parameters."""
    return controller_params(**controller_options(options))


def controller_params_of_size(n_values: int) -> ParamTable:
    """The controller table that has ``n_values`` parameters, where only one configuration has that
    length (37 is always the paper's; 38 is ``ta_stance``, ``ta_late_swing``, ``gas_preswing``,
    ``trunk_limit``, ``ham_hold`` or ``swing_hip``, 39 ``stance_extensors``, ``swing_rf`` or two of those
    six, and 40 ``stance_bias``, ``late_stance``, three of the six or a two-parameter option with one, so such
    a vector needs its scenario to say which: :func:`controller_params` of that scenario's options)."""
    matches = [
        table
        for flags in itertools.product((False, True), repeat=len(CONTROLLER_OPTIONS))
        if len(table := controller_params(**dict(zip(CONTROLLER_OPTIONS, flags, strict=True)))) == n_values
    ]
    if not matches:
        raise ValueError(f"params: {n_values} controller values match no controller configuration")
    if len(matches) > 1:
        raise ValueError(
            f"params: {n_values} controller values fit {len(matches)} controller configurations; "
            "the scenario's controller options must say which"
        )
    return matches[0]
