"""Clinician-facing gait reports: one self-contained HTML file or A4 PDF pages with the same content.

``write_report(["run.h5"], "report.html")`` loads each input's cycles (:mod:`gaitsim.analysis`), compares
them with speed-matched normative data and writes header, spatiotemporal table, kinematics, GRF,
excitations with normal EMG timing, comparison table, gait variable scores, optimization convergence
and the model over one cycle.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from gaitsim.errors import ConfigError

__all__ = ["REPORT_SUFFIXES", "write_report"]

REPORT_SUFFIXES = (".html", ".pdf")


def write_report(
    sources: Sequence[str | Path],
    out: str | Path | Sequence[str | Path],
    *,
    subject: str | Path | None = None,
    normative: str = "schwartz2008",
    title: str | None = None,
    date: str | None = None,
) -> list[Path]:
    """Build the report of ``sources`` once and write it to each ``out`` (``.html`` or ``.pdf`` by suffix)."""
    targets = [Path(out)] if isinstance(out, str | Path) else [Path(p) for p in out]
    for target in targets:
        if target.suffix.lower() not in REPORT_SUFFIXES:
            raise ConfigError(
                f"report must end in .html or .pdf, not {target.suffix or '(no suffix)'}", target
            )
    from gaitsim.report.content import build_report

    report = build_report(sources, subject=subject, normative=normative, title=title, date=date)
    return [write_built(report, target) for target in targets]


def write_built(report, out: str | Path) -> Path:
    """Write an already built report to ``out`` (``.html`` or ``.pdf``)."""
    out = Path(out)
    if out.suffix.lower() == ".pdf":
        from gaitsim.report.pdf import write_pdf

        return write_pdf(report, out)
    from gaitsim.report.html import write_html

    return write_html(report, out)
