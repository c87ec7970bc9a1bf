"""People for a generated world (``snamo generate --humans K``, issue 22).

Added to the finished world (walls, obstacles, robots), person ``k`` from its own
stream ``default_rng((seed, index, 1000 + k))``, so that the world does not depend on
K and the people of a K-person world are the first K of any larger one (a sweep over
0, 2, 5 people compares the same world). Each person:

* starts at a random free spot: their disc clear of walls and obstacles by
  :data:`CLEARANCE`, at least :data:`ROBOT_GAP` from every robot's goal, outside
  every robot's start by their whole personal space at the person's speed (the default
  ``personal_space_m`` and the front lobe's ``front_time_s`` of walk, plus
  :data:`START_MARGIN`: no run starts with the robot inside someone's space, an entry
  no robot could avoid), and clear of the people placed before them;
* stands still (an empty route) with probability :data:`STANDING_P`, else walks to
  1-3 random free spots in turn, through the doors: the way is a shortest path on a
  grid of the free space (walls and obstacles inflated by the person's radius and
  the clearance), shortened to the fewest waypoints whose straight segments stay that
  clear of every wall (people walk straight between waypoints). A spot reachable only
  through an obstacle is reached through it, walls only considered (the person then
  waits at the obstacle until a robot moves it, or walks around it);
* waits 0-3 s at each waypoint, walks at 0.6-1.2 m/s, has a radius of 0.2-0.3 m,
  yields (steps aside when asked) with probability :data:`YIELDS_P`, after 1-3 s.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import shapely
from shapely.geometry import Point, Polygon

from snamo.people.proxemics import DEFAULT_FRONT_TIME_S, DEFAULT_PERSONAL_SPACE_M
from snamo.worldgen.layout import GenerationError
from snamo.worldgen.objects import ReachGrid

#: A person's disc keeps this clear of walls and obstacles (m), on their route too.
CLEARANCE = 0.1
#: Least distance (m) between a person's start and a robot's goal (centres: plus the
#: person's and the robot's radius).
ROBOT_GAP = 0.5
#: A person's start is outside a robot's start by their largest personal space
#: (:mod:`snamo.people.proxemics`: ``personal_space_m`` plus ``front_time_s`` of walk
#: at their speed) and this much more (m).
START_MARGIN = 0.1
STANDING_P = 0.25
YIELDS_P = 0.8
MAX_TRIES = 200

Pt = tuple[float, float]


def _free_spot(
    rng: np.random.Generator,
    bounds: tuple[float, float, float, float],
    r: float,
    walls: shapely.Geometry,
    obstacles: shapely.Geometry,
    keep_off: Sequence[tuple[float, float, float]],
) -> Pt | None:
    """A random centre whose disc is clear of walls and obstacles and of ``keep_off``
    discs (x, y, radius)."""
    x0, y0, x1, y1 = bounds
    m = r + CLEARANCE
    for _ in range(MAX_TRIES):
        p = (float(rng.uniform(x0 + m, x1 - m)), float(rng.uniform(y0 + m, y1 - m)))
        pt = Point(p)
        if pt.distance(walls) < m or pt.distance(obstacles) < m:
            continue
        if any(math.dist(p, (kx, ky)) < r + kr for kx, ky, kr in keep_off):
            continue
        return (round(p[0], 3), round(p[1], 3))
    return None


def _grid_path(grid: ReachGrid, a: Pt, b: Pt) -> list[Pt] | None:
    """Cell centres of a shortest 8-connected path from ``a``'s cell to ``b``'s on the
    free cells of ``grid`` (None: not connected)."""
    blocked = grid.blocked
    ny, nx = blocked.shape
    sa, sb = grid.cell(a), grid.cell(b)
    if blocked[sa] or blocked[sb]:
        return None
    dist = {sa: 0.0}
    prev: dict[tuple[int, int], tuple[int, int]] = {}
    heap = [(0.0, sa)]
    steps = [(dy, dx) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if dy or dx]
    while heap:
        d, c = heapq.heappop(heap)
        if c == sb:
            break
        if d > dist.get(c, math.inf):
            continue
        for dy, dx in steps:
            n = (c[0] + dy, c[1] + dx)
            if not (0 <= n[0] < ny and 0 <= n[1] < nx) or blocked[n]:
                continue
            if dy and dx and (blocked[c[0] + dy, c[1]] or blocked[c[0], c[1] + dx]):
                continue  # no corner cutting
            nd = d + (math.sqrt(2.0) if dy and dx else 1.0)
            if nd < dist.get(n, math.inf):
                dist[n] = nd
                prev[n] = c
                heapq.heappush(heap, (nd, n))
    if sb not in dist:
        return None
    cells = [sb]
    while cells[-1] != sa:
        cells.append(prev[cells[-1]])
    res = grid.res
    return [(grid.x0 + (ix + 0.5) * res, grid.y0 + (iy + 0.5) * res) for iy, ix in cells[::-1]]


def _shortcut(points: list[Pt], clear: shapely.Geometry, m: float) -> list[Pt]:
    """The fewest of ``points`` (first and last kept) whose segments stay ``m`` clear
    of ``clear`` (greedy: from each kept point, the farthest one in straight sight)."""
    out = [points[0]]
    i = 0
    while i < len(points) - 1:
        j = len(points) - 1
        while j > i + 1:
            seg = shapely.linestrings([points[i], points[j]])
            if seg.distance(clear) >= m:
                break
            j -= 1
        out.append(points[j])
        i = j
    return out


def _route(
    start: Pt,
    targets: list[Pt],
    r: float,
    walls: shapely.Geometry,
    solid: shapely.Geometry,
    wall_grid: ReachGrid,
    full_grid: ReachGrid,
) -> list[Pt] | None:
    """Waypoints from ``start`` through each target in turn (None: one is unreachable):
    around the obstacles where a way exists (``solid``: walls and obstacles), else
    through them (walls only)."""
    out: list[Pt] = []
    here = start
    m = r + 0.5 * CLEARANCE  # the segments' clearance from walls (checked by the loader)
    for t in targets:
        path = _grid_path(full_grid, here, t)
        around = solid
        if path is None:
            path, around = _grid_path(wall_grid, here, t), walls
        if path is None:
            return None
        pts = [here, *path[1:-1], t]
        way = _shortcut(pts, around, m)
        out += [(round(x, 3), round(y, 3)) for x, y in way[1:]]
        here = t
    # rounding moved the points by < 1 mm: the margin (0.5 CLEARANCE) covers it
    return out


def add_humans(
    data: dict[str, Any], k: int, seed: int, index: int, grid_res: float
) -> list[dict[str, Any]]:
    """``k`` people for the generated scenario dict ``data`` (its ``humans:`` entries)."""
    if k <= 0:
        return []
    w = data["world"]
    bounds = tuple(float(v) for v in w["bounds"])
    wall_polys = [Polygon(x["polygon"]) for x in w["walls"]]
    obst_polys = [Polygon(x["polygon"]) for x in w["obstacles"]]
    walls = shapely.union_all(wall_polys) if wall_polys else shapely.Polygon()
    obstacles = shapely.union_all(obst_polys) if obst_polys else shapely.Polygon()
    solid = shapely.union_all([walls, obstacles])
    robots = data["robots"] if "robots" in data else [data["robot"]]
    keep_off: list[tuple[float, float, float]] = []
    for rb in robots:
        rr = float(rb["radius"]) + ROBOT_GAP
        keep_off += [(g[0], g[1], rr) for g in rb["goals"]]
    grids: dict[float, tuple[ReachGrid, ReachGrid]] = {}
    out = []
    for n in range(k):
        rng = np.random.default_rng((seed, index, 1000 + n))
        r = round(float(rng.uniform(0.2, 0.3)), 3)
        speed = round(float(rng.uniform(0.6, 1.2)), 2)
        if r not in grids:
            wg = ReachGrid.build(bounds, wall_polys, grid_res, r + CLEARANCE)  # type: ignore[arg-type]
            fg = ReachGrid.build(bounds, wall_polys + obst_polys, grid_res, r + CLEARANCE)  # type: ignore[arg-type]
            grids[r] = (wg, fg)
        wg, fg = grids[r]
        # the robots' starts: outside the person's whole space (a walker's front lobe too)
        space = DEFAULT_PERSONAL_SPACE_M + DEFAULT_FRONT_TIME_S * speed + START_MARGIN
        starts = [(rb["start"][0], rb["start"][1], float(rb["radius"]) + space) for rb in robots]
        entry = None
        for _ in range(20):
            start = _free_spot(rng, bounds, r, walls, obstacles, keep_off + starts)  # type: ignore[arg-type]
            if start is None:
                break
            route: list[Pt] = []
            if rng.random() >= STANDING_P:
                targets = []
                for _t in range(int(rng.integers(1, 4))):
                    t = _free_spot(rng, bounds, r, walls, obstacles, [])  # type: ignore[arg-type]
                    if t is not None:
                        targets.append(t)
                got = _route(start, targets, r, walls, solid, wg, fg) if targets else None
                if got is None:
                    continue
                route = got
            waits = [round(float(rng.uniform(0.0, 3.0)), 1) for _ in route]
            entry = {
                "id": f"h{n + 1}",
                "radius": r,
                "start": [start[0], start[1]],
                "route": [[p[0], p[1]] for p in route],
                "speed": speed,
                "waits": waits,
                "yields": bool(rng.random() < YIELDS_P),
                "yield_delay_s": round(float(rng.uniform(1.0, 3.0)), 1),
            }
            keep_off.append((start[0], start[1], r + 0.05))
            break
        if entry is None:
            raise GenerationError(
                f"person {n + 1} of {k} does not fit (no free start clear of the walls, "
                "obstacles, robots and other people); use a larger --size, or fewer --humans"
            )
        out.append(entry)
    return out
