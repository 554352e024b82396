"""Foot contact, defined once: when a foot is loaded, and the debounced strikes and offs it gives.

* Simulation (controller phases, the reward's footsteps, a replay's events): a foot is in contact while
  its vertical GRF exceeds :data:`CONTACT_LOAD` body weights (osim-rl's 0.1 BW; the scenario's
  ``reward.contact_threshold`` defaults to it).
* Measured data (force plates, where body weight may be unknown): above :data:`CONTACT_N` newtons.
* Events (:func:`contact_events`): threshold crossings interpolated between samples, then debounced:
  unloaded gaps shorter than :data:`MIN_SWING_S` are bounces of one contact, loaded intervals shorter
  than :data:`MIN_STANCE_S` are taps, not stance phases (both far shorter than any walking swing or
  stance). NaN (no plate) is never a crossing.
"""

from __future__ import annotations

import math

import numpy as np

#: body weights: a simulated foot is in contact above this vertical load (osim-rl)
CONTACT_LOAD = 0.1
#: N: a foot on a force plate is in contact above this vertical force
CONTACT_N = 20.0
#: s: an unloaded gap shorter than this is a bounce within one contact
MIN_SWING_S = 0.1
#: s: a loaded interval shorter than this is a tap, not a stance phase
MIN_STANCE_S = 0.1


def crossings(time: np.ndarray, values: np.ndarray, threshold: float) -> tuple[np.ndarray, np.ndarray]:
    """Times where ``values`` rises above / falls below ``threshold`` between two finite samples."""
    v = np.asarray(values, dtype=float)
    a, b = v[:-1], v[1:]
    finite = np.isfinite(a) & np.isfinite(b)
    up = np.flatnonzero(finite & (a <= threshold) & (b > threshold))
    down = np.flatnonzero(finite & (a > threshold) & (b <= threshold))

    def at(idx: np.ndarray) -> np.ndarray:
        frac = (threshold - a[idx]) / (b[idx] - a[idx])
        return time[idx] + frac * (time[idx + 1] - time[idx])

    return at(up), at(down)


def contact_events(
    time: np.ndarray,
    vertical: np.ndarray,
    threshold: float,
    *,
    min_swing: float = MIN_SWING_S,
    min_stance: float = MIN_STANCE_S,
) -> tuple[np.ndarray, np.ndarray]:
    """Foot strikes and foot offs (s) from a foot's vertical GRF ``vertical`` (N), debounced.

    A foot is loaded while its force exceeds ``threshold`` (N). A foot loaded at t = 0 did not strike
    then, one loaded at the end has no foot off; where a NaN gap hides a crossing, that end of the
    contact is unknown and gives no event.
    """
    ups, downs = crossings(time, vertical, threshold)
    marks = sorted([(t, 1) for t in ups] + [(t, 0) for t in downs])
    intervals: list[list[float]] = []  # [on, off]; -inf / +inf where that end is unknown
    loaded = bool(np.asarray(vertical)[0] > threshold) if len(vertical) else False
    on = -math.inf
    for t, rising in marks:
        if rising:
            if loaded:  # the previous contact's end fell in a NaN gap
                intervals.append([on, math.inf])
            on, loaded = t, True
        else:
            intervals.append([on if loaded else -math.inf, t])
            loaded = False
    if loaded:
        intervals.append([on, math.inf])
    merged: list[list[float]] = []
    for on, off in intervals:
        if merged and math.isfinite(merged[-1][1]) and math.isfinite(on) and on - merged[-1][1] < min_swing:
            merged[-1][1] = off
        else:
            merged.append([on, off])
    stance = [(on, off) for on, off in merged if off - on >= min_stance]
    strikes = np.array([on for on, _ in stance if math.isfinite(on)])
    offs = np.array([off for _, off in stance if math.isfinite(off)])
    return strikes, offs


class ContactDebouncer:
    """One foot's debounced strikes and offs, one sample at a time: :func:`contact_events`'s rules online.

    A foot is loaded from the sample whose load exceeds the threshold to the first one that does not.
    Unloaded gaps shorter than ``min_swing`` merge into the contact around them; a contact (bounces merged)
    shorter than ``min_stance`` is a tap and gives no events. A rule is only settled once that time has
    passed, so :meth:`update` reports an event late, with the time at which it happened: a strike once its
    contact has lasted ``min_stance``, a foot off once the foot has stayed unloaded ``min_swing``. A foot
    loaded at the start did not strike then (its foot off is still reported).
    """

    #: s: sample times are sums of control steps; a gap of exactly min_swing must not hinge on rounding
    TOLERANCE = 1e-9

    def __init__(self, loaded: bool, *, min_swing: float = MIN_SWING_S, min_stance: float = MIN_STANCE_S):
        self.min_swing = float(min_swing) - self.TOLERANCE
        self.min_stance = float(min_stance) - self.TOLERANCE
        self.in_stance = bool(loaded)  #: a settled contact: struck (or loaded at the start), not yet off
        self._on: float | None = None  # a contact not yet long enough to be a stance: its first loaded time
        self._off: float | None = None  # the open unloaded gap's first time (within a contact or a candidate)

    @property
    def engaged(self) -> bool:
        """In a stance or in a contact that may become one: samples from here on may belong to a stance."""
        return self.in_stance or self._on is not None

    @property
    def candidate_since(self) -> float | None:
        """When the contact that is not (yet) a stance began; None where there is none."""
        return self._on

    def update(self, t: float, loaded: bool) -> list[tuple[str, float]]:
        """The events settled by the sample at time ``t``: ``("strike" | "off" | "tap", time it happened)``
        (a tap: a contact too short to be a stance, e.g. a swing foot's scuff).

        A gap is the time from its first unloaded sample to the next loaded one, a contact's length the
        time from its first loaded sample to the first unloaded one after it (bounces merged), as in
        :func:`contact_events` with crossings on the samples.
        """
        events: list[tuple[str, float]] = []
        if self._off is not None and t - self._off >= self.min_swing:  # the open gap is a swing
            if self.in_stance:
                events.append(("off", self._off))
                self.in_stance = False
            elif self._on is not None:
                events.append(("tap", self._on))  # a contact that never became a stance
            self._on = self._off = None
        if loaded:
            self._off = None  # an open gap shorter than min_swing was a bounce
            if not self.in_stance and self._on is None:
                self._on = t
        elif self._off is None and self.engaged:
            self._off = t
        if self._on is not None and (self._off if self._off is not None else t) - self._on >= self.min_stance:
            events.append(("strike", self._on))
            self.in_stance, self._on = True, None
        return events

    def flush(self) -> list[tuple[str, float]]:
        """The events the end of the record settles: a contact still loaded strikes, an open gap is an off,
        a contact that ended shorter than ``min_stance`` is a tap."""
        events: list[tuple[str, float]] = []
        if self._on is not None and self._off is None:
            events.append(("strike", self._on))
            self.in_stance, self._on = True, None
        if self.in_stance and self._off is not None:
            events.append(("off", self._off))
            self.in_stance = False
        if self._on is not None:  # a contact that ended too short, too recently to merge with more
            events.append(("tap", self._on))
        self._on = self._off = None
        return events
