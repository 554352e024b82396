"""Contact, joint limits and stepping stability of the model (no controller)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from gaitsim.model import build_model
from gaitsim.model.joint_limits import deadband_spring_torque, osim_limit_torque
from gaitsim.model.probes import energy_balance, heel_strike, load_crossings, random_excitation, standing
from gaitsim.model.tables import fitted_tables, osim_tables


@pytest.fixture(scope="module")
def gm():
    return build_model()


def test_quiet_standing_carries_body_weight_split_without_chatter(gm):
    trace = standing(gm, seconds=2.0, drop=0.005)
    settled = trace.grf_bw[trace.time > 1.0]
    np.testing.assert_allclose(settled[:, :, 1].sum(axis=1), 1.0, atol=0.01)
    np.testing.assert_allclose(settled[:, :, 1], 0.5, atol=0.02)
    np.testing.assert_allclose(settled[:, :, 0], 0.0, atol=0.01)
    assert [load_crossings(trace.grf_bw[:, k, 1]) for k in (0, 1)] == [1, 1]  # one landing per foot
    assert trace.warnings == 0


def test_heel_strike_at_walking_speed_is_about_one_body_weight(gm):
    """OpenSim's own Hunt-Crossley contact gives 1.02 BW peak in the same test (tools/opensim_checks.py)."""
    trace = heel_strike(gm, forward_speed=1.3, down_speed=0.3)
    right = trace.grf_bw[:, 0, 1]
    assert 0.9 <= right.max() <= 1.5
    assert load_crossings(right) <= 1  # it lands and stays loaded: no bounce
    assert trace.warnings == 0
    loaded = trace.time[right > 0.5]
    assert loaded[-1] - loaded[0] >= 0.03  # a sustained load, not a spike


def test_grf_is_zero_in_the_air(gm):
    data = mujoco.MjData(gm.model)
    data.qpos[gm.qpos_adr["pelvis_ty"]] = 1.5
    mujoco.mj_step(gm.model, data)
    np.testing.assert_array_equal(gm.foot_grf(data), 0.0)


def test_foot_lowest_point_is_sphere_bottom(gm):
    data = mujoco.MjData(gm.model)
    data.qpos[gm.qpos_adr["pelvis_ty"]] = 1.0
    mujoco.mj_kinematics(gm.model, data)
    spheres = [gm.model.geom(n).id for n in ("r_heel", "r_toe", "l_heel", "l_toe")]
    expected = min(data.geom_xpos[g, 1] - 0.05 for g in spheres)  # .osim radius 0.05 m
    assert gm.foot_lowest_point(data) == pytest.approx(expected)


@pytest.mark.parametrize("limit", osim_tables()["coordinate_limits"][::2], ids=lambda lim: lim["coordinate"])
def test_limit_torque_beyond_the_transition_matches_opensim(gm, limit):
    """Past the transition the .osim torque is stiffness (N·m/deg) × excess (deg): 20 × 20 = 400 N·m."""
    model = gm.model
    data = mujoco.MjData(model)
    joint = limit["coordinate"]
    for side, sign in (("upper_limit", 1.0), ("lower_limit", -1.0)):
        for excess_deg in (20.0, 30.0):
            data.qpos[:] = 0.0
            data.qpos[gm.qpos_adr[joint]] = np.radians(limit[side] + sign * excess_deg)
            mujoco.mj_fwdPosition(model, data)
            mujoco.mj_fwdVelocity(model, data)
            torque = data.qfrc_passive[gm.qvel_adr[joint]]
            assert torque == pytest.approx(-sign * limit["upper_stiffness"] * excess_deg, rel=0.08)


def test_limit_spring_fit_against_the_osim_curve():
    for fitted in fitted_tables()["joint_limits"]:
        limit = next(
            lim for lim in osim_tables()["coordinate_limits"] if lim["coordinate"] == fitted["joint"]
        )
        q = np.radians(np.linspace(limit["lower_limit"] - 30, limit["upper_limit"] + 30, 400))
        ours = deadband_spring_torque(q, fitted["stiffness"], *fitted["deadband"])
        assert np.max(np.abs(ours - osim_limit_torque(q, limit))) < 30.0  # N·m, inside the transition band
        inside = (q > np.radians(limit["lower_limit"])) & (q < np.radians(limit["upper_limit"]))
        assert np.all(ours[inside] == 0.0)


def test_twenty_seconds_of_random_excitation_stay_finite(gm):
    data, max_kinetic = random_excitation(gm, 20.0, np.random.default_rng(7))
    assert data.time == pytest.approx(20.0)  # MuJoCo did not reset the state
    assert sum(w.number for w in data.warning) == 0
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))
    assert max_kinetic < 0.5 * gm.body_mass * 8.0**2  # never faster than everything at 8 m/s


def test_no_energy_created_at_a_fine_step():
    """At 2 ms the integrator creates < 2 J over 20 s of random excitation (5 ms: see docs/model.md)."""
    assert energy_balance(build_model(timestep=0.002), 20.0, np.random.default_rng(0)) < 2.0
