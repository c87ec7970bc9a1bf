"""``snamo validate [FILE]``: check a scenario file and summarise it.

Exit 0 with a short summary when the file is valid; exit 2 with every problem
of the file in one paragraph on stderr when it is not (see :mod:`snamo.cli.common`).
"""

from __future__ import annotations

import math
from collections import Counter
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from snamo.cli.common import (
    ConvexifyOpt,
    GoalOpt,
    RepairStartOpt,
    command,
    console,
    escape,
    handle_errors,
    load_for_cli,
)

if TYPE_CHECKING:
    from rich.table import Table

    from snamo.scenario.model import Scenario, SensorSpec


def _g(v: float) -> str:
    return f"{v:g}"


def _sensor(s: SensorSpec) -> str:
    return f"{_g(s.min_range)}–{_g(s.max_range)} m, {_g(round(math.degrees(s.fov), 6))}°"


def summary_rows(s: Scenario) -> list[tuple[str, str]]:
    """The (label, plain text) rows ``snamo validate`` prints for a valid scenario."""
    from snamo.grid.frame import GridFrame

    w = s.world
    r = s.robot
    frame = GridFrame.from_bounds(w.bounds, s.resolution)
    obstacles = list(w.obstacles.values())
    by_class = Counter(o.cls for o in obstacles)
    classes = ", ".join(f"{c}: {n}" for c, n in sorted(by_class.items()))
    whitelisted = sum(o.cls in r.movable_classes for o in obstacles)
    push_only = sum(o.cls in r.push_only_classes for o in obstacles)
    unmovable = sum(not o.movable for o in obstacles)
    p = s.planner
    step = f"{_g(s.push_step)} m" + (" (resolution)" if p.push_step is None else "")
    bounds = ", ".join(_g(b) for b in w.bounds)
    return [
        ("name", s.name),
        ("source", str(s.source) if s.source else "(in memory)"),
        ("world", f"{_g(w.width)} m x {_g(w.height)} m, bounds [{bounds}]"),
        ("grid", f"{frame.nx} x {frame.ny} cells at {_g(s.resolution)} m ({frame.size:,} cells)"),
        ("walls", str(len(w.walls))),
        (
            "obstacles",
            f"{len(obstacles)}"
            + (f" ({classes})" if classes else "")
            + f"; white-listed movable {whitelisted}, push-only {push_only}, "
            f"physically unmovable {unmovable}",
        ),
        ("taboo zones", str(len(w.taboo_zones))),
        (
            "robot",
            f"radius {_g(r.radius)} m, start {r.start}, knows {r.knows}; "
            f"movable classes [{', '.join(sorted(r.movable_classes))}], "
            f"push-only [{', '.join(sorted(r.push_only_classes))}]",
        ),
        ("sensors", f"geometric {_sensor(r.geometric)}; semantic {_sensor(r.semantic)}"),
        ("goals", f"{len(r.goals)}: " + " -> ".join(str(g) for g in r.goals)),
        (
            "planner",
            f"{p.algorithm}, push_step {step}, push_cost {_g(p.push_cost)}, "
            f"time budget {_g(p.time_budget_s)} s",
        ),
    ]


def summary_table(s: Scenario) -> Table:
    """:func:`summary_rows` as a rich table (values are plain text, never markup)."""
    from rich.table import Table
    from rich.text import Text

    t = Table.grid(padding=(0, 2))
    t.add_column(style="bold")
    t.add_column()
    for label, value in summary_rows(s):
        t.add_row(label, Text(value))
    return t


@handle_errors
def validate(
    file: Annotated[
        Path | None,
        typer.Argument(
            help="Scenario file (snamo/1 YAML, or a format an importer reads). "
            "Default: the embedded two-room experiment.",
            show_default=False,
        ),
    ] = None,
    goal: GoalOpt = None,
    repair_start: RepairStartOpt = False,
    convexify: ConvexifyOpt = False,
) -> None:
    """Check a scenario file and print a short summary (exit 2 and every problem if invalid).

    Takes the loading options of every command that reads a scenario (--goal,
    --repair-start, --convexify), so it checks exactly what they would run.
    """
    s = load_for_cli(file, goal, repair_start, convexify)
    console.print(f"[bold green]valid[/] scenario [bold]{escape(s.name)}[/]")
    console.print(summary_table(s))


def register(app: typer.Typer) -> None:
    """Add this module's command to ``app``."""
    command(app, "validate")(validate)
