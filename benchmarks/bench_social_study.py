"""Social placement on generated worlds: does the map-derived cost avoid what people
marked as taboo, and what does it cost? (issue 11's evidence).

For each generated world, the planners run twice: with the file's taboo zones
*removed* (nothing drawn: only the social cost can avoid doorways) and with them
kept. For every run: goals reached, path length (transit + push), the mean
placement cost of the moved obstacles' final footprints (one layer of the true
static map, the same for every planner: ``snamo.social.world_static_polygons``)
and how many moved obstacles end intersecting the zones the original file marked.

    python benchmarks/bench_social_study.py [--worlds N] [--out docs/social_study.json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from snamo.planners import make_planner
from snamo.sim import run_scenario
from snamo.sim.simulator import SimOptions
from snamo.social import SocialCostLayer, SocialCostParams, world_static_polygons
from snamo.worldgen import generate_files
from snamo.worldgen.generator import parse_size

#: (rooms, obstacles, size) of the generated worlds, as the NAMO vs S-NAMO study.
WORLDS = [(3, 10, "8x8"), (4, 20, "10x10"), (6, 30, "12x12"), (8, 50, "15x15")]
#: (label, planner spec, keep the file's taboo zones)
RUNS = [
    ("namo, no zones", "namo", False),
    ("snamo taboo-only, no zones", "snamo", False),
    ("snamo social_weight=5, no zones", "snamo:social_weight=5", False),
    ("snamo social_weight=20, no zones", "snamo:social_weight=20", False),
    ("snamo taboo-only, zones kept", "snamo", True),
    ("snamo social_weight=5, zones kept", "snamo:social_weight=5", True),
]


def evaluate(path: Path) -> list[dict[str, Any]]:
    from snamo import load_scenario

    original = load_scenario(path)
    zones = [z.polygon for z in original.world.taboo_zones]
    bare = replace(original, world=replace(original.world, taboo_zones=()))
    layer = SocialCostLayer(
        make_planner("namo", original).gw.frame,  # type: ignore[attr-defined]
        SocialCostParams(),
        world_static_polygons(original.world),
    )
    rows = []
    for label, spec, keep in RUNS:
        s = original if keep else bare
        res = run_scenario(s, spec, options=SimOptions(record_trace=False, diagnose=False))
        moved = sorted({m.id for g in res.report.goals for m in g.moved})
        final = [res.truth.obstacles[i].polygon for i in moved]
        costs = layer.placement_cost(np.array(final, dtype=object)) if final else np.zeros(0)
        in_marked = sum(any(p.intersection(z).area > 1e-6 for z in zones) for p in final)
        rows.append(
            {
                "world": original.name,
                "run": label,
                "goals": len(res.report.goals),
                "reached": sum(g.reached for g in res.report.goals),
                "path": sum(g.transit_length + g.push_length for g in res.report.goals),
                "moved": len(final),
                "placement_cost": float(costs.sum()),
                "in_marked_zones": in_marked,
                "planning_s": sum(g.planning_time_s for g in res.report.goals),
            }
        )
    return rows


def summarise(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    out = []
    for label, _, _ in RUNS:
        mine = [r for r in rows if r["run"] == label]
        moved = sum(r["moved"] for r in mine)
        out.append(
            {
                "run": label,
                "goals": sum(r["goals"] for r in mine),
                "reached": sum(r["reached"] for r in mine),
                "moved": moved,
                "mean_placement_cost": sum(r["placement_cost"] for r in mine) / max(1, moved),
                "in_marked_zones": sum(r["in_marked_zones"] for r in mine),
                "mean_path_m": statistics.fmean(r["path"] for r in mine) if mine else 0.0,
                "planning_s": sum(r["planning_s"] for r in mine),
            }
        )
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--worlds", type=int, default=25, help="worlds per size (4 sizes)")
    ap.add_argument("--out", type=Path, default=None, help="JSON file for the results")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        files: list[Path] = []
        for rooms, n, size in WORLDS:
            files += generate_files(rooms, n, parse_size(size), 0, Path(tmp), count=args.worlds)
        rows: list[dict[str, Any]] = []
        for i, f in enumerate(files):
            rows += evaluate(f)
            print(f"{i + 1}/{len(files)} {f.name}", file=sys.stderr, flush=True)
    summary = summarise(rows)
    head = f"{'run':36} {'reached':>9} {'moved':>6} {'mean cost':>9} {'in marked':>9} {'path m':>7}"
    print(head)
    for s in summary:
        print(
            f"{s['run']:36} {s['reached']:>4}/{s['goals']:<4} {s['moved']:>6} "
            f"{s['mean_placement_cost']:>9.3f} {s['in_marked_zones']:>9} {s['mean_path_m']:>7.2f}"
        )
    print(f"{len(files)} worlds in {time.perf_counter() - t0:.0f} s")
    if args.out is not None:
        args.out.write_text(json.dumps({"summary": summary, "rows": rows}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
