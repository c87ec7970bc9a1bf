"""snamo.cli."""
