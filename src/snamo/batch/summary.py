"""Statistics of a results table, per planner: the ``snamo summarize`` numbers and plots.

Definitions (also written into ``summary.json`` under ``definitions``):

* **success rate** = goals reached / goals attempted. The goals of a job that did not
  finish (``error``, ``timeout``, ``crashed``) count as attempted and not reached (their
  number is the scenario's goal count, when known).
* **path cost** of a goal = ``transit_length + push_cost * push_length`` (the planner's
  own cost model, with the job's ``push_cost``). Path cost and push length statistics
  are over *reached* goals of finished jobs, so that partial paths do not mix in.
* **taboo intrusions**: the per-goal count of the report (obstacles moved by the robot
  that end a goal inside a taboo zone), summed over the goals of finished jobs, as
  ``snamo run`` totals it; per job = that sum / finished jobs.
* **planning time** of a job = the sum of its goals' ``planning_time_s``; percentiles
  (linear interpolation) over finished jobs.

Rows are sorted (scenario, planner, seed, goal) first, so the numbers do not depend on
the order in which a batch's workers wrote them.
"""

from __future__ import annotations

import json
import math
from collections import Counter
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from snamo.batch.results import STATUSES, Row, iter_jobs

SCHEMA = "snamo-batch-summary/1"
PLOTS = (
    "success_vs_obstacles.png",
    "planning_time_vs_obstacles.png",
    "planning_time_vs_world_size.png",
)
DEFINITIONS = {
    "success_rate": "goals reached / goals attempted; goals of unfinished jobs "
    "(error, timeout, crashed) count as not reached",
    "path_cost": "transit_length + push_cost * push_length, over reached goals",
    "push_length": "metres pushed or pulled per reached goal",
    "taboo_intrusions": "sum over goals of finished jobs of the per-goal count (report "
    "schema); per_job = total / finished jobs",
    "planning_time_s": "per finished job, the sum of its goals' planning time; "
    "percentiles by linear interpolation",
}


def sort_rows(rows: Iterable[Row]) -> list[Row]:
    """Rows in a canonical order: scenario path, planner, seed, goal index."""

    def key(r: Row) -> tuple[Any, ...]:
        gi = r.get("goal_index")
        return (
            r.get("scenario_path") or "",
            r.get("planner") or "",
            r.get("seed") if r.get("seed") is not None else -1,
            gi if gi is not None else -1,
            r.get("job_key") or "",
        )

    return sorted(rows, key=key)


def _stat(values: Sequence[float]) -> dict[str, float | None]:
    if not values:
        return {"mean": None, "median": None}
    a = np.asarray(values, dtype=float)
    return {"mean": float(a.mean()), "median": float(np.median(a))}


def _percentiles(values: Sequence[float]) -> dict[str, float | None]:
    if not values:
        return {"p50": None, "p90": None, "p99": None}
    p = np.percentile(np.asarray(values, dtype=float), [50, 90, 99])
    return {"p50": float(p[0]), "p90": float(p[1]), "p99": float(p[2])}


def _path_cost(r: Row) -> float | None:
    if r.get("path_cost") is not None:
        return float(r["path_cost"])
    if r.get("push_cost") is None or r.get("transit_length") is None:
        return None
    return float(r["transit_length"]) + float(r["push_cost"]) * float(r["push_length"] or 0.0)


def _job_goals(rows: list[Row]) -> int | None:
    """Goals a job attempted: its goal rows when it finished, else the scenario's count."""
    if rows[0]["status"] == "ok":
        return len(rows)
    return rows[0].get("goals")


def planner_stats(jobs: list[list[Row]]) -> dict[str, Any]:
    """The statistics of one planner's jobs (each a list of its rows)."""
    by_status = Counter(j[0]["status"] for j in jobs)
    ok = [j for j in jobs if j[0]["status"] == "ok"]
    goals = 0
    unknown_goals = 0
    for j in jobs:
        n = _job_goals(j)
        if n is None:
            unknown_goals += 1
        else:
            goals += n
    goal_rows = [r for j in ok for r in j]
    reached_rows = [r for r in goal_rows if r.get("reached")]
    reached = len(reached_rows)
    costs = [c for c in map(_path_cost, reached_rows) if c is not None]
    pushes = [float(r["push_length"]) for r in reached_rows if r.get("push_length") is not None]
    taboo = sum(int(r.get("taboo_intrusions") or 0) for r in goal_rows)
    taboo_area = sum(float(r.get("taboo_intrusion_area") or 0.0) for r in goal_rows)
    plan_times = [sum(float(r.get("planning_time_s") or 0.0) for r in j) for j in ok]
    return {
        "jobs": len(jobs),
        "status": {s: by_status.get(s, 0) for s in STATUSES},
        "goals": goals,
        "jobs_with_unknown_goal_count": unknown_goals,
        "reached": reached,
        "success_rate": reached / goals if goals else None,
        "path_cost": _stat(costs),
        "push_length": _stat(pushes),
        "taboo_intrusions": {
            "total": taboo,
            "per_job": taboo / len(ok) if ok else None,
            "area_m2": taboo_area,
        },
        "planning_time_s": _percentiles(plan_times),
        "replans": sum(int(r.get("replans") or 0) for r in goal_rows),
    }


def group_label(row: Row) -> str:
    """The summary group of a job: its planner, plus its run settings when not default
    (``snamo +occlusion``, ``snamo {"opening_filter": false}``)."""
    label = str(row.get("planner"))
    if row.get("occlusion"):
        label += " +occlusion"
    if row.get("overrides"):
        label += f" {row['overrides']}"
    return label


def _group_jobs(rows: Iterable[Row]) -> dict[str, list[list[Row]]]:
    """Jobs by :func:`group_label`, groups and jobs in canonical order."""
    out: dict[str, list[list[Row]]] = {}
    for _, job_rows in iter_jobs(sort_rows(rows)):
        out.setdefault(group_label(job_rows[0]), []).append(job_rows)
    return dict(sorted(out.items()))


def by_obstacles(jobs: list[list[Row]]) -> list[dict[str, Any]]:
    """Success rate and planning time per obstacle count (jobs whose count is known)."""
    groups: dict[int, list[list[Row]]] = {}
    for j in jobs:
        n = j[0].get("obstacles")
        if n is not None:
            groups.setdefault(int(n), []).append(j)
    out = []
    for n in sorted(groups):
        s = planner_stats(groups[n])
        out.append(
            {
                "obstacles": n,
                "jobs": s["jobs"],
                "goals": s["goals"],
                "reached": s["reached"],
                "success_rate": s["success_rate"],
                "planning_time_s": s["planning_time_s"],
            }
        )
    return out


def summarize(rows: Iterable[Row], source: str | None = None) -> dict[str, Any]:
    """The ``summary.json`` content: per planner statistics and per obstacle count."""
    grouped = _group_jobs(rows)
    return {
        "schema": SCHEMA,
        "source": source,
        "jobs": sum(len(j) for j in grouped.values()),
        "definitions": DEFINITIONS,
        "planners": {p: planner_stats(j) for p, j in grouped.items()},
        "by_obstacles": {p: by_obstacles(j) for p, j in grouped.items()},
    }


# --------------------------------------------------------------------------- plots


def _job_points(jobs: list[list[Row]], x_key: str) -> tuple[list[float], list[float]]:
    xs, ys = [], []
    for j in jobs:
        if j[0]["status"] != "ok" or j[0].get(x_key) is None:
            continue
        t = sum(float(r.get("planning_time_s") or 0.0) for r in j)
        xs.append(float(j[0][x_key]))
        ys.append(max(t, 1e-6))  # log axis: an instant plan shows at 1 µs
    return xs, ys


def write_plots(rows: Iterable[Row], folder: str | Path) -> list[Path]:
    """Write the three PNG plots into ``folder``; returns their paths.

    Uses matplotlib's object API with the Agg canvas (no pyplot, no global state).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    grouped = _group_jobs(rows)
    markers = "osD^vP*X"
    paths = []

    def new_figure() -> Any:
        fig = Figure(figsize=(6.4, 4.2), dpi=100, layout="constrained")
        FigureCanvasAgg(fig)
        return fig, fig.add_subplot()

    def finish(fig: Any, ax: Any, name: str, empty: bool) -> None:
        if empty:
            ax.text(
                0.5,
                0.5,
                "no finished job with this information",
                ha="center",
                va="center",
                transform=ax.transAxes,
            )
        elif ax.get_legend_handles_labels()[0]:
            ax.legend(title="planner")
        ax.grid(True, which="major", alpha=0.3)
        p = out / name
        fig.savefig(p)
        paths.append(p)

    # success rate vs obstacle count
    fig, ax = new_figure()
    any_point = False
    for i, (planner, jobs) in enumerate(grouped.items()):
        pts = [(d["obstacles"], d["success_rate"]) for d in by_obstacles(jobs)]
        pts = [(x, y) for x, y in pts if y is not None]
        if pts:
            any_point = True
            x, y = zip(*pts, strict=True)
            ax.plot(x, y, marker=markers[i % len(markers)], label=planner)
    ax.set_xlabel("obstacles")
    ax.set_ylabel("success rate (goals reached / goals)")
    ax.set_ylim(-0.03, 1.03)
    ax.set_title("Success rate vs obstacle count")
    finish(fig, ax, PLOTS[0], not any_point)

    # planning time vs obstacle count, and vs world size
    for name, x_key, xlabel, log_x in (
        (PLOTS[1], "obstacles", "obstacles", False),
        (PLOTS[2], "world_area_m2", "world size (m²)", True),
    ):
        fig, ax = new_figure()
        any_point = False
        for i, (planner, jobs) in enumerate(grouped.items()):
            xs, ys = _job_points(jobs, x_key)
            if not xs:
                continue
            any_point = True
            m = markers[i % len(markers)]
            line = ax.plot([], [], marker=m, label=planner)[0]
            ax.scatter(xs, ys, marker=m, color=line.get_color(), alpha=0.35, s=18)
            med: dict[float, list[float]] = {}
            for x, y in zip(xs, ys, strict=True):
                med.setdefault(x, []).append(y)
            mx = sorted(med)
            line.set_data(mx, [float(np.median(med[x])) for x in mx])
        ax.set_yscale("log")
        if log_x and any_point:
            ax.set_xscale("log")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("planning time per job (s, log)")
        ax.set_title(f"Planning time vs {xlabel.split(' (')[0]} (line: median)")
        finish(fig, ax, name, not any_point)
    return paths


# --------------------------------------------------------------------------- output


def _fmt(v: float | None, spec: str = ".2f") -> str:
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def summary_table(summary: dict[str, Any]) -> Any:
    """The rich table ``snamo summarize`` prints: one column per planner."""
    from rich.table import Table

    planners = summary["planners"]
    t = Table(title="Batch summary", title_justify="left")
    t.add_column("metric")
    for p in planners:
        t.add_column(p, justify="right")

    def rate(s: dict[str, Any]) -> str:
        r = s["success_rate"]
        pct = _fmt(r * 100 if r is not None else None, ".1f")
        return f"{pct}% ({s['reached']}/{s['goals']})"

    rows: list[tuple[str, Any]] = [
        ("jobs", lambda s: str(s["jobs"])),
        ("success rate (goals)", rate),
        ("path cost mean / median", lambda s: "{} / {}".format(
            _fmt(s["path_cost"]["mean"]), _fmt(s["path_cost"]["median"]))),
        ("push m mean / median", lambda s: "{} / {}".format(
            _fmt(s["push_length"]["mean"]), _fmt(s["push_length"]["median"]))),
        ("taboo intrusions total / job", lambda s: "{} / {}".format(
            s["taboo_intrusions"]["total"], _fmt(s["taboo_intrusions"]["per_job"]))),
        ("plan time s p50/p90/p99", lambda s: " / ".join(
            _fmt(s["planning_time_s"][k], ".3f") for k in ("p50", "p90", "p99"))),
        ("ok/error/timeout/crashed", lambda s: " / ".join(
            str(s["status"][k]) for k in STATUSES)),
    ]  # fmt: skip
    for label, fmt in rows:
        t.add_row(label, *(fmt(s) for s in planners.values()))
    return t


def write_summary(summary: dict[str, Any], path: str | Path) -> Path:
    from snamo.batch.results import write_atomic

    p = Path(path)
    write_atomic(p, json.dumps(summary, indent=2, sort_keys=False) + "\n")
    return p
