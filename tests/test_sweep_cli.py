"""`gaitsim sweep` end to end on a smoke-size run: the summary table and a fallen walk flagged."""

from __future__ import annotations

import csv
import json

import pytest
from typer.testing import CliRunner

from gaitsim.analysis.conditions import COLUMNS
from gaitsim.optimize.executors import InlineExecutor
from gaitsim.optimize.job import optimize_to_results
from gaitsim.results import read_results
from gaitsim.scenario import Scenario, scenario_from_toml
from gaitsim.simulation.replay import replay
from gaitsim_cli.app import app

runner = CliRunner()


def test_sweep_writes_one_summary_row_per_speed_and_flags_falls(tmp_path):
    tiny = Scenario().replace(task={"duration": 0.5}, optimizer={"popsize": 4, "generations": 1, "seed": 2})
    scenario = tmp_path / "tiny.toml"
    scenario.write_text(tiny.to_toml())
    seed = tmp_path / "seed.h5"
    optimize_to_results(tiny, seed, executor=InlineExecutor())
    out = tmp_path / "sweep"
    args = ["sweep", str(seed), "--scenario", str(scenario), "--speeds", "1.2,1.4", "--seed-speed", "1.3"]
    args += ["--set", "objective.speed_scale=0.2"]  # --set reaches every speed's scenario
    r = runner.invoke(app, [*args, "--robustness-trials", "1", "--workers", "1", "--json", "-o", str(out)])
    # a 1-generation, 0.5 s search does not walk 20 s: the command says so and fails, table written
    assert r.exit_code == 4, r.output
    assert "gaitsim: no walk found: speed_1.20, speed_1.40 fall within 20 s" in r.stderr
    rows = json.loads(r.stdout, parse_constant=lambda c: pytest.fail(f"not strict JSON: {c}"))
    assert [row["condition"] for row in rows] == ["speed_1.20", "speed_1.40"]
    with (out / "summary.csv").open() as f:
        table = list(csv.DictReader(f))
    assert [t["condition"] for t in table] == ["speed_1.20", "speed_1.40"]
    for t, speed in zip(table, (1.2, 1.4), strict=True):
        again = replay(out / f"speed_{speed:.2f}.h5", duration=20.0)
        assert float(t["walked_s [s]"]) == round(again.duration, 4 - len(str(int(again.duration))))
        assert float(t["target_speed [m/s]"]) == speed
        assert t["survival_push [fraction]"] == ""  # fell undisturbed: no robustness to speak of
    assert list(table[0]) == [f"{k} [{u}]" if u else k for k, u in COLUMNS.items()]
    for speed in (1.2, 1.4):
        stored = scenario_from_toml(read_results(out / f"speed_{speed:.2f}.h5").scenario_toml)
        assert (stored.objective.speed_scale, stored.task.target_speed) == (0.2, speed)
