"""``gaitsim export``: .mot / .sto / .c3d / .csv written from a results file read back to the same curves."""

from __future__ import annotations

import re
from pathlib import Path

import ezc3d
import numpy as np
import pandas as pd
import pytest
import synthetic_walk as walk

from gaitsim.analysis import gait_cycles
from gaitsim.errors import ConfigError, InputFileError
from gaitsim.io import read_trial
from gaitsim.io.export import export_results
from gaitsim.io.opensim import read_storage

DATA = Path(__file__).parent / "data"
#: deg, clinical minus model pelvis frame: atan((0.040 - 0.030) / (0.020 + 0.160)), gait2392 marker set
ASIS_OFFSET_DEG = 3.1798301


@pytest.fixture(scope="module")
def sim(tmp_path_factory) -> Path:
    return walk.write(tmp_path_factory.mktemp("sim") / "walk.h5")


def test_results_file_reads_as_the_analytic_walk(sim):
    trial = read_trial(sim)
    t = trial.time
    assert np.allclose(trial.angles["knee_r"], walk.clinical(t, "r")["knee"])
    assert np.allclose(trial.angles["pelvis_tilt"], walk.pelvis_tilt(t))
    cycles = gait_cycles(trial)
    right = cycles.side("r")
    assert right.n_cycles == 5  # strikes 0.5 … 5.5 s
    assert right.spatiotemporal["stride_time"] == pytest.approx(1.0)
    assert right.spatiotemporal["cadence"] == pytest.approx(120.0)
    assert right.spatiotemporal["stance_pct"] == pytest.approx(60.0)
    assert right.spatiotemporal["double_support_pct"] == pytest.approx(20.0)
    peak = right.curve("grf", "vertical")[0].max()
    assert peak == pytest.approx(1.2, abs=0.01)  # 1.2 body weights at mid-stance


def test_mot_has_gait9dof18musc_coordinates_in_opensim_signs(sim, tmp_path):
    out = export_results(sim, "mot", tmp_path / "walk.mot")
    storage = read_storage(out)
    osim = (DATA / "models" / "gait9dof18musc.osim").read_text()
    coordinates = set(re.findall(r'<Coordinate name="([^"]+)"', osim))
    assert set(storage.labels[1:]) <= coordinates
    assert storage.in_degrees
    t = storage.column("time")
    assert np.allclose(storage.column("knee_angle_r"), -walk.clinical(t, "r")["knee"], atol=1e-6)
    # the .mot keeps the model's pelvis frame: clinical tilt and hip are 3.18 deg (atan(0.010/0.180),
    # gait2392 mid-ASIS vs V.Sacral) above -pelvis_tilt and hip_flexion
    assert np.allclose(storage.column("pelvis_tilt"), -(walk.pelvis_tilt(t) - ASIS_OFFSET_DEG), atol=1e-6)
    assert np.allclose(
        storage.column("hip_flexion_r"), walk.clinical(t, "r")["hip"] - ASIS_OFFSET_DEG, atol=1e-6
    )
    assert np.allclose(storage.column("pelvis_tx"), walk.SPEED * t, atol=1e-6)  # metres, not degrees


def _same_curves(a, b, quantities=(("angle", ("pelvis_tilt", "hip", "knee", "ankle")),), atol=1e-4):
    for side in ("r", "l"):
        sa, sb = a.side(side), b.side(side)
        assert sa.n_cycles == sb.n_cycles > 0
        for quantity, keys in quantities:
            for key in keys:
                assert np.allclose(sa.curve(quantity, key)[0], sb.curve(quantity, key)[0], atol=atol), (
                    side,
                    key,
                )


def test_mot_round_trip_gives_the_same_angle_curves(sim, tmp_path):
    back = read_trial(export_results(sim, "mot", tmp_path / "walk.mot"))
    original = read_trial(sim)
    for key, values in original.angles.items():
        assert np.allclose(back.angles[key], values, atol=1e-6), key
    # the .mot has no events: cycles come from the kinematics, close to the stored strikes
    cycles = gait_cycles(back)
    strikes = cycles.side("r").strikes[:, 0]
    assert np.all(np.abs(strikes - walk.events("r")[0][: strikes.size]) < 0.08)


def test_sto_round_trip_gives_the_same_excitations(sim, tmp_path):
    back = read_trial(export_results(sim, "sto", tmp_path / "walk.sto"))
    original = read_trial(sim)
    # the file's muscles in the file's order, under OpenSim-style abbreviations (each has its own curve)
    assert back.excitation_names == tuple(f"{a}_{s}" for a, s in map(_abbrev, original.excitation_names))
    assert len(set(map(tuple, original.excitations[:10].T.round(6)))) == len(walk.MUSCLES)
    assert np.allclose(back.excitations, original.excitations, atol=1e-7)


def _abbrev(name: str) -> tuple[str, str]:
    from gaitsim.io.opensim import muscle_key

    return muscle_key(name)


def test_c3d_is_readable_by_ezc3d_with_angles_grf_and_events(sim, tmp_path):
    out = export_results(sim, "c3d", tmp_path / "walk.c3d")
    c = ezc3d.c3d(str(out))
    labels = c["parameters"]["POINT"]["LABELS"]["value"]
    assert {"RHipAngles", "RKneeAngles", "RAnkleAngles", "LKneeAngles", "RPelvisAngles"} <= set(labels)
    assert c["parameters"]["POINT"]["RATE"]["value"][0] == pytest.approx(walk.RATE)
    knee = c["data"]["points"][0, labels.index("RKneeAngles"), :]
    t = np.arange(knee.size) / walk.RATE
    assert np.allclose(knee, walk.clinical(t, "r")["knee"], atol=1e-3)
    assert list(c["parameters"]["EVENT"]["CONTEXTS"]["value"]).count("Right") == 6 + 5
    analog_labels = c["parameters"]["ANALOG"]["LABELS"]["value"]
    vertical = c["data"]["analogs"][0, analog_labels.index("GRF_R_VERTICAL"), :]
    assert vertical.max() == pytest.approx(1.2 * walk.MASS * 9.80665, rel=1e-3)


def test_c3d_round_trip_gives_the_same_cycles(sim, tmp_path):
    original = gait_cycles(read_trial(sim))
    trial = read_trial(export_results(sim, "c3d", tmp_path / "walk.c3d"))
    assert trial.body_mass == pytest.approx(walk.MASS)
    for key in ("foot_strike_r", "foot_off_l"):
        assert np.allclose(trial.events[key], read_trial(sim).events[key], atol=1e-5)
    back = gait_cycles(trial)
    assert back.meta["event_source"] == {"r": "file", "l": "file"}
    _same_curves(original, back, (("angle", ("pelvis_tilt", "hip", "knee", "ankle")), ("grf", ("vertical",))))


def test_csv_holds_clinical_angles_and_grf_with_units(sim, tmp_path):
    table = pd.read_csv(export_results(sim, "csv", tmp_path / "walk.csv"))
    assert {"time_s", "knee_r_deg", "grf_left_vertical_N", "excitation_soleus_r"} <= set(table.columns)
    assert np.allclose(table["knee_r_deg"], walk.clinical(table["time_s"].to_numpy(), "r")["knee"], atol=1e-3)


def test_unknown_format_and_solution_only_files_are_clear_errors(sim, tmp_path):
    with pytest.raises(ConfigError, match="--format"):
        export_results(sim, "trc", tmp_path / "x.trc")
    from gaitsim.results import write_results

    res = walk.results()
    res.trajectory = None
    solution = write_results(tmp_path / "solution.h5", res)
    with pytest.raises(InputFileError, match="without time series"):
        export_results(solution, "mot", tmp_path / "x.mot")
    assert not (tmp_path / "x.mot").exists()


@pytest.mark.opensim
def test_mot_posed_on_gait9dof18musc_by_opensim_gives_the_clinical_angles(sim, tmp_path):
    """OpenSim itself poses the model from the exported .mot; segment rotations give the clinical angles."""
    osim = pytest.importorskip("opensim")
    osim.Logger.removeFileSink()  # OpenSim would write opensim.log beside the model
    mot = export_results(sim, "mot", tmp_path / "walk.mot")
    model_file = tmp_path / "gait9dof18musc.osim"
    model_file.write_bytes((DATA / "models" / "gait9dof18musc.osim").read_bytes())
    model = osim.Model(str(model_file))
    state = model.initSystem()
    table = osim.TimeSeriesTable(str(mot))
    labels = list(table.getColumnLabels())
    times = np.asarray(table.getIndependentColumn())
    coordinates = model.getCoordinateSet()
    assert times.size == int(walk.DURATION * walk.RATE)
    assert table.getTableMetaDataAsString("inDegrees") == "yes"
    assert all(coordinates.contains(name) for name in labels)

    def rotation_deg(body: str) -> float:
        r = model.getBodySet().get(body).getTransformInGround(state).R()
        return float(np.degrees(np.arctan2(r.get(1, 0), r.get(0, 0))))

    for row in (0, 137, 421):
        for name in labels:
            value = table.getDependentColumn(name)[row]
            coordinate = coordinates.get(name)
            is_rotation = coordinate.getMotionType() == osim.Coordinate.Rotational
            coordinate.setValue(state, np.radians(value) if is_rotation else value, False)
        model.realizePosition(state)
        t = np.array([times[row]])
        expected = walk.clinical(t, "r")
        # OpenSim's segment rotations are in the model's pelvis frame; clinical = model + 3.18 deg
        assert -rotation_deg("pelvis") + ASIS_OFFSET_DEG == pytest.approx(walk.pelvis_tilt(t)[0], abs=1e-6)
        hip = rotation_deg("femur_r") - rotation_deg("pelvis") + ASIS_OFFSET_DEG
        assert hip == pytest.approx(expected["hip"][0], abs=1e-6)
        assert rotation_deg("femur_r") - rotation_deg("tibia_r") == pytest.approx(
            expected["knee"][0], abs=1e-6
        )
        assert rotation_deg("talus_r") - rotation_deg("tibia_r") == pytest.approx(
            expected["ankle"][0], abs=1e-6
        )
