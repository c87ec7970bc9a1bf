"""Statistics of a results table, per planner: the ``snamo summarize`` numbers and plots.

Definitions (also written into ``summary.json`` under ``definitions``):

* **success rate** = goals reached / goals attempted. The goals of a job that did not
  finish (``error``, ``timeout``, ``crashed``) count as attempted and not reached (their
  number is the scenario's goal count, when known).
* **path cost** of a goal = ``transit_length + push_cost * push_length`` (the planner's
  own cost model, with the job's ``push_cost``). Path cost and push length statistics
  are over *reached* goals of finished jobs, so that partial paths do not mix in.
* **taboo intrusions** of a job: the report's run total (docs/report.md), i.e. the
  obstacles moved by the robot that end the job's last goal inside a taboo zone; summed
  over finished jobs; per job = that sum / finished jobs.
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
from snamo.sim.report import FAILURE_CLASSES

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
    "taboo_intrusions": "per finished job, the obstacles moved by the robot that end its "
    "last goal in a taboo zone (the report's totals); total = sum over finished jobs, "
    "per_job = total / finished jobs",
    "planning_time_s": "per finished job, the sum of its goals' planning time; "
    "percentiles by linear interpolation",
    "placement_cost": "social placement cost (snamo.social, area-weighted, m^2) of the "
    "obstacles moved, at their pose at the end of each goal, over the goals of finished "
    "jobs; total = sum, per_moved = total / obstacles moved",
    "wall_clearance": "distance (m) from each moved obstacle to the nearest wall or fixed "
    "obstacle, same goals; per_moved = mean over the obstacles moved",
    "makespan_s": "per finished job, when its last robot ended its last goal (simulated "
    "seconds; one robot: its goals' simulated time); mean and median over finished jobs",
    "wait_time_s": "per finished job, the time its robots spent waiting for one another, "
    "summed over robots; mean and median",
    "conflicts": "conflicts the robots found (all kinds, counted by the robot that found "
    "them), summed over finished jobs; per_job = total / finished jobs",
    "deadlocks": "deadlocks found and resolved, summed over finished jobs",
    "min_human_distance": "per goal with people, the least surface-to-surface distance "
    "between the robot and a person (m); min = over all those goals, mean = of the goals'",
    "personal_space_intrusions": "entries of the robot into a person's personal space "
    "(snamo.people.proxemics), summed over the goals of finished jobs; per_goal = total / "
    "goals with people",
    "personal_space_time_s": "time in someone's personal space per goal with people, mean",
    "human_wait_s": "time waited because of people per goal with people, mean",
    "pass_requests": "requests to let the robot pass, summed over finished jobs",
    "uncertainty": "per planner and push noise level (issue 23): success rate; taboo ends = "
    "moved obstacles ending a finished job's last goal in a taboo zone, summed over jobs; "
    "foreseeable = of them, those whose last planned placement was within the expected "
    "drift of a zone; time_to_goal_s = simulated seconds per reached goal; slips and "
    "drift re-plans summed over goals",
}


def _per_moved(goal_rows: list[Row], key: str) -> dict[str, float | int | None]:
    """Sum of a per-goal sum over moved obstacles, their count, and the mean per obstacle."""
    total = sum(float(r.get(key) or 0.0) for r in goal_rows)
    moved = sum(int(r.get("obstacles_moved") or 0) for r in goal_rows)
    return {"total": total, "moved": moved, "per_moved": total / moved if moved else None}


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
    # A job's taboo intrusions are its final state: those of its last goal.
    last = [max(j, key=lambda r: r.get("goal_index") or 0) for j in ok]
    taboo = sum(int(r.get("taboo_intrusions") or 0) for r in last)
    taboo_area = sum(float(r.get("taboo_intrusion_area") or 0.0) for r in last)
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
        "failure_classes": _failure_classes(goal_rows),
        "placement_cost": _per_moved(goal_rows, "placement_cost"),
        "wall_clearance": _per_moved(goal_rows, "wall_clearance"),
        **_multi_stats(ok),
        **_people_stats(goal_rows),
    }


def _people_stats(goal_rows: list[Row]) -> dict[str, Any]:
    """The people figures of the goals of finished jobs that had people."""
    with_people = [r for r in goal_rows if (r.get("humans") or 0) > 0]
    dists = [
        float(r["min_human_distance"])
        for r in with_people
        if r.get("min_human_distance") is not None
    ]
    n = len(with_people)
    intr = sum(int(r.get("personal_space_intrusions") or 0) for r in with_people)
    return {
        "humans": sorted({int(r.get("humans") or 0) for r in goal_rows}),
        "min_human_distance": {
            "min": min(dists) if dists else None,
            "mean": float(np.mean(dists)) if dists else None,
        },
        "personal_space_intrusions": {"total": intr, "per_goal": intr / n if n else None},
        "personal_space_time_s": _stat(
            [float(r.get("personal_space_time_s") or 0.0) for r in with_people]
        ),
        "human_wait_s": _stat([float(r.get("human_wait_s") or 0.0) for r in with_people]),
        "pass_requests": sum(int(r.get("pass_requests") or 0) for r in with_people),
    }


def _job_value(job: list[Row], key: str) -> float | None:
    v = job[0].get(key)
    return None if v is None else float(v)


def _multi_stats(ok: list[list[Row]]) -> dict[str, Any]:
    """The several-robot figures of finished jobs (rows without them are left out)."""
    robots = [int(j[0]["robots"]) for j in ok if j[0].get("robots") is not None]
    makespans = [v for v in (_job_value(j, "makespan_s") for j in ok) if v is not None]
    waits = [v for v in (_job_value(j, "wait_time_s") for j in ok) if v is not None]
    conflicts = sum(int(r.get("conflicts") or 0) for j in ok for r in j)
    return {
        "robots": sorted(set(robots)),
        "makespan_s": _stat(makespans),
        "wait_time_s": _stat(waits),
        "conflicts": {"total": conflicts, "per_job": conflicts / len(ok) if ok else None},
        "deadlocks": {
            "found": sum(int(j[0].get("deadlocks_found") or 0) for j in ok),
            "resolved": sum(int(j[0].get("deadlocks_resolved") or 0) for j in ok),
        },
    }


def _failure_classes(goal_rows: list[Row]) -> dict[str, int]:
    """Unreached goals per failure class (``unclassified``: rows without one)."""
    n = Counter(r.get("failure_class") or "unclassified" for r in goal_rows if not r.get("reached"))
    return {c: n[c] for c in (*FAILURE_CLASSES, "unclassified") if n[c]}


def group_label(row: Row) -> str:
    """The summary group of a job: its planner, plus its run settings when not default
    (``snamo +occlusion``, ``snamo {"opening_filter": false}``), plus its robot count
    when it has several (``snamo ×4``: a sweep over robot counts gets a group each), plus
    its people when it has some (``snamo 5 people``: likewise a sweep over people)."""
    label = str(row.get("planner"))
    if (row.get("robots") or 1) > 1:
        label += f" ×{row['robots']}"
    if (row.get("humans") or 0) > 0:
        label += f" {row['humans']} {'person' if row['humans'] == 1 else 'people'}"
    if row.get("occlusion"):
        label += " +occlusion"
    if row.get("executor") not in (None, "", "kinematic"):
        label += f" +{row['executor']}"
    if row.get("diagnose") is False:
        label += " +no-diagnose"
    if row.get("overrides"):
        label += f" {row['overrides']}"
    if row.get("push_noise"):
        label += f" noise={float(row['push_noise']):g}"
    return label


def _group_jobs(rows: Iterable[Row]) -> dict[str, list[list[Row]]]:
    """Jobs by :func:`group_label`, groups and jobs in canonical order."""
    out: dict[str, list[list[Row]]] = {}
    for _, job_rows in iter_jobs(sort_rows(rows)):
        out.setdefault(group_label(job_rows[0]), []).append(job_rows)
    return dict(sorted(out.items(), key=lambda kv: _group_key(kv[0])))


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


def _group_key(label: str) -> tuple[str, int]:
    """Groups sorted by name, a planner's robot counts in numeric order (×2 before ×10)."""
    base, sep, k = label.rpartition(" ×")
    return (base, int(k)) if sep and k.isdigit() else (label, 1)


def summarize(rows: Iterable[Row], source: str | None = None) -> dict[str, Any]:
    """The ``summary.json`` content: per planner statistics and per obstacle count; and,
    when some job ran with noisy pushes, the statistics against the push noise."""
    rows = list(rows)
    grouped = _group_jobs(rows)
    out = {
        "schema": SCHEMA,
        "source": source,
        "jobs": sum(len(j) for j in grouped.values()),
        "definitions": DEFINITIONS,
        "planners": {p: planner_stats(j) for p, j in grouped.items()},
        "by_obstacles": {p: by_obstacles(j) for p, j in grouped.items()},
    }
    unc = by_push_noise(rows)
    if unc:
        out["uncertainty"] = unc
    return out


def _noise_of(row: Row) -> float:
    return float(row.get("push_noise") or 0.0)


def by_push_noise(rows: Iterable[Row]) -> dict[str, list[dict[str, Any]]]:
    """Per planner (its group label without the noise), per push noise level (issue 23):
    success rate, taboo ends (the final state of each finished job, as taboo
    intrusions), how many of them the planner could have foreseen, time to goal (mean
    simulated seconds of reached goals), slips and drift re-plans. Empty when no job
    ran with noisy pushes."""
    rows = list(rows)
    if not any(_noise_of(r) > 0.0 for r in rows):
        return {}
    groups: dict[str, dict[float, list[list[Row]]]] = {}
    for _, job_rows in iter_jobs(sort_rows(rows)):
        first = job_rows[0]
        label = group_label({**first, "push_noise": 0.0})
        groups.setdefault(label, {}).setdefault(_noise_of(first), []).append(job_rows)
    out: dict[str, list[dict[str, Any]]] = {}
    for label in sorted(groups, key=_group_key):
        levels = []
        for noise in sorted(groups[label]):
            jobs = groups[label][noise]
            st = planner_stats(jobs)
            ok = [j for j in jobs if j[0]["status"] == "ok"]
            last = [max(j, key=lambda r: r.get("goal_index") or 0) for j in ok]
            goal_rows = [r for j in ok for r in j]
            times = [float(r["sim_time_s"]) for r in goal_rows if r.get("reached")]
            levels.append(
                {
                    "push_noise": noise,
                    "jobs": st["jobs"],
                    "goals": st["goals"],
                    "reached": st["reached"],
                    "success_rate": st["success_rate"],
                    "taboo_ends": sum(int(r.get("taboo_ends") or 0) for r in last),
                    "jobs_with_taboo_ends": sum(1 for r in last if int(r.get("taboo_ends") or 0)),
                    "taboo_ends_foreseeable": sum(
                        int(r.get("taboo_ends_foreseeable") or 0) for r in last
                    ),
                    "taboo_end_depth_max": max(
                        (float(r.get("taboo_end_depth") or 0.0) for r in last), default=0.0
                    ),
                    "time_to_goal_s": _stat(times),
                    "push_slips": sum(int(r.get("push_slips") or 0) for r in goal_rows),
                    "drift_replans": sum(int(r.get("drift_replans") or 0) for r in goal_rows),
                    "drift_corrections": sum(
                        int(r.get("drift_corrections") or 0) for r in goal_rows
                    ),
                }
            )
        out[label] = levels
    return out


# --------------------------------------------------------------------------- plots

_MARKERS = "osD^vP*X"


def _job_points(jobs: list[list[Row]], x_key: str) -> tuple[list[float], list[float]]:
    xs, ys = [], []
    for j in jobs:
        if j[0]["status"] != "ok" or j[0].get(x_key) is None:
            continue
        t = sum(float(r.get("planning_time_s") or 0.0) for r in j)
        xs.append(float(j[0][x_key]))
        ys.append(max(t, 1e-6))  # on a log axis an instant plan shows at 1 µs
    return xs, ys


def plot_kind(grouped: dict[str, list[list[Row]]], x_key: str) -> str:
    """``lines`` when finished jobs have several values of ``x_key`` (obstacles,
    world_area_m2), else ``bars`` (one value or none: one bar or strip per planner)."""
    xs = {x for jobs in grouped.values() for x in _job_points(jobs, x_key)[0]}
    return "lines" if len(xs) > 1 else "bars"


def _log_worthy(values: Sequence[float]) -> bool:
    """A log axis only for positive values spanning more than a decade."""
    v = [x for x in values if x > 0]
    return len(set(v)) > 1 and len(v) == len(values) and max(v) / min(v) > 10.0


def _one_value(grouped: dict[str, list[list[Row]]], x_key: str, unit: str) -> str:
    xs = sorted({x for jobs in grouped.values() for x in _job_points(jobs, x_key)[0]})
    return f" (every world: {xs[0]:g} {unit})" if xs else ""


def plot_figures(rows: Iterable[Row]) -> dict[str, Any]:
    """The three plots as matplotlib figures, keyed by file name (:data:`PLOTS`).

    The kind follows the data (:func:`plot_kind`): success rate as lines over the
    obstacle count, or one bar per planner when every world has the same count;
    planning time per job as points with a median line over obstacles / world size,
    or a strip per planner with its median when there is one value. An axis is
    logarithmic only when its values span more than a decade; the legend lists only
    what is drawn. Object API with the Agg canvas (no pyplot, no global state).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    grouped = _group_jobs(rows)
    names = list(grouped)
    figs: dict[str, Any] = {}

    def new_figure() -> Any:
        fig = Figure(figsize=(6.4, 4.2), dpi=100, layout="constrained")
        FigureCanvasAgg(fig)
        return fig, fig.add_subplot()

    def finish(fig: Any, ax: Any, name: str, empty: bool, legend_title: str | None) -> None:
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
            ax.legend(title=legend_title)
        ax.grid(True, which="major", alpha=0.3)
        figs[name] = fig

    def planner_axis(ax: Any) -> None:
        ax.set_xticks(range(len(names)), names, rotation=15 if len(names) > 3 else 0)
        ax.set_xlim(-0.6, len(names) - 0.4)
        ax.set_xlabel("planner")

    # success rate vs obstacle count
    fig, ax = new_figure()
    any_point = False
    if plot_kind(grouped, "obstacles") == "lines":
        for i, (planner, jobs) in enumerate(grouped.items()):
            pts = [(d["obstacles"], d["success_rate"]) for d in by_obstacles(jobs)]
            pts = [(x, y) for x, y in pts if y is not None]
            if pts:
                any_point = True
                x, y = zip(*pts, strict=True)
                ax.plot(x, y, marker=_MARKERS[i % len(_MARKERS)], color=f"C{i}", label=planner)
        ax.set_xlabel("obstacles")
        ax.set_title("Success rate vs obstacle count")
        legend = "planner"
    else:
        for i, jobs in enumerate(grouped.values()):
            s = planner_stats(jobs)
            if s["success_rate"] is None:
                continue
            any_point = True
            bars = ax.bar([i], [s["success_rate"]], width=0.6, color=f"C{i}")
            ax.bar_label(bars, [f"{s['reached']}/{s['goals']}"], padding=2)
        planner_axis(ax)
        ax.set_title("Success rate" + _one_value(grouped, "obstacles", "obstacles"))
        legend = None
    ax.set_ylabel("success rate (goals reached / goals)")
    ax.set_ylim(-0.03, 1.1)
    finish(fig, ax, PLOTS[0], not any_point, legend)

    # planning time vs obstacle count, and vs world size
    for name, x_key, xlabel, unit in (
        (PLOTS[1], "obstacles", "obstacles", "obstacles"),
        (PLOTS[2], "world_area_m2", "world size (m²)", "m²"),
    ):
        fig, ax = new_figure()
        points = {p: _job_points(jobs, x_key) for p, jobs in grouped.items()}
        all_x = [x for xs, _ in points.values() for x in xs]
        all_y = [y for _, ys in points.values() for y in ys]
        log_y = _log_worthy(all_y)
        what = xlabel.split(" (")[0]
        if plot_kind(grouped, x_key) == "lines":
            medians_drawn = False
            for i, (planner, (xs, ys)) in enumerate(points.items()):
                if not xs:
                    continue
                m, c = _MARKERS[i % len(_MARKERS)], f"C{i}"
                med: dict[float, list[float]] = {}
                for x, y in zip(xs, ys, strict=True):
                    med.setdefault(x, []).append(y)
                mx = sorted(med)
                ax.scatter(xs, ys, marker=m, color=c, alpha=0.35, s=18)
                my = [float(np.median(med[x])) for x in mx]
                if len(mx) > 1:
                    ax.plot(mx, my, marker=m, color=c, label=f"{planner}: median")
                    medians_drawn = True
                else:
                    ax.plot(mx, my, marker=m, color=c, linestyle="", label=f"{planner}: median")
            if _log_worthy(all_x):
                ax.set_xscale("log")
            ax.set_xlabel(xlabel)
            title = f"Planning time vs {what}" + (" (line: median)" if medians_drawn else "")
        else:
            for i, (_, ys) in enumerate(points.values()):
                if not ys:
                    continue
                order = np.argsort(ys, kind="stable")
                spread = np.linspace(-0.22, 0.22, len(ys)) if len(ys) > 1 else np.zeros(1)
                jitter = np.empty(len(ys))
                jitter[order] = spread  # deterministic: spread by rank
                m = _MARKERS[i % len(_MARKERS)]
                ax.scatter(i + jitter, ys, marker=m, color=f"C{i}", alpha=0.6, s=20, zorder=3)
            meds = [(i, float(np.median(ys))) for i, (_, ys) in enumerate(points.values()) if ys]
            if meds:
                seg_x: list[float] = []
                seg_y: list[float] = []
                for i, m in meds:
                    seg_x += [i - 0.3, i + 0.3, math.nan]
                    seg_y += [m, m, math.nan]
                ax.plot(seg_x, seg_y, color="black", linewidth=1.6, label="median", zorder=2)
            planner_axis(ax)
            title = "Planning time per job" + _one_value(grouped, x_key, unit)
        if log_y:
            ax.set_yscale("log")
        ax.set_ylabel("planning time per job (s" + (", log)" if log_y else ")"))
        ax.set_title(title)
        finish(fig, ax, name, not all_x, None)
    unc = by_push_noise(rows)
    if unc:
        figs[UNCERTAINTY_PLOT] = uncertainty_figure(unc)
    return figs


#: The plot of the statistics against the push noise (only when some job had noise).
UNCERTAINTY_PLOT = "uncertainty_vs_push_noise.png"


def uncertainty_figure(unc: dict[str, list[dict[str, Any]]]) -> Any:
    """Success rate, taboo ends per job and time to goal against the push noise level,
    a line per planner (:func:`by_push_noise`)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11.5, 3.8), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, 3)
    panels = (
        ("success rate", lambda d: d["success_rate"]),
        ("taboo ends per job", lambda d: d["taboo_ends"] / d["jobs"] if d["jobs"] else None),
        ("time to goal (s, mean)", lambda d: d["time_to_goal_s"]["mean"]),
    )
    for ax, (title, value) in zip(axes, panels, strict=True):
        for i, (label, levels) in enumerate(unc.items()):
            pts = [(d["push_noise"], value(d)) for d in levels]
            pts = [(x, y) for x, y in pts if y is not None]
            if pts:
                x, y = zip(*pts, strict=True)
                ax.plot(x, y, marker=_MARKERS[i % len(_MARKERS)], color=f"C{i}", label=label)
        ax.set_xlabel("push noise (scale of the push model)")
        ax.set_title(title)
        ax.grid(True, alpha=0.3)
    axes[0].set_ylim(-0.03, 1.05)
    if axes[0].get_legend_handles_labels()[0]:
        axes[0].legend(title="planner", fontsize="small")
    return fig


def write_plots(rows: Iterable[Row], folder: str | Path) -> list[Path]:
    """Write the three PNG plots of :func:`plot_figures` into ``folder``; returns their paths."""
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, fig in plot_figures(rows).items():
        p = out / name
        fig.savefig(p)
        paths.append(p)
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
        ("placement cost / moved", lambda s: _fmt(
            s.get("placement_cost", {}).get("per_moved"), ".3f")),
        ("wall clearance m / moved", lambda s: _fmt(
            s.get("wall_clearance", {}).get("per_moved"))),
        ("plan time s p50/p90/p99", lambda s: " / ".join(
            _fmt(s["planning_time_s"][k], ".3f") for k in ("p50", "p90", "p99"))),
        ("ok/error/timeout/crashed", lambda s: " / ".join(
            str(s["status"][k]) for k in STATUSES)),
        ("unreached goals by class", lambda s: ", ".join(
            f"{k} {n}" for k, n in s.get("failure_classes", {}).items()) or "-"),
    ]  # fmt: skip
    if any(max(s.get("robots") or [1]) > 1 for s in planners.values()):
        rows += [
            ("robots", lambda s: ", ".join(str(k) for k in s.get("robots") or []) or "-"),
            ("makespan s mean / median", lambda s: "{} / {}".format(
                _fmt(s["makespan_s"]["mean"], ".1f"), _fmt(s["makespan_s"]["median"], ".1f"))),
            ("waiting s mean / median", lambda s: "{} / {}".format(
                _fmt(s["wait_time_s"]["mean"], ".1f"), _fmt(s["wait_time_s"]["median"], ".1f"))),
            ("conflicts total / job", lambda s: "{} / {}".format(
                s["conflicts"]["total"], _fmt(s["conflicts"]["per_job"]))),
            ("deadlocks found / resolved", lambda s: "{} / {}".format(
                s["deadlocks"]["found"], s["deadlocks"]["resolved"])),
        ]  # fmt: skip
    if any(max(s.get("humans") or [0]) > 0 for s in planners.values()):
        rows += [
            ("min human distance m min/mean", lambda s: "{} / {}".format(
                _fmt(s["min_human_distance"]["min"]), _fmt(s["min_human_distance"]["mean"]))),
            ("personal space entries / goal", lambda s: "{} / {}".format(
                s["personal_space_intrusions"]["total"],
                _fmt(s["personal_space_intrusions"]["per_goal"]))),
            ("personal space s mean / median", lambda s: "{} / {}".format(
                _fmt(s["personal_space_time_s"]["mean"], ".1f"),
                _fmt(s["personal_space_time_s"]["median"], ".1f"))),
            ("waiting for people s mean", lambda s: _fmt(s["human_wait_s"]["mean"], ".1f")),
            ("pass requests", lambda s: str(s["pass_requests"])),
        ]  # fmt: skip
    for label, fmt in rows:
        t.add_row(label, *(fmt(s) for s in planners.values()))
    return t


def uncertainty_table(summary: dict[str, Any]) -> Any:
    """The table of :func:`by_push_noise` (None when no job had noisy pushes)."""
    from rich.table import Table

    unc = summary.get("uncertainty")
    if not unc:
        return None
    t = Table(title="Pushes that can go wrong (per push noise)", title_justify="left")
    for c in ("planner", "noise", "success rate", "taboo ends (jobs)", "foreseeable",
              "time to goal s", "slips", "drift re-plans"):  # fmt: skip
        t.add_column(c, justify="left" if c == "planner" else "right")
    for label, levels in unc.items():
        for d in levels:
            r = d["success_rate"]
            t.add_row(
                label,
                f"{d['push_noise']:g}",
                f"{_fmt(r * 100 if r is not None else None, '.1f')}% ({d['reached']}/{d['goals']})",
                f"{d['taboo_ends']} ({d['jobs_with_taboo_ends']})",
                str(d["taboo_ends_foreseeable"]),
                _fmt(d["time_to_goal_s"]["mean"], ".1f"),
                str(d["push_slips"]),
                str(d["drift_replans"]),
            )
    return t


def write_summary(summary: dict[str, Any], path: str | Path) -> Path:
    from snamo.batch.results import write_atomic

    p = Path(path)
    write_atomic(p, json.dumps(summary, indent=2, sort_keys=False) + "\n")
    return p
