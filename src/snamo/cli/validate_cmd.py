"""``snamo validate``."""

from __future__ import annotations

import typer


def register(app: typer.Typer) -> None:
    """Add this module's command to ``app``."""
