"""The final robust selection: the pool it scores, the winner it ships, recomputed walk by walk."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from gaitsim.errors import ConfigError
from gaitsim.optimize.cmaes import Optimizer, optimize
from gaitsim.optimize.evaluate import generation_trials
from gaitsim.optimize.executors import InlineExecutor
from gaitsim.optimize.job import optimize_to_results
from gaitsim.optimize.selection import (
    FALLBACK_STRIDE,
    PUSH_PHASE_OFFSET,
    SELECTION_STREAM,
    PoolMember,
    member_push_trials,
    most_robust,
    select_robust,
    selection_pool,
)
from gaitsim.results import read_results
from gaitsim.scenario import Scenario
from gaitsim.simulation.rollout import run_episode

SMOKE = Scenario(name="smoke").replace(
    task={"duration": 1.0},
    optimizer={
        "popsize": 6,
        "generations": 4,
        "seed": 5,
        "selection_trials": 3,
        "selection_pool": 2,
        "excitation_noise": 0.05,
        "push_force": 100.0,
    },
)


@pytest.fixture(scope="module")
def finished() -> Optimizer:
    opt = Optimizer(SMOKE)
    optimize(opt, InlineExecutor())
    return opt


def test_the_pool_is_the_mean_the_best_and_the_last_generations_bests(finished):
    pool = selection_pool(finished)
    labels = [label for label, _, _ in pool]
    assert labels[0] == "mean"
    assert labels[1] == "best"
    st = finished.state
    # the best ever is one of the generation bests: it appears once, as "best"
    recent = [f"generation {g.generation}" for g in reversed(st.generation_bests[-2:])]
    best_gen = f"generation {st.best_generation}"
    assert labels[2:] == [lab for lab in recent if lab != best_gen]
    # the mean is CMA-ES's distribution mean mapped through the bounds, not any sampled candidate
    mean_params, _ = finished.space.from_unit(np.clip(finished.es.mean, 0, 1))
    assert np.array_equal(pool[0][1], mean_params)
    assert not any(np.array_equal(pool[0][1], g.params) for g in st.generation_bests)


def _member(label: str, reward: float, falls: int) -> PoolMember:
    return PoolMember(label, np.zeros(1), np.zeros(1), reward, falls, 1.0)


def test_falls_rank_before_the_mean_reward():
    # run C9's case: walking hyperextended costs nearly a fall, so a member falling 8 of 8 trials late
    # out-scored one falling 1 of 8
    pool = [_member("mean", -900.0, 1), _member("best", -850.0, 8), _member("generation 3", -950.0, 1)]
    assert most_robust(pool) == 0
    # among equal falls the mean reward decides; among equal both, the earlier member
    assert most_robust([_member("a", -5.0, 0), _member("b", -1.0, 0), _member("c", -1.0, 0)]) == 1
    assert most_robust([_member("a", -5.0, 2), _member("b", -1.0, 3)]) == 0


def test_a_target_speed_run_ranks_members_off_its_target_last():
    """Run W29's GAS 0.6 pool (session 28, from its stored selection): generation 8's best fell in 2 of 56
    trials at 1.3745 m/s, 0.076 below the 1.45 target; generation 15's in 4 at 1.4518. Within the 0.05 m/s
    band the falls decide as before; outside it a member loses to every member inside, and at free speed
    (no target) the speed does not count."""
    pool = [
        PoolMember("mean", np.zeros(1), np.zeros(1), -798.7, 9, 1.4422, 6),
        PoolMember("generation 15", np.zeros(1), np.zeros(1), -699.8, 4, 1.4518, 7),
        PoolMember("generation 12", np.zeros(1), np.zeros(1), -1038.0, 18, 1.4785, 7),
        PoolMember("generation 8", np.zeros(1), np.zeros(1), -836.1, 2, 1.3745, 7),
    ]
    assert most_robust(pool) == 3 and most_robust(pool, None) == 3
    assert most_robust(pool, 1.45) == 1
    assert most_robust(pool, 1.40) == 3  # 1.3745 is within 0.05 of 1.40: the falls decide again
    # every member off target: the falls decide among them
    assert most_robust(pool, 1.80) == 3
    # just inside the band (0.049 m/s slow) a member is on target
    near = [pool[0], PoolMember("near", np.zeros(1), np.zeros(1), -1.0, 0, 1.401, 0)]
    assert most_robust(near, 1.45) == 1


def test_the_winner_falls_least_then_scores_highest_recomputed_walk_by_walk(finished):
    sel = select_robust(finished, InlineExecutor())
    span = finished.space.init.upper - finished.space.init.lower
    trials = generation_trials(SMOKE, SELECTION_STREAM, span, count=3)
    assert len(trials) == 3 and trials[0].perturbation is None
    assert all(t.perturbation is not None and np.any(t.offset != 0) for t in trials[1:])
    expected, falls = [], []
    for m in sel.pool:
        outs = [run_episode(SMOKE, m.params, m.init + t.offset, perturbation=t.perturbation) for t in trials]
        expected.append(np.mean([o.reward for o in outs]))
        falls.append(sum(o.fell for o in outs))
    assert [m.reward for m in sel.pool] == pytest.approx(expected, abs=1e-9)
    assert [m.falls for m in sel.pool] == falls
    fewest = [k for k in range(len(falls)) if falls[k] == min(falls)]
    assert sel.chosen == max(fewest, key=lambda k: expected[k])
    # the pool's rewards differ, so the choice means something
    assert len(set(np.round(expected, 6))) > 1


def test_selection_is_the_same_on_threads(finished):
    inline = select_robust(finished, InlineExecutor())
    with ThreadPoolExecutor(3) as ex:
        threaded = select_robust(finished, ex)
    assert [m.reward for m in threaded.pool] == [m.reward for m in inline.pool]
    assert threaded.chosen == inline.chosen


def test_the_results_file_ships_the_winner_and_names_it(tmp_path):
    out = tmp_path / "sim.h5"
    optimize_to_results(SMOKE, out, executor=InlineExecutor())
    back = read_results(out)
    prov = back.provenance
    scores = prov["selection"]
    winner = min(scores, key=lambda m: (m["falls"], -m["reward"]))
    assert prov["selected"] == winner["label"]
    assert prov["selection_trials"] == 3
    # the shipped walk is the winner's unperturbed walk, replayed
    again = run_episode(SMOKE, back.params, back.init_state)
    assert back.reward["total"] == pytest.approx(again.reward, abs=1e-9)
    # the file holds the winner's parameters: the best sample's when it won, another member's when the
    # selection overruled it (which of the two happens in this smoke run depends on the platform's libm:
    # the walks are chaotic, and on an AMD EPYC the best sample wins where it lost elsewhere; the
    # overruling itself is tested on a constructed pool in test_most_robust_*)
    opt = Optimizer.resume(out.with_name(out.name + ".ckpt"), SMOKE)
    same = np.array_equal(back.params, opt.state.best_params)
    assert same == (winner["label"] == "best")
    assert opt.state.selection.winner.label == winner["label"]  # kept in the checkpoint


def test_no_selection_ships_the_best_sample(tmp_path):
    out = tmp_path / "sim.h5"
    optimize_to_results(SMOKE.replace(optimizer={"selection_trials": 0}), out, executor=InlineExecutor())
    back = read_results(out)
    assert "selected" not in back.provenance
    assert back.reward["total"] == pytest.approx(max(back.optimization["best"]), abs=1e-9)


def _judged(label: str, reward: float, falls: int, misses: int | None) -> PoolMember:
    return PoolMember(label, np.zeros(1), np.zeros(1), reward, falls, 1.0, misses)


def test_human_likeness_ranks_between_falls_and_reward():
    # run W10's case: among 0-of-8 fallers the highest reward missed 13 rules, a lower one 8
    pool = [
        _judged("mean", -161.6, 0, 13),
        _judged("generation 13", -188.2, 0, 9),
        _judged("g9", -197.0, 0, 8),
    ]
    assert most_robust(pool) == 2
    # falls still come first: a member missing fewer rules but falling more often loses
    assert most_robust([_judged("a", -300.0, 1, 2), _judged("b", -400.0, 0, 12)]) == 1
    # equal misses: the reward decides, as without judging
    assert most_robust([_judged("a", -300.0, 0, 8), _judged("b", -200.0, 0, 8)]) == 1


def _fake_judge(job) -> int:
    """Misses made up from the parameters (a stand-in: a 1 s smoke walk has no gait cycle to judge)."""
    _, params, _ = job
    return int(np.floor(np.sum(params) * 1000.0)) % 5


def test_the_judged_selection_asks_the_judge_and_records_its_counts(finished, tmp_path):
    judged = Optimizer(SMOKE.replace(optimizer={"selection_rank": "human_likeness"}), state=finished.state)
    sel = select_robust(judged, InlineExecutor(), _fake_judge)
    expected = [_fake_judge((SMOKE, m.params, m.init)) for m in sel.pool]
    assert [m.misses for m in sel.pool] == expected
    best = min(range(len(sel.pool)), key=lambda k: (sel.pool[k].falls, expected[k], -sel.pool[k].reward, k))
    assert sel.chosen == best
    # the trials are the unjudged selection's: judging only re-ranks
    plain = select_robust(finished, InlineExecutor())
    assert [m.reward for m in sel.pool] == [m.reward for m in plain.pool]
    assert all(m.misses is None for m in plain.pool)


def test_a_judged_selection_without_a_judge_is_a_config_error(finished):
    from gaitsim.errors import ConfigError

    judged = Optimizer(SMOKE.replace(optimizer={"selection_rank": "human_likeness"}), state=finished.state)
    with pytest.raises(ConfigError, match="needs a judge"):
        select_robust(judged, InlineExecutor())


def test_the_results_file_records_each_members_misses(tmp_path):
    out = tmp_path / "sim.h5"
    scenario = SMOKE.replace(optimizer={"selection_rank": "human_likeness"})
    optimize_to_results(scenario, out, executor=InlineExecutor(), judge=_fake_judge)
    scores = read_results(out).provenance["selection"]
    assert all("misses" in m for m in scores)
    winner = min(scores, key=lambda m: (m["falls"], m["misses"], -m["reward"]))
    assert read_results(out).provenance["selected"] == winner["label"]


def test_count_misses_is_the_human_likeness_of_the_replayed_walk(tmp_path):
    """The judge the CLI hands in, against the rules applied to `gaitsim replay`'s walk of the same file."""
    from gaitsim.analysis import load_cycles
    from gaitsim.analysis.candidates import count_misses
    from gaitsim.analysis.human_likeness import assess_human_likeness
    from gaitsim.paths import reference_file
    from gaitsim.results import write_results
    from gaitsim.simulation.replay import replay

    path = reference_file("solutions", "speed_1.45.h5")
    shipped = read_results(path)
    scenario = shipped.scenario.replace(task={"duration": 8.0})
    walk = write_results(tmp_path / "w.h5", replay(path, duration=8.0))
    expected = len(assess_human_likeness(load_cycles(walk)).misses)
    assert 0 < expected < 22  # a walk that misses some rules: the count means something
    assert count_misses((scenario, shipped.params, shipped.init_state)) == expected


def _right_strikes(time: np.ndarray, grf_y: np.ndarray, threshold: float) -> np.ndarray:
    """Upward crossings of ``threshold`` by the right foot's vertical GRF, interpolated, that begin a loaded
    interval of at least 0.1 s (a swing foot's taps are not strikes)."""
    loaded = grf_y > threshold
    up = np.flatnonzero(~loaded[:-1] & loaded[1:])
    down = np.flatnonzero(loaded[:-1] & ~loaded[1:])
    stance = [k for k in up if (d := down[down > k]).size == 0 or time[d[0]] - time[k] >= 0.1]
    k = np.asarray(stance)
    frac = (threshold - grf_y[k]) / (grf_y[k + 1] - grf_y[k])
    return time[k] + frac * (time[k + 1] - time[k])


def test_selection_pushes_fall_between_the_push_tests_phases_of_the_members_own_stride():
    """``selection_push_phases`` N: 2N walks from the member's own initial state, nothing else disturbed, one
    push of ``push_force`` N (0.1 s) each at phases (k + 0.5)/N of its undisturbed stride — from its first
    right strike after 5 s, the median right stride time long (recomputed here from the walk's GRF) — both
    ways; a member without a stride (its task ends before 5 s) is pushed over a 1.2 s stride from 5 s."""
    from gaitsim.model import build_model
    from gaitsim.paths import reference_file

    walk = read_results(reference_file("solutions", "speed_1.45.h5"))
    s = walk.scenario.replace(task={"duration": 9.0}, optimizer={"selection_push_phases": 4})
    trials = member_push_trials((s, walk.params, walk.init_state))
    tr = run_episode(s, walk.params, walk.init_state, record=True).trajectory
    strikes = _right_strikes(tr.time, tr.grf[:, 0, 1], 0.1 * build_model().body_weight)
    later = strikes[strikes >= 5.0]
    start, period = later[0], np.median(np.diff(later))
    assert 0.9 < period < 1.3 and len(trials) == 8  # ~1.05 s: the 1.45 m/s walk's stride
    expected = [(start + period * (k + 0.5) / 4, f, 0.1) for k in range(4) for f in (100.0, -100.0)]
    got = [(p.time, p.force, p.duration) for (p,) in (t.perturbation.pushes for t in trials)]
    assert np.allclose(got, expected, atol=1e-9)
    assert all(not t.offset.any() and t.perturbation.excitation_noise == 0.0 for t in trials)
    short = s.replace(task={"duration": 4.0})
    unstrided = member_push_trials((short, walk.params, walk.init_state))
    fallback = [t.perturbation.pushes[0].time for t in unstrided]
    assert fallback[::2] == [5.0 + 1.2 * (k + PUSH_PHASE_OFFSET) / 4 for k in range(4)]
    assert FALLBACK_STRIDE.start == 5.0 and FALLBACK_STRIDE.period == 1.2
    assert member_push_trials((SMOKE, walk.params, walk.init_state)) == ()  # off by default
    for bad in ({"selection_push_phases": -1}, {"selection_push_phases": 2, "selection_trials": 0}):
        with pytest.raises(ConfigError, match="selection_push_phases"):
            SMOKE.replace(optimizer=bad)


def test_a_selection_with_pushes_counts_the_pushed_walks_falls():
    """The shipped 1.45 m/s walk as the pool's only member (the start, before any generation): unpushed it
    walks, so every fall counted is a pushed walk's — recomputed walk by walk with the push applied."""
    from gaitsim.optimize.job import start_point
    from gaitsim.optimize.space import SearchSpace
    from gaitsim.paths import reference_file

    path = reference_file("solutions", "speed_1.45.h5")
    walk = read_results(path)
    base = walk.scenario.replace(
        task={"duration": 8.0},
        optimizer={"selection_trials": 1, "selection_rank": "reward", "push_force": 1500.0},
    )
    pushed = base.replace(optimizer={"selection_push_phases": 2})
    start = start_point(str(path), SearchSpace.for_scenario(pushed))
    quiet = select_robust(Optimizer(base, start=start), InlineExecutor())
    loud = select_robust(Optimizer(pushed, start=start), InlineExecutor())
    assert [m.label for m in loud.pool] == ["mean"] and (quiet.trials, loud.trials) == (1, 5)
    member = loud.winner
    expected = sum(
        run_episode(pushed, member.params, member.init, perturbation=tr.perturbation).fell
        for tr in member_push_trials((pushed, member.params, member.init))
    )
    assert quiet.winner.falls == 0 and expected >= 1
    assert loud.winner.falls == expected
