"""Small geometric vocabulary shared by every layer: poses and tolerances.

Conventions (REP-103): metres, right-handed map frame, x east, y north, yaw in
radians counter-clockwise from +x. Scenario files hold yaw in degrees; the
conversion happens once, in :mod:`snamo.scenario`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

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
    vertices (O(h)): time and memory grow with n, never with n² (a wall outline of
    tens of thousands of vertices is common in imported maps)."""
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
    n = len(h)
    if shapely.is_ccw(hull.exterior) is False:
        h = h[::-1]
    hx, hy = h[:, 0].tolist(), h[:, 1].tolist()

    def area2(i: int, k: int, j: int) -> float:  # twice the triangle (h_i, h_k, h_j)
        return abs((hx[k] - hx[i]) * (hy[j] - hy[i]) - (hy[k] - hy[i]) * (hx[j] - hx[i]))

    best, j = 0.0, 1
    for i in range(n):
        k = (i + 1) % n
        # the vertex farthest from edge (i, k): the area rises, then falls (convexity)
        while area2(i, k, (j + 1) % n) > area2(i, k, j):
            j = (j + 1) % n
        best = max(best, math.hypot(hx[j] - hx[i], hy[j] - hy[i]))
        best = max(best, math.hypot(hx[j] - hx[k], hy[j] - hy[k]))
    return best
