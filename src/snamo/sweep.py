"""What a held obstacle sweeps: the one rule the planners and the simulator share.

A translation of an obstacle by (dx, dy) sweeps the convex hull of its vertices
before and after (exact for a convex polygon, conservative otherwise). A
rotation by ``dtheta`` about a pivot (the robot's centre, holding the obstacle)
sweeps the convex hull of its vertices at sub-rotations of at most
:data:`ARC_STEP`, and of the points where the tangents of each vertex's arc at
two consecutive sub-rotations meet (each arc lies in the triangle of its chord
and those tangents): a superset of the true swept area. Both are shrunk by the
contact tolerance before they are tested against other entities (touching is
not colliding), see :func:`blocking_sweep`. The vectorised forms
(:func:`translation_points`, :func:`rotation_points`, :func:`hulls`) give the
same polygons as the scalar ones, for searches that test many moves at once.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from snamo.geometry import CONTACT_TOL

#: Largest sub-rotation of the rotation sweep (radians).
ARC_STEP = math.radians(5.0)


def vertices(polygon: BaseGeometry) -> np.ndarray:
    """The exterior vertices of a polygon, ``(k, 2)`` (the closing one dropped)."""
    return np.asarray(polygon.exterior.coords, dtype=np.float64)[:-1]  # type: ignore[attr-defined]


def rotate_points(v: np.ndarray, cx: float, cy: float, dtheta: float) -> np.ndarray:
    c, s = math.cos(dtheta), math.sin(dtheta)
    x, y = v[..., 0] - cx, v[..., 1] - cy
    return np.stack([cx + c * x - s * y, cy + s * x + c * y], axis=-1)


def rotate_about(polygon: BaseGeometry, cx: float, cy: float, dtheta: float) -> Polygon:
    """``polygon`` rotated by ``dtheta`` (radians, counter-clockwise) about (cx, cy)."""
    return shapely.transform(polygon, lambda p: rotate_points(p, cx, cy, dtheta))  # type: ignore[no-any-return]


def translation_points(v: np.ndarray, dx: float, dy: float) -> np.ndarray:
    """The points whose convex hull is the sweep of vertices ``v`` moved by (dx, dy)."""
    return np.concatenate([v, v + (dx, dy)])


def rotation_points(v: np.ndarray, cx: float, cy: float, dtheta: float) -> np.ndarray:
    """The points whose convex hull holds the sweep of ``v`` rotated by ``dtheta``: each
    vertex at every sub-rotation, and where the tangents of its arc at consecutive
    sub-rotations meet (at the middle angle, ``1 / cos(step / 2)`` farther out)."""
    n = max(1, math.ceil(abs(dtheta) / ARC_STEP - 1e-9))
    step = dtheta / n
    ang = np.concatenate([np.arange(n + 1) * step, (np.arange(n) + 0.5) * step])
    scale = np.concatenate([np.ones(n + 1), np.full(n, 1.0 / math.cos(step / 2.0))])
    c, s = (np.cos(ang) * scale)[:, None], (np.sin(ang) * scale)[:, None]
    x, y = v[:, 0] - cx, v[:, 1] - cy
    return np.stack([(cx + c * x - s * y).ravel(), (cy + s * x + c * y).ravel()], axis=1)


def hulls(point_sets: list[np.ndarray]) -> np.ndarray:
    """The convex hull of each point set, in one vectorised call."""
    sizes = [len(p) for p in point_sets]
    mp = shapely.multipoints(
        np.concatenate(point_sets), indices=np.repeat(np.arange(len(sizes)), sizes)
    )
    return shapely.convex_hull(mp)  # type: ignore[no-any-return]


def translation_sweep(polygon: BaseGeometry, dx: float, dy: float) -> BaseGeometry:
    """The area a translation by (dx, dy) sweeps (module doc)."""
    return shapely.convex_hull(shapely.multipoints(translation_points(vertices(polygon), dx, dy)))


def rotation_sweep(polygon: BaseGeometry, cx: float, cy: float, dtheta: float) -> BaseGeometry:
    """A superset of the area a rotation by ``dtheta`` about (cx, cy) sweeps (module doc)."""
    pts = rotation_points(vertices(polygon), cx, cy, dtheta)
    return shapely.convex_hull(shapely.multipoints(pts))


def blocking_sweep(sweep: BaseGeometry | np.ndarray) -> BaseGeometry | np.ndarray:
    """A sweep (or an array of them) as tested against other entities: shrunk by the
    contact tolerance."""
    return shapely.buffer(sweep, -CONTACT_TOL, join_style="mitre")
