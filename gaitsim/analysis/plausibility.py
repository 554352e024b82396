"""Which strides count, and when a result looks wrong (so a report or ``compare`` says so).

Stride rule (:func:`keep_strides`): a stride (foot strike to the next strike of the same foot) is kept
when it lasts more than 0.2 s and between ``MIN_STRIDE_RATIO`` (0.6) and ``MAX_STRIDE_RATIO`` (1.6)
times the median stride of that side: shorter ones are stumbles or double contacts, longer ones
bridge a gap in the events. Fall rule: in a walk that ended in a fall (a simulation's ``fell``),
strides that end within one median stride of the end of the recording are left out: the fall
starts in them.

Plausibility (:func:`plausibility_warnings`): a mean value outside :data:`PLAUSIBLE` (adult and child
walking, generous) is a warning, as are a fall and a side with fewer than two cycles.
"""

from __future__ import annotations

import numpy as np

MIN_STRIDE_S = 0.2
MIN_STRIDE_RATIO = 0.6
MAX_STRIDE_RATIO = 1.6
#: Spatiotemporal key -> (lowest, highest) plausible mean, and unit.
PLAUSIBLE: dict[str, tuple[float, float, str]] = {
    "speed": (0.1, 3.0, "m/s"),
    "cadence": (40.0, 200.0, "steps/min"),
    "stride_time": (0.6, 3.0, "s"),
    "stride_length": (0.3, 2.5, "m"),
    "stance_pct": (45.0, 80.0, "% cycle"),
}


def keep_strides(pairs: np.ndarray, *, fall_at: float | None = None) -> tuple[np.ndarray, int]:
    """(kept (k, 2) pairs, number left out) by the stride and fall rules of the module docstring."""
    if not len(pairs):
        return pairs, 0
    durations = pairs[:, 1] - pairs[:, 0]
    median = float(np.median(durations))
    keep = (durations > MIN_STRIDE_S) & (durations >= MIN_STRIDE_RATIO * median)
    keep &= durations <= MAX_STRIDE_RATIO * median
    if fall_at is not None:
        keep &= pairs[:, 1] <= fall_at - median
    return pairs[keep], int((~keep).sum())


def plausibility_warnings(label: str, sides: dict, *, fell: bool = False, fall_reason: str = "") -> list[str]:
    """Warnings for means outside :data:`PLAUSIBLE`, a fall, and sides with fewer than two cycles."""
    warnings = []
    if fell:
        reason = f" ({fall_reason})" if fall_reason else ""
        warnings.append(f"{label}: the walk ended in a fall{reason}; the strides of the fall are left out")
    for side, cycles in sides.items():
        if cycles.n_cycles < 2:
            warnings.append(f"{label} {side.upper()}: only {cycles.n_cycles} cycle, no variability estimate")
        for key, (low, high, unit) in PLAUSIBLE.items():
            value = cycles.spatiotemporal.get(key, float("nan"))
            if np.isfinite(value) and not low <= value <= high:
                warnings.append(
                    f"{label} {side.upper()}: {key.replace('_', ' ')} {value:.3g} {unit} is outside the "
                    f"plausible {low:g}–{high:g} {unit}: check the events (or the walk)"
                )
    return warnings
