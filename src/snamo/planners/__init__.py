"""snamo.planners."""
