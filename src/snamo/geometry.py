"""Small geometric vocabulary shared by every layer: poses and tolerances.

Conventions (REP-103): metres, right-handed map frame, x east, y north, yaw in
radians counter-clockwise from +x. Scenario files hold yaw in degrees; the
conversion happens once, in :mod:`snamo.scenario`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely

#: Contact tolerance (metres). Two shapes "collide" only when they overlap by
#: more than this: a robot touching a wall, or a box pushed flush along a wall,
#: is not a collision. Used by every exact polygon check (validation, planner,
#: simulator) so that the layers never disagree.
CONTACT_TOL = 1e-3


@dataclass(frozen=True, slots=True)
class Pose:
    """Robot configuration ``q = (x, y, yaw)``; yaw in radians."""

    x: float
    y: float
    yaw: float = 0.0

    @property
    def xy(self) -> tuple[float, float]:
        return (self.x, self.y)

    def distance(self, other: Pose) -> float:
        return math.hypot(self.x - other.x, self.y - other.y)

    def __str__(self) -> str:
        return f"({self.x:.3f}, {self.y:.3f}, {math.degrees(self.yaw):.1f}°)"


def wrap_angle(a: float) -> float:
    """Wrap an angle to (-pi, pi]."""
    a = math.fmod(a + math.pi, 2.0 * math.pi)
    if a <= 0.0:
        a += 2.0 * math.pi
    return a - math.pi


def diameter(points: np.ndarray) -> float:
    """Largest distance between two of ``points`` (``(n, 2)``): the diameter of a polygon
    given its vertices. The convex hull (O(n log n)), then rotating calipers over its
    h vertices, vectorised (O(h log h)): time and memory grow with n, never with n² (a
    wall outline of tens of thousands of vertices is common in imported maps)."""
    v = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(v) < 2:
        return 0.0
    hull = shapely.convex_hull(shapely.multipoints(v))
    if hull.geom_type != "Polygon":  # all points on a line (or one point)
        span = v.max(axis=0) - v.min(axis=0)
        axis = int(np.argmax(span))
        a, b = v[np.argmin(v[:, axis])], v[np.argmax(v[:, axis])]
        return float(math.hypot(*(b - a)))
    h = np.asarray(shapely.get_coordinates(hull.exterior))[:-1]  # no repeated end
    if not bool(shapely.is_ccw(hull.exterior)):
        h = h[::-1]
    n = len(h)
    # Rotating calipers, vectorised: the vertex farthest from edge i (its antipode) is
    # the support vertex of the direction opposite to the edge's outward normal. The
    # normals' angles increase around a convex polygon, so a binary search finds it;
    # the diameter is a distance between an edge's end and its antipode (neighbours of
    # the antipode are taken too, for parallel edges and rounding).
    e = np.roll(h, -1, axis=0) - h
    ang = np.unwrap(np.arctan2(-e[:, 0], e[:, 1]))  # outward normals (e_y, -e_x)
    theta = ang[0] + np.mod(ang + math.pi - ang[0], 2.0 * math.pi)
    j = np.searchsorted(ang, theta) % n
    i = np.arange(n)
    best = 0.0
    for a in (i, (i + 1) % n):
        for b in ((j - 1) % n, j, (j + 1) % n):
            d = h[a] - h[b]
            best = max(best, float(np.sqrt((d * d).sum(axis=1)).max()))
    return best


#: Most vertices of one piece of a polygon in a :class:`PieceTree`.
PIECE_VERTICES = 64
_PIECES: dict[int, tuple[shapely.Geometry, list[shapely.Geometry]]] = {}


def pieces(geom: shapely.Geometry, max_vertices: int = PIECE_VERTICES) -> list[shapely.Geometry]:
    """``geom`` (a polygon or multipolygon) as polygons of at most about ``max_vertices``
    vertices each whose union is ``geom``: its bounding box halved along its longer
    side, recursively, where a part has more (O(n log n) in all). A point or segment
    is within a distance of, or intersects, ``geom`` iff it does one of its pieces, so
    an index over the pieces answers exactly what one over ``geom`` answers, each
    test touching a few dozen vertices instead of all of them. Kept per polygon
    object (walls are split once per run, not once per plan)."""
    if shapely.get_num_coordinates(geom) <= max_vertices:
        return [geom]
    kept = _PIECES.get(id(geom))
    if kept is not None and kept[0] is geom:
        return kept[1]
    out: list[shapely.Geometry] = []
    todo = [geom]
    while todo:
        g = todo.pop()
        if shapely.get_num_coordinates(g) <= max_vertices:
            out.append(g)
            continue
        x0, y0, x1, y1 = g.bounds
        if x1 - x0 >= y1 - y0:
            xm = 0.5 * (x0 + x1)
            halves = (shapely.box(x0, y0, xm, y1), shapely.box(xm, y0, x1, y1))
        else:
            ym = 0.5 * (y0 + y1)
            halves = (shapely.box(x0, y0, x1, ym), shapely.box(x0, ym, x1, y1))
        if max(x1 - x0, y1 - y0) < 1e-6:  # degenerate: cannot split further
            out.append(g)
            continue
        for h in halves:
            part = shapely.intersection(g, h)
            for p in shapely.get_parts(part):
                # lines and points on a cut are in the neighbouring part's boundary too
                if p.geom_type == "Polygon" and not p.is_empty:
                    todo.append(p)
    if len(_PIECES) > 4096:
        _PIECES.clear()
    _PIECES[id(geom)] = (geom, out)
    return out


class PieceTree:
    """An STRtree over polygons split into :func:`pieces`, whose queries answer with
    the polygons' indices (as ``shapely.STRtree.query`` would on the polygons, but
    possibly repeated): a wall outline of 18,000 vertices whose box covers the whole
    map costs each test a few dozen vertices, not 18,000."""

    def __init__(self, geoms: list[shapely.Geometry] | np.ndarray) -> None:
        parts: list[shapely.Geometry] = []
        owner: list[int] = []
        for i, g in enumerate(geoms):
            ps = pieces(g)
            parts.extend(ps)
            owner.extend([i] * len(ps))
        #: The pieces, and the index of the polygon each one is a piece of.
        self.parts = np.asarray(parts, dtype=object)
        self.owner = np.asarray(owner, dtype=np.int64)
        self.tree = shapely.STRtree(parts)

    def clipped(self, region: shapely.Geometry, exclude: int = -1) -> np.ndarray:
        """``intersection(region, polygon)`` of every polygon (but ``exclude``) that
        ``region`` intersects, in polygon order: each made from the pieces near
        ``region`` only (their parts merged per polygon), never from a whole outline."""
        hits = self.tree.query(region, predicate="intersects")
        owners = self.owner[hits]
        keep = owners != exclude
        hits, owners = hits[keep], owners[keep]
        if not hits.size:
            return np.empty(0, dtype=object)
        order = np.argsort(owners, kind="stable")
        hits, owners = hits[order], owners[order]
        frags = shapely.intersection(region, self.parts[hits])
        uniq, start = np.unique(owners, return_index=True)
        if len(uniq) == len(hits):
            return frags
        ends = [*start[1:].tolist(), len(hits)]
        return np.array(
            [f[0] if len(f) == 1 else shapely.union_all(f)
             for f in (frags[a:b] for a, b in zip(start.tolist(), ends, strict=True))],
            dtype=object,
        )  # fmt: skip

    def clipped_many(self, regions: np.ndarray, exclude: int = -1) -> list[np.ndarray]:
        """:meth:`clipped` of each of ``regions`` (an array of geometries), the same
        geometries as one call per region gives (the same pieces, in the same order,
        intersected and merged by the same GEOS operations), in a few vectorised calls."""
        hits = self.tree.query(regions, predicate="intersects")  # per region as clipped's
        which, parts = hits[0], hits[1]
        owners = self.owner[parts]
        keep = owners != exclude
        which, parts, owners = which[keep], parts[keep], owners[keep]
        frags = shapely.intersection(regions[which], self.parts[parts])
        out: list[np.ndarray] = []
        bounds = np.searchsorted(which, np.arange(len(regions) + 1))
        for m in range(len(regions)):
            a, b = int(bounds[m]), int(bounds[m + 1])
            if a == b:
                out.append(np.empty(0, dtype=object))
                continue
            own = owners[a:b]
            order = np.argsort(own, kind="stable")
            f, own = frags[a:b][order], own[order]
            uniq, start = np.unique(own, return_index=True)
            if len(uniq) == len(own):
                out.append(f)
                continue
            ends = [*start[1:].tolist(), len(own)]
            out.append(np.array(
                [g[0] if len(g) == 1 else shapely.union_all(g)
                 for g in (f[i:j] for i, j in zip(start.tolist(), ends, strict=True))],
                dtype=object,
            ))  # fmt: skip
        return out

    def query(
        self, geometry: Any, predicate: str | None = None, distance: float | None = None
    ) -> np.ndarray:
        """``STRtree.query`` with tree indices mapped to the polygons' (1-D or 2-D)."""
        if distance is None:
            hits = self.tree.query(geometry, predicate=predicate)
        else:
            hits = self.tree.query(geometry, predicate=predicate, distance=distance)
        if hits.ndim == 1:
            return np.unique(self.owner[hits])
        return np.stack([hits[0], self.owner[hits[1]]]) if hits.size else hits
