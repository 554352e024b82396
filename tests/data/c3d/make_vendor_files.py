"""Regenerate the vendor-convention C3D files (run from the repository root; needs ezc3d).

No public Qualisys/Visual3D or BTS/Davis walking file is shipped here, so two small files are made
with ezc3d from the real ``PiG_Motion-FlatFoot-Full.c3d`` (Vicon, 100 Hz, 315 frames, first frame
148, EMG at 1000 Hz): the same markers, EMG samples and event times, stored the way those vendors
store them. Event times below are the original's EVENT:TIMES minus 1.47 s (its first frame, 148, at
100 Hz), because these files start at frame 1.

* ``qualisys_events.c3d`` — Qualisys/Visual3D conventions: Plug-in Gait pelvis/leg marker labels;
  events labelled ``RHS``/``LHS``/``RTO``/``LTO`` with no ``EVENT:CONTEXTS``; mass and height in a
  ``SUBJECTS`` group as ``LABELS``/``VALUES`` pairs with ``UNITS`` (``Weight`` 47.5 kg,
  ``Height`` 150.5 cm); no model outputs, no force plates, no EMG.
* ``davis_bts.c3d`` — BTS/Davis conventions: Davis protocol marker labels in lower case with
  spaces (``r asis`` = RASI, ``sacrum`` = mid-PSIS, ``r knee 1`` = RKNE, ``r mall`` = RANK,
  ``r heel`` = RHEE, ``r met`` = RTOE (the Vicon file has no 5th-metatarsal marker)), and the same
  for the left side; events ``R_FS``/``R_FO``/``L_FS``/``L_FO``; ``SUBJECT:WEIGHT`` 47.5 and
  ``SUBJECT:HEIGHT`` 1505 (no unit stored: read as mm from its magnitude); EMG channels under
  BTS-style labels ``R RECTUS FEM.``, ``R SEMITEND.``, ``R TIB.ANT.``, ``R GASTR.LAT.``,
  ``R PERONEUS L.`` (and ``L …``), the original's ``R_RF`` … ``L_PE`` samples (V) unchanged.
"""

from __future__ import annotations

from pathlib import Path

import ezc3d
import numpy as np

HERE = Path(__file__).parent
SOURCE = HERE / "PiG_Motion-FlatFoot-Full.c3d"
FIRST_FRAME_S = 1.47
#: The source's events (label, context, absolute time s), read from its EVENT group.
EMG = {
    "R_RF": "R RECTUS FEM.",
    "R_ST": "R SEMITEND.",
    "R_TA": "R TIB.ANT.",
    "R_GL": "R GASTR.LAT.",
    "R_PE": "R PERONEUS L.",
    "L_RF": "L RECTUS FEM.",
    "L_ST": "L SEMITEND.",
    "L_TA": "L TIB.ANT.",
    "L_GL": "L GASTR.LAT.",
    "L_PE": "L PERONEUS L.",
}
PIG = ("RASI", "LASI", "RPSI", "LPSI", "RKNE", "LKNE", "RANK", "LANK", "RHEE", "LHEE", "RTOE", "LTOE")
DAVIS = {"ASI": "asis", "KNE": "knee 1", "ANK": "mall", "HEE": "heel", "TOE": "met"}


def _source():
    c = ezc3d.c3d(str(SOURCE))
    p = c["parameters"]
    labels = [x.strip() for x in p["POINT"]["LABELS"]["value"]]
    points = c["data"]["points"]
    markers = {name: points[:3, labels.index(name), :] for name in PIG}
    ev = p["EVENT"]
    times = np.asarray(ev["TIMES"]["value"], dtype=float).reshape(-1, 2)[:, 1]
    events = list(zip(ev["LABELS"]["value"], ev["CONTEXTS"]["value"], times - FIRST_FRAME_S, strict=True))
    analog_labels = [x.strip() for x in p["ANALOG"]["LABELS"]["value"]]
    emg = {name: c["data"]["analogs"][0, analog_labels.index(name), :] for name in EMG}
    return markers, events, emg


def _write(path: Path, markers: dict, events: list, analogs: dict, subject: tuple[str, dict]) -> None:
    c = ezc3d.c3d()
    names = list(markers)
    n = next(iter(markers.values())).shape[1]
    c["parameters"]["POINT"]["RATE"]["value"] = [100.0]
    c["parameters"]["POINT"]["LABELS"]["value"] = names
    c["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    pts = np.ones((4, len(names), n))
    for i, name in enumerate(names):
        pts[:3, i, :] = markers[name]
    c["data"]["points"] = pts
    if analogs:
        c["parameters"]["ANALOG"]["RATE"]["value"] = [1000.0]
        c["parameters"]["ANALOG"]["LABELS"]["value"] = list(analogs)
        c["parameters"]["ANALOG"]["UNITS"]["value"] = ["V"] * len(analogs)
        c["data"]["analogs"] = np.stack(list(analogs.values()))[None, :, :]
    labels = [e[0] for e in events]
    c.add_parameter("EVENT", "USED", [len(events)])
    c.add_parameter("EVENT", "LABELS", labels)
    c.add_parameter("EVENT", "TIMES", np.array([[0.0] * len(events), [e[1] for e in events]]))
    group, values = subject
    for name, value in values.items():
        c.add_parameter(group, name, value)
    c.write(str(path))


def main() -> None:
    markers, events, emg = _source()
    code = {"Foot Strike": "HS", "Foot Off": "TO"}
    qualisys = [(f"{ctx[0]}{code[label]}", t) for label, ctx, t in events]
    _write(
        HERE / "qualisys_events.c3d",
        markers,
        qualisys,
        {},
        ("SUBJECTS", {"LABELS": ["Weight", "Height"], "VALUES": [47.5, 150.5], "UNITS": ["kg", "cm"]}),
    )
    davis = {}
    for name, xyz in markers.items():
        side, landmark = name[0].lower(), name[1:]
        if landmark == "PSI":
            continue
        davis[f"{side} {DAVIS[landmark]}"] = xyz
    davis["sacrum"] = 0.5 * (markers["RPSI"] + markers["LPSI"])
    code = {"Foot Strike": "FS", "Foot Off": "FO"}
    bts = [(f"{ctx[0]}_{code[label]}", t) for label, ctx, t in events]
    analogs = {EMG[name]: samples for name, samples in emg.items()}
    _write(HERE / "davis_bts.c3d", davis, bts, analogs, ("SUBJECT", {"WEIGHT": [47.5], "HEIGHT": [1505.0]}))


if __name__ == "__main__":
    main()
