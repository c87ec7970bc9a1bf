"""Benchmark of the numba grid searches: before/after issue 13, pyastar2d, plain Python.

Run ``python benchmarks/bench_search.py [--quick] [--json FILE]``.

* a 400x400 grid, 27 % of its cells blocked at random (seeded), corners free, with
  a path between them (the first seed from 0 that gives one is used);
* the corner-to-corner A* query, and 2000 short queries (start and goal free, 5 to
  20 cells apart in Euclidean distance, and connected: a "no path" query explores a
  whole component, which is a different benchmark);
* a full-grid cost field (Dijkstra) from the centre;
* a "flood": A* from a corner to a free cell outside the corner's component, which
  expands exactly that component (115 639 cells) in snamo and in pyastar2d alike, so
  both expansion rates are exact counts over the same work;
* the kernels before issue 13 (``benchmarks/_kernels_before.py``, frozen) on the same
  queries, interleaved with the current ones, their results checked identical;
* pyastar2d (``pip install -e ".[bench]"``; skipped with a note when it is missing): its
  C call (``pyastar2d.astar.astar`` on a prepared float32 array, without the Python
  wrapper's per-call ``min`` and copy of the grid), 4-connected, on the same queries.
  It solves an easier problem (4 moves) and reports no expansion count: its rate is
  measured on the flood only, where the count is the component's size;
* the one-off compile time (first calls in a fresh process with an empty numba
  cache) and the load-from-cache time (a second fresh process, same cache).

``--quick`` (CI: a few seconds) runs fewer repetitions and short queries and skips the
compile and cache-load measurements (two fresh processes, about ten seconds).

Times are CPU time (``time.process_time``) per call, medians: the machine is shared.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from types import ModuleType

import numpy as np
from rich.console import Console
from rich.table import Table

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import _kernels_before

from reference_search import RefGrid, astar_ref, dijkstra_ref
from snamo.grid import search as search_mod
from snamo.grid.frame import GridFrame
from snamo.grid.search import GridSearch

try:
    import pyastar2d.astar as pyastar_c  # the C extension behind pyastar2d.astar_path
except ImportError:  # the optional `bench` extra
    pyastar_c = None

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
from snamo.grid.kernels import polygon as kernels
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


def per_call(fn: Callable[[], object], reps: int) -> list[float]:
    """CPU time of each of ``reps`` calls."""
    ts = []
    for _ in range(reps):
        t = time.process_time()
        fn()
        ts.append(time.process_time() - t)
    return ts


@contextlib.contextmanager
def kernels(module: ModuleType) -> Iterator[None]:
    """Run :class:`GridSearch` on another copy of the search kernels (same interface)."""
    old = search_mod.kernels
    search_mod.kernels = module
    try:
        yield
    finally:
        search_mod.kernels = old


def flood_goal(occ: np.ndarray, start: tuple[int, int]) -> tuple[tuple[int, int], int]:
    """A free cell outside ``start``'s component, and that component's size."""
    from scipy.ndimage import label

    comp, _ = label(occ == 0)
    own = comp[start[1], start[0]]
    iy, ix = np.argwhere((comp != own) & (occ == 0))[0]
    return (int(ix), int(iy)), int((comp == own).sum())


def interleaved(runs: dict[str, Callable[[], object]], reps: int) -> dict[str, list[float]]:
    """CPU times of each named call, taking turns (the machine's load hits all alike)."""
    out: dict[str, list[float]] = {k: [] for k in runs}
    for _ in range(reps):
        for k, fn in runs.items():
            out[k] += per_call(fn, 1)
    return out


def kernel_comparison(
    occ: np.ndarray,
    queries: list[tuple[tuple[int, int], ...]],
    field_start: tuple[int, int],
    reps: int,
) -> dict[str, object]:
    """Current vs frozen kernels (and pyastar2d) on the long, flood and short queries."""
    frame = GridFrame(0.0, 0.0, RES, N, N)
    start, goal = (0, 0), (N - 1, N - 1)
    fgoal, comp = flood_goal(occ, start)
    new, old = GridSearch(frame), GridSearch(frame)

    def on(gs: GridSearch, mod: ModuleType, fn: Callable[[GridSearch], object]) -> Callable:
        def run() -> object:
            with kernels(mod):
                return fn(gs)

        return run

    cur = search_mod.kernels
    # identical results (paths cell for cell, float64 fields bit for bit), and warm-up
    for q in [(start, goal), (start, fgoal), *queries[:200]]:
        a = on(new, cur, lambda gs, q=q: gs.astar(occ, *q))()
        b = on(old, _kernels_before, lambda gs, q=q: gs.astar(occ, *q))()
        assert a.cost == b.cost and np.array_equal(a.cells, b.cells), q
    fa = on(new, cur, lambda gs: gs.cost_field(occ, field_start, dtype=np.float64))()
    fb = on(old, _kernels_before, lambda gs: gs.cost_field(occ, field_start, dtype=np.float64))()
    assert np.array_equal(fa, fb)
    e0 = new.expansions
    new.astar(occ, start, fgoal)
    assert new.expansions - e0 == comp  # the flood expands the whole component
    e0 = new.expansions
    new.astar(occ, start, goal)
    long_exp = new.expansions - e0

    flat = np.where(occ == 0, 1.0, np.inf).astype(np.float32).reshape(-1)

    def pya(s: tuple[int, int], g: tuple[int, int]) -> Callable[[], object]:
        si, gi = s[1] * N + s[0], g[1] * N + g[0]
        return lambda: pyastar_c.astar(flat, N, N, si, gi, False, 0)

    res: dict[str, object] = {"flood_cells": comp, "long_expansions": long_exp}
    names = ("after", "before") + (("pyastar2d",) if pyastar_c is not None else ())
    for label_, q in (("long", (start, goal)), ("flood", (start, fgoal))):
        runs = {
            "after": on(new, cur, lambda gs, q=q: gs.astar(occ, *q)),
            "before": on(old, _kernels_before, lambda gs, q=q: gs.astar(occ, *q)),
        }
        if pyastar_c is not None:
            runs["pyastar2d"] = pya(*q)
        t = interleaved(runs, reps)
        res[label_] = {k: statistics.median(t[k]) for k in names}
    if pyastar_c is not None:
        assert pya(start, fgoal)() is None and pya(start, goal)() is not None
    # short queries: each timed alone, in turns
    short: dict[str, list[float]] = {k: [] for k in names}
    for q in queries:
        runs = {
            "after": on(new, cur, lambda gs, q=q: gs.astar(occ, *q)),
            "before": on(old, _kernels_before, lambda gs, q=q: gs.astar(occ, *q)),
        }
        if pyastar_c is not None:
            runs["pyastar2d"] = pya(*q)
        for k, v in interleaved(runs, 1).items():
            short[k] += v
    res["short"] = {k: statistics.median(short[k]) for k in names}
    t = interleaved(
        {
            "after": on(new, cur, lambda gs: gs.cost_field(occ, field_start)),
            "before": on(old, _kernels_before, lambda gs: gs.cost_field(occ, field_start)),
        },
        reps,
    )
    res["cost_field"] = {k: statistics.median(t[k]) for k in ("after", "before")}
    rates = {k: comp / res["flood"][k] for k in names}  # type: ignore[index]
    rates["after_long"] = long_exp / res["long"]["after"]  # type: ignore[index]
    rates["before_long"] = long_exp / res["long"]["before"]  # type: ignore[index]
    res["rate_cells_per_s"] = rates
    res["pyastar2d"] = (
        {"available": True, "flood_rate_ratio": rates["after"] / rates["pyastar2d"]}
        if pyastar_c is not None
        else {"available": False, "note": 'not installed: pip install -e ".[bench]"'}
    )
    return res


def first_calls(cache_dir: str) -> dict[str, float]:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    out = subprocess.run(
        [sys.executable, "-c", _FIRST_CALLS], env=env, capture_output=True, text=True, check=True
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def kernel_rows(kc: dict) -> tuple[list[str], list[list[str]]]:
    """Before / after / pyastar2d: the header and rows (time per query, then cells
    expanded per second) of the kernel comparison, for the console and the report."""
    have = kc["pyastar2d"]["available"]
    head = ["query", "before (#13)", "after", "after / before"]
    head += ["pyastar2d (4-conn.)", "snamo / pyastar2d (time)"] if have else []

    def t(v: float) -> str:
        return f"{v * 1e3:.2f} ms" if v >= 1e-3 else f"{v * 1e6:.1f} µs"

    rows = []
    for name, key in (
        ("A* corner to corner", "long"),
        ("A* flood (no path)", "flood"),
        ("A* short (median)", "short"),
        ("cost field (full grid)", "cost_field"),
    ):
        d = kc[key]
        row = [name, t(d["before"]), t(d["after"]), f"{d['after'] / d['before']:.2f}"]
        if have:
            p = d.get("pyastar2d")
            row += [t(p), f"{d['after'] / p:.2f}"] if p else ["-", "-"]
        rows.append(row)
    r = kc["rate_cells_per_s"]
    rate = [
        "cells expanded / s (flood)",
        f"{r['before'] / 1e6:.2f} M",
        f"{r['after'] / 1e6:.2f} M",
        f"{r['after'] / r['before']:.2f}",
    ]
    if have:
        rate += [f"{r['pyastar2d'] / 1e6:.2f} M", f"{kc['pyastar2d']['flood_rate_ratio']:.2f}"]
    rows.append(rate)
    return head, rows


def kernel_table(kc: dict) -> Table:
    """Before / after / pyastar2d: time per query and cells expanded per second."""
    have = kc["pyastar2d"]["available"]
    tab = Table(title="search kernels: CPU time per query (medians), same queries, in turns")
    head, rows = kernel_rows(kc)
    for col in [*head, "notes"]:
        tab.add_column(col, justify="left" if col in ("query", "notes") else "right")
    r = kc["rate_cells_per_s"]
    notes = (
        f"{kc['long_expansions']} expansions (snamo)",
        f"{kc['flood_cells']} cells expanded by both",
        "the short queries above",
        "Dijkstra from the centre",
        "pyastar2d: rate / rate" if have else "",
    )
    for row, note in zip(rows, notes, strict=True):
        tab.add_row(*row, note)
    tab.caption = (
        f"corner to corner: {r['before_long'] / 1e6:.2f} M cells / s before, "
        f"{r['after_long'] / 1e6:.2f} M after. pyastar2d: 4-connected (an easier problem); "
        "snamo: 8-connected, no corner cutting. Target: rate ratio >= 0.5."
    )
    return tab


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
        t = time.process_time()
        gs.astar(occ, s, g)
        t_short.append(time.process_time() - t)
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
        t = time.process_time()
        astar_ref(ref_grid, s, g)
        r_short.append(time.process_time() - t)
    r_field = per_call(lambda: dijkstra_ref(ref_grid, c), 1 if quick else 2)
    kc = kernel_comparison(occ, queries, c, 5 if quick else 21)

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
        "kernels": kc,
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
    console.print(kernel_table(kc))
    if not kc["pyastar2d"]["available"]:
        console.print(f"pyastar2d column skipped: {kc['pyastar2d']['note']}", markup=False)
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
