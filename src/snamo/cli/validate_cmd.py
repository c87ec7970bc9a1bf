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

    from snamo.scenario.model import PlannerSettings, RobotSpec, Scenario, SensorSpec


def _g(v: float) -> str:
    return f"{v:g}"


def _sensor(s: SensorSpec) -> str:
    return f"{_g(s.min_range)}–{_g(s.max_range)} m, {_g(round(math.degrees(s.fov), 6))}°"


def _planner(s: Scenario, p: PlannerSettings) -> str:
    step = p.push_step if p.push_step is not None else s.resolution
    text = f"{p.algorithm}, push_step {_g(step)} m" + (
        " (resolution)" if p.push_step is None else ""
    )
    text += f", push_cost {_g(p.push_cost)}"
    if p.expansion_budget is not None:
        text += f", expansion budget {p.expansion_budget:,} (not seconds)"
    else:
        text += f", time budget {_g(p.time_budget_s)} s"
    if p.max_moves != 1:
        text += f", max_moves {p.max_moves}"
    if p.robust:
        text += f", robust (k {p.robust_k:g})"
    return text


def _robot(r: RobotSpec) -> str:
    return (
        f"radius {_g(r.radius)} m, start {r.start}, knows {r.knows}; "
        f"movable classes [{', '.join(sorted(r.movable_classes))}], "
        f"push-only [{', '.join(sorted(r.push_only_classes))}]"
    )


def _sensors(r: RobotSpec) -> str:
    return f"geometric {_sensor(r.geometric)}; semantic {_sensor(r.semantic)}"


def _goals(r: RobotSpec) -> str:
    return f"{len(r.goals)}: " + " -> ".join(str(g) for g in r.goals)


def coordination_text(s: Scenario) -> str:
    """One line of the scenario's coordination settings."""
    c = s.coordination
    off = [
        name
        for name in ("conflicts", "wait", "replan", "deadlocks", "evade")
        if not getattr(c, name)
    ]
    return (
        f"horizon {c.horizon} steps, wait {c.wait_min}–{c.wait_max} steps, "
        f"evade by {c.evade_by} (within {_g(c.evade_radius)} m first) "
        f"then wait {c.evade_wait}+ steps" + (f"; off: {', '.join(off)}" if off else "")
    )


def robot_lines(s: Scenario) -> list[str]:
    """One line per robot, in priority order (``snamo show`` prints them)."""
    return [
        f"{r.id}: radius {_g(r.radius)} m, start {r.start}, {len(r.goals)} goal"
        + ("s" if len(r.goals) != 1 else "")
        + (f", planner {s.planner_of(r).algorithm} (its own)" if r.planner is not None else "")
        for r in s.robots
    ]


def summary_rows(s: Scenario) -> list[tuple[str, str]]:
    """The (label, plain text) rows ``snamo validate`` prints for a valid scenario.

    A one-robot scenario has rows ``robot``, ``sensors``, ``goals``; a multi-robot one
    (or one robot with its own id or planner) a ``robots`` row, then ``robot ID``,
    ``ID sensors``, ``ID goals`` (and ``ID planner``) per robot, and ``coordination``."""
    from snamo.grid.frame import GridFrame
    from snamo.scenario.model import CoordinationSettings
    from snamo.scenario.write import needs_robots_list

    w = s.world
    frame = GridFrame.from_bounds(w.bounds, s.resolution)
    obstacles = list(w.obstacles.values())
    by_class = Counter(o.cls for o in obstacles)
    classes = ", ".join(f"{c}: {n}" for c, n in sorted(by_class.items()))
    unmovable = sum(not o.movable for o in obstacles)
    bounds = ", ".join(_g(b) for b in w.bounds)

    def counts(classes: str) -> list[int]:
        return [sum(o.cls in getattr(r, classes) for o in obstacles) for r in s.robots]

    def per_robot(ns: list[int]) -> str:
        if len(set(ns)) == 1:
            return str(ns[0])
        return " / ".join(f"{r.id} {n}" for r, n in zip(s.robots, ns, strict=True))

    movable = (
        f"white-listed movable {per_robot(counts('movable_classes'))}, "
        f"push-only {per_robot(counts('push_only_classes'))}"
    )
    rows = [
        ("name", s.name),
        ("source", str(s.source) if s.source else "(in memory)"),
        ("world", f"{_g(w.width)} m x {_g(w.height)} m, bounds [{bounds}]"),
        ("grid", f"{frame.nx} x {frame.ny} cells at {_g(s.resolution)} m ({frame.size:,} cells)"),
        ("walls", str(len(w.walls))),
        (
            "obstacles",
            f"{len(obstacles)}"
            + (f" ({classes})" if classes else "")
            + f"; {movable}, physically unmovable {unmovable}",
        ),
        ("taboo zones", str(len(w.taboo_zones))),
    ]
    if not needs_robots_list(s):
        r = s.robot
        rows += [("robot", _robot(r)), ("sensors", _sensors(r)), ("goals", _goals(r))]
        rows.append(("planner", _planner(s, s.planner)))
        if s.coordination != CoordinationSettings():
            rows.append(("coordination", coordination_text(s)))
        return rows + _people_rows(s)
    n = len(s.robots)
    ids = ", ".join(r.id for r in s.robots)
    rows.append(("robots", f"{n}" + (f", in priority order: {ids}" if n > 1 else f": {ids}")))
    for r in s.robots:
        rows += [(f"robot {r.id}", _robot(r)), (f"{r.id} sensors", _sensors(r))]
        rows.append((f"{r.id} goals", _goals(r)))
        if r.planner is not None:
            rows.append((f"{r.id} planner", _planner(s, r.planner)))
    default_for = [r.id for r in s.robots if r.planner is None]
    label = "planner" if len(default_for) == n else "planner (default)"
    rows.append((label, _planner(s, s.planner)))
    rows.append(("coordination", coordination_text(s)))
    return rows + _people_rows(s)


def _people_rows(s: Scenario) -> list[tuple[str, str]]:
    """``people``: how many, walking or standing, who yields; the personal space."""
    if not s.humans:
        return []
    walking = sum(1 for h in s.humans if h.route)
    yields = sum(1 for h in s.humans if h.yields)
    n = len(s.humans)
    text = (
        f"{n} ({walking} walking a route, {n - walking} standing; {yields} yield when asked); "
        f"personal space {s.people.personal_space_m:g} m, "
        f"+{s.people.front_time_s:g} s of walk ahead"
    )
    return [("people", text)]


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
