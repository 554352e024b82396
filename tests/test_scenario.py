"""Scenario TOML: round trip, strict keys and types, CLI overrides."""

from __future__ import annotations

import pytest

from gaitsim.errors import ConfigError
from gaitsim.scenario import Scenario, load_scenario, scenario_from_toml


def test_defaults_are_the_papers():
    s = Scenario()
    assert (s.optimizer.popsize, s.optimizer.generations) == (16, 1000)
    assert (s.reward.w_steps, s.reward.w_vel, s.reward.w_pel, s.reward.w_mul) == (10, 60, 20, 1)
    assert s.task.duration == 20.0 and s.task.free_speed and s.task.fall_height == 0.6
    assert s.task.control_dt == 0.01 and s.reward.alive == 0.01


def test_toml_round_trip_is_exact():
    s = Scenario().replace(task={"target_speed": 1.45}, model={"weakness": {"soleus_r": 0.6}})
    back = scenario_from_toml(s.to_toml())
    assert back == s
    assert back.task.target_speed == 1.45 and not back.task.free_speed


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("[task]\nduraton = 3\n", "unknown key(s) ['duraton'] in [task]"),
        ("[tsk]\nduration = 3\n", "unknown scenario key(s) ['tsk']"),
        ("[task]\nduration = 'long'\n", "task.duration must be a number"),
        ("[optimizer]\npopsize = 1.5\n", "optimizer.popsize must be an integer"),
        ("[task]\nduration = -1\n", "task.duration must be > 0"),
        ("[model]\nweakness = { soleus_r = 1.5 }\n", "must be in (0, 1]"),
        (
            "[optimizer]\nselection_rank = 'likeness'\n",
            "optimizer.selection_rank must be one of reward, human_likeness",
        ),
        # run W7f: w_speed 3000 over the default w_fall 1000 made falling at once the search's best answer
        (
            '[objective]\nkind = "measures"\nw_speed = 3000.0\n',
            "objective.w_speed must be <= objective.w_fall",
        ),
        ("task = [\n", "not valid TOML"),
    ],
)
def test_bad_scenarios_give_one_line_errors(tmp_path, text, fragment):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(ConfigError) as err:
        load_scenario(f)
    msg = str(err.value)
    assert fragment in msg and str(f) in msg and "\n" not in msg


def test_the_speed_weight_may_reach_the_fall_weight_and_the_paper_reward_ignores_both():
    ok = Scenario().replace(objective={"kind": "measures", "w_speed": 1000.0, "w_fall": 1000.0})
    assert ok.objective.w_speed == ok.objective.w_fall
    assert Scenario().replace(objective={"kind": "paper", "w_speed": 3000.0}).objective.w_speed == 3000.0


def test_missing_scenario_file(tmp_path):
    with pytest.raises(ConfigError, match="not found"):
        load_scenario(tmp_path / "nope.toml")
