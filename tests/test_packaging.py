"""pyproject lists packages explicitly (cli/ installs as gaitsim_cli); keep that list complete."""

from __future__ import annotations

import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_every_library_package_is_listed():
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {
        ".".join(p.parent.relative_to(ROOT).parts)
        for p in (ROOT / "gaitsim").rglob("__init__.py")
        if "__pycache__" not in p.parts
    }
    assert found - listed == set(), f"add to pyproject [tool.setuptools].packages: {found - listed}"
    assert "gaitsim_cli" in listed
    assert "cli" not in listed


def test_shipped_data_travels_with_the_package():
    # gaitsim/data is a link to reference_data/, so a built wheel carries the tables and solutions
    link = ROOT / "gaitsim" / "data"
    assert link.is_symlink() and link.resolve() == (ROOT / "reference_data").resolve()
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]
    assert "data/**/*" in data["gaitsim"]
