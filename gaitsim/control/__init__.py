"""gaitsim.control."""
