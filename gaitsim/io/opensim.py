"""OpenSim storage files (.mot / .sto) in and out, with OpenSim signs converted at this boundary.

Reading: header up to ``endheader`` (``inDegrees`` honoured), one tab-separated label row, numbers.
Recognized columns: coordinates of gait9dof18musc / gait10dof18musc / gait2354 (``pelvis_tilt``,
``hip_flexion_r``, ``knee_angle_r``, ``ankle_angle_r``, … ; OpenSim knee flexion and anterior pelvis
tilt are negative, gaitsim's are positive); ground reaction forces ``ground_force_v{x,y,z}`` (right foot)
and ``1_ground_force_v*`` (left foot) as in OpenSim's example external-loads files, or with
``r_``/``l_`` in the name; muscle excitations/activations named after the model's muscles.
"""

from __future__ import annotations

import math
import re
from functools import lru_cache
from pathlib import Path

import numpy as np

from gaitsim.atomic import atomic_path
from gaitsim.errors import InputFileError
from gaitsim.gaitdata import GaitTrial

#: OpenSim coordinate -> (gaitsim angle key, sign to clinical).
COORDINATES: dict[str, tuple[str, float]] = {
    "pelvis_tilt": ("pelvis_tilt", -1.0),
    "hip_flexion_r": ("hip_r", 1.0),
    "knee_angle_r": ("knee_r", -1.0),
    "ankle_angle_r": ("ankle_r", 1.0),
    "hip_flexion_l": ("hip_l", 1.0),
    "knee_angle_l": ("knee_l", -1.0),
    "ankle_angle_l": ("ankle_l", 1.0),
}
TRANSLATIONS = ("pelvis_tx", "pelvis_ty", "pelvis_tz")
MAX_HEADER_LINES = 200


class Storage:
    """A parsed storage file: header key/values, column labels, data (N, C)."""

    def __init__(self, header: dict[str, str], labels: list[str], data: np.ndarray) -> None:
        self.header = header
        self.labels = labels
        self.data = data

    def column(self, name: str) -> np.ndarray | None:
        return self.data[:, self.labels.index(name)] if name in self.labels else None

    @property
    def in_degrees(self) -> bool:
        return self.header.get("indegrees", "yes").strip().lower() in ("yes", "true", "1")


def read_storage(path: str | Path) -> Storage:
    """Parse a .mot/.sto file; InputFileError names what is wrong with the header or the numbers."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise InputFileError(f"cannot read: {exc.strerror}", path) from None
    lines = text.splitlines()
    if not lines:
        raise InputFileError("empty file", path)
    try:
        end = next(
            i for i, line in enumerate(lines[:MAX_HEADER_LINES]) if line.strip().lower() == "endheader"
        )
    except StopIteration:
        raise InputFileError(
            "no 'endheader' line: not an OpenSim storage file (or a broken header)", path
        ) from None
    header: dict[str, str] = {}
    for line in lines[:end]:
        if "=" in line:
            key, _, value = line.partition("=")
            header[key.strip().lower()] = value.strip()
    body = [(n, line) for n, line in enumerate(lines[end + 1 :], start=end + 2) if line.strip()]
    if not body:
        raise InputFileError("no column labels after 'endheader'", path)
    first = body[0][1]
    labels = [x.strip() for x in (first.split("\t") if "\t" in first else first.split()) if x.strip()]
    if not labels or labels[0].lower() != "time":
        found = repr(labels[0]) if labels else "(none)"
        raise InputFileError(f"first column is {found}, expected 'time'", path)
    rows = []
    last = body[-1][0]
    for number, line in body[1:]:
        fields = line.split()
        if len(fields) != len(labels):
            if number == last and rows:  # a cut-off last line: keep the rows before it
                break
            raise InputFileError(f"line {number}: {len(fields)} values for {len(labels)} columns", path)
        try:
            rows.append([float(x) for x in fields])
        except ValueError:
            raise InputFileError(f"line {number}: a value is not a number", path) from None
    if len(rows) < 2:
        raise InputFileError(f"only {len(rows)} data row(s)", path)
    data = np.asarray(rows)
    if not np.all(np.diff(data[:, 0]) > 0):
        raise InputFileError("time column is not strictly increasing", path)
    expected = header.get("nrows") or header.get("datarows")
    storage = Storage(header, labels, data)
    if expected and expected.isdigit() and int(expected) != len(rows):
        storage.header["_warning"] = f"header says {expected} rows, file has {len(rows)}"
    return storage


def _grf_columns(labels: list[str]) -> dict[str, tuple[str, str]]:
    """side -> (fore-aft column, vertical column): OpenSim x forward, y up."""
    found: dict[str, tuple[str, str]] = {}
    for label in labels:
        m = re.fullmatch(r"(.*?)ground_force_vx", label)
        if not m or (m.group(1) + "ground_force_vy") not in labels:
            continue
        prefix = m.group(1).lower()
        side = "left" if ("l" in re.split(r"[_\s]", prefix) or prefix.startswith("1_")) else "right"
        if "r" in re.split(r"[_\s]", prefix):
            side = "right"
        found.setdefault(side, (label, m.group(1) + "ground_force_vy"))
    return found


@lru_cache(maxsize=1)
def _abbreviations() -> dict[str, str]:
    """Model muscle base name -> the paper's abbreviation (imported late: gaitsim.model loads MuJoCo)."""
    from gaitsim.model.names import LEG_MUSCLES

    return dict(LEG_MUSCLES)


def muscle_key(name: str) -> tuple[str, str] | None:
    """``"soleus_r"``, ``"SOL_r"`` or ``"/forceset/soleus_r/activation"`` -> ``("SOL", "r")``; else None."""
    table = _abbreviations()
    for part in reversed([p for p in name.strip().split("/") if p]):
        m = re.fullmatch(r"(.+)_([rl])", part)
        if not m:
            continue
        base = m.group(1)
        abbreviation = table.get(base.lower(), base.upper() if base.upper() in table.values() else None)
        if abbreviation is not None:
            return abbreviation, m.group(2)
    return None


def read_opensim(path: str | Path) -> GaitTrial:
    """Read IK coordinates, GRF and/or muscle excitations from an OpenSim .mot/.sto file."""
    path = Path(path)
    st = read_storage(path)
    time = st.data[:, 0] - st.data[0, 0]
    to_deg = 1.0 if st.in_degrees else 180.0 / math.pi
    angles = {
        key: sign * to_deg * st.column(name)
        for name, (key, sign) in COORDINATES.items()
        if st.column(name) is not None
    }
    grf = {}
    for side, (fore_aft, vertical) in _grf_columns(st.labels).items():
        grf[side] = np.stack([st.column(fore_aft), st.column(vertical)], axis=1)
    muscles = [(label, muscle_key(label)) for label in st.labels[1:]]
    muscles = [(label, key) for label, key in muscles if key is not None]
    meta = {"header": dict(st.header), "columns": st.labels, "rate_hz": float(1.0 / np.median(np.diff(time)))}
    meta["time_offset_s"] = float(st.data[0, 0])
    if "_warning" in st.header:
        meta["warnings"] = [st.header["_warning"]]
    tx = st.column("pelvis_tx")
    speed = None
    if tx is not None:
        meta["pelvis_x"] = tx
        speed = float(abs(np.polyfit(time, tx, 1)[0]))
    if not angles and not grf and not muscles:
        meta.setdefault("warnings", []).append(
            "no recognized columns (sagittal coordinates, ground_force_v*, muscles): nothing to analyse"
        )
    return GaitTrial(
        source=str(path),
        kind="opensim",
        time=time,
        angles=angles,
        grf_time=time if grf else None,
        grf=grf,
        excitation_names=tuple(f"{abbr}_{side}" for _, (abbr, side) in muscles),
        excitations=np.stack([st.column(label) for label, _ in muscles], axis=1) if muscles else None,
        speed=speed if speed and speed > 0.05 else None,
        meta=meta,
    )


def write_storage(
    path: str | Path, name: str, labels: list[str], data: np.ndarray, *, in_degrees: bool
) -> None:
    """Write an OpenSim storage file (version 1 header, tab-separated) atomically."""
    data = np.asarray(data, dtype=float)
    if data.ndim != 2 or data.shape[1] != len(labels):
        raise ValueError(f"data shape {data.shape} does not match {len(labels)} labels")
    lines = [
        name,
        "version=1",
        f"nRows={data.shape[0]}",
        f"nColumns={data.shape[1]}",
        f"inDegrees={'yes' if in_degrees else 'no'}",
        "endheader",
        "\t".join(labels),
    ]
    lines += ["\t".join(f"{v:.10g}" for v in row) for row in data]
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(lines) + "\n", encoding="utf-8")
