"""Draw a report section into a matplotlib figure of a given size (shared by HTML and PDF)."""

from __future__ import annotations

import io

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from gaitsim.report.sections import Section

#: Figure width (in) of one section: A4 width less the PDF margins.
FIGURE_WIDTH_IN = 7.5
HTML_DPI = 110


def section_figure(section: Section) -> Figure | None:
    """A new figure holding the section's drawing, or None for text-only sections."""
    if section.draw is None or section.height_in <= 0:
        return None
    fig = Figure(figsize=(FIGURE_WIDTH_IN, section.height_in))
    FigureCanvasAgg(fig)
    section.draw(fig)
    return fig


def png_bytes(fig: Figure, dpi: int = HTML_DPI) -> bytes:
    """The figure as PNG; no timestamp is written, so equal figures give equal bytes."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    return buf.getvalue()
