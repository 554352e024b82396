"""Marker-based sagittal angles: known postures built marker by marker, recovered for both marker sets,
any walking direction and either vertical lab axis."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gaitsim.io.markers import hip_centres, marker_angles, recognized_marker_set

FRAMES = 40
THIGH, SHANK = 0.42, 0.41
#: A foot-flat stance posture and a swing posture (clinical angles, deg).
STANCE = {"tilt": 8.0, "hip": 20.0, "knee": 5.0, "ankle": -7.0}
SWING = {"tilt": 8.0, "hip": 30.0, "knee": 60.0, "ankle": -5.0}


def _posture_markers(
    stance: dict, swing: dict, lab: np.ndarray, *, clearance: float = 0.05
) -> tuple[dict, dict]:
    """Plug-in Gait markers for the right leg: frames < 20 in `stance` (foot flat), the rest in `swing`.

    Postures are clinical angles (deg): tilt, hip, knee, ankle. ``lab`` (3, 3) maps (forward, up,
    lateral-right) to lab coordinates. Returns (markers, expected angles per frame). The body rises
    in swing (0.12 m, or more) so that the swing foot's heel and toe are at least ``clearance`` above
    the flat stance foot's, as in walking: a swing foot as low as the stance foot is not a swing.
    """
    markers, expected = _posture_markers_lifted(stance, swing, lab, lift=0.0)
    up, half = lab[1], FRAMES // 2
    heel, toe = markers["RHEE"] @ up, markers["RTOE"] @ up
    gap = min(heel[half:].min() - heel[:half].max(), toe[half:].min() - toe[:half].max())
    return _posture_markers_lifted(stance, swing, lab, lift=max(0.12, clearance - gap))


def _posture_markers_lifted(stance: dict, swing: dict, lab: np.ndarray, *, lift: float) -> tuple[dict, dict]:
    """:func:`_posture_markers` with the body raised by ``lift`` (m) in the swing frames."""
    fwd, up, right = lab
    markers = {
        k: np.zeros((FRAMES, 3)) for k in ("RASI", "LASI", "RPSI", "LPSI", "RKNE", "RANK", "RHEE", "RTOE")
    }
    expected = {k: np.zeros(FRAMES) for k in ("pelvis_tilt", "hip_r", "knee_r", "ankle_r")}

    def at(x, y, z=0.0):
        return x * fwd + y * up + z * right

    for i in range(FRAMES):
        pose = stance if i < FRAMES // 2 else swing
        tilt = np.radians(pose["tilt"])
        x0, y0 = 0.03 * i, 0.95 + (0.0 if i < FRAMES // 2 else lift)
        markers["RASI"][i] = at(x0, y0, 0.12)
        markers["LASI"][i] = at(x0, y0, -0.12)
        back = (x0 - 0.16 * np.cos(tilt), y0 + 0.16 * np.sin(tilt))
        markers["RPSI"][i] = at(*back, 0.05)
        markers["LPSI"][i] = at(*back, -0.05)
        expected["pelvis_tilt"][i] = pose["tilt"]
    hip = hip_centres(markers)["r"]
    for i in range(FRAMES):
        pose = stance if i < FRAMES // 2 else swing
        h = np.array([hip[i] @ fwd, hip[i] @ up])
        thigh = np.radians(pose["hip"] - pose["tilt"])
        shank = thigh - np.radians(pose["knee"])
        pitch = np.radians(pose["ankle"]) + shank
        knee = h + THIGH * np.array([np.sin(thigh), -np.cos(thigh)])
        ankle = knee + SHANK * np.array([np.sin(shank), -np.cos(shank)])
        sole = np.array([np.cos(pitch), np.sin(pitch)])
        heel = ankle - 0.05 * sole + 0.04 * np.array([np.sin(pitch), -np.cos(pitch)])
        markers["RKNE"][i] = at(*knee, 0.15)
        markers["RANK"][i] = at(*ankle, 0.14)
        markers["RHEE"][i] = at(*heel, 0.10)
        markers["RTOE"][i] = at(*(heel + 0.20 * sole), 0.10)
        expected["hip_r"][i], expected["knee_r"][i], expected["ankle_r"][i] = (
            pose["hip"],
            pose["knee"],
            pose["ankle"],
        )
    return markers, expected


LABS = {
    "x forward, z up": np.eye(3)[[0, 2, 1]] * np.array([[1], [1], [-1]]),
    "-x forward, z up": np.array([[-1.0, 0, 0], [0, 0, 1], [0, 1, 0]]),
    "y forward, z up": np.array([[0, 1.0, 0], [0, 0, 1], [1, 0, 0]]),
    "x forward, y up": np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 1]]),
}


@settings(max_examples=40, deadline=None)
@given(
    lab=st.sampled_from(sorted(LABS)),
    tilt=st.floats(-5, 20),
    stance_hip=st.floats(-15, 35),
    stance_knee=st.floats(0, 20),
    swing_hip=st.floats(0, 50),
    swing_knee=st.floats(30, 70),
    swing_ankle=st.floats(-25, 15),
)
def test_known_postures_are_recovered(lab, tilt, stance_hip, stance_knee, swing_hip, swing_knee, swing_ankle):
    # stance: foot flat on the ground (pitch 0), so ankle = -shank angle
    stance_shank = stance_hip - tilt - stance_knee
    stance = {"tilt": tilt, "hip": stance_hip, "knee": stance_knee, "ankle": -stance_shank}
    swing = {"tilt": tilt, "hip": swing_hip, "knee": swing_knee, "ankle": swing_ankle}
    markers, expected = _posture_markers(stance, swing, LABS[lab])
    angles = marker_angles(markers)
    assert recognized_marker_set(markers) == "Plug-in Gait"
    for key, values in expected.items():
        assert np.allclose(angles[key], values, atol=1e-6), key


def test_isb_names_give_the_same_angles_as_plug_in_gait_names():
    markers, expected = _posture_markers(STANCE, SWING, LABS["x forward, z up"])
    isb_names = {
        "RASI": "R_IAS",
        "LASI": "L_IAS",
        "RPSI": "R_IPS",
        "LPSI": "L_IPS",
        "RKNE": "R_FLE",
        "RANK": "R_FAL",
        "RHEE": "R_FCC",
        "RTOE": "R_FM2",
    }
    isb = {isb_names[k]: v for k, v in markers.items()}
    assert recognized_marker_set(isb) == "ISB"
    angles = marker_angles(isb)
    for key, values in expected.items():
        assert np.allclose(angles[key], values, atol=1e-6), key


def test_medial_markers_are_averaged_with_the_lateral_ones():
    markers, expected = _posture_markers(STANCE, SWING, LABS["x forward, z up"])
    right = LABS["x forward, z up"][2]
    # ISB lateral and medial epicondyles 5 cm either side of the knee centre, but the lateral one 1 cm high
    markers["R_FLE"] = markers.pop("RKNE") + 0.05 * right + np.array([0, 0, 0.01])
    markers["R_FME"] = markers["R_FLE"] - 0.10 * right - np.array([0, 0, 0.02])
    angles = marker_angles(markers)
    assert np.allclose(angles["knee_r"], expected["knee_r"], atol=1e-6)


def test_treadmill_walk_uses_the_way_the_pelvis_faces():
    markers, expected = _posture_markers(STANCE, SWING, LABS["-x forward, z up"])
    fwd = LABS["-x forward, z up"][0]
    in_place = {k: v - (0.03 * np.arange(FRAMES))[:, None] * fwd for k, v in markers.items()}  # no travel
    angles = marker_angles(in_place)
    for key, values in expected.items():
        assert np.allclose(angles[key], values, atol=1e-6), key


def test_no_pelvis_markers_gives_no_angles():
    markers, _ = _posture_markers(STANCE, SWING, LABS["x forward, z up"])
    assert marker_angles({k: v for k, v in markers.items() if "ASI" not in k and "PSI" not in k}) == {}


@pytest.mark.parametrize("missing", ["RHEE", "RTOE"])
def test_missing_foot_marker_drops_only_the_ankle(missing):
    markers, expected = _posture_markers(STANCE, STANCE, LABS["x forward, z up"])
    del markers[missing]
    angles = marker_angles(markers)
    assert "ankle_r" not in angles
    assert np.allclose(angles["knee_r"], expected["knee_r"], atol=1e-6)
