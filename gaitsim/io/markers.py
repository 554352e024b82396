"""Sagittal joint angles and gait landmarks from skin markers, in the plane of progression.

Two marker sets are recognized (labels after any ``Subject:`` prefix is removed):

* Plug-in Gait: ``{L,R}ASI``, ``{L,R}PSI`` or ``SACR``/``VSAC``, ``{L,R}KNE``, ``{L,R}ANK``,
  ``{L,R}HEE``, ``{L,R}TOE``;
* ISB terminology with ``L_``/``R_`` prefixes: ``IAS``, ``IPS``, ``FTC``, ``FLE``, ``FME``, ``FAL``,
  ``TAM``, ``FCC``, ``FM1``, ``FM2``, ``FM5``;
* Davis protocol (Davis et al. 1991, as BTS labels it): ``r asis``, ``l asis``, ``sacrum``,
  ``r knee 1`` (lateral femoral epicondyle), ``r mall`` (lateral malleolus), ``r heel``, ``r met``
  (5th metatarsal head, used as the toe); the wand markers ``r bar 1/2`` are not needed in 2-D.

Method (documented in docs/io.md): the vertical axis is the lab axis along which the pelvis stands
highest above the feet; the progression direction is the horizontal direction of the pelvis' net
displacement (on a treadmill, the direction the pelvis faces: PSIS -> ASIS). Every point is
projected onto (forward, up). Hip joint centres by Harrington et al. 2007 (pelvis width and depth
from the ASIS/PSIS) in the 3-D pelvis frame; knee centre = lateral knee marker (mid-epicondyles with
ISB); ankle centre = lateral malleolus marker (mid-malleoli with ISB); foot axis heel -> toe
(calcaneus -> 2nd metatarsal head). Angles, degrees, clinical signs: pelvis tilt = ASIS below PSIS
(anterior +); hip = thigh angle + pelvis tilt (flexion +); knee = thigh - shank angle (flexion +);
ankle = foot pitch - shank angle, less the foot pitch measured while the foot is flat
(dorsiflexion +).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

SIDE_PREFIXES = {"r": ("R", "R_"), "l": ("L", "L_")}

#: Landmark -> candidate labels per side (first found wins); "{s}" is the side letter L/R, "{sl}" l/r.
SIDED_LANDMARKS: dict[str, tuple[str, ...]] = {
    "asis": ("{s}ASI", "{s}_IAS", "{sl} asis"),
    "psis": ("{s}PSI", "{s}_IPS"),
    "knee_lat": ("{s}KNE", "{s}_FLE", "{sl} knee 1"),
    "knee_med": ("{s}KNEin", "{s}_FME", "{s}MKNE"),
    "ankle_lat": ("{s}ANK", "{s}_FAL", "{sl} mall"),
    "ankle_med": ("{s}ANKin", "{s}_TAM", "{s}MMAL"),
    "heel": ("{s}HEE", "{s}_FCC", "{sl} heel"),
    "toe": ("{s}TOE", "{s}_FM2", "{sl} met"),
    "toe_1": ("{s}_FM1",),
    "toe_5": ("{s}_FM5",),
    "trochanter": ("{s}_FTC", "{s}GTR"),
}
SACRUM_LABELS = ("SACR", "VSAC", "SACRUM", "sacrum")
#: Marker sets gaitsim recognizes: name -> (pelvis label, knee label) that identify it (right side).
MARKER_SETS: dict[str, tuple[str, str]] = {
    "Plug-in Gait": ("RASI", "RKNE"),
    "ISB": ("R_IAS", "R_FLE"),
    "Davis (BTS)": ("r asis", "r knee 1"),
}


@dataclass
class MarkerFrame:
    """Sagittal axes of a trial: ``up`` and ``forward`` unit vectors in lab coordinates."""

    up: np.ndarray
    forward: np.ndarray

    def project(self, p: np.ndarray) -> np.ndarray:
        """(T, 3) lab points -> (T, 2) (forward, up) coordinates."""
        return np.stack([p @ self.forward, p @ self.up], axis=1)


def find(points: dict[str, np.ndarray], landmark: str, side: str) -> np.ndarray | None:
    """Trajectory (T, 3) of a sided landmark, or None when no candidate label is present."""
    letter = side.upper()
    for pattern in SIDED_LANDMARKS[landmark]:
        p = points.get(pattern.format(s=letter, sl=letter.lower()))
        if p is not None and np.isfinite(p).any():
            return p
    return None


def _mid(a: np.ndarray | None, b: np.ndarray | None) -> np.ndarray | None:
    if a is None:
        return b
    if b is None:
        return a
    return 0.5 * (a + b)


def pelvis_centre(points: dict[str, np.ndarray]) -> np.ndarray | None:
    """A pelvis point (T, 3): mid-PSIS or sacrum, else mid-ASIS; None when no pelvis marker exists."""
    back = _mid(find(points, "psis", "r"), find(points, "psis", "l"))
    if back is None:
        back = next((points[k] for k in SACRUM_LABELS if k in points and np.isfinite(points[k]).any()), None)
    front = _mid(find(points, "asis", "r"), find(points, "asis", "l"))
    if back is None and front is None:
        return _cluster_centre(points, "PV")
    return back if back is not None else front


def _cluster_centre(points: dict[str, np.ndarray], prefix: str) -> np.ndarray | None:
    """Mean of the markers named ``prefix`` + number (technical clusters, e.g. PV1–PV4, RFT1–RFT3)."""
    pattern = re.compile(re.escape(prefix) + r"\d+$", re.IGNORECASE)
    cluster = [v for k, v in points.items() if pattern.match(k) and np.isfinite(v).any()]
    if not cluster:
        return None
    stacked = np.stack(cluster)
    count = np.isfinite(stacked).sum(axis=0)
    total = np.nansum(stacked, axis=0)
    return np.where(count > 0, total / np.maximum(count, 1), np.nan)


def foot_point(points: dict[str, np.ndarray], side: str, which: str = "heel") -> np.ndarray | None:
    """Heel (or toe) trajectory; falls back to the ankle, then to a foot cluster ``{R,L}FT*``."""
    p = find(points, which, side)
    if p is None and which == "toe":
        p = _mid(find(points, "toe_1", side), find(points, "toe_5", side))
    if p is None:
        p = _mid(find(points, "ankle_lat", side), find(points, "ankle_med", side))
    if p is None:
        p = _cluster_centre(points, side.upper() + "FT")
    return p


def sagittal_frame(points: dict[str, np.ndarray]) -> MarkerFrame | None:
    """Vertical and forward lab directions, found from the pelvis and the feet; None if they cannot be."""
    pelvis = pelvis_centre(points)
    if pelvis is None:
        return None
    feet = [f for f in (foot_point(points, "r"), foot_point(points, "l")) if f is not None]
    if feet and all(np.isfinite(_finite_mean(f)).all() for f in feet):
        foot_mean = np.stack([_finite_mean(f) for f in feet]).mean(axis=0)
        height = _finite_mean(pelvis) - foot_mean
        axis = int(np.nanargmax(np.abs(height)))
        sign = float(np.sign(height[axis]))
    else:
        axis, sign = 2, 1.0
    up = np.zeros(3)
    up[axis] = sign
    valid = np.flatnonzero(np.isfinite(pelvis).all(axis=1))
    if valid.size < 2:
        return None
    travel = pelvis[valid[-1]] - pelvis[valid[0]]
    travel = travel - (travel @ up) * up
    if float(np.linalg.norm(travel)) < 0.2:  # under 20 cm of travel (treadmill): the way the pelvis faces
        ends = _pelvis_front_back(points)
        if ends is None:
            return None
        travel = _finite_mean(ends[0] - ends[1])
        travel = travel - (travel @ up) * up
    norm = float(np.linalg.norm(travel))
    if not norm > 0:
        return None
    return MarkerFrame(up=up, forward=travel / norm)


def _finite_mean(p: np.ndarray) -> np.ndarray:
    """Mean (3,) over the frames where the point is seen."""
    good = np.isfinite(p).all(axis=1)
    return p[good].mean(axis=0) if good.any() else np.full(3, np.nan)


def _angle_deg(v: np.ndarray) -> np.ndarray:
    """Segment angle of (T, 2) (forward, up) vectors pointing distally: 0 = straight down, forward +."""
    return np.degrees(np.arctan2(v[:, 0], -v[:, 1]))


def hip_centres(points: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Harrington 2007 hip joint centres (T, 3) per side, from both ASIS and PSIS/sacrum markers."""
    rasi, lasi = find(points, "asis", "r"), find(points, "asis", "l")
    if rasi is None or lasi is None:
        return {}
    back = _mid(find(points, "psis", "r"), find(points, "psis", "l"))
    if back is None:
        back = next((points[k] for k in SACRUM_LABELS if k in points), None)
    if back is None:
        return {}
    origin = 0.5 * (rasi + lasi)
    lateral = rasi - lasi
    width = np.linalg.norm(lateral, axis=1, keepdims=True)
    z = lateral / width
    x = origin - back
    x = x - np.sum(x * z, axis=1, keepdims=True) * z
    depth = np.linalg.norm(origin - back, axis=1, keepdims=True)
    x = x / np.linalg.norm(x, axis=1, keepdims=True)
    y = np.cross(z, x)
    # Harrington et al. 2007, metres: posterior, inferior, lateral offsets from mid-ASIS.
    px = -0.24 * depth - 0.0099
    py = -0.30 * width - 0.0109
    pz = 0.33 * width + 0.0073
    return {"r": origin + px * x + py * y + pz * z, "l": origin + px * x + py * y - pz * z}


def _pelvis_front_back(points: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray] | None:
    """Mid-ASIS and mid-PSIS (or the sacrum marker) trajectories, or None when either is missing."""
    front = _mid(find(points, "asis", "r"), find(points, "asis", "l"))
    back = _mid(find(points, "psis", "r"), find(points, "psis", "l"))
    if back is None:
        back = next((points[k] for k in SACRUM_LABELS if k in points), None)
    if front is None or back is None:
        return None
    return front, back


def _pelvis_tilt(frame: MarkerFrame, points: dict[str, np.ndarray]) -> np.ndarray | None:
    ends = _pelvis_front_back(points)
    if ends is None:
        return None
    v = frame.project(ends[0] - ends[1])
    return np.degrees(np.arctan2(-v[:, 1], v[:, 0]))


def _flat_foot_pitch(pitch: np.ndarray, heel: np.ndarray, toe: np.ndarray) -> float:
    """Foot pitch while heel and toe are both within 2 cm of their lowest height (the marker offset)."""
    low = (heel <= np.nanmin(heel) + 0.02) & (toe <= np.nanmin(toe) + 0.02) & np.isfinite(pitch)
    return float(np.median(pitch[low])) if low.sum() >= 3 else 0.0


def marker_angles(points: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Sagittal angles (deg, clinical) ``pelvis_tilt``, ``hip_r``, ``knee_r``, ``ankle_r``, ``*_l``.

    ``points`` maps unprefixed labels to (T, 3) positions in metres (NaN where a marker is missing).
    Only the angles whose markers exist are returned.
    """
    frame = sagittal_frame(points)
    if frame is None:
        return {}
    angles: dict[str, np.ndarray] = {}
    tilt = _pelvis_tilt(frame, points)
    if tilt is not None:
        angles["pelvis_tilt"] = tilt
    hips = hip_centres(points)
    for side in ("r", "l"):
        hip = hips.get(side)
        if hip is None:
            hip = find(points, "trochanter", side)
        knee = _mid(find(points, "knee_lat", side), find(points, "knee_med", side))
        ankle = _mid(find(points, "ankle_lat", side), find(points, "ankle_med", side))
        if knee is None:
            continue
        thigh = None if hip is None else _angle_deg(frame.project(knee - hip))
        if thigh is not None and tilt is not None:
            angles[f"hip_{side}"] = thigh + tilt
        if ankle is None:
            continue
        shank = _angle_deg(frame.project(ankle - knee))
        if thigh is not None:
            angles[f"knee_{side}"] = thigh - shank
        heel = find(points, "heel", side)
        toe = find(points, "toe", side)
        if toe is None:
            toe_1, toe_5 = find(points, "toe_1", side), find(points, "toe_5", side)
            toe = None if toe_1 is None or toe_5 is None else 0.5 * (toe_1 + toe_5)
        if heel is not None and toe is not None:
            f = frame.project(toe - heel)
            pitch = np.degrees(np.arctan2(f[:, 1], f[:, 0]))
            offset = _flat_foot_pitch(pitch, heel @ frame.up, toe @ frame.up)
            angles[f"ankle_{side}"] = pitch - offset - shank
    return angles


def recognized_marker_set(points: dict[str, np.ndarray]) -> str | None:
    """The name of the :data:`MARKER_SETS` entry whose pelvis and knee labels (either side) are present."""
    for name, (pelvis, knee) in MARKER_SETS.items():
        left_pelvis, left_knee = (_left_label(x) for x in (pelvis, knee))
        if (pelvis in points or left_pelvis in points) and (knee in points or left_knee in points):
            return name
    return None


def _left_label(right: str) -> str:
    return "l" + right[1:] if right.startswith("r") else "L" + right[1:]


def unrecognized_set_message(points: dict[str, np.ndarray]) -> str:
    """One line for a trial whose labels match no known marker set: what was seen, what is known."""
    seen = sorted(points)
    shown = ", ".join(seen[:40]) + (f", … (+{len(seen) - 40})" if len(seen) > 40 else "")
    known = "; ".join(f"{name} ({pelvis}, {knee}, …)" for name, (pelvis, knee) in MARKER_SETS.items())
    return f"marker set not recognized: labels seen {shown}; gaitsim knows {known}"
