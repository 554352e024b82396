"""Any gait source the CLI accepts, as cycles: results .h5, .c3d, .mot/.sto, or a normative set."""

from __future__ import annotations

from pathlib import Path

from gaitsim.analysis.cycles import GaitCycles


def load_cycles(
    source: str | Path, *, side: str = "both", speed: float | None = None, grf_threshold: float = 20.0
) -> GaitCycles:
    """Cycles of one source.

    ``source`` is a file path (results ``.h5``, ``.c3d``, ``.mot``, ``.sto``) or a normative set:
    ``"schwartz2008:Free"`` (classes VerySlow, Slow, Free, Fast, VeryFast), ``"schwartz2008:auto"``
    (class matched to ``speed`` in m/s; Free when no speed is given) or ``"schwartz2008:1.3"`` (class
    matched to 1.3 m/s). ``side`` ("r", "l", "both") keeps only those sides.
    """
    raise NotImplementedError
