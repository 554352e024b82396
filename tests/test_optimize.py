"""Smoke-size CMA-ES runs: deterministic, resumable without changing the result, same on threads and Dask."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from gaitsim.optimize.cmaes import Optimizer, optimize
from gaitsim.optimize.executors import InlineExecutor, make_executor
from gaitsim.optimize.job import checkpoint_path, optimize_to_results
from gaitsim.optimize.space import SearchSpace
from gaitsim.paths import reference_file
from gaitsim.results import read_results
from gaitsim.scenario import Scenario, scenario_from_toml

SMOKE = Scenario(name="smoke").replace(
    task={"duration": 1.0}, optimizer={"popsize": 6, "generations": 3, "seed": 5}
)


def _run(scenario: Scenario, executor=None):
    opt = Optimizer(scenario)
    return optimize(opt, executor or InlineExecutor())


def test_same_seed_same_result():
    a, b = _run(SMOKE), _run(SMOKE)
    assert a.history["best"] == b.history["best"]
    assert a.history["mean"] == b.history["mean"]
    assert np.array_equal(a.best_params, b.best_params)


def test_other_seed_other_start():
    a = _run(SMOKE.replace(optimizer={"generations": 1}))
    b = _run(SMOKE.replace(optimizer={"generations": 1, "seed": 6}))
    assert not np.array_equal(a.best_params, b.best_params)


def test_interrupt_and_resume_gives_the_uninterrupted_result(tmp_path):
    straight = _run(SMOKE)
    ckpt = tmp_path / "run.ckpt"
    first = Optimizer(SMOKE.replace(optimizer={"generations": 1}))
    optimize(first, InlineExecutor(), checkpoint=ckpt)
    resumed = Optimizer.resume(ckpt, SMOKE)  # budget raised to 3 generations
    assert resumed.state.generation == 1
    state = optimize(resumed, InlineExecutor(), checkpoint=ckpt)
    assert state.history["best"] == straight.history["best"]
    assert np.array_equal(state.best_params, straight.best_params)


def test_resume_refuses_another_scenario(tmp_path):
    ckpt = tmp_path / "run.ckpt"
    optimize(Optimizer(SMOKE.replace(optimizer={"generations": 1})), InlineExecutor(), checkpoint=ckpt)
    from gaitsim.errors import ConfigError

    with pytest.raises(ConfigError, match="different scenario"):
        Optimizer.resume(ckpt, SMOKE.replace(task={"duration": 2.0}))


def test_process_pool_matches_inline():
    with make_executor(workers=2) as ex:
        pooled = _run(SMOKE.replace(optimizer={"generations": 2}), ex)
    inline = _run(SMOKE.replace(optimizer={"generations": 2}))
    assert pooled.history["best"] == inline.history["best"]


# Threads share one process (MuJoCo releases the GIL while stepping): every evaluation needs its own
# data buffer, or candidates stepping at the same time corrupt each other's walks.
THREADED = SMOKE.replace(task={"duration": 1.5}, optimizer={"popsize": 4, "generations": 2})


def _assert_same_run(a, b) -> None:
    """Bit for bit: every generation's best and mean reward, and the best parameters."""
    assert a.history["best"] == b.history["best"]
    assert a.history["mean"] == b.history["mean"]
    assert np.array_equal(a.best_params, b.best_params)


def test_thread_pool_matches_inline():
    with ThreadPoolExecutor(4) as ex:
        _assert_same_run(_run(THREADED, ex), _run(THREADED))


def test_dask_worker_with_two_threads_matches_inline():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=True, dashboard_address=None
    ) as lc:
        with make_executor(scheduler=lc.scheduler_address) as ex:
            on_dask = _run(THREADED, ex)
    _assert_same_run(on_dask, _run(THREADED))


def test_random_start_is_uniform_within_bounds():
    space = SearchSpace()
    z = space.random_start(np.random.default_rng(0), 1.0)
    params, init = space.from_unit(z)
    assert space.contains(params, init)
    assert np.allclose(space.to_unit(params, init), z)


def test_optimize_to_results_writes_file_and_replays_identically(tmp_path):
    out = tmp_path / "sim.h5"
    res = optimize_to_results(SMOKE.replace(optimizer={"generations": 2}), out, executor=InlineExecutor())
    back = read_results(out)
    assert back.optimization["best"].shape == (2,)
    assert np.array_equal(back.params, res.params)
    assert checkpoint_path(out).exists()
    # the best reward found during optimization is reproduced by the recorded replay
    assert back.reward["total"] == pytest.approx(max(back.optimization["best"]), abs=1e-9)


def test_patience_stops_a_stalled_run_early():
    # popsize 2 at sigma 1e-3 around one start: improvements stop at once
    s = SMOKE.replace(optimizer={"generations": 50, "patience": 2, "popsize": 2, "sigma0": 0.001})
    state = _run(s)
    assert state.generation < 50
    assert state.generation - state.best_generation == 2


def test_reused_simulation_data_gives_bit_identical_episodes():
    from gaitsim.simulation.rollout import model_for, run_episode

    space = SearchSpace()
    rng = np.random.default_rng(3)
    a_p, a_i = space.from_unit(space.random_start(rng, 0.5))
    b_p, b_i = space.from_unit(space.random_start(rng, 0.5))
    sc = SMOKE.replace(task={"duration": 1.5})
    fresh = run_episode(sc, a_p, a_i, record=True, gm=model_for(sc))  # its own new MjData
    run_episode(sc, b_p, b_i)  # dirties the shared MjData
    reused = run_episode(sc, a_p, a_i, record=True)
    assert reused.reward == fresh.reward
    assert np.array_equal(reused.trajectory.qpos, fresh.trajectory.qpos)


def test_numerical_blow_up_is_a_fall_with_a_reason(tmp_path, monkeypatch):
    from gaitsim.simulation.episode import Episode
    from gaitsim.simulation.rollout import model_for

    monkeypatch.chdir(tmp_path)
    gm = model_for(SMOKE)
    ep = Episode(gm)
    ep.reset(SearchSpace().init.nominal)
    ep.data.qvel[:] = 1e12  # MuJoCo rejects this acceleration and resets the state
    assert ep.step(np.full(18, 0.5)) == "numerical instability (MuJoCo reset the state)"
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()  # no log file dropped in the user's folder
    ep.reset(SearchSpace().init.nominal)  # and the episode can start over cleanly
    assert ep.step(np.full(18, 0.05)) is None


def test_horizon_curriculum_doubles_when_the_best_walks_it_and_resumes_exactly(tmp_path):
    # every candidate survives 0.05 s (nobody falls that fast): the horizon doubles each generation
    sc = SMOKE.replace(task={"duration": 0.2}, optimizer={"start_horizon": 0.05, "generations": 4})
    straight = _run(sc)
    assert straight.history["horizon"] == [0.05, 0.1, 0.2, 0.2]
    assert straight.history["best_duration"][:3] == pytest.approx([0.05, 0.1, 0.2])
    # the best reported is one earned at the full horizon
    assert straight.best_generation >= 3 and straight.best_evaluation.duration == pytest.approx(0.2)
    ckpt = tmp_path / "run.ckpt"
    optimize(Optimizer(sc.replace(optimizer={"generations": 2})), InlineExecutor(), checkpoint=ckpt)
    resumed = optimize(Optimizer.resume(ckpt, sc), InlineExecutor(), checkpoint=ckpt)
    for key in ("best", "mean", "horizon", "best_duration", "sigma"):  # wall times aside
        assert resumed.history[key] == straight.history[key], key
    assert np.array_equal(resumed.best_params, straight.best_params)


def test_narrowed_bounds_hold_every_candidate_and_bad_bounds_are_one_line_errors():
    from gaitsim.errors import ConfigError
    from gaitsim.optimize.space import SearchSpace
    from gaitsim.scenario import Scenario

    narrow = {"GAS_2_FG": 1.0, "TA_5_PG": 1.5}
    s = Scenario().replace(
        task={"duration": 0.3},
        optimizer={"popsize": 8, "sigma0": 1.0, "upper": narrow, "lower": {"SOL_1_FG": 0.5}},
    )
    space = SearchSpace.for_scenario(s)
    table = space.control
    _, candidates = Optimizer(s).ask()  # sigma0 = the whole range: most draws would leave the bounds
    for c in candidates:
        for name, hi in narrow.items():
            assert c.params[table.index(name)] <= hi
        assert c.params[table.index("SOL_1_FG")] >= 0.5
    _, wide = Optimizer(s.replace(optimizer={"upper": {}, "lower": {}})).ask()
    assert max(c.params[table.index("GAS_2_FG")] for c in wide) > 1.0  # without them: outside
    for bad in (
        {"upper": {"GAS_2_FG": 9.0}},
        {"upper": {"NO_SUCH": 1.0}},
        {"lower": {"GAS_2_FG": 2.0}, "upper": {"GAS_2_FG": 1.0}},
    ):
        with pytest.raises(ConfigError, match="optimizer.lower/upper"):
            Scenario().replace(optimizer=bad)


def test_wider_upper_bounds_let_candidates_past_the_table_and_are_checked():
    """``optimizer.wider_upper`` raises a bound above the table's (session 27: ``alpha_delta`` piles up on
    its 3); the unit cube maps onto the raised range, narrowing still applies, a lower "widening" fails."""
    from gaitsim.errors import ConfigError
    from gaitsim.scenario import Scenario

    s = Scenario().replace(
        task={"duration": 0.3},
        optimizer={
            "popsize": 8,
            "sigma0": 1.0,
            "wider_upper": {"alpha_delta": 6.0},
            "upper": {"HFL_3_PG": 2.0},
        },
    )
    table = SearchSpace.for_scenario(s).control
    i = table.index("alpha_delta")
    assert (table.lower[i], table.upper[i]) == (0.0, 6.0)  # the table's 0..3, raised
    assert table.upper[table.index("HFL_3_PG")] == 2.0
    _, candidates = Optimizer(s).ask()
    values = [c.params[i] for c in candidates]
    assert max(values) > 3.0 and max(values) <= 6.0  # sigma0 = the whole range: some past the table's 3
    plain = SearchSpace.for_scenario(s.replace(optimizer={"wider_upper": {}}))
    walk = np.array(plain.control.nominal)
    walk[i] = 3.25  # a hand edit past the table's bound: only the widened space holds it
    init = np.array(plain.init.nominal)
    assert SearchSpace.for_scenario(s).contains(walk, init) and not plain.contains(walk, init)
    for bad in ({"wider_upper": {"alpha_delta": 2.0}}, {"wider_upper": {"NO_SUCH": 4.0}}):
        with pytest.raises(ConfigError, match="wider_upper"):
            Scenario().replace(optimizer=bad)


def test_fit_carries_controller_values_over_by_name_between_option_tables():
    """A seed from one controller configuration starts another at its own values, new options at nominal."""
    from gaitsim.control.parameters import controller_params

    s = Scenario()
    both = SearchSpace.for_scenario(s.replace(controller={"stance_bias": True, "ta_stance": True}))
    ta_only = controller_params(ta_stance=True)
    seed = np.linspace(0.5, 1.5, len(ta_only))  # 37 gains + TA_5_ST, all distinct
    fitted = dict(zip(both.control.names, both.fit(seed, ta_only.names), strict=True))
    assert fitted["TA_5_ST"] == seed[-1]  # not shifted into the stance-bias slots
    assert [fitted[n] for n in ta_only.names[:37]] == list(seed[:37])
    assert fitted["SOL_0_ST"] == 0.1  # the new option's nominal
    plain = SearchSpace.for_scenario(s)
    np.testing.assert_array_equal(plain.fit(seed, ta_only.names), seed[:37])  # the extra value is dropped
    # 38 values are ta_stance's, ta_late_swing's, gas_preswing's, trunk_limit's, ham_hold's or swing_hip's:
    # without names refused, not guessed
    with pytest.raises(ValueError, match="fit 6 controller configurations"):
        plain.fit(seed)
    late = SearchSpace.for_scenario(s.replace(controller={"ta_late_swing": True}))
    fitted = dict(zip(late.control.names, late.fit(seed, ta_only.names), strict=True))
    assert fitted["TA_10_OFF"] == 0.0 and "TA_5_ST" not in fitted  # nominal: the paper's servo
    # a vector of the space's own length is in its layout; 40 values are stance_bias's, late_stance's,
    # three of the six one-parameter options together, or stance_extensors or swing_rf with one of them
    # (2 + 12 + 20 = 34 ways): refused without names, mapped with them
    np.testing.assert_array_equal(late.fit(seed), seed)
    bias = controller_params(stance_bias=True)
    with pytest.raises(ValueError, match="fit 34 controller configurations"):
        both.fit(np.ones(len(bias)))
    assert list(both.fit(np.ones(len(bias)), bias.names)[-1:]) == [1.0]  # TA_5_ST at its nominal
    with pytest.raises(ValueError, match="match no controller configuration"):
        plain.fit(seed[:30])


def test_a_seed_file_of_another_configuration_is_mapped_by_its_own_scenario(tmp_path):
    """``optimizer.start`` from a ta_stance solution into a ta_late_swing search keeps each value's
    meaning: the file's scenario names its 38th value TA_5_ST, which the new table does not have."""
    import dataclasses

    from gaitsim.optimize.job import load_start
    from gaitsim.results import write_results

    src = read_results(reference_file("candidates", "H30.h5"))  # the paper's 37 values, no option
    scen = scenario_from_toml(src.scenario_toml).replace(controller={"ta_stance": True})
    seeded = tmp_path / "ta_stance.h5"
    params = np.concatenate([src.params, [0.4]])
    write_results(seeded, dataclasses.replace(src, params=params, scenario_toml=scen.to_toml()))
    late = SearchSpace.for_scenario(scen.replace(controller={"ta_stance": False, "ta_late_swing": True}))
    got, init = load_start(seeded, late)
    np.testing.assert_array_equal(got, np.concatenate([src.params, [0.0]]))
    np.testing.assert_array_equal(init, src.init_state)


def test_a_checkpoint_from_before_newer_fields_resumes_with_their_defaults(tmp_path):
    import pickle

    ckpt = tmp_path / "old.ckpt"
    first = Optimizer(SMOKE.replace(optimizer={"generations": 1}))
    optimize(first, InlineExecutor(), checkpoint=ckpt)
    payload = pickle.loads(ckpt.read_bytes())
    for name in ("horizon", "generation_bests", "selection"):  # fields added after version 1 checkpoints
        del payload["state"].__dict__[name]
    ckpt.write_bytes(pickle.dumps(payload))
    resumed = Optimizer.resume(ckpt, SMOKE.replace(optimizer={"generations": 2}))
    assert resumed.state.generation_bests == [] and resumed.state.selection is None
    state = optimize(resumed, InlineExecutor())
    assert [g.generation for g in state.generation_bests] == [2]
    assert state.horizon == 0.0 and resumed.horizon == SMOKE.task.duration
