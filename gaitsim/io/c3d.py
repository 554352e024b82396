"""C3D files -> :class:`GaitTrial`: points in metres, Plug-in Gait angles or marker angles, GRF, events.

Traps handled here (each seen in real files): ``EVENT:TIMES`` returned flat instead of 2 x N
(row 0 minutes, row 1 seconds); event times absolute, i.e. counted from frame 1 rather than from the
trial's first frame; labels prefixed ``Subject:``; numbered labels ``Foot Strike1``; duplicate marker
labels; ``POINT:LABELS`` longer than the number of points (``LABELS2`` continues it).

Event vocabularies read (:data:`EVENT_VOCABULARIES`; the one used is kept in ``meta``): Vicon Nexus
``Foot Strike``/``Foot Off`` (also ``Heel Strike``, ``Toe Off``, ``Foot Contact``) with the side in
``EVENT:CONTEXTS``; Visual3D/Qualisys ``RHS``/``LHS``/``RTO``/``LTO`` (also ``RFS``, ``LFO``, ``RIC``),
no context needed; ``R_FS``/``L_FO``/``Right_FS``-style labels.

Subject data (:func:`subject_data`): mass, height and leg length from ``PROCESSING`` (Vicon:
``Bodymass`` kg, ``Height`` mm, ``{L,R}LegLength`` mm) or from a ``SUBJECTS``/``SUBJECT`` group, either as
named parameters (``WEIGHT``/``MASS``, ``HEIGHT``, ``LEG_LENGTH``) or as ``LABELS``/``VALUES`` pairs;
a height or length unit is read from the group's ``UNITS`` when stored, else from its magnitude
(> 300 mm, > 3 cm, else m), and the guess is noted.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gaitsim.errors import InputFileError
from gaitsim.gaitdata import EmgChannels, GaitTrial
from gaitsim.io.c3d_check import header_frame_count, load_c3d_guarded
from gaitsim.io.emg_labels import is_emg_channel
from gaitsim.io.markers import (
    foot_point,
    marker_angles,
    pelvis_centre,
    recognized_marker_set,
    sagittal_frame,
    unrecognized_set_message,
)
from gaitsim.io.plates import feet_grf
from gaitsim.walking import fitted_speed

LENGTH_UNITS = {"mm": 1e-3, "cm": 1e-2, "m": 1.0, "in": 0.0254}
#: Plug-in Gait model outputs: angle key -> label without the side letter (X component = sagittal).
PIG_ANGLES = {"pelvis_tilt": "PelvisAngles", "hip": "HipAngles", "knee": "KneeAngles", "ankle": "AnkleAngles"}
#: Vicon-style event names (side from EVENT:CONTEXTS) -> event kind.
EVENT_NAMES = {
    "foot strike": "foot_strike",
    "heel strike": "foot_strike",
    "foot contact": "foot_strike",
    "initial contact": "foot_strike",
    "foot off": "foot_off",
    "toe off": "foot_off",
}
SIDE_NAMES = {"right": "r", "left": "l", "r": "r", "l": "l"}
#: Abbreviated event codes -> event kind (Visual3D/Qualisys RHS/LTO, *_FS/*_FO).
EVENT_CODES = {
    "hs": "foot_strike",
    "fs": "foot_strike",
    "ic": "foot_strike",
    "to": "foot_off",
    "fo": "foot_off",
}
EVENT_VOCABULARIES = (
    "Vicon Nexus (Foot Strike/Foot Off + context)",
    "Visual3D/Qualisys (RHS/LHS/RTO/LTO)",
    "side_code (R_FS/L_FO)",
)
_JOINED = re.compile(r"(?P<side>[rl])(?P<code>hs|fs|ic|to|fo)")
_SEPARATED = re.compile(
    r"(?:(?P<side>r|l|right|left)[_\s-]+(?P<code>hs|fs|ic|to|fo)|(?P<code2>hs|fs|ic|to|fo)[_\s-]+(?P<side2>r|l|right|left))"
)


def event_kind(label: str, context: str) -> tuple[str, str, str] | None:
    """(``foot_strike``/``foot_off``, side ``r``/``l``, vocabulary) of one stored event, or None."""
    name = re.sub(r"\d+$", "", strip_prefix(str(label))).strip().lower()
    context = str(context).strip().lower()
    if name in EVENT_NAMES and context in SIDE_NAMES:
        return EVENT_NAMES[name], SIDE_NAMES[context], EVENT_VOCABULARIES[0]
    m = _JOINED.fullmatch(name)
    if m:
        return EVENT_CODES[m["code"]], m["side"], EVENT_VOCABULARIES[1]
    m = _SEPARATED.fullmatch(name)
    if m:
        code, side = m["code"] or m["code2"], m["side"] or m["side2"]
        return EVENT_CODES[code], SIDE_NAMES[side], EVENT_VOCABULARIES[2]
    return None


@dataclass(frozen=True)
class SubjectData:
    """Anthropometry found in a C3D: mass (kg), height (m), leg length (m), and where each came from."""

    mass_kg: float | None = None
    height_m: float | None = None
    leg_length_m: float | None = None
    sources: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()


def _param(params: dict, group: str, name: str, default: Any = None) -> Any:
    try:
        return params[group][name]["value"]
    except (KeyError, TypeError):
        return default


def _labels(params: dict, group: str, count: int) -> list[str]:
    """LABELS, LABELS2, … concatenated, stripped, cut to the number of channels in the data."""
    labels: list[str] = []
    for suffix in ("", *(str(i) for i in range(2, 10))):
        part = _param(params, group, "LABELS" + suffix)
        if part is None:
            break
        labels.extend(str(x).strip() for x in part)
    labels += [f"unnamed_{i}" for i in range(len(labels), count)]
    return labels[:count]


def strip_prefix(label: str) -> str:
    """``"Matt:RKNE"`` -> ``"RKNE"``."""
    return label.rsplit(":", 1)[-1].strip()


def _first_number(value: Any) -> float | None:
    arr = np.asarray(value, dtype=float).ravel() if value is not None else np.empty(0)
    return float(arr[0]) if arr.size and np.isfinite(arr[0]) and arr[0] > 0 else None


def read_events(
    params: dict, first_frame: int, rate: float, duration: float
) -> tuple[dict, list[str], tuple[str, ...]]:
    """EVENT group -> ({"foot_strike_r": times (s, trial clock), …}, warnings, vocabularies used)."""
    labels = _param(params, "EVENT", "LABELS") or []
    contexts = _param(params, "EVENT", "CONTEXTS") or []
    raw = np.asarray(_param(params, "EVENT", "TIMES", []), dtype=float)
    n = len(labels)
    used = _first_number(_param(params, "EVENT", "USED"))
    if used is not None and int(used) < n:  # entries past EVENT:USED are leftovers, not events
        n = int(used)
        labels = list(labels)[:n]
    warnings: list[str] = []
    if n == 0:
        return {}, warnings, ()
    if raw.ndim == 2 and raw.shape[0] == 2:
        minutes, seconds = raw[0], raw[1]
    elif raw.ndim == 1 and raw.size >= 2 * n:  # flat: pairs (minutes, seconds)
        minutes, seconds = raw[: 2 * n].reshape(n, 2).T
    elif raw.size == n:
        minutes, seconds = np.zeros(n), raw
    else:
        return {}, [f"EVENT:TIMES has {raw.size} values for {n} labels; events ignored"], ()
    absolute = minutes[:n] * 60.0 + seconds[:n]
    start = first_frame / rate
    events: dict[str, list[float]] = {}
    vocabularies: list[str] = []
    outside = 0
    for i, label in enumerate(labels):
        kind = event_kind(label, contexts[i] if i < len(contexts) else "")
        if kind is None:
            continue
        t = float(absolute[i] - start)
        if t < -0.5 / rate or t > duration + 0.5 / rate:
            outside += 1
            continue
        events.setdefault(f"{kind[0]}_{kind[1]}", []).append(t)
        if kind[2] not in vocabularies:
            vocabularies.append(kind[2])
    if outside:
        warnings.append(f"{outside} event(s) outside the recorded frames ignored")
    if not events and not outside:
        seen = sorted({strip_prefix(str(x)) for x in labels})
        warnings.append(
            f"{n} stored event(s) with labels gaitsim does not read ({', '.join(seen[:8])}); "
            f"known: {'; '.join(EVENT_VOCABULARIES)}"
        )
    return {k: np.sort(np.asarray(v)) for k, v in events.items()}, warnings, tuple(vocabularies)


MASS_NAMES = ("BODYMASS", "BODY_MASS", "MASS", "WEIGHT")
HEIGHT_NAMES = ("HEIGHT", "BODY_HEIGHT", "STATURE")
LEG_NAMES = ("LEGLENGTH", "LEG_LENGTH")
SUBJECT_GROUPS = ("SUBJECTS", "SUBJECT")


def _length_m(value: float, unit: str | None, where: str, notes: list[str]) -> float:
    """A length in m from its stored unit, or from its magnitude when none is stored (noted)."""
    if unit and unit.strip().lower() in LENGTH_UNITS:
        return value * LENGTH_UNITS[unit.strip().lower()]
    guess = "mm" if value > 300 else "cm" if value > 3 else "m"
    notes.append(f"{where}: no unit stored, {value:g} read as {guess}")
    return value * LENGTH_UNITS[guess]


def _group_values(group: dict) -> dict[str, tuple[float, str | None]]:
    """UPPER name -> (first positive number, unit) of a subject group: named parameters and LABELS/VALUES."""
    found: dict[str, tuple[float, str | None]] = {}
    units = group.get("UNITS", {}).get("value") if isinstance(group.get("UNITS"), dict) else None
    labels = group.get("LABELS", {}).get("value") if isinstance(group.get("LABELS"), dict) else None
    values = group.get("VALUES", {}).get("value") if isinstance(group.get("VALUES"), dict) else None
    if labels is not None and values is not None:
        numbers = np.asarray(values, dtype=float).ravel()
        for i, label in enumerate(labels):
            if i < numbers.size and np.isfinite(numbers[i]) and numbers[i] > 0:
                unit = str(units[i]) if units is not None and i < len(units) else None
                found[str(label).strip().upper()] = (float(numbers[i]), unit)
    for name, entry in group.items():
        if name in ("LABELS", "VALUES", "UNITS") or not isinstance(entry, dict):
            continue
        try:
            number = _first_number(entry.get("value"))
        except (TypeError, ValueError):  # a text parameter (NAMES, MARKER_SETS)
            continue
        if number is not None:
            found.setdefault(str(name).strip().upper(), (number, None))
    return found


def subject_data(params: dict) -> SubjectData:
    """Mass, height and leg length from the usual places (module docstring), first found wins."""
    sources: list[str] = []
    notes: list[str] = []
    mass = height = leg = None
    mass = _first_number(_param(params, "PROCESSING", "Bodymass"))
    if mass is not None:
        sources.append("PROCESSING:Bodymass (kg)")
    value = _first_number(_param(params, "PROCESSING", "Height"))
    if value is not None:
        height = value * 1e-3
        sources.append("PROCESSING:Height (mm)")
    legs = [_first_number(_param(params, "PROCESSING", k)) for k in ("LLegLength", "RLegLength")]
    legs = [x for x in legs if x]
    if legs:
        leg = float(np.mean(legs)) * 1e-3
        sources.append("PROCESSING:{L,R}LegLength (mm)")
    for group_name in SUBJECT_GROUPS:
        group = params.get(group_name)
        if not isinstance(group, dict):
            continue
        values = _group_values(group)
        for name in MASS_NAMES:
            if mass is None and name in values:
                mass = values[name][0]
                sources.append(f"{group_name}:{name} (kg)")
        for name in HEIGHT_NAMES:
            if height is None and name in values:
                height = _length_m(*values[name], f"{group_name}:{name}", notes)
                sources.append(f"{group_name}:{name}")
        for name in LEG_NAMES:
            if leg is None and name in values:
                leg = _length_m(*values[name], f"{group_name}:{name}", notes)
                sources.append(f"{group_name}:{name}")
    if mass is not None and not 10.0 <= mass <= 300.0:
        notes.append(f"body mass {mass:g} is not a plausible mass in kg; ignored")
        mass = None
    if height is not None and not 0.5 <= height <= 2.5:
        notes.append(f"height {height:g} m is not plausible; ignored")
        height = None
    return SubjectData(mass, height, leg, tuple(sources), tuple(notes))


def _points(c: dict, params: dict) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray], list[str]]:
    """(markers in m, model outputs as stored, warnings), keyed by unprefixed label, (T, 3) each.

    Duplicate labels keep the trajectory with the most valid samples.
    """
    data = np.asarray(c["data"]["points"], dtype=float)
    labels = _labels(params, "POINT", data.shape[1])
    units = str((_param(params, "POINT", "UNITS") or ["mm"])[0]).strip().lower()
    scale = LENGTH_UNITS.get(units)
    warnings = []
    if scale is None:
        warnings.append(f"unknown POINT:UNITS {units!r}, assumed mm")
        scale = 1e-3
    model_groups = ("ANGLES", "FORCES", "MOMENTS", "POWERS", "SCALARS")
    model_labels = {strip_prefix(str(x)) for g in model_groups for x in (_param(params, "POINT", g) or [])}
    markers: dict[str, np.ndarray] = {}
    outputs: dict[str, np.ndarray] = {}
    for i, label in enumerate(labels):
        name = strip_prefix(label)
        xyz = data[:3, i, :].T.copy()
        is_output = name in model_labels or name.endswith(("Angles", "Angle", "Moment", "Power", "Force"))
        table = outputs if is_output else markers
        if not is_output:
            xyz *= scale
        if name in table and np.isfinite(table[name]).sum() >= np.isfinite(xyz).sum():
            continue
        table[name] = xyz
    return markers, outputs, warnings


def read_c3d(path: str | Path) -> GaitTrial:
    """Read one C3D file (any vendor) as a trial; see the module docstring for what is handled."""
    path = Path(path)
    c = load_c3d_guarded(path)
    params = c["parameters"]
    rate = float(np.asarray(_param(params, "POINT", "RATE", [0.0])).ravel()[0])
    if not rate > 0:
        raise InputFileError("POINT:RATE is missing or not positive", path)
    markers, outputs, warnings = _points(c, params)
    n_frames = int(np.asarray(c["data"]["points"]).shape[2])
    if n_frames < 2:
        raise InputFileError(f"only {n_frames} frame(s) of data", path)
    first_frame = int(c["header"]["points"]["first_frame"])
    expected = header_frame_count(path)
    if expected and 0 < n_frames < expected:
        warnings.append(f"file truncated: {n_frames} of {expected} frames present; the rest is ignored")
    time = np.arange(n_frames) / rate
    angles, angle_source = _angles(outputs, markers)
    events, event_warnings, vocabularies = read_events(params, first_frame, rate, float(time[-1]))
    warnings += event_warnings
    subject = subject_data(params)
    warnings += list(subject.notes)
    marker_set = recognized_marker_set(markers)
    if marker_set is None and markers and angle_source != "Plug-in Gait model outputs":
        warnings.append(unrecognized_set_message(markers))
    frame = sagittal_frame(markers)
    grf_time, grf, plate_notes = feet_grf(c, params, markers, frame, events, rate)
    if not grf:
        grf_time, grf = _analog_grf(c, params)
    warnings += plate_notes
    meta: dict[str, Any] = {
        "rate_hz": rate,
        "n_frames": n_frames,
        "first_frame": first_frame + 1,
        "angle_source": angle_source,
        "marker_set": marker_set,
        "event_vocabulary": vocabularies,
        "subject_sources": subject.sources,
        "markers": sorted(markers),
        "model_outputs": sorted(outputs),
        "analog_labels": _labels(params, "ANALOG", np.asarray(c["data"]["analogs"]).shape[1]),
        "analog_rate_hz": float(np.asarray(_param(params, "ANALOG", "RATE", [0.0])).ravel()[0]),
        "n_force_plates": len(c["data"].get("platform") or []),
        "warnings": warnings,
    }
    speed = pelvis_x = None
    heel_x, toe_x = {}, {}
    if frame is not None:
        pelvis_x = pelvis_centre(markers) @ frame.forward
        heel_x = {s: _forward(foot_point(markers, s), frame) for s in ("r", "l")}
        toe_x = {s: _forward(foot_point(markers, s, "toe"), frame) for s in ("r", "l")}
        speed = fitted_speed(time, pelvis_x, min_samples=10)
    emg = _emg(c, params)
    if emg is not None:
        meta["emg_labels"] = list(emg.labels)
    return GaitTrial(
        source=str(path),
        kind="c3d",
        emg=emg,
        time=time,
        angles=angles,
        events=events,
        grf_time=grf_time,
        grf=grf,
        body_mass=subject.mass_kg,
        height=subject.height_m,
        speed=speed,
        pelvis_x=pelvis_x,
        heel_x=heel_x,
        toe_x=toe_x,
        leg_length=subject.leg_length_m,
        meta=meta,
    )


def _emg(c: dict, params: dict) -> EmgChannels | None:
    """The analog channels that are EMG (label names a muscle, or label/description says EMG), as stored."""
    analogs = np.asarray(c["data"]["analogs"], dtype=float)
    if analogs.ndim != 3 or analogs.shape[1] == 0:
        return None
    labels = _labels(params, "ANALOG", analogs.shape[1])
    units = list(_param(params, "ANALOG", "UNITS") or [])
    descriptions = list(_param(params, "ANALOG", "DESCRIPTIONS") or [])
    plate_channels = {
        int(x) - 1 for x in np.asarray(_param(params, "FORCE_PLATFORM", "CHANNEL", []), float).ravel()
    }
    picked = [
        i
        for i, label in enumerate(labels)
        if i not in plate_channels
        and is_emg_channel(label, str(descriptions[i]) if i < len(descriptions) else "")
    ]
    if not picked:
        return None
    rate = float(np.asarray(_param(params, "ANALOG", "RATE", [0.0])).ravel()[0])
    return EmgChannels(
        rate_hz=rate,
        labels=tuple(labels[i] for i in picked),
        units=tuple(str(units[i]).strip() if i < len(units) else "" for i in picked),
        samples=analogs[0, picked, :].T.copy(),
    )


def _analog_grf(c: dict, params: dict) -> tuple[np.ndarray | None, dict[str, np.ndarray]]:
    """Per-foot GRF stored as analog channels ``GRF_{R,L}_{FORE_AFT,VERTICAL}`` (gaitsim's own export)."""
    analogs = np.asarray(c["data"]["analogs"], dtype=float)
    if analogs.ndim != 3 or analogs.shape[1] == 0:
        return None, {}
    labels = _labels(params, "ANALOG", analogs.shape[1])
    series = analogs[0]
    grf = {}
    for side, letter in (("right", "R"), ("left", "L")):
        names = (f"GRF_{letter}_FORE_AFT", f"GRF_{letter}_VERTICAL")
        if all(n in labels for n in names):
            grf[side] = np.stack([series[labels.index(n)] for n in names], axis=1)
    if not grf:
        return None, {}
    rate = float(np.asarray(_param(params, "ANALOG", "RATE", [0.0])).ravel()[0])
    return np.arange(series.shape[1]) / rate, grf


def _forward(p: np.ndarray | None, frame) -> np.ndarray | None:
    return None if p is None else p @ frame.forward


def _angles(outputs: dict[str, np.ndarray], markers: dict[str, np.ndarray]) -> tuple[dict, str]:
    """Plug-in Gait sagittal outputs when stored (X component, already clinical); else marker angles."""
    angles: dict[str, np.ndarray] = {}
    for key, label in PIG_ANGLES.items():
        for side, letter in (("r", "R"), ("l", "L")):
            xyz = outputs.get(letter + label)
            if xyz is None or not np.isfinite(xyz[:, 0]).any() or not np.any(xyz[:, 0]):
                continue
            if key == "pelvis_tilt":
                angles.setdefault("pelvis_tilt", xyz[:, 0].copy())
            else:
                angles[f"{key}_{side}"] = xyz[:, 0].copy()
    if angles:
        return angles, "Plug-in Gait model outputs"
    from_markers = marker_angles(markers)
    if from_markers:
        return from_markers, f"markers ({recognized_marker_set(markers) or 'partial set'})"
    return {}, "none"
