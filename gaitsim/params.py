"""Parameter tables: each searchable parameter declared once, with its bounds and physical meaning.

CMA-ES searches normalized values ``p``; :meth:`ParamSpec.to_physical` is the one place where a
normalized value becomes a gain, an angle or a speed. Tables are tuples of :class:`ParamSpec`, so
order and names cannot drift apart (the failure mode of parallel name/bound lists).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ParamSpec:
    """One searchable parameter.

    ``physical = offset + scale * p`` where ``p`` is the normalized value seen by the optimizer.
    ``lower``/``upper`` bound ``p``; ``nominal`` is the literature value of ``p`` (where one exists),
    ``unit`` is the unit of the physical value.
    """

    name: str
    nominal: float
    lower: float
    upper: float
    scale: float = 1.0
    offset: float = 0.0
    unit: str = "1"
    doc: str = ""

    def to_physical(self, p: float) -> float:
        return self.offset + self.scale * p


class ParamTable:
    """An ordered, immutable table of :class:`ParamSpec` with vectorized conversions."""

    def __init__(self, specs: Sequence[ParamSpec]) -> None:
        names = [s.name for s in specs]
        if len(set(names)) != len(names):
            raise ValueError(f"duplicate parameter names in table: {names}")
        self.specs: tuple[ParamSpec, ...] = tuple(specs)
        self.names: tuple[str, ...] = tuple(names)
        self.lower = np.array([s.lower for s in specs], dtype=float)
        self.upper = np.array([s.upper for s in specs], dtype=float)
        self.nominal = np.array([s.nominal for s in specs], dtype=float)
        self._scale = np.array([s.scale for s in specs], dtype=float)
        self._offset = np.array([s.offset for s in specs], dtype=float)

    def __len__(self) -> int:
        return len(self.specs)

    def index(self, name: str) -> int:
        return self.names.index(name)

    def to_physical(self, p: np.ndarray) -> np.ndarray:
        """Normalized vector (n,) -> physical vector (n,)."""
        p = np.asarray(p, dtype=float)
        if p.shape != (len(self),):
            raise ValueError(f"expected {len(self)} parameters, got shape {p.shape}")
        return self._offset + self._scale * p

    def clip(self, p: np.ndarray) -> np.ndarray:
        """Clip a normalized vector into the table's bounds."""
        return np.clip(np.asarray(p, dtype=float), self.lower, self.upper)

    def as_dict(self, p: np.ndarray) -> dict[str, float]:
        """Name -> normalized value, for files and reports."""
        return {n: float(v) for n, v in zip(self.names, np.asarray(p, dtype=float), strict=True)}
