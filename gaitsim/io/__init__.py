"""gaitsim.io."""
