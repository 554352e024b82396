"""`gaitsim simulate` / `replay` through the CLI runner: outputs, one-line errors, nothing overwritten."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from gaitsim.results import read_results
from gaitsim.simulation.replay import replay
from gaitsim_cli.app import app

runner = CliRunner()
SMOKE = ["--generations", "2", "--popsize", "4", "--duration", "0.5", "--workers", "1", "--seed", "3"]


@pytest.fixture(scope="module")
def smoke_result(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim") / "sim.h5"
    r = runner.invoke(app, ["simulate", *SMOKE, "--json", "-o", str(out)])
    assert r.exit_code == 0, r.output
    return out, json.loads(r.stdout)


def test_simulate_writes_a_results_file_and_json_summary(smoke_result):
    out, summary = smoke_result
    res = read_results(out)
    assert summary["output"] == str(out)
    assert res.optimization["best"].shape == (2,)
    assert res.trajectory is not None and res.trajectory.time[0] == 0.0
    assert "popsize = 4" in res.scenario_toml


def test_replay_reproduces_the_trajectory_exactly(smoke_result, tmp_path):
    out, _ = smoke_result
    r = runner.invoke(app, ["replay", str(out), "-o", str(tmp_path / "again.h5"), "--quiet"])
    assert r.exit_code == 0, r.output
    a, b = read_results(out), read_results(tmp_path / "again.h5")
    for field in ("qpos", "qvel", "grf", "excitation", "activation", "force"):
        assert np.array_equal(getattr(a.trajectory, field), getattr(b.trajectory, field)), field
    assert a.reward == b.reward


def test_replay_with_weakness_changes_the_model_not_the_solution(smoke_result):
    out, _ = smoke_result
    weak = replay(out, weakness={"soleus_r": 0.5, "soleus_l": 0.5})
    assert weak.weakness == {"soleus_r": 0.5, "soleus_l": 0.5}
    assert np.array_equal(weak.params, read_results(out).params)


def _one_line_error(result):
    assert result.exit_code != 0
    lines = [ln for ln in result.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("gaitsim: error:"), result.output
    assert "Traceback" not in result.output
    return lines[0]


def test_bad_scenario_file_is_one_line_and_keeps_existing_output(tmp_path):
    out = tmp_path / "keep.h5"
    out.write_bytes(b"precious")
    bad = tmp_path / "bad.toml"
    bad.write_text("[task]\nduraton = 2\n")
    msg = _one_line_error(runner.invoke(app, ["simulate", str(bad), "-o", str(out)]))
    assert "bad.toml" in msg and "duraton" in msg
    assert out.read_bytes() == b"precious"


def test_unreadable_init_file(tmp_path):
    junk = tmp_path / "junk.h5"
    junk.write_text("not hdf5")
    msg = _one_line_error(
        runner.invoke(app, ["simulate", *SMOKE, "--init", str(junk), "-o", str(tmp_path / "o.h5")])
    )
    assert "junk.h5" in msg
    missing = _one_line_error(
        runner.invoke(app, ["simulate", "--init", str(tmp_path / "nope.h5"), "-o", str(tmp_path / "o.h5")])
    )
    assert "nope.h5" in missing


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["--weak", "SOLEUS=0.6"], "unknown muscle"),
        (["--weak", "SOL=1.6"], "(0, 1]"),
        (["--speed", "fast"], "--speed"),
        (["--set", "reward.nope=1"], "unknown key"),
    ],
)
def test_bad_options_are_one_line_errors(tmp_path, args, fragment):
    msg = _one_line_error(runner.invoke(app, ["simulate", *args, "-o", str(tmp_path / "o.h5")]))
    assert fragment in msg


def test_unknown_option_is_rejected(tmp_path):
    r = runner.invoke(app, ["simulate", "--no-such-flag", "-o", str(tmp_path / "o.h5")])
    assert r.exit_code != 0


def test_existing_checkpoint_needs_resume(smoke_result, tmp_path):
    out, _ = smoke_result
    msg = _one_line_error(runner.invoke(app, ["simulate", *SMOKE, "-o", str(out)]))
    assert "--resume" in msg
    r = runner.invoke(app, ["simulate", *SMOKE[:1], "3", *SMOKE[2:], "--resume", "--quiet", "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert read_results(out).optimization["best"].shape == (3,)
