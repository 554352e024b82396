"""OpenSim .mot/.sto: OpenSim signs converted to clinical ones, inDegrees honoured, GRF per foot."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from gaitsim.analysis.events import grf_events, kinematic_events
from gaitsim.io import read_trial
from gaitsim.io.opensim import muscle_key, read_storage, write_storage

OPENSIM = Path(__file__).parent / "data" / "opensim"


def test_ik_coordinates_become_clinical_angles():
    trial = read_trial(OPENSIM / "subject01_walk_IK.mot")
    # first row read by hand: pelvis_tilt 10.33, hip_flexion_r -29.11, knee_angle_r -5.1286,
    # ankle_angle_r 12.815; pelvis tilt and hip in the clinical (ASIS-sacrum) frame, 3.17983 deg
    # = atan((0.040 - 0.030) / (0.020 + 0.160)) from gait2392's mid-ASIS and V.Sacral markers
    assert trial.angles["pelvis_tilt"][0] == pytest.approx(-10.32995988 + 3.17983012)
    assert trial.angles["hip_r"][0] == pytest.approx(-29.10815989 + 3.17983012)
    assert trial.angles["knee_r"][0] == pytest.approx(5.12860733)
    assert trial.angles["ankle_r"][0] == pytest.approx(12.81530059)
    assert trial.rate == pytest.approx(60.0)
    assert trial.angles["knee_r"].max() == pytest.approx(69.4, abs=0.1)  # swing flexion positive


def test_in_degrees_no_is_converted(tmp_path):
    path = tmp_path / "rad.mot"
    data = np.array([[0.0, -0.5, 0.2], [0.01, -0.6, 0.3]])
    write_storage(path, "Coordinates", ["time", "knee_angle_r", "pelvis_tx"], data, in_degrees=False)
    trial = read_trial(path)
    assert np.allclose(trial.angles["knee_r"], np.degrees([0.5, 0.6]))
    assert trial.pelvis_x == pytest.approx([0.2, 0.3])  # translations stay in metres


def test_grf_file_gives_right_and_left_feet():
    trial = read_trial(OPENSIM / "subject01_walk_grf.mot")
    assert set(trial.grf) == {"right", "left"}
    # first row read by hand: ground_force_vx 101.51, vy 745.47 (right); 1_ground_force_vy 20.49 (left)
    assert trial.grf["right"][0] == pytest.approx([101.5119767, 745.4661142])
    assert trial.grf["left"][0, 1] == pytest.approx(20.49185173)
    assert trial.grf_time.size == 1501


def test_kinematic_events_from_ik_agree_with_force_events_of_the_same_walk():
    """Two files of one walk: the angle rule on IK vs the GRF threshold on the force file."""
    ik = read_trial(OPENSIM / "subject01_walk_IK.mot")
    grf = read_trial(OPENSIM / "subject01_walk_grf.mot")
    for side in ("r", "l"):
        from_angles = kinematic_events(ik, side)
        from_force = grf_events(grf, side, 20.0)
        assert from_angles.strikes.size == from_force.strikes.size == 2
        assert np.allclose(from_angles.strikes, from_force.strikes, atol=0.04)
        # foot off from the ankle comes early by a few % of the cycle (documented)
        late = from_force.offs - from_angles.offs
        assert np.all(np.abs(late) < 0.025)  # s; foot off from the model's toe: measured -2 and -8 ms


def test_unrecognized_columns_are_a_warning_not_a_crash():
    trial = read_trial(OPENSIM / "subject01_walk_ID.sto")
    assert trial.angles == {} and trial.grf == {}
    assert "no recognized columns" in trial.meta["warnings"][0]


@pytest.mark.parametrize(
    ("name", "expected"),
    [
        ("soleus_r", ("SOL", "r")),
        ("tib_ant_l", ("TA", "l")),
        ("GAS_r", ("GAS", "r")),
        ("/forceset/vasti_l/activation", ("VAS", "l")),
        ("lumbar", None),
        ("knee_angle_r", None),
    ],
)
def test_muscle_columns_map_to_paper_abbreviations(name, expected):
    assert muscle_key(name) == expected


@settings(max_examples=30, deadline=None)
@given(
    values=arrays(
        np.float64,
        st.tuples(st.integers(2, 30), st.integers(1, 5)),
        elements=st.floats(-1e4, 1e4, allow_nan=False),
    )
)
def test_storage_round_trip_keeps_every_value(tmp_path_factory, values):
    path = tmp_path_factory.mktemp("sto") / "x.sto"
    time = np.arange(values.shape[0]) * 0.01
    labels = ["time"] + [f"c{i}" for i in range(values.shape[1])]
    write_storage(path, "Test", labels, np.column_stack([time, values]), in_degrees=False)
    back = read_storage(path)
    assert back.labels == labels
    assert np.allclose(back.data[:, 1:], values, rtol=1e-9, atol=1e-12)


# Rajagopal-convention files are made by tests/data/opensim/make_rajagopal_files.py from
# subject01_walk_IK.mot (knee negated, knee_angle_*_beta added); first row read by hand from the
# original: knee_angle_r -5.1286 (gait10dof18musc, flexion negative) = 5.1286 deg of flexion.
@pytest.mark.parametrize(
    ("name", "basis"),
    [
        ("rajagopal_walk_IK.mot", "knee_angle_*_beta (Rajagopal 2015 family)"),
        ("rajagopal_named_IK.mot", "model rajagopal_knee.osim: range"),
    ],
)
def test_knee_flexion_positive_models_are_read_with_their_own_sign(name, basis):
    trial = read_trial(OPENSIM / name)
    original = read_trial(OPENSIM / "subject01_walk_IK.mot")
    assert trial.angles["knee_r"][0] == pytest.approx(5.12860733)
    assert np.allclose(trial.angles["knee_l"], original.angles["knee_l"])
    assert trial.angles["knee_r"].max() == pytest.approx(69.4, abs=0.1)
    knee = next(c for c in trial.meta["conventions"] if c.coordinate == "knee_angle_r")
    assert knee.sign == 1.0 and basis in knee.basis and not knee.guessed
    assert trial.meta["warnings"] == []
    # another pelvis frame: no Delp-pelvis offset, so pelvis and hip are the file's values (sign only)
    assert trial.angles["pelvis_tilt"][0] == pytest.approx(-10.32995988)
    assert trial.angles["hip_r"][0] == pytest.approx(-29.10815989)


def test_knee_sign_guessed_from_the_values_is_a_warning():
    trial = read_trial(OPENSIM / "subject01_walk_IK.mot")  # no model named, gait10dof18musc names
    knee = next(c for c in trial.meta["conventions"] if c.coordinate == "knee_angle_r")
    assert knee.guessed and knee.sign == -1.0
    assert any("not stated by a model" in w for w in trial.meta["warnings"])


def test_model_that_contradicts_the_values_is_a_warning(tmp_path):
    st = read_storage(OPENSIM / "subject01_walk_IK.mot")
    path = tmp_path / "named.mot"
    write_storage(path, "Coordinates", st.labels, st.data, in_degrees=True, model="Rajagopal2015.osim")
    trial = read_trial(path)  # the header says Rajagopal (flexion +), the knee runs -68..1 deg
    assert trial.angles["knee_r"][0] == pytest.approx(-5.12860733)
    assert any("check that the file belongs to that model" in w for w in trial.meta["warnings"])


def test_knee_range_of_the_papers_model_file_means_flexion_negative():
    from gaitsim.io.opensim import model_hinge_signs

    # gait9dof18musc.osim: knee_angle_r <range>-2.0943951 0.17453293</range>
    assert model_hinge_signs(Path(__file__).parent / "data" / "models" / "gait9dof18musc.osim") == {
        "knee_angle_r": -1.0,
        "knee_angle_l": -1.0,
    }
