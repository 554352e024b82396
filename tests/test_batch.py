"""Batches: the planned grid, its names and order, bad files named; in-process = Dask; resumption; the CLI."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from counting_executor import CountingExecutor
from typer.testing import CliRunner

from gaitsim.errors import ConfigError
from gaitsim.optimize.batch import Batch, ConditionSpec, load_batch, plan_batch, run_batch
from gaitsim.optimize.executors import InlineExecutor
from gaitsim.optimize.job import checkpoint_path, optimize_to_results
from gaitsim.paths import reference_file
from gaitsim.results import read_results
from gaitsim.scenario import Scenario
from gaitsim.simulation.replay import replay
from gaitsim_cli.app import app

# tiny rigid runs (~0.3 s a condition); at seed 3 the normal condition walks its 0.5 s, SOL 0.6 falls
SMOKE = Scenario(name="smoke").replace(
    task={"duration": 0.5}, optimizer={"popsize": 4, "generations": 2, "seed": 3}
)
TWO = Batch(scenario=SMOKE, weakness=({}, {"SOL": 0.6}))
SMOKE_W_KNEE = Scenario().objective.w_knee


# --- planning ------------------------------------------------------------------------------------------


def test_plan_is_speeds_x_weakness_x_seeds_named_by_condition(tmp_path):
    batch = Batch(scenario=SMOKE, speeds=(1.2, 0.0), seeds=(1, 2), weakness=({}, {"SOL": 0.6}))
    plan = plan_batch(batch, tmp_path)
    assert [c.name for c in plan] == [
        "speed_1.20_s1",
        "speed_1.20_s2",
        "speed_1.20_SOL0.6_s1",
        "speed_1.20_SOL0.6_s2",
        "free_speed_s1",
        "free_speed_s2",
        "free_speed_SOL0.6_s1",
        "free_speed_SOL0.6_s2",
    ]
    last = plan[-1]
    assert last.output == tmp_path / "free_speed_SOL0.6_s2.h5"
    assert last.scenario.name == last.name
    assert (last.scenario.task.target_speed, last.scenario.optimizer.seed) == (0.0, 2)
    assert last.scenario.model.weakness == {"SOL": 0.6}
    assert last.scenario.optimizer.generations == 2 and last.after is None
    # one seed: no seed in the names; nothing listed: the scenario's speed, seed and weakness
    assert [c.name for c in plan_batch(Batch(scenario=SMOKE, seeds=(4,)), tmp_path)] == ["free_speed"]


def test_a_condition_seeded_from_another_comes_after_it(tmp_path):
    batch = Batch(
        scenario=SMOKE,
        speeds=(1.2, 1.4),
        weakness=({"GAS": 0.6, "SOL": 0.6},),
        conditions=(
            ConditionSpec(weakness={"SOL": 0.2}, speed=1.2, start="@speed_1.20_SOL0.3"),  # by name
            ConditionSpec(weakness={"SOL": 0.3, "GAS": 0.3}, start="@SOL0.6_GAS0.6"),  # by weakness
            ConditionSpec(weakness={"SOL": 0.3}, speed=1.2),
        ),
    )
    plan = plan_batch(batch, tmp_path)
    assert [c.name for c in plan] == [
        "speed_1.20_GAS0.6_SOL0.6",
        "speed_1.40_GAS0.6_SOL0.6",
        "speed_1.20_SOL0.3",
        "speed_1.20_SOL0.2",
        "speed_1.20_GAS0.3_SOL0.3",
        "speed_1.40_GAS0.3_SOL0.3",
    ]
    by_name = {c.name: c for c in plan}
    for name, parent in [
        ("speed_1.20_SOL0.2", "speed_1.20_SOL0.3"),
        ("speed_1.20_GAS0.3_SOL0.3", "speed_1.20_GAS0.6_SOL0.6"),  # the one at its own speed
        ("speed_1.40_GAS0.3_SOL0.3", "speed_1.40_GAS0.6_SOL0.6"),
    ]:
        assert by_name[name].after == parent
        assert by_name[name].scenario.optimizer.start == str((tmp_path / f"{parent}.h5").resolve())
    assert by_name["speed_1.20_SOL0.3"].scenario.optimizer.start == "random"


def test_the_shipped_weakness_set_plans_the_papers_runs(tmp_path):
    plan = plan_batch(load_batch(reference_file("batches", "weakness_set.toml")), tmp_path)
    assert [c.name for c in plan] == [
        "speed_1.45_SOL0.8",
        "speed_1.45_SOL0.6",
        "speed_1.45_GAS0.8",
        "speed_1.45_GAS0.6",
        "speed_1.45_GAS0.6_SOL0.6",
        "speed_1.45_GAS0.3_SOL0.3",
    ]  # the full-strength control is the shipped speed_1.45.h5 itself
    by_name = {c.name: c.scenario for c in plan}
    # every condition is one stage of exactly what `gaitsim simulate --weak` runs on defaults (session 29,
    # run W30, from run KN3) from the 1.45 m/s walk; the severe case from the committed SOL+GAS 0.45 walk
    # (its second stage) with a fall charged 3x (session 25: no walk was found without)
    from gaitsim.optimize.defaults import default_scenario

    walk = reference_file("solutions", "speed_1.45.h5").resolve()
    middle = reference_file("candidates", "W30_speed_1.45_GAS0.45_SOL0.45_stage2.h5").resolve()
    for name, scenario in by_name.items():
        planned = scenario.to_dict()
        severe = name == "speed_1.45_GAS0.3_SOL0.3"
        default = default_scenario(weakness=scenario.model.weakness, start=middle if severe else None)
        if severe:
            default = default.replace(objective={"w_fall": 3000.0})
        default = default.to_dict()
        assert Path(planned["optimizer"].pop("start")).resolve() == (middle if severe else walk), name
        default["optimizer"].pop("start")
        assert planned == default, name
    # the weakness recipe: 6 walks per candidate, sigma0 0.01, 16 selection trials and 40 pushed walks per
    # pool member, walk_target.toml's speed term (1000) and fall charge (2000)
    assert {(s.optimizer.evaluations, s.optimizer.selection_trials) for s in by_name.values()} == {(6, 16)}
    assert {(s.optimizer.sigma0, s.optimizer.selection_push_phases) for s in by_name.values()} == {(0.01, 20)}
    assert {s.objective.w_speed for s in by_name.values()} == {1000.0}
    assert [s.objective.w_fall for s in by_name.values()] == [2000.0] * 5 + [3000.0]
    assert all(s.optimizer.selection_rank == "human_likeness" for s in by_name.values())  # walk_target.toml's
    assert {c.scenario.task.target_speed for c in plan} == {1.45}
    assert {c.scenario.model.muscle for c in plan} == {"compliant"}  # walk_target.toml
    # the 1.45 m/s walk's controller options (walk_target.toml's), without which its parameters are
    # another walk
    controllers = [c.scenario.controller for c in plan]
    assert all(k.ta_stance and k.gas_preswing and k.late_stance and k.stance_extensors for k in controllers)
    assert all(k.swing_rf and k.ham_hold and not k.swing_hip for k in controllers)


def test_the_shipped_speed_sweep_plans_each_speed_from_its_neighbour_s_chain(tmp_path):
    plan = plan_batch(load_batch(reference_file("batches", "speed_sweep.toml")), tmp_path)
    by_name = {c.name: c.scenario for c in plan}
    assert list(by_name) == ["speed_1.27", "speed_1.10", "speed_1.62", "speed_1.80", "speed_0.80"]
    assert [s.task.target_speed for s in by_name.values()] == [1.27, 1.1, 1.62, 1.8, 0.8]
    starts = {n: Path(s.optimizer.start).name for n, s in by_name.items()}
    assert starts == {
        "speed_1.27": "LS1.h5",  # the 1.45 m/s walk of sessions 19-23
        "speed_1.10": "S19_speed_1.10.h5",
        "speed_1.62": "U22.h5",
        "speed_1.80": "V2.h5",
        "speed_0.80": "S080c.h5",
    }
    # the 1.62 stage's harder recipe touches only its own condition, and keeps the family's other bounds
    fast, slow = by_name["speed_1.62"].optimizer, by_name["speed_1.27"].optimizer
    assert (fast.selection_trials, slow.selection_trials) == (16, 8)
    assert fast.lower["SOL_1_FG"] == 0.2 and slow.lower["SOL_1_FG"] == 0.59
    assert fast.lower["knee_tgt"] == slow.lower["knee_tgt"] == 0.45
    assert fast.upper["theta_tgt"] == 1.6 and slow.upper["theta_tgt"] == 1.2


def _same_solution(a: Path, b: Path) -> bool:
    ra, rb = read_results(a), read_results(b)
    return np.array_equal(ra.params, rb.params) and np.array_equal(ra.init_state, rb.init_state)


@pytest.mark.parametrize("batch", ["weakness_set.toml", "speed_sweep.toml"])
def test_each_shipped_file_is_what_its_batch_plans_for_it(tmp_path, batch):
    """A shipped batch file records how every shipped condition ran: the same scenario, and a start holding
    the same solution (a shipped file names its start relative to the repository, the plan absolutely)."""
    from gaitsim.model.weakness import resolve_weakness
    from gaitsim.optimize.defaults import resolve_start
    from gaitsim.scenario import load_scenario

    for c in plan_batch(load_batch(reference_file("batches", batch)), tmp_path):
        planned = c.scenario.to_dict()
        shipped = load_scenario(reference_file("solutions", f"{c.name}.toml")).to_dict()
        assert resolve_weakness(planned["model"].pop("weakness")) == resolve_weakness(
            shipped["model"].pop("weakness")
        )
        starts = (
            Path(planned["optimizer"].pop("start")),
            Path(resolve_start(shipped["optimizer"].pop("start"))),
        )
        assert _same_solution(*starts), (c.name, starts)
        planned.pop("name"), shipped.pop("name")
        assert planned == shipped, c.name


@pytest.fixture
def smoke_scenario(tmp_path):
    (tmp_path / "smoke.toml").write_text(SMOKE.to_toml())  # found beside the batch file, not in cwd
    return tmp_path / "smoke.toml"


def test_files_are_found_beside_the_batch_file(tmp_path, smoke_scenario, monkeypatch):
    (tmp_path / "seed.h5").write_bytes(b"")  # only looked for when planning
    (tmp_path / "b.toml").write_text('scenario = "smoke.toml"\nstart = "seed.h5"\nspeeds = [1.3]\n')
    monkeypatch.chdir(tmp_path.parent)
    batch = load_batch(tmp_path / "b.toml")
    assert batch.name == "b" and batch.scenario.task.duration == 0.5  # smoke.toml
    [c] = plan_batch(batch, "out")
    assert c.scenario.optimizer.start == str((tmp_path / "seed.h5").resolve())
    assert c.output == Path("out") / "speed_1.30.h5"


def test_a_condition_s_set_applies_to_it_alone_on_top_of_the_batch_s(tmp_path, smoke_scenario):
    (tmp_path / "b.toml").write_text(
        'scenario = "smoke.toml"\nweakness = [{}]\n[set]\noptimizer = {evaluations = 2, popsize = 6}\n'
        "[[condition]]\nweakness = {SOL = 0.6}\n"
        "set = {optimizer = {evaluations = 3}, objective = {w_knee = 7.0}}\n"
    )
    normal, weak = plan_batch(load_batch(tmp_path / "b.toml"), tmp_path / "out")
    assert (normal.scenario.optimizer.evaluations, normal.scenario.objective.w_knee) == (2, SMOKE_W_KNEE)
    assert (weak.scenario.optimizer.evaluations, weak.scenario.objective.w_knee) == (3, 7.0)
    # the batch's [set] still holds where the condition's set is silent; the condition's own values stand
    assert weak.scenario.optimizer.popsize == 6 and weak.scenario.model.weakness == {"SOL": 0.6}


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ('scenario = "nope.toml"', "scenario file not found: nope.toml"),
        ("speeds = [1.45]", "no base scenario"),
        ('scenario = "smoke.toml"\nspeed = [1.45]', "unknown key(s) ['speed']"),
        ('scenario = "smoke.toml"\nspeeds = 1.45', "speeds must be a list"),
        ('scenario = "smoke.toml"\nseeds = [1.5]', "seeds item must be an integer"),
        ('scenario = "smoke.toml"\nspeeds = [7]', "speeds must be in [0, 5)"),
        ('scenario = "smoke.toml"\nweakness = [{SOLEUS = 0.6}]', "unknown muscle 'SOLEUS'"),
        ('scenario = "smoke.toml"\nweakness = [{SOL = 1.5}]', "(0, 1]"),
        ('scenario = "smoke.toml"\nweakness = [{}, {}]', "listed twice"),
        ('scenario = "smoke.toml"\nstart = "missing.h5"', "start solution not found: missing.h5"),
        ('scenario = "smoke.toml"\n[set]\noptimizer = {popsiz = 4}', "[set]: unknown key(s) ['popsiz']"),
        ('scenario = "smoke.toml"\n[[condition]]\nseed = "one"', "[[condition]] 1 seed must be an integer"),
        (
            'scenario = "smoke.toml"\n[[condition]]\nweakness = {SOL = 0.5}\n'
            "set = {optimizer = {evaluatons = 3}}",
            "[[condition]] 1 set: unknown key(s) ['evaluatons']",
        ),
        (
            'scenario = "smoke.toml"\n[[condition]]\nweakness = {SOL = 0.5}\nstart = "@nothing"',
            "names none of the conditions",
        ),
        (
            'scenario = "smoke.toml"\n[[condition]]\nweakness = {SOL = 0.5}\nstart = "@SOL0.4"\n'
            '[[condition]]\nweakness = {SOL = 0.4}\nstart = "@SOL0.5"',
            "start from each other's output",
        ),
        ('scenario = "smoke.toml"\nspeeds = [', "not valid TOML"),
    ],
)
def test_a_bad_batch_file_is_one_error_naming_it(tmp_path, smoke_scenario, text, problem):
    path = tmp_path / "bad.toml"
    path.write_text(text + "\n")
    with pytest.raises(ConfigError) as err:
        plan_batch(load_batch(path), tmp_path / "out")
    assert str(err.value).startswith(f"{path}: ")
    assert problem in str(err.value)
    assert "\n" not in str(err.value)


# --- running ---------------------------------------------------------------------------------------------


def test_smoke_batch_on_a_two_thread_dask_worker_matches_in_process(tmp_path):
    distributed = pytest.importorskip("distributed")
    inline = run_batch(plan_batch(TWO, tmp_path / "inline"), executor=InlineExecutor())
    with (
        distributed.LocalCluster(
            n_workers=1, threads_per_worker=2, processes=True, dashboard_address=None
        ) as lc,
        distributed.Client(lc) as client,
    ):
        on_dask = run_batch(plan_batch(TWO, tmp_path / "dask"), executor=client.get_executor())
    assert len(inline) == len(on_dask) == 2
    for a, b in zip(inline, on_dask, strict=True):
        assert np.array_equal(a.optimization["best"], b.optimization["best"])  # every generation's best
        assert np.array_equal(a.optimization["mean"], b.optimization["mean"])
        assert np.array_equal(a.params, b.params) and np.array_equal(a.init_state, b.init_state)
    assert [r.weakness for r in on_dask] == [{}, {"SOL": 0.6}]


def test_finished_conditions_are_read_and_a_checkpointed_one_resumes(tmp_path):
    plan = plan_batch(TWO, tmp_path / "batch")
    interrupted = plan[1]  # stopped after its first generation: results and checkpoint on disk
    first_generation = interrupted.scenario.replace(optimizer={"generations": 1})
    optimize_to_results(first_generation, interrupted.output, executor=InlineExecutor())
    assert checkpoint_path(interrupted.output).exists() and not interrupted.finished
    executor = CountingExecutor()
    results = run_batch(plan, executor=executor)
    assert executor.calls == 4 * 2 + 4 * 1  # the first in full, the other's generation left
    assert all(c.finished for c in plan)  # checkpoints gone once the results are written
    straight = run_batch(plan_batch(TWO, tmp_path / "straight"), executor=InlineExecutor())
    assert np.array_equal(results[1].optimization["best"], straight[1].optimization["best"])
    assert np.array_equal(results[1].params, straight[1].params)  # resumed = uninterrupted

    mtimes = [c.output.stat().st_mtime_ns for c in plan]
    seen = []
    again = run_batch(plan, executor=executor, on_condition=lambda c, res: seen.append(c.name))
    assert executor.calls == 12  # nothing evaluated: both read from disk
    assert [c.output.stat().st_mtime_ns for c in plan] == mtimes
    assert seen == [c.name for c in plan]
    for a, b in zip(again, results, strict=True):
        assert np.array_equal(a.params, b.params)


# --- the command -----------------------------------------------------------------------------------------

runner = CliRunner()


def test_cli_runs_a_batch_writes_its_summary_and_flags_the_fall(tmp_path, smoke_scenario):
    batch = tmp_path / "smoke_batch.toml"
    batch.write_text('name = "smoke"\nscenario = "smoke.toml"\nweakness = [{}, {SOL = 0.6}]\n')
    out = tmp_path / "out"
    args = ["batch", str(batch), "-o", str(out), "--workers", "1", "--robustness-trials", "1"]
    r = runner.invoke(app, args, env={"COLUMNS": "200"})
    assert r.exit_code == 4, r.output  # one condition fell: flagged, the other still run
    res = {name: read_results(out / f"{name}.h5") for name in ("free_speed", "free_speed_SOL0.6")}
    assert not res["free_speed"].fell and res["free_speed_SOL0.6"].fell
    fell = f"fell after {res['free_speed_SOL0.6'].duration:.2f} s"
    assert "[2/2] free_speed_SOL0.6: " + fell in r.stderr
    assert "no walk found: the best candidate of free_speed_SOL0.6 fell" in r.stderr
    # the table replays every condition 20 s: the smoke walk that lasted its 0.5 s horizon falls too
    table = {name: replay(out / f"{name}.h5", duration=20.0) for name in res}
    assert all(t.fell for t in table.values())
    walked = table["free_speed"].duration
    expected = f"no walk found: free_speed walks its 0.5 s horizon but falls at {walked:.1f} s of a 20 s"
    assert expected in r.stderr
    for name, t in table.items():
        assert f"fell at {t.duration:.1f}" in r.stdout and name in r.stdout

    with open(out / "summary.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [row["condition"] for row in rows] == list(res)
    assert rows[0]["weakness"] == "none" and "SOL" in rows[1]["weakness"]
    for row in rows:
        t = table[row["condition"]]
        assert float(row["walked_s [s]"]) == pytest.approx(t.duration, rel=1e-3)
        assert float(row["reward"]) == pytest.approx(t.reward["total"], rel=1e-3)
        assert row["survival_push [fraction]"] == ""  # fell undisturbed: not measured

    mtimes = [p.stat().st_mtime_ns for p in sorted(out.glob("*.h5"))]
    r = runner.invoke(app, [*args, "--json"])  # again: both finished, read
    assert r.exit_code == 4
    assert [p.stat().st_mtime_ns for p in sorted(out.glob("*.h5"))] == mtimes
    summary = json.loads(r.stdout)
    assert [(s["condition"], s["fell"], s["walked_s"]) for s in summary] == [
        (name, x.fell, table[name].duration) for name, x in res.items()
    ]


def test_cli_reports_a_bad_batch_file_in_one_line(tmp_path, smoke_scenario):
    bad = tmp_path / "bad.toml"
    bad.write_text('scenario = "smoke.toml"\nweakness = [{SOLEUS = 0.6}]\n')
    r = runner.invoke(app, ["batch", str(bad), "-o", str(tmp_path / "out")])
    assert r.exit_code == 2
    assert r.stderr.startswith(f"gaitsim: error: {bad}: unknown muscle 'SOLEUS'")
    assert r.stderr.count("\n") == 1
    assert not (tmp_path / "out").exists()
