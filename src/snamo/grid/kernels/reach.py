"""Reachability on the occupancy grid with one entity moved: the release test of the
``stilman`` planner's manipulation search (:mod:`snamo.planners.stilman`), which asks
it once per configuration it pops.

The grid is ``base`` (the counts of every entity but the moved one) plus the moved
entity's inflated mask ``mask`` (a window whose corner is cell ``(ix0, iy0)``): a cell
is blocked iff its count is non-zero or the mask covers it. The question is whether
a grid path joins a point's attached cell (the nearest free cell of the point's cell
and its 2-ring, as :func:`snamo.planners.transit.attach` without ``clear``) to a free
one of two goal cells or to a cell of a ``region`` (a free-space component of the
grid before the move: Stilman's target component), with the moves of
:mod:`snamo.grid.kernels.search` (8-connected, no corner cutting). A breadth-first
flood that stops at the first goal gives the answer A* gives (a path or none), without
its heap or costs; :func:`flood_kernel` marks a component (the region) with the same
moves. :func:`closed_kernel` proves a no from an earlier one of the same search (the
closed set that flood marked, and what the change of the mask opened), without the
flood.

Self-contained (see :mod:`snamo.grid.kernels`): the kernels read only this module's
names, ``numpy`` and ``math``; :data:`SIGNATURES` gives each its one type signature.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: The 2-ring offsets ``(dx, dy)`` of an attachment, nearest first (ties: dy, then dx),
#: as :mod:`snamo.planners.transit` orders them.
RING2 = np.array(
    sorted(
        ((dx, dy) for dx in range(-2, 3) for dy in range(-2, 3)),
        key=lambda d: (d[0] * d[0] + d[1] * d[1], d[1], d[0]),
    ),
    dtype=np.int64,
)


@njit(cache=True)
def _blocked(base, mask, ix0, iy0, x, y):
    """Is cell (x, y) blocked: a count in ``base`` or the moved entity's mask?"""
    if base[y, x] != 0:
        return True
    mx = x - ix0
    my = y - iy0
    return 0 <= mx < mask.shape[1] and 0 <= my < mask.shape[0] and mask[my, mx]


@njit(cache=True)
def _move_ok(base, mask, ix0, iy0, cx, cy, x, y):
    """May the robot step from cell (cx, cy) to its neighbour (x, y): (x, y) free and,
    on a diagonal, neither cell beside the step blocked (no corner cut)."""
    if _blocked(base, mask, ix0, iy0, x, y):
        return False
    if x != cx and y != cy:
        return not (_blocked(base, mask, ix0, iy0, x, cy) or _blocked(base, mask, ix0, iy0, cx, y))
    return True


@njit(cache=True)
def _attach(base, mask, ix0, iy0, xmin, ymin, res, px, py, ring):
    """The flat index of the free cell nearest to (px, py) among its cell and that
    cell's 2-ring (its own cell first when free; else the least distance to a cell
    centre, ties to the least ix, then iy), or -1."""
    ny, nx = base.shape
    fx = min(max((px - xmin) / res, 0.0), nx - 1.0)
    fy = min(max((py - ymin) / res, 0.0), ny - 1.0)
    ix = math.floor(fx)
    iy = math.floor(fy)
    if not _blocked(base, mask, ix0, iy0, ix, iy):
        return iy * nx + ix
    best = -1
    bd = np.inf
    bx = 0
    by = 0
    for k in range(ring.shape[0]):
        dx = ring[k, 0]
        dy = ring[k, 1]
        if dx == 0 and dy == 0:
            continue
        cx = ix + dx
        cy = iy + dy
        if cx < 0 or cy < 0 or cx >= nx or cy >= ny:
            continue
        if _blocked(base, mask, ix0, iy0, cx, cy):
            continue
        wx = xmin + (cx + 0.5) * res
        wy = ymin + (cy + 0.5) * res
        d = math.hypot(wx - px, wy - py)
        if d < bd or (d == bd and (cx < bx or (cx == bx and cy < by))):
            bd = d
            bx = cx
            by = cy
            best = cy * nx + cx
    return best


@njit(cache=True)
def _ends(base, mask, ix0, iy0, xmin, ymin, res, px, py, gx, gy, tx, ty, ring):
    """A reach test's ends: the point's attached cell (-1: none), the target cell (-1
    when blocked) and the goal's attached cell (the target's when the goal attaches
    nowhere), flat indices."""
    nx = base.shape[1]
    start = _attach(base, mask, ix0, iy0, xmin, ymin, res, px, py, ring)
    t1 = ty * nx + tx
    if _blocked(base, mask, ix0, iy0, tx, ty):
        t1 = -1
    t2 = _attach(base, mask, ix0, iy0, xmin, ymin, res, gx, gy, ring)
    if t2 < 0:
        t2 = t1
    return start, t1, t2


@njit(cache=True)
def _spread(base, mask, ix0, iy0, cx, cy, kseen, kstamp, seen, stamp, queue, tail):
    """Queue the cells one move from ``(cx, cy)`` that are neither in ``K`` (marked
    ``kstamp`` in ``kseen``) nor seen (``stamp`` in ``seen``), marking them seen; the
    queue's new length."""
    ny, nx = base.shape
    for dy in range(-1, 2):
        for dx in range(-1, 2):
            if dx == 0 and dy == 0:
                continue
            x = cx + dx
            y = cy + dy
            if x < 0 or y < 0 or x >= nx or y >= ny:
                continue
            k = y * nx + x
            if kseen[k] == kstamp or seen[k] == stamp:
                continue
            if not _move_ok(base, mask, ix0, iy0, cx, cy, x, y):
                continue
            seen[k] = stamp
            queue[tail] = k
            tail += 1
    return tail


@njit(cache=True)
def reach_kernel(
    base, mask, ix0, iy0, xmin, ymin, res, px, py, gx, gy, tx, ty, region, nregion, ring,
    seen, stamp, queue,
):  # fmt: skip
    """Is a free one of the cell ``(tx, ty)``, the goal point ``(gx, gy)``'s attached
    cell (the target's own when the goal attaches nowhere) and the cells of ``region``
    (one boolean per cell, flat; ``nregion``: how many, 0 for none) reachable from the
    point ``(px, py)``'s attached cell?
    Returns ``(reached, cells visited)``. ``seen``: one int32 per cell, current where it
    equals ``stamp`` (never cleared); ``queue``: one int64 per cell."""
    nx = base.shape[1]
    start, t1, t2 = _ends(base, mask, ix0, iy0, xmin, ymin, res, px, py, gx, gy, tx, ty, ring)
    if start < 0:
        return False, 0
    if t1 < 0 and t2 < 0 and nregion == 0:
        return False, 0
    head = 0
    tail = 1
    queue[0] = start
    seen[start] = stamp
    while head < tail:
        c = queue[head]
        head += 1
        if c == t1 or c == t2 or region[c]:  # noqa: SIM109 (a compiled kernel: no tuple)
            return True, head
        cy = c // nx
        cx = c - cy * nx
        # no K here: ``seen`` stands in for it (the same test twice)
        tail = _spread(base, mask, ix0, iy0, cx, cy, seen, stamp, seen, stamp, queue, tail)
    return False, head


@njit(cache=True)
def flood_kernel(occ, sx, sy, out, queue):
    """Mark in ``out`` (one boolean per cell, flat, cleared by the caller) the cells
    joined to the cell ``(sx, sy)`` in ``occ`` (blocked where non-zero) by the moves of
    :func:`reach_kernel`; none when that cell is blocked. Returns the cells marked."""
    ny, nx = occ.shape
    if sx < 0 or sy < 0 or sx >= nx or sy >= ny or occ[sy, sx] != 0:
        return 0
    start = sy * nx + sx
    head = 0
    tail = 1
    queue[0] = start
    out[start] = True
    while head < tail:
        c = queue[head]
        head += 1
        cy = c // nx
        cx = c - cy * nx
        for dy in range(-1, 2):
            for dx in range(-1, 2):
                if dx == 0 and dy == 0:
                    continue
                x = cx + dx
                y = cy + dy
                if x < 0 or y < 0 or x >= nx or y >= ny:
                    continue
                k = y * nx + x
                if out[k] or occ[y, x] != 0:
                    continue
                if dx != 0 and dy != 0 and (occ[cy, x] != 0 or occ[y, cx] != 0):
                    continue
                out[k] = True
                queue[tail] = k
                tail += 1
    return tail


@njit(cache=True)
def closed_kernel(
    base, mask, ix0, iy0, prev, qx0, qy0, xmin, ymin, res, px, py, gx, gy, tx, ty, region,
    nregion, ring, kseen, kstamp, seen, stamp, queue,
):  # fmt: skip
    """A no of :func:`reach_kernel` (same grid, point, goals and region) proved from an
    earlier one: ``K``, the cells marked ``kstamp`` in ``kseen``, free and closed (no
    move leaves it) in ``base`` plus the mask ``prev`` (corner ``(qx0, qy0)``), holding
    no goal of these tests (the target, the region's cells) but perhaps the goal's
    attached cell. With ``mask`` instead of ``prev``, a move leaves ``K`` only from a
    cell ``prev`` covered and ``mask`` leaves free (a freed cell) or next to one (the
    moves' cells and corners); the moves of those cells of ``K`` are tried, and a
    flood (marked ``stamp`` in ``seen``, as the cells of ``K`` tried) from the cells
    out of ``K`` they enter adds what the change opened. When that flood pops no goal
    and the point's attached cell is in ``K`` or in it, the point's component is in
    the closed set they make, which holds no goal: no. Returns ``(code, cells)``:
    code 0 no (the flood's cells are then added to ``K``, free and closed with
    ``mask``: the caller's ``prev`` becomes ``mask``), 1 not proved (ask
    :func:`reach_kernel`), 2 no without a proof (the point attaches nowhere, or no goal
    is left: :func:`reach_kernel`'s no too; ``K`` is closed with ``prev`` only, which
    stays); cells: the freed ones, the cells of ``K`` tried and those the flood popped."""
    ny, nx = base.shape
    start, t1, t2 = _ends(base, mask, ix0, iy0, xmin, ymin, res, px, py, gx, gy, tx, ty, ring)
    if start < 0:
        return 2, 0
    if t1 < 0 and t2 < 0 and nregion == 0:
        return 2, 0
    if (t1 >= 0 and kseen[t1] == kstamp) or (t2 >= 0 and kseen[t2] == kstamp):
        return 1, 0
    scan = 0
    tail = 0
    for fy in range(qy0, min(qy0 + prev.shape[0], ny)):
        for fx in range(qx0, min(qx0 + prev.shape[1], nx)):
            if not prev[fy - qy0, fx - qx0] or _blocked(base, mask, ix0, iy0, fx, fy):
                continue
            scan += 1  # a cell the change freed: moves may leave K from it or next to it
            for ey in range(-1, 2):
                for ex in range(-1, 2):
                    cx = fx + ex
                    cy = fy + ey
                    if cx < 0 or cy < 0 or cx >= nx or cy >= ny:
                        continue
                    p = cy * nx + cx
                    if kseen[p] != kstamp or seen[p] == stamp:
                        continue
                    if _blocked(base, mask, ix0, iy0, cx, cy):
                        continue
                    seen[p] = stamp  # a cell of K whose moves are tried once
                    scan += 1
                    tail = _spread(base, mask, ix0, iy0, cx, cy, kseen, kstamp, seen, stamp,
                                   queue, tail)  # fmt: skip
    head = 0
    while head < tail:
        c = queue[head]
        head += 1
        if c == t1 or c == t2 or region[c]:  # noqa: SIM109 (a compiled kernel: no tuple)
            return 1, scan + head
        cy = c // nx
        cx = c - cy * nx
        tail = _spread(base, mask, ix0, iy0, cx, cy, kseen, kstamp, seen, stamp, queue, tail)
    if kseen[start] != kstamp and seen[start] != stamp:
        return 1, scan + head
    for i in range(tail):
        kseen[queue[i]] = kstamp
    return 0, scan + head


SIGNATURES: dict[str, str] = {
    "_blocked": "(int16[:, ::1], boolean[:, ::1], int64, int64, int64, int64)",
    "_move_ok": "(int16[:, ::1], boolean[:, ::1], int64, int64, int64, int64, int64, int64)",
    "_attach": (
        "(int16[:, ::1], boolean[:, ::1], int64, int64, float64, float64, float64, "
        "float64, float64, int64[:, ::1])"
    ),
    "_ends": (
        "(int16[:, ::1], boolean[:, ::1], int64, int64, float64, float64, float64, "
        "float64, float64, float64, float64, int64, int64, int64[:, ::1])"
    ),
    "_spread": (
        "(int16[:, ::1], boolean[:, ::1], int64, int64, int64, int64, int32[::1], int32, "
        "int32[::1], int32, int64[::1], int64)"
    ),
    "reach_kernel": (
        "(int16[:, ::1], boolean[:, ::1], int64, int64, float64, float64, float64, "
        "float64, float64, float64, float64, int64, int64, boolean[::1], int64, "
        "int64[:, ::1], int32[::1], int32, int64[::1])"
    ),
    "flood_kernel": "(int16[:, ::1], int64, int64, boolean[::1], int64[::1])",
    "closed_kernel": (
        "(int16[:, ::1], boolean[:, ::1], int64, int64, boolean[:, ::1], int64, int64, "
        "float64, float64, float64, float64, float64, float64, float64, int64, int64, "
        "boolean[::1], int64, int64[:, ::1], int32[::1], int32, int32[::1], int32, "
        "int64[::1])"
    ),
}
