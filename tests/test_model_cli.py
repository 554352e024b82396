"""``gaitsim model`` through the Typer runner."""

from __future__ import annotations

import json

import pandas as pd
from typer.testing import CliRunner

from gaitsim_cli.app import app

runner = CliRunner()


def test_info_json_reports_dof_mass_timestep_and_muscles():
    result = runner.invoke(app, ["model", "info", "--json", "-w", "SOL=0.5"])
    assert result.exit_code == 0, result.output
    info = json.loads(result.stdout)
    assert info["dof"] == 9
    assert abs(info["total_mass_kg"] - 79.6646) < 1e-6
    assert len(info["muscles"]) == 18
    soleus = next(m for m in info["muscles"] if m["name"] == "soleus_l")
    assert abs(soleus["fmax_N"] - 0.5 * 7924.996721) < 1e-6


def test_info_text_lists_every_muscle():
    result = runner.invoke(app, ["model", "info"])
    assert result.exit_code == 0
    assert "9 DoF" in result.stdout and "79.665 kg" in result.stdout
    assert result.stdout.count("_r ") + result.stdout.count("_l ") >= 18


def test_bad_weakness_is_one_line_error():
    result = runner.invoke(app, ["model", "info", "-w", "XYZ=0.5"])
    assert result.exit_code == 2
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("gaitsim: error:") and "soleus_r" in lines[0]


def test_moment_arms_writes_the_reference_layout(tmp_path):
    target = tmp_path / "out" / "ma.csv"
    result = runner.invoke(app, ["model", "moment-arms", "-o", str(target)])
    assert result.exit_code == 0, result.output
    table = pd.read_csv(target)
    assert table.shape == (4158, 8)
    assert table.iloc[0]["muscle"] == "hamstrings_r"


def test_mjcf_writes_a_loadable_model(tmp_path):
    import mujoco

    target = tmp_path / "model.xml"
    result = runner.invoke(app, ["model", "mjcf", "-o", str(target), "--timestep", "0.002"])
    assert result.exit_code == 0, result.output
    model = mujoco.MjModel.from_xml_path(str(target))
    assert (model.nv, model.nu, model.opt.timestep) == (9, 18, 0.002)


def test_help_on_every_model_command():
    for args in (
        ["model", "--help"],
        ["model", "info", "--help"],
        ["model", "moment-arms", "--help"],
        ["model", "mjcf", "--help"],
    ):
        result = runner.invoke(app, args)
        assert result.exit_code == 0, (args, result.output)
