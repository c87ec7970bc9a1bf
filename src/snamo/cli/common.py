"""Shared CLI plumbing: consoles, error handling, exit codes.

Exit codes: 0 the command completed (a run whose goals failed still completed),
2 bad input (a clear one-paragraph message, no traceback), 1 internal error.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import typer
from rich.console import Console
from rich.markup import escape

from snamo.errors import ScenarioError

console = Console()
err_console = Console(stderr=True)

F = TypeVar("F", bound=Callable[..., Any])

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_BAD_INPUT = 2


class BadInput(Exception):
    """Raised by commands for bad command-line input (not a scenario file problem)."""


def handle_errors(func: F) -> F:
    """Turn user-facing errors into a message and an exit code, never a traceback.

    Set ``SNAMO_DEBUG=1`` to get the traceback of an internal error.
    """

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return func(*args, **kwargs)
        except typer.Exit:
            raise
        except ScenarioError as e:
            err_console.print(
                f"[bold red]error:[/] {escape(e.format(limit=50))}", highlight=False, soft_wrap=True
            )
            raise typer.Exit(EXIT_BAD_INPUT) from None
        except BadInput as e:
            err_console.print(
                f"[bold red]error:[/] {escape(str(e))}", highlight=False, soft_wrap=True
            )
            raise typer.Exit(EXIT_BAD_INPUT) from None
        except KeyboardInterrupt:
            err_console.print("[yellow]interrupted[/]")
            raise typer.Exit(130) from None
        except Exception as e:
            if os.environ.get("SNAMO_DEBUG"):
                raise
            err_console.print(
                f"[bold red]internal error:[/] {type(e).__name__}: {escape(str(e))} "
                "(set SNAMO_DEBUG=1 for the traceback; please report it)",
                highlight=False,
                soft_wrap=True,
            )
            raise typer.Exit(EXIT_INTERNAL) from None

    return wrapper  # type: ignore[return-value]


def load_or_default(path: Path | None):  # -> Scenario
    """Load a scenario file (any supported format), or the embedded default when None."""
    from snamo.scenario.load import load_scenario

    return load_scenario(path)


def parse_goal_option(values: list[str] | None) -> list[tuple[float, float, float]] | None:
    """``--goal x,y[,yaw_deg]`` values as ``(x, y, yaw_deg)``; None when none given."""
    if not values:
        return None
    goals = []
    for v in values:
        try:
            parts = [float(p) for p in v.split(",")]
        except ValueError:
            parts = []
        if len(parts) not in (2, 3):
            raise BadInput(f"--goal {v!r}: expected x,y or x,y,yaw_deg in metres and degrees")
        goals.append((parts[0], parts[1], parts[2] if len(parts) == 3 else 0.0))
    return goals
