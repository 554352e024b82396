"""C3D reader on real lab files: events as stored, Plug-in Gait angles, marker angles, force plates."""

from __future__ import annotations

from pathlib import Path

import ezc3d
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gaitsim.analysis import gait_cycles
from gaitsim.io import read_trial
from gaitsim.io.c3d import read_events, strip_prefix
from gaitsim.io.c3d_check import load_c3d_guarded
from gaitsim.io.markers import marker_angles

C3D = Path(__file__).parent / "data" / "c3d"
GOOD = sorted(p.name for p in C3D.glob("*.c3d"))


@pytest.fixture(scope="module")
def pig():
    return read_trial(C3D / "PiG_Motion-FlatFoot-Full.c3d")


@pytest.mark.parametrize("name", GOOD)
def test_every_good_file_reads_with_its_own_rate_and_frame_count(name):
    raw = ezc3d.c3d(str(C3D / name))
    trial = read_trial(C3D / name)
    assert trial.rate == pytest.approx(float(raw["parameters"]["POINT"]["RATE"]["value"][0]))
    assert trial.time.size == raw["data"]["points"].shape[2]
    assert trial.kind == "c3d"


def test_absolute_event_times_are_moved_to_the_trial_clock(pig):
    # stored (EVENT:TIMES, seconds): right strikes 1.53 2.54 3.57 4.59; the trial starts at frame 148
    start = (148 - 1) / 100.0
    assert np.allclose(pig.events["foot_strike_r"], np.array([1.53, 2.54, 3.57, 4.59]) - start, atol=1e-6)
    assert np.allclose(pig.events["foot_off_l"], np.array([2.65, 3.66]) - start, atol=1e-6)


def test_flat_event_times_are_minutes_seconds_pairs():
    trial = read_trial(C3D / "FunctionalWalk.c3d")
    # TIMES comes back flat (22 values) for 11 events; left strikes 5.05, 6.1167, 7.1833 s;
    # first frame 480 at 120 Hz
    assert np.allclose(
        trial.events["foot_strike_l"], np.array([5.05, 6.116667, 7.183333]) - 479 / 120, atol=1e-4
    )
    assert sum(len(v) for v in trial.events.values()) == 11


def test_numbered_and_prefixed_event_labels_are_recognized():
    params = {
        "EVENT": {
            "LABELS": {"value": ["Foot Strike1", "Matt:Foot Off", "Foot Strike2", "Something else"]},
            "CONTEXTS": {"value": ["Right", "Right", "Right", "Left"]},
            "TIMES": {"value": np.array([[0.0, 0.0, 1.0, 0.0], [0.5, 1.1, 0.6, 0.9]])},
        }
    }
    events, warnings, vocabularies = read_events(params, first_frame=0, rate=100.0, duration=70.0)
    assert np.allclose(events["foot_strike_r"], [0.5, 60.6])  # 1 min 0.6 s
    assert np.allclose(events["foot_off_r"], [1.1])
    assert warnings == []
    assert vocabularies == ("Vicon Nexus (Foot Strike/Foot Off + context)",)
    assert strip_prefix("Matt:RKneeAngles") == "RKneeAngles"


def test_prefixed_point_labels_give_plug_in_gait_angles():
    trial = read_trial(C3D / "sub_labels.c3d")
    assert trial.meta["angle_source"] == "Plug-in Gait model outputs"
    assert {"hip_r", "knee_r", "ankle_r", "knee_l"} <= set(trial.angles)
    assert sum(len(v) for v in trial.events.values()) == 8


def test_plug_in_gait_knee_is_the_stored_x_component(pig):
    raw = ezc3d.c3d(str(C3D / "PiG_Motion-FlatFoot-Full.c3d"))
    labels = raw["parameters"]["POINT"]["LABELS"]["value"]
    stored = raw["data"]["points"][0, labels.index("RKneeAngles"), :]
    assert np.allclose(pig.angles["knee_r"], stored)
    assert np.nanmax(pig.angles["knee_r"]) == pytest.approx(54.28, abs=0.01)  # read by hand


def _markers(name: str) -> dict:
    from gaitsim.io.c3d import _points

    c = load_c3d_guarded(C3D / name)
    markers, _, _ = _points(c, c["parameters"])
    return markers


@pytest.mark.parametrize("name", ["PiG_Motion-FlatFoot-Full.c3d", "FunctionalWalk.c3d", "PlugInC3D.c3d"])
def test_marker_knee_agrees_with_the_files_own_plug_in_gait_knee(name):
    from_markers = marker_angles(_markers(name))
    stored = read_trial(C3D / name).angles
    for key in ("knee_r", "knee_l", "hip_r", "pelvis_tilt"):
        a, b = from_markers[key], stored[key]
        good = np.isfinite(a) & np.isfinite(b)
        r = np.corrcoef(a[good], b[good])[0, 1]
        assert r >= 0.95, (key, r)
        assert abs(np.mean(a[good] - b[good])) < 5.0, key  # no sign flip or gross offset


def test_marker_ankle_tracks_plug_in_gait_ankle():
    from_markers = marker_angles(_markers("PiG_Motion-FlatFoot-Full.c3d"))
    stored = read_trial(C3D / "PiG_Motion-FlatFoot-Full.c3d").angles
    for key in ("ankle_r", "ankle_l"):
        r = np.corrcoef(from_markers[key], stored[key])[0, 1]
        assert r >= 0.9, (key, r)


def test_file_without_model_outputs_gets_marker_angles_and_walks_toward_minus_x():
    trial = read_trial(C3D / "Gait.c3d")
    assert trial.meta["angle_source"].startswith("markers (Plug-in Gait")
    assert trial.pelvis_x[np.isfinite(trial.pelvis_x)].size > 100
    good = np.isfinite(trial.angles["knee_r"])
    assert 50 < np.max(trial.angles["knee_r"][good]) < 75  # swing-phase knee flexion
    assert -10 < np.min(trial.angles["knee_r"][good]) < 10  # near-extension in stance
    raw = ezc3d.c3d(str(C3D / "Gait.c3d"))
    rasi = raw["data"]["points"][0, raw["parameters"]["POINT"]["LABELS"]["value"].index("RASI"), :]
    rasi = rasi[np.isfinite(rasi)]
    assert rasi[-1] < rasi[0]  # it does walk toward -x, and the speed still comes out positive
    assert 1.2 < trial.speed < 1.7


def test_mass_and_height_come_from_processing(pig):
    assert pig.body_mass == pytest.approx(47.5)
    assert pig.height == pytest.approx(1.505)


def test_force_plates_give_per_foot_grf_matching_the_plate_peaks(pig):
    raw = ezc3d.c3d(str(C3D / "PiG_Motion-FlatFoot-Full.c3d"), extract_forceplat_data=True)
    plate_peaks = sorted(float(p["force"][2].max()) for p in raw["data"]["platform"])
    foot_peaks = sorted(float(np.nanmax(pig.grf[s][:, 1])) for s in ("right", "left"))
    assert np.allclose(foot_peaks, plate_peaks, atol=1.0)
    # each plate contact starts within two frames of a stored foot strike of the foot it was given to
    for side, key in (("right", "foot_strike_r"), ("left", "foot_strike_l")):
        loaded = np.flatnonzero(pig.grf[side][:, 1] > 20.0)
        onset = pig.grf_time[loaded[0]]
        assert np.min(np.abs(pig.events[key] - onset)) < 0.02


def test_grf_is_in_body_weights_over_stance_with_braking_then_propulsion(pig):
    right = gait_cycles(pig).side("r")
    vertical, _, n = right.curve("grf", "vertical")
    fore_aft, _, _ = right.curve("grf", "fore_aft")
    assert n == 1  # one right-foot plate strike
    assert 0.9 < vertical.max() < 1.3
    assert vertical[0] < 0.2 and vertical[-1] < 0.2
    assert fore_aft[:30].min() < -0.05 and fore_aft[70:].max() > 0.05


def test_trial_without_events_gets_them_from_plates_and_markers():
    trial = read_trial(C3D / "Eb015pi.c3d")
    assert trial.events == {}
    raw = ezc3d.c3d(str(C3D / "Eb015pi.c3d"), extract_forceplat_data=True)
    rate = float(raw["parameters"]["ANALOG"]["RATE"]["value"][0])
    onsets = []
    for plate in raw["data"]["platform"]:
        fz = plate["force"][2] - np.percentile(plate["force"][2], 5)  # these plates were not zeroed
        onsets.append(np.flatnonzero(fz > 20.0)[0] / rate)
    cycles = gait_cycles(trial)
    assert cycles.meta["event_source"]["r"] == "grf"
    assert np.allclose(sorted(onsets), cycles.side("r").strikes[0], atol=0.02)
    assert cycles.meta["event_source"]["l"].startswith("markers (Zeni 2008), shifted")
    assert 0.2 < cycles.speed < 0.35  # a very slow walk: 2 m in 8 s


def test_nan_gaps_in_markers_leave_complete_cycles():
    trial = read_trial(C3D / "PlugInC3D.c3d")
    assert np.isnan(trial.angles["knee_r"]).sum() > 50  # the file has gaps
    right = gait_cycles(trial).side("r")
    mean, _, n = right.curve("angle", "knee")
    assert n == 1
    assert 35 < mean.min() and mean.max() < 85  # crouch gait: knee 38–82 deg as documented


def test_already_normalized_cycle_is_returned_sample_for_sample():
    trial = read_trial(C3D / "Analysis.c3d")  # 101 frames, strikes at 0 and 1 s
    right = gait_cycles(trial).side("r")
    assert right.n_cycles == 1
    assert np.allclose(right.angles["knee"][0], trial.angles["knee_r"])
    assert right.toe_off_pct[0] == pytest.approx(58.37, abs=0.01)  # Foot Off stored at 0.5837 s


@settings(max_examples=50, deadline=None)
@given(
    events=st.lists(
        st.tuples(
            st.sampled_from(["Foot Strike", "Foot Off"]),
            st.sampled_from(["Left", "Right"]),
            st.floats(0.0, 119.0),
        ),
        min_size=1,
        max_size=12,
    ),
    first_frame=st.integers(0, 2000),
)
def test_event_times_flat_or_2xn_give_the_same_trial_clock(events, first_frame):
    rate = 100.0
    absolute = np.array([t for _, _, t in events]) + first_frame / rate
    minutes, seconds = np.floor(absolute / 60.0), np.mod(absolute, 60.0)
    two_by_n = np.vstack([minutes, seconds])
    labels = {"LABELS": {"value": [e[0] for e in events]}, "CONTEXTS": {"value": [e[1] for e in events]}}
    results = []
    for times in (two_by_n, two_by_n.T.ravel()):  # the flat form ezc3d sometimes returns
        params = {"EVENT": {**labels, "TIMES": {"value": times}}}
        results.append(read_events(params, first_frame=first_frame, rate=rate, duration=120.0)[0])
    assert results[0].keys() == results[1].keys()
    for key, times in results[0].items():
        assert np.allclose(times, results[1][key])
        kind, side = key.rsplit("_", 1)
        expected = sorted(
            t
            for label, context, t in events
            if label.lower().replace(" ", "_") == kind and context[0].lower() == side
        )
        assert np.allclose(times, expected, atol=1e-9)


# Vendor-convention files made by tests/data/c3d/make_vendor_files.py from PiG_Motion-FlatFoot-Full.c3d
# (events: original EVENT:TIMES minus its first frame 1.47 s; right strikes 1.53 2.54 3.57 4.59 s).
RIGHT_STRIKES = np.array([1.53, 2.54, 3.57, 4.59]) - 1.47
LEFT_OFFS = np.array([2.65, 3.66]) - 1.47


@pytest.mark.parametrize(
    ("name", "vocabulary"),
    [
        ("qualisys_events.c3d", "Visual3D/Qualisys (RHS/LHS/RTO/LTO)"),
        ("davis_bts.c3d", "side_code (R_FS/L_FO)"),
    ],
)
def test_other_vendors_event_vocabularies_are_read_and_named(name, vocabulary):
    trial = read_trial(C3D / name)
    assert np.allclose(trial.events["foot_strike_r"], RIGHT_STRIKES, atol=1e-6)
    assert np.allclose(trial.events["foot_off_l"], LEFT_OFFS, atol=1e-6)
    assert sum(len(v) for v in trial.events.values()) == 12
    assert trial.meta["event_vocabulary"] == (vocabulary,)


@pytest.mark.parametrize(
    ("label", "context", "expected"),
    [
        ("RHS", "", ("foot_strike", "r")),
        ("LTO", "", ("foot_off", "l")),
        ("RFS", "", ("foot_strike", "r")),
        ("Left_FO", "", ("foot_off", "l")),
        ("FS_R", "", ("foot_strike", "r")),
        ("Toe Off", "Left", ("foot_off", "l")),
        ("Foot Strike", "", None),  # a Vicon label without its side is not guessed
        ("Event", "General", None),
        ("RHEE", "", None),
    ],
)
def test_event_label_vocabularies(label, context, expected):
    from gaitsim.io.c3d import event_kind

    found = event_kind(label, context)
    assert (found[:2] if found else None) == expected


def test_unknown_event_labels_are_named_in_a_warning():
    params = {"EVENT": {"LABELS": {"value": ["Start", "Stop"]}, "TIMES": {"value": np.array([0.1, 0.9])}}}
    events, warnings, _ = read_events(params, first_frame=0, rate=100.0, duration=1.0)
    assert events == {}
    assert "2 stored event(s)" in warnings[0] and "Start, Stop" in warnings[0]


def test_subject_mass_and_height_from_the_subject_group_of_a_real_file():
    trial = read_trial(C3D / "Eb015pi.c3d")  # SUBJECT:WEIGHT 82.7, SUBJECT:HEIGHT 1.63 (read by hand)
    assert trial.body_mass == pytest.approx(82.7, abs=1e-4)
    assert trial.height == pytest.approx(1.63, abs=1e-6)
    assert trial.meta["subject_sources"][0] == "SUBJECT:WEIGHT (kg)"


@pytest.mark.parametrize("name", ["qualisys_events.c3d", "davis_bts.c3d"])
def test_subject_data_from_labels_values_pairs_and_bare_parameters(name):
    trial = read_trial(C3D / name)  # Weight 47.5 kg; Height 150.5 cm (with UNITS) or 1505 (no unit)
    assert trial.body_mass == pytest.approx(47.5)
    assert trial.height == pytest.approx(1.505)
    guessed = [w for w in trial.meta["warnings"] if "no unit stored" in w]
    assert len(guessed) == (1 if name == "davis_bts.c3d" else 0)


def test_davis_markers_give_the_same_angles_as_the_original_plug_in_gait_outputs(pig):
    davis = read_trial(C3D / "davis_bts.c3d")
    assert davis.meta["marker_set"] == "Davis (BTS)"
    assert davis.meta["angle_source"] == "markers (Davis (BTS))"
    for key in ("knee_r", "knee_l", "hip_r", "pelvis_tilt"):
        a, b = davis.angles[key], pig.angles[key]
        good = np.isfinite(a) & np.isfinite(b)
        assert np.corrcoef(a[good], b[good])[0, 1] >= 0.95, key
        assert abs(np.mean(a[good] - b[good])) < 5.0, key


def test_unrecognized_marker_set_lists_the_labels_seen_and_the_known_sets():
    trial = read_trial(C3D / "Eb015pi.c3d")  # technical clusters PV1-PV3, RTH1, RSK1, ...
    message = next(w for w in trial.meta["warnings"] if w.startswith("marker set not recognized"))
    assert "PV1" in message and "RTH1" in message
    assert "Plug-in Gait (RASI" in message and "Davis (BTS) (r asis" in message
