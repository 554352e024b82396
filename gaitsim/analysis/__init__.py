"""Gait analysis: events, cycles, spatiotemporal parameters, comparison with a reference."""

from gaitsim.analysis.compare import Comparison, CurveMetrics, compare_cycles
from gaitsim.analysis.cycles import GaitCycles, SideCycles
from gaitsim.analysis.segment import gait_cycles
from gaitsim.analysis.sources import load_cycles

__all__ = [
    "Comparison",
    "CurveMetrics",
    "GaitCycles",
    "SideCycles",
    "compare_cycles",
    "gait_cycles",
    "load_cycles",
]
