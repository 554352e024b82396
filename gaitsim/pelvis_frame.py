"""The model's pelvis frame and the clinical (ASIS–PSIS) pelvis frame: one offset, defined here only.

The gait9dof18musc pelvis is the Delp et al. (1990) / gait2392 pelvis (same frame: the hip joint sits
at (−0.0707, −0.0661, ±0.0835) m in both). Its x axis (forward) is not the clinical pelvis axis:
Plug-in Gait and gaitsim's marker method measure pelvic tilt as the angle by which the mid-ASIS lies
below the mid-PSIS / sacral marker (anterior +). OpenSim's generic gait2354 / gait2392 scale marker set
(opensim-models ``Pipelines/Gait23{54,92}_Simbody/gait23{54,92}_Scale_MarkerSet.xml``) places, in the
pelvis frame (m; x forward, y up, z right):

* ``R.ASIS`` (0.020, 0.030, +0.128), ``L.ASIS`` (0.020, 0.030, −0.128) -> mid-ASIS (0.020, 0.030);
* ``V.Sacral`` (−0.160, 0.040, 0.000) — the Plug-in Gait ``SACR`` landmark (mid-PSIS).

So with the model pelvis level (OpenSim ``pelvis_tilt`` = 0) the mid-ASIS lies 0.010 m below the
sacrum over 0.180 m: the clinical pelvis is tilted anteriorly by atan(0.010 / 0.180) = 3.18° relative
to the model's pelvis frame (:data:`CLINICAL_TILT_OFFSET_DEG`).

Sagittal angles about the lateral axis, each segment's angle in the lab (deg, the OpenSim sense:
+ rotates forward toward up, i.e. posterior pelvic tilt / thigh swinging forward):

* clinical pelvis angle = model pelvis angle − offset, so
  **clinical anterior tilt = model anterior tilt (= −pelvis_tilt) + offset**;
* hip flexion is the thigh relative to the pelvis frame: thigh − clinical pelvis =
  thigh − (model pelvis − offset), so **clinical hip flexion = model hip_flexion + offset**;
* knee and ankle are relative to the thigh and shank: unchanged.

Example: model pelvis_tilt = 0°, hip_flexion = 0° (thigh parallel to the model's pelvis y axis):
clinical tilt 3.18° anterior, hip 3.18° flexed. Subject01 (gait10dof18musc, scaled markers) gives
2.38° from its own ASIS/V.Sacral positions; the generic set's value is used for every model of the
family.
"""

from __future__ import annotations

import math

import numpy as np

#: mid-ASIS and V.Sacral in the Delp 1990 / gait2392 pelvis frame (m; x forward, y up), from the
#: generic gait2354/gait2392 scale marker set (R.ASIS/L.ASIS, V.Sacral).
MID_ASIS_M = (0.020, 0.030)
SACRUM_M = (-0.160, 0.040)

#: deg: anterior tilt of the clinical (ASIS–sacrum) pelvis frame relative to the model's pelvis frame.
CLINICAL_TILT_OFFSET_DEG: float = math.degrees(
    math.atan2(SACRUM_M[1] - MID_ASIS_M[1], MID_ASIS_M[0] - SACRUM_M[0])
)

#: OpenSim model families with the Delp 1990 / gait2392 pelvis (keys of gaitsim.io.opensim.FAMILIES).
DELP_PELVIS_FAMILIES = ("gait9dof18musc", "gait10dof18musc", "gait14dof22musc", "gait2354", "gait2392")


def clinical_pelvis_tilt(model_anterior_tilt_deg: np.ndarray) -> np.ndarray:
    """Clinical anterior pelvic tilt (deg, anterior +) from the model's (deg, anterior + = −pelvis_tilt)."""
    return np.asarray(model_anterior_tilt_deg, dtype=float) + CLINICAL_TILT_OFFSET_DEG


def clinical_hip_flexion(model_hip_flexion_deg: np.ndarray) -> np.ndarray:
    """Clinical hip flexion (deg, flexion +: thigh relative to the clinical pelvis) from hip_flexion (deg)."""
    return np.asarray(model_hip_flexion_deg, dtype=float) + CLINICAL_TILT_OFFSET_DEG
