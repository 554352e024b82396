"""Export a gaitsim results file for other tools: OpenSim .mot/.sto, C3D, CSV.

* ``mot``: coordinates of gait9dof18musc with OpenSim names and signs (knee flexion and anterior pelvic
  tilt negative), rotations in degrees (``inDegrees=yes``), translations in m — loads as motion onto
  the model.
* ``sto``: muscle excitations (0..1), one column per model muscle (``iliopsoas_r`` …).
* ``c3d``: the sagittal angles as Plug-in Gait model outputs (``RHipAngles`` X = flexion, …, deg,
  clinical signs), the GRF as analog channels ``GRF_{R,L}_{FORE_AFT,VERTICAL}`` (N) at the frame
  rate, the gait events in the EVENT group and the body mass in ``PROCESSING:Bodymass`` (kg).
* ``csv``: one table: time (s), clinical angles (deg), GRF (N), excitations.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitsim.atomic import atomic_path
from gaitsim.errors import ConfigError, InputFileError
from gaitsim.io.opensim import write_storage

FORMATS = ("mot", "sto", "c3d", "csv")
#: gaitsim angle key -> Plug-in Gait output label.
PIG_LABELS = {
    "pelvis_tilt": ("RPelvisAngles", "LPelvisAngles"),
    "hip_r": ("RHipAngles",),
    "knee_r": ("RKneeAngles",),
    "ankle_r": ("RAnkleAngles",),
    "hip_l": ("LHipAngles",),
    "knee_l": ("LKneeAngles",),
    "ankle_l": ("LAnkleAngles",),
}
GRF_CHANNELS = ("GRF_R_FORE_AFT", "GRF_R_VERTICAL", "GRF_L_FORE_AFT", "GRF_L_VERTICAL")
EVENT_LABELS = {"foot_strike": "Foot Strike", "foot_off": "Foot Off"}


def export_results(source: str | Path, fmt: str, output: str | Path) -> Path:
    """Write ``source`` (a results .h5 with time series) as ``fmt`` to ``output``; returns the path."""
    from gaitsim.results import read_results

    fmt = fmt.strip().lower()
    if fmt not in FORMATS:
        raise ConfigError(f"--format must be one of {', '.join(FORMATS)}, not {fmt!r}")
    res = read_results(source)
    if res.trajectory is None:
        raise InputFileError("solution file without time series: replay it first (`gaitsim replay`)", source)
    output = Path(output)
    writer = {"mot": write_mot, "sto": write_excitations, "c3d": write_c3d, "csv": write_csv}[fmt]
    writer(res, output)
    return output


def write_mot(res, path: Path) -> None:
    """Coordinates (OpenSim names and signs; deg for rotations, m for translations)."""
    from gaitsim.results import COORDINATE_NAMES

    tr = res.trajectory
    q = np.array(tr.qpos, dtype=float)
    for j, name in enumerate(COORDINATE_NAMES):
        if name not in ("pelvis_tx", "pelvis_ty"):
            q[:, j] = np.degrees(q[:, j])
    data = np.column_stack([tr.time, q])
    write_storage(
        path, "Coordinates", ["time", *COORDINATE_NAMES], data, in_degrees=True, model="gait9dof18musc"
    )


def write_excitations(res, path: Path) -> None:
    """Muscle excitations (0..1) per model muscle."""
    tr = res.trajectory
    names = list(res.muscle_names) or [f"muscle_{i}" for i in range(tr.excitation.shape[1])]
    data = np.column_stack([tr.time, tr.excitation])
    write_storage(path, "Excitations", ["time", *names], data, in_degrees=False)


def write_csv(res, path: Path) -> None:
    """Time, clinical angles (deg), per-foot GRF (N) and excitations in one CSV table."""
    import pandas as pd

    tr = res.trajectory
    columns = {"time_s": tr.time}
    for key, values in tr.clinical_angles().items():
        columns[f"{key}_deg"] = values
    for s, side in enumerate(("right", "left")):
        columns[f"grf_{side}_fore_aft_N"] = tr.grf[:, s, 0]
        columns[f"grf_{side}_vertical_N"] = tr.grf[:, s, 1]
    for j, name in enumerate(res.muscle_names):
        columns[f"excitation_{name}"] = tr.excitation[:, j]
    with atomic_path(path) as tmp:
        pd.DataFrame(columns).to_csv(tmp, index=False, float_format="%.6g")


def c3d_event_arrays(events: dict[str, np.ndarray]) -> tuple[list[str], list[str], np.ndarray]:
    """(labels, contexts, times 2 x N as minutes/seconds) for the C3D EVENT group."""
    labels, contexts, seconds = [], [], []
    for key, times in events.items():
        kind, _, side = key.rpartition("_")
        if kind not in EVENT_LABELS or side not in ("r", "l"):
            continue
        for t in np.asarray(times, dtype=float).ravel():
            labels.append(EVENT_LABELS[kind])
            contexts.append("Right" if side == "r" else "Left")
            seconds.append(float(t))
    seconds_arr = np.asarray(seconds)
    return labels, contexts, np.vstack([np.zeros_like(seconds_arr), seconds_arr])


def write_c3d(res, path: Path) -> None:
    """Angles as Plug-in Gait outputs, GRF as analogs, events and body mass; readable by ezc3d."""
    import ezc3d

    tr = res.trajectory
    time = np.asarray(tr.time, dtype=float)
    steps = np.diff(time)
    if time.size < 2 or np.ptp(steps) > 1e-6 * max(float(np.mean(steps)), 1e-12):
        raise InputFileError("C3D needs a constant sampling interval; this results file has none", path)
    rate = 1.0 / float(np.mean(steps))
    angles = tr.clinical_angles()
    labels, columns = [], []
    for key, names in PIG_LABELS.items():
        for name in names:
            labels.append(name)
            columns.append(angles[key])
    points = np.zeros((4, len(labels), time.size))
    points[0] = np.asarray(columns)
    points[3] = 1.0
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [rate]
    c["parameters"]["POINT"]["LABELS"]["value"] = tuple(labels)
    c["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    c["data"]["points"] = points
    c.add_parameter("POINT", "ANGLES", labels)
    c.add_parameter("POINT", "ANGLE_UNITS", ["deg"])
    c["parameters"]["ANALOG"]["RATE"]["value"] = [rate]
    c["parameters"]["ANALOG"]["LABELS"]["value"] = GRF_CHANNELS
    c["parameters"]["ANALOG"]["UNITS"]["value"] = ["N"] * len(GRF_CHANNELS)
    grf = np.asarray(tr.grf, dtype=float)
    c["data"]["analogs"] = np.stack([grf[:, 0, 0], grf[:, 0, 1], grf[:, 1, 0], grf[:, 1, 1]])[None]
    ev_labels, contexts, times = c3d_event_arrays(res.events)
    if ev_labels:
        c.add_parameter("EVENT", "USED", [len(ev_labels)])
        c.add_parameter("EVENT", "LABELS", ev_labels)
        c.add_parameter("EVENT", "CONTEXTS", contexts)
        c.add_parameter("EVENT", "TIMES", times)
        c.add_parameter("EVENT", "ICON_IDS", [1 if x == "Foot Strike" else 2 for x in ev_labels])
    if res.body_mass:
        c.add_parameter("PROCESSING", "Bodymass", [float(res.body_mass)])
    c.add_parameter("PROCESSING", "Units", ["angles deg clinical signs; GRF N fore-aft +, vertical up +"])
    with atomic_path(path, suffix=".tmp.c3d") as tmp:  # ezc3d writes elsewhere unless the name ends .c3d
        c.write(str(tmp))
