"""`gaitsim simulate` without a scenario file: the walk search, or a continuation from a shipped walk."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from gaitsim.optimize.defaults import (
    condition_name,
    default_scenario,
    nearest_walk,
    resolve_start,
    shipped_speed_walks,
)
from gaitsim.paths import reference_file
from gaitsim.results import read_results
from gaitsim_cli.app import app

runner = CliRunner()
TINY = ["--generations", "1", "--popsize", "4", "--duration", "0.4", "--workers", "1", "--quiet"]


def test_no_condition_is_the_walk_search():
    s = default_scenario()
    assert s.optimizer.start == "nominal" and s.objective.kind == "measures" and s.model.muscle == "compliant"
    assert s.task.target_speed == 0.0


def test_a_weakness_continues_from_the_shipped_walk_at_1_45():
    s = default_scenario(weakness={"soleus_r": 0.6, "soleus_l": 0.6})
    assert s.task.target_speed == 1.45
    assert s.optimizer.start == "reference_data/solutions/speed_1.45.h5"
    assert s.optimizer.evaluations >= 2  # robust fitness: a disturbed walk is scored too
    assert s.name == "speed_1.45_SOL0.6"


WEAKNESS_SET = {
    "SOL0.8": {"SOL": 0.8},
    "SOL0.6": {"SOL": 0.6},
    "GAS0.8": {"GAS": 0.8},
    "GAS0.6": {"GAS": 0.6},
    "GAS0.6_SOL0.6": {"SOL": 0.6, "GAS": 0.6},
}


@pytest.mark.parametrize("label", WEAKNESS_SET)
def test_every_shipped_weakness_walk_is_what_simulate_weak_runs_on_defaults(label):
    """``gaitsim simulate --weak ...`` on defaults is the scenario each shipped weakness walk ran (session 29,
    run W30: one stage each from the shipped 1.45 m/s walk), started from the same bytes."""
    shipped = read_results(reference_file("solutions", f"speed_1.45_{label}.h5"))
    s = default_scenario(weakness=WEAKNESS_SET[label])
    assert shipped.scenario.to_dict() == s.to_dict()
    seed = Path(resolve_start(s.optimizer.start)).read_bytes()
    assert hashlib.sha256(seed).hexdigest() == shipped.provenance["seeded_from_sha256"]


def test_the_severe_weakness_continues_in_strength_with_falls_charged_harder():
    """SOL+GAS 0.3: one stage of the default recipe from the 1.45 m/s, SOL+GAS 0.6 or 0.45 walk found no walk
    (session 25: best falls at 6.1, 6.8, 8.1 s); the shipped one is that recipe with a fall charged 3x, from
    the committed 0.45 walk: two stages of the recipe as it is from the shipped SOL+GAS 0.6 walk (session 29:
    the first ended at 1.19 m/s, the second, ``--init`` the first, at 1.47)."""
    moderate = "reference_data/solutions/speed_1.45_GAS0.6_SOL0.6.h5"
    first = "reference_data/candidates/W30_speed_1.45_GAS0.45_SOL0.45.h5"
    middle = "reference_data/candidates/W30_speed_1.45_GAS0.45_SOL0.45_stage2.h5"
    shipped = read_results(reference_file("solutions", "speed_1.45_GAS0.3_SOL0.3.h5"))
    s = default_scenario(weakness={"SOL": 0.3, "GAS": 0.3}, start=middle)
    assert shipped.scenario.to_dict() == s.replace(objective={"w_fall": 3000.0}).to_dict()
    chain = ((shipped, middle), (read_results(resolve_start(middle)), first))
    for stage, seed_path in (*chain, (read_results(resolve_start(first)), moderate)):
        seed = Path(resolve_start(seed_path)).read_bytes()
        assert hashlib.sha256(seed).hexdigest() == stage.provenance["seeded_from_sha256"]
    for stage, start in ((middle, first), (first, moderate)):
        ran = read_results(resolve_start(stage)).scenario  # by `gaitsim simulate --weak SOL=0.45 ...`
        default = default_scenario(weakness={"SOL": 0.45, "GAS": 0.45}, start=start)
        assert _by_muscle(ran) == _by_muscle(default), stage


def _by_muscle(s) -> dict:
    """A scenario as data with its weakness by muscle (``SOL`` = ``soleus_r`` and ``soleus_l``)."""
    from gaitsim.model.weakness import resolve_weakness

    d = s.to_dict()
    d["model"]["weakness"] = resolve_weakness(s.model.weakness)
    return d


def test_a_weakness_runs_the_robust_recipe_and_a_speed_alone_does_not():
    by_muscle = default_scenario(
        weakness={"soleus_r": 0.6, "soleus_l": 0.6, "gastroc_r": 0.6, "gastroc_l": 0.6}
    )
    s = default_scenario(weakness={"SOL": 0.6, "GAS": 0.6})
    assert _by_muscle(by_muscle) == _by_muscle(
        s
    )  # the same name, recipe and start, however the muscles are named
    assert (s.objective.w_speed, s.optimizer.evaluations, s.optimizer.sigma0) == (1000.0, 6, 0.01)
    assert s.optimizer.selection_trials == 16
    plain = default_scenario(target_speed=1.45)
    assert (plain.optimizer.evaluations, plain.optimizer.sigma0) == (4, 0.02)


def test_a_continuation_keeps_its_seed_walks_controller_options():
    """The seed's parameters are its walk only under its own options (read here from the file's stored
    TOML, not through gaitsim's scenario parser): e.g. a ``ta_stance`` free walk seeds a ``ta_stance`` run."""
    import tomllib

    import h5py

    for kwargs in (
        {"target_speed": 0.0, "weakness": {"SOL": 0.6}},
        {"weakness": {"GAS": 0.8}},
        {"target_speed": 0.8},
    ):
        s = default_scenario(**kwargs)
        start = Path(resolve_start(s.optimizer.start))
        with h5py.File(start, "r") as f:
            stored = tomllib.loads(f.attrs["scenario"]).get("controller", {})
        for option in ("delays", "stance_bias", "ta_stance", "ta_late_swing"):
            assert getattr(s.controller, option) == stored.get(option, False), (kwargs, option)


def test_init_on_defaults_takes_the_seed_walks_controller_options():
    """``--init`` a walk found with options (here a gas_preswing + ta_stance candidate) on the default
    path: the run uses that walk's options, so its parameters mean the same walk; a scenario file's own
    options stay the user's."""
    from gaitsim_cli.simulate_cmd import build_scenario

    seed = reference_file("candidates", "G2_g11.h5")
    s = build_scenario(None, weak=["SOL=0.6"], init=seed)
    assert s.controller.gas_preswing and s.controller.ta_stance
    assert s.optimizer.start == str(seed)
    plain = build_scenario(reference_file("scenarios", "walk_search.toml"), init=seed)
    assert not plain.controller.gas_preswing  # walk_search.toml names no option


def test_a_target_speed_starts_from_the_nearest_shipped_walk():
    walks = shipped_speed_walks()
    assert 1.45 in walks
    for speed in (0.8, 1.3, 1.8):
        expected = min(walks, key=lambda v: (abs(v - speed), v))
        assert nearest_walk(speed) == walks[expected]
        s = default_scenario(target_speed=speed)
        assert s.optimizer.start.endswith(walks[expected].name) and s.task.target_speed == speed


def test_condition_names_read_as_the_condition():
    base = default_scenario(weakness={"gastroc_r": 0.8, "gastroc_l": 0.8, "soleus_l": 0.5})
    assert condition_name(base) == "speed_1.45_GAS0.8_soleus_l0.5"
    assert condition_name(default_scenario()) == "free_speed"


def test_simulate_weak_on_defaults_is_seeded_from_the_shipped_walk(tmp_path):
    out = tmp_path / "sol60.h5"
    r = runner.invoke(app, ["simulate", "--weak", "SOL=0.6", *TINY, "-o", str(out)])
    assert r.exit_code == 0, r.output
    res = read_results(out)
    assert res.weakness == {"soleus_l": 0.6, "soleus_r": 0.6}
    assert res.target_speed == 1.45 and not res.fell
    seed = reference_file("solutions", "speed_1.45.h5")
    assert res.provenance["seeded_from"] == "reference_data/solutions/speed_1.45.h5"
    assert res.provenance["seeded_from_sha256"] == hashlib.sha256(seed.read_bytes()).hexdigest()
    assert 'name = "speed_1.45_SOL0.6"' in res.scenario_toml


def test_a_walk_off_its_target_speed_is_flagged(tmp_path):
    """A 3 m/s target from the nearest shipped walk (1.80 m/s): a walk, not the one asked for — said on stderr
    and in --json, with the final speed recomputed here from the file's own pelvis track."""
    from gaitsim.model.names import COORDINATES
    from gaitsim.walking import final_speed

    out = tmp_path / "fast.h5"
    r = runner.invoke(app, ["simulate", "--speed", "3.0", *TINY, "--json", "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert f"gaitsim: warning: {out}: its last 10 s walk" in r.stderr and "from the 3 m/s target" in r.stderr
    summary = json.loads(r.stdout)
    res = read_results(out)
    tr = res.trajectory
    assert summary["on_target"] is False
    expected = final_speed(tr.time, tr.qpos[:, COORDINATES.index("pelvis_tx")], res.duration)
    assert summary["final_speed_m_s"] == pytest.approx(expected, abs=1e-4)
    assert abs(expected - 3.0) > 0.05


def test_a_condition_without_a_walk_says_so_and_fails(tmp_path):
    out = tmp_path / "none.h5"
    fall_at_once = ["--set", "task.fall_height=1.5"]  # the pelvis starts below 1.5 m: every candidate falls
    r = runner.invoke(app, ["simulate", "--weak", "SOL=0.6", *TINY, *fall_at_once, "-o", str(out)])
    assert r.exit_code == 4
    assert "gaitsim: no walk found:" in r.stderr and "fell after" in r.stderr
    assert "seeded from reference_data/solutions/speed_1.45.h5" in r.stderr
    assert read_results(out).fell  # kept for inspection, marked as a fall


def test_the_target_scenario_s_bounds_contain_its_start():
    """walk_target.toml narrows bounds to keep the family (docs/optimizer.md, sessions 12 and 17); a start
    outside them would be clipped on the first generation and the continuation would not start from the
    shipped walk — and a walk of another family (without the bounded options) could not seed at all."""
    from gaitsim.optimize.space import SearchSpace
    from gaitsim.scenario import load_scenario

    family = load_scenario(reference_file("scenarios", "walk_target.toml"))
    for speed, path in shipped_speed_walks().items():  # each shipped walk seeds the runs near its speed
        s = default_scenario(target_speed=speed)
        start = read_results(path)
        assert SearchSpace.for_scenario(s).contains(start.params, start.init_state), path.name
        found_in_family = start.scenario.controller == family.controller and (
            start.scenario.optimizer.lower,
            start.scenario.optimizer.upper,
        ) == (family.optimizer.lower, family.optimizer.upper)
        if found_in_family:  # walks found under the family's bounds keep them all (1.62: found with wider)
            assert (s.optimizer.lower, s.optimizer.upper) == (family.optimizer.lower, family.optimizer.upper)


def test_a_seed_walk_keeps_the_bounds_it_meets_and_no_others():
    """walk_target.toml bounds its family (TA_5_ST of the ``ta_stance`` option, SOL_0_LS of ``late_stance``,
    theta_tgt <= 1.2, ...); the session-12 walk H30 has neither option's parameter and is checked here value
    by value against each bound."""
    from gaitsim.control.parameters import controller_table
    from gaitsim.optimize.defaults import seed_bounds
    from gaitsim.scenario import load_scenario

    base = load_scenario(reference_file("scenarios", "walk_target.toml")).optimizer
    same = seed_bounds(reference_file("solutions", "speed_1.45.h5"), base.lower, base.upper)
    assert same == (base.lower, base.upper)  # the walk the scenario continues meets all of them
    old = reference_file("candidates", "H30.h5")
    lower, upper = seed_bounds(old, base.lower, base.upper)
    res = read_results(old)
    value = dict(zip(controller_table(res.scenario.controller).names, res.params, strict=True))
    assert "TA_5_ST" in base.upper and "TA_5_ST" not in upper and "TA_5_ST" not in value
    assert "SOL_0_LS" in base.lower and "SOL_0_LS" not in lower and "SOL_0_LS" not in value
    for name, bound in base.lower.items():
        if name in value:
            assert (name in lower) == (value[name] >= bound), name
    for name, bound in base.upper.items():
        if name in value:
            assert (name in upper) == (value[name] <= bound), name
    # a walk the search left on a bound meets it, though the unit cube's map puts it a rounding past
    on_bound = reference_file("candidates", "W30_speed_1.45_GAS0.45_SOL0.45_stage2.h5")
    res = read_results(on_bound)
    value = dict(zip(controller_table(res.scenario.controller).names, res.params, strict=True))
    assert 1.2 < value["theta_tgt"] < 1.2 + 1e-12 and base.upper["theta_tgt"] == 1.2
    assert seed_bounds(on_bound, base.lower, base.upper)[1]["theta_tgt"] == 1.2
