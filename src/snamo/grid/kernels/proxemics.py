"""People's personal-space cost and the search that pays it (issue 22; notes, people.md).

Two kernels, over the planner's grid (``[iy, ix]``):

* :func:`paint_kernel` writes the personal-space cost of a few people into a
  float32 *people layer* (and marks the cells inside their personal space), only in
  a window around each person: the layer is the one thing that changes when people
  move, the world is never rasterised again for them. The shape is the one
  definition of :mod:`snamo.people.proxemics`: at an angle ``phi`` from a person's
  heading, the space reaches ``base + lobe * max(0, cos(phi))**2`` beyond their disc
  (``base``: the personal-space distance plus the robot's radius, so that a cell
  holds the robot's *centre* out; ``lobe``: their walk over the front time), and the
  cost is the asymmetric Gaussian ``peak * exp(-s**2 / (2 sigma**2))`` of the
  surface distance ``s`` with ``sigma`` half that reach (``peak`` on the disc,
  ``peak * exp(-2)`` on the outline), cut at four sigmas; several people: the largest.
* :func:`astar_cost_kernel`: A* on the 8-connected occupancy grid (blocked iff
  ``occ != 0``, no corner cutting, as :mod:`snamo.grid.kernels.search`) where a move
  costs its length times ``1 + (cost[a] + cost[b]) / 2``: with a layer of zeros it is
  the plain grid search's cost. The octile heuristic stays admissible and consistent
  (every factor is >= 1). Its own binary heap with lazy deletion, in buffers the
  caller owns (stamped, never cleared).

Self-contained (see :mod:`snamo.grid.kernels`): reads nothing but its own names,
``numpy`` and ``math``. :data:`SIGNATURES` gives each kernel its one type signature.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: The layer is painted out to this many times a person's reach (four sigmas: the cost
#: there is ``peak * exp(-8)``, 0.03 % of the peak).
CUT = 2.0
_PX_SQRT2 = math.sqrt(2.0)
#: Status of a search: done (found or none), out of work, heap full (grow, run again).
PX_DONE, PX_PAUSED, PX_FULL = 0, 1, 2


@njit(cache=True)
def _px_reach(dx, dy, hx, hy, base, lobe):
    """Surface reach of the space towards offset (dx, dy) from a person heading (hx, hy)."""
    d = math.sqrt(dx * dx + dy * dy)
    if d <= 0.0 or lobe <= 0.0:
        return base
    c = (dx * hx + dy * hy) / d
    if c < 0.0:
        c = 0.0
    return base + lobe * c * c


@njit(cache=True)
def paint_kernel(cost, inside, x0, y0, res, people, peak):
    """Paint ``people`` (``(k, 7)``: x, y, hx, hy, radius, base, lobe; see the module
    doc) into ``cost`` (float32, ``max`` with what is there) and ``inside`` (int16, 1
    where the surface distance is below the reach).

    Returns the painted window ``(ix0, iy0, ix1, iy1)`` (exclusive ends; empty when no
    person is on the grid), so that the caller clears only that window next time.
    """
    ny, nx = cost.shape
    wx0, wy0, wx1, wy1 = nx, ny, 0, 0
    for j in range(people.shape[0]):
        px = people[j, 0]
        py = people[j, 1]
        hx = people[j, 2]
        hy = people[j, 3]
        rad = people[j, 4]
        base = people[j, 5]
        lobe = people[j, 6]
        far = rad + CUT * (base + lobe)
        ix0 = max(0, int(np.floor((px - far - x0) / res)))
        iy0 = max(0, int(np.floor((py - far - y0) / res)))
        ix1 = min(nx, int(np.floor((px + far - x0) / res)) + 1)
        iy1 = min(ny, int(np.floor((py + far - y0) / res)) + 1)
        if ix0 >= ix1 or iy0 >= iy1:
            continue
        wx0 = min(wx0, ix0)
        wy0 = min(wy0, iy0)
        wx1 = max(wx1, ix1)
        wy1 = max(wy1, iy1)
        for iy in range(iy0, iy1):
            dy = y0 + (iy + 0.5) * res - py
            for ix in range(ix0, ix1):
                dx = x0 + (ix + 0.5) * res - px
                reach = _px_reach(dx, dy, hx, hy, base, lobe)
                s = math.sqrt(dx * dx + dy * dy) - rad
                if s < 0.0:
                    s = 0.0
                if s >= CUT * reach:
                    continue
                sigma = 0.5 * reach
                v = np.float32(peak * math.exp(-0.5 * (s / sigma) * (s / sigma)))
                if v > cost[iy, ix]:
                    cost[iy, ix] = v
                if s < reach:
                    inside[iy, ix] = 1
    if wx0 >= wx1:
        return 0, 0, 0, 0
    return wx0, wy0, wx1, wy1


@njit(cache=True)
def _px_push(hk, hc, size, key, cell):
    i = size
    hk[i] = key
    hc[i] = cell
    while i > 0:
        p = (i - 1) // 2
        if hk[p] < hk[i] or (hk[p] == hk[i] and hc[p] <= hc[i]):
            break
        hk[p], hk[i] = hk[i], hk[p]
        hc[p], hc[i] = hc[i], hc[p]
        i = p
    return size + 1


@njit(cache=True)
def _px_pop(hk, hc, size):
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
        r = left + 1
        if r < size and (hk[r] < hk[left] or (hk[r] == hk[left] and hc[r] < hc[left])):
            c = r
        if hk[i] < hk[c] or (hk[i] == hk[c] and hc[i] <= hc[c]):
            break
        hk[c], hk[i] = hk[i], hk[c]
        hc[c], hc[i] = hc[i], hc[c]
        i = c
    return cell, size


@njit(cache=True)
def astar_cost_kernel(occ, cost, sx, sy, gx, gy, g, parent, state, stamp, hk, hc, max_exp):
    """A* from ``(sx, sy)`` to ``(gx, gy)`` paying the people layer ``cost`` (see the
    module doc). ``g`` (float64), ``parent`` (int32), ``state`` (int32: ``2 * stamp``
    seen, ``2 * stamp + 1`` closed) are per-cell buffers; ``hk``/``hc`` the heap.

    Returns ``(status, cost in cells or inf, expansions, cells (m, 2) int32 start..goal
    or (0, 2))``: FULL when the heap may overflow (grow it and run again).
    """
    ny, nx = occ.shape
    none = np.empty((0, 2), np.int32)
    if occ[sy, sx] != 0 or occ[gy, gx] != 0:
        return PX_DONE, np.inf, 0, none
    seen = 2 * stamp
    closed = seen + 1
    cap = hk.shape[0]
    s = sy * nx + sx
    goal = gy * nx + gx
    g[s] = 0.0
    state[s] = seen
    parent[s] = -1
    size = _px_push(hk, hc, 0, 0.0, s)
    expansions = 0
    while size > 0:
        c, size = _px_pop(hk, hc, size)
        if state[c] == closed:
            continue
        state[c] = closed
        expansions += 1
        if c == goal:
            k = 1
            b = c
            while parent[b] >= 0:
                b = parent[b]
                k += 1
            out = np.empty((k, 2), np.int32)
            b = c
            for i in range(k - 1, -1, -1):
                out[i, 0] = b % nx
                out[i, 1] = b // nx
                b = parent[b]
            return PX_DONE, g[c], expansions, out
        if expansions >= max_exp:
            return PX_PAUSED, np.inf, expansions, none
        if size + 8 > cap:
            return PX_FULL, np.inf, expansions, none
        cy = c // nx
        cx = c - cy * nx
        wc = np.float64(cost[cy, cx])
        for dy in range(-1, 2):
            for dx in range(-1, 2):
                if dx == 0 and dy == 0:
                    continue
                x = cx + dx
                y = cy + dy
                if x < 0 or y < 0 or x >= nx or y >= ny or occ[y, x] != 0:
                    continue
                step = 1.0
                if dx != 0 and dy != 0:
                    if occ[cy, x] != 0 or occ[y, cx] != 0:
                        continue  # no corner cutting
                    step = _PX_SQRT2
                k = y * nx + x
                st = state[k]
                if st == closed:
                    continue
                ng = g[c] + step * (1.0 + 0.5 * (wc + np.float64(cost[y, x])))
                if st == seen and not ng < g[k]:
                    continue
                g[k] = ng
                state[k] = seen
                parent[k] = c
                ddx = abs(x - gx)
                ddy = abs(y - gy)
                h = max(ddx, ddy) + (_PX_SQRT2 - 1.0) * min(ddx, ddy)
                size = _px_push(hk, hc, size, ng + h, k)
    return PX_DONE, np.inf, expansions, none


#: Every kernel of this module and its argument types, callees before their callers.
SIGNATURES: dict[str, str] = {
    "_px_reach": "(float64, float64, float64, float64, float64, float64)",
    "paint_kernel": "(float32[:, ::1], int16[:, ::1], float64, float64, float64,"
    " float64[:, ::1], float64)",
    "_px_push": "(float64[::1], int64[::1], int64, float64, int64)",
    "_px_pop": "(float64[::1], int64[::1], int64)",
    "astar_cost_kernel": "(int16[:, ::1], float32[:, ::1], int64, int64, int64, int64,"
    " float64[::1], int32[::1], int32[::1], int64, float64[::1], int64[::1], int64)",
}
