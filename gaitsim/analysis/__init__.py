"""gaitsim.analysis."""
