"""The paper's trend tables from condition tables (``summary.csv`` of ``gaitsim sweep`` / ``gaitsim batch``).

python tools/trend_tables.py --sweep sweep/summary.csv --weakness weakness/summary.csv

Prints Markdown: the speed sweep beside normal adults at each speed's Schwartz 2008 class (the same
figures computed by the same code from the normative curves) and the paper's reported trends; the weakness
set as differences from the full-strength walk, with each trend the paper (§3.3) and Ong et al. 2019 report
checked in words. Signs: hip flexion +, ankle dorsiflexion + (deg).
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

from gaitsim.analysis.conditions import condition_figures
from gaitsim.analysis.normative import normative_cycles, speed_class

SWEEP_COLS = ("stance_pct", "cadence", "stride_length", "hip_range", "knee_range", "ankle_range")
SWEEP_COLS += ("vgrf_peak1", "vgrf_dip", "vgrf_peak2")


def read_rows(path: Path) -> list[dict[str, float | str]]:
    """A condition table with the unit suffixes dropped from the column names; numbers as floats."""
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    out = []
    for row in rows:
        clean: dict[str, float | str] = {}
        for key, value in row.items():
            name = key.split(" [")[0]
            try:
                clean[name] = float(value) if value != "" else float("nan")
            except ValueError:
                clean[name] = value
        out.append(clean)
    return out


def _f(value: float | str, fmt: str = ".2f") -> str:
    return value if isinstance(value, str) else ("–" if value != value else format(value, fmt))


def _trend(values: list[float]) -> str:
    """'rises' / 'falls' (never the other way, at least once) / 'mixed' across conditions in order."""
    steps = [b - a for a, b in zip(values, values[1:], strict=False)]
    if steps and all(s >= 0 for s in steps) and any(s > 0 for s in steps):
        return "rises"
    if steps and all(s <= 0 for s in steps) and any(s < 0 for s in steps):
        return "falls"
    return "mixed"


def sweep_table(rows: list[dict]) -> str:
    rows = sorted(rows, key=lambda r: r["target_speed"])
    head = "| target m/s | speed m/s | walked s | " + " | ".join(SWEEP_COLS) + " | push survival |"
    lines = [head, "|" + "---|" * (len(SWEEP_COLS) + 4)]
    for r in rows:
        norm = condition_figures(normative_cycles(speed_class(r["speed"]))) if r["speed"] > 0 else {}
        cells = [f"{_f(r[c], '.2f')} ({_f(norm.get(c, float('nan')), '.2f')})" for c in SWEEP_COLS]
        lines.append(
            f"| {r['target_speed']:.2f} | {_f(r['speed'])} | {_f(r['walked_s'], '.0f')} | "
            + " | ".join(cells)
            + f" | {_f(r['survival_push'], '.0%')} |"
        )
    walking = [r for r in rows if r["walked_s"] >= 20.0]
    norms = [condition_figures(normative_cycles(speed_class(r["speed"]))) for r in walking]
    lines.append("")
    lines.append("(in brackets: normal adults, Schwartz 2008 at the class of the achieved speed)")
    lines.append("")
    for key, paper in (
        ("stance_pct", "paper: toe off 70 → 56 % from 1.1 to 1.8 m/s"),
        ("vgrf_peak1", "paper: the first peak rises with speed"),
        ("vgrf_dip", "paper: the mid-stance minimum falls with speed"),
        ("hip_range", "paper: hip range grows with speed"),
        ("ankle_range", "paper: ankle range grows with speed"),
        ("cadence", "paper: not reported"),
    ):
        values = [r[key] for r in walking]
        adult = [n[key] for n in norms]
        span = f"{_f(values[0])} → {_f(values[-1])}" if values else "–"
        adult_span = f"{_f(adult[0])} → {_f(adult[-1])}" if adult else "–"
        lines.append(
            f"- {key}: gaitsim {_trend(values)} ({span}); adults {_trend(adult)} ({adult_span}); {paper}"
        )
    return "\n".join(lines)


WEAK_COLS = ("speed", "SOL_stance", "GAS_stance", "TA_stance", "SOL_peak_pct", "GAS_peak_pct")
WEAK_COLS += ("hip_extension_peak", "ankle_preswing", "ankle_range", "vgrf_peak2")


def weakness_table(rows: list[dict], normal: dict | None) -> str:
    head = "| condition | walked s | " + " | ".join(WEAK_COLS) + " | survival (init/push/exc) |"
    lines = [head, "|" + "---|" * (len(WEAK_COLS) + 3)]
    for r in ([normal] if normal else []) + rows:
        surv = "/".join(_f(r[f"survival_{t}"], ".0%") for t in ("initial_state", "push", "excitation_noise"))
        lines.append(
            f"| {r['condition']} | {_f(r['walked_s'], '.0f')} | "
            + " | ".join(_f(r[c]) for c in WEAK_COLS)
            + f" | {surv} |"
        )
    if not normal:
        return "\n".join(lines)
    by = {r["weakness"]: r for r in rows}
    lines.append("")

    def diff(label: str, key: str) -> str:
        r = by.get(label)
        return "–" if r is None else f"{_f(normal[key])} → {_f(r[key])} ({_f(r[key] - normal[key], '+.2f')})"

    checks = [
        ("GAS weakness → SOL excitation up (paper, van der Krogt 2012)", "GAS0.6", "SOL_stance"),
        ("GAS weakness → more hip extension in late stance (paper)", "GAS0.6", "hip_extension_peak"),
        ("GAS weakness → more ankle plantarflexion in pre-swing (paper)", "GAS0.6", "ankle_preswing"),
        ("SOL weakness → GAS excitation up (paper, van der Krogt 2012)", "SOL0.6", "GAS_stance"),
        (
            "SOL weakness → less plantarflexion in pre-swing; at 60 % not plantarflexed (paper)",
            "SOL0.6",
            "ankle_preswing",
        ),
        ("SOL weakness → earlier timing (paper: pattern shifts left)", "SOL0.6", "GAS_peak_pct"),
        (
            "severe PF weakness (SOL+GAS 0.3) → slower, heel walking (Ong 2019, free speed)",
            "GAS0.3 SOL0.3",
            "ankle_preswing",
        ),
    ]
    for text, label, key in checks:
        lines.append(f"- {text}: {key} {diff(label, key)}")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sweep", type=Path)
    ap.add_argument("--weakness", type=Path)
    ap.add_argument("--normal", type=Path, help="condition table holding the full-strength walk")
    a = ap.parse_args()
    if a.sweep:
        print(sweep_table(read_rows(a.sweep)))
        print()
    if a.weakness:
        rows = read_rows(a.weakness)
        normal = None
        if a.normal:
            normal = next((r for r in read_rows(a.normal) if r["weakness"] == "none"), None)
        print(weakness_table([r for r in rows if r["weakness"] != "none"], normal))


if __name__ == "__main__":
    main()
