"""Plain-Python reference implementations of the grid searches (for oracle tests).

Same rules as :mod:`snamo.grid.search`: 8-connected, step 1 / sqrt(2) (costs in
*cells* here), no corner cutting, a cell is blocked iff ``occ != 0``, blocked
start or goal => no path. Deliberately simple (heapq, lazy deletion, dicts), and
independent of the numba kernels. :func:`csgraph_costs` is a third opinion:
scipy's Dijkstra on an explicitly built graph.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Iterator

import numpy as np
import scipy.sparse
from scipy.sparse.csgraph import dijkstra

SQRT2 = math.sqrt(2.0)
INF = math.inf

_MOVES = (
    (1, 0, 1.0),
    (0, 1, 1.0),
    (-1, 0, 1.0),
    (0, -1, 1.0),
    (1, 1, SQRT2),
    (-1, 1, SQRT2),
    (-1, -1, SQRT2),
    (1, -1, SQRT2),
)


class RefGrid:
    """The occupancy as Python lists (so the reference pays no numpy indexing cost)."""

    def __init__(self, occ: np.ndarray) -> None:
        occ = np.asarray(occ)
        self.ny, self.nx = occ.shape
        self.blocked: list[bool] = (occ != 0).ravel().tolist()

    def free(self, x: int, y: int) -> bool:
        return 0 <= x < self.nx and 0 <= y < self.ny and not self.blocked[y * self.nx + x]

    def neighbours(self, x: int, y: int) -> Iterator[tuple[int, int, float]]:
        for dx, dy, c in _MOVES:
            if not self.free(x + dx, y + dy):
                continue
            if dx and dy and not (self.free(x + dx, y) and self.free(x, y + dy)):
                continue
            yield x + dx, y + dy, c


def _grid(occ: np.ndarray | RefGrid) -> RefGrid:
    return occ if isinstance(occ, RefGrid) else RefGrid(occ)


def octile(dx: int, dy: int) -> float:
    dx, dy = abs(dx), abs(dy)
    return max(dx, dy) - min(dx, dy) + SQRT2 * min(dx, dy)


def astar_ref(
    occ: np.ndarray | RefGrid, start: tuple[int, int], goal: tuple[int, int]
) -> tuple[float, list[tuple[int, int]]]:
    """``(cost in cells, path start..goal)``; ``(inf, [])`` if there is none."""
    grid = _grid(occ)
    if not grid.free(*start) or not grid.free(*goal):
        return INF, []
    gx, gy = goal
    g = {start: 0.0}
    parent: dict[tuple[int, int], tuple[int, int] | None] = {start: None}
    closed: set[tuple[int, int]] = set()
    heap = [(octile(start[0] - gx, start[1] - gy), 0, start)]
    counter = 1
    while heap:
        _, _, cur = heapq.heappop(heap)
        if cur in closed:
            continue
        if cur == goal:
            path = []
            c: tuple[int, int] | None = cur
            while c is not None:
                path.append(c)
                c = parent[c]
            return g[cur], path[::-1]
        closed.add(cur)
        gc = g[cur]
        for x, y, step in grid.neighbours(*cur):
            nb = (x, y)
            ng = gc + step
            if nb not in closed and ng < g.get(nb, INF):
                g[nb] = ng
                parent[nb] = cur
                heapq.heappush(heap, (ng + octile(x - gx, y - gy), counter, nb))
                counter += 1
    return INF, []


def astar_multi_ref(
    occ: np.ndarray | RefGrid, start: tuple[int, int], goals: np.ndarray
) -> tuple[float, int]:
    """``(min cost over the goals, index of the first goal reaching it or -1)``."""
    grid = _grid(occ)
    best, best_j = INF, -1
    for j, (x, y) in enumerate(np.asarray(goals).reshape(-1, 2).tolist()):
        c, _ = astar_ref(grid, start, (x, y))
        if c < best:
            best, best_j = c, j
    return best, best_j


def dijkstra_ref(occ: np.ndarray | RefGrid, start: tuple[int, int]) -> np.ndarray:
    """Cost field in cells, ``(ny, nx)``, inf where unreachable (all inf if start blocked)."""
    grid = _grid(occ)
    out = np.full((grid.ny, grid.nx), INF)
    if not grid.free(*start):
        return out
    dist = {start: 0.0}
    heap = [(0.0, start)]
    while heap:
        d, cur = heapq.heappop(heap)
        if d > dist[cur]:
            continue
        out[cur[1], cur[0]] = d
        for x, y, step in grid.neighbours(*cur):
            nd = d + step
            if nd < dist.get((x, y), INF):
                dist[(x, y)] = nd
                heapq.heappush(heap, (nd, (x, y)))
    return out


def build_graph(occ: np.ndarray) -> scipy.sparse.csr_matrix:
    """Sparse 8-connected graph over cells ``iy * nx + ix`` with the no-corner-cutting rule."""
    free = np.asarray(occ) == 0
    ny, nx = free.shape
    rows, cols, w = [], [], []
    idx = np.arange(ny * nx).reshape(ny, nx)
    for dx, dy, c in _MOVES:
        # source cells (y, x) such that (y+dy, x+dx) is in the grid
        ys = slice(max(0, -dy), ny - max(0, dy))
        xs = slice(max(0, -dx), nx - max(0, dx))
        yt = slice(max(0, dy), ny - max(0, -dy))
        xt = slice(max(0, dx), nx - max(0, -dx))
        ok = free[ys, xs] & free[yt, xt]
        if dx and dy:
            ok &= free[ys, xt] & free[yt, xs]  # (y, x+dx) and (y+dy, x)
        rows.append(idx[ys, xs][ok])
        cols.append(idx[yt, xt][ok])
        w.append(np.full(int(ok.sum()), c))
    n = ny * nx
    return scipy.sparse.csr_matrix(
        (np.concatenate(w), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
    )


def csgraph_costs(occ: np.ndarray, start: tuple[int, int]) -> np.ndarray:
    """scipy Dijkstra cost field in cells, ``(ny, nx)``; all inf if start is blocked."""
    occ = np.asarray(occ)
    ny, nx = occ.shape
    if occ[start[1], start[0]] != 0:
        return np.full((ny, nx), INF)
    d = dijkstra(build_graph(occ), directed=True, indices=start[1] * nx + start[0])
    return d.reshape(ny, nx)
