"""Names shared by every part of gaitsim: muscles in actuator order and the model's coordinates."""

from __future__ import annotations

#: Muscles of one leg, in actuator order; the paper's abbreviation follows each name.
LEG_MUSCLES: tuple[tuple[str, str], ...] = (
    ("iliopsoas", "ILPSO"),
    ("glut_max", "GMAX"),
    ("hamstrings", "HAM"),
    ("rect_fem", "RF"),
    ("vasti", "VAS"),
    ("bifemsh", "BFSH"),
    ("gastroc", "GAS"),
    ("soleus", "SOL"),
    ("tib_ant", "TA"),
)

#: MuJoCo actuator order: the right leg's nine muscles, then the left leg's.
MUSCLE_NAMES: tuple[str, ...] = tuple(f"{m}_{side}" for side in ("r", "l") for m, _ in LEG_MUSCLES)

#: Alternative abbreviations accepted by :func:`gaitsim.model.parse_weakness` (both legs).
PAPER_ABBREVIATIONS: dict[str, str] = {
    **{abbr: muscle for muscle, abbr in LEG_MUSCLES},
    # Song & Geyer's reflex controller calls them hip flexors and glutei.
    "HFL": "iliopsoas",
    "GLU": "glut_max",
}

#: MuJoCo joint names = OpenSim coordinate names; qpos holds OpenSim values (m, rad, OpenSim signs).
COORDINATES: tuple[str, ...] = (
    "pelvis_tx",
    "pelvis_ty",
    "pelvis_tilt",
    "hip_flexion_r",
    "knee_angle_r",
    "ankle_angle_r",
    "hip_flexion_l",
    "knee_angle_l",
    "ankle_angle_l",
)

SIDES: tuple[str, ...] = ("r", "l")
