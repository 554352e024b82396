"""The output-neutral shape of a report: titled sections of text, tables and drawings.

Kept apart from :mod:`gaitsim.report.content` (which assembles them) so that every module that builds
a section (content, animation) or lays one out (html, pdf, render) imports this and not each other.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from matplotlib.figure import FigureBase

from gaitsim.report.tables import Table

DISCLAIMER = "Research use only \u2014 not a diagnostic device. Simulated gait is a model prediction."


@dataclass(frozen=True)
class Section:
    """One titled part of the report; ``draw`` fills a figure of ``height_in`` inches at A4 text width."""

    id: str
    title: str
    text: str
    tables: tuple[Table, ...] = ()
    draw: Callable[[FigureBase], object] | None = None
    height_in: float = 4.0
    animation_gif: bytes | None = None
    animation_caption: str = ""


@dataclass(frozen=True)
class Report:
    """Everything a report shows; the header lines are (label, value) pairs."""

    title: str
    date: str
    header: tuple[tuple[str, str], ...]
    sections: tuple[Section, ...]
    disclaimer: str = DISCLAIMER
    #: results that look wrong (a fall, an implausible cadence …): shown at the top of the report
    warnings: tuple[str, ...] = ()

    def section(self, section_id: str) -> Section:
        """The section with this id (raises KeyError)."""
        for s in self.sections:
            if s.id == section_id:
                return s
        raise KeyError(section_id)
