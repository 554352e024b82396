"""The report as a person sees it: the HTML in headless Chromium, the PDF rasterized by pdftoppm.

Needs Debian ``chromium`` and ``poppler-utils`` (installed by ``.ci/run``); skips with the reason
only when a tool is missing.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from test_report_synthetic import write_walk

from gaitsim.report import write_built
from gaitsim.report.content import build_report

pytestmark = pytest.mark.browser

SECTION_IDS = (
    "inputs",
    "spatiotemporal",
    "kinematics",
    "kinetics",
    "excitations",
    "comparison",
    "scores",
    "convergence",
    "model",
)
#: Without a simulation there is no convergence and no model animation.
SUBJECT_SECTION_IDS = SECTION_IDS[:-2]
#: Page 1 header, inputs, spatiotemporal; 2 kinematics + GRF; 3 excitations; 4 comparison, scores,
#: convergence; 5 the model (see gaitsim.report.pdf packing).
EXPECTED_PAGES = 5
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
)


def _tool(name: str) -> str:
    path = shutil.which(name)
    if path is None:
        pytest.skip(f"{name} is not installed (Debian: apt-get install chromium poppler-utils)")
    return path


@pytest.fixture(scope="module")
def written(tmp_path_factory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("report")
    walk = write_walk(folder / "walk.h5", generations=30)
    report = build_report([walk], date="2000-01-01")
    return write_built(report, folder / "report.html"), write_built(report, folder / "report.pdf")


def _chromium(html: Path, tmp_path: Path, *extra: str) -> subprocess.CompletedProcess:
    cmd = [
        _tool("chromium"),
        *CHROMIUM_FLAGS,
        f"--user-data-dir={tmp_path / 'profile'}",
        *extra,
        html.as_uri(),
    ]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=60, check=False)


def _ink(image: Image.Image) -> float:
    """Fraction of pixels that are not near-white."""
    pixels = np.asarray(image.convert("L"), dtype=float)
    return float(np.mean(pixels < 235))


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.tags: list[str] = []
        self.urls: list[str] = []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        self.urls += [v for k, v in attrs if k in ("src", "href") and v]


def test_html_is_self_contained(written):
    html, _ = written
    parser = _Links()
    parser.feed(html.read_text(encoding="utf-8"))
    assert "script" not in parser.tags and "link" not in parser.tags
    external = [u for u in parser.urls if not (u.startswith("data:image/") or u.startswith("#"))]
    assert external == []
    # kinematics, GRF, excitations, scores, convergence, filmstrip
    assert sum(u.startswith("data:image/png;base64,") for u in parser.urls) == 6
    assert sum(u.startswith("data:image/gif;base64,") for u in parser.urls) == 1


def _rendered_dom(html, tmp_path) -> str:
    """The DOM Chromium builds from the page (it must load without error)."""
    dom = _chromium(html, tmp_path, "--dump-dom")
    assert dom.returncode == 0, dom.stderr[-500:]
    return dom.stdout


def _section_ids(dom: str) -> list[str]:
    return re.findall(r'<section id="([a-z_]+)"', dom)


def _screenshot(html, tmp_path) -> Image.Image:
    """A 1200 x 3000 screenshot of the page by Chromium."""
    shot = tmp_path / "shot.png"
    done = _chromium(html, tmp_path, f"--screenshot={shot}", "--window-size=1200,3000")
    assert done.returncode == 0 and shot.is_file(), done.stderr[-500:]
    return Image.open(shot)


def test_chromium_shows_every_section(written, tmp_path):
    html, _ = written
    dom = _rendered_dom(html, tmp_path)
    assert _section_ids(dom) == list(SECTION_IDS)
    assert "Research use only" in dom


def test_chromium_screenshot_is_not_blank(written, tmp_path):
    html, _ = written
    image = _screenshot(html, tmp_path)
    assert image.size == (1200, 3000)
    # Text, tables and the first figures: well above a blank page's 0 %, below a filled block.
    assert 0.03 < _ink(image) < 0.6


def test_pdf_has_expected_pages_none_blank(written, tmp_path):
    _, pdf = written
    info = subprocess.run([_tool("pdfinfo"), str(pdf)], capture_output=True, text=True, check=True).stdout
    assert re.search(r"Page size:\s+595\.\d* x 841\.\d* pts \(A4\)", info)
    assert int(re.search(r"Pages:\s+(\d+)", info).group(1)) == EXPECTED_PAGES
    subprocess.run([_tool("pdftoppm"), "-r", "30", "-png", str(pdf), str(tmp_path / "page")], check=True)
    pages = sorted(tmp_path.glob("page-*.png"))
    assert len(pages) == EXPECTED_PAGES
    for page in pages:
        assert _ink(Image.open(page)) > 0.01, f"{page.name} is blank"


def test_pdf_carries_the_same_sections(written):
    _, pdf = written
    text = subprocess.run(
        [_tool("pdftotext"), str(pdf), "-"], capture_output=True, text=True, check=True
    ).stdout
    for title in (
        "Inputs and scenario",
        "Spatiotemporal parameters",
        "Sagittal kinematics",
        "Ground reaction force",
        "Muscle activity: EMG and excitations",
        "Comparison with normal gait",
        "Gait Profile Score and Gait Variable Scores (2D, non-standard)",
        "Optimization convergence",
        "The model over one gait cycle",
        "Research use only",
    ):
        assert title in text
    assert "1.100" in text  # stride time of the synthetic walk, in the spatiotemporal table


SUBJECT_C3D = Path(__file__).parent / "data" / "c3d" / "PiG_Motion-FlatFoot-Full.c3d"


@pytest.fixture(scope="module")
def subject_written(tmp_path_factory) -> tuple[Path, Path]:
    """``gaitsim report SUBJECT.c3d``: no simulation at all."""
    folder = tmp_path_factory.mktemp("subject")
    report = build_report([SUBJECT_C3D], date="2000-01-01")
    return write_built(report, folder / "r.html"), write_built(report, folder / "r.pdf")


def test_subject_only_report_renders_in_chromium(subject_written, tmp_path):
    html, _ = subject_written
    assert _section_ids(_rendered_dom(html, tmp_path)) == list(SUBJECT_SECTION_IDS)
    assert 0.03 < _ink(_screenshot(html, tmp_path)) < 0.6


def test_subject_only_report_pdf_has_its_sections(subject_written):
    _, pdf = subject_written
    text = subprocess.run(
        [_tool("pdftotext"), str(pdf), "-"], capture_output=True, text=True, check=True
    ).stdout
    for title in ("Spatiotemporal parameters", "Muscle activity: EMG and excitations", "Gait Profile Score"):
        assert title in text, title
    assert "Optimization convergence" not in text
