"""The paper's 12 initial-state parameters and how they become a MuJoCo state.

The 12 values follow osim-rl's ``INIT_POSE`` order and signs (so osim-rl's published pose is a valid
start): forward speed, rightward speed, pelvis height, trunk lean, then per side (right, left) hip
adduction, hip flexion, knee extension, ankle flexion. Mapping onto OpenSim coordinates, as osim-rl does:
``pelvis_tilt = -trunk_lean``, ``hip_flexion = -hip_flex``, ``knee_angle = knee_extend``,
``ankle_angle = -ankle_flex``.

Accepted but without effect in 2D: rightward speed and hip adduction. The pelvis height is also
accepted and not used: the model is always placed with its lowest contact sphere on the ground, because
a free height either drops the model from centimetres up or sinks the feet into the floor (FINDINGS:
osim-rl's 0.9023 m leaves these feet 2.3-2.5 cm in the air).
"""

from __future__ import annotations

import math

import numpy as np

from gaitsim.params import ParamSpec, ParamTable

_DEG = math.pi / 180.0

#: Bounds are the sagittal ranges of walking itself (hip -20..40 deg flexion, knee 0..50 deg flexion,
#: ankle -20..15 deg dorsiflexion, trunk -5..20 deg forward, 0.5..2 m/s): a random start is then a
#: random instant of some gait, not a pose no walk passes through (FINDINGS: too wide a start
#: distribution and nothing survives a step).
INIT_STATE_PARAMS = ParamTable(
    [
        ParamSpec("forward_speed", 1.2, 0.5, 2.0, unit="m/s", doc="pelvis forward velocity"),
        ParamSpec("rightward_speed", 0.0, -0.5, 0.5, unit="m/s", doc="no effect in 2D"),
        ParamSpec("pelvis_height", 0.94, 0.8, 1.0, unit="m", doc="no effect: model placed on the ground"),
        ParamSpec("trunk_lean", 5 * _DEG, -5 * _DEG, 20 * _DEG, unit="rad", doc="+ forward"),
        ParamSpec("r_hip_adduct", 0.0, -0.2, 0.2, unit="rad", doc="no effect in 2D"),
        ParamSpec("r_hip_flex", -20 * _DEG, -40 * _DEG, 20 * _DEG, unit="rad", doc="hip_flexion = -value"),
        ParamSpec("r_knee_extend", -10 * _DEG, -50 * _DEG, 0.0, unit="rad", doc="knee_angle = value"),
        ParamSpec("r_ankle_flex", 0.0, -15 * _DEG, 20 * _DEG, unit="rad", doc="ankle_angle = -value"),
        ParamSpec("l_hip_adduct", 0.0, -0.2, 0.2, unit="rad", doc="no effect in 2D"),
        ParamSpec("l_hip_flex", 10 * _DEG, -40 * _DEG, 20 * _DEG, unit="rad", doc="hip_flexion = -value"),
        ParamSpec("l_knee_extend", -30 * _DEG, -50 * _DEG, 0.0, unit="rad", doc="knee_angle = value"),
        ParamSpec("l_ankle_flex", 0.0, -15 * _DEG, 20 * _DEG, unit="rad", doc="ankle_angle = -value"),
    ]
)


def coordinates_from_init_state(init: np.ndarray) -> tuple[dict[str, float], dict[str, float]]:
    """12 initial-state values -> (OpenSim coordinate values, coordinate speeds), pelvis_ty excluded.

    ``pelvis_ty`` is left out on purpose: :class:`gaitsim.simulation.episode.Episode` sets it so the
    feet touch the ground.
    """
    v = np.asarray(init, dtype=float)
    if v.shape != (len(INIT_STATE_PARAMS),):
        raise ValueError(f"expected {len(INIT_STATE_PARAMS)} initial-state values, got shape {v.shape}")
    q = {
        "pelvis_tx": 0.0,
        "pelvis_tilt": -v[3],
        "hip_flexion_r": -v[5],
        "knee_angle_r": v[6],
        "ankle_angle_r": -v[7],
        "hip_flexion_l": -v[9],
        "knee_angle_l": v[10],
        "ankle_angle_l": -v[11],
    }
    qd = {"pelvis_tx": v[0]}
    return q, qd
