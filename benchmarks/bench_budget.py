"""Benchmark of the time budget and of the memory per grid cell (issue 14).

Run ``python benchmarks/bench_budget.py [--quick] [--json FILE]``.

Worlds (generated, seeded): 60 x 60 m with 400 obstacles at 0.1 m (360 k cells)
with budgets 0.05, 0.5 and 2 s; 10 x 10 m at 0.002 m (25 M cells) with the
default budget of 10 s (1 s in quick mode); 60 x 60 m with 400 obstacles at
0.012 m (25 M cells, 10 s) in full mode only. Each world runs in a fresh
process (``--case``), so that its memory is its own:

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
  with what the grid itself holds (occupancy counts, entity masks, search buffers).

Times are wall-clock on a shared machine: the figures, not the tests, measure them.
"""

from __future__ import annotations

import argparse
import json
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
    # not in the default cases: a 4 M-cell grid on which whole plans finish in 10 s
    "10x10 m, 0.005 m": (4, 10, (10.0, 10.0), 0, 0.005),
}
SEARCH_DEADLINE_S = 0.2


def cases(quick: bool) -> list[dict[str, Any]]:
    big = 1.0 if quick else 10.0
    out: list[dict[str, Any]] = [
        {"world": "60x60 m, 400 obstacles, 0.1 m", "budgets": [0.05, 0.5, 2.0], "run_budget": 0.5},
        {"world": "10x10 m, 0.002 m", "budgets": [big], "run_budget": None if quick else big},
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
    rooms, n_obs, size, seed, res = WORLDS[case["world"]]
    t = time.perf_counter()
    s = generate_world(rooms, n_obs, size, seed, resolution=res)
    gen_s = time.perf_counter() - t
    k = Knowledge.seeded(s.world, "everything", s.robot.movable_classes, s.robot.push_only_classes)
    out: dict[str, Any] = {"world": case["world"], "generate_s": gen_s, "plans": []}

    # The searches alone, on the planner's grid.
    p = make_planner("snamo", s, time_budget_s=case["budgets"][0])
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

    # Plan calls, each budget with a fresh planner.
    for budget in case["budgets"]:
        p = make_planner("snamo", s, time_budget_s=budget)
        q = s.robot.start
        for goal in s.robot.goals:
            t = time.perf_counter()
            plan = p.make_plan(k, q, goal)
            dt = time.perf_counter() - t
            out["plans"].append(
                {
                    "budget_s": budget,
                    "call_s": dt,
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
            "masks": int(grid.mask_bytes()) if hasattr(grid, "mask_bytes") else None,
            "search": int(p.gw.search.nbytes) if hasattr(p.gw.search, "nbytes") else None,  # type: ignore[attr-defined]
        }
        del p
        gc.collect()
    # A whole run (sense, plan, act to every goal), with the same budget for every plan.
    if case.get("run_budget") is not None:
        from snamo.sim import run_scenario

        b = case["run_budget"]
        t = time.perf_counter()
        result = run_scenario(s, "snamo", time_budget_s=b)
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
    args = ap.parse_args(argv)
    if args.case:
        print(json.dumps(run_case(json.loads(args.case))))
        return 0
    console = Console(width=150)
    results = [run_in_process(c) for c in cases(args.quick)]
    budget_rows = [row for r in results for row in summarise(r)]

    tab = Table(title="time budget: longest plan call (snamo, every obstacle known)")
    cols = ("world", "cells", "budget", "calls", "longest", "margin", "target", "over / flagged")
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
    res = {"quick": args.quick, "budget": budget_rows, "cases": results}
    if args.json:
        args.json.write_text(json.dumps(res, indent=2))
        console.print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
