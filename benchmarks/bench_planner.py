"""Benchmark of one plan: the paper's two-room world and generated worlds.

Run ``python benchmarks/bench_planner.py [--quick] [--json FILE] [--profile]``.

For each world (the embedded two-room experiment; generated worlds with 10, 30,
70 and 200 obstacles, several seeds each) and each planner configuration
(``snamo``, ``namo``, each with and without the opening filter), one plan from
the robot's start to its first goal, with every obstacle known and identified
(the hardest case: every white-listed obstacle is a candidate). Reports the
median planning time, A* calls (searches of any kind, cost fields included)
and obstacles evaluated. ``--profile`` prints where the time goes (cProfile)
for ``snamo`` on the largest world.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import json
import pstats
import statistics
import sys
import time
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

from snamo.importers import load_scenario
from snamo.planners import make_planner
from snamo.scenario.model import Scenario
from snamo.world.knowledge import Knowledge
from snamo.worldgen import generate_world

CONFIGS: dict[str, tuple[str, dict[str, Any]]] = {
    "snamo": ("snamo", {}),
    "snamo, no opening filter": ("snamo", {"opening_filter": False}),
    "namo": ("namo", {}),
    "namo, no opening filter": ("namo", {"opening_filter": False}),
}
#: (rooms, obstacles, size) of the generated worlds.
GENERATED = [
    (4, 10, (10.0, 10.0)),
    (6, 30, (15.0, 15.0)),
    (9, 70, (20.0, 20.0)),
    (16, 200, (40.0, 40.0)),
]


def worlds(
    seeds: int, generated: list[tuple[int, int, tuple[float, float]]] = GENERATED
) -> list[tuple[str, Scenario]]:
    out = [("two-room (paper)", load_scenario(None))]
    for rooms, n, size in generated:
        for seed in range(seeds):
            out.append((f"{n} obstacles", generate_world(rooms, n, size, seed)))
    return out


def plan_once(s: Scenario, planner: str, overrides: dict[str, Any]) -> dict[str, Any]:
    k = Knowledge.seeded(s.world, "everything", s.robot.movable_classes, s.robot.push_only_classes)
    p = make_planner(planner, s, **overrides)
    t0 = time.perf_counter()
    plan = p.make_plan(k, s.robot.start, s.robot.goals[0])
    dt = time.perf_counter() - t0
    return {
        "time_s": dt,
        "astar_calls": plan.stats.astar_calls,
        "obstacles_evaluated": plan.stats.obstacles_evaluated,
        "found": plan.found,
        "moves": plan.obstacle_id is not None,
        "timed_out": plan.timed_out,
        "cells": p.gw.frame.size,  # type: ignore[attr-defined]
    }


def run(quick: bool) -> dict[str, Any]:
    seeds, reps = (1, 1) if quick else (5, 7)
    ws = worlds(seeds, GENERATED[:2] if quick else GENERATED)  # quick: 10 and 30 obstacles
    # warm-up: numba compilation / cache load
    plan_once(ws[0][1], "snamo", {})
    rows: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for label, s in ws:
        for cname, (planner, ov) in CONFIGS.items():
            samples = [plan_once(s, planner, ov) for _ in range(reps)]
            best = dict(samples[0])
            best["time_s"] = statistics.median(x["time_s"] for x in samples)
            rows.setdefault((label, cname), []).append(best)
    out: dict[str, Any] = {"quick": quick, "seeds": seeds, "repetitions": reps, "rows": []}
    for (label, cname), vals in rows.items():
        out["rows"].append(
            {
                "world": label,
                "config": cname,
                "worlds": len(vals),
                "median_time_ms": 1e3 * statistics.median(v["time_s"] for v in vals),
                "max_time_ms": 1e3 * max(v["time_s"] for v in vals),
                "median_astar_calls": statistics.median(v["astar_calls"] for v in vals),
                "median_obstacles_evaluated": statistics.median(
                    v["obstacles_evaluated"] for v in vals
                ),
                "plans_found": sum(v["found"] for v in vals),
                "plans_moving": sum(v["moves"] for v in vals),
                "timed_out": sum(v["timed_out"] for v in vals),
                "grid_cells": statistics.median(v["cells"] for v in vals),
            }
        )
    return out


def profile_largest() -> str:
    rooms, n, size = GENERATED[-1]
    s = generate_world(rooms, n, size, 0)
    plan_once(s, "snamo", {})
    pr = cProfile.Profile()
    pr.enable()
    for _ in range(3):
        plan_once(s, "snamo", {})
    pr.disable()
    buf = io.StringIO()
    pstats.Stats(pr, stream=buf).sort_stats("tottime").print_stats(12)
    return buf.getvalue()


def table(res: dict[str, Any]) -> Table:
    t = Table(title="one plan, start to first goal, everything known (median over worlds)")
    for c in (
        "world",
        "config",
        "worlds",
        "median ms",
        "max ms",
        "A* calls",
        "obst. eval.",
        "found/moving",
    ):
        t.add_column(c, justify="right" if c not in ("world", "config") else "left")
    for r in res["rows"]:
        t.add_row(
            r["world"],
            r["config"],
            str(r["worlds"]),
            f"{r['median_time_ms']:.1f}",
            f"{r['max_time_ms']:.1f}",
            f"{r['median_astar_calls']:.0f}",
            f"{r['median_obstacles_evaluated']:.0f}",
            f"{r['plans_found']}/{r['plans_moving']}",
        )
    return t


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="1 seed, 1 repetition, 2 sizes")
    ap.add_argument("--json", type=Path, help="write the figures to this file")
    ap.add_argument("--profile", action="store_true", help="profile snamo on the largest world")
    args = ap.parse_args(argv)
    res = run(args.quick)
    console = Console()
    console.print(table(res))
    if args.profile:
        res["profile"] = profile_largest()
        console.print(res["profile"])
    if args.json:
        args.json.write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
