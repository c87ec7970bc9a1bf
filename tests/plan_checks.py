"""Independent checks of a plan against exact polygons (plain shapely, no planner code)."""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import LineString, Point, Polygon

from snamo.geometry import CONTACT_TOL
from snamo.planners.plan import Kind, Plan
from snamo.world.knowledge import Knowledge

#: No slack beyond float noise: every plan is clear by the contact tolerance itself
#: (docs/design.md, "Geometry": the segments joining end points to the grid are
#: checked on the exact polygons).
SLACK = 1e-9


def _sweep(points: np.ndarray) -> shapely.Geometry:
    if len(points) == 1 or (np.allclose(points[0], points[-1]) and len(points) == 2):
        return Point(points[0])
    return LineString(points)


def final_footprint(k: Knowledge, plan: Plan) -> Polygon | None:
    if plan.obstacle_id is None or plan.action is None:
        return None
    ux, uy = plan.action.direction
    d = plan.push_distance
    return shapely.transform(k.obstacles[plan.obstacle_id].polygon, lambda c: c + (ux * d, uy * d))


def collisions(k: Knowledge, plan: Plan, radius: float, slack: float = SLACK) -> list[str]:
    """Every overlap of the robot disc (or the pushed obstacle) with a known entity."""
    out: list[str] = []
    entities: dict[str, Polygon] = {f"wall:{w.id}": w.polygon for w in k.walls.values()}
    entities.update({f"obstacle:{o.id}": o.polygon for o in k.obstacles.values()})
    moved_key = f"obstacle:{plan.obstacle_id}" if plan.obstacle_id else None
    moved = final_footprint(k, plan)
    tol = CONTACT_TOL + slack
    for c in plan.components:
        path = _sweep(c.points)
        if c.kind == Kind.PUSH:
            start = k.obstacles[plan.obstacle_id].polygon
            hull = shapely.union(start, moved).convex_hull.buffer(-CONTACT_TOL)
            for key, poly in entities.items():
                if key == moved_key:
                    continue
                if hull.intersects(poly):
                    out.append(f"{c.kind}: pushed obstacle sweeps into {key}")
                if path.distance(poly) < radius - tol:
                    out.append(f"{c.kind}: robot overlaps {key}")
            continue
        for key, poly in entities.items():
            if key == moved_key and c.kind == Kind.TRANSIT_AFTER:
                poly = moved
            if path.distance(poly) < radius - tol:
                out.append(
                    f"{c.kind.value}: robot overlaps {key} by {radius - path.distance(poly):.4f}"
                )
    return out


def sector(x: float, y: float, yaw: float, rmin: float, rmax: float, fov: float) -> Polygon:
    """The annular sector as a fine polygon (independent of the kernels)."""
    n = 256
    a = np.linspace(yaw - fov / 2, yaw + fov / 2, n)
    outer = np.c_[x + rmax * np.cos(a), y + rmax * np.sin(a)]
    if rmin > 0:
        inner = np.c_[x + rmin * np.cos(a[::-1]), y + rmin * np.sin(a[::-1])]
    else:
        inner = np.array([[x, y]])
    return Polygon(np.vstack([outer, inner]))


def sees_whole(poly: Polygon, x: float, y: float, yaw: float, s) -> bool:
    # Inner circle approximated from inside, outer from outside by a small margin.
    cone = sector(x, y, yaw, max(0.0, s.min_range - 1e-3), s.max_range + 1e-3, s.fov + 1e-3)
    return cone.contains(poly) and Point(x, y).distance(poly) >= s.min_range - 1e-3


def straight_line(a: tuple[float, float], b: tuple[float, float]) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])
