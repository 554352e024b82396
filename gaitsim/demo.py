"""``gaitsim demo``: replay the shipped solutions and write their reports.

The demo replays the free-speed solution and reports it against normative data. The showcase
(``gaitsim demo --showcase -o reports``) replays every shipped solution and writes the paper's figure
set from whatever ``reference_data/solutions/`` holds: free speed vs normative, the speed sweep, and
weakness conditions beside the free-speed baseline.
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from gaitsim.errors import GaitsimError, InputFileError
from gaitsim.paths import reference_file
from gaitsim.report.inputs import paper_weakness
from gaitsim.scenario import is_free_speed, scenario_from_toml

SOLUTIONS_DIR = ("solutions",)
FREE_SPEED_GLOB = "free_speed*.h5"


def solutions_dir() -> Path:
    """Where the shipped solutions live (``reference_data/solutions``)."""
    return reference_file(*SOLUTIONS_DIR)


def free_speed_solution(folder: Path | None = None) -> Path:
    """The shipped free-speed solution (the first ``free_speed*.h5`` by name)."""
    folder = folder or solutions_dir()
    found = sorted(folder.glob(FREE_SPEED_GLOB))
    if not found:
        raise InputFileError(
            f"no shipped free-speed solution ({FREE_SPEED_GLOB}) in this installation", folder
        )
    return found[0]


def run_demo(
    out_dir: str | Path, *, echo: Callable[[str], None] = print, solution: Path | None = None
) -> list[Path]:
    """Replay the free-speed solution into ``out_dir`` and write ``report.html`` and ``report.pdf`` there."""
    from gaitsim.report import write_built
    from gaitsim.report.content import build_report
    from gaitsim.simulation.replay import replay_file

    out_dir = Path(out_dir)
    solution = solution or free_speed_solution()
    out_dir.mkdir(parents=True, exist_ok=True)
    echo(f"replaying {solution.name} ...")
    results = replay_file(solution, out_dir / "free_speed.h5")
    echo("writing the report ...")
    report = build_report([results], title="gaitsim demo: free-speed walking against normative data")
    return [
        results,
        write_built(report, out_dir / "report.html"),
        write_built(report, out_dir / "report.pdf"),
    ]


@dataclass(frozen=True)
class Replayed:
    """A shipped solution replayed: where its results file is and what condition it is."""

    solution: Path
    results: Path
    target_speed: float  #: m/s; 0 = free speed
    weakness: dict[str, float]
    muscle: str = "rigid"  #: the model's muscle model ("rigid" | "compliant")

    @property
    def free_speed(self) -> bool:
        return is_free_speed(self.target_speed)


def run_showcase(
    out_dir: str | Path, *, echo: Callable[[str], None] = print, folder: Path | None = None
) -> list[Path]:
    """Replay every shipped solution and write one report per figure group (HTML and PDF each)."""
    from gaitsim.results import read_results
    from gaitsim.simulation.replay import replay_file

    out_dir = Path(out_dir)
    folder = folder or solutions_dir()
    solutions = sorted(folder.glob("*.h5"))
    if not solutions:
        raise InputFileError("no shipped solutions (*.h5) to replay", folder)
    written: list[Path] = []
    with tempfile.TemporaryDirectory(prefix="gaitsim-showcase-") as tmp:
        replayed = []
        for solution in solutions:
            echo(f"replaying {solution.name} ...")
            results = replay_file(solution, Path(tmp) / solution.name)
            res = read_results(results)
            muscle = scenario_from_toml(res.scenario_toml).model.muscle
            replayed.append(Replayed(solution, results, res.target_speed, res.weakness, muscle))
        for name, title, group in showcase_groups(replayed):
            echo(f"writing {name} ({len(group)} inputs) ...")
            written += _write_pair(out_dir, name, title, [r.results for r in group], echo)
    return written


#: Weakened muscle -> (file stem, title) of its paper figure pair.
WEAKNESS_FIGURES: dict[str, tuple[str, str]] = {
    "GAS": ("gas_weakness", "Gastrocnemius weakness against full strength (paper Figs 7\u20138)"),
    "SOL": ("sol_weakness", "Soleus weakness against full strength (paper Figs 9\u201310)"),
}


def showcase_groups(replayed: list[Replayed]) -> list[tuple[str, str, list[Replayed]]]:
    """The figure groups (file stem, title, inputs), each only when its solutions are shipped.

    Free speed vs normative (paper Fig 3); the speed sweep, free speed included (Figs 4–6); one group
    per set of weakened muscles (GAS: Figs 7–8, SOL: Figs 9–10, SOL+GAS) and one page with every weakness,
    each beside the full-strength walk it is compared with: the one of the same muscle model at the same
    target speed (the weakness runs start from it), else that model's free-speed walk.
    """
    full_strength = [r for r in replayed if not r.weakness]
    free = [r for r in full_strength if r.free_speed][:1]
    groups = []
    if free:
        groups.append(("free_speed", "Free-speed walking against normative data (paper Fig 3)", free))
    sweep = [r for r in full_strength if not r.free_speed]
    if sweep:
        groups.append(
            (
                "speed_sweep",
                "Walking speed sweep (paper Figs 4\u20136)",
                free + sorted(sweep, key=lambda r: r.target_speed),
            )
        )
    by_muscles: dict[str, list[Replayed]] = {}
    for r in replayed:
        if r.weakness:
            by_muscles.setdefault(_weakness_key(r.weakness), []).append(r)
    for muscles, weak in sorted(by_muscles.items()):
        stem, title = WEAKNESS_FIGURES.get(
            muscles,
            (f"{muscles.lower().replace('+', '_')}_weakness", f"{muscles} weakness against full strength"),
        )
        weak = sorted(weak, key=lambda r: sorted(r.weakness.values()), reverse=True)
        groups.append((stem, title, _baseline(full_strength, weak[0]) + weak))
    every = [r for r in replayed if r.weakness]
    if len(by_muscles) > 1:
        every.sort(key=lambda r: (_weakness_key(r.weakness), sorted(r.weakness.values())), reverse=True)
        speeds = {r.target_speed for r in every}
        at = f" at {every[0].target_speed:g} m/s" if len(speeds) == 1 and not every[0].free_speed else ""
        title = f"Plantarflexor weakness{at}: full strength against every weakness"
        groups.append(("weakness_comparison", title, _baseline(full_strength, every[0]) + every))
    return groups


def _baseline(full_strength: list[Replayed], weak: Replayed) -> list[Replayed]:
    """The full-strength walk a weak one is compared with (see :func:`showcase_groups`), as a list."""
    same_model = [r for r in full_strength if r.muscle == weak.muscle]
    same_speed = [r for r in same_model if r.target_speed == weak.target_speed]
    return (same_speed or [r for r in same_model if r.free_speed])[:1]


def _weakness_key(weakness: dict[str, float]) -> str:
    """Weakened muscles as the paper names them: both legs of soleus -> "SOL"; else the muscle names."""
    return "+".join(sorted(paper_weakness(weakness)))


def _write_pair(out_dir: Path, name: str, title: str, inputs: list[Path], echo) -> list[Path]:
    from gaitsim.report import write_built
    from gaitsim.report.content import build_report

    try:
        report = build_report(inputs, title=title)
    except GaitsimError as exc:
        echo(f"skipping {name}: {exc}")
        return []
    return [write_built(report, out_dir / f"{name}.html"), write_built(report, out_dir / f"{name}.pdf")]
