"""snamo.sim."""
