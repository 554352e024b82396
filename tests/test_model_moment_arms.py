"""MuJoCo's muscle paths against OpenSim 4.6's moment arms and MTU lengths (tests/data, see its README)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gaitsim.model import build_model
from gaitsim.model.moment_arms import COLUMNS, moment_arm_rows, write_moment_arm_csv

REFERENCE = Path(__file__).parent / "data" / "moment_arms_gait9dof18musc.csv"
FLOOR_MM = 5.0  # the acceptance floor for every muscle/coordinate pair
AIM_MM = 2.0
ARMS = ("moment_arm_hip_m", "moment_arm_knee_m", "moment_arm_ankle_m")


@pytest.fixture(scope="module")
def tables():
    ours = pd.DataFrame(moment_arm_rows(build_model()), columns=COLUMNS)
    return ours, pd.read_csv(REFERENCE)


def rms_errors_mm(ours: pd.DataFrame, ref: pd.DataFrame) -> dict[tuple[str, str], float]:
    """RMS error (mm) per muscle and quantity, for the coordinates each muscle spans in OpenSim."""
    out = {}
    for muscle, rows in ref.groupby("muscle", sort=False):
        mine = ours[ours.muscle == muscle]
        for column in ("mtu_length_m", *ARMS):
            if column != "mtu_length_m" and np.abs(rows[column]).max() < 1e-6:
                continue
            diff = mine[column].to_numpy() - rows[column].to_numpy()
            out[(muscle, column)] = float(np.sqrt(np.mean(diff**2)) * 1000)
    return out


def test_same_grid_and_columns_as_opensim(tables):
    ours, ref = tables
    assert list(ours.columns) == list(ref.columns)
    pd.testing.assert_frame_equal(ours[list(COLUMNS[:4])], ref[list(COLUMNS[:4])], check_dtype=False)


def test_every_pair_within_the_floor_and_most_within_the_aim(tables):
    errors = rms_errors_mm(*tables)
    assert len(errors) == 21  # 9 lengths + 12 spanned moment arms
    worst = max(errors, key=errors.get)
    assert errors[worst] <= FLOOR_MM, f"{worst}: {errors[worst]:.2f} mm"
    assert np.median(list(errors.values())) <= AIM_MM / 4
    assert sum(e > AIM_MM for e in errors.values()) <= 1


def test_muscles_not_spanning_a_joint_have_no_moment_arm_there(tables):
    ours, ref = tables
    for column in ARMS:
        off = np.abs(ref[column].to_numpy()) < 1e-6
        assert np.abs(ours[column].to_numpy()[off]).max() < 1e-9


def test_fixed_point_muscles_match_exactly(tables):
    """glut_max, soleus, tib_ant have only fixed .osim points: frames and sites must reproduce OpenSim."""
    errors = rms_errors_mm(*tables)
    for muscle in ("glut_max_r", "soleus_r", "tib_ant_r"):
        for (name, _), value in errors.items():
            if name == muscle:
                assert value < 0.01


def test_left_leg_mirrors_right(tables):
    import mujoco

    gm = build_model()
    data = mujoco.MjData(gm.model)
    for leg in ("r", "l"):
        data.qpos[gm.qpos_adr[f"hip_flexion_{leg}"]] = 0.4
        data.qpos[gm.qpos_adr[f"knee_angle_{leg}"]] = -0.9
        data.qpos[gm.qpos_adr[f"ankle_angle_{leg}"]] = 0.1
    mujoco.mj_fwdPosition(gm.model, data)
    np.testing.assert_allclose(data.actuator_length[:9], data.actuator_length[9:], atol=1e-12)


def test_csv_writer_is_atomic_and_complete(tmp_path):
    target = tmp_path / "ma.csv"
    target.write_text("old")
    rows = write_moment_arm_csv(build_model(), target)
    written = pd.read_csv(target)
    assert rows == len(written) == 4158
    assert list(written.columns) == list(COLUMNS)
    assert not list(tmp_path.glob(".ma.csv.*"))
