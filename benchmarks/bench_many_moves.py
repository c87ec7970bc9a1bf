"""Plans of many moves (issue 21's evidence): goals reached and failure classes on the
200 generated worlds of the NAMO vs S-NAMO study for ``namo``, ``snamo`` (one move,
the paper), ``stilman`` (Stilman & Kuffner 2005) and many-move S-NAMO
(``snamo:max_moves=0``: as many moves as needed); goals the one-move S-NAMO reached
that a many-move planner lost; then ``stilman`` on namosim's single-robot files
(goals reached, planning time), and whether namosim's own Stilman agent can be run
here for a comparison.

    python benchmarks/bench_many_moves.py [--quick] [--worlds N] [--json FILE] [--dir DIR]

``--worlds N``: worlds per size (4 sizes; default 50, i.e. 200 worlds; ``--quick``: 2
worlds of the study's smallest size); the batch runs on ``--workers`` processes (2), one
seed. The worlds run in rounds, one world of each size per round, every planner on a
world before the next (so that a run cut short is a fair sample of the four sizes), in
chunks of ``--chunk`` worlds; ``--max-wall S`` starts no chunk after S seconds. With
``--dir DIR`` the results stay there and the same command resumes (the batch skips the
jobs done: a run cut short, or rows reused from an earlier run of the same worlds,
planner and settings); the figures count only the worlds every planner has finished
(``worlds`` of ``worlds_planned``). ``--planners`` chooses the planners (comma list).
The aggregation is the study's (``run_all.study``), plus planning time and lost goals.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))  # run_all (the study's worlds and aggregation)

PLANNERS = ["namo", "snamo", "stilman", "snamo:max_moves=0"]
#: The one-move planner each many-move one must not lose a goal of.
ONE_MOVE = {"stilman": "namo", "snamo:max_moves=0": "snamo"}
#: The classes whose goals the JSON names (the issue-21 target: report_sections).
NAMED_CLASSES = ("needs_more_moves", "no_plan")
#: namosim's single-robot files (tests/data/namosim): those with a goal the robot can
#: start from (robot_starts_in_collision.svg is refused; the importer can repair it).
NAMOSIM_FILES = [
    "1_robot_2_obstacles.svg",
    "1_robot_2_goals.svg",
    "minimal_stilman_2005.svg",
    "minimal_nav_only.svg",
    "obstacle_on_goal.svg",
]


def interleaved(folder: Path, per_size: int, quick: bool) -> list[Path]:
    """The study's worlds (``run_all.STUDY``), one of each size per round."""
    from run_all import STUDY, STUDY_QUICK, generate

    by_size = [generate(folder, per_size, [c]) for c in (STUDY_QUICK if quick else STUDY)]
    return [f for rnd in zip(*by_size, strict=True) for f in rnd]


def study(
    per_size: int,
    quick: bool,
    tmp: Path,
    planners: list[str] | None = None,
    workers: int = 2,
    chunk: int = 4,
    max_wall: float | None = None,
) -> dict[str, Any]:
    from run_all import study as aggregate

    from snamo.batch.jobs import expand_jobs
    from snamo.batch.results import load_rows
    from snamo.batch.runner import run_batch

    planners = planners or PLANNERS
    files = interleaved(tmp / "w", per_size, quick)
    t0 = time.perf_counter()
    for i in range(0, len(files), chunk):
        if max_wall is not None and time.perf_counter() - t0 > max_wall:
            break
        jobs = expand_jobs(files[i : i + chunk], planners, [0]).jobs
        run_batch(jobs, tmp / "results", workers=workers, progress=None)
    wall = time.perf_counter() - t0
    rows = load_rows(tmp / "results") if (tmp / "results").exists() else []
    # Only the worlds every planner finished (a run cut short, or resumed).
    done: dict[str, set[str]] = defaultdict(set)
    for r in rows:
        done[r["scenario_path"]].add(r["planner"])
    complete = {f for f, ps in done.items() if set(planners) <= ps}
    rows = [r for r in rows if r["scenario_path"] in complete and r["planner"] in planners]
    common = aggregate(rows)
    by: dict[str, list[float]] = defaultdict(list)
    undecided: dict[str, int] = defaultdict(int)
    no_plan_after_budget: dict[str, int] = defaultdict(int)
    goal: dict[tuple[str, int], dict[str, bool]] = defaultdict(dict)
    # The goals of the classes the issue-21 target counts, by name (report_sections sets
    # aside those with no plan under the file's rules, docs/many_moves_no_plan.json).
    named: dict[str, dict[str, list[str]]] = defaultdict(lambda: defaultdict(list))
    for r in rows:
        if r.get("status") == "ok":
            by[r["planner"]].append(float(r["planning_time_s"] or 0.0))
            goal[(r["scenario_path"], int(r["goal_index"]))][r["planner"]] = bool(r["reached"])
            if r.get("failure_class") in NAMED_CLASSES:
                name = f"{Path(r['scenario_path']).name}#{int(r['goal_index'])}"
                named[r["planner"]][r["failure_class"]].append(name)
            if r.get("failure_class") == "budget":
                found = _no_plan_in_truth(r.get("diagnosis"))
                if found == "undecided":
                    undecided[r["planner"]] += 1
                elif found == "ended":
                    no_plan_after_budget[r["planner"]] += 1
    sizes: dict[str, int] = defaultdict(int)  # worlds finished per size (8x8, ...)
    for f in complete:
        sizes[Path(f).name.split("-")[3]] += 1
    out: dict[str, Any] = {
        "worlds": len(complete),
        "worlds_by_size": dict(sorted(sizes.items(), key=lambda kv: int(kv[0].split("x")[0]))),
        "worlds_planned": len(files),
        "jobs": len(complete) * len(planners),
        "wall_s": wall,
        "workers": workers,
    }
    for p in planners:
        d = common.get(p) or {"goals": 0, "reached": 0, "failure_classes": {}, "pushes": 0}
        out[p] = {
            **d,
            "planning_s": sum(by[p]),
            "budget_undecided": undecided[p],
            "budget_no_plan": no_plan_after_budget[p],
            "goals_by_class": {c: sorted(named[p][c]) for c in sorted(named[p])},
        }
    for many, one in ONE_MOVE.items():
        if many not in planners or one not in planners:
            continue
        lost = [k for k, v in goal.items() if v.get(one) and v.get(many) is False]
        out[many]["lost_vs_" + one] = len(lost)
        out[many]["lost_goals"] = [f"{Path(a).name}#{i}" for a, i in lost]
    return out


def _no_plan_in_truth(diagnosis: Any) -> str | None:
    """A ``budget`` goal's checks in the true world found no plan: ``"undecided"`` (a
    check ran out of its budget too: none found, none proven impossible) or
    ``"ended"`` (the run's planner ran out of budget, and its search from where the
    robot gave up ended without a plan: as a ``no_plan`` goal); None: a plan exists
    in the truth (the budget alone lost the goal) or the diagnosis is unreadable."""
    if isinstance(diagnosis, str):
        try:
            diagnosis = json.loads(diagnosis)
        except ValueError:
            return None
    if not isinstance(diagnosis, dict) or diagnosis.get("planner_in_truth"):
        return None
    if diagnosis.get("planner_in_truth") is None and not diagnosis.get("timed_out"):
        return None  # the check did not run
    return "undecided" if diagnosis.get("timed_out") else "ended"


def namosim_files() -> dict[str, Any]:
    from snamo.importers import load_any
    from snamo.sim import run_scenario

    rows = []
    for name in NAMOSIM_FILES:
        path = ROOT / "tests" / "data" / "namosim" / name
        s = load_any(path)
        res = run_scenario(s, "stilman")
        goals = res.report.goals
        rows.append(
            {
                "file": name,
                "goals": len(goals),
                "reached": sum(g.reached for g in goals),
                "pushes": sum(g.pushes for g in goals),
                "rotation_deg": sum(g.push_rotation_deg for g in goals),
                "plans": sum(g.plans for g in goals),
                "planning_s": sum(g.planning_time_s for g in goals),
                "first_plan_s": max(g.first_plan_time_s for g in goals) if goals else 0.0,
            }
        )
    return {"rows": rows, "namosim_agent": namosim_agent()}


def namosim_agent() -> dict[str, Any]:
    """Can namosim's Stilman agent run here? (It needs the ``namosim`` package.)"""
    if importlib.util.find_spec("namosim") is None:
        return {
            "available": False,
            "why": "namosim cannot be run here: the package index this machine uses has no "
            "namosim distribution (`pip index versions namosim`: none), and its agents "
            "import its ROS 2 publisher (rclpy) at module level, ROS 2 not being installed; "
            "no timing of namosim's own Stilman agent was made",
        }
    return {"available": True, "why": "namosim is importable; comparison not automated"}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--worlds", type=int, default=None, help="worlds per size (default 50)")
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("--dir", type=Path, default=None, help="keep the worlds and results here")
    ap.add_argument("--planners", default=",".join(PLANNERS), help="comma-separated specs")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--chunk", type=int, default=4, help="worlds per batch")
    ap.add_argument("--max-wall", type=float, default=None, help="no new chunk after S s")
    ap.add_argument("--no-namosim", action="store_true", help="skip namosim's files")
    args = ap.parse_args(argv)
    per = args.worlds or (2 if args.quick else 50)
    planners = [p.strip() for p in args.planners.split(",") if p.strip()]
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        folder = args.dir or Path(tmp)
        st = study(per, args.quick, folder, planners, args.workers, args.chunk, args.max_wall)
        res: dict[str, Any] = {"study": st}
        if not args.no_namosim:
            res["namosim"] = namosim_files()
    res["wall_s"] = time.perf_counter() - t0
    text = json.dumps(res, indent=2)
    if args.json is not None:
        args.json.write_text(text + "\n")
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
