"""Benchmark of big unknown buildings: whole runs as obstacles grow (issue 13).

Run ``python benchmarks/bench_scaling.py [--quick] [--json FILE] [--worlds SPEC]
[--planners namo,snamo] [--repeat N]``.

Generated worlds with 10, 30, 70, 200 and 400 obstacles (sizes growing), the
robot knowing only the walls, both planners, each run twice on the same world in
the same process: *before* (``incremental=False``: every planning call from
scratch) and *after* (``incremental=True``: goal cost fields repaired across
calls, push step checks kept while nothing near them changed). Per run: total
planning time (CPU seconds of the process, summed over the ``make_plan`` calls,
and the planner's own wall-clock total ``planning_time_s``), plans and re-plans
by reason, CPU time per re-plan, goals reached, and how many knowledge changes
during execution left the plan valid (re-checked, not re-planned: the
observation did not touch what is left of the plan). ``same`` says whether the
two runs planned the same costs (the plans' costs agree within a millimetre,
call by call).

``--worlds`` takes ``rooms:obstacles:WxH:seed`` items separated by commas (e.g.
``9:70:30x20:3``); ``--quick`` runs two small worlds (seconds); ``--repeat N`` runs
each case N times and keeps the least planning CPU (the runs are deterministic).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

from snamo.scenario.model import Scenario
from snamo.sim import simulator as simmod
from snamo.sim.simulator import SimOptions, Simulation
from snamo.worldgen import generate_world
from snamo.worldgen.generator import parse_size

#: (rooms, obstacles, size, seed): the issue's worlds (70 at seed 3, 200 at seed 0).
WORLDS = [
    (4, 10, "12x10", 0),
    (6, 30, "20x15", 0),
    (9, 70, "30x20", 3),
    (16, 200, "50x40", 0),
    (25, 400, "70x55", 0),
]
WORLDS_QUICK = [(2, 4, "6x6", 0), (4, 10, "12x10", 0)]
MODES = {"before": False, "after": True}


def parse_worlds(spec: str) -> list[tuple[int, int, str, int]]:
    """``"9:70:30x20:3,16:200:50x40:0"`` -> the world list (ValueError if malformed)."""
    out = []
    for item in filter(None, (x.strip() for x in spec.split(","))):
        parts = item.split(":")
        if len(parts) != 4:
            raise ValueError(f"--worlds: {item!r} is not rooms:obstacles:WxH:seed")
        rooms, n, size, seed = parts
        parse_size(size)
        out.append((int(rooms), int(n), size, int(seed)))
    return out


def run_once(s: Scenario, planner: str, incremental: bool) -> dict[str, Any]:
    """One whole run; planning CPU time measured around every ``make_plan`` call."""
    sim = Simulation(s, planner, 0, SimOptions(), incremental=incremental)
    cpu = [0.0]
    costs: list[float] = []
    make_plan = sim.planner.make_plan

    def timed(*args: Any) -> Any:
        c0 = time.process_time()
        plan = make_plan(*args)
        cpu[0] += time.process_time() - c0
        costs.append(plan.cost)
        return plan

    sim.planner.make_plan = timed  # type: ignore[method-assign]
    checks = Counter()
    check = simmod.invalid_reason

    def counted(*args: Any) -> str | None:
        why = check(*args)
        checks["replan" if why is not None else "kept"] += 1
        return why

    simmod.invalid_reason = counted  # the simulator's re-check after a knowledge change
    try:
        res = sim.run()
    finally:
        simmod.invalid_reason = check
    rep = res.report
    reasons: Counter[str] = Counter()
    for g in rep.goals:
        reasons.update(g.replan_reasons)
    replans = sum(g.replans for g in rep.goals)
    fc = getattr(sim.planner, "field_cache", None)
    sc = getattr(sim.planner, "step_cache", None)
    return {
        "planning_cpu_s": cpu[0],
        "planning_time_s": sum(g.planning_time_s for g in rep.goals),
        "plans": sum(g.plans for g in rep.goals),
        "replans": replans,
        "replan_reasons": dict(sorted(reasons.items())),
        "cpu_per_plan_s": cpu[0] / max(1, len(costs)),
        "reached": sum(g.reached for g in rep.goals),
        "goals": len(rep.goals),
        "checks_kept": checks["kept"],
        "checks_replan": checks["replan"],
        "fields": None if fc is None else {"exact": fc.exact, "repaired": fc.repaired,
                                           "computed": fc.misses},
        "step_batches": None if sc is None else {"reused": sc.reused, "checked": sc.checked},
        "costs": costs,
    }  # fmt: skip


def same_costs(a: list[float], b: list[float]) -> bool:
    if len(a) != len(b):
        return False
    return all(
        (math.isinf(x) and math.isinf(y)) or abs(x - y) <= 1e-3 for x, y in zip(a, b, strict=True)
    )


def best_of(s: Scenario, planner: str, incremental: bool, repeat: int) -> dict[str, Any]:
    """``run_once`` ``repeat`` times (runs are deterministic): the least planning CPU."""
    runs = [run_once(s, planner, incremental) for _ in range(max(1, repeat))]
    return min(runs, key=lambda r: r["planning_cpu_s"])


def run(
    quick: bool,
    worlds: list[tuple[int, int, str, int]] | None = None,
    planners: tuple[str, ...] = ("namo", "snamo"),
    repeat: int = 1,
) -> dict[str, Any]:
    worlds = worlds or (WORLDS_QUICK if quick else WORLDS)
    warm = generate_world(2, 4, (6.0, 6.0), 0)
    for inc in MODES.values():  # numba cache load, first-call costs
        run_once(warm, "snamo", inc)
    rows = []
    for rooms, n, size, seed in worlds:
        s = generate_world(rooms, n, parse_size(size), seed)
        cells = 1
        for x in (s.world.bounds[2] - s.world.bounds[0], s.world.bounds[3] - s.world.bounds[1]):
            cells *= math.ceil(x / s.resolution - 1e-9)
        for planner in planners:
            runs = {mode: best_of(s, planner, inc, repeat) for mode, inc in MODES.items()}
            before, after = runs["before"], runs["after"]
            for mode, r in runs.items():
                rows.append({
                    "world": f"{n} obst., {size} m, seed {seed}",
                    "obstacles": n, "size": size, "seed": seed, "rooms": rooms,
                    "grid_cells": cells, "planner": planner, "mode": mode,
                    **{k: v for k, v in r.items() if k != "costs"},
                    "same": same_costs(before["costs"], after["costs"]),
                    "speedup": before["planning_cpu_s"] / max(after["planning_cpu_s"], 1e-9),
                })  # fmt: skip
            print(
                f"  {n:4d} obstacles {planner:6s}: planning CPU {before['planning_cpu_s']:.2f} s"
                f" -> {after['planning_cpu_s']:.2f} s, re-plans {before['replans']} ->"
                f" {after['replans']}, reached {before['reached']} -> {after['reached']}",
                flush=True,
            )
    return {"quick": quick, "repeat": repeat, "rows": rows}


def table(rows: list[dict[str, Any]]) -> Table:
    t = Table(title="Big unknown buildings: before (from scratch) / after (incremental)")
    for c in ("world", "planner", "mode", "plan CPU s", "plan wall s", "re-plans",
              "ms / plan", "reached", "kept", "same"):  # fmt: skip
        t.add_column(c)
    for r in rows:
        t.add_row(
            r["world"], r["planner"], r["mode"], f"{r['planning_cpu_s']:.2f}",
            f"{r['planning_time_s']:.2f}", str(r["replans"]), f"{1e3 * r['cpu_per_plan_s']:.0f}",
            f"{r['reached']}/{r['goals']}", str(r["checks_kept"]), "yes" if r["same"] else "no",
        )  # fmt: skip
    return t


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="two small worlds (seconds)")
    ap.add_argument("--json", type=Path, help="write the figures to this file")
    ap.add_argument("--worlds", help="rooms:obstacles:WxH:seed,... (default: the five worlds)")
    ap.add_argument("--planners", default="namo,snamo", help="comma-separated planner names")
    ap.add_argument("--repeat", type=int, default=1, help="runs per case, least CPU kept")
    args = ap.parse_args(argv)
    try:
        worlds = parse_worlds(args.worlds) if args.worlds else None
    except ValueError as e:
        print(f"bench_scaling.py: {e}", file=sys.stderr)
        return 2
    planners = tuple(p.strip() for p in args.planners.split(",") if p.strip())
    res = run(args.quick, worlds, planners, args.repeat)
    Console().print(table(res["rows"]))
    if args.json:
        args.json.write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
