"""Affordable actions of an obstacle: one push (and pull) per edge (notes, section 4)."""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import Polygon

from snamo.geometry import Pose
from snamo.grid.occupancy import polygon_vertices
from snamo.planners.plan import Action
from snamo.world.knowledge import KnownObstacle


def ccw_vertices(polygon: Polygon) -> np.ndarray:
    """Open vertex ring, counter-clockwise."""
    v = polygon_vertices(polygon)
    x, y = v[:, 0], v[:, 1]
    if float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y)) < 0.0:
        v = np.ascontiguousarray(v[::-1])
    return v


def affordable_actions(
    o: KnownObstacle, radius: float, clearance: float, step: float, allow_pull: bool
) -> list[Action]:
    """One push (and pull) per edge, from the edge midpoint (notes, section 4).

    ``q_manip`` is the midpoint moved out along the edge normal by the robot
    radius plus a clearance, facing the edge. A push moves the obstacle along
    the inward normal, a pull along the outward one (the robot backs away).
    """
    v = ccw_vertices(o.polygon)
    out: list[Action] = []
    for i in range(len(v)):
        a, b = v[i], v[(i + 1) % len(v)]
        ex, ey = float(b[0] - a[0]), float(b[1] - a[1])
        n = math.hypot(ex, ey)
        if n < 1e-9:
            continue
        nx, ny = ey / n, -ex / n  # outward normal of a CCW ring
        mx, my = float(a[0] + b[0]) / 2.0, float(a[1] + b[1]) / 2.0
        d = radius + clearance
        q = Pose(mx + nx * d, my + ny * d, math.atan2(-ny, -nx))
        out.append(Action(o.id, i, "push", (-nx, -ny), q, step))
        if allow_pull:
            out.append(Action(o.id, i, "pull", (nx, ny), q, step))
    return out
