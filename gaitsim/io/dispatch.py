"""Choose the reader from the file type."""

from __future__ import annotations

from pathlib import Path

from gaitsim.errors import InputFileError
from gaitsim.gaitdata import GaitTrial

SUFFIXES = (".c3d", ".mot", ".sto", ".h5")


def read_trial(path: str | Path) -> GaitTrial:
    """Read a C3D, an OpenSim ``.mot``/``.sto`` or a gaitsim results ``.h5`` file as a trial."""
    path = Path(path)
    if not path.is_file():
        raise InputFileError("no such file", path)
    suffix = path.suffix.lower()
    if suffix == ".c3d":
        from gaitsim.io.c3d import read_c3d

        return read_c3d(path)
    if suffix in (".mot", ".sto"):
        from gaitsim.io.opensim import read_opensim

        return read_opensim(path)
    if suffix == ".h5":
        from gaitsim.results import load_trial

        return load_trial(path)
    raise InputFileError(
        f"unsupported file type {suffix or '(none)'}; expected one of {', '.join(SUFFIXES)}", path
    )
