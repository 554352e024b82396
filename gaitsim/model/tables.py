"""The model's parameter tables (reference_data/model/*.json), loaded once per process."""

from __future__ import annotations

import functools
import json
from typing import Any

from gaitsim.errors import InputFileError
from gaitsim.paths import reference_file

#: Tables extracted verbatim from the .osim by tools/extract_osim.py (OpenSim frames and units).
OSIM_TABLES = ("model", "osim_tables.json")
#: MuJoCo-side choices fitted by tools/fit_model.py: knee pivot, muscle sites, curve shapes, limit springs.
FITTED_TABLES = ("model", "fitted_model.json")


def _load(parts: tuple[str, str]) -> dict[str, Any]:
    path = reference_file(*parts)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputFileError("model table missing (reinstall gaitsim)", path) from None
    except json.JSONDecodeError as exc:
        raise InputFileError(f"model table is not valid JSON: {exc}", path) from None


@functools.cache
def osim_tables() -> dict[str, Any]:
    """Bodies, joints, muscles, contact spheres and limit forces as written in the .osim."""
    return _load(OSIM_TABLES)


@functools.cache
def fitted_tables() -> dict[str, Any]:
    """Knee pivot, muscle site positions, MuJoCo muscle shapes and joint-limit springs."""
    return _load(FITTED_TABLES)


def osim_muscle(name: str) -> dict[str, Any]:
    """One muscle's .osim entry by name (e.g. ``"soleus_r"``)."""
    for muscle in osim_tables()["muscles"]:
        if muscle["name"] == name:
            return muscle
    raise KeyError(name)


def osim_body(name: str) -> dict[str, Any]:
    """One body's .osim entry by name (e.g. ``"tibia_r"``)."""
    for body in osim_tables()["bodies"]:
        if body["name"] == name:
            return body
    raise KeyError(name)
