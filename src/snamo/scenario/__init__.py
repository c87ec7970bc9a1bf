"""snamo.scenario."""
