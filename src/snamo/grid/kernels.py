"""All numba kernels of snamo, in one module (numba's on-disk cache is per module).

Two families (notes §8 "Grids and geometry", §6 "Social movability evaluation"):

* Grid search: 8-connected A* (single and multi-goal) and Dijkstra over an
  ``int16`` occupancy array ``occ[iy, ix]`` (blocked iff ``!= 0``), step cost 1
  orthogonal and sqrt(2) diagonal, no corner cutting. The kernels never
  allocate grid-sized arrays: the caller (:class:`snamo.grid.search.GridSearch`)
  owns preallocated buffers, and a per-search *stamp* marks which entries are
  current, so nothing is cleared between searches. The open list is an indexed
  binary heap (decrease-key, so it never holds more than one entry per cell),
  ordered by ``(f asc, g desc, cell index asc)``: fully deterministic.
* Polygon geometry and rasterisation: inflated polygon masks, point-polygon
  distances and the annular-sector containment test of the sensors.

Every ``@njit(cache=True)`` function is compiled lazily, at its first call (nothing
at import time). ``astar_kernel`` and ``dijkstra_kernel`` are called by
:class:`~snamo.grid.search.GridSearch`, which owns their buffers and checks their
inputs. The public geometry functions at the end are thin Python wrappers that coerce
their inputs to contiguous ``float64`` arrays (so each kernel is compiled for one type
signature only) and call the ``_underscored`` kernels.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

SQRT2 = math.sqrt(2.0)
TWO_PI = 2.0 * math.pi

#: Multi-goal A* uses the heuristic ``min over the listed goals of the octile distance``
#: when at most this many goals are listed (blocked ones included: a min over more
#: goals is still admissible), and otherwise the octile distance to the bounding box
#: of the free goals. Both are consistent (a min of, or the distance to a convex set
#: under, the octile norm), so the first goal expanded is an optimal one.
EXACT_GOALS_MAX = 8

#: Tolerances of the sector test: a polygon touching a range circle or a boundary ray
#: of the cone (to within these) counts as inside.
DIST_TOL = 1e-9
ANGLE_TOL = 1e-9

# ----------------------------------------------------------------------------------------
# Indexed binary heap in preallocated arrays
# heap[i]  : cell index at heap slot i;  hf[i], hg[i]: its f and g keys
# pos[c]   : heap slot of cell c (valid while c is open in the current search)
# ----------------------------------------------------------------------------------------


@njit(cache=True)
def _before(fa: float, ga: float, na: int, fb: float, gb: float, nb: int) -> bool:
    """Heap order: smaller f first, then larger g (deeper), then smaller cell index."""
    if fa != fb:
        return fa < fb
    if ga != gb:
        return ga > gb
    return na < nb


@njit(cache=True)
def _sift_up(heap, hf, hg, pos, i):
    n = heap[i]
    f = hf[i]
    g = hg[i]
    while i > 0:
        p = (i - 1) >> 1
        if _before(f, g, n, hf[p], hg[p], heap[p]):
            heap[i] = heap[p]
            hf[i] = hf[p]
            hg[i] = hg[p]
            pos[heap[i]] = i
            i = p
        else:
            break
    heap[i] = n
    hf[i] = f
    hg[i] = g
    pos[n] = i


@njit(cache=True)
def _pop(heap, hf, hg, pos, size):
    """Remove the top entry; bottom-up: hole to a leaf, then sift the last entry up."""
    size -= 1
    if size == 0:
        return 0
    i = 0
    while True:
        c = 2 * i + 1
        if c >= size:
            break
        r = c + 1
        if r < size and _before(hf[r], hg[r], heap[r], hf[c], hg[c], heap[c]):
            c = r
        heap[i] = heap[c]
        hf[i] = hf[c]
        hg[i] = hg[c]
        pos[heap[i]] = i
        i = c
    heap[i] = heap[size]
    hf[i] = hf[size]
    hg[i] = hg[size]
    _sift_up(heap, hf, hg, pos, i)
    return size


# ----------------------------------------------------------------------------------------
# Grid search
#
# Buffers, allocated once by the caller for an n-cell grid (cell c = iy * nx + ix):
#   fbuf float64 (3, n): F_G = cost so far, F_HF / F_HG = f and g keys of heap slot i
#   ibuf int32 (6, n):   I_PARENT, I_STATE (2*stamp = open, 2*stamp+1 = closed, else
#                        unseen), I_POS (heap slot of an open cell), I_HEAP (cell at heap
#                        slot i), I_GOAL_STAMP (== stamp: cell is a goal), I_GOAL_OF (its
#                        index in the goals array)
# Nothing needs clearing between searches as long as each one uses a new stamp (the
# caller counts up and zeroes I_STATE and I_GOAL_STAMP when the count wraps).
# ----------------------------------------------------------------------------------------

F_G, F_HF, F_HG = 0, 1, 2
I_PARENT, I_STATE, I_POS, I_HEAP, I_GOAL_STAMP, I_GOAL_OF = 0, 1, 2, 3, 4, 5
N_FBUF, N_IBUF = 3, 6

_H_NONE = 0  # Dijkstra
_H_EXACT = 1  # min over the (<= EXACT_GOALS_MAX) goals of the octile distance
_H_BOX = 2  # octile distance to the free goals' bounding box
_H_FIELD = 3  # a caller's lower-bound field (e.g. an exact cost-to-go in a freer grid)

# Neighbours: E, N, W, S, then NE, NW, SW, SE (a fixed order: deterministic ties).
_NDX = (1, 0, -1, 0, 1, -1, -1, 1)
_NDY = (0, 1, 0, -1, 1, 1, -1, -1)


@njit(cache=True)
def _octile(dx: int, dy: int) -> float:
    """Octile distance for non-negative cell offsets."""
    if dx > dy:
        return (dx - dy) + SQRT2 * dy
    return (dy - dx) + SQRT2 * dx


@njit(cache=True)
def _heuristic(x, y, c, hmode, goals, k, bx0, by0, bx1, by1, hfield, hscale):
    """Consistent heuristic for cell ``(x, y)`` (flat index ``c``): octile (see
    :data:`EXACT_GOALS_MAX`), or ``hscale * hfield[c]`` for a caller's field."""
    if hmode == _H_NONE:
        return 0.0
    if hmode == _H_FIELD:
        return hfield[c] * hscale
    if hmode == _H_EXACT:
        # min over every listed goal, blocked ones included: a min over more goals is
        # smaller, so still admissible and consistent
        best = _octile(abs(goals[0, 0] - x), abs(goals[0, 1] - y))
        for j in range(1, k):
            h = _octile(abs(goals[j, 0] - x), abs(goals[j, 1] - y))
            if h < best:
                best = h
        return best
    return _octile(max(bx0 - x, 0, x - bx1), max(by0 - y, 0, y - by1))


@njit(cache=True)
def _search(
    occ, sx, sy, hmode, goals, k, bx0, by0, bx1, by1, hfield, hscale, limit, fbuf, ibuf, stamp
):
    """Best-first search core shared by A* and Dijkstra; returns ``(goal cell, expansions)``.

    Stops at the first expanded cell marked as a goal (never, for ``_H_NONE``), or
    when the smallest key exceeds ``limit`` (cells). Returns -1 as the goal cell if
    none was reached. Expanded cells end closed with their exact cost in ``g``.
    """
    ny, nx = occ.shape
    o = occ.reshape(nx * ny)
    g = fbuf[F_G]
    hf = fbuf[F_HF]
    hg = fbuf[F_HG]
    parent = ibuf[I_PARENT]
    state = ibuf[I_STATE]
    pos = ibuf[I_POS]
    heap = ibuf[I_HEAP]
    goal_stamp = ibuf[I_GOAL_STAMP]
    base = 2 * stamp
    closed = base + 1
    offs = (1, nx, -1, -nx, nx + 1, nx - 1, -nx - 1, 1 - nx)
    s = sy * nx + sx
    g[s] = 0.0
    parent[s] = -1
    state[s] = base
    heap[0] = s
    hf[0] = _heuristic(sx, sy, s, hmode, goals, k, bx0, by0, bx1, by1, hfield, hscale)
    hg[0] = 0.0
    pos[s] = 0
    size = 1
    expansions = 0
    while size > 0:
        cur = heap[0]
        if hf[0] > limit:
            break
        size = _pop(heap, hf, hg, pos, size)
        state[cur] = closed
        expansions += 1
        if hmode != _H_NONE and goal_stamp[cur] == stamp:
            return cur, expansions
        cy = cur // nx
        cx = cur - cy * nx
        fe = cx + 1 < nx and o[cur + 1] == 0
        fn = cy + 1 < ny and o[cur + nx] == 0
        fw = cx > 0 and o[cur - 1] == 0
        fs = cy > 0 and o[cur - nx] == 0
        # diagonals: no corner cutting, both orthogonal neighbours must be free
        ok = (
            fe,
            fn,
            fw,
            fs,
            fe and fn and o[cur + nx + 1] == 0,
            fw and fn and o[cur + nx - 1] == 0,
            fw and fs and o[cur - nx - 1] == 0,
            fe and fs and o[cur - nx + 1] == 0,
        )
        gc = g[cur]
        for d in range(8):
            if not ok[d]:
                continue
            nb = cur + offs[d]
            st = state[nb]
            if st == closed:
                continue
            ng = gc + (1.0 if d < 4 else SQRT2)
            if ng > limit:
                continue
            if st == base:
                if ng < g[nb]:
                    g[nb] = ng
                    parent[nb] = cur
                    i = pos[nb]
                    h = _heuristic(
                        cx + _NDX[d], cy + _NDY[d], nb, hmode, goals, k, bx0, by0, bx1, by1,
                        hfield, hscale,
                    )  # fmt: skip
                    hf[i] = ng + h
                    hg[i] = ng
                    _sift_up(heap, hf, hg, pos, i)
            else:
                h = _heuristic(
                    cx + _NDX[d], cy + _NDY[d], nb, hmode, goals, k, bx0, by0, bx1, by1,
                    hfield, hscale,
                )  # fmt: skip
                if h == np.inf:
                    continue  # the field proves the goal unreachable from there
                state[nb] = base
                g[nb] = ng
                parent[nb] = cur
                heap[size] = nb
                hf[size] = ng + h
                hg[size] = ng
                _sift_up(heap, hf, hg, pos, size)
                size += 1
    return -1, expansions


@njit(cache=True)
def _trace_path(parent, goal_cell, nx):
    """Cells ``(k, 2)`` int32 of ``(ix, iy)`` from the search root to ``goal_cell``."""
    k = 0
    c = goal_cell
    while c != -1:
        k += 1
        c = parent[c]
    out = np.empty((k, 2), np.int32)
    c = goal_cell
    i = k - 1
    while c != -1:
        cy = c // nx
        out[i, 0] = c - cy * nx
        out[i, 1] = cy
        c = parent[c]
        i -= 1
    return out


@njit(cache=True)
def astar_kernel(
    occ: np.ndarray,
    sx: int,
    sy: int,
    goals: np.ndarray,
    fbuf: np.ndarray,
    ibuf: np.ndarray,
    stamp: int,
    hfield: np.ndarray,
    hscale: float,
) -> tuple[float, int, np.ndarray, int]:
    """A* from ``(sx, sy)`` to the nearest free cell among ``goals`` ((k, 2) int64 (ix, iy)).

    ``hfield``: empty for the octile heuristic; else a flat float64 lower bound of the
    cost to the goals (``hscale * hfield`` in cells, inf = unreachable), which must be
    consistent, e.g. an exact cost-to-go computed in a grid with fewer blocked cells.

    ``occ``: C-contiguous ``(ny, nx)`` int16, blocked iff != 0. ``fbuf``/``ibuf``: the
    buffers described above; ``stamp`` > 0 and new for these buffers.

    Returns ``(cost in cells or inf, goal index or -1, cells (m, 2) int32 start..goal
    or (0, 2), expansions)``. Goals out of the grid or blocked are ignored; a goal
    listed twice reports its first index.
    """
    ny, nx = occ.shape
    if occ[sy, sx] != 0:
        return np.inf, -1, np.empty((0, 2), np.int32), 0
    goal_stamp = ibuf[I_GOAL_STAMP]
    goal_of = ibuf[I_GOAL_OF]
    k = goals.shape[0]
    nfree = 0
    bx0 = nx
    by0 = ny
    bx1 = -1
    by1 = -1
    for j in range(k):
        gx = goals[j, 0]
        gy = goals[j, 1]
        if gx < 0 or gx >= nx or gy < 0 or gy >= ny or occ[gy, gx] != 0:
            continue
        c = gy * nx + gx
        if goal_stamp[c] == stamp:
            continue
        goal_stamp[c] = stamp
        goal_of[c] = j
        nfree += 1
        bx0 = min(bx0, gx)
        by0 = min(by0, gy)
        bx1 = max(bx1, gx)
        by1 = max(by1, gy)
    if nfree == 0:
        return np.inf, -1, np.empty((0, 2), np.int32), 0
    if hfield.shape[0] > 0:
        hmode = _H_FIELD
        if hfield[sy * nx + sx] == np.inf:
            return np.inf, -1, np.empty((0, 2), np.int32), 0
    else:
        hmode = _H_EXACT if k <= EXACT_GOALS_MAX else _H_BOX
    cell, expansions = _search(
        occ, sx, sy, hmode, goals, k, bx0, by0, bx1, by1, hfield, hscale, np.inf,
        fbuf, ibuf, stamp,
    )  # fmt: skip
    if cell < 0:
        return np.inf, -1, np.empty((0, 2), np.int32), expansions
    cells = _trace_path(ibuf[I_PARENT], cell, nx)
    return fbuf[F_G, cell], np.int64(goal_of[cell]), cells, expansions


@njit(cache=True)
def dijkstra_kernel(
    occ: np.ndarray,
    sx: int,
    sy: int,
    max_cost: float,
    res: float,
    out: np.ndarray,
    fbuf: np.ndarray,
    ibuf: np.ndarray,
    stamp: int,
) -> int:
    """Cost field from ``(sx, sy)`` into flat float64 ``out`` (metres, inf if not reached).

    Cells costing more than ``max_cost`` metres stay inf; all are inf if the start is
    blocked. Same moves and buffers as :func:`astar_kernel`. Returns the expansions.
    """
    ny, nx = occ.shape
    n = nx * ny
    expansions = 0
    if occ[sy, sx] == 0:
        # a hair above max_cost in cells; the exact test, in metres, is below
        limit = max_cost / res * (1.0 + 1e-12) + 1e-12
        _, expansions = _search(
            occ, sx, sy, _H_NONE, np.empty((0, 2), np.int64), 0, 0, 0, 0, 0,
            np.empty(0), 1.0, limit, fbuf, ibuf, stamp,
        )  # fmt: skip
    g = fbuf[F_G]
    state = ibuf[I_STATE]
    closed = 2 * stamp + 1
    for c in range(n):
        v = g[c] * res
        out[c] = v if state[c] == closed and v <= max_cost else np.inf
    return expansions


# ----------------------------------------------------------------------------------------
# Polygon geometry
# ----------------------------------------------------------------------------------------


@njit(cache=True)
def _ring_len(verts) -> int:
    """Number of distinct ring vertices (drops a closing duplicate of the first)."""
    n = verts.shape[0]
    if n > 1 and verts[0, 0] == verts[n - 1, 0] and verts[0, 1] == verts[n - 1, 1]:
        n -= 1
    return n


@njit(cache=True)
def _inside(x, y, verts, n) -> bool:
    """Even-odd (crossing number) point-in-polygon test."""
    inside = False
    j = n - 1
    for i in range(n):
        yi = verts[i, 1]
        yj = verts[j, 1]
        if (yi > y) != (yj > y):
            xi = verts[i, 0]
            xj = verts[j, 0]
            if x < xi + (y - yi) * (xj - xi) / (yj - yi):
                inside = not inside
        j = i
    return inside


@njit(cache=True)
def _seg_dist2(px, py, ax, ay, bx, by) -> float:
    """Squared distance from a point to segment ``ab``."""
    dx = bx - ax
    dy = by - ay
    l2 = dx * dx + dy * dy
    t = 0.0
    if l2 > 0.0:
        t = ((px - ax) * dx + (py - ay) * dy) / l2
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
    qx = ax + t * dx - px
    qy = ay + t * dy - py
    return qx * qx + qy * qy


@njit(cache=True)
def _boundary_dist2(x, y, verts, n) -> float:
    best = np.inf
    j = n - 1
    for i in range(n):
        d2 = _seg_dist2(x, y, verts[j, 0], verts[j, 1], verts[i, 0], verts[i, 1])
        if d2 < best:
            best = d2
        j = i
    return best


@njit(cache=True)
def _wrap(a) -> float:
    """Wrap an angle to (-pi, pi]."""
    a = a + math.pi
    a = a - TWO_PI * math.floor(a / TWO_PI)  # [0, 2 pi]
    if a <= 0.0:
        a += TWO_PI
    return a - math.pi


@njit(cache=True)
def _bearing_lift(x, y, verts, n):
    """Range ``(lo, hi)`` of the continuous bearing of the ring as seen from ``(x, y)``.

    Walks the ring accumulating the signed angle each edge subtends (< pi in size
    unless the point is on the edge). For a point outside the polygon the walk
    closes (winding 0) and the polygon's bearings are exactly the arc ``[lo, hi]``
    (mod 2 pi): each edge sweeps the minor arc between its end bearings, and the
    extremes are at vertices. ``hi - lo >= 2 pi`` means every direction is covered.
    """
    t0 = math.atan2(verts[0, 1] - y, verts[0, 0] - x)
    phi = t0
    lo = t0
    hi = t0
    prev = t0
    for i in range(1, n + 1):
        k = i if i < n else 0
        t = math.atan2(verts[k, 1] - y, verts[k, 0] - x)
        d = t - prev
        if d > math.pi:
            d -= TWO_PI
        elif d <= -math.pi:
            d += TWO_PI
        phi += d
        if phi < lo:
            lo = phi
        if phi > hi:
            hi = phi
        prev = t
    return lo, hi


@njit(cache=True)
def _insertion_sort(a, m):
    for i in range(1, m):
        v = a[i]
        j = i - 1
        while j >= 0 and a[j] > v:
            a[j + 1] = a[j]
            j -= 1
        a[j + 1] = v


@njit(cache=True)
def _inflated_polygon_mask(verts, xmin, ymin, res, ix0, iy0, nxw, nyw, radius):
    mask = np.zeros((nyw, nxw), np.bool_)
    n = _ring_len(verts)
    if n == 0 or nxw <= 0 or nyw <= 0:
        return mask
    # 1. Interior (even-odd) by scanlines through the cell centres; the crossing
    #    abscissae are computed exactly as in _inside, so both agree cell by cell.
    if n >= 3:
        xs = np.empty(n, np.float64)
        for r in range(nyw):
            y = ymin + (iy0 + r + 0.5) * res
            m = 0
            j = n - 1
            for i in range(n):
                yi = verts[i, 1]
                yj = verts[j, 1]
                if (yi > y) != (yj > y):
                    xi = verts[i, 0]
                    xj = verts[j, 0]
                    xs[m] = xi + (y - yi) * (xj - xi) / (yj - yi)
                    m += 1
                j = i
            if m == 0:
                continue
            _insertion_sort(xs, m)
            k = 0
            for c in range(nxw):
                x = xmin + (ix0 + c + 0.5) * res
                while k < m and xs[k] <= x:
                    k += 1
                if k == m:
                    break
                if k & 1:
                    mask[r, c] = True
    # 2. Cells within radius of an edge: scan each edge's inflated bounding box.
    if radius < 0.0:
        return mask
    r2 = radius * radius
    j = n - 1
    for i in range(n):
        ax = verts[j, 0]
        ay = verts[j, 1]
        bx = verts[i, 0]
        by = verts[i, 1]
        j = i
        c0 = max(0, math.floor((min(ax, bx) - radius - xmin) / res - 0.5) - ix0 - 1)
        c1 = min(nxw - 1, math.ceil((max(ax, bx) + radius - xmin) / res - 0.5) - ix0 + 1)
        r0 = max(0, math.floor((min(ay, by) - radius - ymin) / res - 0.5) - iy0 - 1)
        r1 = min(nyw - 1, math.ceil((max(ay, by) + radius - ymin) / res - 0.5) - iy0 + 1)
        for r in range(r0, r1 + 1):
            y = ymin + (iy0 + r + 0.5) * res
            for c in range(c0, c1 + 1):
                if mask[r, c]:
                    continue
                x = xmin + (ix0 + c + 0.5) * res
                if _seg_dist2(x, y, ax, ay, bx, by) <= r2:
                    mask[r, c] = True
    return mask


@njit(cache=True)
def _points_polygon_distance(px, py, verts):
    m = px.shape[0]
    out = np.empty(m, np.float64)
    n = _ring_len(verts)
    for i in range(m):
        if n >= 3 and _inside(px[i], py[i], verts, n):
            out[i] = 0.0
        elif n == 0:
            out[i] = np.inf
        else:
            out[i] = math.sqrt(_boundary_dist2(px[i], py[i], verts, n))
    return out


@njit(cache=True)
def _points_in_polygon(px, py, verts):
    m = px.shape[0]
    out = np.zeros(m, np.bool_)
    n = _ring_len(verts)
    if n < 3:
        return out
    for i in range(m):
        out[i] = _inside(px[i], py[i], verts, n)
    return out


@njit(cache=True)
def _polygon_in_sector_many(px, py, yaw, verts, rmin, rmax, fov):
    m = px.shape[0]
    out = np.zeros(m, np.bool_)
    n = _ring_len(verts)
    if n == 0:
        return out
    full = fov >= TWO_PI - ANGLE_TOL
    half = 0.5 * fov
    rmax2 = (rmax + DIST_TOL) ** 2
    for i in range(m):
        x = px[i]
        y = py[i]
        # A sensor inside (or on the boundary of) the polygon never sees it whole.
        if _inside(x, y, verts, n):
            continue
        d2 = _boundary_dist2(x, y, verts, n)
        if d2 <= 0.0:
            continue
        # Nearest point (on an edge, possibly mid-edge) must be beyond rmin.
        if math.sqrt(d2) < rmin - DIST_TOL:
            continue
        # Farthest point of a polygon from a point is a vertex.
        far = False
        for k in range(n):
            dx = verts[k, 0] - x
            dy = verts[k, 1] - y
            if dx * dx + dy * dy > rmax2:
                far = True
                break
        if far:
            continue
        if full:
            out[i] = True
            continue
        # Angular: the boundary's bearings form the arc [lo, hi] (exact, edges included,
        # so an edge crossing the excluded wedge of a fov > pi cone is caught); it must
        # fit in [yaw - fov/2, yaw + fov/2] modulo 2 pi.
        lo, hi = _bearing_lift(x, y, verts, n)
        span = hi - lo
        if span > fov + ANGLE_TOL:
            continue
        s = lo - (yaw[i] - half)
        s = s - TWO_PI * math.floor(s / TWO_PI)  # [0, 2 pi]
        if s > TWO_PI - ANGLE_TOL:
            s -= TWO_PI
        out[i] = s + span <= fov + ANGLE_TOL
    return out


@njit(cache=True)
def _bearing_span_many(px, py, verts):
    m = px.shape[0]
    yaw = np.zeros(m, np.float64)
    span = np.zeros(m, np.float64)
    n = _ring_len(verts)
    if n == 0:
        return yaw, span
    for i in range(m):
        lo, hi = _bearing_lift(px[i], py[i], verts, n)
        yaw[i] = _wrap(0.5 * (lo + hi))
        span[i] = hi - lo
    return yaw, span


# ----------------------------------------------------------------------------------------
# Public wrappers (coerce inputs, then call the kernels)
# ----------------------------------------------------------------------------------------


def _verts(verts: np.ndarray) -> np.ndarray:
    v = np.ascontiguousarray(verts, dtype=np.float64)
    if v.ndim != 2 or v.shape[1] != 2:
        raise ValueError(f"polygon vertices must be an (n, 2) array, got shape {v.shape}")
    return v


def _vec(a: np.ndarray | float, m: int | None = None) -> np.ndarray:
    """A contiguous float64 vector; a scalar is broadcast to length ``m`` when given."""
    v = np.asarray(a, dtype=np.float64)
    if v.ndim == 0 and m is not None:
        return np.full(m, float(v))
    v = np.ascontiguousarray(v.reshape(-1))
    if m is not None and v.shape[0] != m:
        raise ValueError(f"expected {m} values, got {v.shape[0]}")
    return v


def inflated_polygon_mask(
    verts: np.ndarray,
    xmin: float,
    ymin: float,
    res: float,
    ix0: int,
    iy0: int,
    nxw: int,
    nyw: int,
    radius: float,
) -> np.ndarray:
    """Boolean ``(nyw, nxw)`` window (cells from ``(ix0, iy0)``): centre within ``radius``.

    A cell is True when its centre ``(xmin + (ix + .5) res, ymin + (iy + .5) res)`` is
    inside the polygon (even-odd rule; any simple polygon; ``verts`` an open or closed
    ring) or at distance ``<= radius`` from its boundary. ``radius = 0`` rasterises
    the centres inside (and exactly on) the polygon. Cost: O(window + sum over edges
    of their inflated bounding boxes).
    """
    return _inflated_polygon_mask(
        _verts(verts),
        float(xmin),
        float(ymin),
        float(res),
        int(ix0),
        int(iy0),
        int(nxw),
        int(nyw),
        float(radius),
    )


def points_polygon_distance(px: np.ndarray, py: np.ndarray, verts: np.ndarray) -> np.ndarray:
    """Euclidean distance ``(m,)`` from each point to the polygon (0 inside, even-odd)."""
    x = _vec(px)
    return _points_polygon_distance(x, _vec(py, x.shape[0]), _verts(verts))


def points_in_polygon(px: np.ndarray, py: np.ndarray, verts: np.ndarray) -> np.ndarray:
    """Even-odd point-in-polygon test ``(m,)`` bool (boundary points: either answer)."""
    x = _vec(px)
    return _points_in_polygon(x, _vec(py, x.shape[0]), _verts(verts))


def polygon_in_sector_many(
    px: np.ndarray,
    py: np.ndarray,
    yaw: np.ndarray | float,
    verts: np.ndarray,
    rmin: float,
    rmax: float,
    fov: float,
) -> np.ndarray:
    """For each sensor pose ``(px[i], py[i], yaw[i])``: is the WHOLE polygon in its cone?

    The cone is the annular sector ``rmin <= dist <= rmax``, ``|bearing - yaw| <= fov/2``
    (``fov`` the full opening, ``0 < fov <= 2 pi``); boundaries count as inside to
    within :data:`DIST_TOL` / :data:`ANGLE_TOL`. A sensor inside or on the polygon
    never sees it whole. Exact for any simple polygon and any fov: the nearest point
    may be mid-edge (inner disc), the farthest is a vertex, and the angular test uses
    the exact bearing arc of the boundary (so an edge crossing the excluded wedge of a
    fov > pi cone with both ends outside it is rejected). ``yaw`` may be a scalar.
    """
    x = _vec(px)
    return _polygon_in_sector_many(
        x,
        _vec(py, x.shape[0]),
        _vec(yaw, x.shape[0]),
        _verts(verts),
        float(rmin),
        float(rmax),
        float(fov),
    )


def polygon_bearing_span_many(
    px: np.ndarray, py: np.ndarray, verts: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``(yaw, span)``: bisector and width of the smallest bearing arc holding the polygon.

    Seen from each point (outside the polygon), the polygon fits a cone of opening
    ``fov`` iff ``span <= fov``, and then with heading ``yaw``. For points inside the
    polygon ``span >= 2 pi`` and ``yaw`` is meaningless.
    """
    x = _vec(px)
    return _bearing_span_many(x, _vec(py, x.shape[0]), _verts(verts))


def centring_yaw_many(px: np.ndarray, py: np.ndarray, verts: np.ndarray) -> np.ndarray:
    """Heading ``(m,)`` in (-pi, pi] that centres the polygon in a cone at each point.

    The bisector of the smallest angular interval containing the polygon's bearings.
    Computed from the continuous bearing along the boundary (not just the vertex
    bearings): identical for convex polygons, and still right for non-convex ones
    whose bearing arc exceeds pi (where the largest gap between vertex bearings can
    lie *inside* the polygon's arc).
    """
    return polygon_bearing_span_many(px, py, verts)[0]
