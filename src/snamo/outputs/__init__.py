"""snamo.outputs."""
