"""OpenSim storage files (.mot / .sto) in and out, with OpenSim signs converted at this boundary.

Reading: header up to ``endheader`` (``inDegrees`` honoured), one tab-separated label row, numbers.
Recognized columns: sagittal coordinates (``pelvis_tilt``, ``hip_flexion_r``, ``knee_angle_r``,
``ankle_angle_r``, …); ground reaction forces ``ground_force_v{x,y,z}`` (right foot) and
``1_ground_force_v*`` (left foot) as in OpenSim's example external-loads files, or with ``r_``/``l_`` in
the name; muscle excitations/activations named after the model's muscles.

Sign conventions differ between OpenSim model families, so each coordinate's sign is read from the
model the file belongs to (:func:`coordinate_conventions`), in this order of evidence:

1. the model file (``.osim``) passed to the reader or named in the header (``model=…``): a hinge's
   flexion is the larger side of its ``<range>`` (gait9dof18musc knee −120…10°: flexion negative;
   Rajagopal 2015 knee 0…120°: flexion positive);
2. a model family named in the header (``model=gait9dof18musc`` as gaitsim's own export writes) or
   recognized from the coordinate names (``knee_angle_r_beta`` exists only in the Rajagopal 2015
   family, knee flexion positive);
3. the values themselves (a knee that runs 0…70° flexes positive, −70…0° negative) — a guess, and the
   trial's warnings say so.

Pelvis tilt, hip flexion and ankle angle have the same sign in every family known here (anterior tilt
negative, hip flexion positive, dorsiflexion positive); gaitsim's clinical signs are all positive.

Pelvic tilt and hip flexion of the Delp 1990 / gait2392 pelvis family (gait9dof18musc,
gait10dof18musc, gait2354, gait2392, …; also assumed when the family is not stated) are moved to the
clinical ASIS–sacrum pelvis frame by :data:`gaitsim.pelvis_frame.CLINICAL_TILT_OFFSET_DEG` (+3.18°),
the same definition simulated walks use. The Rajagopal 2015 family's pelvis frame is a different one:
no offset is applied there, and the trial's warnings say so.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from gaitsim.atomic import atomic_path
from gaitsim.errors import InputFileError
from gaitsim.gaitdata import GaitTrial
from gaitsim.pelvis_frame import CLINICAL_TILT_OFFSET_DEG
from gaitsim.walking import fitted_speed

#: OpenSim coordinate -> (gaitsim angle key, sign to clinical in the gait2392 / gait9dof18musc family).
COORDINATES: dict[str, tuple[str, float]] = {
    "pelvis_tilt": ("pelvis_tilt", -1.0),
    "hip_flexion_r": ("hip_r", 1.0),
    "knee_angle_r": ("knee_r", -1.0),
    "ankle_angle_r": ("ankle_r", 1.0),
    "hip_flexion_l": ("hip_l", 1.0),
    "knee_angle_l": ("knee_l", -1.0),
    "ankle_angle_l": ("ankle_l", 1.0),
}
#: Coordinates whose flexion direction differs between families (decided per file).
HINGES = ("knee_angle_r", "knee_angle_l")
#: Model families: name fragment (lower case) -> knee flexion sign (clinical = sign x OpenSim value).
FAMILIES: dict[str, tuple[str, float]] = {
    "gait9dof18musc": ("gait9dof18musc (OpenSim-RL)", -1.0),
    "gait10dof18musc": ("gait10dof18musc", -1.0),
    "gait14dof22musc": ("gait14dof22musc (OpenSim-RL)", -1.0),
    "gait2354": ("gait2354", -1.0),
    "gait2392": ("gait2392", -1.0),
    "rajagopal": ("Rajagopal 2015", 1.0),
    "lai": ("Lai-Arnold / Rajagopal 2015 family", 1.0),
}
#: A coordinate only the Rajagopal 2015 family has (its patella/knee coupler).
RAJAGOPAL_COORDINATES = ("knee_angle_r_beta", "knee_angle_l_beta")


@dataclass(frozen=True)
class Convention:
    """How one OpenSim coordinate becomes a clinical angle: ``clinical = sign x value + offset`` (deg).

    ``basis`` says where the sign came from; ``guessed`` is True when only the values decided it;
    ``offset`` (deg) is the clinical pelvis frame's offset for pelvis tilt and hip flexion
    (:mod:`gaitsim.pelvis_frame`), 0 otherwise.
    """

    coordinate: str
    angle: str
    sign: float
    basis: str
    guessed: bool = False
    offset: float = 0.0


def model_hinge_signs(model: str | Path) -> dict[str, float]:
    """Flexion sign of each knee coordinate of an ``.osim`` model, from its ``<range>`` (rad).

    Flexion is the larger excursion of the range: ``-2.09 0.17`` -> -1, ``0 2.09`` -> +1.
    """
    model = Path(model)
    try:
        text = model.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise InputFileError(f"cannot read the model: {exc.strerror}", model) from None
    # a regular expression, not an XML parser: OpenSim 3 files use tags such as
    # <HuntCrossleyForce::ContactParametersSet>, which strict XML parsers reject
    signs = {}
    for match in re.finditer(r'<Coordinate\s+name="([^"]+)"\s*>(.*?)</Coordinate>', text, re.DOTALL):
        name, body = match.groups()
        found = re.search(r"<range>\s*([-+0-9.eE]+)\s+([-+0-9.eE]+)\s*</range>", body)
        if name in HINGES and found:
            low, high = float(found.group(1)), float(found.group(2))
            signs[name] = 1.0 if high > -low else -1.0
    return signs


def _named_model(st: Storage, folder: Path) -> tuple[Path | None, str | None]:
    """(model file, family key) named by the header's ``model=`` entry (or a line ending ``.osim``)."""
    value = st.header.get("model") or next((x for x in st.header_lines if x.lower().endswith(".osim")), "")
    value = value.strip()
    if not value:
        return None, None
    candidate = Path(value) if Path(value).is_absolute() else folder / value
    if candidate.suffix.lower() == ".osim" and candidate.is_file():
        return candidate, None
    stem = Path(value).stem.lower()
    family = next((key for key in FAMILIES if key in stem), None)
    return None, family


def coordinate_conventions(
    st: Storage, *, model: str | Path | None = None, folder: Path = Path(".")
) -> tuple[list[Convention], list[str]]:
    """Conventions of the recognized coordinates of ``st`` and warnings (module docstring: evidence order)."""
    named_file, family = _named_model(st, folder)
    model_file = Path(model) if model is not None else named_file
    hinge: dict[str, tuple[float, str, bool]] = {}
    warnings: list[str] = []
    if model_file is not None:
        for name, sign in model_hinge_signs(model_file).items():
            hinge[name] = (sign, f"model {model_file.name}: range", False)
    elif family is not None:
        label, sign = FAMILIES[family]
        hinge = {name: (sign, f"model named in the header: {label}", False) for name in HINGES}
    elif any(name in st.labels for name in RAJAGOPAL_COORDINATES):
        hinge = {
            name: (1.0, "coordinate names: knee_angle_*_beta (Rajagopal 2015 family)", False)
            for name in HINGES
        }
    to_deg = 1.0 if st.in_degrees else 180.0 / math.pi
    named = (model_file.stem.lower() if model_file is not None else "") + " " + (family or "")
    rajagopal = any(k in named for k in ("rajagopal", "lai")) or any(
        name in st.labels for name in RAJAGOPAL_COORDINATES
    )
    pelvis_offset = 0.0 if rajagopal else CLINICAL_TILT_OFFSET_DEG
    pelvis_basis = (
        "Rajagopal 2015 pelvis frame, no clinical-frame offset known"
        if rajagopal
        else f"Delp 1990 pelvis, {CLINICAL_TILT_OFFSET_DEG:+.2f} deg to the clinical ASIS-sacrum frame"
    )
    conventions = []
    for name, (key, default_sign) in COORDINATES.items():
        values = st.column(name)
        if values is None:
            continue
        if name not in HINGES:
            basis = "sign same in every OpenSim gait model"
            offset = 0.0
            if key in ("pelvis_tilt", "hip_r", "hip_l"):
                basis, offset = f"{basis}; {pelvis_basis}", pelvis_offset
            conventions.append(Convention(name, key, default_sign, basis, offset=offset))
            continue
        low, high = (float(np.percentile(values * to_deg, q)) for q in (5, 95))
        from_values = 1.0 if high > -low else -1.0
        span = f"{low:.0f}…{high:.0f}°"
        if name in hinge:
            sign, basis, _ = hinge[name]
            if sign != from_values and max(abs(low), abs(high)) > 20:
                warnings.append(
                    f"{name}: {basis} gives knee flexion {'+' if sign > 0 else '−'}, but the values "
                    f"run {span}; check that the file belongs to that model"
                )
            conventions.append(Convention(name, key, sign, basis))
        else:
            basis = (
                f"guessed from the values ({span}): flexion {'positive' if from_values > 0 else 'negative'}"
            )
            conventions.append(Convention(name, key, from_values, basis, guessed=True))
    guessed = [c for c in conventions if c.guessed]
    if guessed:
        warnings.append(
            "knee sign convention not stated by a model (no .osim, no model= header, no family-specific "
            "coordinate): " + "; ".join(f"{c.coordinate} {c.basis}" for c in guessed)
        )
    return conventions, warnings


TRANSLATIONS = ("pelvis_tx", "pelvis_ty", "pelvis_tz")
MAX_HEADER_LINES = 200


class Storage:
    """A parsed storage file: header key/values (keys lower case), header lines, labels, data (N, C)."""

    def __init__(
        self, header: dict[str, str], labels: list[str], data: np.ndarray, header_lines: tuple[str, ...] = ()
    ) -> None:
        self.header = header
        self.labels = labels
        self.data = data
        self.header_lines = header_lines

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
    storage = Storage(header, labels, data, tuple(line.strip() for line in lines[:end]))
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


def read_opensim(path: str | Path, *, model: str | Path | None = None) -> GaitTrial:
    """Read IK coordinates, GRF and/or muscle excitations from an OpenSim .mot/.sto file.

    ``model``: the ``.osim`` the file belongs to, for its coordinates' sign conventions (else the
    header, the coordinate names or the values decide; see the module docstring).
    """
    path = Path(path)
    st = read_storage(path)
    time = st.data[:, 0] - st.data[0, 0]
    to_deg = 1.0 if st.in_degrees else 180.0 / math.pi
    conventions, convention_warnings = coordinate_conventions(st, model=model, folder=path.parent)
    angles = {c.angle: c.sign * to_deg * st.column(c.coordinate) + c.offset for c in conventions}
    grf = {}
    for side, (fore_aft, vertical) in _grf_columns(st.labels).items():
        grf[side] = np.stack([st.column(fore_aft), st.column(vertical)], axis=1)
    muscles = [(label, muscle_key(label)) for label in st.labels[1:]]
    muscles = [(label, key) for label, key in muscles if key is not None]
    meta = {"header": dict(st.header), "columns": st.labels, "rate_hz": float(1.0 / np.median(np.diff(time)))}
    meta["time_offset_s"] = float(st.data[0, 0])
    meta["conventions"] = tuple(conventions)
    meta["warnings"] = ([st.header["_warning"]] if "_warning" in st.header else []) + convention_warnings
    tx = st.column("pelvis_tx")
    speed = None
    heel_x: dict[str, np.ndarray] = {}
    toe_x: dict[str, np.ndarray] = {}
    if tx is not None:
        speed = fitted_speed(time, tx)
        heel_x, toe_x = _foot_kinematics(meta, st, conventions, angles)
    if not angles and not grf and not muscles:
        meta["warnings"].append(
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
        pelvis_x=tx,
        heel_x=heel_x,
        toe_x=toe_x,
        meta=meta,
    )


def _foot_kinematics(
    meta: dict, st: Storage, conventions: list[Convention], angles: dict
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Heel and toe forward positions (side -> (T,) m) by posing gaitsim's model; ``({}, {})`` if none.

    The file's coordinates are first brought to gait9dof18musc signs (rad): ``model = gait2392 sign x
    (clinical - offset)``, so a Rajagopal-family knee (flexion +) poses the model the right way round.
    Only sides with hip, knee and ankle; the pelvis origin's x becomes the reference
    (``meta["foot_pelvis_x"]``; also ``meta["foot_lowest_y"]`` and ``meta["foot_source"]``).
    """
    from gaitsim.io.foot_kinematics import HEIGHT_SOURCE, SOURCE, foot_positions

    coords = {}
    for c in conventions:
        gait2392_sign = COORDINATES[c.coordinate][1]
        coords[c.coordinate] = np.radians(gait2392_sign * (angles[c.angle] - c.offset))
    for name in ("pelvis_tx", "pelvis_ty"):
        if st.column(name) is not None:
            coords[name] = st.column(name)
    feet = foot_positions(coords)
    if not feet["heel"]:
        return {}, {}
    meta["foot_pelvis_x"] = feet["pelvis"]["x"]
    meta["foot_lowest_y"] = feet["lowest"]
    meta["foot_source"] = SOURCE
    # gaitsim's own model (its export writes model=gait9dof18musc): the feet are exactly the model's, so
    # contact with the ground is seen directly (height rule); any other model (a scaled subject): Zeni
    if _named_model(st, Path("."))[1] == "gait9dof18musc":
        meta["foot_source"] = HEIGHT_SOURCE
    return feet["heel"], feet["toe"]


def write_storage(
    path: str | Path,
    name: str,
    labels: list[str],
    data: np.ndarray,
    *,
    in_degrees: bool,
    model: str | None = None,
) -> None:
    """Write an OpenSim storage file (version 1 header, tab-separated) atomically.

    ``model`` (e.g. ``"gait9dof18musc"``) goes into the header as ``model=…`` so a reader knows the
    coordinates' sign conventions.
    """
    data = np.asarray(data, dtype=float)
    if data.ndim != 2 or data.shape[1] != len(labels):
        raise ValueError(f"data shape {data.shape} does not match {len(labels)} labels")
    lines = [
        name,
        "version=1",
        f"nRows={data.shape[0]}",
        f"nColumns={data.shape[1]}",
        f"inDegrees={'yes' if in_degrees else 'no'}",
        *([f"model={model}"] if model else []),
        "endheader",
        "\t".join(labels),
    ]
    lines += ["\t".join(f"{v:.10g}" for v in row) for row in data]
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(lines) + "\n", encoding="utf-8")
