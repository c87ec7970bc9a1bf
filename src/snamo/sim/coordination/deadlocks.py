"""Deadlocks: cycles of the wait-for graph, and the places where a robot can give way.

A deadlock is broken when one robot of the cycle steps aside to a place that is
off the remaining path of every other robot of the cycle; it may be any robot of
the cycle, the one of least cost (the shortest way to such a place), so that a
robot of higher priority backs up when that is the only way (the corridor swap:
the push-and-swap move of multi-agent path finding).

Places are searched on a grid over the whole map, not only near the robot: the
cells where the robot's disc is clear of walls and known obstacles (by half a
step) and of the other robots (by their radii plus half a step), connected
8-ways, with their path length from the robot (Dijkstra). A place is a candidate
when it is reachable and its disc keeps off every other member's remaining path
by the two radii plus half a step. The same search on the *static* map (walls
and the obstacles the robot deems unmovable) decides whether any resolution
exists: when no member of the cycle has a candidate there, none ever will while
the others stay where they are, and the goals end with failure class
``deadlock``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from shapely import STRtree
from shapely.geometry.base import BaseGeometry

from snamo.world.knowledge import Knowledge

#: 8-connected grid moves (row, column) and their lengths in cells.
_MOVES = ((0, 1), (1, 0), (1, 1), (1, -1))


def cycle_through(start: str, edges: dict[str, frozenset[str]]) -> tuple[str, ...] | None:
    """A cycle of the wait-for graph through ``start`` (its robots from ``start``), or None."""
    stack: list[tuple[str, list[str]]] = [(start, [start])]
    seen: set[str] = set()
    while stack:
        node, path = stack.pop()
        for nxt in sorted(edges.get(node, ())):
            if nxt == start:
                return tuple(path)
            if nxt not in seen:
                seen.add(nxt)
                stack.append((nxt, [*path, nxt]))
    return None


@dataclass(frozen=True)
class Spot:
    """A place to give way: its centre and the path length to it from the robot (m)."""

    x: float
    y: float
    way: float


def reachable_cells(
    k: Knowledge,
    x: float,
    y: float,
    radius: float,
    margin: float,
    blockers: Iterable[BaseGeometry],
    cell: float,
    static: frozenset[str] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(xs, ys, way)`` of the grid cells a disc of ``radius`` at ``(x, y)`` reaches,
    clear of the walls and known obstacles of ``k`` (only those of ``static`` when
    given) by ``margin`` and of ``blockers`` (the other robots' discs, grown by the
    robots' radii). The grid is aligned on the robot; ``way``: path lengths (m)."""
    x0, y0, x1, y1 = k.bounds
    i0, i1 = math.floor((x0 + radius - x) / cell), math.ceil((x1 - radius - x) / cell)
    j0, j1 = math.floor((y0 + radius - y) / cell), math.ceil((y1 - radius - y) / cell)
    gx, gy = np.meshgrid(x + cell * np.arange(i0, i1 + 1), y + cell * np.arange(j0, j1 + 1))
    shape = gx.shape
    inside = (gx - radius >= x0 - 1e-9) & (gx + radius <= x1 + 1e-9)
    inside &= (gy - radius >= y0 - 1e-9) & (gy + radius <= y1 + 1e-9)
    free = inside.ravel().copy()
    pts = shapely.points(gx.ravel(), gy.ravel())
    polys = [w.polygon for w in k.walls.values()]
    polys += [o.polygon for o in k.obstacles.values() if static is None or o.id in static]
    if polys:
        hit = STRtree(polys).query(pts, predicate="dwithin", distance=radius + margin)
        free[np.unique(hit[0])] = False
    grown = [b for b in blockers if not b.is_empty]
    if grown:
        hit = STRtree(grown).query(pts, predicate="intersects")
        free[np.unique(hit[0])] = False
    # the robot's own cell is where it stands (free by the safety invariant)
    start = (-j0) * shape[1] + (-i0)
    free[start] = True
    idx = np.full(free.size, -1)
    idx[free] = np.arange(int(free.sum()))
    grid = idx.reshape(shape)
    rows, cols, lens = [], [], []
    for dr, dc in _MOVES:
        h, w = shape
        a = grid[0 : h - dr, max(0, -dc) : w - max(0, dc)]
        b = grid[dr:h, max(0, dc) : w - max(0, -dc)]
        ok = (a >= 0) & (b >= 0)
        rows.append(a[ok])
        cols.append(b[ok])
        lens.append(np.full(int(ok.sum()), cell * math.hypot(dr, dc)))
    n = int(free.sum())
    r, c, w = np.concatenate(rows), np.concatenate(cols), np.concatenate(lens)
    graph = coo_matrix((w, (r, c)), shape=(n, n)).tocsr()
    way = dijkstra(graph, directed=False, indices=int(idx[start]))
    ok = np.isfinite(way)
    sel = np.flatnonzero(free)[ok]
    return gx.ravel()[sel], gy.ravel()[sel], way[ok]


def spots(
    xs: np.ndarray,
    ys: np.ndarray,
    way: np.ndarray,
    keep_off: BaseGeometry | None,
    limit: int | None = None,
) -> list[Spot]:
    """The reachable cells outside ``keep_off``, nearest first (ties: by position)."""
    ok = way > 1e-9
    if keep_off is not None and not keep_off.is_empty:
        ok &= ~shapely.intersects(keep_off, shapely.points(xs, ys))
    order = np.lexsort((ys[ok], xs[ok], way[ok]))
    if limit is not None:
        order = order[:limit]
    sx, sy, sw = xs[ok][order], ys[ok][order], way[ok][order]
    return [Spot(float(a), float(b), float(c)) for a, b, c in zip(sx, sy, sw, strict=True)]


def path_zone(points: list[tuple[float, float]], reach: float) -> BaseGeometry:
    """The disc-swept zone of a path (its points joined), grown by ``reach``."""
    geom = shapely.points(points[0]) if len(points) == 1 else shapely.linestrings(points)
    return geom.buffer(reach, quad_segs=8)
