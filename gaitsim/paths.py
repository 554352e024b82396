"""Where gaitsim finds its shipped reference data, whether run from a checkout or an install."""

from __future__ import annotations

from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
#: Shipped data (model tables, normative curves, solutions) lives in the repository's reference_data/.
#: gaitsim/data is a symlink to it, so a built wheel carries a copy (pyproject package-data).
_CHECKOUT_DATA = PACKAGE_DIR.parent / "reference_data"
_PACKAGED_DATA = PACKAGE_DIR / "data"


def reference_data_dir() -> Path:
    """Return the directory holding gaitsim's shipped reference data."""
    return _CHECKOUT_DATA if _CHECKOUT_DATA.is_dir() else _PACKAGED_DATA


def reference_file(*parts: str) -> Path:
    """Path of one shipped reference file, e.g. ``reference_file("solutions", "free_speed.h5")``."""
    return reference_data_dir().joinpath(*parts)
