"""gaitsim.model."""
