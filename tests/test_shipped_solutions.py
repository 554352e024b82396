"""The shipped solutions walk when replayed (acceptance of the free-speed solution, issue 4)."""

from __future__ import annotations

import functools
import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

from gaitsim.analysis.walk_check import assess_walk
from gaitsim.paths import reference_file
from gaitsim.results import read_results
from gaitsim.simulation.replay import replay

SOLUTIONS = sorted(reference_file("solutions").glob("*.h5"))


@functools.cache
def _replay(path: Path, duration: float | None = None):
    """One replay per solution and horizon for the whole module (the tests only read it)."""
    return replay(path, duration=duration)


FREE = [p for p in SOLUTIONS if p.name.startswith("free_speed")]


def test_a_free_speed_solution_is_shipped():
    assert FREE, "reference_data/solutions/free_speed*.h5 is missing"


@pytest.mark.parametrize("path", FREE, ids=lambda p: p.name)
def test_free_speed_solution_passes_the_walking_acceptance(path):
    """Issue 4 acceptance, by replay of the shipped parameters-only file."""
    src = read_results(path)
    assert src.trajectory is None  # parameters only; time series come back by replay
    res = _replay(path)
    a = assess_walk(res)
    assert not res.fell, res.fall_reason
    assert res.duration == pytest.approx(20.0)  # the full 20 s
    assert a.footsteps >= 20
    assert a.stride_speed_cv < 0.05  # steady: per-stride speed over the last 10 s
    assert max(abs(a.pelvis_tilt_min), abs(a.pelvis_tilt_max)) <= 15.0
    assert a.strides_right >= 2 and a.strides_left >= 2  # both legs step ...
    assert a.stride_time_asymmetry <= 0.10  # ... with right and left stride times within 10 %
    assert a.passed, a.verdict
    # the replay reproduces the reward stored with the solution (bit for bit on its platform: RECORDED)
    assert res.reward["total"] == pytest.approx(src.reward["total"], rel=1e-9)


@pytest.mark.parametrize("path", SOLUTIONS, ids=lambda p: p.name)
def test_every_shipped_solution_replays_its_stored_reward(path):
    src = read_results(path)
    res = _replay(path)
    assert np.isfinite(res.reward["total"])
    assert res.reward["total"] == pytest.approx(src.reward["total"], rel=1e-9)  # see RECORDED
    assert src.provenance.get("model_sha256") == res.provenance["model_sha256"]


#: Each shipped solution's replayed walk as recorded when it was shipped (or, for the oldest, with the code
#: before the issue-9 restructure, commit 14d2c49): the SHA-256 of its time series and events, its state
#: (qpos, OpenSim units: m, rad) at every whole second, and its event counts. Moving code must not change a
#: walk. Bit identity holds only on one platform: glibc's libm picks exp/log variants by CPU, and a walk can
#: differ in the last bits on another machine (seen: `speed_1.45_GAS0.6_SOL0.6` on an AMD EPYC, reward
#: changed at 1.4e-10 relative), so the walk is compared by its sampled states within
#: :data:`STATE_TOLERANCE` — a different walk (a code change that matters) is far outside it. The reward is
#: not part of it: an objective's definition may be corrected (session 15) without the walk changing.
RECORDED = json.loads((Path(__file__).parent / "data" / "shipped_replays.json").read_text())
STATE_TOLERANCE = 1e-6  # m or rad


def _replay_sha256(res) -> str:
    """The walk: time series and events of a replay."""
    h = hashlib.sha256()
    tr = res.trajectory
    for name in ("time", "qpos", "qvel", "grf", "excitation", "activation", "force"):
        h.update(np.ascontiguousarray(getattr(tr, name), dtype=np.float64).tobytes())
    for key in sorted(res.events):
        h.update(key.encode())
        h.update(np.asarray(res.events[key], dtype=np.float64).tobytes())
    return h.hexdigest()


def replay_fingerprint(res) -> dict:
    """What :data:`RECORDED` keeps of a replay (one definition, used by tools/ship_solution.py too)."""
    tr = res.trajectory
    every_second = [int(np.argmin(np.abs(tr.time - t))) for t in np.arange(1.0, tr.time[-1] + 1e-9, 1.0)]
    return {
        "sha256": _replay_sha256(res),
        "qpos_each_second": tr.qpos[every_second].tolist(),
        "events": {key: int(len(v)) for key, v in sorted(res.events.items())},
    }


def test_every_shipped_solution_is_recorded():
    assert sorted(RECORDED) == [p.name for p in SOLUTIONS]


@pytest.mark.parametrize("path", SOLUTIONS, ids=lambda p: p.name)
def test_replay_is_the_walk_recorded_when_shipped(path):
    now, then = replay_fingerprint(_replay(path)), RECORDED[path.name]
    if now["sha256"] == then["sha256"]:
        return  # bit for bit (the platform it was recorded on)
    assert now["events"] == then["events"]
    a, b = np.asarray(now["qpos_each_second"]), np.asarray(then["qpos_each_second"])
    assert a.shape == b.shape
    assert np.max(np.abs(a - b)) <= STATE_TOLERANCE, np.max(np.abs(a - b))


def test_the_free_speed_walk_is_not_hyperextended_and_walks_on_for_60_s(tmp_path):
    """Issue 10's figures of the shipped walk: 1.2-1.5 m/s, stance knee within 5 deg of straight, 60 s, and
    the acceptance's human-likeness rules that it meets (session 12, run H26): joint-angle correlation with
    Schwartz 2008, calf excitation highest in late stance (push-off), no vGRF peak above 1.6 BW."""
    from gaitsim.analysis import load_cycles
    from gaitsim.analysis.human_likeness import assess_human_likeness
    from gaitsim.results import write_results

    path = reference_file("solutions", "free_speed.h5")
    h = assess_human_likeness(load_cycles(write_results(tmp_path / "w.h5", replay(path))))
    assert 1.2 <= h.speed <= 1.5
    for q in h.sides.values():
        assert q.stance_knee_min >= -5.0  # deg, knee flexion +: no hyperextension beyond 5 deg
        assert q.heel_first_pct >= 80.0
        assert 100 <= q.cadence <= 125
        assert q.r["hip"] >= 0.95 and q.r["knee"] >= 0.92 and q.r["ankle"] >= 0.75
        assert q.solgas_late_pct >= 80.0
        assert q.vgrf_max <= 1.6
    long = replay(path, duration=60.0)
    assert not long.fell and long.duration == pytest.approx(60.0)


TARGET = [p for p in SOLUTIONS if read_results(p).target_speed > 0]


@pytest.mark.parametrize("path", TARGET, ids=lambda p: p.name)
def test_target_speed_walks_walk_20_s_at_their_speed_without_hyperextension(path, tmp_path):
    """Issues 10/11: every shipped target-speed walk (sweep and weakness) walks 20 s, its speed over the
    last 10 s within 0.05 m/s of the target; a full-strength walk's stance knee is never more than 5 deg
    hyperextended (issue 10's human-like rule; a weak walk's knee is a result to report, not a rule)."""
    from gaitsim.analysis import load_cycles
    from gaitsim.analysis.human_likeness import assess_human_likeness
    from gaitsim.model import COORDINATES
    from gaitsim.results import write_results
    from gaitsim.walking import window_speed

    res = _replay(path, 20.0)
    assert not res.fell and res.duration == pytest.approx(20.0), res.fall_reason
    tr = res.trajectory
    speed = window_speed(tr.time, tr.qpos[:, COORDINATES.index("pelvis_tx")], start=10.0)
    assert abs(speed - res.target_speed) <= 0.05, speed
    if res.weakness:
        return
    h = assess_human_likeness(load_cycles(write_results(tmp_path / "w.h5", res)))
    for q in h.sides.values():
        assert q.stance_knee_min >= -5.0  # deg, knee flexion +
