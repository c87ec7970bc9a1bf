"""Benchmark of the time budget and of the memory per grid cell (issue 14).

Run ``python benchmarks/bench_budget.py [--quick] [--json FILE]``.

Worlds (generated, seeded): 60 x 60 m with 400 obstacles at 0.1 m (360 k cells)
with budgets 0.05, 0.5 and 2 s; 10 x 10 m at 0.004 m (6.25 M cells) with 0.05 and
1 s; 10 x 10 m at 0.002 m (25 M cells) with 0.05 s and the default budget of 10 s
(1 s in quick mode); 60 x 60 m with 400 obstacles at 0.012 m (25 M cells, 10 s) in
full mode only; and the embedded two-room world with 0.0001 s (its first call in a
fresh process, grids built inside the call). Each world runs in a fresh process
(``--case``), so that its memory is its own:

* **searches alone**: a cost field from the robot's cell with a 0.2 s deadline
  (how long it takes to return, on any grid), and one without (how long a whole
  field takes, and how many cells it expands);
* **plan calls**: ``make_planner("snamo", s, time_budget_s=b).make_plan(...)``
  from the start to each goal in turn (every obstacle known and identified, the
  hardest case): the longest call against the budget and its margin (target:
  at most max(50 ms, 5 % of the budget)), how many calls went over the budget
  and how many of those say ``timed_out``;
* **whole runs**: ``run_scenario(s, "snamo", time_budget_s=b)`` (the 0.1 m world
  with 0.5 s in quick mode; every world with its budget in full mode): the
  longest plan, how many went over and how many of those say ``timed_out``;
* **memory**: peak resident memory of the process (everything above) minus its
  idle resident memory (after imports and the kernels' warm-up), per grid cell,
  with what the grid itself holds (occupancy counts, entity masks, search buffers);
* **whole processes** (issue 19): ``snamo run FILE -o TMP`` on namosim's
  ``citi_lab_base.svg`` (``tests/data/namosim``: 2 robots, 28 boxes, a wall of
  18,566 vertices, 450 x 448 cells), its wall time, peak resident memory (the child's
  ``ru_maxrss``) and the parts of ``report.json``'s ``timings_s`` (targets: under
  15 s and 1 GB); three runs, the least wall time kept.

Times are wall-clock on a shared machine: the figures, not the tests, measure them.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

#: name -> (rooms, obstacles, (width, height), seed, resolution)
WORLDS: dict[str, tuple[int, int, tuple[float, float], int, float]] = {
    "60x60 m, 400 obstacles, 0.1 m": (25, 400, (60.0, 60.0), 0, 0.1),
    "10x10 m, 0.002 m": (4, 10, (10.0, 10.0), 0, 0.002),
    "60x60 m, 400 obstacles, 0.012 m": (25, 400, (60.0, 60.0), 0, 0.012),
    "10x10 m, 0.004 m": (4, 10, (10.0, 10.0), 0, 0.004),
    # not in the default cases: a 4 M-cell grid on which whole plans finish in 10 s
    "10x10 m, 0.005 m": (4, 10, (10.0, 10.0), 0, 0.005),
}
#: The embedded two-room world (``load_scenario()``), not generated.
TWO_ROOMS = "two rooms (embedded)"
#: Whole ``snamo run`` processes: (label, scenario file relative to the repository).
PROCESSES = [("citi_lab_base.svg (namosim)", "tests/data/namosim/citi_lab_base.svg")]
ROOT = Path(__file__).resolve().parent.parent
SEARCH_DEADLINE_S = 0.2


def cases(quick: bool) -> list[dict[str, Any]]:
    big = 1.0 if quick else 10.0
    out: list[dict[str, Any]] = [
        {"world": "60x60 m, 400 obstacles, 0.1 m", "budgets": [0.05, 0.5, 2.0], "run_budget": 0.5},
        {"world": "10x10 m, 0.004 m", "budgets": [0.05, 1.0], "run_budget": None},
        {"world": "10x10 m, 0.002 m", "budgets": [0.05, big], "run_budget": None if quick else big},
        {"world": TWO_ROOMS, "budgets": [0.0001], "run_budget": None},
    ]
    if not quick:
        out.append(
            {"world": "60x60 m, 400 obstacles, 0.012 m", "budgets": [10.0], "run_budget": 10.0}
        )
    return out


def target_margin(budget: float) -> float:
    """The issue's target: a plan call returns within budget + max(50 ms, 5 %)."""
    return max(0.05, 0.05 * budget)


# -- one case, in its own process -------------------------------------------------------------


def _status_kb(field: str) -> int | None:
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith(field + ":"):
                return int(line.split()[1])
    except OSError:
        pass
    return None


def _reset_peak() -> bool:
    """Reset the peak resident memory (VmHWM) to the current one (Linux >= 4.0)."""
    try:
        Path("/proc/self/clear_refs").write_text("5")
    except OSError:
        return False
    return True


def _peak_bytes() -> int:
    kb = _status_kb("VmHWM")
    if kb is None:
        kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return kb * 1024


def run_case(case: dict[str, Any]) -> dict[str, Any]:
    import gc

    from snamo.grid.search import GridSearch
    from snamo.planners import make_planner
    from snamo.planners.transit import attach
    from snamo.sim.warmup import warm_up
    from snamo.world.knowledge import Knowledge
    from snamo.worldgen import generate_world

    warm_up()
    gc.collect()
    idle = (_status_kb("VmRSS") or 0) * 1024
    if not _reset_peak():
        idle = _peak_bytes()  # no reset: the peak so far is the idle process's
    t = time.perf_counter()
    if case["world"] == TWO_ROOMS:
        from snamo import load_scenario

        s = load_scenario()
    else:
        rooms, n_obs, size, seed, res = WORLDS[case["world"]]
        s = generate_world(rooms, n_obs, size, seed, resolution=res)
    gen_s = time.perf_counter() - t
    k = Knowledge.seeded(s.world, "everything", s.robot.movable_classes, s.robot.push_only_classes)
    out: dict[str, Any] = {"world": case["world"], "generate_s": gen_s, "plans": []}

    # Plan calls first, each budget with a fresh planner: the first call builds the grid.
    plan_calls(case, s, k, out)
    # The searches alone, on the planner's grid.
    p = make_planner("snamo", s, time_budget_s=case["budgets"][0], expansion_budget=None)
    gw = p.gw  # type: ignore[attr-defined]
    t = time.perf_counter()
    gw.sync(k)
    out["sync_s"] = time.perf_counter() - t
    out["cells"] = cells = gw.frame.size
    cell = attach(gw.grid, *s.robot.start.xy)
    gs: GridSearch = gw.search
    if cell is not None and hasattr(gs, "timed_out"):  # (a GridSearch with deadlines)
        e0 = gs.expansions
        t = time.perf_counter()
        gs.cost_field(gw.grid.occ, cell, deadline=t + SEARCH_DEADLINE_S)
        dt = time.perf_counter() - t
        out["field_deadline"] = {
            "deadline_s": SEARCH_DEADLINE_S,
            "returned_s": dt,
            "timed_out": gs.timed_out,
            "expansions": gs.expansions - e0,
        }
    if cell is not None:
        e0 = gs.expansions
        t = time.perf_counter()
        gs.cost_field(gw.grid.occ, cell)
        out["field_full"] = {"s": time.perf_counter() - t, "expansions": gs.expansions - e0}
    del p, gw, gs
    gc.collect()
    # A whole run (sense, plan, act to every goal), with the same budget for every plan.
    if case.get("run_budget") is not None:
        from snamo.sim import run_scenario

        b = case["run_budget"]
        t = time.perf_counter()
        result = run_scenario(s, "snamo", time_budget_s=b, expansion_budget=None)
        plans = [r.plan for r in result.trace.plans]
        times = [p.stats.planning_time_s for p in plans]
        over = [p for p in plans if p.stats.planning_time_s > b]
        out["run"] = {
            "budget_s": b,
            "wall_s": time.perf_counter() - t,
            "plans": len(plans),
            "longest_s": max(times, default=0.0),
            "over": len(over),
            "over_flagged": sum(bool(p.timed_out) for p in over),
            "timed_out": sum(bool(p.timed_out) for p in plans),
            "reached": result.report.totals()["reached"],
            "goals": len(s.robot.goals),
        }
    peak = _peak_bytes()
    out["memory"] = {
        "idle_bytes": idle,
        "peak_bytes": peak,
        "bytes_per_cell": (peak - idle) / cells,
    }
    return out


def plan_calls(case: dict[str, Any], s: Any, k: Any, out: dict[str, Any]) -> None:
    """``make_plan`` from the start to each goal in turn, each budget with a fresh planner
    (so its first call builds the grid), timed around the whole call."""
    import gc

    from snamo.planners import make_planner

    for budget in case["budgets"]:
        p = make_planner("snamo", s, time_budget_s=budget, expansion_budget=None)
        q = s.robot.start
        for goal in s.robot.goals:
            t, c = time.perf_counter(), time.process_time()
            plan = p.make_plan(k, q, goal)
            dt, cpu = time.perf_counter() - t, time.process_time() - c
            out["plans"].append(
                {
                    "budget_s": budget,
                    "call_s": dt,
                    "cpu_s": cpu,
                    "planning_time_s": plan.stats.planning_time_s,
                    "timed_out": bool(plan.timed_out),
                    "found": plan.found,
                    "astar_calls": plan.stats.astar_calls,
                }
            )
            q = goal
        grid = p.gw.grid  # type: ignore[attr-defined]
        out["grid_bytes"] = {
            "occupancy": int(grid.occ.nbytes),
            "masks": sum(int(grid.mask(i).mask.nbytes) for i in grid.ids()),
            "search": int(p.gw.search.nbytes) if hasattr(p.gw.search, "nbytes") else None,  # type: ignore[attr-defined]
        }
        del p
        gc.collect()


def run_process(label: str, rel: str) -> dict[str, Any]:
    """``snamo run FILE -o TMP -q`` in a child process: its wall time, peak resident
    memory and the parts of its report's ``timings_s``."""
    import tempfile

    snamo = [sys.executable, "-m", "snamo"]
    with tempfile.TemporaryDirectory(prefix="snamo-bench-") as tmp:
        t = time.perf_counter()
        proc = subprocess.Popen([*snamo, "run", str(ROOT / rel), "-o", tmp, "-q"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)  # fmt: skip
        _, err = proc.communicate()
        wall = time.perf_counter() - t
        if proc.returncode != 0:
            raise RuntimeError(f"snamo run {rel} failed: {err.decode()[-2000:]}")
        rep = json.loads((Path(tmp) / "report.json").read_text())
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    peak_kb = usage.ru_maxrss
    totals = rep["totals"]
    return {
        "label": label,
        "file": rel,
        "wall_s": wall,
        "cpu_s": usage.ru_utime + usage.ru_stime,
        "peak_bytes": peak_kb * 1024,
        "report_wall_s": rep["wall_time_s"],
        "timings_s": rep["timings_s"],
        "reached": totals["reached"],
        "goals": totals["goals"],
        "failure_classes": totals.get("failure_classes", {}),
    }


#: Runs of each whole process: the one with the least wall time is kept (a machine shared
#: with other work stretches some runs), every run's wall time and the largest peak noted.
PROCESS_RUNS = 3


def least_of(n: int, label: str, rel: str) -> dict[str, Any]:
    runs = [run_in_process_whole(label, rel) for _ in range(n)]
    best = dict(min(runs, key=lambda r: r["wall_s"]))
    best["walls_s"] = [r["wall_s"] for r in runs]
    best["peak_bytes"] = max(r["peak_bytes"] for r in runs)
    return best


def run_in_process_whole(label: str, rel: str) -> dict[str, Any]:
    """:func:`run_process` from a fresh process (``--process``), so that the peak
    memory of its child is the child's alone."""
    proc = subprocess.run(
        [sys.executable, __file__, "--process", json.dumps([label, rel])],
        capture_output=True,
        text=True,
        check=False,
    )
    if proc.returncode != 0:
        raise RuntimeError(f"process {rel} failed:\n{proc.stderr[-3000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def run_in_process(case: dict[str, Any]) -> dict[str, Any]:
    proc = subprocess.run(
        [sys.executable, __file__, "--case", json.dumps(case)],
        capture_output=True,
        text=True,
        check=False,
    )
    if proc.returncode != 0:
        raise RuntimeError(f"case {case['world']} failed:\n{proc.stderr[-3000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


# -- report ----------------------------------------------------------------------------------


def summarise(r: dict[str, Any]) -> list[dict[str, Any]]:
    rows = []
    for budget in sorted({p["budget_s"] for p in r["plans"]}):
        ps = [p for p in r["plans"] if p["budget_s"] == budget]
        longest = max(p["call_s"] for p in ps)
        longest_cpu = max(p.get("cpu_s", float("nan")) for p in ps)
        over = [p for p in ps if p["call_s"] > budget]
        rows.append(
            {
                "world": r["world"],
                "cells": r["cells"],
                "budget_s": budget,
                "calls": len(ps),
                "longest_s": longest,
                "margin_s": longest - budget,
                "target_margin_s": target_margin(budget),
                "meets_target": longest <= budget + target_margin(budget),
                "longest_cpu_s": longest_cpu,
                "meets_target_cpu": longest_cpu <= budget + target_margin(budget),
                "over": len(over),
                "over_flagged": sum(p["timed_out"] for p in over),
                "timed_out": sum(p["timed_out"] for p in ps),
            }
        )
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="no 0.012 m world, 1 s big budget")
    ap.add_argument("--json", type=Path, help="write the figures to this file")
    ap.add_argument("--case", help=argparse.SUPPRESS)
    ap.add_argument("--process", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.case:
        print(json.dumps(run_case(json.loads(args.case))))
        return 0
    if args.process:
        print(json.dumps(run_process(*json.loads(args.process))))
        return 0
    console = Console(width=150)
    results = [run_in_process(c) for c in cases(args.quick)]
    processes = [least_of(PROCESS_RUNS, label, rel) for label, rel in PROCESSES]
    budget_rows = [row for r in results for row in summarise(r)]

    tab = Table(title="time budget: longest plan call (snamo, every obstacle known)")
    cols = ("world", "cells", "budget", "calls", "longest", "margin", "target", "longest CPU",
            "over / flagged")  # fmt: skip
    for col in cols:
        tab.add_column(col, justify="left" if col == "world" else "right")
    for row in budget_rows:
        tab.add_row(
            row["world"],
            f"{row['cells'] / 1e6:.2f} M",
            f"{row['budget_s']:g} s",
            str(row["calls"]),
            f"{row['longest_s']:.3f} s",
            f"{row['margin_s'] * 1e3:+.0f} ms",
            f"{'ok' if row['meets_target'] else 'MISSED'} "
            f"(<= {row['target_margin_s'] * 1e3:.0f} ms)",
            f"{row['longest_cpu_s']:.3f} s",
            f"{row['over']} / {row['over_flagged']}",
        )
    console.print(tab)

    ms = SEARCH_DEADLINE_S * 1e3
    st = Table(title=f"searches alone: a cost field with a {ms:.0f} ms deadline")
    for col in ("world", "returned after", "timed out", "expansions", "whole field"):
        st.add_column(col, justify="left" if col == "world" else "right")
    for r in results:
        fd, ff = r.get("field_deadline"), r.get("field_full")
        if fd is None or ff is None:
            continue
        st.add_row(
            r["world"],
            f"{fd['returned_s'] * 1e3:.1f} ms",
            "yes" if fd["timed_out"] else "no",
            f"{fd['expansions']:,}",
            f"{ff['s'] * 1e3:.0f} ms, {ff['expansions']:,} expansions",
        )
    console.print(st)

    rt = Table(title="whole runs (snamo, every plan with the same budget)")
    for col in ("world", "budget", "plans", "longest plan", "over / flagged", "reached", "wall"):
        rt.add_column(col, justify="left" if col == "world" else "right")
    for r in results:
        run = r.get("run")
        if run is None:
            continue
        rt.add_row(
            r["world"],
            f"{run['budget_s']:g} s",
            str(run["plans"]),
            f"{run['longest_s']:.3f} s",
            f"{run['over']} / {run['over_flagged']}",
            f"{run['reached']} / {run['goals']}",
            f"{run['wall_s']:.1f} s",
        )
    console.print(rt)

    mt = Table(title="memory: peak resident minus idle process, per grid cell")
    for col in ("world", "cells", "bytes / cell", "peak - idle", "occupancy", "masks", "search"):
        mt.add_column(col, justify="left" if col == "world" else "right")

    def mb(v: float | None) -> str:
        return "-" if v is None else f"{v / 1e6:.0f} MB"

    for r in results:
        m, g = r["memory"], r["grid_bytes"]
        mt.add_row(
            r["world"],
            f"{r['cells'] / 1e6:.2f} M",
            f"{m['bytes_per_cell']:.1f}",
            mb(m["peak_bytes"] - m["idle_bytes"]),
            mb(g["occupancy"]),
            mb(g["masks"]),
            mb(g["search"]),
        )
    console.print(mt)
    pt = Table(title="whole processes: snamo run FILE (targets: under 15 s and 1 GB)")
    for col in (
        "file",
        "wall",
        "CPU",
        "peak memory",
        "report wall",
        "parts of timings_s",
        "reached",
    ):
        pt.add_column(col, justify="left" if col in ("file", "parts of timings_s") else "right")
    for r in processes:
        parts = ", ".join(f"{k} {v:.2f}" for k, v in r["timings_s"].items() if v >= 0.005)
        pt.add_row(
            r["label"],
            f"{r['wall_s']:.1f} s",
            f"{r['cpu_s']:.1f} s",
            f"{r['peak_bytes'] / 1e6:.0f} MB",
            f"{r['report_wall_s']:.1f} s",
            parts,
            f"{r['reached']} / {r['goals']}",
        )
    console.print(pt)
    res = {
        "quick": args.quick,
        "budget": budget_rows,
        "cases": results,
        "processes": processes,
        "load_average": os.getloadavg()[0] if hasattr(os, "getloadavg") else None,
    }
    if args.json:
        args.json.write_text(json.dumps(res, indent=2))
        console.print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
