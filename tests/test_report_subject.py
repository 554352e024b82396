"""Subject-first reports: a lab file alone (no simulation), a simulation drawn over it, warnings on top."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
from pathlib import Path

import pytest

import tests.synthetic_walk as walk
from gaitsim.report import write_built
from gaitsim.report.content import build_report
from gaitsim.report.figures import LEGEND_CHAR_IN, LEGEND_HANDLE_IN, legend_columns
from gaitsim.results import write_results
from tests.test_report_render import SUBJECT_SECTION_IDS

PIG = Path(__file__).parent / "data" / "c3d" / "PiG_Motion-FlatFoot-Full.c3d"


@pytest.fixture(scope="module")
def subject_report():
    return build_report([PIG], date="2000-01-01", animate=False)


def test_a_lone_lab_file_is_a_subject_report_with_its_own_speed_matched_norm(subject_report):
    header = dict(subject_report.header)
    # the file: 1.15 m/s, leg length 800 mm (PROCESSING), 47.5 kg -> v/sqrt(gL) = 0.41: class Free
    assert header["Subject"].startswith("PiG_Motion-FlatFoot-Full.c3d, 1.15 m/s, leg length 0.80 m, 47.5 kg")
    assert header["Normative reference"].startswith("Schwartz 2008 Free")
    assert "leg length 0.80 m" in header["Normative reference"]
    assert header["Simulation"] == "none (measured data only)"
    assert tuple(s.id for s in subject_report.sections) == SUBJECT_SECTION_IDS


def test_normal_spatiotemporal_column_is_filled_for_the_subjects_leg_length(subject_report):
    table = subject_report.section("spatiotemporal").tables[0]
    assert table.header == ("parameter", "subject right", "subject left", "normal (Schwartz 2008 Free)")
    rows = {row[0]: row for row in table.rows}
    cadence = 60 * 0.564795 * math.sqrt(9.80665 / 0.80)  # published dimensionless cadence, L = 0.80 m
    assert float(rows["Cadence (steps/min)"][3]) == pytest.approx(cadence, abs=0.06)
    assert float(rows["Stride length (m)"][3]) == pytest.approx(2 * 0.759603 * 0.80, abs=0.006)
    assert float(rows["Cadence (steps/min)"][1]) == pytest.approx(117.6, abs=0.1)  # 3 right strides, ~1.02 s


def test_subject_is_scored_against_normal_on_both_sides(subject_report):
    table = subject_report.section("comparison").tables[0]
    subject_rows = [r for r in table.rows if r[0].startswith("subject")]
    assert {r[2] for r in subject_rows} == {"R", "L"}
    assert "Gait Profile Score" in subject_report.section("scores").title
    assert (
        "EMG" in subject_report.section("excitations").text
        and "TA" in subject_report.section("excitations").text
    )


def test_subject_report_writes_html_and_pdf(subject_report, tmp_path):
    html = write_built(subject_report, tmp_path / "r.html").read_text(encoding="utf-8")
    assert "Gait report: PiG_Motion-FlatFoot-Full.c3d" in html and 'class="warnings"' not in html
    pdf = write_built(subject_report, tmp_path / "r.pdf")
    assert pdf.read_bytes().startswith(b"%PDF")


def test_simulation_over_the_subject_and_a_fall_warning_on_top(tmp_path):
    res = dataclasses.replace(walk.results(), fell=True, fall_reason="pelvis below 0.60 m")
    sim = write_results(tmp_path / "fell.h5", res)
    report = build_report([sim], subject=PIG, date="2000-01-01", animate=False)
    header = dict(report.header)
    assert header["Normative reference"].startswith("Schwartz 2008 Free")  # from the subject, not the sim
    assert any("ended in a fall (pelvis below 0.60 m)" in w for w in report.warnings)
    html = write_built(report, tmp_path / "r.html").read_text(encoding="utf-8")
    assert 'class="warnings"' in html and "ended in a fall" in html
    comparison = report.section("comparison").tables[0]
    assert any(r[1].startswith("PiG_Motion") or "subject" in r[1] for r in comparison.rows)


def test_a_results_file_is_read_once_per_report(tmp_path, monkeypatch):
    import gaitsim.results as results

    sim = walk.write(tmp_path / "walk.h5")
    calls = []
    original = results.read_results
    monkeypatch.setattr(results, "read_results", lambda p, *a, **k: calls.append(p) or original(p, *a, **k))
    build_report([sim], date="2000-01-01", animate=True)
    assert calls == [sim] or [str(c) for c in calls] == [str(sim)]


def test_animation_does_not_import_the_report_assembly():
    code = "import sys, gaitsim.report.animation; print('gaitsim.report.content' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "False"


def test_legend_columns_keep_long_labels_inside_the_figure():
    labels = ["subject PiG_Motion-FlatFoot-Full.c3d, left"] * 4 + ["toe-off"]
    ncol = legend_columns(labels, 7.5)
    assert ncol * (LEGEND_HANDLE_IN + LEGEND_CHAR_IN * len(labels[0])) <= 7.5
    assert legend_columns(["a", "b", "c", "d", "e"], 7.5) == 4
