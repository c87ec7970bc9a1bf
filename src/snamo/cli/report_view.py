"""Tables of ``report.json`` dicts: one robot's goals, several robots' metrics, planners
side by side. Used by ``snamo run``, ``snamo compare`` and ``snamo summarize``.

Everything here reads plain report dicts (``RunReport.to_dict()``,
``MultiRunReport.to_dict()``, a ``report.json`` or a ``compare.json`` read back), so
that what a run prints and what ``snamo summarize report.json`` prints later are the
same tables. A report with a ``robots`` list is a multi-robot one (docs/report.md);
missing keys show as ``-`` (a report from an older snamo still shows).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from snamo.cli.common import BadInput

if TYPE_CHECKING:
    from rich.table import Table

Report = Mapping[str, Any]

#: Conflict kinds in the order tables list them (docs/report.md); others follow, sorted.
CONFLICT_KINDS = (
    "robot-robot",
    "simultaneous-space-access",
    "robot-obstacle",
    "stolen-obstacle",
    "concurrent-grab",
)

#: The goal table's columns: (header, right-justified).
GOAL_COLUMNS: tuple[tuple[str, bool], ...] = (
    ("goal", True),
    ("reached", False),
    ("transit", True),
    ("push", True),
    ("pushes", True),
    ("taboo", True),
    ("obs", True),
    ("replans", True),
    ("plan s", True),
    ("steps", True),
)
#: The legend under the goal table (each line shorter than 80 characters).
GOAL_LEGEND = (
    "transit, push: lengths (m); plan s: planning time (s); obs: observation detours",
    "taboo: moved obstacles in a taboo zone at the end of the goal",
)
#: The per-robot table's columns: (header, right-justified).
ROBOT_COLUMNS: tuple[tuple[str, bool], ...] = (
    ("robot", False),
    ("goals", True),
    ("steps", True),
    ("wait s", True),
    ("confl", True),
    ("evade", True),
    ("evade m", True),
    ("plan s", True),
    ("done s", True),
)
#: The legend under the per-robot table (each line shorter than 80 characters).
ROBOT_LEGEND = (
    "goals: reached/goals; wait s: time spent waiting; confl: conflicts it detected",
    "evade: times it stepped aside (evade m: metres); plan s: planning time (s)",
    "done s: when it ended its last goal (all: the makespan)",
)


# --------------------------------------------------------------------------- values


def is_multi(report: Report) -> bool:
    """A multi-robot report (a ``robots`` list), as opposed to today's one-robot layout."""
    return isinstance(report.get("robots"), list)


def _num(v: Any, spec: str) -> str:
    if v is None or isinstance(v, bool) or not isinstance(v, int | float):
        return "-"
    if isinstance(v, float) and not math.isfinite(v):
        return "-"
    return format(v, spec)


def _esc(text: str) -> str:
    """Text from a report (ids, names) shown as is in a table, never as markup."""
    from rich.markup import escape

    return escape(text)


def _map(v: Any) -> Mapping[str, Any]:
    return v if isinstance(v, Mapping) else {}


def _list(v: Any) -> list[Any]:
    return [x for x in v if isinstance(x, Mapping)] if isinstance(v, list) else []


def _is_num(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _count(v: Any) -> int:
    """A count read from a report: the number, or 0 for anything that is not one."""
    return int(v) if _is_num(v) and math.isfinite(v) else 0


def _sum(values: Any) -> float | int:
    return sum(v for v in values if _is_num(v))


def _goal_no(g: Mapping[str, Any]) -> str:
    return str(_count(g.get("index")) + 1)


def _int(v: Any) -> str:
    return _num(v, "d") if isinstance(v, int) else _num(v, ".0f")


def conflict_total(conflicts: Any) -> int | None:
    """The number of conflicts in a ``kind -> n`` dict (an int is taken as is)."""
    if isinstance(conflicts, int) and not isinstance(conflicts, bool):
        return conflicts
    if isinstance(conflicts, Mapping):
        return sum(_count(n) for n in conflicts.values())
    return None


def conflict_kinds(conflicts: Any) -> list[tuple[str, int]]:
    """``kind -> n`` as (kind, n) pairs, the known kinds first, zero counts left out."""
    if not isinstance(conflicts, Mapping):
        return []
    known = [k for k in CONFLICT_KINDS if k in conflicts]
    rest = sorted(k for k in conflicts if k not in CONFLICT_KINDS)
    return [(str(k), _count(conflicts[k])) for k in (*known, *rest) if _count(conflicts[k])]


def step_time(report: Report) -> float | None:
    """Seconds per tick of a multi-robot report: its ``dt``, else the fleet's waiting
    time over its wait steps; None when neither tells."""
    dt = report.get("dt")
    if isinstance(dt, int | float) and not isinstance(dt, bool) and dt > 0:
        return float(dt)
    t = _map(report.get("totals"))
    w, n = t.get("wait_time_s"), t.get("wait_steps")
    if isinstance(w, int | float) and isinstance(n, int | float) and n > 0:
        return float(w) / float(n)
    return None


def robot_totals(robot: Report, dt: float | None = None) -> dict[str, Any]:
    """A robot entry's ``totals``, with what is missing computed from its goals
    (``wait_time_s`` from its wait steps and the seconds per tick ``dt``)."""
    t = dict(_map(robot.get("totals")))
    goals = [g for g in _list(robot.get("goals")) if isinstance(g, Mapping)]
    t.setdefault("goals", len(goals))
    t.setdefault("reached", sum(bool(g.get("reached")) for g in goals))
    for key in ("steps", "wait_steps", "evasions", "evasion_length", "replans"):
        if key not in t and goals and all(key in g for g in goals):
            t[key] = _sum(g[key] for g in goals)
    if "planning_time_s" not in t and goals and all("planning_time_s" in g for g in goals):
        t["planning_time_s"] = _sum(g["planning_time_s"] for g in goals)
    if (
        "conflicts" not in t
        and goals
        and all(isinstance(g.get("conflicts"), Mapping) for g in goals)
    ):
        merged: dict[str, int] = {}
        for g in goals:
            for k, n in g["conflicts"].items():
                merged[k] = merged.get(k, 0) + _count(n)
        t["conflicts"] = merged
    if "wait_time_s" not in t and isinstance(t.get("wait_steps"), int | float):
        if t["wait_steps"] == 0:
            t["wait_time_s"] = 0.0
        elif dt is not None:
            t["wait_time_s"] = t["wait_steps"] * dt
    if "finish_time_s" not in t and "finish_time_s" in robot:
        t["finish_time_s"] = robot["finish_time_s"]
    return t


def _wait(t: Mapping[str, Any]) -> str:
    """Waiting time in seconds, or (a report without it) the wait steps, marked ``st``."""
    if t.get("wait_time_s") is not None:
        return _num(t["wait_time_s"], ".1f")
    if t.get("wait_steps") is not None:
        return f"{_int(t['wait_steps'])} st"
    return "-"


# --------------------------------------------------------------------------- tables


def _table(title: str | None) -> Table:
    from rich import box
    from rich.table import Table

    return Table(
        title=None if title is None else _esc(title),
        title_justify="left",
        box=box.SIMPLE_HEAD,
        padding=(0, 1, 0, 0),
        show_edge=False,
        pad_edge=False,
    )


def goal_table(report: Report, title: str) -> Table:
    """One row per goal and a totals row (a one-robot report, or one robot's entry of a
    multi-robot report); fits 80 columns (see :func:`goal_notes`)."""
    t = _table(title)
    for head, right in GOAL_COLUMNS:
        t.add_column(head, justify="right" if right else "left", no_wrap=True)
    goals = [g for g in _list(report.get("goals")) if isinstance(g, Mapping)]
    for g in goals:
        reached = "[green]yes[/]" if g.get("reached") else "[red]no[/]"
        t.add_row(_goal_no(g), reached, *_goal_cells(g))
    tot = _map(report.get("totals"))
    reached = f"{_int(tot.get('reached'))}/{_int(tot.get('goals', len(goals)))}"
    t.add_row("all", reached, *_goal_cells(tot), style="bold")
    return t


def _goal_cells(d: Mapping[str, Any]) -> list[str]:
    """The figures of a goal row, or of the totals row (the same keys)."""
    return [
        _num(d.get("transit_length"), ".2f"),
        _num(d.get("push_length"), ".2f"),
        _int(d.get("pushes")),
        _int(d.get("taboo_intrusions")),
        _int(d.get("observations")),
        _int(d.get("replans")),
        _num(d.get("planning_time_s"), ".3f"),
        _int(d.get("steps")),
    ]


def goal_notes(report: Report, prefix: str = "") -> list[str]:
    """Why goals failed and what moved, one line each (``prefix``: a robot's id)."""
    lines = []
    goals = [g for g in _list(report.get("goals")) if isinstance(g, Mapping)]
    for g in goals:
        if not g.get("reached"):
            why = g.get("failure") or "no reason given"
            lines.append(f"{prefix}goal {_goal_no(g)} not reached: {why}")
            cls, diag = g.get("failure_class"), g.get("diagnosis")
            if isinstance(cls, str):  # why, decided after the run (docs/report.md)
                d = diag if isinstance(diag, Mapping) else {}
                msg, who = d.get("message") or "-", d.get("people")
                if isinstance(who, list) and who:
                    msg = f"{msg} (waited for {', '.join(str(h) for h in who)})"
                lines.append(f"{prefix}goal {_goal_no(g)} failure class {cls}: {msg}")
    for g in goals:
        d = g.get("min_human_distance")
        if isinstance(d, int | float):
            lines.append(
                f"{prefix}goal {_goal_no(g)} people: closest {_num(d, '.2f')} m, "
                f"{_int(g.get('personal_space_intrusions'))} personal-space entries "
                f"({_num(g.get('personal_space_time_s'), '.1f')} s), waited "
                f"{_num(g.get('human_wait_s'), '.1f')} s, "
                f"{_int(g.get('pass_requests'))} pass requests"
            )
    for g in goals:
        moved = [m for m in g.get("moved") or [] if isinstance(m, Mapping)]
        if moved:
            text = ", ".join(
                f"{m.get('id')} by {_num(m.get('displacement'), '.2f')} m" for m in moved
            )
            lines.append(f"{prefix}goal {_goal_no(g)} moved {text}")
    return lines


def robot_table(report: Report, title: str) -> Table:
    """One row per robot of a multi-robot report, and an ``all`` row of its totals."""
    t = _table(title)
    for head, right in ROBOT_COLUMNS:
        t.add_column(head, justify="right" if right else "left", no_wrap=True)
    dt = step_time(report)
    for r in _list(report.get("robots")):
        rt = robot_totals(r, dt)
        t.add_row(
            _esc(str(r.get("id", "?"))),
            f"{_int(rt.get('reached'))}/{_int(rt.get('goals'))}",
            _int(rt.get("steps")),
            _wait(rt),
            _int(conflict_total(rt.get("conflicts"))),
            _int(rt.get("evasions")),
            _num(rt.get("evasion_length"), ".2f"),
            _num(rt.get("planning_time_s"), ".3f"),
            _num(rt.get("finish_time_s"), ".1f"),
        )
    tot = multi_totals(report)
    t.add_row(
        "all",
        f"{_int(tot.get('reached'))}/{_int(tot.get('goals'))}",
        _int(tot.get("steps")),
        _wait(tot),
        _int(conflict_total(tot.get("conflicts"))),
        _int(tot.get("evasions")),
        _num(tot.get("evasion_length"), ".2f"),
        _num(tot.get("planning_time_s"), ".3f"),
        _num(tot.get("makespan_s"), ".1f"),
        style="bold",
    )
    return t


def multi_totals(report: Report) -> dict[str, Any]:
    """A multi-robot report's ``totals``, with what is missing summed over its robots."""
    t = dict(_map(report.get("totals")))
    dt = step_time(report)
    robots = [robot_totals(r, dt) for r in _list(report.get("robots")) if isinstance(r, Mapping)]
    t.setdefault("robots", len(robots))
    for key in (
        "goals",
        "reached",
        "steps",
        "evasions",
        "evasion_length",
        "replans",
        "planning_time_s",
        "transit_length",
        "push_length",
        "pushes",
        "wait_steps",
        "wait_time_s",
    ):
        if key not in t and robots and all(key in r for r in robots):
            t[key] = _sum(r[key] for r in robots)
    if "conflicts" not in t and robots and all("conflicts" in r for r in robots):
        merged: dict[str, int] = {}
        for r in robots:
            c = r["conflicts"]
            for k, n in c.items() if isinstance(c, Mapping) else ():
                merged[k] = merged.get(k, 0) + _count(n)
        t["conflicts"] = merged
    return t


def run_totals(report: Report) -> dict[str, Any]:
    """A report's run totals; a one-robot run's with the fleet figures it implies (one
    robot, makespan = sum of times = its simulated time, no waiting, no deadlock), as
    the batch rows have them, so that a one-robot column compares with the others."""
    if is_multi(report):
        return multi_totals(report)
    t = dict(_map(report.get("totals")))
    sim = t.get("sim_time_s")
    if _is_num(sim):
        t.setdefault("robots", 1)
        t.setdefault("makespan_s", sim)
        t.setdefault("sum_of_times_s", sim)
        t.setdefault("wait_time_s", 0.0)
        t.setdefault("deadlocks_found", 0)
        t.setdefault("deadlocks_resolved", 0)
    return t


#: The multi-robot totals: (label, value of a totals dict). Shared by the run's totals
#: table and the compare table.
MULTI_ROWS: tuple[tuple[str, Callable[[Mapping[str, Any]], str]], ...] = (
    ("robots", lambda t: _int(t.get("robots"))),
    ("goals reached", lambda t: f"{_int(t.get('reached'))}/{_int(t.get('goals'))}"),
    ("makespan (s)", lambda t: _num(t.get("makespan_s"), ".1f")),
    ("sum of times (s)", lambda t: _num(t.get("sum_of_times_s"), ".1f")),
    ("waiting (s)", lambda t: _num(t.get("wait_time_s"), ".1f")),
    ("conflicts", lambda t: _int(conflict_total(t.get("conflicts")))),
    (
        "deadlocks found / resolved",
        lambda t: f"{_int(t.get('deadlocks_found'))} / {_int(t.get('deadlocks_resolved'))}",
    ),
    ("evasions", lambda t: _int(t.get("evasions"))),
    ("evasion distance (m)", lambda t: _num(t.get("evasion_length"), ".2f")),
)


def totals_table(report: Report, title: str | None = None) -> Table:
    """The run totals of a multi-robot report, one ``metric value`` line each; conflicts
    broken down by kind on lines of their own."""
    t = _table(title)
    t.add_column("totals", no_wrap=True)
    t.add_column("", justify="right", no_wrap=True)
    tot = multi_totals(report)
    for label, fmt in MULTI_ROWS:
        t.add_row(label, fmt(tot))
        if label == "conflicts":
            for kind, n in conflict_kinds(tot.get("conflicts")):
                t.add_row(f"  {kind}", str(n))
    for label, key, spec in (
        ("transit length (m)", "transit_length", ".2f"),
        ("push length (m)", "push_length", ".2f"),
        ("taboo intrusions", "taboo_intrusions", "d"),
        ("planning time (s)", "planning_time_s", ".3f"),
    ):
        if key in tot:
            t.add_row(label, _num(tot[key], spec) if spec != "d" else _int(tot[key]))
    return t


def compare_table(title: str, names: Sequence[str], reports: Mapping[str, Report]) -> Table:
    """The planners side by side, one column each (run totals of their reports); the
    multi-robot rows when any report has several robots. Headers as given: the caller
    shortens long names (:func:`snamo.cli.common.short_headers`)."""
    table = _table(title)
    table.padding = (0, 1)
    table.add_column("metric", no_wrap=True)
    for h in names:
        table.add_column(_esc(h), justify="right", no_wrap=True)
    reps = list(reports.values())
    totals = [run_totals(r) for r in reps]
    rows: list[tuple[str, Callable[[Mapping[str, Any]], str]]] = [
        ("goals reached", lambda t: f"{_int(t.get('reached'))}/{_int(t.get('goals'))}"),
        ("transit length (m)", lambda t: _num(t.get("transit_length"), ".2f")),
        ("push length (m)", lambda t: _num(t.get("push_length"), ".2f")),
        ("pushes", lambda t: _int(t.get("pushes"))),
        ("failed pushes", lambda t: _int(t.get("failed_pushes"))),
        ("obstacles moved", lambda t: _int(t.get("obstacles_moved"))),
        ("taboo intrusions", lambda t: _int(t.get("taboo_intrusions"))),
        ("taboo area (m²)", lambda t: _num(t.get("taboo_intrusion_area"), ".2f")),
        ("observations", lambda t: _int(t.get("observations"))),
        ("plans / replans", lambda t: f"{_int(t.get('plans'))} / {_int(t.get('replans'))}"),
        ("planning time (s)", lambda t: _num(t.get("planning_time_s"), ".3f")),
        ("steps", lambda t: _int(t.get("steps"))),
    ]
    if any(is_multi(r) for r in reps):
        rows += [row for row in MULTI_ROWS if row[0] != "goals reached"]
        kinds = sorted(
            {k for t in totals for k, _ in conflict_kinds(t.get("conflicts"))},
            key=lambda k: (CONFLICT_KINDS.index(k) if k in CONFLICT_KINDS else 99, k),
        )
        at = [label for label, _ in rows].index("conflicts") + 1
        for i, kind in enumerate(kinds):
            rows.insert(at + i, (f"  {kind}", lambda t, k=kind: _kind_count(t, k)))
    if any(t.get("min_human_distance") is not None for t in totals):  # people (issue 22)
        rows += [
            ("closest to a person (m)", lambda t: _num(t.get("min_human_distance"), ".2f")),
            ("personal-space entries", lambda t: _int(t.get("personal_space_intrusions"))),
            ("in personal space (s)", lambda t: _num(t.get("personal_space_time_s"), ".1f")),
            ("waited for people (s)", lambda t: _num(t.get("human_wait_s"), ".1f")),
            ("pass requests", lambda t: _int(t.get("pass_requests"))),
        ]
    for label, fmt in rows:
        table.add_row(label, *(fmt(t) for t in totals))
    return table


def _kind_count(t: Mapping[str, Any], kind: str) -> str:
    c = t.get("conflicts")
    return _int(c.get(kind, 0)) if isinstance(c, Mapping) else "-"


def compare_reports(
    title: str, names: Sequence[str], reports: Mapping[str, Report]
) -> tuple[Table, list[str]]:
    """:func:`compare_table` with long planner names numbered, and the key lines."""
    from snamo.cli.common import short_headers

    headers, key = short_headers(list(names))
    by_header = {h: reports[p] for h, p in zip(headers, names, strict=True)}
    return compare_table(title, headers, by_header), key


def compare_lines(data: Mapping[str, Any]) -> list[Any]:
    """What a ``compare.json`` dict prints: the planners side by side, the key of
    numbered names, and for multi-robot runs each planner's per-robot table."""
    reports: Mapping[str, Report] = data["planners"]
    sc = data.get("scenario")
    title = " · ".join(str(v) for v in (sc, f"seed {data.get('seed')}") if v is not None)
    table, key = compare_reports(title, list(reports), reports)
    out: list[Any] = [table, *key]
    for p, rep in reports.items():
        if is_multi(rep):
            out.append(robot_table(rep, p))
    return out


# --------------------------------------------------------------------------- printing


def report_lines(report: Report) -> list[Any]:
    """What a run report prints, as renderables and lines: the goal table and notes for
    one robot; for several, the per-robot table, the totals, then each robot's goals."""
    title = _title(report)
    if not is_multi(report):
        return [goal_table(report, title), *GOAL_LEGEND, *goal_notes(report)]
    dt = step_time(report)
    out: list[Any] = [robot_table(report, title), *ROBOT_LEGEND, totals_table(report)]
    for r in _list(report.get("robots")):
        rid = str(r.get("id", "?"))
        out.append(goal_table({"goals": r.get("goals"), "totals": robot_totals(r, dt)}, rid))
        out.extend(goal_notes(r, f"{rid}: "))
    out.append(GOAL_LEGEND[0])
    return out


def _title(report: Report) -> str:
    sc = report.get("scenario")
    name = sc.get("name") if isinstance(sc, Mapping) else sc
    planner = report.get("planner")
    pname = planner.get("name") if isinstance(planner, Mapping) else planner
    if pname is None and is_multi(report):
        names = []
        for r in _list(report.get("robots")):
            p = r.get("planner")
            n = p.get("name") if isinstance(p, Mapping) else p
            if n is not None and n not in names:
                names.append(n)
        pname = "/".join(str(n) for n in names) or None
    parts = [str(p) for p in (name, pname) if p is not None]
    if report.get("seed") is not None:
        parts.append(f"seed {report['seed']}")
    return " · ".join(parts) or "report"


def print_all(items: Sequence[Any]) -> None:
    """Print renderables as they are and strings as plain lines (no markup)."""
    from snamo.cli.common import console, escape

    for item in items:
        if isinstance(item, str):
            console.print(escape(item), highlight=False)
        else:
            console.print(item)


def read_report(path: Path) -> dict[str, Any]:
    """A ``report.json`` or ``compare.json``, read; exit 2 with the reason if it is not."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise BadInput(f"{path}: not a report (not UTF-8 text)") from None
    except json.JSONDecodeError as e:
        raise BadInput(f"{path}: not a report (invalid JSON at line {e.lineno}: {e.msg})") from None
    if not isinstance(data, dict):
        raise BadInput(f"{path}: not a report (expected a JSON object)")
    if "planners" in data:
        planners = data["planners"]
        if (
            not isinstance(planners, dict)
            or not planners
            or not all(isinstance(r, dict) for r in planners.values())
        ):
            raise BadInput(f"{path}: compare.json: 'planners' must map planner names to reports")
        return data
    if not isinstance(data.get("goals"), list) and not is_multi(data):
        raise BadInput(
            f"{path}: not a snamo report (neither 'goals' nor 'robots' is a list; "
            "expected a report.json or compare.json)"
        )
    robots = data.get("robots")
    if is_multi(data) and not all(isinstance(r, dict) for r in robots):
        raise BadInput(f"{path}: 'robots' must be a list of objects (one per robot)")
    return data
