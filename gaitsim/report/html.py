"""The report as one self-contained HTML file: inline CSS, images as base64 data, no scripts."""

from __future__ import annotations

import base64
import re
from dataclasses import dataclass
from pathlib import Path

import jinja2

import gaitsim
from gaitsim.atomic import write_text_atomic
from gaitsim.report.render import png_bytes, section_figure
from gaitsim.report.sections import Report, Section

_NUMBER = re.compile(r"^[+\-\u2212]?\d[\d.]*( ?(%|deg|BW|m/s|s|m))?$")


@dataclass(frozen=True)
class _RenderedSection:
    section: Section
    png: str  # base64, "" when the section has no figure
    gif: str  # base64, "" when it has no animation


def _environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.PackageLoader("gaitsim.report", "templates"),
        autoescape=True,  # every string from an input file (names, labels, scenario) is escaped
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
    )
    env.tests["number_like"] = lambda cell: bool(_NUMBER.match(str(cell)))
    return env


def render_html(report: Report) -> str:
    """The report as HTML text."""
    rendered = []
    for section in report.sections:
        fig = section_figure(section)
        png = base64.b64encode(png_bytes(fig)).decode("ascii") if fig is not None else ""
        gif = base64.b64encode(section.animation_gif).decode("ascii") if section.animation_gif else ""
        rendered.append(_RenderedSection(section, png, gif))
    template = _environment().get_template("report.html.j2")
    return template.render(report=report, sections=rendered, version=gaitsim.__version__)


def write_html(report: Report, path: str | Path) -> Path:
    """Write the report atomically as one self-contained HTML file."""
    write_text_atomic(path, render_html(report))
    return Path(path)
