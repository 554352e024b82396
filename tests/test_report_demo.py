"""``gaitsim demo``: replay the shipped solution and write both reports; the showcase's figure groups."""

from __future__ import annotations

from pathlib import Path

from typer.testing import CliRunner

from gaitsim import demo
from gaitsim.demo import Replayed, showcase_groups
from gaitsim_cli.app import app

runner = CliRunner()


def _replayed(name: str, target: float = 0.0, **weakness: float) -> Replayed:
    return Replayed(Path(f"{name}.h5"), Path(f"/tmp/{name}.h5"), target, weakness)


def test_showcase_groups_follow_the_papers_figures():
    free = _replayed("free_speed")
    fast, slow = _replayed("speed_1.6", 1.6), _replayed("speed_1.1", 1.1)
    sol60, sol80 = _replayed("sol60", SOL=0.6), _replayed("sol80", SOL=0.8)
    gas = _replayed("gas50", GAS=0.5)
    groups = {
        stem: [r.solution.stem for r in g]
        for stem, _, g in showcase_groups([sol60, fast, free, gas, slow, sol80])
    }
    assert groups == {
        "free_speed": ["free_speed"],
        "speed_sweep": ["free_speed", "speed_1.1", "speed_1.6"],
        "gas_weakness": ["free_speed", "gas50"],
        "sol_weakness": ["free_speed", "sol80", "sol60"],  # full strength first, then weaker and weaker
        "weakness_comparison": ["free_speed", "sol80", "sol60", "gas50"],  # every weakness on one page
    }


def test_showcase_with_only_free_speed_writes_one_group():
    assert [stem for stem, _, _ in showcase_groups([_replayed("free_speed")])] == ["free_speed"]


def test_demo_without_a_shipped_solution_is_a_one_line_error(tmp_path, monkeypatch):
    monkeypatch.setattr(demo, "solutions_dir", lambda: tmp_path / "solutions")
    result = runner.invoke(app, ["demo", "-o", str(tmp_path / "out")])
    assert result.exit_code == 2
    assert result.output.strip().splitlines()[-1] == (
        f"gaitsim: error: {tmp_path / 'solutions'}: no shipped free-speed solution (free_speed*.h5) "
        "in this installation"
    )


def test_demo_from_the_shipped_solution(tmp_path):
    """The first-screen demo works on shipped defaults (its time is a benchmark: benchmarks/bench_demo.py)."""
    demo.free_speed_solution()  # shipped in reference_data/solutions/: its absence is a failure
    result = runner.invoke(app, ["demo", "-o", str(tmp_path / "demo")])
    assert result.exit_code == 0, result.output
    for name in ("free_speed.h5", "report.html", "report.pdf"):
        assert (tmp_path / "demo" / name).stat().st_size > 10_000
    html = (tmp_path / "demo" / "report.html").read_text(encoding="utf-8")
    assert "gaitsim demo: free-speed walking against normative data" in html
    assert (tmp_path / "demo" / "report.pdf").read_bytes().startswith(b"%PDF")


def test_showcase_command_writes_the_committed_set(tmp_path):
    """`gaitsim demo --showcase` (reports/README.md) writes exactly the reports committed in reports/."""
    committed = sorted(
        p.name for p in (Path(__file__).parents[1] / "reports").glob("*.*") if p.suffix != ".md"
    )
    result = runner.invoke(app, ["demo", "--showcase", "-o", str(tmp_path)])
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in tmp_path.iterdir()) == committed


def test_weakness_stored_per_leg_groups_with_the_papers_figures():
    per_leg = Replayed(Path("weak_SOL0.6.h5"), Path("/tmp/x.h5"), 0.0, {"soleus_r": 0.6, "soleus_l": 0.6})
    assert [stem for stem, _, _ in showcase_groups([_replayed("free_speed"), per_leg])] == [
        "free_speed",
        "sol_weakness",
    ]


def test_a_weakness_is_shown_beside_the_full_strength_walk_of_its_own_muscle_model():
    compliant = Replayed(Path("free_speed.h5"), Path("/tmp/a.h5"), 0.0, {}, "compliant")
    rigid = Replayed(Path("free_speed_paper.h5"), Path("/tmp/b.h5"), 0.0, {}, "rigid")
    weak = Replayed(Path("weak_SOL0.6.h5"), Path("/tmp/c.h5"), 0.0, {"SOL": 0.6}, "rigid")
    groups = {stem: [r.solution.name for r in g] for stem, _, g in showcase_groups([compliant, rigid, weak])}
    assert groups["free_speed"] == ["free_speed.h5"]
    assert groups["sol_weakness"] == ["free_speed_paper.h5", "weak_SOL0.6.h5"]


def test_target_speed_weakness_is_shown_beside_the_normal_walk_at_that_speed_and_on_one_page():
    free = Replayed(Path("free_speed.h5"), Path("/tmp/a.h5"), 0.0, {}, "compliant")
    normal = Replayed(Path("speed_1.45.h5"), Path("/tmp/b.h5"), 1.45, {}, "compliant")
    fast = Replayed(Path("speed_1.80.h5"), Path("/tmp/c.h5"), 1.8, {}, "compliant")
    sol = Replayed(Path("speed_1.45_SOL0.6.h5"), Path("/tmp/d.h5"), 1.45, {"SOL": 0.6}, "compliant")
    gas = Replayed(Path("speed_1.45_GAS0.8.h5"), Path("/tmp/e.h5"), 1.45, {"GAS": 0.8}, "compliant")
    groups = {
        stem: [r.solution.name for r in g] for stem, _, g in showcase_groups([free, normal, fast, sol, gas])
    }
    assert groups["speed_sweep"] == ["free_speed.h5", "speed_1.45.h5", "speed_1.80.h5"]
    assert groups["sol_weakness"] == ["speed_1.45.h5", "speed_1.45_SOL0.6.h5"]
    assert groups["gas_weakness"] == ["speed_1.45.h5", "speed_1.45_GAS0.8.h5"]
    assert groups["weakness_comparison"] == ["speed_1.45.h5", "speed_1.45_SOL0.6.h5", "speed_1.45_GAS0.8.h5"]
