"""Benchmark of several robots (issue 12): lock-step speed and planning time against the
number of robots, and the authors' multi-robot scenario files.

Run ``python benchmarks/bench_multi.py [--quick] [--json FILE]``.

1. **Fleets**: the same generated 20 x 20 m world (``generate_world(6, 30, (20, 20),
   seed, robots=K)``: the K-robot world is the same world as the 1-robot one with
   robots ``robot_1..`` added) with K = 1, 2, 4, 8 robots, seeds 0-2, two goals per
   robot, every robot in one :class:`~snamo.sim.multi.MultiSimulation` (also K = 1, so
   that every K runs the same loop). Reported per K (medians over seeds): ticks (one
   tick = every active robot does one step), robot steps, wall time, ticks and robot
   steps per second, planning time (sum over robots), plans, planning time per plan,
   goals reached, conflicts, deadlocks; and the log-log slope of planning time and of
   wall time against K.
2. **The authors' files** (``tests/data/namosim/multi/*.svg``, from Chroma-CITI/namosim):
   each loaded and run to the end; goals reached, ticks, conflicts by kind, deadlocks
   found and resolved, or why it did not load or run.

3. **Generated worlds** (issue 20): ``GENERATED_WORLDS`` worlds per fleet size K = 2, 4,
   8 (``generate_world(*GENERATED, seed, robots=K, goals=1)``, seeds 100..), each run to
   the end: goals reached, deadlocks found and resolved, goals ended with class
   ``deadlock``, makespan and sum of times (simulated seconds), planning time per robot
   (wall seconds, sum over its plans), ticks; totals and medians per K. ``--worlds N``
   sets the number of worlds per K, ``--workers N`` runs them on N processes, ``--runs
   FILE.jsonl`` appends each finished world to FILE and skips those already there.

``--quick`` (seconds, for CI): K = 1, 2 on seed 0, one goal each, 200 steps per goal;
two of the authors' files (``QUICK_FILES``) with the same step limit; one generated
8 x 8 m world of 2 robots.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.table import Table

from snamo.scenario.model import Scenario
from snamo.sim.simulator import SimOptions

ROOT = Path(__file__).resolve().parent.parent
AUTHORS_DIR = ROOT / "tests" / "data" / "namosim" / "multi"
#: The generated world: rooms, obstacles, size (m).
WORLD = (6, 30, (20.0, 20.0))
ROBOTS = (1, 2, 4, 8)
ROBOTS_QUICK = (1, 2)
#: The authors' files run in quick mode.
QUICK_FILES = ("space_conflict.svg", "multi_robot.svg")
SEEDS = (0, 1, 2)
MAX_STEPS = 2000
MAX_STEPS_QUICK = 200
#: The generated multi-robot worlds: rooms, obstacles, size (m); worlds per K; their Ks.
GENERATED = (3, 12, (12.0, 12.0))
GENERATED_QUICK = (2, 4, (8.0, 8.0))
GENERATED_WORLDS = 50
GENERATED_ROBOTS = (2, 4, 8)
GENERATED_SEED0 = 100
#: The parts ``--only`` runs (the names ``benchmarks/run_all.py --only`` takes too).
PARTS = ("fleets", "authors", "generated")


def fleet_world(k: int, seed: int, goals: int) -> Scenario:
    """The generated 20 x 20 m world of ``seed`` with ``k`` robots."""
    from snamo.worldgen import generate_world

    rooms, obstacles, size = WORLD
    return generate_world(rooms, obstacles, size, seed, robots=k, goals=goals)


def _count(d: dict[str, int]) -> int:
    return int(sum(d.values()))


def run_fleet(s: Scenario, seed: int, opts: SimOptions) -> dict[str, Any]:
    """One run of every robot of ``s`` in lock-step: its figures."""
    from snamo.sim.multi import MultiSimulation

    sim = MultiSimulation(s, None, seed, opts)  # constructing it warms the kernels up
    t0 = time.perf_counter()
    res = sim.run()
    wall = time.perf_counter() - t0
    t = res.report.totals()
    planning = float(res.report.timings.get("planning", 0.0))
    return {
        "robots": len(s.robots),
        "seed": seed,
        "wall_s": wall,
        "ticks": int(t["ticks"]),
        "robot_steps": int(t["steps"]),
        "ticks_per_s": t["ticks"] / wall if wall > 0 else math.nan,
        "robot_steps_per_s": t["steps"] / wall if wall > 0 else math.nan,
        "planning_s": planning,
        "plans": int(t["plans"]),
        "planning_ms_per_plan": 1e3 * planning / t["plans"] if t["plans"] else math.nan,
        "planning_share": planning / wall if wall > 0 else math.nan,
        "reached": int(t["reached"]),
        "goals": int(t["goals"]),
        "conflicts": _count(t["conflicts"]),
        "deadlocks_found": int(t["deadlocks_found"]),
        "deadlocks_resolved": int(t["deadlocks_resolved"]),
        "evasions": int(t["evasions"]),
        "wait_steps": int(t["wait_steps"]),
        "makespan_s": float(t["makespan_s"]),
    }


def slope(xs: list[float], ys: list[float]) -> float:
    """Least-squares slope of log(y) against log(x) (NaN with fewer than 2 points)."""
    pts = [(x, y) for x, y in zip(xs, ys, strict=True) if x > 0 and y > 0]
    if len(pts) < 2:
        return math.nan
    lx, ly = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    return float(np.polyfit(lx, ly, 1)[0])


def fleets(quick: bool) -> dict[str, Any]:
    ks = ROBOTS_QUICK if quick else ROBOTS
    seeds = SEEDS[:1] if quick else SEEDS
    goals = 1 if quick else 2
    opts = SimOptions(
        max_steps_per_goal=MAX_STEPS_QUICK if quick else MAX_STEPS,
        diagnose=False,
    )
    runs: list[dict[str, Any]] = []
    for k in ks:
        for seed in seeds:
            row = run_fleet(fleet_world(k, seed, goals), seed, opts)
            runs.append(row)
            print(
                f"  {k} robots, seed {seed}: {row['ticks']} ticks, {row['wall_s']:.2f} s, "
                f"{row['reached']}/{row['goals']} goals",
                flush=True,
            )
    rows = []
    for k in ks:
        mine = [r for r in runs if r["robots"] == k]
        med = {key: statistics.median(r[key] for r in mine) for key in mine[0] if key != "seed"}
        med["robots"] = k
        med["reached"] = sum(r["reached"] for r in mine)
        med["goals"] = sum(r["goals"] for r in mine)
        med["deadlocks_found"] = sum(r["deadlocks_found"] for r in mine)
        med["deadlocks_resolved"] = sum(r["deadlocks_resolved"] for r in mine)
        med["runs"] = len(mine)
        rows.append(med)
    return {
        "world": {"rooms": WORLD[0], "obstacles": WORLD[1], "size": list(WORLD[2])},
        "seeds": list(seeds),
        "goals_per_robot": goals,
        "max_steps_per_goal": opts.max_steps_per_goal,
        "rows": rows,
        "runs": runs,
        "planning_slope": slope([r["robots"] for r in rows], [r["planning_s"] for r in rows]),
        "wall_slope": slope([r["robots"] for r in rows], [r["wall_s"] for r in rows]),
    }


def authors_files(quick: bool, folder: Path = AUTHORS_DIR) -> dict[str, Any]:
    """Every ``*.svg`` of ``folder`` loaded and run (seed 0): its figures, or its error."""
    from snamo.importers import load_scenario
    from snamo.sim import run_scenario

    opts = SimOptions(max_steps_per_goal=MAX_STEPS_QUICK if quick else MAX_STEPS, diagnose=False)
    rows: list[dict[str, Any]] = []
    paths = sorted(folder.glob("*.svg"))
    if quick:  # CI: two small files (tests/test_multi_robot.py runs them all)
        paths = [p for p in paths if p.name in QUICK_FILES]
    for path in paths:
        row: dict[str, Any] = {"file": path.name}
        try:
            s = load_scenario(path)
        except Exception as e:  # a benchmark reports what fails, and goes on
            row["error"] = f"does not load: {_first_line(e)}"
            rows.append(row)
            continue
        t0 = time.perf_counter()
        try:
            res = run_scenario(s, seed=0, options=opts)
        except Exception as e:
            row.update(robots=len(s.robots), error=f"run failed: {_first_line(e)}")
            rows.append(row)
            continue
        row["wall_s"] = time.perf_counter() - t0
        t = res.report.totals()
        runs = res.runs.values() if hasattr(res, "runs") else [res]
        row.update(
            planning_s=sum(float(r.report.timings.get("planning", 0.0)) for r in runs),
            plans=int(t["plans"]),
            robots=len(s.robots),
            planners=sorted({s.planner_of(r).algorithm for r in s.robots}),
            goals=int(t["goals"]),
            reached=int(t["reached"]),
            ticks=int(t.get("ticks", t["steps"])),
            robot_steps=int(t["steps"]),
            conflicts=dict(t.get("conflicts", {})),
            deadlocks_found=int(t.get("deadlocks_found", 0)),
            deadlocks_resolved=int(t.get("deadlocks_resolved", 0)),
            evasions=int(t.get("evasions", 0)),
        )
        rows.append(row)
        print(f"  {path.name}: {row['reached']}/{row['goals']} goals, {row['ticks']} ticks")
    return {"folder": str(folder.relative_to(ROOT)), "max_steps_per_goal": opts.max_steps_per_goal,
            "rows": rows}  # fmt: skip


def generated_world(k: int, seed: int, quick: bool = False) -> dict[str, Any]:
    """One generated world of ``k`` robots (seed = the world's), run to the end: its figures."""
    from snamo.sim.multi import MultiSimulation
    from snamo.worldgen import generate_world

    rooms, obstacles, size = GENERATED_QUICK if quick else GENERATED
    # diagnosed: the failure class of every unreached goal is a figure of this part
    opts = SimOptions(max_steps_per_goal=MAX_STEPS_QUICK if quick else MAX_STEPS, diagnose=True)
    s = generate_world(rooms, obstacles, size, seed, robots=k, goals=1)
    sim = MultiSimulation(s, None, seed, opts)
    res = sim.run()
    t = res.report.totals()
    planning = [float(r.report.timings.get("planning", 0.0)) for r in res.runs.values()]
    failed = [(rid, g) for rid, r in res.runs.items() for g in r.report.goals if not g.reached]
    # the plan calls cut by their time budget: the only part of a run the load can change
    plans = [p.plan for r in res.runs.values() for p in r.trace.plans]
    return {
        "robots": k,
        "seed": seed,
        "goals": int(t["goals"]),
        "reached": int(t["reached"]),
        "deadlock_failures": sum(g.failure_class == "deadlock" for _, g in failed),
        "limit_failures": sum("limit" in (g.failure or "") for _, g in failed),
        "failures": [
            {"robot": rid, "class": g.failure_class, "failure": (g.failure or "")[:200]}
            for rid, g in failed
        ],
        "deadlocks_found": int(t["deadlocks_found"]),
        "deadlocks_resolved": int(t["deadlocks_resolved"]),
        "makespan_s": float(t["makespan_s"]),
        "sum_of_times_s": float(t["sum_of_times_s"]),
        "planning_s_per_robot": statistics.mean(planning),
        "ticks": int(t["ticks"]),
        "wall_s": res.report.wall_time_s,
        "plans": len(plans),
        "timed_out_plans": sum(p.timed_out for p in plans),
    }


def _generated_job(job: tuple[int, int, bool]) -> dict[str, Any]:
    return generated_world(*job)


def generated(
    quick: bool, worlds: int, workers: int = 1, log: Path | None = None
) -> dict[str, Any]:
    """``worlds`` generated worlds per K, each run to the end (seed = the world's), on
    ``workers`` processes (each world is one deterministic run: the figures do not depend
    on the workers, the wall times do, under the machine's load).

    ``log``: a JSON-lines file each finished world is appended to, and read back first:
    the worlds already in it are not run again (a long run stopped half-way goes on from
    where it was; one file per commit)."""
    ks = (2,) if quick else GENERATED_ROBOTS
    n = 1 if quick else worlds
    rooms, obstacles, size = GENERATED_QUICK if quick else GENERATED
    max_steps = MAX_STEPS_QUICK if quick else MAX_STEPS
    jobs = [(k, seed, quick) for k in ks for seed in range(GENERATED_SEED0, GENERATED_SEED0 + n)]
    done: dict[tuple[int, int], dict[str, Any]] = {}
    if log is not None and log.is_file():
        for line in log.read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                done[(r["robots"], r["seed"])] = r
    runs: list[dict[str, Any]] = [done[(k, sd)] for k, sd, _ in jobs if (k, sd) in done]
    jobs = [j for j in jobs if (j[0], j[1]) not in done]
    # seed by seed, the 8-robot world first: the longest jobs start first, and a run
    # stopped early has about as many worlds of every K
    jobs.sort(key=lambda j: (j[1], -j[0]))
    t0 = time.perf_counter()

    def show(r: dict[str, Any]) -> None:
        runs.append(r)
        if log is not None:
            with log.open("a") as f:
                f.write(json.dumps(r) + "\n")
        print(
            f"  generated, {r['robots']} robots, seed {r['seed']}: {r['reached']}/{r['goals']} "
            f"goals, deadlocks {r['deadlocks_resolved']}/{r['deadlocks_found']}, "
            f"{r['wall_s']:.1f} s",
            flush=True,
        )

    if workers > 1 and len(jobs) > 1:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(workers) as pool:
            for r in pool.map(_generated_job, jobs):
                show(r)
    else:
        for job in jobs:
            show(_generated_job(job))
    runs.sort(key=lambda r: (r["robots"], r["seed"]))
    rows = []
    for k in ks:
        mine = [r for r in runs if r["robots"] == k]
        row: dict[str, Any] = {"robots": k, "worlds": len(mine)}
        for key in ("goals", "reached", "deadlock_failures", "limit_failures",
                    "deadlocks_found", "deadlocks_resolved"):  # fmt: skip
            row[key] = sum(r[key] for r in mine)
        for key in ("plans", "timed_out_plans"):  # not in the records of older commits
            row[key] = sum(r.get(key, 0) for r in mine)
        for key in ("makespan_s", "sum_of_times_s", "planning_s_per_robot", "ticks", "wall_s"):
            row[key] = statistics.median(r[key] for r in mine)
        classes: dict[str, int] = {}
        for r in mine:
            for f in r["failures"]:
                classes[f["class"] or "-"] = classes.get(f["class"] or "-", 0) + 1
        row["failure_classes"] = dict(sorted(classes.items()))
        row["max_wall_s"] = max(r["wall_s"] for r in mine)
        row["total_wall_s"] = sum(r["wall_s"] for r in mine)
        rows.append(row)
    return {
        "world": {"rooms": rooms, "obstacles": obstacles, "size": list(size)},
        "seeds": [GENERATED_SEED0, GENERATED_SEED0 + n - 1],
        "goals_per_robot": 1,
        "max_steps_per_goal": max_steps,
        "workers": workers,
        "wall_s": time.perf_counter() - t0,
        "load_average": _load(),
        "rows": rows,
        "runs": runs,
    }


def _load() -> float | None:
    """The machine's 1-minute load average (None where unknown)."""
    try:
        import os

        return float(os.getloadavg()[0])
    except (OSError, AttributeError):
        return None


def _first_line(e: BaseException) -> str:
    text = str(e).strip().splitlines()
    return f"{type(e).__name__}: {text[0] if text else ''}"


def run(
    quick: bool,
    worlds: int = GENERATED_WORLDS,
    only: str | None = None,
    workers: int = 1,
    log: Path | None = None,
) -> dict[str, Any]:
    out: dict[str, Any] = {"quick": quick}
    if only in (None, "fleets"):
        out["fleets"] = fleets(quick)
    if only in (None, "authors"):
        out["authors"] = authors_files(quick)
    if only in (None, "generated"):
        out["generated"] = generated(quick, worlds, workers, log)
    return out


def tables(res: dict[str, Any]) -> list[Table]:
    from report_sections import FLEET_COLUMNS, fleet_cells

    out = []
    if "fleets" in res:
        t = Table(title="several robots, generated 20 x 20 m world (median over seeds)")
        for c in FLEET_COLUMNS:
            t.add_column(c, justify="right")
        for r in res["fleets"]["rows"]:
            t.add_row(*fleet_cells(r))
        out.append(t)
    if "generated" in res:
        g = Table(title="generated multi-robot worlds (totals; medians of the times)")
        cols = ("robots", "worlds", "reached", "deadlocks res./found", "ended deadlock",
                "ended on a limit", "makespan s", "sum of times s", "planning s/robot")  # fmt: skip
        for c in cols:
            g.add_column(c, justify="right")
        for r in res["generated"]["rows"]:
            g.add_row(
                str(r["robots"]),
                str(r["worlds"]),
                f"{r['reached']}/{r['goals']}",
                f"{r['deadlocks_resolved']}/{r['deadlocks_found']}",
                str(r["deadlock_failures"]),
                str(r["limit_failures"]),
                f"{r['makespan_s']:.1f}",
                f"{r['sum_of_times_s']:.1f}",
                f"{r['planning_s_per_robot']:.2f}",
            )
        out.append(g)
    if "authors" not in res:
        return out
    a = Table(title="the authors' multi-robot files")
    for c in ("file", "robots", "reached", "ticks", "conflicts", "deadlocks", "note"):
        a.add_column(c)
    for r in res["authors"]["rows"]:
        if "error" in r:
            a.add_row(r["file"], str(r.get("robots", "-")), "-", "-", "-", "-", r["error"])
            continue
        a.add_row(
            r["file"],
            str(r["robots"]),
            f"{r['reached']}/{r['goals']}",
            str(r["ticks"]),
            str(sum(r["conflicts"].values())),
            f"{r['deadlocks_resolved']}/{r['deadlocks_found']}",
            "",
        )
    return [*out, a]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="seconds: fewer robots, one seed")
    ap.add_argument("--json", type=Path, help="write the figures here")
    ap.add_argument("--worlds", type=int, default=GENERATED_WORLDS,
                    help="generated worlds per fleet size (default %(default)s)")  # fmt: skip
    ap.add_argument("--workers", type=int, default=1,
                    help="processes for the generated worlds (default %(default)s)")  # fmt: skip
    ap.add_argument("--runs", type=Path,
                    help="generated worlds: append each to this JSON-lines file, and skip "
                    "those already in it")  # fmt: skip
    ap.add_argument("--only", choices=PARTS, help="run one part only")
    args = ap.parse_args(argv)
    res = run(args.quick, args.worlds, args.only, max(1, args.workers), args.runs)
    console = Console()
    for t in tables(res):
        console.print(t)
    if args.json:
        args.json.write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
