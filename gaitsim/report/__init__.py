"""gaitsim.report."""
