"""The sweep rule's screen (:mod:`snamo.world.sweep`) for many small tests at once: the
``stilman`` planner's manipulation search checks each transition of a held obstacle
(its shrunk footprint's convex sweep must meet no other entity, the robot's disc
swept along a translation must stay ``d`` from every other entity) against the
entities' pieces (:class:`snamo.geometry.PieceTree`).

Each test is answered *clear*, *hit* or *undecided*: clear or hit only when the
answer holds with a margin ``eps`` (a separating axis wider than ``eps``, an overlap
deeper than ``eps`` on every axis, a distance farther than ``d + eps`` or nearer than
``d - eps``), so that it is the answer of the exact predicates (GEOS ``intersects``,
``dwithin``) whatever the rounding; the caller asks those for the undecided ones.
Pieces that are not convex, or have holes, are undecided whenever their boxes meet
the test's.

Self-contained (see :mod:`snamo.grid.kernels`): the kernels read only this module's
names, ``numpy`` and ``math``; :data:`SIGNATURES` gives each its one type signature.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

CLEAR = 0
HIT = 1
UNDECIDED = 2


@njit(cache=True)
def _axis_gap(av, a0, a1, bv, b0, b1, nx, ny):
    """The gap between the projections of rings ``av[a0:a1]`` and ``bv[b0:b1]`` on the
    unit axis (nx, ny): positive when they are apart by that much, negative when they
    overlap."""
    amin = np.inf
    amax = -np.inf
    for i in range(a0, a1):
        p = av[i, 0] * nx + av[i, 1] * ny
        amin = min(amin, p)
        amax = max(amax, p)
    bmin = np.inf
    bmax = -np.inf
    for i in range(b0, b1):
        p = bv[i, 0] * nx + bv[i, 1] * ny
        bmin = min(bmin, p)
        bmax = max(bmax, p)
    return max(bmin - amax, amin - bmax)


@njit(cache=True)
def _sat(av, a0, a1, bv, b0, b1, eps):
    """Two convex rings: CLEAR (an edge normal separates them by more than ``eps``),
    HIT (they overlap by more than ``eps`` on every edge normal) or UNDECIDED."""
    best = -np.inf
    for side in range(2):
        v = av if side == 0 else bv
        s0 = a0 if side == 0 else b0
        s1 = a1 if side == 0 else b1
        n = s1 - s0
        for i in range(n):
            j = s0 + i
            k = s0 + (i + 1) % n
            ex = v[k, 0] - v[j, 0]
            ey = v[k, 1] - v[j, 1]
            ln = math.hypot(ex, ey)
            if ln < 1e-12:
                continue
            g = _axis_gap(av, a0, a1, bv, b0, b1, ey / ln, -ex / ln)
            if g > eps:
                return CLEAR
            best = max(best, g)
    if best < -eps:
        return HIT
    return UNDECIDED


@njit(cache=True)
def _seg_seg_dist(ax, ay, bx, by, cx, cy, dx, dy):
    """Distance between segments ab and cd (0 when they cross)."""
    # crossing test (proper or touching)
    d1 = (dx - cx) * (ay - cy) - (dy - cy) * (ax - cx)
    d2 = (dx - cx) * (by - cy) - (dy - cy) * (bx - cx)
    d3 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    d4 = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax)
    if ((d1 > 0 and d2 < 0) or (d1 < 0 and d2 > 0)) and (
        (d3 > 0 and d4 < 0) or (d3 < 0 and d4 > 0)
    ):
        return 0.0
    best = np.inf
    for t in range(4):
        if t == 0:
            px, py, qx, qy, rx, ry = ax, ay, cx, cy, dx, dy
        elif t == 1:
            px, py, qx, qy, rx, ry = bx, by, cx, cy, dx, dy
        elif t == 2:
            px, py, qx, qy, rx, ry = cx, cy, ax, ay, bx, by
        else:
            px, py, qx, qy, rx, ry = dx, dy, ax, ay, bx, by
        ex = rx - qx
        ey = ry - qy
        l2 = ex * ex + ey * ey
        u = 0.0
        if l2 > 0.0:
            u = min(1.0, max(0.0, ((px - qx) * ex + (py - qy) * ey) / l2))
        best = min(best, math.hypot(px - (qx + u * ex), py - (qy + u * ey)))
    return best


@njit(cache=True)
def _inside(x, y, v, s0, s1):
    """Even-odd point-in-ring test of ring ``v[s0:s1]``."""
    inside = False
    n = s1 - s0
    j = s1 - 1
    for i in range(s0, s1):
        xi, yi = v[i, 0], v[i, 1]
        xj, yj = v[j, 0], v[j, 1]
        if (yi > y) != (yj > y) and x < (xj - xi) * (y - yi) / (yj - yi) + xi:
            inside = not inside
        j = i
    return inside and n >= 3


@njit(cache=True)
def _box(v, s0, s1):
    x0 = np.inf
    y0 = np.inf
    x1 = -np.inf
    y1 = -np.inf
    for i in range(s0, s1):
        x0 = min(x0, v[i, 0])
        y0 = min(y0, v[i, 1])
        x1 = max(x1, v[i, 0])
        y1 = max(y1, v[i, 1])
    return x0, y0, x1, y1


@njit(cache=True)
def _apart(boxes, j, x0, y0, x1, y1, eps):
    """Is piece ``j``'s bounding box farther than ``eps`` from the box (x0, y0, x1, y1)?"""
    return (
        boxes[j, 0] > x1 + eps
        or boxes[j, 2] < x0 - eps
        or boxes[j, 1] > y1 + eps
        or boxes[j, 3] < y0 - eps
    )


@njit(cache=True)
def sweep_screen(rings, ring_at, pv, piece_at, owner, convex, boxes, exclude, eps, out):
    """Each convex ring ``rings[ring_at[i]:ring_at[i + 1]]`` against every piece
    ``pv[piece_at[j]:piece_at[j + 1]]`` whose owner is not ``exclude``: ``out[i]`` is
    HIT if one piece surely meets it, else UNDECIDED if one may, else CLEAR."""
    m = ring_at.shape[0] - 1
    for i in range(m):
        r0 = ring_at[i]
        r1 = ring_at[i + 1]
        x0, y0, x1, y1 = _box(rings, r0, r1)
        res = CLEAR
        for j in range(owner.shape[0]):
            if owner[j] == exclude or _apart(boxes, j, x0, y0, x1, y1, eps):
                continue
            if not convex[j]:
                res = UNDECIDED
                continue
            st = _sat(rings, r0, r1, pv, piece_at[j], piece_at[j + 1], eps)
            if st == HIT:
                res = HIT
                break
            if st == UNDECIDED:
                res = UNDECIDED
        out[i] = res


@njit(cache=True)
def segment_screen(segs, pv, piece_at, owner, convex, boxes, exclude, d, eps, out):
    """Each segment ``segs[i] = (ax, ay, bx, by)`` against every piece whose owner is
    not ``exclude``: ``out[i]`` is HIT if one piece is surely nearer than ``d``, else
    UNDECIDED if one may be, else CLEAR (every piece farther than ``d + eps``)."""
    for i in range(segs.shape[0]):
        ax, ay, bx, by = segs[i, 0], segs[i, 1], segs[i, 2], segs[i, 3]
        x0 = min(ax, bx) - d
        x1 = max(ax, bx) + d
        y0 = min(ay, by) - d
        y1 = max(ay, by) + d
        res = CLEAR
        for j in range(owner.shape[0]):
            if owner[j] == exclude or _apart(boxes, j, x0, y0, x1, y1, eps):
                continue
            if not convex[j]:
                res = UNDECIDED
                continue
            p0 = piece_at[j]
            p1 = piece_at[j + 1]
            dist = np.inf
            if _inside(ax, ay, pv, p0, p1):
                dist = 0.0
            else:
                n = p1 - p0
                for k in range(n):
                    a = p0 + k
                    b = p0 + (k + 1) % n
                    dist = min(
                        dist,
                        _seg_seg_dist(ax, ay, bx, by, pv[a, 0], pv[a, 1], pv[b, 0], pv[b, 1]),
                    )
            if dist < d - eps:
                res = HIT
                break
            if dist <= d + eps:
                res = UNDECIDED
        out[i] = res


SIGNATURES: dict[str, str] = {
    "_axis_gap": (
        "(float64[:, ::1], int64, int64, float64[:, ::1], int64, int64, float64, float64)"
    ),
    "_sat": "(float64[:, ::1], int64, int64, float64[:, ::1], int64, int64, float64)",
    "_seg_seg_dist": ("(float64, float64, float64, float64, float64, float64, float64, float64)"),
    "_inside": "(float64, float64, float64[:, ::1], int64, int64)",
    "_box": "(float64[:, ::1], int64, int64)",
    "_apart": "(float64[:, ::1], int64, float64, float64, float64, float64, float64)",
    "sweep_screen": (
        "(float64[:, ::1], int64[::1], float64[:, ::1], int64[::1], int64[::1], "
        "boolean[::1], float64[:, ::1], int64, float64, int8[::1])"
    ),
    "segment_screen": (
        "(float64[:, ::1], float64[:, ::1], int64[::1], int64[::1], boolean[::1], "
        "float64[:, ::1], int64, float64, float64, int8[::1])"
    ),
}
