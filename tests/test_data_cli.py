"""``gaitsim compare``, ``inspect`` and ``export`` through the CLI runner (and one real subprocess)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import synthetic_walk as walk
from typer.testing import CliRunner

from gaitsim_cli.app import app

DATA = Path(__file__).parent / "data"
GOOD_C3D = sorted((DATA / "c3d").glob("*.c3d"))
GOOD_OPENSIM = sorted((DATA / "opensim").glob("*.[ms]*"))
BAD = sorted((DATA / "c3d" / "bad").glob("*.c3d"))
runner = CliRunner()


def _ok(args: list[str]):
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    return result


def _one_line_error(args: list[str], needle: str):
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("gaitsim: error: ")
    assert needle in lines[0]
    assert "Traceback" not in result.output
    return lines[0]


@pytest.mark.parametrize("path", GOOD_C3D + GOOD_OPENSIM, ids=lambda p: p.name)
def test_inspect_every_good_file(path):
    out = _ok(["inspect", str(path)]).stdout
    assert out.startswith(str(path))
    assert "events stored in the file" in out and "side R:" in out and "side L:" in out


@pytest.mark.parametrize("path", GOOD_C3D, ids=lambda p: p.name)
def test_compare_every_good_c3d_with_speed_matched_normative_data(path):
    data = json.loads(_ok(["compare", str(path), "schwartz2008:auto", "--side", "both", "--json"]).stdout)
    assert data["b"].startswith("Schwartz 2008")
    joints = {k for side in data["sides"].values() for k in side}
    assert joints & {"hip", "knee", "ankle", "grf_vertical"}
    for side in data["sides"].values():
        for metrics in side.values():
            assert {"r", "rmse", "lag"} <= set(metrics)


def test_compare_table_and_csv(tmp_path):
    out = tmp_path / "table.csv"
    text = _ok(
        ["compare", str(DATA / "c3d" / "PiG_Motion-FlatFoot-Full.c3d"), "schwartz2008:Free", "-o", str(out)]
    )
    assert "knee" in text.stdout and "rmse" in text.stdout
    table = pd.read_csv(out)
    assert list(table.columns[:4]) == ["side", "curve", "r", "rmse"]
    assert set(table["curve"]) == {"pelvis_tilt", "hip", "knee", "ankle", "grf_vertical"}


def test_compare_normative_first_matches_the_other_sources_speed():
    data = json.loads(
        _ok(
            ["compare", "schwartz2008:auto", str(DATA / "c3d" / "Eb015pi.c3d"), "--side", "R", "--json"]
        ).stdout
    )
    assert data["a"] == "Schwartz 2008 VerySlow"  # Eb015pi walks at about 0.26 m/s
    assert set(data["sides"]["r"]) == {"grf_vertical"}  # that file has no recognized marker set


def test_simulation_against_its_own_export_is_a_perfect_match(tmp_path):
    sim = walk.write(tmp_path / "walk.h5")
    mot = tmp_path / "walk.c3d"
    assert "wrote" in _ok(["export", str(sim), "--format", "c3d", "-o", str(mot)]).stdout
    data = json.loads(_ok(["compare", str(sim), str(mot), "--side", "both", "--json"]).stdout)
    for side in ("r", "l"):
        for key in ("pelvis_tilt", "hip", "knee", "ankle", "grf_vertical"):
            metrics = data["sides"][side][key]
            assert metrics["r"] == pytest.approx(1.0) and metrics["rmse"] < 1e-3
            # the synthetic pelvis tilt spans 4 deg (< 5): too flat for a lag
            assert metrics["lag"] == (None if key == "pelvis_tilt" else 0)
        assert data["spatiotemporal"][side]["cadence"]["a"] == pytest.approx(120.0)  # 1 s strides
        assert data["spatiotemporal"][side]["cadence"]["b"] == pytest.approx(120.0)
    assert data["warnings"] == []


@pytest.mark.parametrize("path", BAD, ids=lambda p: p.name)
def test_bad_c3d_files_are_one_line_errors(path):
    for command in (["inspect", str(path)], ["compare", str(path), "schwartz2008:Free"]):
        _one_line_error(command, str(path))


def test_sources_without_cycles_or_curves_are_clear_errors(tmp_path):
    # 1.2 s of IK: the right foot strikes once inside it (0.22 s on its clock; next at 1.45 s)
    _one_line_error(
        ["compare", str(DATA / "opensim" / "subject01_walk1_ik.mot"), "schwartz2008:Free"],
        "no complete gait cycle (two strikes of one foot needed; R: 1 strike(s) from model foot kinematics",
    )
    _one_line_error(
        ["compare", str(DATA / "opensim" / "subject01_walk_ID.sto"), "schwartz2008:Free"],
        "nothing to analyse",
    )
    _one_line_error(["compare", str(DATA / "c3d" / "Analysis.c3d"), "schwartz2008:Brisk"], "unknown Schwartz")
    _one_line_error(
        ["compare", str(DATA / "c3d" / "Analysis.c3d"), "schwartz2008:Free", "--side", "X"], "side"
    )
    _one_line_error(
        ["export", str(DATA / "c3d" / "Analysis.c3d"), "--format", "mot", "-o", str(tmp_path / "never.mot")],
        "not an HDF5 file",
    )
    assert not (tmp_path / "never.mot").exists()


def test_real_subprocess_reports_a_hanging_file_in_one_line():
    bad = DATA / "c3d" / "bad" / "bad_parameter_section.c3d"
    done = subprocess.run(
        [sys.executable, "-c", "from gaitsim_cli.app import main; main()", "inspect", str(bad)],
        capture_output=True,
        text=True,
        timeout=180,  # a hang, not a slow start: a cold start took over 60 s beside three optimizations
        check=False,
    )
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        f"gaitsim: error: {bad}: malformed parameter section: unreadable name at byte 5771"
    ]
    assert done.stdout == ""


def test_results_file_inspect_and_compare(tmp_path):
    sim = walk.write(tmp_path / "walk.h5")
    out = _ok(["inspect", str(sim)]).stdout
    assert ": simulation" in out.splitlines()[0]
    assert "side R: 5 cycle(s), events from file" in out
    assert "cadence 120 steps/min" in out and "stance_pct 60 % gait cycle" in out
    data = json.loads(_ok(["compare", str(sim), "schwartz2008:auto", "--json"]).stdout)
    assert data["b"] == "Schwartz 2008 Free"  # 1.25 m/s with the 0.90 m default leg
    assert set(data["sides"]["r"]) == {"pelvis_tilt", "hip", "knee", "ankle", "grf_vertical"}


def test_compare_json_carries_notes_warnings_and_emg(tmp_path):
    sim = walk.write(tmp_path / "walk.h5")
    c3d = str(DATA / "c3d" / "PiG_Motion-FlatFoot-Full.c3d")
    data = json.loads(_ok(["compare", str(sim), c3d, "--side", "R", "--json"]).stdout)
    assert any("R_PE, L_PE" in n for n in data["notes"])  # the EMG channel without a model muscle
    assert set(data["emg"]["r"]) == {"RF", "HAM", "TA", "GAS"}
    ta = data["emg"]["r"]["TA"]
    assert ta["emg_source"] == "PiG_Motion-FlatFoot-Full" and ta["n_cycles"] == 3
    assert 50.0 <= ta["on_off_agreement_pct"] <= 100.0 and -1.0 <= ta["r_excitation"] <= 1.0
    assert data["spatiotemporal"]["r"]["speed"]["b"] == pytest.approx(1.15, abs=0.02)


def test_truncated_file_is_compared_with_a_warning(tmp_path):
    data = (DATA / "c3d" / "PiG_Motion-FlatFoot-Full.c3d").read_bytes()
    cut = tmp_path / "cut.c3d"
    cut.write_bytes(data[: int(len(data) * 0.8)])
    result = runner.invoke(app, ["compare", str(cut), "schwartz2008:Free"])
    assert result.exit_code == 0, result.output
    assert f"gaitsim: warning: {cut}: file truncated: " in result.stderr
    assert "knee" in result.stdout
