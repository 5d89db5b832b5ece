"""asv-gym."""
