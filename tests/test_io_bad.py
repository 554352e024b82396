"""Bad input: a clear one-line error naming the file and the problem, or a warning and a correct partial
result — never a traceback, never a hang."""

from __future__ import annotations

import time
from pathlib import Path

import h5py
import numpy as np
import pytest
import synthetic_walk as walk
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gaitsim.io.c3d_check as c3d_check
from gaitsim.analysis import load_cycles
from gaitsim.errors import InputFileError
from gaitsim.gaitdata import GaitTrial
from gaitsim.io import read_trial

DATA = Path(__file__).parent / "data"
BAD = DATA / "c3d" / "bad"
SMALL_GOOD = DATA / "c3d" / "Analysis.c3d"  # 51 kB: cheap to damage many times


@pytest.fixture(autouse=True)
def short_reader_timeout(monkeypatch):
    monkeypatch.setattr(c3d_check, "LOAD_TIMEOUT_S", 10.0)
    monkeypatch.setattr(c3d_check.load_c3d_guarded, "__defaults__", (10.0,))


@pytest.mark.parametrize(
    ("name", "problem"),
    [
        ("Empty.c3d", "empty file"),
        ("badParameterOffset.c3d", "parameter section"),
        ("bad_parameter_section.c3d", "malformed parameter section"),
    ],
)
def test_bad_c3d_files_give_one_line_errors_naming_file_and_problem(name, problem):
    start = time.monotonic()
    with pytest.raises(InputFileError) as err:
        read_trial(BAD / name)
    assert time.monotonic() - start < 12  # bad_parameter_section.c3d makes ezc3d itself hang
    message = str(err.value)
    assert message.startswith(str(BAD / name) + ": ")
    assert problem in message
    assert "\n" not in message


def _read_or_error(path: Path) -> GaitTrial | None:
    """The reader's contract: a trial or an InputFileError, nothing else, and soon."""
    start = time.monotonic()
    try:
        trial = read_trial(path)
    except InputFileError as exc:
        assert str(exc).startswith(str(path)) and "\n" not in str(exc)
        trial = None
    assert time.monotonic() - start < 12
    return trial


@pytest.mark.parametrize("keep", [0.002, 0.01, 0.05, 0.3, 0.5, 0.9, 0.999])
def test_truncated_c3d_gives_an_error_or_a_correct_partial_trial(tmp_path, keep):
    data = (DATA / "c3d" / "PiG_Motion-FlatFoot-Full.c3d").read_bytes()
    cut = tmp_path / "cut.c3d"
    cut.write_bytes(data[: int(len(data) * keep)])
    trial = _read_or_error(cut)
    if trial is not None:  # a warning, and whatever frames came back must be the original's
        assert any(
            w.startswith(f"file truncated: {trial.time.size} of 315 frames") for w in trial.meta["warnings"]
        )
        full = read_trial(DATA / "c3d" / "PiG_Motion-FlatFoot-Full.c3d")
        n = min(trial.time.size, full.time.size)
        good = np.isfinite(trial.angles.get("knee_r", np.full(n, np.nan))[:n])
        assert np.allclose(trial.angles["knee_r"][:n][good], full.angles["knee_r"][:n][good])


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(positions=st.lists(st.integers(min_value=0, max_value=51391), min_size=1, max_size=8))
def test_byte_flipped_c3d_never_crashes_or_hangs(tmp_path, positions):
    data = bytearray(SMALL_GOOD.read_bytes())
    for p in positions:
        data[p] ^= 0xFF
    damaged = tmp_path / "flipped.c3d"
    damaged.write_bytes(bytes(data))
    _read_or_error(damaged)


def test_header_flips_are_caught_before_ezc3d(tmp_path):
    data = bytearray(SMALL_GOOD.read_bytes())
    data[1] = 0x00  # the C3D key byte
    damaged = tmp_path / "key.c3d"
    damaged.write_bytes(bytes(data))
    with pytest.raises(InputFileError, match="not a C3D file"):
        read_trial(damaged)


def _write_points(path: Path, labels: list[str], points: np.ndarray) -> Path:
    """A C3D holding only these points (4 x labels x frames, mm) at 100 Hz: no analogs, plates or events."""
    import ezc3d

    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [100.0]
    c["parameters"]["POINT"]["LABELS"]["value"] = tuple(labels)
    c["data"]["points"] = points
    c.write(str(path))
    return path


def _gait_points(drop: tuple[str, ...] = ()) -> tuple[list[str], np.ndarray]:
    import ezc3d

    src = ezc3d.c3d(str(DATA / "c3d" / "Gait.c3d"))
    labels = list(src["parameters"]["POINT"]["LABELS"]["value"])
    keep = [i for i, name in enumerate(labels) if name not in drop]
    return [labels[i] for i in keep], src["data"]["points"][:, keep, :]


def test_trial_without_events_or_plates_or_markers_is_a_clear_error(tmp_path):
    points = np.zeros((4, 2, 200))
    points[:3] = np.random.default_rng(0).normal(size=(3, 2, 200))
    points[3] = 1.0
    path = _write_points(tmp_path / "unknown_markers.c3d", ["M1", "M2"], points)
    trial = read_trial(path)
    assert trial.angles == {} and trial.events == {} and trial.grf == {}
    with pytest.raises(InputFileError, match="nothing to analyse"):
        load_cycles(path)


def test_missing_labels_leave_the_other_angles(tmp_path):
    """Right ankle/foot and left knee markers deleted from a Plug-in Gait file: the rest is computed."""
    path = _write_points(tmp_path / "fewer_markers.c3d", *_gait_points(drop=("RANK", "RHEE", "RTOE", "LKNE")))
    trial = read_trial(path)
    assert set(trial.angles) == {"pelvis_tilt", "hip_r"}  # no RANK: no shank; no LKNE: no left thigh
    full = read_trial(DATA / "c3d" / "Gait.c3d")
    good = np.isfinite(full.angles["hip_r"])
    assert np.allclose(trial.angles["hip_r"][good], full.angles["hip_r"][good], atol=1e-3)  # float32 copy


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("Coordinates\nversion=1\ninDegrees=yes\ntime\tknee_angle_r\n0\t1\n", "no 'endheader'"),
        ("Coordinates\nendheader\nknee_angle_r\ttime\n0\t1\n0.1\t2\n", "expected 'time'"),
        ("Coordinates\nendheader\ntime\tknee_angle_r\n0\t1\n0.1\t2\t3\n0.2\t4\n", "line 5: 3 values"),
        ("Coordinates\nendheader\ntime\tknee_angle_r\n0\tabc\n0.1\t2\n", "not a number"),
        ("Coordinates\nendheader\ntime\tknee_angle_r\n0\t1\n", "only 1 data row"),
        ("", "empty file"),
    ],
)
def test_broken_mot_files_name_the_problem(tmp_path, text, problem):
    path = tmp_path / "broken.mot"
    path.write_text(text)
    with pytest.raises(InputFileError, match=problem) as err:
        read_trial(path)
    assert str(err.value).startswith(str(path))


def test_cut_off_last_mot_line_keeps_the_rows_before_it(tmp_path):
    good = (DATA / "opensim" / "subject01_walk_IK.mot").read_text()
    path = tmp_path / "cut.mot"
    path.write_text(good[: good.rindex("\t", 0, len(good) - 40)])
    trial = read_trial(path)
    assert trial.time.size == 150  # 151 rows, the last one incomplete
    assert "header says 151 rows" in trial.meta["warnings"][0]


def test_results_file_from_a_newer_schema_is_refused(tmp_path):
    path = walk.write(tmp_path / "new.h5")
    with h5py.File(path, "a") as f:
        f.attrs["schema_version"] = 99
    with pytest.raises(InputFileError, match="newer"):
        read_trial(path)


def test_unknown_suffix_and_missing_file(tmp_path):
    other = tmp_path / "walk.trc"
    other.write_text("x")
    with pytest.raises(InputFileError, match="unsupported file type .trc"):
        read_trial(other)
    with pytest.raises(InputFileError, match="no such file"):
        read_trial(tmp_path / "absent.c3d")


def test_markers_only_trial_without_events_or_plates_still_gives_cycles(tmp_path):
    """Gait.c3d with its analog channels (and so its force plates) removed: Zeni events from markers."""
    path = _write_points(tmp_path / "markers_only.c3d", *_gait_points())
    cycles = load_cycles(path)
    assert cycles.meta["event_source"] == {"r": "markers (Zeni 2008)", "l": "markers (Zeni 2008)"}
    with_plates = load_cycles(DATA / "c3d" / "Gait.c3d")  # the same events, shifted to its plate contacts
    shift = with_plates.side("r").strikes - cycles.side("r").strikes
    assert np.allclose(shift, shift[0, 0]) and 0.0 < shift[0, 0] < 0.1
    assert cycles.side("r").grf == {} and with_plates.side("r").grf != {}
