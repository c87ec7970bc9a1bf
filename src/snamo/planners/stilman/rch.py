"""The reachable-configuration heuristic (RCH) of Stilman & Kuffner 2005.

An A* over the grid from the robot to the goal that may cross movable obstacles
(entering one of their cells costs ``weight`` times more) but never a wall or an
obstacle that may not move: its path says which obstacle stands first between
the robot and the goal, and where the robot would be once past it. The kernel is
self-contained (its own heap), compiled once per process (numba cache) when the
planner is made, never inside a plan's clock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

SQRT2 = math.sqrt(2.0)


@njit(cache=True)
def _push(hk, hc, size, key, cell):  # pragma: no cover - numba
    i = size
    hk[i] = key
    hc[i] = cell
    while i > 0:
        p = (i - 1) // 2
        if hk[p] <= hk[i]:
            break
        hk[p], hk[i] = hk[i], hk[p]
        hc[p], hc[i] = hc[i], hc[p]
        i = p
    return size + 1


@njit(cache=True)
def _pop(hk, hc, size):  # pragma: no cover - numba
    cell = hc[0]
    size -= 1
    hk[0] = hk[size]
    hc[0] = hc[size]
    i = 0
    while True:
        left = 2 * i + 1
        if left >= size:
            break
        c = left
        if left + 1 < size and hk[left + 1] < hk[left]:
            c = left + 1
        if hk[i] <= hk[c]:
            break
        hk[c], hk[i] = hk[i], hk[c]
        hc[c], hc[i] = hc[i], hc[c]
        i = c
    return cell, size


@njit(cache=True)
def rch_kernel(weight, sx, sy, gx, gy, res, parent):  # pragma: no cover - numba
    """A* on a weighted 8-connected grid (``weight``: inf = blocked, >= 1 else; a move
    costs its length times the mean weight of its two cells; no corner cutting).
    Fills ``parent`` (flat cell -> flat parent, -1) and returns the path's cost (inf:
    none)."""
    ny, nx = weight.shape
    n = nx * ny
    g = np.full(n, np.inf)
    closed = np.zeros(n, dtype=np.bool_)
    cap = 8 * n + 16
    hk = np.empty(cap, dtype=np.float64)
    hc = np.empty(cap, dtype=np.int64)
    for i in range(n):
        parent[i] = -1
    s = sy * nx + sx
    goal = gy * nx + gx
    g[s] = 0.0
    size = _push(hk, hc, 0, 0.0, s)
    while size > 0:
        c, size = _pop(hk, hc, size)
        if closed[c]:
            continue
        closed[c] = True
        if c == goal:
            return g[c]
        cy, cx = c // nx, c % nx
        wc = weight[cy, cx]
        for dy in range(-1, 2):
            for dx in range(-1, 2):
                if dx == 0 and dy == 0:
                    continue
                x, y = cx + dx, cy + dy
                if x < 0 or y < 0 or x >= nx or y >= ny:
                    continue
                w = weight[y, x]
                if not np.isfinite(w):
                    continue
                step = res
                if dx != 0 and dy != 0:
                    if not (np.isfinite(weight[cy, x]) and np.isfinite(weight[y, cx])):
                        continue
                    step = res * 1.4142135623730951
                k = y * nx + x
                if closed[k]:
                    continue
                ng = g[c] + step * 0.5 * (wc + w)
                if ng < g[k]:
                    g[k] = ng
                    parent[k] = c
                    ddx, ddy = abs(x - gx), abs(y - gy)
                    h = res * (max(ddx, ddy) + 0.41421356237309515 * min(ddx, ddy))
                    if size >= cap:
                        return np.inf  # cannot happen: at most 8 pushes per cell
                    size = _push(hk, hc, size, ng + h, k)
    return np.inf


def warm_up() -> None:
    """Compile (or load) the kernel on a tiny grid."""
    from snamo.grid.warmup import prime_numba

    prime_numba()
    w = np.ones((3, 3), dtype=np.float64)
    rch_kernel(w, 0, 0, 2, 2, 1.0, np.empty(9, dtype=np.int64))


@dataclass(frozen=True)
class RCHResult:
    """The first obstacle on the RCH path (index into the candidates), the cell the
    robot must reach once it is moved, and the path's cells inside the obstacle."""

    obstacle: int
    target: tuple[int, int]
    crossed: np.ndarray  # (m, 2) cells (ix, iy)


def rch(
    weight: np.ndarray,
    owner: np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    res: float,
) -> RCHResult | None:
    """The RCH path from ``start`` to ``goal`` (cells): None when there is none or it
    crosses no obstacle. ``owner``: the candidate covering each cell (-1: none).

    The target is the first cell after the obstacle's stretch of the path when that
    cell is free, else (another obstacle right behind) the stretch's last cell."""
    ny, nx = weight.shape
    parent = np.empty(nx * ny, dtype=np.int64)
    cost = rch_kernel(weight, start[0], start[1], goal[0], goal[1], res, parent)
    if not math.isfinite(cost):
        return None
    cells = []
    c = goal[1] * nx + goal[0]
    while c != -1:
        cells.append(c)
        c = int(parent[c])
    path = np.array(cells[::-1], dtype=np.int64)
    own = owner.ravel()[path]
    hit = np.flatnonzero(own >= 0)
    if hit.size == 0:
        return None
    i0 = int(hit[0])
    o = int(own[i0])
    j = i0
    while j + 1 < len(path) and own[j + 1] == o:
        j += 1
    crossed = path[i0 : j + 1]
    after = j + 1
    t = int(path[after]) if after < len(path) and own[after] < 0 else int(path[j])
    iy, ix = np.divmod(crossed, nx)
    return RCHResult(o, (t % nx, t // nx), np.stack([ix, iy], axis=1))
