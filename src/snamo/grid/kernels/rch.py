"""The reachable-configuration heuristic's search (Stilman & Kuffner 2005; the
``stilman`` planner, :mod:`snamo.planners.stilman.rch`): A* on a weighted 8-connected
grid, with its own binary heap. Self-contained (reads nothing but its own names,
``numpy`` and ``math``); :data:`SIGNATURES` gives each kernel its one type signature.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _push(hk, hc, size, key, cell):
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
def _pop(hk, hc, size):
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
def rch_kernel(weight, sx, sy, gx, gy, res, parent):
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


SIGNATURES: dict[str, str] = {
    "_push": "(float64[::1], int64[::1], int64, float64, int64)",
    "_pop": "(float64[::1], int64[::1], int64)",
    "rch_kernel": "(float64[:, ::1], int64, int64, int64, int64, float64, int64[::1])",
}
