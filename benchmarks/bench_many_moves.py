"""Plans of many moves (issue 21's evidence): goals reached and failure classes on the
200 generated worlds of the NAMO vs S-NAMO study for ``namo``, ``snamo`` (one move,
the paper), ``stilman`` (Stilman & Kuffner 2005) and many-move S-NAMO
(``snamo:max_moves=0``: as many moves as needed); goals the one-move S-NAMO reached
that a many-move planner lost; then ``stilman`` on namosim's single-robot files
(goals reached, planning time), and whether namosim's own Stilman agent can be run
here for a comparison.

    python benchmarks/bench_many_moves.py [--quick] [--worlds N] [--json FILE] [--dir DIR]

``--worlds N``: worlds per size (4 sizes; default 50, i.e. 200 worlds; ``--quick``: 2
worlds of the study's smallest size); the batch runs on 2 worker processes, one seed.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
import tempfile
import time
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

#: The study's worlds (rooms, obstacles, size), as benchmarks/run_all.py's STUDY.
WORLDS = [(3, 10, "8x8"), (4, 20, "10x10"), (6, 30, "12x12"), (8, 50, "15x15")]
QUICK_WORLDS = [(2, 4, "6x6")]
PLANNERS = ["namo", "snamo", "stilman", "snamo:max_moves=0"]
#: The one-move planner each many-move one must not lose a goal of.
ONE_MOVE = {"stilman": "namo", "snamo:max_moves=0": "snamo"}
#: namosim's single-robot files (tests/data/namosim): those with a goal the robot can
#: start from (robot_starts_in_collision.svg is refused; the importer can repair it).
NAMOSIM_FILES = [
    "1_robot_2_obstacles.svg",
    "1_robot_2_goals.svg",
    "minimal_stilman_2005.svg",
    "minimal_nav_only.svg",
    "obstacle_on_goal.svg",
]


def study(per_size: int, quick: bool, tmp: Path) -> dict[str, Any]:
    from snamo.batch.jobs import expand_jobs
    from snamo.batch.results import load_rows
    from snamo.batch.runner import run_batch
    from snamo.worldgen import generate_files
    from snamo.worldgen.generator import parse_size

    files: list[Path] = []
    for rooms, n, size in QUICK_WORLDS if quick else WORLDS:
        files += generate_files(rooms, n, parse_size(size), 0, tmp / "w", count=per_size)
    files.sort()
    jobs = expand_jobs(files, PLANNERS, [0]).jobs
    t0 = time.perf_counter()
    run_batch(jobs, tmp / "results", workers=2, progress=None)
    wall = time.perf_counter() - t0
    rows = load_rows(tmp / "results")
    by: dict[str, dict[str, Any]] = defaultdict(lambda: defaultdict(list))
    goal: dict[tuple[str, int], dict[str, bool]] = defaultdict(dict)
    for r in rows:
        p = r["planner"]
        if r.get("status") != "ok":
            by[p]["failed_jobs"].append(r["job_key"])
            continue
        by[p]["reached"].append(bool(r["reached"]))
        by[p]["planning"].append(float(r["planning_time_s"] or 0.0))
        by[p]["pushes"].append(int(r["pushes"] or 0))
        if not r["reached"]:
            by[p]["classes"].append(str(r.get("failure_class") or "unclassified"))
        goal[(r["scenario_path"], int(r["goal_index"]))][p] = bool(r["reached"])
    out: dict[str, Any] = {"worlds": len(files), "jobs": len(jobs), "wall_s": wall}
    for p in PLANNERS:
        d = by[p]
        n = len(d["reached"])
        out[p] = {
            "goals": n,
            "reached": sum(d["reached"]),
            "failure_classes": dict(sorted(Counter(d["classes"]).items())),
            "pushes": sum(d["pushes"]),
            "planning_s": sum(d["planning"]),
            "failed_jobs": len(d["failed_jobs"]),
        }
    for many, one in ONE_MOVE.items():
        lost = [k for k, v in goal.items() if v.get(one) and v.get(many) is False]
        out[many]["lost_vs_" + one] = len(lost)
        out[many]["lost_goals"] = [f"{Path(a).name}#{i}" for a, i in lost]
    return out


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
    args = ap.parse_args(argv)
    per = args.worlds or (2 if args.quick else 50)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        folder = args.dir or Path(tmp)
        res = {"study": study(per, args.quick, folder), "namosim": namosim_files()}
    res["wall_s"] = time.perf_counter() - t0
    text = json.dumps(res, indent=2)
    if args.json is not None:
        args.json.write_text(text + "\n")
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
