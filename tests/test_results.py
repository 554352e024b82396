"""Results files: the documented HDF5 layout, lossless round trip, clear errors, atomic writes."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from gaitsim.errors import InputFileError
from gaitsim.results import SCHEMA_VERSION, Results, Trajectory, load_trial, read_results, write_results

SCENARIO = 'name = "x"\n\n[model]\nweakness = { soleus_r = 0.6 }\n\n[optimizer]\nseed = 3\n'


def _results(n: int = 50) -> Results:
    t = np.arange(n) * 0.01
    qpos = np.zeros((n, 9))
    qpos[:, 0] = 1.3 * t  # pelvis_tx
    qpos[:, 1] = 0.95
    qpos[:, 2] = np.deg2rad(-10.0)  # OpenSim pelvis_tilt -10 deg = 10 deg anterior
    qpos[:, 3] = np.deg2rad(20.0)  # hip flexion 20
    qpos[:, 4] = np.deg2rad(-30.0)  # OpenSim knee -30 = 30 deg flexion
    qpos[:, 5] = np.deg2rad(5.0)  # ankle 5 deg dorsiflexion
    qvel = np.zeros((n, 9))
    qvel[:, 0] = 1.3
    grf = np.zeros((n, 2, 2))
    grf[:, 0, 1] = 700.0
    names = tuple(f"m{i}" for i in range(18))
    rng = np.random.default_rng(0)
    return Results(
        scenario_toml=SCENARIO,
        params=rng.random(37) + 1e-16,
        init_state=rng.random(12),
        fell=True,
        fall_reason="pelvis below 0.60 m",
        duration=0.49,
        body_mass=80.0,
        body_weight=784.5,
        muscle_names=names,
        reward={"total": 1.5, "alive": 0.49},
        trajectory=Trajectory(
            t, qpos, qvel, grf, np.full((n, 18), 0.1), np.full((n, 18), 0.1), np.ones((n, 18))
        ),
        events={
            "foot_strike_r": np.array([0.1, 0.2]),
            "foot_off_r": np.array([]),
            "foot_strike_l": [],
            "foot_off_l": [],
        },
        optimization={"best": np.array([1.0, 2.0]), "mean": np.array([0.5, 1.0])},
    )


def test_documented_layout(tmp_path):
    path = write_results(tmp_path / "r.h5", _results())
    with h5py.File(path) as f:
        for attr in (
            "gaitsim_version",
            "scenario",
            "fell",
            "fall_reason",
            "duration",
            "body_weight",
            "schema_version",
        ):
            assert attr in f.attrs, attr
        # target speed, weakness and seed live in the stored scenario only (schema 2)
        assert not {"seed", "target_speed", "weakness"} & set(f.attrs)
        assert f.attrs["scenario"] == SCENARIO
        for ds in (
            "time",
            "pelvis/tx",
            "pelvis/ty",
            "pelvis/tilt",
            "pelvis/vx",
            "grf/right",
            "grf/left",
            "muscles/excitation",
            "muscles/activation",
            "muscles/force",
            "solution/params",
            "solution/init_state",
            "optimization/best",
            "optimization/mean",
            "events/foot_strike_r",
            "joints/hip_r",
            "joints/knee_l",
        ):
            assert ds in f, ds
        assert f["grf/right"].shape == (50, 2)
        assert f["muscles/force"].shape == (50, 18)
        # clinical signs at the boundary
        assert f["joints/knee_r"][0] == pytest.approx(30.0)
        # hip and pelvis in the clinical pelvis frame: + atan(0.010 / 0.180) = 3.1798 deg
        # (gait2392 mid-ASIS 0.010 m below V.Sacral, 0.180 m in front of it)
        assert f["joints/hip_r"][0] == pytest.approx(20.0 + 3.1798301)
        assert f["joints/ankle_r"][0] == pytest.approx(5.0)
        assert f["pelvis/tilt"][0] == pytest.approx(10.0 + 3.1798301)
        assert f["state/qpos"][0, 2] == pytest.approx(np.deg2rad(-10.0))  # raw OpenSim value unchanged
        assert "flexion +" in f["joints/knee_r"].attrs["unit"]


def test_round_trip_is_lossless(tmp_path):
    src = _results()
    back = read_results(write_results(tmp_path / "r.h5", src))
    assert np.array_equal(back.params, src.params)  # bit for bit
    assert back.params.dtype == np.float64
    assert back.weakness == {"soleus_r": 0.6} and back.fell
    assert back.target_speed == 0.0 and back.free_speed and back.seed == 3
    assert np.array_equal(back.trajectory.qpos, src.trajectory.qpos)
    assert back.reward["total"] == 1.5
    trial = load_trial(tmp_path / "r.h5")
    assert trial.angles["knee_r"][0] == pytest.approx(30.0)
    assert trial.speed == pytest.approx(1.3)
    assert trial.grf["right"].shape == (50, 2)


def test_target_speed_weakness_and_seed_are_the_stored_scenarios():
    res = _results()
    res.scenario_toml = "[task]\ntarget_speed = 1.3\n[optimizer]\nseed = 8\n"
    assert (res.target_speed, res.free_speed, res.weakness, res.seed) == (1.3, False, {}, 8)


@pytest.mark.parametrize(
    ("scenario", "expected"),
    [
        (SCENARIO, (0.0, True, {"soleus_r": 0.6}, 3)),  # the stored scenario decides
        ("[tsk]\n", (1.2, False, {"gastroc_l": 0.8}, 11)),  # it no longer parses: the old attributes
    ],
)
def test_schema_1_files_are_read(tmp_path, scenario, expected):
    path = write_results(tmp_path / "r.h5", _results())
    with h5py.File(path, "a") as f:  # as schema 1 wrote it: the three repeated as root attributes
        f.attrs["schema_version"] = 1
        f.attrs["scenario"] = scenario
        f.attrs["seed"] = 11
        f.attrs["target_speed"] = 1.2
        f.attrs["weakness"] = '{"gastroc_l": 0.8}'
    back = read_results(path)
    assert (back.target_speed, back.free_speed, back.weakness, back.seed) == expected


def test_schema_1_free_speed_attribute_reads_as_zero(tmp_path):
    path = write_results(tmp_path / "r.h5", _results())
    with h5py.File(path, "a") as f:
        f.attrs["schema_version"] = 1
        f.attrs["scenario"] = "[tsk]\n"
        f.attrs["target_speed"] = "free"
    back = read_results(path)
    assert back.target_speed == 0.0 and back.free_speed


def test_newer_schema_is_refused(tmp_path):
    path = write_results(tmp_path / "r.h5", _results())
    with h5py.File(path, "a") as f:
        f.attrs["schema_version"] = SCHEMA_VERSION + 1
    with pytest.raises(InputFileError, match="newer than this gaitsim reads"):
        read_results(path)


@pytest.mark.parametrize("content", [b"", b"not hdf5 at all"])
def test_non_hdf5_is_a_clear_error(tmp_path, content):
    f = tmp_path / "x.h5"
    f.write_bytes(content)
    with pytest.raises(InputFileError, match="not an HDF5 file") as err:
        read_results(f)
    assert str(f) in str(err.value)


def test_failed_write_keeps_the_existing_file(tmp_path):
    path = write_results(tmp_path / "r.h5", _results())
    before = path.read_bytes()
    bad = _results()
    bad.trajectory.excitation = None  # fails mid-write
    with pytest.raises(Exception):  # noqa: B017 - any failure must leave the old file
        write_results(path, bad)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["r.h5"]  # no temp files left behind


def test_written_files_have_ordinary_permissions(tmp_path):
    import os
    import stat

    path = write_results(tmp_path / "r.h5", _results())
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~mask
