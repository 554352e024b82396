"""A synthetic walk written as a real results file, whose gait numbers are known by construction.

Other report tests import :func:`write_walk`. The tests here check the report states those numbers
(stride time, speed, stance) and the scenario exactly as constructed, through the real analysis.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitsim.model import MUSCLE_NAMES
from gaitsim.report.content import build_report
from gaitsim.report.inputs import load_input
from gaitsim.results import COORDINATE_NAMES, Results, Trajectory, write_results
from gaitsim.scenario import Scenario

STRIDE_S = 1.1
FIRST_STRIKE_S = 0.2
STANCE_FRACTION = 0.6
BODY_MASS = 75.0
RATE_HZ = 100.0


def write_walk(
    path: Path,
    *,
    speed: float = 1.25,
    strides: int = 4,
    weakness: dict[str, float] | None = None,
    target_speed: float = 0.0,  # m/s; 0 = free speed
    knee_peak_deg: float = 60.0,
    generations: int = 0,
    scenario_name: str = "synthetic",
    provenance: dict | None = None,
) -> Path:
    """A results file of a perfectly periodic walk: stride 1.1 s, stance 60 %, pelvis at ``speed`` m/s.

    Clinical curves (deg) over phase p of each leg's cycle: hip 15 + 25 cos 2πp, knee
    (peak/2)(1 − cos 2π(p − 0.2))·, ankle 8 sin 2πp, pelvis tilt 10 (anterior); the left leg lags half
    a stride. Stored in OpenSim signs (knee and pelvis tilt negated), as a simulation writes them.
    """
    duration = FIRST_STRIKE_S + (strides + 0.6) * STRIDE_S
    t = np.arange(0.0, duration, 1.0 / RATE_HZ)
    qpos = np.zeros((t.size, len(COORDINATE_NAMES)))
    col = {n: i for i, n in enumerate(COORDINATE_NAMES)}
    qpos[:, col["pelvis_tx"]] = speed * t
    qpos[:, col["pelvis_ty"]] = 0.94
    qpos[:, col["pelvis_tilt"]] = -np.radians(10.0)
    grf = np.zeros((t.size, 2, 2))
    weight = BODY_MASS * 9.80665
    events: dict[str, np.ndarray] = {}
    for s, (side, lag) in enumerate((("r", 0.0), ("l", 0.5))):
        phase = ((t - FIRST_STRIKE_S) / STRIDE_S - lag) % 1.0
        qpos[:, col[f"hip_flexion_{side}"]] = np.radians(15 + 25 * np.cos(2 * np.pi * phase))
        knee = 0.5 * knee_peak_deg * (1 - np.cos(2 * np.pi * np.clip((phase - 0.2) / 0.8, 0, 1)))
        qpos[:, col[f"knee_angle_{side}"]] = -np.radians(knee)
        qpos[:, col[f"ankle_angle_{side}"]] = np.radians(8 * np.sin(2 * np.pi * phase))
        stance = (phase < STANCE_FRACTION) & (t >= FIRST_STRIKE_S + lag * STRIDE_S - 1e-9)
        grf[:, s, 1] = np.where(stance, weight * np.sin(np.pi * phase / STANCE_FRACTION) + 0.3 * weight, 0.0)
        grf[:, s, 0] = np.where(stance, -0.2 * weight * np.sin(2 * np.pi * phase / STANCE_FRACTION), 0.0)
        strikes = FIRST_STRIKE_S + (np.arange(strides + 1) + lag) * STRIDE_S
        events[f"foot_strike_{side}"] = strikes[strikes < t[-1]]
        offs = strikes + STANCE_FRACTION * STRIDE_S
        events[f"foot_off_{side}"] = offs[offs < t[-1]]
    excitation = np.zeros((t.size, len(MUSCLE_NAMES)))
    for j in range(len(MUSCLE_NAMES)):
        excitation[:, j] = 0.5 + 0.4 * np.sin(2 * np.pi * (t - FIRST_STRIKE_S) / STRIDE_S + j)
    trajectory = Trajectory(
        time=t,
        qpos=qpos,
        qvel=np.gradient(qpos, t, axis=0),
        grf=grf,
        excitation=excitation,
        activation=excitation,
        force=excitation * 1000.0,
    )
    gens = np.arange(1, generations + 1, dtype=float)
    optimization = (
        {"best": 100 - 90 * np.exp(-gens / 10), "mean": 80 - 90 * np.exp(-gens / 10)} if generations else {}
    )
    scenario = Scenario(name=scenario_name).replace(
        task={"target_speed": target_speed}, model={"weakness": dict(weakness or {})}, optimizer={"seed": 7}
    )
    res = Results(
        scenario_toml=scenario.to_toml(),
        params=np.ones(37),
        init_state=np.zeros(12),
        duration=float(t[-1]),
        body_mass=BODY_MASS,
        body_weight=weight,
        muscle_names=MUSCLE_NAMES,
        reward={"total": 1.0},
        trajectory=trajectory,
        events=events,
        optimization=optimization,
        provenance=dict(provenance or {}),
    )
    return write_results(path, res)


def _cells(report, section_id: str) -> dict[str, tuple[str, ...]]:
    table = report.section(section_id).tables[0]
    return {row[0]: row[1:] for row in table.rows}


def test_spatiotemporal_table_states_the_constructed_walk(tmp_path):
    walk = write_walk(tmp_path / "walk.h5", speed=1.25)
    report = build_report([walk], animate=False, date="2000-01-01")
    cells = _cells(report, "spatiotemporal")
    # right, left, normal: stride 1.1 s, 1.25 m/s, stride length 1.25 * 1.1 m, stance 60 %,
    # cadence 2 steps per 1.1 s stride = 109.1 steps/min.
    assert cells["Stride time (s)"][:2] == ("1.100", "1.100")
    assert cells["Walking speed (m/s)"][:2] == ("1.25", "1.25")
    assert cells["Stride length (m)"][:2] == ("1.38", "1.38")
    assert cells["Stance (% gait cycle)"][:2] == ("60.0", "60.0")
    assert cells["Cadence (steps/min)"][:2] == ("109.1", "109.1")
    assert report.section("spatiotemporal").tables[0].header[-1] == "normal (Schwartz 2008 Free)"


def test_inputs_table_names_scenario_hash_and_cycles(tmp_path):
    import hashlib

    walk = write_walk(tmp_path / "weak.h5", weakness={"SOL": 0.6}, strides=4)
    report = build_report([walk], animate=False, date="2000-01-01")
    row = report.section("inputs").tables[0].rows[0]
    assert row[1] == "weak.h5"
    assert row[3] == hashlib.sha256(walk.read_bytes()).hexdigest()[:16]
    assert row[5] == "SOL 60 % Fmax"
    # walk ends at 0.2 + 4.6 * 1.1 = 5.26 s: right strikes 0.2 … 4.6 s and left 0.75 … 5.15 s, 5 each
    assert row[8] == "4/4"
    assert dict(report.header)["Scenario"] == "synthetic: free speed, weakness SOL 60 % Fmax"
    assert report.date == "2000-01-01"


def test_a_replay_shows_the_history_of_the_solution_it_replayed(tmp_path):
    solution = write_walk(tmp_path / "solution.h5", generations=12)
    replay = write_walk(tmp_path / "replay.h5", provenance={"kind": "replay", "solution": str(solution)})
    inp = load_input(replay)
    assert inp.simulation.best.size == 12
    np.testing.assert_allclose(inp.simulation.best[:2], 100 - 90 * np.exp(-np.array([1.0, 2.0]) / 10))
    solution.unlink()  # gone: the report says so instead of failing
    report = build_report([replay], animate=False, date="2000-01-01")
    assert report.section("convergence").draw is None
    assert "Not available" in report.section("convergence").text
