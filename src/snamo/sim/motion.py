"""Turning a plan into execution steps: rotations in place, translations and
pushes, each at most one step long (notes, section 3: execute in steps of
fixed length, about one grid cell, rotation in place allowed)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from snamo.geometry import wrap_angle
from snamo.planners.plan import Kind, Plan


@dataclass(frozen=True, slots=True)
class Motion:
    """One primitive: ``rotate`` to ``yaw``; ``move`` to (x, y); ``push`` to (x, y) with
    the obstacle (the robot keeps its heading: a pull moves it backwards)."""

    op: str  # "rotate" | "move" | "push"
    x: float
    y: float
    yaw: float
    component: Kind
    obstacle: str | None = None
    end_of_component: bool = False


def plan_motions(plan: Plan, x: float, y: float, yaw: float) -> list[Motion]:
    """The plan as a list of primitives, starting from the robot at (x, y, yaw)."""
    out: list[Motion] = []
    for comp in plan.components:
        pts = comp.points
        if comp.kind == Kind.PUSH:
            ex, ey = float(pts[-1, 0]), float(pts[-1, 1])
            if comp.end_yaw is not None and abs(wrap_angle(comp.end_yaw - yaw)) > 1e-9:
                out.append(Motion("rotate", x, y, comp.end_yaw, comp.kind))
                yaw = comp.end_yaw
            out.append(Motion("push", ex, ey, yaw, comp.kind, plan.obstacle_id, True))
            x, y = ex, ey
            continue
        for i in range(1, len(pts)):
            nx, ny = float(pts[i, 0]), float(pts[i, 1])
            if math.hypot(nx - x, ny - y) < 1e-9:
                continue
            heading = math.atan2(ny - y, nx - x)
            if abs(wrap_angle(heading - yaw)) > 1e-9:
                out.append(Motion("rotate", x, y, heading, comp.kind))
                yaw = heading
            out.append(Motion("move", nx, ny, yaw, comp.kind))
            x, y = nx, ny
        if comp.end_yaw is not None and abs(wrap_angle(comp.end_yaw - yaw)) > 1e-9:
            out.append(Motion("rotate", x, y, comp.end_yaw, comp.kind))
            yaw = comp.end_yaw
        if out and out[-1].component == comp.kind:
            last = out[-1]
            out[-1] = Motion(last.op, last.x, last.y, last.yaw, last.component, last.obstacle, True)
        else:  # an empty component (e.g. c0 of zero length): mark it done in place
            out.append(Motion("rotate", x, y, yaw, comp.kind, None, True))
    return out
