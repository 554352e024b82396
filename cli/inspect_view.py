"""Text shown by ``gaitsim inspect``: one file as gaitsim reads it (kept apart from the command itself)."""

from __future__ import annotations

import math

import numpy as np

from gaitsim.analysis.cycles import SPATIOTEMPORAL_UNITS
from gaitsim.contact import CONTACT_N


def _times(values) -> str:
    values = list(np.asarray(values, dtype=float).ravel())
    return ", ".join(f"{v:.3f}" for v in values) if values else "-"


def _short_list(items: list[str], limit: int = 24) -> str:
    shown = ", ".join(items[:limit])
    return shown + (f", … (+{len(items) - limit})" if len(items) > limit else "") if items else "-"


def describe(source: str, *, grf_threshold: float = CONTACT_N) -> list[str]:
    """Lines describing ``source``: file-level facts, then cycles per side."""
    from gaitsim.analysis import gait_cycles
    from gaitsim.analysis.sources import is_normative, load_cycles

    if is_normative(source):
        cycles = load_cycles(source)
        lines = [f"{cycles.label}: normative mean ± SD ({cycles.meta['source']})"]
        lines.append(f"licence: {cycles.meta['licence']}")
        lines.append(f"dimensionless speed {cycles.meta['dimensionless_speed']}; {cycles.meta['speed_note']}")
        return lines + _cycle_lines(cycles)
    from gaitsim.io import read_trial

    trial = read_trial(source)
    meta = trial.meta
    lines = [f"{source}: {trial.kind}"]
    duration = float(trial.time[-1] - trial.time[0]) if trial.time.size else 0.0
    lines.append(f"frames: {trial.time.size} at {trial.rate:.2f} Hz ({duration:.2f} s)")
    if "first_frame" in meta:
        lines.append(
            f"first frame: {meta['first_frame']} (event times shown on the trial clock, 0 = first frame)"
        )
    if "markers" in meta:
        lines.append(f"markers ({len(meta['markers'])}, m): {_short_list(meta['markers'])}")
        lines.append(f"recognized marker set: {meta.get('marker_set') or 'none'}")
        lines.append(f"model outputs ({len(meta['model_outputs'])}): {_short_list(meta['model_outputs'])}")
        lines.append(
            f"analog channels ({len(meta['analog_labels'])}) at {meta['analog_rate_hz']:.0f} Hz: "
            f"{_short_list(meta['analog_labels'])}"
        )
        lines.append(f"force plates: {meta.get('n_force_plates', 0)}")
    if "columns" in meta:
        lines.append(f"columns ({len(meta['columns'])}): {_short_list(meta['columns'])}")
        lines.append(f"inDegrees: {meta['header'].get('indegrees', 'yes (default)')}")
        for c in meta.get("conventions", ()):
            lines.append(f"  {c.coordinate} -> {c.angle} = {c.sign:+.0f} x value ({c.basis})")
    if "angle_source" in meta:
        lines.append(f"joint angles from: {meta['angle_source']}")
    lines.append("angles (deg, clinical: flexion/dorsiflexion/anterior tilt +):")
    for key, values in trial.angles.items():
        good = values[np.isfinite(values)]
        gaps = values.size - good.size
        span = f"{good.min():7.1f} .. {good.max():7.1f}" if good.size else "no valid samples"
        lines.append(f"  {key:<12} {span}" + (f"  ({gaps} missing samples)" if gaps else ""))
    if not trial.angles:
        lines.append("  none")
    for side, force in trial.grf.items():
        good = force[np.isfinite(force[:, 1]), 1]
        lines.append(f"GRF {side} (N, vertical): max {good.max():.0f}, {good.size} samples with a plate")
    if trial.excitation_names:
        lines.append(f"excitations: {_short_list(list(trial.excitation_names))}")
    if trial.emg is not None:
        from gaitsim.io.emg_labels import parse_emg_label

        mapped = [
            f"{x.label} -> {x.muscle or 'no model muscle'}" for x in map(parse_emg_label, trial.emg.labels)
        ]
        lines.append(f"EMG channels ({len(mapped)}) at {trial.emg.rate_hz:.0f} Hz: {_short_list(mapped)}")
    mass = f"{trial.body_mass:.1f} kg" if trial.body_mass else "unknown"
    height = f"{trial.height:.3f} m" if trial.height else "unknown"
    lines.append(f"body mass: {mass}; height: {height}")
    if meta.get("subject_sources"):
        lines.append(f"  subject data from: {', '.join(meta['subject_sources'])}")
    speed = f"{trial.speed:.3f} m/s" if trial.speed else "unknown"
    lines.append(f"mean speed: {speed}")
    vocabulary = ", ".join(meta.get("event_vocabulary", ()))
    lines.append(
        "events stored in the file (s):"
        + (f" labels read as {vocabulary}" if vocabulary else "")
        + ("" if trial.events else " none")
    )
    for key, times in trial.events.items():
        lines.append(f"  {key:<14} {_times(times)}")
    cycles = gait_cycles(trial, grf_threshold=grf_threshold)
    bw = cycles.meta.get("body_weight_n")
    lines.append(f"body weight used for GRF: {bw:.0f} N" if bw else "body weight used for GRF: unknown")
    return lines + _cycle_lines(cycles)


def _cycle_lines(cycles) -> list[str]:
    lines = []
    for side in ("r", "l"):
        sc = cycles.sides.get(side)
        source = cycles.meta.get("event_source", {}).get(side, "normative")
        if sc is None:
            lines.append(f"side {side.upper()}: no complete cycle (events from: {source})")
            continue
        lines.append(f"side {side.upper()}: {sc.n_cycles} cycle(s), events from {source}")
        if len(sc.strikes):
            lines.append("  cycles (s): " + "; ".join(f"{a:.3f}-{b:.3f}" for a, b in sc.strikes))
        curves = [
            f"{q}:{k}"
            for q, table in (
                ("angle", sc.angles),
                ("grf", sc.grf),
                ("excitation", sc.excitations),
                ("emg", sc.emg),
            )
            for k in table
            if sc.has(q, k)
        ]
        lines.append(f"  curves: {', '.join(curves) or '-'}")
        values = [
            f"{k} {v:.3g} {SPATIOTEMPORAL_UNITS[k]}"
            for k, v in sc.spatiotemporal.items()
            if isinstance(v, float) and math.isfinite(v)
        ]
        lines.append(f"  spatiotemporal: {', '.join(values) or '-'}")
    for note in cycles.meta.get("notes", []):
        lines.append(f"note: {note}")
    for warning in cycles.meta.get("warnings", []):
        lines.append(f"WARNING: {warning}")
    return lines
