"""Cost field repair for incremental re-planning (notes §5).

A cost field from a goal, made in an older grid, is brought to the current grid by
touching only the cells whose cost changed: the cells of the old shortest-path tree
below a newly blocked cell (or a move it forbids: no corner cutting) lose their
value, then one Dijkstra, seeded from the valid cells bordering them and the freed
cells, gives them (and whatever a freed cell makes cheaper) their new cost.

Self-contained (see :mod:`snamo.grid.kernels`): the kernels here call only kernels of
this module and read only names defined here; the moves and the float32 rounding of
the search kernels (:mod:`snamo.grid.kernels.search`) are repeated below, not imported.
:data:`SIGNATURES` gives each kernel its one type signature.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

SQRT2 = math.sqrt(2.0)
# Neighbours: E, N, W, S, then NE, NW, SW, SE (the order of the search kernels).
_NDX = (1, 0, -1, 0, 1, -1, -1, 1)
_NDY = (0, 1, 0, -1, 1, 1, -1, -1)
#: float32 rounding down (as :data:`snamo.grid.kernels.search._F32_DOWN`).
_F32_DOWN = 1.0 - 2.0**-22
#: A repaired field's costs are lowered by this factor (a few float32 ulps): its sums
#: run in another order than a fresh field's, whose values it must not exceed.
_REPAIR_DOWN = 1.0 - 2.0**-20
#: A cell whose cost stayed valid is only lowered by a repair for a real improvement,
#: below its cost by more than rounding (2**-19 of it: 0.1 mm at 50 m), not for the
#: rounding gap between two sums of equal-cost paths (lowering by that would ripple
#: through every cell behind it, equal-cost paths being everywhere on a grid).
_REPAIR_REAL = 1.0 - 2.0**-19


@njit(cache=True)
def _heap_push(hk, hc, size, key, cell):
    """Push onto a binary min-heap of (key, cell); returns the (maybe grown) arrays.

    (Growing copies in explicit loops: a slice copy makes numba compile its shape-error
    machinery, seconds of compiling for nothing.)"""
    if size == hk.shape[0]:
        nk = np.empty(2 * size, np.float64)
        nc = np.empty(2 * size, np.int64)
        for j in range(size):
            nk[j] = hk[j]
            nc[j] = hc[j]
        hk, hc = nk, nc
    i = size
    while i > 0:
        p = (i - 1) >> 1
        if key < hk[p] or (key == hk[p] and cell < hc[p]):
            hk[i] = hk[p]
            hc[i] = hc[p]
            i = p
        else:
            break
    hk[i] = key
    hc[i] = cell
    return hk, hc


@njit(cache=True)
def _append(a, size, v):
    """Append ``v`` to the first ``size`` entries of ``a``; returns the (maybe grown) array."""
    if size == a.shape[0]:
        b = np.empty(2 * size, np.int64)
        for j in range(size):
            b[j] = a[j]
        a = b
    a[size] = v
    return a


@njit(cache=True)
def _heap_pop(hk, hc, size):
    """Remove the head of a heap of ``size`` > 0 entries (the caller read it first)."""
    size -= 1
    k = hk[size]
    c = hc[size]
    i = 0
    while True:
        a = 2 * i + 1
        if a >= size:
            break
        b = a + 1
        if b < size and (hk[b] < hk[a] or (hk[b] == hk[a] and hc[b] < hc[a])):
            a = b
        if hk[a] < k or (hk[a] == k and hc[a] < c):
            hk[i] = hk[a]
            hc[i] = hc[a]
            i = a
        else:
            break
    if size > 0:
        hk[i] = k
        hc[i] = c
    return size


@njit(cache=True)
def _move_ok(o, nx, ny, x, y, d):
    """Is the move from free cell (x, y) in direction d allowed (free target, in the
    grid, no corner cutting)?"""
    tx = x + _NDX[d]
    ty = y + _NDY[d]
    if tx < 0 or tx >= nx or ty < 0 or ty >= ny or o[ty * nx + tx] != 0:
        return False
    if d >= 4:
        return o[y * nx + tx] == 0 and o[ty * nx + x] == 0
    return True


@njit(cache=True)
def repair_field_kernel(occ, field, changed, res, max_work):
    """Repair in place a float32 cost field from one goal cell (metres, flat ``field``
    of the ``(ny, nx)`` grid ``occ``), made in a grid that differs from ``occ`` at the
    flat cells ``changed`` (blocked since, or freed since), so that it holds the costs
    in ``occ`` (each, as a fresh field's, a lower bound within float32 rounding).

    Phase 1 takes, in increasing order of old cost, the cells that may have lost the
    move their old cost came through (neighbours of a newly blocked or invalidated
    cell) and invalidates a cell when no valid neighbour ``u`` with a move allowed in
    ``occ`` supports it (``f[u] + step <= f[v]`` up to rounding). Phase 2 sets them to
    inf and runs one Dijkstra seeded from every valid cell next to an invalidated or
    freed cell, relaxing only improvements (of a cell that stayed valid, only real
    ones, by more than ``2**-19`` of its cost: its value may then stay above a fresh
    field's by up to that, 0.1 mm at 50 m). Returns the number of heap pops, or -1 when
    ``max_work`` pops did not suffice, or phase 1 needed more than half of them (a
    big change: give up early); ``field`` is then half repaired: discard it.
    """
    ny, nx = occ.shape
    n = nx * ny
    o = occ.reshape(n)
    f = field
    steps = (res, res, res, res, res * SQRT2, res * SQRT2, res * SQRT2, res * SQRT2)
    offs = (1, nx, -1, -nx, nx + 1, nx - 1, -nx - 1, 1 - nx)
    mark = np.zeros(n, np.uint8)  # 1: invalid, 2: checked valid, 4: freed, 8: lowered
    hk = np.empty(1024, np.float64)
    hc = np.empty(1024, np.int64)
    size = 0
    work = 0
    inv = np.empty(1024, np.int64)  # the invalidated cells (no O(grid) scan)
    ninv = 0
    # -- phase 1: invalidate what lost its support
    for j in range(changed.shape[0]):
        c = changed[j]
        if o[c] != 0 and f[c] < np.inf:
            mark[c] = 1
            inv = _append(inv, ninv, c)
            ninv += 1
    for j in range(changed.shape[0]):
        c = changed[j]
        if o[c] == 0:
            continue
        cy = c // nx
        cx = c - cy * nx
        for d in range(8):
            x = cx + _NDX[d]
            y = cy + _NDY[d]
            if x < 0 or x >= nx or y < 0 or y >= ny:
                continue
            nb = y * nx + x
            if o[nb] == 0 and mark[nb] == 0 and f[nb] < np.inf:
                hk, hc = _heap_push(hk, hc, size, np.float64(f[nb]), nb)
                size += 1
    while size > 0:
        v = hc[0]
        fv = np.float64(f[v])
        size = _heap_pop(hk, hc, size)
        work += 1
        if 2 * work > max_work:  # phase 1 takes at most half the work
            return -1
        if mark[v] != 0:
            continue
        if fv == 0.0:  # the root
            mark[v] = 2
            continue
        vy = v // nx
        vx = v - vy * nx
        eps = max(1e-4 * res, 1e-6 * fv)
        supported = False
        for d in range(8):
            if not _move_ok(o, nx, ny, vx, vy, d):
                continue
            u = v + offs[d]
            if mark[u] != 1 and np.float64(f[u]) + steps[d] <= fv + eps:
                supported = True
                break
        if supported:
            mark[v] = 2
            continue
        mark[v] = 1
        inv = _append(inv, ninv, v)
        ninv += 1
        for d in range(8):
            x = vx + _NDX[d]
            y = vy + _NDY[d]
            if x < 0 or x >= nx or y < 0 or y >= ny:
                continue
            nb = y * nx + x
            if o[nb] == 0 and mark[nb] == 0 and f[nb] > f[v]:
                hk, hc = _heap_push(hk, hc, size, np.float64(f[nb]), nb)
                size += 1
    # -- phase 2: one Dijkstra from the valid border of the invalidated and freed cells
    for j in range(ninv):
        f[inv[j]] = np.inf
    for j in range(changed.shape[0]):
        c = changed[j]
        if o[c] != 0:
            f[c] = np.inf  # blocked (already inf unless it was invalidated)
        else:
            mark[c] = 4  # freed: to be reached from its neighbours
            inv = _append(inv, ninv, c)
            ninv += 1
    for j in range(ninv):
        c = inv[j]
        if o[c] != 0:
            continue
        cy = c // nx
        cx = c - cy * nx
        for d in range(8):
            if not _move_ok(o, nx, ny, cx, cy, d):
                continue
            u = c + offs[d]
            if mark[u] != 1 and f[u] < np.inf:
                hk, hc = _heap_push(hk, hc, size, np.float64(f[u]), u)
                size += 1
    while size > 0:
        u = hc[0]
        g = hk[0]
        size = _heap_pop(hk, hc, size)
        work += 1
        if work > max_work:
            return -1
        if _lowered32(g) > f[u]:
            continue  # a stale entry
        uy = u // nx
        ux = u - uy * nx
        for d in range(8):
            if not _move_ok(o, nx, ny, ux, uy, d):
                continue
            nb = u + offs[d]
            ng = g + steps[d]
            v = _lowered32(ng)
            if v < f[nb]:
                if mark[nb] & 13 == 0 and ng >= f[nb] * _REPAIR_REAL:
                    continue  # a cell that kept its cost: not a real improvement
                mark[nb] |= 8
                f[nb] = v
                hk, hc = _heap_push(hk, hc, size, ng, nb)
                size += 1
    return work


@njit(cache=True)
def _lowered32(g):
    """``g`` lowered by :data:`_REPAIR_DOWN` and rounded down to float32: a repaired
    cost sums its steps in another order than a fresh field's, and must stay below it."""
    v = g * _REPAIR_DOWN
    r = np.float32(v)
    if r > v:
        r = np.float32(v * _F32_DOWN)
    return r


# ----------------------------------------------------------------------------------------


#: Every kernel of this module and its argument types, callees before their callers.
SIGNATURES: dict[str, str] = {
    "_heap_push": "(float64[::1], int64[::1], int64, float64, int64)",
    "_append": "(int64[::1], int64, int64)",
    "_heap_pop": "(float64[::1], int64[::1], int64)",
    "_move_ok": "(int16[::1], int64, int64, int64, int64, int64)",
    "_lowered32": "(float64,)",
    "repair_field_kernel": "(int16[:, ::1], float32[::1], int64[::1], float64, int64)",
}
