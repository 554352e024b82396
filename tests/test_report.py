"""Report content: what each figure draws, labels and signs, overlays, escaping, determinism, the CLI."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from test_report_synthetic import write_walk
from typer.testing import CliRunner

from gaitsim.errors import ConfigError
from gaitsim.report import write_built, write_report
from gaitsim.report.content import _normative, build_report
from gaitsim.report.figures import draw_curves
from gaitsim.report.html import render_html
from gaitsim.report.inputs import describe_weakness, paper_weakness
from gaitsim.report.pdf import _Block, paginate, split_table
from gaitsim.report.style import ANGLES, EXCITATIONS, GRFS, SIDE_COLORS
from gaitsim.report.tables import Table
from gaitsim.report.traces import Curve, Trace
from gaitsim.results import Results, write_results
from gaitsim_cli.app import app

runner = CliRunner()
PCT = np.linspace(0, 100, 101)


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    """One synthetic walk (4 strides, 1.1 s each, 1.25 m/s) with a 5-generation optimization history."""
    return write_walk(tmp_path_factory.mktemp("walk") / "walk.h5", generations=5)


def _figure() -> Figure:
    fig = Figure(figsize=(7.5, 5.0))
    FigureCanvasAgg(fig)
    return fig


def test_figure_draws_given_means_with_sign_words_and_units():
    knee = Curve(30 + 20 * np.sin(PCT / 100 * 2 * np.pi), np.full(101, 3.0), 4)
    trace = Trace("sim, right", SIDE_COLORS["r"], {("angle", "knee"): knee}, toe_off_pct=61.0)
    axes = draw_curves(_figure(), ANGLES, [trace])
    by_title = {ax.get_title(): ax for ax in axes}
    assert [ax.get_ylabel() for ax in axes] == [
        "Post \u2190 deg \u2192 Ant",
        "Ext \u2190 deg \u2192 Flex",
        "Ext \u2190 deg \u2192 Flex",
        "Plantar \u2190 deg \u2192 Dorsi",
    ]
    assert axes[-1].get_xlabel() == "% gait cycle (0 = foot strike)"
    lines = by_title["Knee flexion"].get_lines()
    mean_line = next(line for line in lines if len(line.get_xdata()) == 101)
    np.testing.assert_allclose(mean_line.get_ydata(), knee.mean)
    toe_off = [line for line in lines if list(line.get_xdata()) == [61.0, 61.0]]
    assert len(toe_off) == 1
    # a source without the other angles is marked, not drawn as zeros
    assert by_title["Hip flexion"].texts[0].get_text() == "not available"


def test_grf_axes_are_body_weights_over_stance():
    axes = draw_curves(_figure(), GRFS, [], xlabel="% stance (foot strike to toe-off)", toe_off=False)
    assert [ax.get_ylabel() for ax in axes] == [
        "Down \u2190 body weights \u2192 Up",
        "Post \u2190 body weights \u2192 Ant",
    ]
    assert axes[0].get_xlabel() == "% stance (foot strike to toe-off)"


def test_excitation_panels_show_normal_emg_windows():
    # pyCGM2 normal windows, % gait cycle: SOLEUS 7-51, TIBANT 0-13 and 56-100
    windows = {"SOL": [(7.0, 51.0)], "TA": [(0.0, 13.0), (56.0, 100.0)]}
    axes = draw_curves(_figure(), EXCITATIONS, [], ncols=3, emg_windows=windows)
    by_key = {q.key: ax for q, ax in zip(EXCITATIONS, axes, strict=True)}

    def bars(ax):
        return sorted(
            (round(p.vertices[:, 0].min(), 3), round(p.vertices[:, 0].max(), 3))
            for c in ax.collections
            for p in c.get_paths()
        )

    assert bars(by_key["SOL"]) == [(7.0, 51.0)]
    assert bars(by_key["TA"]) == [(0.0, 13.0), (56.0, 100.0)]
    assert bars(by_key["GAS"]) == []
    assert by_key["SOL"].get_ylabel() == "excitation or EMG (0\u20131)"


def test_walk_against_itself_as_subject_compares_perfectly(walk):
    report = build_report([walk], subject=walk, animate=False, date="2000-01-01")
    rows = [r for r in report.section("comparison").tables[0].rows if r[1] == "walk"]
    assert {r[2] for r in rows} == {"R", "L"}
    knee_r = next(r for r in rows if r[2] == "R" and r[3] == "Knee flexion")
    assert knee_r[4:] == ("1.00", "0.0 deg", "0.0 deg", "0.00", "0", "1.00")


def test_speed_sweep_is_coloured_by_speed_and_labelled(tmp_path):
    paths = [
        write_walk(tmp_path / f"v{v}.h5", speed=v, target_speed=v, knee_peak_deg=50 + 10 * v)
        for v in (1.5, 1.0, 1.25)
    ]
    report = build_report(paths, animate=False, date="2000-01-01")
    header = report.section("spatiotemporal").tables[0].header
    assert header[1:4] == ("1.50 m/s R", "1.00 m/s R", "1.25 m/s R")
    fig = _figure()
    report.section("kinematics").draw(fig)
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert legend[1:4] == ["1.50 m/s", "1.00 m/s", "1.25 m/s"]
    # viridis: the slowest walk is the darkest line, the fastest the lightest
    lines = {line.get_label(): line for line in fig.legends[0].get_lines()}
    lum = {label: np.mean(to_rgb(line.get_color())) for label, line in lines.items()}
    assert lum["1.00 m/s"] < lum["1.25 m/s"] < lum["1.50 m/s"]


def test_weakness_conditions_are_labelled_by_muscle_and_strength(tmp_path):
    full = write_walk(tmp_path / "full.h5")
    weak = write_walk(tmp_path / "sol60.h5", weakness={"SOL": 0.6}, knee_peak_deg=55)
    report = build_report([full, weak], animate=False, date="2000-01-01")
    labels = [row[0] for row in report.section("inputs").tables[0].rows]
    assert labels == ["synthetic", "weak SOL 60 % Fmax"]


def test_strings_from_input_files_are_escaped(tmp_path):
    walk = write_walk(tmp_path / "<img src=x onerror=alert(2)>.h5", scenario_name="<script>alert(1)</script>")
    html = render_html(build_report([walk], animate=False, date="2000-01-01"))
    assert "<script" not in html and "<img src=x" not in html
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in html
    assert "&lt;img src=x onerror=alert(2)&gt;.h5" in html


def test_cli_report_is_byte_identical_to_a_second_build(walk, tmp_path, monkeypatch):
    """Two independent builds (CLI and library) with the same date give the same HTML and PDF bytes."""
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "946684800")  # 2000-01-01 UTC
    monkeypatch.setenv("GAITSIM_RENDERER", "stick")
    result = runner.invoke(
        app, ["report", str(walk), "-o", str(tmp_path / "cli.html"), "-o", str(tmp_path / "cli.pdf")]
    )
    assert result.exit_code == 0, result.output
    assert [line.split(" (")[0] for line in result.output.splitlines()[:2]] == [
        f"wrote {tmp_path / 'cli.html'}",
        f"wrote {tmp_path / 'cli.pdf'}",
    ]
    again = build_report([walk])
    assert again.date == "2000-01-01"
    html = write_built(again, tmp_path / "lib.html")
    pdf = write_built(again, tmp_path / "lib.pdf")
    assert (tmp_path / "cli.html").read_bytes() == html.read_bytes()
    assert (tmp_path / "cli.pdf").read_bytes() == pdf.read_bytes()
    assert pdf.read_bytes().startswith(b"%PDF")


def test_only_the_date_line_changes_with_the_date(walk):
    def text_only(date):  # figures never see the date; the text sections and header do
        report = build_report([walk], animate=False, date=date)
        return render_html(replace(report, sections=report.sections[:2])).splitlines()

    first, later = text_only("2000-01-01"), text_only("2000-01-02")
    changed = [(a, b) for a, b in zip(first, later, strict=True) if a != b]
    assert changed == [("    <dt>Date</dt><dd>2000-01-01</dd>", "    <dt>Date</dt><dd>2000-01-02</dd>")]


def test_unknown_output_type_and_normative_set_are_config_errors(walk, tmp_path):
    with pytest.raises(ConfigError, match=r"\.html or \.pdf"):
        write_report([walk], tmp_path / "report.docx")
    with pytest.raises(ConfigError, match="unknown normative set"):
        build_report([walk], normative="perry1992", animate=False)


def _solution_only(path):
    """A shipped-solution-like file: parameters and scenario, no time series."""
    return write_results(
        path,
        Results(scenario_toml="", params=np.ones(37), init_state=np.zeros(12)),
    )


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda p: p / "missing.h5", "missing.h5: no such file"),
        (lambda p: (p / "junk.h5").write_bytes(b"not hdf5") and p / "junk.h5", "junk.h5: not an HDF5 file"),
        (lambda p: (p / "notes.txt").write_text("x") and p / "notes.txt", "notes.txt: unsupported file type"),
        (lambda p: _solution_only(p / "sol.h5"), "sol.h5: solution file without time series"),
        (lambda p: write_walk(p / "short.h5", strides=0), "short.h5: no complete gait cycle"),
    ],
)
def test_cli_report_bad_input_is_one_line_error(tmp_path, make, message):
    bad = make(tmp_path)
    result = runner.invoke(app, ["report", str(bad), "-o", str(tmp_path / "out.html")])
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("gaitsim: error: ") and message in lines[0]
    assert not (tmp_path / "out.html").exists()


def test_long_tables_split_into_page_sized_parts():
    table = Table("Comparison", ("a", "b"), tuple((str(i), "x") for i in range(120)), note="R: Pearson")
    parts = split_table(table, max_rows=51)
    assert [len(p.rows) for p in parts] == [51, 51, 18]
    assert [p.title for p in parts] == ["Comparison", "Comparison (continued)", "Comparison (continued)"]
    assert [p.note for p in parts] == ["", "", "R: Pearson"]
    assert sum((p.rows for p in parts), ()) == table.rows


def test_pages_fill_top_down_and_headings_stay_with_their_block():
    def block(height, heading=False):
        return _Block(height, lambda *_: None, keep_with_next=heading)

    header, table = block(3.0), block(4.0)
    heading, figure = block(0.6, heading=True), block(6.0)
    pages = paginate([header, table, heading, figure], usable=10.0)
    # 3 + 4 + 0.6 fits, but the heading would be alone: it moves with the 6 in figure
    assert pages == [[header, table], [heading, figure]]
    small, huge, after = block(2.0), block(12.0), block(1.0)
    # a block taller than a page gets a page of its own; what follows starts the next one
    assert paginate([small, huge, after], usable=10.0) == [[small], [huge], [after]]


@pytest.mark.parametrize(
    ("speed", "expected"),
    [(1.6, "Schwartz 2008 Fast"), (1.25, "Schwartz 2008 Free"), (0.6, "Schwartz 2008 VerySlow")],
)
def test_normative_class_matches_the_walking_speed(tmp_path, speed, expected):
    # v / sqrt(g L) with the adult leg length 0.90 m: 1.6 -> 0.54 (Fast 0.56), 1.25 -> 0.42 (Free 0.43),
    # 0.6 -> 0.20 (VerySlow 0.17)
    walk = write_walk(tmp_path / "walk.h5", speed=speed)
    report = build_report([walk], animate=False, date="2000-01-01")
    assert dict(report.header)["Normative reference"] == expected


@pytest.mark.parametrize("speed", [None, float("nan"), -0.95, 0.0])
def test_normative_without_a_forward_speed_is_free(speed):
    # a replay that falls or drifts backwards has no speed class (seen: -0.95 m/s): show Free
    assert _normative("schwartz2008", speed).label == "Schwartz 2008 Free"


def test_weakness_of_both_legs_is_named_by_the_papers_abbreviation():
    assert paper_weakness({"soleus_r": 0.6, "soleus_l": 0.6}) == {"SOL": 0.6}
    assert paper_weakness({"gastroc_r": 0.8, "gastroc_l": 0.6}) == {"gastroc_r": 0.8, "gastroc_l": 0.6}
    assert paper_weakness({"tib_ant_r": 0.5}) == {"tib_ant_r": 0.5}
    assert describe_weakness({"soleus_r": 0.6, "soleus_l": 0.6, "gastroc_l": 0.8}) == (
        "SOL 60 % Fmax, gastroc_l 80 % Fmax"
    )
