"""The measure-based objective: every term recomputed independently from a recorded walk.

The walk is the shipped free-speed solution replayed for a few seconds under the measures objective. Each
term is rebuilt here from the recorded time series alone (pelvis position, joint angles, GRF, excitations,
activations, muscle forces) — for the effort, muscle lengths and velocities come from MuJoCo's forward
kinematics of the recorded state, not from the rollout loop.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from gaitsim.contact import CONTACT_LOAD, MIN_STANCE_S, MIN_SWING_S
from gaitsim.model import COORDINATES
from gaitsim.paths import reference_file
from gaitsim.results import read_results
from gaitsim.scenario import scenario_from_toml
from gaitsim.simulation.energetics import MuscleEnergetics
from gaitsim.simulation.measures import CADENCE_SCALE
from gaitsim.simulation.rollout import model_for, run_episode

HORIZON = 4.0


@pytest.fixture(scope="module")
def walk():
    src = read_results(reference_file("solutions", "free_speed_paper.h5"))
    scenario = scenario_from_toml(src.scenario_toml).replace(
        task={"duration": HORIZON},
        objective={
            "kind": "measures",
            **{"w_heel": 0.3, "w_pelvis": 2.0, "min_speed": 1.2, "grf_limit": 1.0, "speed_scale": 0.8},
            # limits this slow walk crosses, so that each of these terms is non-trivial
            **{"w_cadence": 3.0, "cadence_min": 105.0, "w_hip": 0.1, "hip_max": 25.0, "hip_min": -15.0},
            **{"w_ankle": 0.2, "ankle_max": 5.0, "w_toeoff": 0.4, "toeoff_limit": -15.0},
            **{"w_knee_flexion": 0.3, "knee_max": 40.0},
            **{"w_pushoff": 5.0, "pushoff_grf": 1.45, "w_crouch": 0.02, "crouch_limit": -30.0},
            **{"w_landing": 0.1, "landing_knee_max": -10.0, "landing_ankle_max": -25.0},
        },
    )
    out = run_episode(scenario, src.params, src.init_state, record=True)
    assert not out.fell
    return scenario, out


def _contacts(time, load):
    """[first loaded index, first unloaded index or None] of each contact, by hand and offline: runs of
    loaded samples, unloaded gaps shorter than MIN_SWING_S merged (gaitsim.contact's rule)."""
    loaded = load > CONTACT_LOAD
    runs, k = [], 0
    while k < len(loaded):
        if not loaded[k]:
            k += 1
            continue
        j = k
        while j < len(loaded) and loaded[j]:
            j += 1
        runs.append([k, j if j < len(loaded) else None])
        k = j
    merged = []
    for a, b in runs:
        if merged and merged[-1][1] is not None and time[a] - time[merged[-1][1]] < MIN_SWING_S - 1e-9:
            merged[-1][1] = b
        else:
            merged.append([a, b])
    return merged


def _stances(time, load):
    """(strike index or None, foot-off index or None) of each stance: contacts (:func:`_contacts`) shorter
    than MIN_STANCE_S dropped; a foot loaded at the start did not strike (gaitsim.contact's rules)."""
    return [
        (None if a == 0 else a, b)
        for a, b in _contacts(time, load)
        if b is None or time[b] - time[a] >= MIN_STANCE_S - 1e-9
    ]


def _strikes(time, load):
    """Indices of foot strikes (debounced, :func:`_stances`)."""
    return [a for a, _ in _stances(time, load) if a is not None]


def test_weighted_terms_are_the_fitness(walk):
    scenario, out = walk
    assert sum(out.weighted.values()) == pytest.approx(out.reward, abs=1e-12)
    c = scenario.objective
    assert out.weighted["knee"] == pytest.approx(-c.w_knee * out.terms["knee"])


def _recorded(walk):
    """The objective settings, outcome, time (s), step (s), rows after the initial state, and loads (BW)."""
    scenario, out = walk
    tr = out.trajectory
    load = tr.grf[:, :, 1] / model_for(scenario).body_weight  # (T, 2)
    rows = slice(1, None)  # row 0 is the initial state, before the first control step
    return scenario.objective, out, tr.time, tr.time[1] - tr.time[0], rows, load


def test_fall_speed_knee_grf_heel_pelvis_recomputed(walk):
    c, out, t, dt, rows, load = _recorded(walk)
    tr = out.trajectory
    angles = tr.clinical_angles()
    assert out.terms["fall"] == 0.0
    knee = sum(
        float(np.sum(np.maximum(c.knee_limit - angles[f"knee_{s}"][rows], 0.0) ** 2) * dt) for s in "rl"
    )
    assert out.terms["knee"] == pytest.approx(knee / HORIZON, rel=1e-9)
    folded = sum(
        float(np.sum(np.maximum(angles[f"knee_{s}"][rows] - c.knee_max, 0.0) ** 2) * dt) for s in "rl"
    )
    assert folded > 0
    assert out.terms["knee_flexion"] == pytest.approx(folded / HORIZON, rel=1e-9)
    grf = float(np.sum(np.maximum(load[rows] - c.grf_limit, 0.0) ** 2) * dt)
    assert grf > 0  # the low grf_limit makes this term non-trivial
    assert out.terms["grf"] == pytest.approx(grf / HORIZON, rel=1e-9)
    tilt = tr.qpos[rows, COORDINATES.index("pelvis_tilt")]  # model frame (rad), as the controller sees it
    assert out.terms["pelvis"] == pytest.approx(float(np.sum(tilt**2) * dt) / HORIZON, rel=1e-9)
    x = tr.qpos[:, COORDINATES.index("pelvis_tx")]
    strikes = sorted((k, s) for i, s in enumerate("rl") for k in _strikes(t, load[:, i]))
    heel = [max(c.heel_limit - angles[f"ankle_{s}"][k], 0.0) ** 2 for k, s in strikes]
    assert out.terms["heel"] == pytest.approx(float(np.mean(heel)), rel=1e-9)
    landing = [
        max(angles[f"knee_{s}"][k] - c.landing_knee_max, 0.0) ** 2
        + max(angles[f"ankle_{s}"][k] - c.landing_ankle_max, 0.0) ** 2
        for k, s in strikes
    ]
    assert max(landing) > 0
    assert out.terms["landing"] == pytest.approx(float(np.mean(landing)), rel=1e-9)
    speed = 0.0
    # the start and the end of the walk close the first and the last footstep
    bounds = [(0, "start")] + strikes + [(len(t) - 1, "end")]
    for (k0, _), (k1, _) in zip(bounds[:-1], bounds[1:], strict=True):
        if k1 == k0:  # both feet in one control step: one strike for the speed measure
            continue
        v = (x[k1] - x[k0]) / (t[k1] - t[k0])
        speed += min(1.0, (max(c.min_speed - v, 0.0) / c.speed_scale) ** 2) * (t[k1] - t[k0])
    assert speed > 0  # the 0.77 m/s walk is below the 1.2 m/s minimum
    assert out.terms["speed"] == pytest.approx(speed / HORIZON, rel=1e-9)
    assert out.n_steps == len(strikes) - 1


def test_cadence_hip_ankle_toeoff_recomputed(walk):
    """The human-likeness limits, rebuilt from recorded joint coordinates and loads alone."""
    c, out, t, dt, rows, load = _recorded(walk)
    deg = np.degrees(out.trajectory.qpos)  # OpenSim coordinates: hip flexion +, ankle dorsiflexion +
    hip = [deg[rows, COORDINATES.index(f"hip_flexion_{s}")] for s in "rl"]
    hip_out = sum(float(np.sum(np.maximum(np.maximum(c.hip_min - h, h - c.hip_max), 0.0) ** 2)) for h in hip)
    assert hip_out > 0
    assert out.terms["hip"] == pytest.approx(hip_out * dt / HORIZON, rel=1e-9)
    ankle = [deg[:, COORDINATES.index(f"ankle_angle_{s}")] for s in "rl"]
    dorsi = sum(float(np.sum(np.maximum(a[rows] - c.ankle_max, 0.0) ** 2)) for a in ankle)
    assert dorsi > 0
    assert out.terms["ankle"] == pytest.approx(dorsi * dt / HORIZON, rel=1e-9)
    # cadence: footsteps between consecutive foot strikes of either foot (the start opens none)
    strikes = sorted({k for i in range(2) for k in _strikes(t, load[:, i])})
    cadence = 0.0
    for k0, k1 in zip(strikes[:-1], strikes[1:], strict=True):
        step = t[k1] - t[k0]
        excess = max(c.cadence_min - 60.0 / step, 60.0 / step - c.cadence_max, 0.0)
        cadence += min(1.0, (excess / CADENCE_SCALE) ** 2) * step
    assert cadence > 0  # the slow walk steps below 105 steps/min
    assert out.terms["cadence"] == pytest.approx(cadence / HORIZON, rel=1e-9)
    # toe-off: the (debounced) foot off that ends each stance that began with a strike; the ankle there
    late = []
    for i in range(2):
        for k, off in _stances(t, load[:, i]):
            if k is not None and off is not None:
                late.append(max(ankle[i][off] - c.toeoff_limit, 0.0) ** 2)
    assert late and max(late) > 0
    assert out.terms["toeoff"] == pytest.approx(float(np.mean(late)), rel=1e-9)


def test_pushoff_and_crouch_recomputed(walk):
    """Per stance (strike to the last loaded sample), from recorded loads and clinical knee angles alone."""
    c, out, t, dt, rows, load = _recorded(walk)
    knee = out.trajectory.clinical_angles()
    short, crouch = [], []
    for i, s in enumerate("rl"):
        for k, off in _stances(t, load[:, i]):
            if k is None or off is None:  # loaded at the start, or the walk ended in this stance
                continue
            stance = load[k:off, i]
            short.append(max(c.pushoff_grf - float(np.max(stance[len(stance) // 2 :])), 0.0) ** 2)
            crouch.append(max(float(np.min(knee[f"knee_{s}"][k:off])) - c.crouch_limit, 0.0) ** 2)
    # the paper-reward walk's late-stance peaks (1.34-1.47 BW) fall short of 1.45 BW in most stances, and its
    # stance knee stays above -30 deg
    assert short and max(short) > 0 and max(crouch) > 0
    assert out.terms["pushoff"] == pytest.approx(float(np.mean(short)), rel=1e-9)
    assert out.terms["crouch"] == pytest.approx(float(np.mean(crouch)), rel=1e-9)


def test_effort_recomputed_from_forward_kinematics(walk):
    scenario, out = walk
    tr = out.trajectory
    gm = model_for(scenario)
    x = tr.qpos[:, COORDINATES.index("pelvis_tx")]
    m, d = gm.model, mujoco.MjData(gm.model)
    qa = [gm.qpos_adr[c] for c in COORDINATES]  # trajectory columns -> model qpos/qvel addresses
    va = [gm.qvel_adr[c] for c in COORDINATES]
    lslack = np.array([mu.lslack for mu in gm.muscles])
    lopt = np.array([mu.lopt for mu in gm.muscles])
    fmax = np.array([mu.fmax for mu in gm.muscles])
    cos_pen = np.cos([mu.pennation for mu in gm.muscles])
    en = MuscleEnergetics(gm.muscles)
    dt = tr.time[1] - tr.time[0]
    energy = 0.0
    for k in range(1, len(tr.time)):
        d.qpos[qa] = tr.qpos[k]
        d.qvel[va] = tr.qvel[k]
        d.act[:] = tr.activation[k]
        mujoco.mj_forward(m, d)
        length = (d.actuator_length - lslack) / lopt
        velocity = d.actuator_velocity / lopt
        force = tr.force[k] / (fmax * cos_pen)  # recorded tension along the tendon -> fibre force / Fmax
        # the excitation applied during step k is the one the controller issued after step k-1
        energy += dt * en.power(tr.excitation[k - 1], tr.activation[k], length, velocity, force)
    distance = x[-1] - x[0]
    assert distance > 1.0
    # MuJoCo's actuator_length/velocity/force after mj_step belong to the state before its last 2.5 ms
    # substep (the rollout reads them there); the recomputation uses the recorded end-of-step state
    assert out.terms["effort"] == pytest.approx(energy / (gm.body_mass * distance), rel=0.03)
    # a walking human spends ~2-4 J/(kg m) in total; this slow, co-contracted gait costs more, not less
    assert 1.0 < out.terms["effort"] < 30.0


def test_energetics_by_hand_for_one_muscle_state():
    """Umberger 2003 rates for an isometric soleus at full activation, computed on paper."""
    gm = model_for(scenario_from_toml(""))
    en = MuscleEnergetics(gm.muscles)
    n = len(gm.muscles)
    i = [mu.name for mu in gm.muscles].index("soleus_r")
    u = np.full(n, 0.0)
    a = np.full(n, 0.0)
    u[i] = a[i] = 1.0
    zeros = np.zeros(n)
    p = en.power(u, a, np.ones(n), zeros, zeros)
    sol = gm.muscles[i]
    mass_sol = sol.fmax_nominal / 0.25e6 * 1059.7 * sol.lopt
    # soleus: 20 % fast twitch -> h_AM = (128*0.2 + 25) * 1.5 W/kg; the other 17 muscles: 1 W/kg floor
    expected = mass_sol * (128 * 0.2 + 25) * 1.5 + float(np.sum(en.mass)) - mass_sol
    assert p == pytest.approx(expected, rel=1e-12)


def test_results_file_says_which_objective_made_it_and_logs_its_terms(walk, tmp_path):
    from gaitsim.results import write_results
    from gaitsim.simulation.replay import outcome_to_results

    scenario, out = walk
    src = read_results(reference_file("solutions", "free_speed_paper.h5"))
    path = write_results(tmp_path / "m.h5", outcome_to_results(scenario, src.params, src.init_state, out))
    back = read_results(path)
    assert back.provenance["objective"] == "measures"
    assert scenario_from_toml(back.scenario_toml).objective.kind == "measures"
    for term, value in out.terms.items():
        assert back.reward[f"raw_{term}"] == value  # every measure stored, unweighted and weighted
        assert back.reward[term] == out.weighted[term]
    assert back.reward["total"] == out.reward


def test_standing_still_pays_the_whole_speed_measure():
    """No foot strike at all: the open footstep from start to end is charged (bounded at 1 per s)."""
    from gaitsim.control.observation import Observation
    from gaitsim.scenario import ObjectiveConfig
    from gaitsim.simulation.measures import GaitMeasures

    gm = model_for(scenario_from_toml(""))
    m = GaitMeasures(ObjectiveConfig(kind="measures"), target_speed=0.0, dt=0.01, horizon=2.0, gait_model=gm)
    obs = Observation(load=[0.5, 0.5])
    m.reset(obs, forward_position=0.3)
    n = gm.model.nu
    for _ in range(200):
        m.update(obs, np.full(n, 0.01), np.full(n, 0.01), 0.3)
    m.finish(2.0)
    raw = m.raw()
    assert m.n_steps == 0
    assert raw["speed"] == pytest.approx(1.0)  # 0 m/s is 1.2 m/s below min_speed: saturated, 2 s of 2 s
    assert raw["fall"] == 0.0


def test_the_shipped_walk_search_scenario_runs_a_smoke_optimization(tmp_path):
    """reference_data/scenarios/walk_search.toml loads and optimizes (2 generations of 4, 1 s horizon)."""
    from typer.testing import CliRunner

    from gaitsim.scenario import load_scenario
    from gaitsim_cli.app import app

    path = reference_file("scenarios", "walk_search.toml")
    sc = load_scenario(path)
    assert (sc.model.muscle, sc.objective.kind, sc.optimizer.start) == ("compliant", "measures", "nominal")
    args = ["simulate", str(path), "--generations", "2", "--popsize", "4", "--duration", "1.0"]
    res = CliRunner().invoke(app, [*args, "--workers", "1", "--quiet", "-o", str(tmp_path / "w.h5")])
    assert res.exit_code == 0, res.output
    out = read_results(tmp_path / "w.h5")
    assert out.provenance["objective"] == "measures" and out.provenance["muscle_model"] == "compliant"
    assert set(out.optimization["horizon"]) == {1.0}  # start_horizon 5 s is capped at the 1 s horizon


def test_a_swing_foots_scuff_is_not_a_stance():
    """The session-12 push-off walk (candidates/H30, the 1.45 m/s walk shipped until session 18; the walks
    since train against scuffing) scuffs the ground with its swing foot (loaded for a control step or two,
    1 s in): no footstep, toe-off, push-off or crouch is charged for it. Crouch recomputed per debounced
    stance."""
    src = read_results(reference_file("candidates", "H30.h5"))
    scenario = scenario_from_toml(src.scenario_toml).replace(
        task={"duration": 3.0}, objective={"w_crouch": 0.05, "crouch_limit": 15.0}
    )
    out = run_episode(scenario, src.params, src.init_state, record=True)
    t, load = out.trajectory.time, out.trajectory.grf[:, :, 1] / model_for(scenario).body_weight
    knee = out.trajectory.clinical_angles()
    loaded = load > CONTACT_LOAD
    rises = [int(np.sum(loaded[1:, i] & ~loaded[:-1, i])) for i in range(2)]
    stances = [_stances(t, load[:, i]) for i in range(2)]
    assert sum(rises) > sum(len(s) for s in stances)  # the record holds contacts that are taps, not stances
    crouch = [
        max(float(np.min(knee[f"knee_{s}"][k:off])) - 15.0, 0.0) ** 2
        for i, s in enumerate("rl")
        for k, off in stances[i]
        if k is not None and off is not None
    ]
    assert out.terms["crouch"] == pytest.approx(float(np.mean(crouch)), rel=1e-9)
    assert (
        out.terms["crouch"] < 100.0
    )  # stance knees of 17-33 deg; a scuff's swing knee (60 deg) would be 2000
    # the scuffs themselves are the scuff measure: contacts (bounces merged) shorter than MIN_STANCE_S
    taps = [
        (a, b)
        for i in range(2)
        for a, b in _contacts(t, load[:, i])
        if a > 0 and b is not None and t[b] - t[a] < MIN_STANCE_S - 1e-9
    ]
    assert len(taps) >= 2
    assert out.terms["scuff"] == pytest.approx(len(taps) / 3.0, rel=1e-12)
    assert out.n_steps == sum(1 for s in stances for k, _ in s if k is not None) - 1


def test_the_pelvis_term_measures_from_its_target_tilt(walk):
    """pelvis_target moves the zero of the pelvis term to that forward pitch (deg), recomputed from the
    recorded pelvis_tilt (forward pitch = −pelvis_tilt); the other terms do not see it."""
    scenario, base = walk
    target = 8.4  # deg: adults' clinical 11.6 deg anterior tilt in the model's frame
    tilted = scenario.replace(objective={"pelvis_target": target})
    src = read_results(reference_file("solutions", "free_speed_paper.h5"))
    out = run_episode(tilted, src.params, src.init_state, record=True)
    tr = out.trajectory
    dt = tr.time[1] - tr.time[0]
    pitch = -tr.qpos[1:, COORDINATES.index("pelvis_tilt")]
    expected = float(np.sum((pitch - np.radians(target)) ** 2) * dt) / HORIZON
    assert out.terms["pelvis"] == pytest.approx(expected, rel=1e-9)
    assert out.terms["pelvis"] > 10 * base.terms["pelvis"]  # this walk is nearly level
    assert {k: v for k, v in out.terms.items() if k != "pelvis"} == {
        k: v for k, v in base.terms.items() if k != "pelvis"
    }
