"""Clinical pelvis frame (issue 12.9): tilt and hip from the ASIS / sacrum geometry of a posed model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitsim.io.opensim import read_storage
from gaitsim.results import COORDINATE_NAMES
from gaitsim.simulation.trajectory import Trajectory

#: gait2354/gait2392 scale marker set, pelvis frame (m; x forward, y up): mid of R.ASIS/L.ASIS, V.Sacral
ASIS = np.array([0.020, 0.030])
SACRUM = np.array([-0.160, 0.040])
KNEE_IN_FEMUR = np.array([0.0, -0.40])  # m, the knee straight below the hip in the femur frame


def _rotate(p: np.ndarray, deg: float) -> np.ndarray:
    """Rotation about the lateral axis, OpenSim sense (+ turns x toward y)."""
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([c * p[0] - s * p[1], s * p[0] + c * p[1]])


def _trajectory(pelvis_tilt_deg: float, hip_deg: float) -> Trajectory:
    q = np.zeros((1, len(COORDINATE_NAMES)))
    i = {n: k for k, n in enumerate(COORDINATE_NAMES)}
    q[0, i["pelvis_tilt"]] = math.radians(pelvis_tilt_deg)
    q[0, i["hip_flexion_r"]] = math.radians(hip_deg)
    z = np.zeros((1, 18))
    return Trajectory(np.zeros(1), q, np.zeros_like(q), np.zeros((1, 2, 2)), z, z, z)


@pytest.mark.parametrize(("tilt", "hip"), [(0.0, 0.0), (-10.0, 20.0), (5.0, -15.0)])
def test_clinical_tilt_and_hip_are_measured_from_asis_and_sacrum(tilt, hip):
    """Pose the pelvis markers and the thigh by hand; measure as Plug-in Gait / the marker method does."""
    asis, sacrum = _rotate(ASIS, tilt), _rotate(SACRUM, tilt)
    # clinical tilt: the angle by which mid-ASIS lies below the sacrum (anterior +)
    clinical_tilt = math.degrees(math.atan2(sacrum[1] - asis[1], asis[0] - sacrum[0]))
    knee = _rotate(KNEE_IN_FEMUR, tilt + hip)  # femur angle in the lab = pelvis + hip_flexion
    thigh = math.degrees(math.atan2(knee[0], -knee[1]))  # from straight down, forward +
    clinical_hip = thigh + clinical_tilt  # docs/io.md marker method: hip = thigh + pelvis tilt
    angles = _trajectory(tilt, hip).clinical_angles()
    assert angles["pelvis_tilt"][0] == pytest.approx(clinical_tilt, abs=1e-9)
    assert angles["hip_r"][0] == pytest.approx(clinical_hip, abs=1e-9)
    # both are the OpenSim values moved by atan(0.010 / 0.180) = 3.1798 deg (anterior, flexion)
    assert angles["pelvis_tilt"][0] == pytest.approx(-tilt + 3.1798301, abs=1e-6)
    assert angles["hip_r"][0] == pytest.approx(hip + 3.1798301, abs=1e-6)
    assert angles["knee_r"][0] == 0.0  # knee and ankle do not depend on the pelvis frame


def test_results_file_and_its_mot_export_read_as_the_same_clinical_angles(tmp_path):
    """One definition: a gait9dof18musc .mot read back gets the offset the results file got."""
    import synthetic_walk as walk

    from gaitsim.io import read_trial
    from gaitsim.io.export import export_results

    sim = walk.write(tmp_path / "walk.h5")
    mot = export_results(sim, "mot", tmp_path / "walk.mot")
    a, b = read_trial(sim), read_trial(mot)
    for key in ("pelvis_tilt", "hip_r", "hip_l", "knee_r", "ankle_l"):
        assert np.allclose(a.angles[key], b.angles[key], atol=1e-6), key
    # the .mot itself keeps the model frame (raw OpenSim coordinates)
    raw = read_storage(mot).column("pelvis_tilt")
    assert np.allclose(b.angles["pelvis_tilt"], -raw + 3.1798301, atol=1e-6)
