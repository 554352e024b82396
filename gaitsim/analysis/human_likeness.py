"""Is it a human walk? A simulated gait measured against normal adults, never judged by its reward.

The checks of the human-like-walk issue, per side, on the cycles of a walk (``load_cycles`` of a replayed
results file), compared with Schwartz et al. 2008 at the walk's own speed class:

* hip/knee/ankle sagittal angles: Pearson R and RMSE (deg) of the mean cycle against the normative mean,
  and the RMSE's offset (mean difference: a crouched walk's RMSE is mostly offset, its shape may be right),
  also split at the walk's mean toe off into a stance and a swing offset (where the offset is decides what
  to change: a swing ankle held dorsiflexed is TA's swing servo, a stance one the calf); the same offsets
  of the pelvis tilt (anterior +) and of the thigh in the lab (hip flexion minus anterior pelvic tilt), since
  the hip angle is the thigh relative to the pelvis: a hip offset with no thigh offset is the pelvis's
  posture (the model's pelvis and trunk are one body), not the leg's motion;
* stance knee: the least knee flexion from 10 % of the cycle to toe off (deg, + flexion; < 0 hyperextended);
* foot strike: heel-first when the ankle at 0 % is at least ``heel_first_ankle`` deg (dorsiflexion +);
* speed (m/s; below 0.5 m/s it is standing or stepping in place), cadence (steps/min) and hip range of motion
  (deg, mean over cycles);
* mean vertical GRF over stance (BW): first peak (first half of stance), mid-stance dip, second peak;
* push-off timing: SOL and GAS excitation higher in the second half of stance than in the first.

Signs: hip flexion +, knee flexion +, ankle dorsiflexion + (gaitsim's clinical convention).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from gaitsim.analysis.compare import compare_cycles
from gaitsim.analysis.cycles import GaitCycles, SideCycles
from gaitsim.analysis.normative import CLASS_NAMES, normative_cycles, speed_class


@dataclass(frozen=True)
class HumanLikeCriteria:
    """Acceptance thresholds (the human-like-walk issue's, for normal adults at 1.3-1.45 m/s)."""

    min_speed: float = 0.5  #: m/s; slower is standing or stepping in place, not walking
    min_r: tuple[tuple[str, float], ...] = (("hip", 0.95), ("knee", 0.92), ("ankle", 0.75))
    max_rmse: float = 8.0  #: deg, each joint
    max_hyperextension: float = 5.0  #: deg of stance knee hyperextension allowed
    heel_first_ankle: float = -5.0  #: deg; a landing with the ankle at least this dorsiflexed is heel-first
    min_heel_first_pct: float = 80.0
    cadence: tuple[float, float] = (100.0, 125.0)  #: steps/min
    hip_range: tuple[float, float] = (35.0, 55.0)  #: deg
    min_vgrf_peak: float = 1.05  #: BW, each of the two peaks
    max_vgrf_dip: float = 0.90  #: BW
    max_vgrf: float = 1.6  #: BW
    min_solgas_late_pct: float = 80.0  #: % of cycles with SOL and GAS higher in late than early stance


@dataclass
class SideQuality:
    """Measured figures of one side (units in the module docstring)."""

    cycles: int
    r: dict[str, float] = field(default_factory=dict)
    rmse: dict[str, float] = field(default_factory=dict)
    #: deg, mean of the walk's curve minus the normative one (flexion / dorsiflexion / anterior tilt +): the
    #: posture part; keys hip, knee, ankle, pelvis_tilt and thigh (hip − pelvis_tilt, the thigh in the lab)
    offset: dict[str, float] = field(default_factory=dict)
    #: deg, the same over stance (0 % to the mean toe off) and over swing (the mean toe off to 100 %)
    offset_stance: dict[str, float] = field(default_factory=dict)
    offset_swing: dict[str, float] = field(default_factory=dict)
    cadence: float = float("nan")
    stance_knee_min: float = float("nan")
    heel_first_pct: float = float("nan")
    ankle_at_contact: float = float("nan")
    hip_range: float = float("nan")
    toe_off_pct: float = float("nan")
    vgrf_peak1: float = float("nan")
    vgrf_dip: float = float("nan")
    vgrf_peak2: float = float("nan")
    vgrf_max: float = float("nan")
    solgas_late_pct: float = float("nan")


@dataclass
class HumanLikeness:
    speed: float  #: m/s
    normative_class: str
    sides: dict[str, SideQuality]
    misses: list[str]  #: each failed criterion, in words

    @property
    def passed(self) -> bool:
        return not self.misses

    def as_dict(self) -> dict:
        return {
            "speed": self.speed,
            "normative_class": self.normative_class,
            "sides": {k: asdict(v) for k, v in self.sides.items()},
            "misses": list(self.misses),
            "passed": self.passed,
        }


OFFSET_CURVES = ("hip", "knee", "ankle", "pelvis_tilt", "thigh")  #: the angles whose offsets are reported


def _phase_offsets(s: SideCycles, norm: SideCycles, toe_off_pct: float) -> tuple[dict, dict]:
    """(stance, swing) offsets of each angle: mean of the walk's curve minus the normative one over
    0 % .. toe off and toe off .. 100 % (the 101-point cycle split at the nearest point); the thigh's is
    the hip's minus the pelvis's."""
    split = int(round(toe_off_pct))
    stance: dict[str, float] = {}
    swing: dict[str, float] = {}
    if not 0 < split < 100:
        return stance, swing
    for k in ("hip", "knee", "ankle", "pelvis_tilt"):
        if not (s.has("angle", k) and norm.has("angle", k)):
            continue
        d = s.curve("angle", k)[0] - norm.curve("angle", k)[0]
        stance[k], swing[k] = float(np.mean(d[:split])), float(np.mean(d[split:]))
    for part in (stance, swing):
        if "hip" in part and "pelvis_tilt" in part:
            part["thigh"] = part["hip"] - part["pelvis_tilt"]
    return stance, swing


def _side_quality(
    cycles: GaitCycles, side: str, comparison_side: dict, criteria: HumanLikeCriteria, norm: GaitCycles
) -> SideQuality:
    s = cycles.side(side)
    q = SideQuality(cycles=s.n_cycles)
    if s.n_cycles == 0:
        return q
    q.r = {k: float(comparison_side[k].r) for k in ("hip", "knee", "ankle") if k in comparison_side}
    q.rmse = {k: float(comparison_side[k].rmse) for k in ("hip", "knee", "ankle") if k in comparison_side}
    q.offset = {k: float(m.offset) for k, m in comparison_side.items() if k in OFFSET_CURVES}
    if "hip" in q.offset and "pelvis_tilt" in q.offset:
        q.offset["thigh"] = q.offset["hip"] - q.offset["pelvis_tilt"]
    q.cadence = float(s.spatiotemporal.get("cadence", np.nan))
    knee, ankle, hip = s.angles["knee"], s.angles["ankle"], s.angles["hip"]
    toe_off = np.asarray(s.toe_off_pct, dtype=float)
    q.toe_off_pct = float(np.nanmean(toe_off))
    q.offset_stance, q.offset_swing = _phase_offsets(s, norm.side(side), q.toe_off_pct)
    stance_min = [
        float(np.min(row[10 : int(t)]))
        for row, t in zip(knee, toe_off, strict=True)
        if np.isfinite(t) and t > 11
    ]
    q.stance_knee_min = min(stance_min) if stance_min else float("nan")
    q.ankle_at_contact = float(np.nanmean(ankle[:, 0]))
    q.heel_first_pct = 100.0 * float(np.mean(ankle[:, 0] >= criteria.heel_first_ankle))
    q.hip_range = float(np.nanmean(np.ptp(hip, axis=1)))
    if s.has("grf", "vertical"):
        v, _, _ = s.curve("grf", "vertical")  # over stance, BW
        i1 = int(np.argmax(v[:50]))
        i2 = 50 + int(np.argmax(v[50:]))
        q.vgrf_peak1, q.vgrf_peak2 = float(v[i1]), float(v[i2])
        q.vgrf_dip = float(np.min(v[i1 : i2 + 1]))
        q.vgrf_max = float(np.max(v))
    late = []
    for k, t in enumerate(toe_off):
        if not (np.isfinite(t) and t > 4):
            continue
        half, end = int(t / 2), int(t)
        ok = True
        for m in ("SOL", "GAS"):
            row = s.excitations.get(m)
            if row is None:
                ok = False
                continue
            early, latter = float(np.mean(row[k, :half])), float(np.mean(row[k, half:end]))
            ok = ok and latter > max(0.1, early)
        late.append(ok)
    q.solgas_late_pct = 100.0 * float(np.mean(late)) if late else float("nan")
    return q


def assess_human_likeness(cycles: GaitCycles, criteria: HumanLikeCriteria | None = None) -> HumanLikeness:
    """Measure a walk's cycles against normal adults at its own speed class and list what misses."""
    c = criteria or HumanLikeCriteria()
    speed = float(cycles.speed) if cycles.speed is not None else float("nan")
    leg = cycles.meta.get("leg_length_m")
    # a walk that does not move is compared with the slowest class (and flagged below)
    cls = speed_class(speed, leg) if speed > 0.0 else CLASS_NAMES[0]
    norm = normative_cycles(cls, leg)
    comparison = compare_cycles(cycles, norm, side="both")
    sides = {s: _side_quality(cycles, s, comparison.sides.get(s, {}), c, norm) for s in ("r", "l")}
    misses: list[str] = []
    if cycles.meta.get("fell"):
        misses.append("the walk falls")
    if not speed >= c.min_speed:
        misses.append(
            f"speed {speed:.2f} m/s < {c.min_speed} m/s: not walking (standing or stepping in place)"
        )
    for s, q in sides.items():
        if q.cycles < 3:
            misses.append(f"{s}: {q.cycles} cycles (< 3)")
            continue
        for joint, lo in c.min_r:
            if q.r.get(joint, -1.0) < lo:
                misses.append(f"{s} {joint} R {q.r.get(joint, float('nan')):.2f} < {lo}")
            if q.rmse.get(joint, np.inf) > c.max_rmse:
                misses.append(f"{s} {joint} RMSE {q.rmse.get(joint, float('nan')):.1f} deg > {c.max_rmse}")
        if not q.stance_knee_min >= -c.max_hyperextension:
            misses.append(
                f"{s} stance knee {q.stance_knee_min:.1f} deg (hyperextended > {c.max_hyperextension})"
            )
        if not q.heel_first_pct >= c.min_heel_first_pct:
            misses.append(f"{s} heel-first {q.heel_first_pct:.0f} % < {c.min_heel_first_pct:.0f} %")
        if not c.cadence[0] <= q.cadence <= c.cadence[1]:
            misses.append(
                f"{s} cadence {q.cadence:.0f} steps/min outside {c.cadence[0]:.0f}-{c.cadence[1]:.0f}"
            )
        if not c.hip_range[0] <= q.hip_range <= c.hip_range[1]:
            misses.append(
                f"{s} hip range {q.hip_range:.0f} deg outside {c.hip_range[0]:.0f}-{c.hip_range[1]:.0f}"
            )
        if not (
            q.vgrf_peak1 >= c.min_vgrf_peak
            and q.vgrf_peak2 >= c.min_vgrf_peak
            and q.vgrf_dip <= c.max_vgrf_dip
            and q.vgrf_max <= c.max_vgrf
        ):
            misses.append(
                f"{s} vGRF {q.vgrf_peak1:.2f}/{q.vgrf_dip:.2f}/{q.vgrf_peak2:.2f} BW (peak/dip/peak)"
            )
        if not q.solgas_late_pct >= c.min_solgas_late_pct:
            misses.append(f"{s} SOL/GAS late in stance in {q.solgas_late_pct:.0f} % of cycles")
    return HumanLikeness(speed=speed, normative_class=cls, sides=sides, misses=misses)
