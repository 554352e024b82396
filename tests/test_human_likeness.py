"""The human-likeness checks against walks whose figures are known by construction or measured elsewhere."""

from __future__ import annotations

import json
import math

import pytest
import synthetic_walk as sw
from typer.testing import CliRunner

from gaitsim.analysis import load_cycles
from gaitsim.analysis.human_likeness import assess_human_likeness
from gaitsim.paths import reference_file
from gaitsim_cli.app import app


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    path = sw.write(tmp_path_factory.mktemp("hl") / "synthetic.h5")
    return path, assess_human_likeness(load_cycles(path))


def test_figures_of_the_analytic_walk(synthetic):
    _, h = synthetic
    for side in ("r", "l"):
        q = h.sides[side]
        assert q.cycles >= 3
        assert q.cadence == pytest.approx(120.0, rel=1e-6)  # 1 s strides
        assert q.toe_off_pct == pytest.approx(60.0, abs=0.5)
        # knee = 30 - 28 cos(2 pi x - 0.5) rises over stance after 8 %: its stance minimum is at 10 %
        assert q.stance_knee_min == pytest.approx(30 - 28 * math.cos(0.2 * math.pi - 0.5), abs=1e-6)
        assert q.ankle_at_contact == pytest.approx(2.0, abs=1e-6)  # 2 + 10 sin(0): heel first
        assert q.heel_first_pct == 100.0
        assert q.hip_range == pytest.approx(50.0, abs=0.1)  # 10 + 25 cos: 50 deg peak to peak
        assert q.vgrf_max == pytest.approx(1.2, abs=0.01)  # one half-sine hump of 1.2 BW ...
    words = " ".join(h.misses)
    assert "vGRF" in words  # ... has no mid-stance dip: flagged
    assert "cadence" not in words and "heel-first" not in words and "stance knee" not in words


def test_the_shipped_walk_is_not_human_like_for_the_reasons_measured():
    """The issue's measurements of the paper-recipe walk (free_speed_paper.h5; 0.77 m/s, knee -20 deg...)."""
    paper_walk = reference_file("solutions", "free_speed_paper.h5")
    res = CliRunner().invoke(app, ["quality", str(paper_walk), "--duration", "12", "--json"])
    assert res.exit_code == 1  # not human-like
    h = json.loads(res.output)
    for q in h["sides"].values():
        assert q["stance_knee_min"] < -14  # hyperextended, resting on the knee limit
        assert q["heel_first_pct"] < 20  # toe-first landings
        assert 55 < q["cadence"] < 70  # 63 steps/min
        assert q["hip_range"] > 65  # 72 deg
        assert q["solgas_late_pct"] == 0  # no push-off
    assert 0.7 < h["speed"] < 0.85
    # the ankle kinetics of both legs beside the normal ones of the matched class
    from gaitsim.analysis.kinetics import normal_push_off

    assert set(h["push_off"]) == {"r", "l", "normal"}
    assert h["push_off"]["normal"] == normal_push_off(h["normative_class"]).as_dict()


def test_stepping_in_place_is_not_walking(tmp_path):
    """A walk-like gait at no speed (the analytic walk with its pelvis held still) is flagged."""
    from gaitsim.model import COORDINATES
    from gaitsim.results import write_results

    res = sw.results()
    res.trajectory.qpos[:, COORDINATES.index("pelvis_tx")] = 0.0
    h = assess_human_likeness(load_cycles(write_results(tmp_path / "in_place.h5", res)))
    assert h.speed == pytest.approx(0.0, abs=1e-9)
    assert any("not walking" in m for m in h.misses)


def test_the_heel_first_rule_follows_the_criteria_given(synthetic):
    """The analytic walk lands at +2 deg: heel-first under the default -5 deg rule, not under a +5 deg one."""
    from gaitsim.analysis.human_likeness import HumanLikeCriteria

    path, _ = synthetic
    strict = assess_human_likeness(load_cycles(path), HumanLikeCriteria(heel_first_ankle=5.0))
    assert all(q.heel_first_pct == 0.0 for q in strict.sides.values())
    assert any("heel-first" in m for m in strict.misses)


def test_the_offset_is_split_where_it_is(tmp_path, synthetic):
    """A swing ankle held 10 deg more dorsiflexed (right foot off the ground only) moves the right ankle's
    swing offset by 10 deg and leaves its stance offset, and every other curve's, where it was."""
    import numpy as np

    from gaitsim.model import COORDINATES
    from gaitsim.results import write_results

    _, base = synthetic
    res = sw.results()
    t = res.trajectory.time
    in_swing = (sw.phase(t, "r") >= sw.STANCE / sw.STRIDE) & (t >= sw.FIRST_STRIKE["r"])
    res.trajectory.qpos[in_swing, COORDINATES.index("ankle_angle_r")] += np.radians(10.0)
    h = assess_human_likeness(load_cycles(write_results(tmp_path / "swing_ankle.h5", res)))
    b, q = base.sides["r"], h.sides["r"]
    # swing is points 60..100 of the cycle; the shifted samples are those strictly between toe off (60,
    # where float phase rounding shifts some cycles' sample and not others) and the next strike (100)
    assert 10.0 * 39 / 41 <= q.offset_swing["ankle"] - b.offset_swing["ankle"] <= 10.0 * 40 / 41
    assert q.offset_stance["ankle"] == pytest.approx(b.offset_stance["ankle"], abs=1e-9)
    for joint in ("hip", "knee"):
        assert q.offset_stance[joint] == pytest.approx(b.offset_stance[joint], abs=1e-9)
        assert q.offset_swing[joint] == pytest.approx(b.offset_swing[joint], abs=1e-9)
    # the two parts weigh into the whole-cycle offset by their share of the 101 points (toe off at 60 %)
    for part in (b, q):
        for joint in ("hip", "knee", "ankle"):
            whole = (60 * part.offset_stance[joint] + 41 * part.offset_swing[joint]) / 101
            assert whole == pytest.approx(part.offset[joint], abs=1e-9)


def test_a_pelvis_tilted_forward_is_a_pelvis_offset_not_a_hip_one(tmp_path, synthetic):
    """The whole body pitched 4 deg forward about the pelvis (OpenSim pelvis_tilt −4 deg, every joint
    coordinate unchanged) tilts the pelvis 4 deg anteriorly and the thighs with it: the hip angle (thigh
    relative to the pelvis) keeps its offset, the thigh in the lab (hip − anterior tilt) loses 4 deg."""
    import numpy as np

    from gaitsim.model import COORDINATES
    from gaitsim.results import write_results

    _, base = synthetic
    res = sw.results()
    res.trajectory.qpos[:, COORDINATES.index("pelvis_tilt")] -= np.radians(4.0)
    h = assess_human_likeness(load_cycles(write_results(tmp_path / "pitched.h5", res)))
    for side in ("r", "l"):
        b, q = base.sides[side], h.sides[side]
        for part in ("offset", "offset_stance", "offset_swing"):
            was, now = getattr(b, part), getattr(q, part)
            assert now["pelvis_tilt"] - was["pelvis_tilt"] == pytest.approx(4.0, abs=1e-9)
            assert now["thigh"] - was["thigh"] == pytest.approx(-4.0, abs=1e-9)
            for joint in ("hip", "knee", "ankle"):
                assert now[joint] == pytest.approx(was[joint], abs=1e-9)
        # the thigh's offset is the hip's minus the pelvis's, as the angles are
        assert q.offset["thigh"] == pytest.approx(q.offset["hip"] - q.offset["pelvis_tilt"], abs=1e-12)
