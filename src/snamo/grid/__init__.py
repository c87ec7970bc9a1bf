"""snamo.grid."""
