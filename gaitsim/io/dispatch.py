"""Choose the reader from the file type."""

from __future__ import annotations

from pathlib import Path

from gaitsim.errors import InputFileError
from gaitsim.gaitdata import GaitTrial

SUFFIXES = (".c3d", ".mot", ".sto", ".h5")


def read_trial(path: str | Path) -> GaitTrial:
    """Read a C3D, an OpenSim ``.mot``/``.sto`` or a gaitsim results ``.h5`` file as a trial."""
    path = Path(path)
    if not path.is_file() and "+" in path.name:
        return read_paired(path)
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


def read_paired(path: Path) -> GaitTrial:
    """``ik.mot+grf.mot``: an OpenSim IK file and its GRF file as one trial (GRF put on the IK's clock)."""
    from gaitsim.io.opensim import read_opensim

    first, _, second = str(path).partition("+")
    second_path = Path(second) if Path(second).is_absolute() or "/" in second else Path(first).parent / second
    parts = [Path(first), second_path]
    for part in parts:
        if part.suffix.lower() not in (".mot", ".sto"):
            raise InputFileError("only OpenSim .mot/.sto files pair as IK+GRF", path)
        if not part.is_file():
            raise InputFileError("no such file", part)
    ik, grf = (read_opensim(p) for p in parts)
    if not ik.angles:
        raise InputFileError("the first file of IK+GRF holds no coordinates", parts[0])
    if not grf.grf:
        raise InputFileError("the second file of IK+GRF holds no ground_force_v* columns", parts[1])
    shift = grf.meta["time_offset_s"] - ik.meta["time_offset_s"]  # s, GRF clock -> IK clock
    ik.grf_time = grf.time + shift
    ik.grf = grf.grf
    ik.source = str(path)
    ik.meta["paired_grf"] = str(parts[1])
    return ik
