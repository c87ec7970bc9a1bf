"""What a held obstacle sweeps: the one rule the planners and the simulator share.

A translation of a polygon by (dx, dy) sweeps the convex hull of its footprints
before and after (exact for a convex polygon, conservative otherwise); a
rotation by ``dtheta`` about a pivot (the robot's centre, holding the obstacle)
sweeps the union of the convex hulls of consecutive sub-rotations of at most
:data:`ARC_STEP`, grown by the sagitta of that sub-rotation at the farthest
vertex (the arc's bulge beyond a chord): a superset of the true swept area.
Both are shrunk by the contact tolerance before they are tested against other
entities (touching is not colliding), see :func:`blocking_sweep`.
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


def rotate_about(polygon: BaseGeometry, cx: float, cy: float, dtheta: float) -> Polygon:
    """``polygon`` rotated by ``dtheta`` (radians, counter-clockwise) about (cx, cy)."""
    c, s = math.cos(dtheta), math.sin(dtheta)

    def f(p: np.ndarray) -> np.ndarray:
        x, y = p[:, 0] - cx, p[:, 1] - cy
        return np.stack([cx + c * x - s * y, cy + s * x + c * y], axis=1)

    return shapely.transform(polygon, f)  # type: ignore[no-any-return]


def translation_sweep(polygon: BaseGeometry, dx: float, dy: float) -> BaseGeometry:
    """The area a translation by (dx, dy) sweeps: the hull of before and after."""
    moved = shapely.transform(polygon, lambda c: c + (dx, dy))
    return shapely.union(polygon, moved).convex_hull


def rotation_sweep(polygon: BaseGeometry, cx: float, cy: float, dtheta: float) -> BaseGeometry:
    """A superset of the area a rotation by ``dtheta`` about (cx, cy) sweeps (module doc)."""
    n = max(1, math.ceil(abs(dtheta) / ARC_STEP - 1e-9))
    step = dtheta / n
    coords = np.asarray(shapely.get_coordinates(polygon))
    rho = float(np.hypot(coords[:, 0] - cx, coords[:, 1] - cy).max()) if len(coords) else 0.0
    sagitta = rho * (1.0 - math.cos(step / 2.0))
    parts = []
    prev = polygon
    for i in range(1, n + 1):
        cur = rotate_about(polygon, cx, cy, step * i)
        parts.append(shapely.union(prev, cur).convex_hull)
        prev = cur
    out = shapely.union_all(parts)
    return out.buffer(sagitta, join_style="mitre") if sagitta > 0.0 else out


def blocking_sweep(sweep: BaseGeometry) -> BaseGeometry:
    """A sweep as tested against other entities: shrunk by the contact tolerance."""
    return sweep.buffer(-CONTACT_TOL, join_style="mitre")
