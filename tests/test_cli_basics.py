"""The command line starts, reports its version and turns library errors into one line."""

from __future__ import annotations

import subprocess
import sys

from typer.testing import CliRunner

import gaitsim
from gaitsim_cli.app import app

runner = CliRunner()


def test_version_matches_package():
    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 0
    assert result.stdout.strip() == f"gaitsim {gaitsim.__version__}"


def test_unknown_command_fails():
    result = runner.invoke(app, ["no-such-command"])
    assert result.exit_code != 0


def test_library_imports_without_typer():
    code = (
        "import sys; sys.modules['typer'] = None\n"
        "import gaitsim, gaitsim.errors, gaitsim.gaitdata, gaitsim.atomic\n"
        "print('ok')"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "ok"


def test_every_command_has_help():
    import typer.main

    group = typer.main.get_command(app)
    names = list(group.commands)
    assert {"simulate", "replay", "sweep", "compare", "inspect", "export", "report", "demo", "model"} <= set(
        names
    )
    for name in names:
        result = runner.invoke(app, [name, "--help"])
        assert result.exit_code == 0, (name, result.output)
        assert "Usage" in result.stdout
