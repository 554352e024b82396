"""Joint moments and powers, checked by routes that share none of the module's arithmetic."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from gaitsim.analysis import load_cycles
from gaitsim.analysis.kinetics import joint_kinetics, normal_push_off, walk_push_off
from gaitsim.analysis.normative import normative_cycles, normative_kinetics
from gaitsim.model.names import COORDINATES
from gaitsim.paths import reference_file
from gaitsim.results import write_results
from gaitsim.simulation.replay import replay
from gaitsim.simulation.rollout import model_for


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    res = replay(reference_file("solutions", "speed_1.45.h5"), duration=8.0)
    path = write_results(tmp_path_factory.mktemp("kin") / "walk.h5", res)
    return res, joint_kinetics(res), load_cycles(path)


def test_muscle_moment_is_force_times_the_length_derivative(walk):
    """Moment arm = -dL/dq by central differences of MuJoCo's MTU lengths (not its actuator_moment)."""
    res, kin, _ = walk
    gm = model_for(res.scenario)
    data = mujoco.MjData(gm.model)
    qa = np.array([gm.qpos_adr[c] for c in COORDINATES])
    signs = {"hip_flexion": -1.0, "knee_angle": 1.0, "ankle_angle": -1.0}  # clinical: ext/ext/plantarflexor +
    h = 1e-6
    for k in (250, 480, 700):  # samples in stance and swing
        for stem, sign in signs.items():
            for side in ("r", "l"):
                lengths = []
                for dq in (h, -h):
                    data.qpos[qa] = res.trajectory.qpos[k]
                    data.qpos[gm.qpos_adr[f"{stem}_{side}"]] += dq
                    mujoco.mj_fwdPosition(gm.model, data)
                    lengths.append(data.actuator_length.copy())
                arm = -(lengths[0] - lengths[1]) / (2 * h)
                expected = sign * float(arm @ res.trajectory.force[k]) / gm.body_mass
                joint = {"hip_flexion": "hip", "knee_angle": "knee", "ankle_angle": "ankle"}[stem]
                assert kin.muscle_moment[f"{joint}_{side}"][k] == pytest.approx(expected, abs=2e-4)


def test_ankle_power_is_moment_times_plantarflexion_velocity_of_the_angle(walk):
    """Power from the module (generalized force x qvel) against the clinical angle's finite difference."""
    res, kin, _ = walk
    angle = np.radians(res.trajectory.clinical_angles()["ankle_r"])  # dorsiflexion +
    t = res.trajectory.time
    plantarflexion_rate = -np.gradient(angle, t)
    inner = slice(10, -10)
    expected = kin.moment["ankle_r"][inner] * plantarflexion_rate[inner]
    err = np.abs(kin.power["ankle_r"][inner] - expected)
    assert np.median(err) < 0.02 and np.percentile(err, 99) < 0.3  # W/kg; the peak is ~2


def test_moment_signs_follow_the_physics_of_a_walk(walk):
    """Ankle: plantarflexor in mid and late stance, ~0 in swing (only the foot's weight); knee: extensor
    in loading response — as every adult's, so a flipped sign or a wrong coordinate cannot pass."""
    res, kin, cycles = walk
    from gaitsim.analysis.kinetics import cycle_kinetics

    curves = cycle_kinetics(kin, cycles)["r"]
    ankle = np.nanmean(curves["ankle_moment"], axis=0)
    knee = np.nanmean(curves["knee_moment"], axis=0)
    assert ankle[20:50].min() > 0.3 and 0.8 < ankle.max() < 2.5
    assert np.abs(ankle[70:95]).max() < 0.1
    assert knee[5:15].max() > 0.3
    push = walk_push_off(res, cycles)["r"]
    assert push.moment_peak == pytest.approx(ankle.max())


def test_normal_kinetics_are_the_published_values():
    """Values read by hand from shared/reference/normative/schwartz2008_long.csv (sheet Joint Moments /
    Joint Power, class Fast): ankle moment 1.2575 N·m/kg at 46 %, ankle power 3.4357 W/kg at 52 %."""
    k = normative_kinetics("Fast")
    assert k["ankle_moment"][0][46] == pytest.approx(1.2575)
    assert k["ankle_moment"][1][46] == pytest.approx(0.27215)
    assert k["ankle_power"][0][52] == pytest.approx(3.4357, abs=1e-4)
    push = normal_push_off("Fast")
    assert push.moment_peak_pct == 46.0 and push.power_peak_pct == 52.0
    # the kinetics rows do not leak into the curve sets
    assert set(normative_cycles("Fast").side("r").angles) == {"pelvis_tilt", "hip", "knee", "ankle"}
