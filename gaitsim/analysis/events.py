"""Gait events when a trial does not store them: from the vertical GRF, else from the kinematics.

* GRF: foot strike where a foot's vertical force rises above the threshold (N), foot off where it
  falls below it, debounced — :func:`gaitsim.contact.contact_events`, the rule simulated walks use.
* Markers (Zeni et al. 2008): foot strike at the maxima of the heel's forward position relative to the
  pelvis (sacrum / mid-PSIS), foot off at the minima of the toe's.
* Angles only (OpenSim IK, simulations without events): the same rule applied to the ankle's forward
  position relative to the hip, from a two-segment leg with equal thigh and shank lengths:
  ``sin(thigh) + sin(shank)`` with thigh = hip flexion - anterior pelvic tilt, shank = thigh - knee
  flexion. Foot off then comes from the ankle, not the toe, so it is earlier by a few % of the cycle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import find_peaks

from gaitsim.contact import contact_events
from gaitsim.gaitdata import GaitTrial
from gaitsim.io.foot_kinematics import HEIGHT_FRACTION, HEIGHT_SOURCE

#: Shortest plausible stride (s): peaks closer than ~this are one event.
MIN_STRIDE_S = 0.6
#: Shortest stance (s) the height rule accepts (a walking stance lasts 0.4 s or more).
MIN_STANCE_HEIGHT_S = 0.2
#: A plate contact and a kinematic event this close (s) are the same event.
MATCH_S = 0.2
KINEMATIC_SOURCES = (
    "markers (Zeni 2008)",
    "model foot kinematics (Zeni 2008)",
    "model foot kinematics (height)",
    "angles",
)


@dataclass(frozen=True)
class SideEvents:
    """Sorted foot-strike and foot-off times (s) of one side and where they came from."""

    strikes: np.ndarray
    offs: np.ndarray
    source: str  # "file" | "grf" | one of KINEMATIC_SOURCES | "none"


def _extrema(time: np.ndarray, signal: np.ndarray, *, maxima: bool) -> np.ndarray:
    """Times of the clear maxima (or minima) of a cyclic signal, NaN gaps bridged."""
    good = np.isfinite(signal)
    if good.sum() < 10:
        return np.empty(0)
    s = np.interp(time, time[good], signal[good])
    s = s if maxima else -s
    rate = 1.0 / float(np.median(np.diff(time)))
    span = float(np.ptp(s))
    if span <= 0:
        return np.empty(0)
    # pad with the minimum so a peak two samples from either end still gets its full prominence
    padded = np.concatenate([[s.min()], s, [s.min()]])
    peaks, _ = find_peaks(padded, distance=max(1, int(MIN_STRIDE_S * rate)), prominence=0.3 * span)
    peaks = peaks - 1
    n = s.size
    keep = [
        p
        for p in peaks
        if 2 <= p <= n - 3
        and s[p] > s[p - 2]
        and s[p] > s[p + 2]
        and good[p - 2 : p + 3].any()  # not invented by interpolating across a long gap
    ]
    return time[np.asarray(keep, dtype=int)]


def kinematic_events(trial: GaitTrial, side: str) -> SideEvents | None:
    """Zeni 2008 events from marker positions, else the angle rule; None when neither is possible."""
    # heel/toe from markers, or from posing gaitsim's model with IK coordinates (gaitsim.io.foot_kinematics)
    pelvis = trial.meta.get("foot_pelvis_x", trial.pelvis_x)
    heel, toe = trial.heel_x.get(side), trial.toe_x.get(side)
    found = None
    lowest = (trial.meta.get("foot_lowest_y") or {}).get(side)
    if trial.meta.get("foot_source") == HEIGHT_SOURCE and lowest is not None:
        low, high = np.percentile(lowest, [5, 95])
        level = low + HEIGHT_FRACTION * (high - low)  # m
        strikes, offs = contact_events(trial.time, -lowest, -level, min_stance=MIN_STANCE_HEIGHT_S)
        # feet that never really meet a ground (e.g. synthetic kinematics) give mostly implausible
        # strides: then Zeni's rule decides. Otherwise a scuff (a strike within MIN_STRIDE_S of the
        # last one) is part of that contact.
        if len(strikes) >= 2 and np.median(np.diff(strikes)) >= MIN_STRIDE_S:
            kept = [strikes[0]]
            for t in strikes[1:]:
                if t - kept[-1] >= MIN_STRIDE_S:
                    kept.append(t)
            return SideEvents(np.array(kept), offs, HEIGHT_SOURCE)
    if pelvis is not None and heel is not None and toe is not None:
        strikes = _extrema(trial.time, heel - pelvis, maxima=True)
        offs = _extrema(trial.time, toe - pelvis, maxima=False)
        found = SideEvents(strikes, offs, trial.meta.get("foot_source", "markers (Zeni 2008)"))
        if len(strikes) >= 2:
            return found
    hip, knee = trial.angles.get(f"hip_{side}"), trial.angles.get(f"knee_{side}")
    if hip is None or knee is None:
        return found
    tilt = trial.angles.get("pelvis_tilt", np.zeros_like(hip))
    thigh = np.radians(hip - tilt)
    shank = thigh - np.radians(knee)
    reach = np.sin(thigh) + np.sin(shank)
    from_angles = SideEvents(
        _extrema(trial.time, reach, maxima=True), _extrema(trial.time, reach, maxima=False), "angles"
    )
    if found is None or len(from_angles.strikes) > len(found.strikes):
        return from_angles
    return found


def grf_events(trial: GaitTrial, side: str, threshold: float) -> SideEvents | None:
    """Events from the vertical GRF of one foot; None without GRF for that foot."""
    force = trial.grf.get("right" if side == "r" else "left")
    if force is None or trial.grf_time is None:
        return None
    strikes, offs = contact_events(trial.grf_time, force[:, 1], threshold)
    return SideEvents(strikes, offs, "grf")


def side_events(trial: GaitTrial, side: str, grf_threshold: float) -> SideEvents:
    """The first source with two foot strikes: stored, GRF, kinematics; else the one with the most."""
    candidates = []
    stored = trial.events.get(f"foot_strike_{side}")
    if stored is not None:
        offs = trial.events.get(f"foot_off_{side}", np.empty(0))
        candidates.append(
            SideEvents(np.sort(np.asarray(stored, float)), np.sort(np.asarray(offs, float)), "file")
        )
    candidates.append(grf_events(trial, side, grf_threshold))
    if not any(c is not None and len(c.strikes) >= 2 for c in candidates):
        candidates.append(kinematic_events(trial, side))
    candidates = [c for c in candidates if c is not None]
    for candidate in candidates:
        if len(candidate.strikes) >= 2:
            return candidate
    if not candidates:
        return SideEvents(np.empty(0), np.empty(0), "none")
    return max(candidates, key=lambda c: len(c.strikes))


def _offsets(reference: np.ndarray, estimate: np.ndarray) -> list[float]:
    """reference - nearest estimate, for the pairs closer than MATCH_S."""
    if not estimate.size:
        return []
    out = []
    for t in reference:
        nearest = estimate[np.argmin(np.abs(estimate - t))]
        if abs(t - nearest) < MATCH_S:
            out.append(float(t - nearest))
    return out


def align_to_contacts(
    trial: GaitTrial, events: dict[str, SideEvents], threshold: float
) -> dict[str, SideEvents]:
    """Shift kinematic events by their median lag behind the force-plate contacts the trial does have.

    Zeni's heel maximum comes 20–70 ms before contact; with even one plate contact (either foot) the
    trial's own lag is measured and removed from every kinematic event, strikes and offs separately.
    """
    if not any(e.source in KINEMATIC_SOURCES for e in events.values()):
        return events
    strike_lags: list[float] = []
    off_lags: list[float] = []
    for side in ("r", "l"):
        force = grf_events(trial, side, threshold)
        kinematic = (
            events[side] if events[side].source in KINEMATIC_SOURCES else kinematic_events(trial, side)
        )
        if force is None or kinematic is None:
            continue
        strike_lags += _offsets(force.strikes, kinematic.strikes)
        off_lags += _offsets(force.offs, kinematic.offs)
    if not strike_lags:
        return events
    shift_strike = float(np.median(strike_lags))
    shift_off = float(np.median(off_lags)) if off_lags else 0.0
    aligned = dict(events)
    for side, e in events.items():
        if e.source in KINEMATIC_SOURCES:
            note = f"{e.source}, shifted {shift_strike * 1000:+.0f} ms to {len(strike_lags)} plate contact(s)"
            aligned[side] = SideEvents(e.strikes + shift_strike, e.offs + shift_off, note)
    return aligned
