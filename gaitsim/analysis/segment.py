"""Cut a :class:`GaitTrial` into cycles: time normalization, GRF over stance, spatiotemporal means."""

from __future__ import annotations

import numpy as np

from gaitsim.analysis.cycles import (
    ANGLE_NAMES,
    EXCITATION_NAMES,
    N_POINTS,
    GaitCycles,
    SideCycles,
    normalize_cycle,
)
from gaitsim.analysis.emg import emg_cycles
from gaitsim.analysis.events import SideEvents, align_to_contacts, side_events
from gaitsim.analysis.plausibility import keep_strides, plausibility_warnings
from gaitsim.analysis.spatiotemporal import spatiotemporal
from gaitsim.contact import CONTACT_N, crossings
from gaitsim.gaitdata import GaitTrial
from gaitsim.io.emg_labels import EmgMap
from gaitsim.io.opensim import muscle_key
from gaitsim.walking import stride_pairs, stride_times

G = 9.80665


def strides(strikes: np.ndarray, *, fall_at: float | None = None) -> np.ndarray:
    """(n, 2) consecutive strike pairs kept by the stride rule (:mod:`gaitsim.analysis.plausibility`)."""
    return keep_strides(stride_pairs(strikes), fall_at=fall_at)[0]


def _label(source: str) -> str:
    from pathlib import Path

    return Path(source).stem if source else "trial"


def gait_cycles(
    trial: GaitTrial, *, grf_threshold: float = CONTACT_N, emg_map: EmgMap | None = None
) -> GaitCycles:
    """Cut a trial into cycles of each side (foot strike to next ipsilateral foot strike).

    Events come from the trial when it has them; else from the per-foot vertical GRF crossing
    ``grf_threshold`` (N); else from the kinematics (:mod:`gaitsim.analysis.events`). GRF is
    normalized over stance (that foot's contact) and divided by body weight (estimated from the GRF
    itself when the mass is unknown; see ``meta["notes"]``). EMG channels become envelopes per model
    muscle (:mod:`gaitsim.analysis.emg`; ``emg_map`` replaces the shipped label table).
    """
    notes: list[str] = []
    events = {side: side_events(trial, side, grf_threshold) for side in ("r", "l")}
    events = align_to_contacts(trial, events, grf_threshold)
    body_weight = trial.body_weight or _estimate_body_weight(trial, events, grf_threshold, notes)
    sides = {}
    fell = bool(trial.meta.get("fell"))
    fall_at = float(trial.time[-1]) if fell and trial.time.size else None
    for side in ("r", "l"):
        cycles = _side_cycles(trial, side, events, grf_threshold, body_weight, fall_at)
        if cycles.n_cycles:
            sides[side] = cycles
    if trial.emg is not None:
        by_side, emg_notes = emg_cycles(trial.emg, {s: c.strikes for s, c in sides.items()}, emg_map)
        for side, rows in by_side.items():
            sides[side].emg = rows
        notes += emg_notes
    speeds = [s.spatiotemporal.get("speed", np.nan) for s in sides.values()]
    speeds = [v for v in speeds if np.isfinite(v)]
    speed = float(np.mean(speeds)) if speeds else trial.speed
    meta = {
        "event_source": {side: e.source for side, e in events.items()},
        "events": {
            side: {"strikes": e.strikes.tolist(), "offs": e.offs.tolist()} for side, e in events.items()
        },
        "body_weight_n": body_weight,
        "body_mass_kg": trial.body_mass,
        "height_m": trial.height,
        "leg_length_m": trial.leg_length,
        "grf_threshold_n": grf_threshold,
        "notes": notes + list(trial.meta.get("warnings", [])),
        "warnings": plausibility_warnings(
            _label(trial.source), sides, fell=fell, fall_reason=str(trial.meta.get("fall_reason", ""))
        ),
    }
    for side, e in events.items():
        left_out = max(len(e.strikes) - 1, 0) - (sides[side].n_cycles if side in sides else 0)
        if left_out > 0:
            meta["notes"].append(
                f"{side.upper()}: {left_out} of {len(e.strikes) - 1} strides left out (stride rule: "
                "0.6–1.6 x the median stride; a fall's last stride; or a gap in the data)"
            )
    return GaitCycles(
        source=trial.source, label=_label(trial.source), kind=trial.kind, speed=speed, sides=sides, meta=meta
    )


def _side_cycles(
    trial: GaitTrial,
    side: str,
    events: dict[str, SideEvents],
    threshold: float,
    body_weight: float | None,
    fall_at: float | None = None,
) -> SideCycles:
    ev = events[side]
    pairs = strides(ev.strikes, fall_at=fall_at)
    angles: dict[str, list[np.ndarray]] = {}
    for name in ANGLE_NAMES:
        key = name if name == "pelvis_tilt" else f"{name}_{side}"
        series = trial.angles.get(key)
        if series is not None and series.size == trial.time.size:
            angles[name] = [normalize_cycle(trial.time, series, a, b) for a, b in pairs]
    toe_off = np.array([_first_between(ev.offs, a, b) for a, b in pairs])
    toe_off_pct = (toe_off - pairs[:, 0]) / (pairs[:, 1] - pairs[:, 0]) * 100.0 if len(pairs) else np.empty(0)
    grf = _grf_rows(trial, side, pairs, toe_off, threshold, body_weight)
    excitations = _excitation_rows(trial, side, pairs)
    return SideCycles(
        angles={k: np.asarray(v).reshape(len(pairs), N_POINTS) for k, v in angles.items()},
        grf=grf,
        excitations=excitations,
        toe_off_pct=toe_off_pct,
        spatiotemporal=spatiotemporal(trial, pairs, toe_off, events["l" if side == "r" else "r"]),
        strikes=pairs,
    )


def _first_between(times: np.ndarray, start: float, end: float) -> float:
    inside = times[(times > start) & (times < end)]
    return float(inside[0]) if inside.size else np.nan


def _grf_rows(
    trial: GaitTrial,
    side: str,
    pairs: np.ndarray,
    toe_off: np.ndarray,
    threshold: float,
    body_weight: float | None,
) -> dict[str, np.ndarray]:
    """Vertical and fore-aft GRF (body weights) over each cycle's stance, 0–100 % of stance.

    Stance is the foot's own GRF contact when one starts within 10 % of the cycle of the strike (plates
    and events disagree by a frame or two), else the strike -> foot-off window of the events.
    """
    force = trial.grf.get("right" if side == "r" else "left")
    if force is None or trial.grf_time is None or body_weight is None or not len(pairs):
        return {}
    ups, downs = crossings(trial.grf_time, force[:, 1], threshold)
    rows = {"vertical": [], "fore_aft": []}
    for (start, end), off in zip(pairs, toe_off, strict=True):
        tolerance = 0.1 * (end - start)
        s0 = _nearest(ups, start, tolerance)
        if s0 is None:
            s0, s1 = start, off
        else:
            # nearest the events' foot off when known (a flickering contact must not end stance early)
            s1 = _nearest(downs, off, tolerance) if np.isfinite(off) else None
            if s1 is None:
                later = downs[(downs > s0) & (downs < end)]
                s1 = float(later[0]) if later.size else np.nan
        for column, name in ((1, "vertical"), (0, "fore_aft")):
            if np.isfinite(s1) and s1 > s0:
                rows[name].append(normalize_cycle(trial.grf_time, force[:, column], s0, s1) / body_weight)
            else:
                rows[name].append(np.full(N_POINTS, np.nan))
    return {k: np.asarray(v) for k, v in rows.items() if np.isfinite(np.asarray(v)).all(axis=1).any()}


def _nearest(times: np.ndarray, target: float, tolerance: float) -> float | None:
    """The time in ``times`` nearest ``target`` if within ``tolerance``, else None."""
    if not times.size:
        return None
    best = times[np.argmin(np.abs(times - target))]
    return float(best) if abs(best - target) <= tolerance else None


def _excitation_rows(trial: GaitTrial, side: str, pairs: np.ndarray) -> dict[str, np.ndarray]:
    if trial.excitations is None or not len(pairs):
        return {}
    rows = {}
    for j, name in enumerate(trial.excitation_names):
        key = muscle_key(name)
        if key is None or key[1] != side or key[0] not in EXCITATION_NAMES:
            continue
        rows[key[0]] = np.asarray(
            [normalize_cycle(trial.time, trial.excitations[:, j], a, b) for a, b in pairs]
        )
    return rows


def _estimate_body_weight(
    trial: GaitTrial, events: dict[str, SideEvents], threshold: float, notes: list[str]
) -> float | None:
    """Body weight (N) from the GRF when the mass is unknown.

    Over a whole stride the mean vertical GRF of both feet equals body weight; with one foot measured,
    twice its vertical impulse over a stance divided by the stride time (left–right symmetry).
    """
    if trial.grf_time is None or not trial.grf:
        return None
    t = trial.grf_time
    right, left = trial.grf.get("right"), trial.grf.get("left")
    pairs = strides(events["r"].strikes)
    if right is not None and left is not None and len(pairs):
        total = right[:, 1] + left[:, 1]
        means = [np.mean(total[(t >= a) & (t < b)]) for a, b in pairs if t[0] <= a and b <= t[-1]]
        means = [m for m in means if np.isfinite(m)]
        if means:
            notes.append("body mass unknown: body weight = mean vertical GRF of both feet over a stride")
            return float(np.mean(means))
    estimates = []
    for side, force in (("r", right), ("l", left)):
        times = stride_times(events[side].strikes)
        if not times.size:  # that foot has one strike: the other foot's strides
            times = stride_times(events["l" if side == "r" else "r"].strikes)
        stride_time = np.median(times) if times.size else np.nan
        if force is None or not np.isfinite(stride_time):
            continue
        ups, downs = crossings(t, force[:, 1], threshold)
        for s0 in ups:
            later = downs[downs > s0]
            if later.size:
                inside = (t >= s0) & (t <= later[0])
                estimates.append(2.0 * np.trapezoid(force[inside, 1], t[inside]) / stride_time)
    if estimates:
        notes.append("body mass unknown: body weight = 2 x stance impulse / stride time (symmetry assumed)")
        return float(np.median(estimates))
    return None
