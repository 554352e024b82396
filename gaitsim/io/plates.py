"""Force plates -> GRF per foot (N; fore-aft along progression +, vertical up +).

ezc3d gives each plate's force in the lab frame. Each loaded interval of a plate (vertical force
above ``CONTACT_N``) is given to the foot whose heel/toe markers are nearest the centre of pressure
in the middle of the contact (within ``MAX_FOOT_DISTANCE_M``); without foot markers, to the side with a
stored foot strike at its start. Samples where no plate carries a foot are NaN (unknown), not zero.
"""

from __future__ import annotations

import numpy as np

from gaitsim.contact import CONTACT_N
from gaitsim.io.markers import MarkerFrame, foot_point

MAX_FOOT_DISTANCE_M = 0.35
MIN_CONTACT_S = 0.08


def _intervals(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) index pairs of the True runs of ``mask``."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True))


def _remove_offset(force: np.ndarray, up: np.ndarray) -> tuple[np.ndarray, float]:
    """Subtract a constant unloaded reading (plates not zeroed); returns (force, vertical offset in N)."""
    fz = up @ force
    floor = np.percentile(fz, 5)
    if abs(floor) < 5.0 or abs(floor) > 80.0:  # a few N is noise, not an offset
        return force, 0.0
    quiet = fz < floor + 10.0
    if quiet.mean() < 0.05:
        return force, 0.0
    offset = np.median(force[:, quiet], axis=1, keepdims=True)
    return force - offset, float(up @ offset[:, 0])


def feet_grf(c: dict, params: dict, markers: dict, frame: MarkerFrame | None, events: dict, rate: float):
    """(grf_time (G,), {"right": (G, 2), "left": (G, 2)}, notes) from the file's force plates."""
    plates = c["data"].get("platform") or []
    notes: list[str] = []
    if not plates:
        return None, {}, notes
    n = min(np.asarray(p["force"]).shape[1] for p in plates)
    analog_rate = float(np.asarray(params["ANALOG"]["RATE"]["value"]).ravel()[0])
    grf_time = np.arange(n) / analog_rate
    up = frame.up if frame is not None else np.array([0.0, 0.0, 1.0])
    forward = frame.forward if frame is not None else None
    feet = {"right": np.full((n, 2), np.nan), "left": np.full((n, 2), np.nan)}
    for k, plate in enumerate(plates):
        force = np.asarray(plate["force"], dtype=float)[:, :n]
        if str(plate.get("unit_force", "N")).strip() not in ("N", ""):
            notes.append(f"plate {k + 1}: force unit {plate.get('unit_force')!r} assumed N")
        force, offset = _remove_offset(force, up)
        if offset:
            notes.append(f"plate {k + 1}: unloaded reading of {offset:.0f} N (vertical) removed")
        vertical = up @ force
        if np.nanpercentile(vertical, 99) < -np.nanpercentile(vertical, 1):
            vertical, force = -vertical, -force  # the plate reports the action on it, not the reaction
        cop = np.asarray(plate["center_of_pressure"], dtype=float)[:, :n] * 1e-3
        for start, stop in _intervals(np.nan_to_num(vertical) > CONTACT_N):
            if (stop - start) / analog_rate < MIN_CONTACT_S:
                continue
            side = _which_foot(markers, cop[:, (start + stop) // 2], (start + stop) / 2 / analog_rate, rate)
            if side is None:
                side = _foot_from_events(events, start / analog_rate)
            if side is None:
                notes.append(f"plate {k + 1}: contact at {start / analog_rate:.2f} s not assigned to a foot")
                continue
            if forward is None:
                notes.append(f"plate {k + 1}: no progression direction; fore-aft GRF unknown")
                fore_aft = np.full(stop - start, np.nan)
            else:
                fore_aft = forward @ force[:, start:stop]
            # widen by the unloaded samples on each side so the contact starts and ends at zero
            lo, hi = max(start - 1, 0), min(stop + 1, n)
            target = feet["right" if side == "r" else "left"]
            target[lo:hi] = 0.0
            target[start:stop, 0] = fore_aft
            target[start:stop, 1] = vertical[start:stop]
    return grf_time, {k: v for k, v in feet.items() if np.isfinite(v).any()}, notes


def _which_foot(markers: dict, cop: np.ndarray, t: float, rate: float) -> str | None:
    if not np.isfinite(cop).all():
        return None
    i = int(round(t * rate))
    best, best_d = None, MAX_FOOT_DISTANCE_M
    for side in ("r", "l"):
        samples = [foot_point(markers, side, w) for w in ("heel", "toe")]
        samples = [p[min(i, len(p) - 1)] for p in samples if p is not None]
        samples = [p for p in samples if np.isfinite(p).all()]
        if not samples:
            continue
        centre = np.mean(samples, axis=0)
        # horizontal distance: drop the component along the axis where the plate (COP) is flat
        delta = centre - cop
        delta[int(np.argmin(np.abs(np.asarray(cop))))] = 0.0
        d = float(np.linalg.norm(delta))
        if d < best_d:
            best, best_d = side, d
    return best


def _foot_from_events(events: dict, t: float, tolerance: float = 0.1) -> str | None:
    for side in ("r", "l"):
        strikes = events.get(f"foot_strike_{side}", np.empty(0))
        if np.any(np.abs(np.asarray(strikes) - t) < tolerance):
            return side
    return None
