"""Benchmark of whole runs: the paper's two-room experiment, both goals.

Run ``python benchmarks/bench_sim.py [--quick] [--json FILE]``.

Reports, per planner, the median wall time of the full two-goal run (after
numba compilation), its share spent planning, sensing, checking the safety
invariant and re-checking plan validity, and the time per step of sensing and
of the safety check. Also a few generated worlds (30 obstacles, 15 x 15 m).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

from snamo.importers import load_scenario
from snamo.scenario.model import Scenario
from snamo.sim.simulator import SimOptions, Simulation
from snamo.worldgen import generate_world


def run_once(s: Scenario, planner: str) -> dict[str, Any]:
    sim = Simulation(s, planner, 0, SimOptions())
    t0 = time.perf_counter()
    res = sim.run()
    wall = time.perf_counter() - t0
    tot = res.report.totals()
    steps = max(1, tot["steps"])
    return {
        "wall_s": wall,
        "steps": tot["steps"],
        "reached": tot["reached"],
        "goals": tot["goals"],
        **{f"{k}_s": v for k, v in sim.timings.items()},
        "sensing_us_per_step": 1e6 * sim.timings["sensing"] / (steps + tot["goals"]),
        "safety_us_per_step": 1e6 * sim.timings["safety"] / steps,
    }


def median_of(samples: list[dict[str, Any]]) -> dict[str, Any]:
    return {k: statistics.median(s[k] for s in samples) for k in samples[0]}


def run(quick: bool) -> dict[str, Any]:
    reps = 1 if quick else 9
    two_rooms = load_scenario(None)
    run_once(two_rooms, "snamo")  # warm-up (numba cache load)
    out: dict[str, Any] = {"quick": quick, "repetitions": reps, "rows": []}
    worlds = [("two-room (paper)", two_rooms)]
    worlds += [
        (f"generated 30 obstacles #{i}", generate_world(6, 30, (15.0, 15.0), i))
        for i in range(0 if quick else 3)  # quick: the two-room world only
    ]
    for label, s in worlds:
        for planner in ("namo", "snamo"):
            m = median_of([run_once(s, planner) for _ in range(reps)])
            m.update(world=label, planner=planner)
            out["rows"].append(m)
    return out


def table(res: dict[str, Any]) -> Table:
    t = Table(title="full runs (median)")
    for c in ("world", "planner", "reached", "steps", "wall ms", "planning", "sensing",
              "safety", "validity", "sense µs/step", "safety µs/step"):  # fmt: skip
        t.add_column(c, justify="left" if c in ("world", "planner") else "right")
    for r in res["rows"]:
        w = r["wall_s"]
        t.add_row(
            r["world"],
            r["planner"],
            f"{r['reached']:.0f}/{r['goals']:.0f}",
            f"{r['steps']:.0f}",
            f"{1e3 * w:.1f}",
            *(
                f"{100 * r[k + '_s'] / w:.0f} %"
                for k in ("planning", "sensing", "safety", "validity")
            ),
            f"{r['sensing_us_per_step']:.0f}",
            f"{r['safety_us_per_step']:.0f}",
        )
    return t


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    res = run(args.quick)
    Console().print(table(res))
    if args.json:
        args.json.write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
