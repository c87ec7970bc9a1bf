"""The swept footprint of a translated obstacle: the one rule by which the planner's
push simulation, the simulator's execution and the plan-validity check decide
whether a push (or a part of it) meets another entity.

An obstacle moved along a segment collides with an entity when its footprint, at
some instant of the move, overlaps the entity by more than the contact tolerance
(:data:`~snamo.geometry.CONTACT_TOL`, the safety invariant's rule for a footprint at
rest). That is: when the footprint *shrunk* by the tolerance, *swept* along the
segment, meets the entity. For a convex footprint the sweep is the convex hull of
the shrunk footprint at both ends of the segment (of its convex hull, for any other
outline: a conservative sweep, never smaller).

Why this order (shrink, then sweep) and not the other (sweep, then shrink): the
sweep of a translation is then exactly the union of the sweeps of its parts (a
Minkowski sum with a segment splits along the segment), so a push checked in the
planner's unit steps (``push_step``) and executed in the simulator's steps (the step
length, typically another length) is judged the same, step for step; and a push is
stopped only where the footprint at rest would break the safety invariant. Shrinking
the swept hull instead is stricter near the footprint's corners (by up to
``tol / sin(a / 2)`` at a corner of angle ``a``), so the executor stopped pushes the
planner had accepted.

A rotation of a held obstacle by ``dtheta`` about the robot's centre (``stilman``'s
transfers) follows the same rule: the shrunk footprint, swept by the rotation. Its
sweep is the convex hull of the shrunk vertices at sub-rotations of at most
:data:`ARC_STEP` and of the points where the tangents of each vertex's arc at two
consecutive sub-rotations meet (each arc lies in the triangle of its chord and
those tangents): a superset of the true swept region, never smaller, and within a
few per cent of it for one rotation unit (15 deg).
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import Polygon

from snamo.geometry import CONTACT_TOL

__all__ = [
    "ARC_STEP",
    "held_through",
    "rotate_about",
    "rotate_points",
    "rotation_points",
    "shrunk_vertices",
    "swept_footprint",
    "swept_hulls",
    "swept_rotation",
]

#: Largest sub-rotation of a rotation's sweep (radians).
ARC_STEP = math.radians(5.0)


def shrunk_vertices(polygon: Polygon, tol: float = CONTACT_TOL) -> np.ndarray:
    """Vertices ``(n, 2)`` of the convex hull of ``polygon`` shrunk by ``tol`` (exact for
    a convex polygon: every edge moved in by ``tol``). A footprint too thin to shrink
    keeps its own hull's vertices."""
    hull = polygon.convex_hull
    shrunk = hull.buffer(-tol, join_style="mitre")
    if shrunk.is_empty or not isinstance(shrunk, Polygon):
        shrunk = hull
    v = np.asarray(shrunk.exterior.coords, dtype=np.float64)[:-1]
    return np.ascontiguousarray(v)


def swept_hulls(shrunk_v: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """The swept footprints of several translations at once: footprint vertices
    ``shrunk_v`` (from :func:`shrunk_vertices`) moved from offset ``start[i]`` to
    ``end[i]`` (``(n, 2)`` each). Returns ``n`` convex polygons (shapely array)."""
    start = np.asarray(start, dtype=np.float64).reshape(-1, 1, 2)
    end = np.asarray(end, dtype=np.float64).reshape(-1, 1, 2)
    before = shrunk_v[None, :, :] + start
    after = shrunk_v[None, :, :] + end
    return shapely.convex_hull(shapely.multipoints(np.concatenate([before, after], axis=1)))


def swept_footprint(
    polygon: Polygon, dx: float, dy: float, tol: float = CONTACT_TOL
) -> shapely.Geometry:
    """The region ``polygon`` sweeps, shrunk by ``tol``, when translated by (dx, dy):
    what must meet no other entity for the move to be free."""
    v = shrunk_vertices(polygon, tol)
    return swept_hulls(v, np.zeros((1, 2)), np.array([[dx, dy]]))[0]


def rotate_points(v: np.ndarray, cx: float, cy: float, dtheta: float) -> np.ndarray:
    """Points ``(..., 2)`` rotated by ``dtheta`` (radians, counter-clockwise) about (cx, cy)."""
    c, s = math.cos(dtheta), math.sin(dtheta)
    x, y = v[..., 0] - cx, v[..., 1] - cy
    return np.stack([cx + c * x - s * y, cy + s * x + c * y], axis=-1)


def rotate_about(polygon: Polygon, cx: float, cy: float, dtheta: float) -> Polygon:
    """``polygon`` rotated by ``dtheta`` about (cx, cy) (a held obstacle turning with
    the robot)."""
    return shapely.transform(polygon, lambda p: rotate_points(p, cx, cy, dtheta))  # type: ignore[no-any-return]


def rotation_points(v: np.ndarray, cx: float, cy: float, dtheta: float) -> np.ndarray:
    """The points whose convex hull holds the sweep of vertices ``v`` rotated by
    ``dtheta`` about (cx, cy) (module doc): each vertex at every sub-rotation, and at
    the middle angles ``1 / cos(step / 2)`` farther out (the tangents' meeting points)."""
    n = max(1, math.ceil(abs(dtheta) / ARC_STEP - 1e-9))
    step = dtheta / n
    ang = np.concatenate([np.arange(n + 1) * step, (np.arange(n) + 0.5) * step])
    scale = np.concatenate([np.ones(n + 1), np.full(n, 1.0 / math.cos(step / 2.0))])
    c, s = (np.cos(ang) * scale)[:, None], (np.sin(ang) * scale)[:, None]
    x, y = v[:, 0] - cx, v[:, 1] - cy
    return np.stack([(cx + c * x - s * y).ravel(), (cy + s * x + c * y).ravel()], axis=1)


def swept_rotation(
    polygon: Polygon, cx: float, cy: float, dtheta: float, tol: float = CONTACT_TOL
) -> shapely.Geometry:
    """The region ``polygon``, shrunk by ``tol``, sweeps when rotated by ``dtheta`` about
    (cx, cy): what must meet no other entity for the turn to be free."""
    pts = rotation_points(shrunk_vertices(polygon, tol), cx, cy, dtheta)
    return shapely.convex_hull(shapely.multipoints(pts))


def held_through(polygon: Polygon, points: np.ndarray, yaws: np.ndarray) -> Polygon:
    """Where a transfer leaves a held obstacle: ``polygon`` carried rigidly by the robot
    along its poses (``points`` ``(k, 2)``, headings ``yaws``): between two poses the
    robot translates (the obstacle with it) or turns in place (the obstacle about it)."""
    out = polygon
    for i in range(1, len(points)):
        x0, y0 = float(points[i - 1, 0]), float(points[i - 1, 1])
        dx, dy = float(points[i, 0]) - x0, float(points[i, 1]) - y0
        d = math.remainder(float(yaws[i]) - float(yaws[i - 1]), 2.0 * math.pi)
        if abs(d) > 1e-12:
            out = rotate_about(out, x0, y0, d)
        if abs(dx) > 1e-12 or abs(dy) > 1e-12:
            out = shapely.transform(out, lambda c, dx=dx, dy=dy: c + (dx, dy))
    return out
