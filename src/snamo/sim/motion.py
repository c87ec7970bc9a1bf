"""Turning a plan into execution steps: rotations in place, translations and
pushes, each at most one step long (notes, section 3: execute in steps of
fixed length, about one grid cell, rotation in place allowed)."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

from snamo.geometry import wrap_angle
from snamo.planners.plan import Component, Kind, Plan


@dataclass(frozen=True, slots=True)
class Motion:
    """One primitive: ``rotate`` to ``yaw``; ``move`` to (x, y); ``push`` to (x, y) with
    the obstacle (the robot keeps its heading: a pull moves it backwards); ``turn`` to
    ``yaw`` in place holding the obstacle, which rotates with the robot about its centre."""

    op: str  # "rotate" | "move" | "push" | "turn"
    x: float
    y: float
    yaw: float
    component: Kind
    obstacle: str | None = None
    end_of_component: bool = False


def plan_motions(plan: Plan, x: float, y: float, yaw: float) -> list[Motion]:
    """The plan as a list of primitives, starting from the robot at (x, y, yaw)."""
    out: list[Motion] = []
    movers = _moved_ids(plan)
    for comp in plan.components:
        pts = comp.points
        if comp.kind == Kind.PUSH:
            oid = next(movers, None)
        if comp.kind == Kind.PUSH and comp.yaws is not None:
            x, y, yaw = _transfer(out, comp, x, y, yaw, oid)
            continue
        if comp.kind == Kind.PUSH:
            ex, ey = float(pts[-1, 0]), float(pts[-1, 1])
            if comp.end_yaw is not None and abs(wrap_angle(comp.end_yaw - yaw)) > 1e-9:
                out.append(Motion("rotate", x, y, comp.end_yaw, comp.kind))
                yaw = comp.end_yaw
            out.append(Motion("push", ex, ey, yaw, comp.kind, oid, True))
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


def _moved_ids(plan: Plan) -> Iterator[str | None]:
    """The obstacle of each push component, in order: the plan's, then its follow-ups'."""
    p: Plan | None = plan
    while p is not None:
        yield p.obstacle_id
        p = p.follow_up


def _transfer(
    out: list[Motion], comp: Component, x: float, y: float, yaw: float, oid: str | None
) -> tuple[float, float, float]:
    """The motions of a transfer (a push component with headings): turn to the grasp
    heading, then per point a ``push`` (translation along the heading, collinear ones
    merged) or a ``turn`` (rotation in place), the obstacle held throughout."""
    pts, yaws = comp.points, comp.yaws
    assert yaws is not None
    if abs(wrap_angle(float(yaws[0]) - yaw)) > 1e-9:
        out.append(Motion("rotate", x, y, float(yaws[0]), comp.kind))
        yaw = float(yaws[0])
    first = len(out)
    for i in range(1, len(pts)):
        nx, ny, nyaw = float(pts[i, 0]), float(pts[i, 1]), float(yaws[i])
        if abs(wrap_angle(nyaw - yaw)) > 1e-9:
            out.append(Motion("turn", x, y, nyaw, comp.kind, oid))
            yaw = nyaw
        elif math.hypot(nx - x, ny - y) > 1e-9:
            last = out[-1] if len(out) > first else None
            if last is not None and last.op == "push":
                del out[-1]  # collinear with the previous translation: one push
            out.append(Motion("push", nx, ny, yaw, comp.kind, oid))
            x, y = nx, ny
    if len(out) > first:
        last = out[-1]
        out[-1] = Motion(last.op, last.x, last.y, last.yaw, last.component, last.obstacle, True)
    return x, y, yaw


def step_towards(
    x: float, y: float, tx: float, ty: float, step_length: float
) -> tuple[float, float, bool]:
    """Where one step from (x, y) towards (tx, ty) ends, and whether it reaches it."""
    dist = math.hypot(tx - x, ty - y)
    if dist <= step_length + 1e-12:
        return tx, ty, True
    f = step_length / dist
    return x + (tx - x) * f, y + (ty - y) * f, False


def motion_starts(
    motions: list[Motion], x: float, y: float, yaw: float
) -> list[tuple[float, float, float]]:
    """Where each of ``motions`` starts (x, y, yaw), from (x, y, yaw)."""
    out, at = [], (x, y, yaw)
    for m in motions:
        out.append(at)
        at = (m.x, m.y, m.yaw)
    return out
