"""One row of figures per simulated condition (a speed, a weakness): the tables of the paper's experiments.

The speed sweep and the weakness set are read as trends across conditions (stance % falls with speed, SOL
excitation rises when GAS is weak, ...), so every condition is summarized the same way, from the cycles of
its replayed walk (both sides pooled, means over cycles):

* ``speed`` m/s over the last 10 s; ``stance_pct`` (toe off, % cycle), ``stride_length`` m, ``cadence``
  steps/min;
* ``hip_range``/``knee_range``/``ankle_range`` deg (mean cycle's max - min); ``hip_extension_peak`` deg
  (least hip angle; extension is negative), ``ankle_preswing`` deg (least ankle angle from 50 % to 70 % of
  the cycle: pre-swing plantarflexion is negative);
* vGRF of stance in BW: ``vgrf_peak1`` (first half), ``vgrf_dip`` (between the peaks), ``vgrf_peak2``;
* ``SOL``/``GAS``/``TA`` excitation: mean over stance (0..1) and ``*_peak_pct``, the % of the cycle where
  the mean cycle peaks;
* the survival fractions of :mod:`gaitsim.analysis.robustness` when measured.

Signs: hip flexion +, knee flexion +, ankle dorsiflexion + (gaitsim's clinical convention).
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from concurrent.futures import Executor
from pathlib import Path

import numpy as np

from gaitsim.analysis.cycles import GaitCycles
from gaitsim.analysis.robustness import TestSummary
from gaitsim.atomic import write_text_atomic
from gaitsim.model import COORDINATES
from gaitsim.model.weakness import weakness_label
from gaitsim.results import Results
from gaitsim.walking import final_speed

#: Column -> unit, in table order.
COLUMNS: dict[str, str] = {
    "condition": "",
    "target_speed": "m/s",
    "weakness": "",
    "walked_s": "s",
    "speed": "m/s",
    "stance_pct": "% cycle",
    "stride_length": "m",
    "cadence": "steps/min",
    "hip_range": "deg",
    "knee_range": "deg",
    "ankle_range": "deg",
    "hip_extension_peak": "deg",
    "ankle_preswing": "deg",
    "vgrf_peak1": "BW",
    "vgrf_dip": "BW",
    "vgrf_peak2": "BW",
    "SOL_stance": "0-1",
    "GAS_stance": "0-1",
    "TA_stance": "0-1",
    "SOL_peak_pct": "% cycle",
    "GAS_peak_pct": "% cycle",
    "reward": "",
    "survival_initial_state": "fraction",
    "survival_push": "fraction",
    "survival_excitation_noise": "fraction",
}
MUSCLES: tuple[str, ...] = ("SOL", "GAS", "TA")
#: s: every condition of a table is replayed this long, whatever horizon it was optimized on
TABLE_REPLAY_S = 20.0


def _pooled(cycles: GaitCycles, table: str, key: str) -> np.ndarray:
    """Complete cycles of both sides stacked, (n, 101); empty when none."""
    rows = [
        r
        for s in ("r", "l")
        for r in getattr(cycles.side(s), table).get(key, np.empty((0, 101)))
        if np.isfinite(r).all()
    ]
    return np.asarray(rows) if rows else np.empty((0, 101))


def _side_mean(cycles: GaitCycles, getter) -> float:
    values = [getter(cycles.side(s)) for s in ("r", "l") if cycles.side(s).n_cycles]
    values = [v for v in values if np.isfinite(v)]
    return float(np.mean(values)) if values else float("nan")


def condition_figures(cycles: GaitCycles) -> dict[str, float]:
    """The kinematic, kinetic and excitation columns of :data:`COLUMNS` from a walk's cycles."""
    out: dict[str, float] = {}
    for key in ("stance_pct", "stride_length", "cadence"):
        out[key] = _side_mean(cycles, lambda s, k=key: s.spatiotemporal.get(k, np.nan))
    mean = {j: _pooled(cycles, "angles", j) for j in ("hip", "knee", "ankle")}
    for j, rows in mean.items():
        out[f"{j}_range"] = float(np.ptp(rows.mean(axis=0))) if len(rows) else float("nan")
    hip, ankle = mean["hip"], mean["ankle"]
    out["hip_extension_peak"] = float(hip.mean(axis=0).min()) if len(hip) else float("nan")
    out["ankle_preswing"] = float(ankle.mean(axis=0)[50:71].min()) if len(ankle) else float("nan")
    vgrf = _pooled(cycles, "grf", "vertical")
    if len(vgrf):
        v = vgrf.mean(axis=0)
        i1, i2 = int(np.argmax(v[:50])), 50 + int(np.argmax(v[50:]))
        out.update(vgrf_peak1=float(v[i1]), vgrf_dip=float(v[i1 : i2 + 1].min()), vgrf_peak2=float(v[i2]))
    else:
        out.update(vgrf_peak1=np.nan, vgrf_dip=np.nan, vgrf_peak2=np.nan)
    toe_off = out["stance_pct"]
    end = int(round(toe_off)) if np.isfinite(toe_off) else 60
    for m in MUSCLES:
        rows = _pooled(cycles, "excitations", m)
        if len(rows):
            c = rows.mean(axis=0)
            out[f"{m}_stance"] = float(c[: end + 1].mean())
            if m != "TA":
                out[f"{m}_peak_pct"] = float(np.argmax(c))
        else:
            out[f"{m}_stance"] = np.nan
            if m != "TA":
                out[f"{m}_peak_pct"] = np.nan
    return out


def condition_row(
    name: str, res: Results, robustness: Sequence[TestSummary] | None = None
) -> dict[str, float | str]:
    """Every column of :data:`COLUMNS` for one replayed walk ``res`` (with its trajectory)."""
    from gaitsim.analysis.sources import results_cycles

    if res.trajectory is None:
        raise ValueError("condition_row needs a replayed walk (results with a trajectory)")
    tr = res.trajectory
    x = tr.qpos[:, COORDINATES.index("pelvis_tx")]
    row: dict[str, float | str] = {
        "condition": name,
        "target_speed": res.target_speed,
        "weakness": weakness_label(res.weakness, sep=" ") or "none",
        "walked_s": res.duration,
        "speed": final_speed(tr.time, x, res.duration),
    }
    cycles = results_cycles(res)  # None: no complete gait cycle (fell within a stride), only the fall to show
    if cycles is not None:
        row.update(condition_figures(cycles))
    row["reward"] = float(res.reward.get("total", np.nan))
    tests = {t.test: t for t in robustness or ()}
    for test in ("initial_state", "push", "excitation_noise"):
        t = tests.get(test)
        row[f"survival_{test}"] = t.survived / t.trials if t else float("nan")
    return {k: row.get(k, float("nan")) for k in COLUMNS}


def measure_condition(
    name: str,
    solution: str | Path,
    *,
    executor: Executor | None = None,
    duration: float = TABLE_REPLAY_S,
    robustness_trials: int = 0,
) -> dict[str, float | str]:
    """Replay ``solution`` for ``duration`` s and summarize it; with ``robustness_trials`` > 0 also run the
    three robustness tests at that many trials (pushes at ``trials // 2`` phases, both ways) on
    ``executor`` (not for a walk that falls undisturbed: its row shows the fall and no survival).
    Every condition of a table is measured the same way, whatever horizon it was found on."""
    from gaitsim.analysis.robustness import RobustnessSettings, measure_robustness
    from gaitsim.results import read_results
    from gaitsim.scenario import scenario_from_toml
    from gaitsim.simulation.replay import replay

    res = replay(solution, duration=duration)
    summaries = None
    if robustness_trials > 0 and not res.fell:
        if executor is None:
            raise ValueError("robustness needs an executor")
        src = read_results(solution)
        settings = RobustnessSettings(
            trials=robustness_trials, push_phases=max(1, robustness_trials // 2), duration=duration
        )
        scenario = scenario_from_toml(src.scenario_toml, source=str(solution))
        summaries = measure_robustness(scenario, src.params, src.init_state, settings, executor)
    return condition_row(name, res, summaries)


def _cell(value: float | str) -> str:
    if isinstance(value, str):
        return value
    return "" if not np.isfinite(value) else f"{value:.4g}"


def rows_to_csv(rows: Sequence[dict]) -> str:
    """The table as CSV text; the header names each column with its unit, e.g. ``speed [m/s]``."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow([f"{k} [{u}]" if u else k for k, u in COLUMNS.items()])
    for row in rows:
        writer.writerow([_cell(row.get(k, float("nan"))) for k in COLUMNS])
    return buf.getvalue()


def write_condition_table(path: str | Path, rows: Sequence[dict]) -> Path:
    """Write the CSV atomically (a table being rewritten is never left half written)."""
    path = Path(path)
    write_text_atomic(path, rows_to_csv(rows))
    return path
