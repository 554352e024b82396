"""The report as A4 PDF pages (matplotlib PdfPages): header, then the sections' blocks packed top-down.

Each section becomes blocks (heading with text, each table, the figure); a block that does not fit
on the current page starts a new one, and a heading never stays alone at the foot of a page.
"""

from __future__ import annotations

import textwrap
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure

import gaitsim
from gaitsim.atomic import atomic_path
from gaitsim.report.figures import draw_table
from gaitsim.report.render import FIGURE_WIDTH_IN
from gaitsim.report.sections import Report
from gaitsim.report.tables import Table

A4_IN = (8.27, 11.69)
MARGIN_IN = 0.4
LEFT_IN = (A4_IN[0] - FIGURE_WIDTH_IN) / 2
TEXT_PT = 8.0
LINE_IN = TEXT_PT * 1.35 / 72
TABLE_ROW_IN = 0.18
WRAP_CHARS = 125
#: Rows of one table part: a page less the margins, a heading and a note.
MAX_TABLE_ROWS = int((A4_IN[1] - 2 * MARGIN_IN - 1.6) / TABLE_ROW_IN)


@dataclass(frozen=True)
class _Block:
    """A piece of a page: ``height`` (in) and how to draw it into (figure, bottom, top), page fractions."""

    height: float
    draw: Callable[[Figure, float, float], None]
    keep_with_next: bool = False


def _text_block(lines: list[tuple[str, float, str]], gap: float = 0.08) -> _Block:
    """Lines of (text, font size pt, weight), each wrapped to the text width."""
    wrapped = []
    for text, size, weight in lines:
        width = int(WRAP_CHARS * TEXT_PT / size)
        for piece in textwrap.wrap(text, width) or [""]:
            wrapped.append((piece, size, weight))
    height = sum(size * 1.35 / 72 for _, size, _ in wrapped) + gap

    def draw(fig: Figure, bottom: float, top: float) -> None:
        y = top * A4_IN[1]
        for piece, size, weight in wrapped:
            y -= size * 1.35 / 72
            fig.text(LEFT_IN / A4_IN[0], y / A4_IN[1], piece, fontsize=size, weight=weight, va="bottom")

    return _Block(height, draw, keep_with_next=True)


def _table_block(table) -> _Block:
    note = textwrap.wrap(table.note, WRAP_CHARS) if table.note else []
    body = TABLE_ROW_IN * (len(table.rows) + 1) if table.rows else 0.3
    height = 0.25 + body + LINE_IN * len(note) + 0.12

    def draw(fig: Figure, bottom: float, top: float) -> None:
        h_frac = (0.25 + body) / A4_IN[1]
        ax = fig.add_axes((LEFT_IN / A4_IN[0], top - h_frac, FIGURE_WIDTH_IN / A4_IN[0], h_frac))
        draw_table(ax, table.header, table.rows, table.title, title_in=0.25 / (0.25 + body))
        y = (top - h_frac) * A4_IN[1]
        for line in note:
            y -= LINE_IN
            fig.text(
                LEFT_IN / A4_IN[0], y / A4_IN[1], line, fontsize=TEXT_PT - 1, color="#555555", va="bottom"
            )

    return _Block(height, draw)


def _figure_block(section) -> _Block:
    def draw(fig: Figure, bottom: float, top: float) -> None:
        # A subfigure's place comes from its grid's ratios alone: cut the page into 3 x 3 cells.
        left, width = LEFT_IN / A4_IN[0], FIGURE_WIDTH_IN / A4_IN[0]
        gs = fig.add_gridspec(
            3,
            3,
            height_ratios=[max(1.0 - top, 1e-6), top - bottom, max(bottom, 1e-6)],
            width_ratios=[left, width, max(1.0 - left - width, 1e-6)],
            wspace=0,
            hspace=0,
        )
        section.draw(fig.add_subfigure(gs[1, 1]))

    return _Block(section.height_in, draw)


def _blocks(report: Report) -> list[_Block]:
    header = [
        (report.title, 14.0, "bold"),
        (report.disclaimer, 9.0, "bold"),
        (f"Date: {report.date}", TEXT_PT, "normal"),
    ]
    header += [(f"WARNING: {w}", TEXT_PT, "bold") for w in report.warnings]
    header += [(f"{label}: {value}", TEXT_PT, "normal") for label, value in report.header]
    blocks = [replace(_text_block(header, gap=0.15), keep_with_next=False)]
    for section in report.sections:
        blocks.append(_text_block([(section.title, 11.0, "bold"), (section.text, TEXT_PT, "normal")]))
        for table in section.tables:
            blocks += [_table_block(part) for part in split_table(table)]
        if section.draw is not None and section.height_in > 0:
            blocks.append(_figure_block(section))
        if section.animation_gif:
            blocks.append(
                _text_block([("(The HTML report shows this cycle as an animation.)", TEXT_PT - 1, "normal")])
            )
    return blocks


def split_table(table: Table, max_rows: int = MAX_TABLE_ROWS) -> list[Table]:
    """A long table as page-sized parts; later parts say "(continued)", the note goes under the last."""
    if len(table.rows) <= max_rows:
        return [table]
    starts = range(0, len(table.rows), max_rows)
    return [
        replace(
            table,
            title=table.title if i == 0 else f"{table.title} (continued)",
            rows=table.rows[start : start + max_rows],
            note=table.note if start + max_rows >= len(table.rows) else "",
        )
        for i, start in enumerate(starts)
    ]


def paginate(blocks: list[_Block], usable: float = A4_IN[1] - 2 * MARGIN_IN) -> list[list[_Block]]:
    """Pack blocks into pages top-down; a heading moves to the next page with the block it introduces."""
    pages: list[list[_Block]] = [[]]
    used = 0.0
    for i, block in enumerate(blocks):
        need = block.height
        if block.keep_with_next and i + 1 < len(blocks):
            need += blocks[i + 1].height
        if pages[-1] and used + need > usable:
            pages.append([])
            used = 0.0
        pages[-1].append(block)
        used += block.height
    return pages


def write_pdf(report: Report, path: str | Path) -> Path:
    """Write the report atomically as A4 PDF pages; returns the path."""
    pages = paginate(_blocks(report))
    metadata = {"Title": report.title, "Creator": f"gaitsim {gaitsim.__version__}", "CreationDate": None}
    with atomic_path(path) as tmp, PdfPages(tmp, metadata=metadata) as pdf:
        for number, blocks in enumerate(pages, start=1):
            fig = Figure(figsize=A4_IN)
            top = 1.0 - MARGIN_IN / A4_IN[1]
            for block in blocks:
                bottom = top - block.height / A4_IN[1]
                block.draw(fig, bottom, top)
                top = bottom
            fig.text(
                0.5,
                MARGIN_IN / 2 / A4_IN[1],
                f"{report.title} \u2014 page {number} of {len(pages)} \u2014 {report.disclaimer}",
                ha="center",
                fontsize=6.5,
                color="#555555",
            )
            pdf.savefig(fig)
    return Path(path)
