"""Polygon geometry kernels: inflated polygon masks, point-polygon distances, and the
annular-sector containment test of the sensors (notes §8 "Grids and geometry").

The public functions at the end are thin Python wrappers that coerce their inputs to
contiguous ``float64`` arrays and Python scalars, so that each kernel is compiled for
the one type signature of :data:`SIGNATURES`, and call the ``_underscored`` kernels.

Self-contained (see :mod:`snamo.grid.kernels`): the kernels here call only kernels of
this module and read only names defined here.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

TWO_PI = 2.0 * math.pi

#: Tolerances of the sector test: a polygon touching a range circle or a boundary ray
#: of the cone (to within these) counts as inside.
DIST_TOL = 1e-9
ANGLE_TOL = 1e-9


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


_V = "float64[:, ::1]"

#: Every kernel of this module and its argument types, callees before their callers.
SIGNATURES: dict[str, str] = {
    "_ring_len": f"({_V},)",
    "_inside": f"(float64, float64, {_V}, int64)",
    "_seg_dist2": "(float64, float64, float64, float64, float64, float64)",
    "_boundary_dist2": f"(float64, float64, {_V}, int64)",
    "_wrap": "(float64,)",
    "_bearing_lift": f"(float64, float64, {_V}, int64)",
    "_insertion_sort": "(float64[::1], int64)",
    "_inflated_polygon_mask": f"({_V}, float64, float64, float64, int64, int64, int64, int64,"
    " float64)",
    "_points_polygon_distance": f"(float64[::1], float64[::1], {_V})",
    "_polygon_in_sector_many": f"(float64[::1], float64[::1], float64[::1], {_V}, float64,"
    " float64, float64)",
    "_bearing_span_many": f"(float64[::1], float64[::1], {_V})",
}
