"""gaitsim.optimize."""
