"""Benchmark of the social occupation cost layer (issue 11).

Run ``python benchmarks/bench_social.py [--quick] [--json FILE]``.

* the layer (clearance, thinning, spur pruning, spreading) on an office map of
  rooms joined by doorways, at 0.05 m: 400 x 400 cells (20 m) and 1000 x 1000
  cells (50 m); the stage times of the 400 x 400 one;
* placement-cost throughput: 5000 translated 0.5 m boxes, through the generic
  path (shapely polygons) and the fast translated path;
* ``wall_clearance`` of the same 5000 boxes.

* ``--agreement N``: the cost inside the taboo zones of N generated worlds per size
  (those of the batch study): doorway zones against carpets placed at random.

``--quick`` (CI: a few seconds) repeats less and skips the 1000 x 1000 grid.
Timings are medians of repetitions after one warm-up call (numba compiled), in
process CPU time (the machine may be shared; wall times of the full layer too).
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import shapely
import shapely.affinity
from shapely.geometry import Polygon, box

from snamo.grid.frame import GridFrame
from snamo.grid.kernels import social as K
from snamo.social import SocialCostLayer

RES = 0.05


def office(size: float, room: float = 5.0, wall: float = 0.2, door: float = 1.0) -> list[Polygon]:
    """Outer walls plus a grid of ``room`` m rooms, each inner wall with a centred door."""
    walls = [
        box(0, 0, size, wall), box(0, size - wall, size, size),
        box(0, 0, wall, size), box(size - wall, 0, size, size),
    ]  # fmt: skip
    k = int(size // room)
    for i in range(1, k):
        c = i * room
        for j in range(k):
            lo, hi = j * room, (j + 1) * room
            mid = (lo + hi) / 2
            walls += [box(c - wall / 2, lo, c + wall / 2, mid - door / 2)]
            walls += [box(c - wall / 2, mid + door / 2, c + wall / 2, hi)]
            walls += [box(lo, c - wall / 2, mid - door / 2, c + wall / 2)]
            walls += [box(mid + door / 2, c - wall / 2, hi, c + wall / 2)]
    return walls


#: "cpu" (process time: what the code costs, also on a shared machine) or "wall".
CLOCK = {"cpu": time.process_time, "wall": time.perf_counter}


def timed(fn, reps: int, clock: str = "cpu") -> float:
    fn()
    tick = CLOCK[clock]
    ts = []
    for _ in range(reps):
        t = tick()
        fn()
        ts.append(tick() - t)
    return statistics.median(ts)


def layer_time(cells: int, reps: int) -> tuple[dict[str, float], SocialCostLayer]:
    """Full computation (cpu and wall), and a no-op update (static map unchanged)."""
    size = cells * RES
    frame = GridFrame.from_bounds((0.0, 0.0, size, size), RES)
    walls = {f"wall:{i}": w for i, w in enumerate(office(size))}
    layer = SocialCostLayer(frame, None, walls)
    full = list(walls.values())
    out = {
        "cpu_s": timed(lambda: layer.update(full), reps),
        "wall_s": timed(lambda: layer.update(full), reps, "wall"),
    }
    layer.update(walls)
    out["noop_update_s"] = timed(lambda: layer.update(walls), reps)
    return out, layer


def blocked_cells(layer: SocialCostLayer, geoms: list) -> np.ndarray:
    """The rasterising stage of the layer alone: the cells its static polygons cover."""
    blocked = np.zeros(layer.frame.shape, dtype=bool)
    for _ in layer.rasterise_all(geoms, blocked):
        pass
    return blocked


def stages(layer: SocialCostLayer, reps: int) -> dict[str, float]:
    geoms = layer._static
    p, res = layer.params, layer.frame.resolution
    out: dict[str, float] = {}
    out["rasterise"] = timed(lambda: blocked_cells(layer, geoms), reps)
    free = np.pad(~blocked_cells(layer, geoms), 1, constant_values=False)
    out["clearance"] = timed(lambda: K.social_edt(free), reps)
    clear = np.where(free, np.maximum(np.sqrt(K.social_edt(free)) - 0.5, 0) * res, 0.0)
    out["thinning"] = timed(lambda: K.social_thin(free), reps)
    raw = K.social_thin(free)
    out["pruning"] = timed(
        lambda: K.social_prune(raw, clear, res, p.spur_ratio, p.spur_length), reps
    )
    skel = K.social_prune(raw, clear, res, p.spur_ratio, p.spur_length)
    seed = np.full(free.shape, np.inf)
    seed[skel] = -np.log(p.skeleton_value(clear[skel]))
    step = -math.log(p.decay) * res / p.decay_length
    out["spreading"] = timed(lambda: K.social_spread(free, seed, step), reps)
    return out


def placements(layer: SocialCostLayer, n: int, reps: int) -> dict[str, float]:
    rng = np.random.default_rng(0)
    size = layer.frame.nx * RES
    base = box(0.0, 0.0, 0.5, 0.5)
    off = rng.uniform(0.5, size - 1.0, size=(n, 2))
    polys = np.array([shapely.affinity.translate(base, dx, dy) for dx, dy in off], dtype=object)
    a = layer.placement_cost(polys)
    b = layer.placement_cost_translated(base, off)
    assert np.allclose(a, b), "fast path disagrees with the generic path"
    t_gen = timed(lambda: layer.placement_cost(polys), reps)
    t_fast = timed(lambda: layer.placement_cost_translated(base, off), reps)
    t_clear = timed(lambda: layer.wall_clearance(polys), reps)
    return {
        "n": n,
        "generic_s": t_gen,
        "translated_s": t_fast,
        "wall_clearance_s": t_clear,
        "generic_per_s": n / t_gen,
        "translated_per_s": n / t_fast,
    }


#: The batch study's generated worlds (benchmarks/run_all.py): rooms, obstacles, size.
STUDY = [(3, 10, "8x8"), (4, 20, "10x10"), (6, 30, "12x12"), (8, 50, "15x15")]


def agreement(per_config: int) -> dict[str, object]:
    """An independent check of the model: the cost inside the taboo zones the generator
    drew (doorways, and carpets placed at random) against free space as a whole.

    Per world and zone kind: mean cell cost inside the zones, and the share of the
    world's free cells that cost less (a percentile: 0.5 = no better than chance).
    """
    from snamo.social.metrics import PlacementMetrics
    from snamo.worldgen.generator import generate_world, parse_size

    rows: dict[str, list[float]] = {"door": [], "carpet": [], "door_pct": [], "carpet_pct": []}
    free_means: list[float] = []
    for rooms, n, size in STUDY:
        for i in range(per_config):
            sc = generate_world(rooms, n, parse_size(size), 0, i)
            layer = PlacementMetrics(sc).layer
            free = np.sort(layer.cost[layer.free])
            free_means.append(float(free.mean()))
            f = layer.frame
            centres = f.cells_to_world(np.argwhere(np.ones(f.shape, bool))[:, ::-1])
            for z in sc.world.taboo_zones:
                kind = "door" if z.id.startswith("door") else "carpet"
                inside = shapely.contains_xy(z.polygon, centres[:, 0], centres[:, 1])
                cells = inside.reshape(f.shape) & layer.free
                if not cells.any():
                    continue
                m = float(layer.cost[cells].mean())
                rows[kind].append(m)
                rows[kind + "_pct"].append(float(np.searchsorted(free, m) / free.size))
    out: dict[str, object] = {"worlds": len(free_means), "free_mean": statistics.mean(free_means)}
    for k, v in rows.items():
        out[k] = {"n": len(v), "mean": statistics.mean(v) if v else None}
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json", type=Path)
    ap.add_argument(
        "--agreement", type=int, default=0, metavar="N",
        help="also measure the cost in the taboo zones of N generated worlds per size",
    )  # fmt: skip
    args = ap.parse_args(argv)
    reps = 3 if args.quick else 15
    result: dict[str, object] = {}
    t400, layer = layer_time(400, reps)
    result["layer_400"] = t400
    result["stages_400_cpu_s"] = stages(layer, reps)
    if not args.quick:
        result["layer_1000"] = layer_time(1000, max(3, reps // 3))[0]
    result["placements"] = placements(layer, 5000, reps)
    for name in ("layer_400", "layer_1000"):
        if name in result:
            t = result[name]
            print(
                f"{name}: {t['cpu_s'] * 1e3:.1f} ms cpu, {t['wall_s'] * 1e3:.1f} ms wall, "  # type: ignore[index]
                f"no-op update {t['noop_update_s'] * 1e6:.0f} us (target 400x400: 50 ms)"  # type: ignore[index]
            )
    for k, v in result["stages_400_cpu_s"].items():  # type: ignore[union-attr]
        print(f"  {k:10s} {v * 1e3:6.1f} ms cpu")
    pl = result["placements"]
    print(
        f"placement cost, {pl['n']} boxes: generic {pl['generic_s'] * 1e3:.2f} ms, "  # type: ignore[index]
        f"translated {pl['translated_s'] * 1e3:.2f} ms, "  # type: ignore[index]
        f"wall_clearance {pl['wall_clearance_s'] * 1e3:.2f} ms"  # type: ignore[index]
    )
    if args.agreement:
        ag = agreement(args.agreement)
        result["agreement"] = ag
        print(
            f"taboo agreement, {ag['worlds']} generated worlds: mean cost of free space "
            f"{ag['free_mean']:.3f}; door zones {ag['door']['mean']:.3f} "  # type: ignore[index]
            f"(percentile {ag['door_pct']['mean']:.2f}, n={ag['door']['n']}); "  # type: ignore[index]
            f"carpets {ag['carpet']['mean']:.3f} "  # type: ignore[index]
            f"(percentile {ag['carpet_pct']['mean']:.2f}, n={ag['carpet']['n']})"  # type: ignore[index]
        )
    if args.json:
        args.json.write_text(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
