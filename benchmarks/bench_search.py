"""Benchmark of the numba grid searches against the plain-Python reference.

Run ``python benchmarks/bench_search.py [--quick] [--json FILE]``.

* a 400x400 grid, 27 % of its cells blocked at random (seeded), corners free, with
  a path between them (the first seed from 0 that gives one is used);
* the corner-to-corner A* query, and 2000 short queries (start and goal free, 5 to
  20 cells apart in Euclidean distance, and connected: a "no path" query explores a
  whole component, which is a different benchmark);
* a full-grid cost field (Dijkstra) from the centre;
* the one-off compile time (first calls in a fresh process with an empty numba
  cache) and the load-from-cache time (a second fresh process, same cache).

``--quick`` (CI: a few seconds) runs fewer repetitions and short queries and skips the
compile and cache-load measurements (two fresh processes, about ten seconds).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.table import Table

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from reference_search import RefGrid, astar_ref, dijkstra_ref
from snamo.grid.frame import GridFrame
from snamo.grid.search import GridSearch

N = 400
DENSITY = 0.27
RES = 0.05

# Run in a fresh interpreter: time the first calls of every kernel.
_FIRST_CALLS = r"""
import json, time
t0 = time.perf_counter()
import numpy as np
from snamo.grid.frame import GridFrame
from snamo.grid.search import GridSearch
from snamo.grid import kernels
t1 = time.perf_counter()
occ = np.zeros((50, 50), np.int16)
gs = GridSearch(GridFrame(0.0, 0.0, 1.0, 50, 50))
gs.astar(occ, (0, 0), (49, 49))
t2 = time.perf_counter()
gs.cost_field(occ, (0, 0))
t3 = time.perf_counter()
sq = np.array([[1.0, 1.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0]])
p = np.array([5.0, 6.0])
kernels.inflated_polygon_mask(sq, 0.0, 0.0, 0.1, 0, 0, 30, 30, 0.3)
kernels.points_polygon_distance(p, p, sq)
kernels.polygon_in_sector_many(p, p, p, sq, 0.0, 9.0, 1.0)
kernels.centring_yaw_many(p, p, sq)
kernels.points_in_polygon(p, p, sq)
t4 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "astar_s": t2 - t1, "cost_field_s": t3 - t2,
                  "geometry_s": t4 - t3, "total_s": t4 - t0}))
"""


def make_grid() -> tuple[np.ndarray, int]:
    """The benchmark grid and its seed: corners free and connected."""
    gs = GridSearch(GridFrame(0.0, 0.0, RES, N, N))
    for seed in range(100):
        occ = (np.random.default_rng(seed).random((N, N)) < DENSITY).astype(np.int16)
        occ[0, 0] = occ[N - 1, N - 1] = 0
        if gs.astar(occ, (0, 0), (N - 1, N - 1)).found:
            return occ, seed
    raise RuntimeError("no seed gives a corner-to-corner path")


def short_queries(occ: np.ndarray, n: int, seed: int) -> list[tuple[tuple[int, int], ...]]:
    """``n`` (start, goal) pairs: free, 5..20 cells apart, in the same component."""
    from scipy.ndimage import label

    comp, _ = label(occ == 0)  # 4-connectivity = 8 without corner cutting
    free = np.argwhere(occ == 0)
    rng = np.random.default_rng(seed)
    out: list[tuple[tuple[int, int], ...]] = []
    while len(out) < n:
        iy, ix = free[rng.integers(len(free))]
        r = rng.uniform(5.0, 20.0)
        a = rng.uniform(0, 2 * math.pi)
        gx, gy = round(ix + r * math.cos(a)), round(iy + r * math.sin(a))
        if not (0 <= gx < N and 0 <= gy < N) or occ[gy, gx] != 0:
            continue
        if not 5.0 <= math.hypot(gx - ix, gy - iy) <= 20.0 or comp[gy, gx] != comp[iy, ix]:
            continue
        out.append(((int(ix), int(iy)), (int(gx), int(gy))))
    return out


def per_call(fn, reps: int) -> list[float]:
    ts = []
    for _ in range(reps):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return ts


def first_calls(cache_dir: str) -> dict[str, float]:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    out = subprocess.run(
        [sys.executable, "-c", _FIRST_CALLS], env=env, capture_output=True, text=True, check=True
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a few seconds: fewer runs, no compile")
    ap.add_argument("--json", type=Path, help="write the figures to this file")
    args = ap.parse_args(argv)
    console = Console()
    quick = args.quick
    n_short = 500 if quick else 2000
    n_short_ref = 100 if quick else 2000
    long_reps, long_reps_ref = (5, 1) if quick else (30, 5)

    cold: dict[str, float] | None = None
    warm: dict[str, float] | None = None
    if not quick:
        with tempfile.TemporaryDirectory(prefix="snamo-numba-cache-") as cache:
            cold = first_calls(cache)
            warm = first_calls(cache)

    occ, seed = make_grid()
    frame = GridFrame(0.0, 0.0, RES, N, N)
    gs = GridSearch(frame)
    ref_grid = RefGrid(occ)
    start, goal = (0, 0), (N - 1, N - 1)
    queries = short_queries(occ, n_short, seed=1)

    # numba: long query
    p = gs.astar(occ, start, goal)
    e0 = gs.expansions
    t_long = per_call(lambda: gs.astar(occ, start, goal), long_reps)
    long_exp = (gs.expansions - e0) // long_reps
    # numba: short queries (each timed alone)
    e0 = gs.expansions
    t_short = []
    for s, g in queries:
        t = time.perf_counter()
        gs.astar(occ, s, g)
        t_short.append(time.perf_counter() - t)
    short_exp = (gs.expansions - e0) / len(queries)
    # numba: cost field from the centre
    c = (N // 2, N // 2)
    while occ[c[1], c[0]]:
        c = (c[0] + 1, c[1])
    gs.cost_field(occ, c)
    t_field = per_call(lambda: gs.cost_field(occ, c), long_reps)

    # reference
    ref_cost, _ = astar_ref(ref_grid, start, goal)
    assert math.isclose(ref_cost * RES, p.cost, abs_tol=1e-9), (ref_cost, p.cost)
    r_long = per_call(lambda: astar_ref(ref_grid, start, goal), long_reps_ref)
    r_short = []
    for s, g in queries[:n_short_ref]:
        t = time.perf_counter()
        astar_ref(ref_grid, s, g)
        r_short.append(time.perf_counter() - t)
    r_field = per_call(lambda: dijkstra_ref(ref_grid, c), 1 if quick else 2)

    med = statistics.median
    res = {
        "grid": {"n": N, "density": DENSITY, "seed": seed, "free": int((occ == 0).sum())},
        "long": {
            "cost_m": p.cost,
            "path_cells": len(p.cells),
            "expansions": long_exp,
            "numba_median_s": med(t_long),
            "ref_median_s": med(r_long),
            "ratio": med(r_long) / med(t_long),
            "reps": [long_reps, long_reps_ref],
        },
        "short": {
            "queries": [len(t_short), len(r_short)],
            "mean_expansions": short_exp,
            "numba_median_s": med(t_short),
            "numba_mean_s": statistics.fmean(t_short),
            "numba_p95_s": float(np.percentile(t_short, 95)),
            "ref_median_s": med(r_short),
            "ratio": med(r_short) / med(t_short),
        },
        "cost_field": {
            "numba_median_s": med(t_field),
            "ref_median_s": med(r_field),
            "ratio": med(r_field) / med(t_field),
        },
        "compile": {"cold": cold, "cached": warm},
        "quick": quick,
    }

    tab = Table(title=f"grid search, {N}x{N}, {DENSITY:.0%} blocked (seed {seed})")
    for col in ("query", "numba", "python ref", "ratio", "notes"):
        tab.add_column(col, justify="left" if col in ("query", "notes") else "right")
    lg, sh, cf = res["long"], res["short"], res["cost_field"]
    tab.add_row(
        "A* corner to corner",
        f"{lg['numba_median_s'] * 1e3:.2f} ms",
        f"{lg['ref_median_s'] * 1e3:.0f} ms",
        f"{lg['ratio']:.0f}x",
        f"{lg['expansions']} expansions, {lg['path_cells']} cells, {lg['cost_m']:.2f} m",
    )
    tab.add_row(
        "A* short (median)",
        f"{sh['numba_median_s'] * 1e6:.1f} µs",
        f"{sh['ref_median_s'] * 1e6:.0f} µs",
        f"{sh['ratio']:.0f}x",
        f"{sh['queries'][0]} / {sh['queries'][1]} queries, mean {sh['mean_expansions']:.0f} "
        f"expansions; numba mean {sh['numba_mean_s'] * 1e6:.1f} µs, "
        f"p95 {sh['numba_p95_s'] * 1e6:.1f} µs",
    )
    tab.add_row(
        "cost field (full grid)",
        f"{cf['numba_median_s'] * 1e3:.2f} ms",
        f"{cf['ref_median_s'] * 1e3:.0f} ms",
        f"{cf['ratio']:.0f}x",
        "Dijkstra from the centre",
    )
    console.print(tab)
    if cold is not None and warm is not None:
        ct = Table(title="numba compilation (fresh processes)")
        for col in ("", "import", "first A*", "first cost field", "first geometry", "total"):
            ct.add_column(col, justify="right")
        for name, d in (("empty cache (compile)", cold), ("from cache", warm)):
            ct.add_row(
                name,
                *(
                    f"{d[k]:.2f} s"
                    for k in ("import_s", "astar_s", "cost_field_s", "geometry_s", "total_s")
                ),
            )
        console.print(ct)
    if args.json:
        args.json.write_text(json.dumps(res, indent=2))
        console.print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
