"""What each plotted quantity is called, its unit and sign words, and the colours of sides and conditions.

Kept in one table so the HTML and PDF, the figures and the tables all say the same thing about signs.
"""

from __future__ import annotations

from dataclasses import dataclass

from matplotlib import colormaps
from matplotlib.colors import to_hex

from gaitsim.model.names import LEG_MUSCLES


@dataclass(frozen=True)
class Quantity:
    """One plotted variable: its title, unit and the words for its negative and positive directions."""

    quantity: str  # "angle" | "grf" | "excitation", as SideCycles.curve() names it
    key: str
    title: str
    unit: str
    negative: str = ""
    positive: str = ""

    @property
    def axis_label(self) -> str:
        """Y-axis label reading bottom to top, e.g. ``Ext ← deg → Flex``."""
        if self.negative and self.positive:
            return f"{self.negative} \u2190 {self.unit} \u2192 {self.positive}"
        return self.unit


ANGLES: tuple[Quantity, ...] = (
    Quantity("angle", "pelvis_tilt", "Pelvic tilt", "deg", "Post", "Ant"),
    Quantity("angle", "hip", "Hip flexion", "deg", "Ext", "Flex"),
    Quantity("angle", "knee", "Knee flexion", "deg", "Ext", "Flex"),
    Quantity("angle", "ankle", "Ankle dorsiflexion", "deg", "Plantar", "Dorsi"),
)
GRFS: tuple[Quantity, ...] = (
    Quantity("grf", "vertical", "Vertical GRF", "body weights", "Down", "Up"),
    Quantity("grf", "fore_aft", "Fore-aft GRF", "body weights", "Post", "Ant"),
)
#: Display name of each model muscle (names as in :data:`gaitsim.model.names.LEG_MUSCLES`).
MUSCLE_TITLES: dict[str, str] = {
    "iliopsoas": "Iliopsoas",
    "glut_max": "Gluteus maximus",
    "hamstrings": "Hamstrings",
    "rect_fem": "Rectus femoris",
    "vasti": "Vasti",
    "bifemsh": "Biceps fem. short head",
    "gastroc": "Gastrocnemius",
    "soleus": "Soleus",
    "tib_ant": "Tibialis anterior",
}
#: (paper abbreviation, display name) of the nine muscles per leg, in model order (hip to ankle, as the
#: paper's figures).
MUSCLES: tuple[tuple[str, str], ...] = tuple((abbr, MUSCLE_TITLES[muscle]) for muscle, abbr in LEG_MUSCLES)
EXCITATIONS: tuple[Quantity, ...] = tuple(
    Quantity("excitation", key, f"{name} ({key})", "excitation or EMG (0\u20131)") for key, name in MUSCLES
)

#: Clinical convention (pyCGM2, gaitutils): right red, left blue.
SIDE_COLORS: dict[str, str] = {"r": "#d62728", "l": "#1f77b4"}
SIDE_NAMES: dict[str, str] = {"r": "right", "l": "left"}
NORMATIVE_COLOR = "#9a9a9a"
SUBJECT_COLOR = "#000000"
CYCLE_AXIS_LABEL = "% gait cycle (0 = foot strike)"


def condition_colors(n: int) -> list[str]:
    """Distinct colours for ``n`` unordered conditions (e.g. weakness levels)."""
    cmap = colormaps["tab10"]
    return [to_hex(cmap(i % 10)) for i in range(n)]


def ordered_colors(values: list[float]) -> list[str]:
    """Colours along a sequential map for ordered values (e.g. a speed sweep): slow dark, fast light."""
    cmap = colormaps["viridis"]
    lo, hi = min(values), max(values)
    span = hi - lo if hi > lo else 1.0
    return [to_hex(cmap(0.1 + 0.75 * (v - lo) / span)) for v in values]
