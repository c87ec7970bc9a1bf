"""Placing things in a laid-out world: taboo zones, the robots' poses, blockers and
furniture (rejection sampling with a bounded number of tries)."""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import Point, Polygon

from snamo.worldgen.layout import (
    Layout,
    Rect,
)
from snamo.worldgen.objects import (
    CLASSES,
    MOVABLE_CLASSES,
    Placer,
    class_quota,
    finish,
    rect_points,
    rotate,
    shape,
)
from snamo.worldgen.params import (
    CLASS_GIVE_UP,
    DISC_MARGIN,
    POSE_MARGIN,
    REACH_MAX_CELLS,
    Size,
    WorldOptions,
)

# --------------------------------------------------------------------------- building


def _taboo_rect(layout: Layout, door_gap: Rect, axis: str, depth: int) -> Rect:
    """The doorway, 0.2 m wider on each side, reaching ``depth`` cm into both rooms."""
    g = door_gap
    if axis == "x":
        r = Rect(g.x0 - depth, g.y0 - 20, g.x1 + depth, g.y1 + 20)
    else:
        r = Rect(g.x0 - 20, g.y0 - depth, g.x1 + 20, g.y1 + depth)
    return r.clip(layout.interior)


def _overlaps(a: Rect, b: Rect) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def _carpets(
    layout: Layout, taken: list[Rect], count: int, rng: np.random.Generator, tries: int
) -> list[Rect]:
    out: list[Rect] = []
    for _ in range(count):
        for _ in range(tries):
            room = layout.rooms[int(rng.integers(len(layout.rooms)))]
            if room.w < 160 or room.h < 160:
                continue
            cw = int(rng.integers(100, min(250, room.w - 60) + 1))
            ch = int(rng.integers(100, min(200, room.h - 60) + 1))
            x0 = int(rng.integers(room.x0 + 30, room.x1 - 30 - cw + 1))
            y0 = int(rng.integers(room.y0 + 30, room.y1 - 30 - ch + 1))
            r = Rect(x0, y0, x0 + cw, y0 + ch)
            if not any(_overlaps(r, t) for t in (*taken, *out)):
                out.append(r)
                break
    return out


def _poses(
    layout: Layout,
    goals: int,
    radius: float,
    doors: list[Polygon],
    rng: np.random.Generator,
    tries: int,
) -> list[tuple[float, float, float]]:
    """Start then goals, (x, y, yaw_deg): clear of walls and doorways, 1 m apart."""
    rooms = layout.rooms
    start_room = int(rng.integers(len(rooms)))
    others = [int(i) for i in rng.permutation(len(rooms)) if i != start_room]
    order = [start_room] + [(others or [start_room])[j % max(1, len(others))] for j in range(goals)]
    keep_out = shapely.union_all([shapely.buffer(d, radius) for d in doors]) if doors else None
    poses: list[tuple[float, float, float]] = []
    for ri in order:
        x0, y0, x1, y1 = rooms[ri].metres()
        m = radius + POSE_MARGIN
        spot: tuple[float, float] | None = None
        for strict in (True, False):
            for _ in range(tries):
                x = round(float(rng.uniform(x0 + m, x1 - m)), 2)
                y = round(float(rng.uniform(y0 + m, y1 - m)), 2)
                if strict and keep_out is not None and keep_out.contains(Point(x, y)):
                    continue
                if any(math.hypot(x - p[0], y - p[1]) < 1.0 for p in poses):
                    continue
                spot = (x, y)
                break
            if spot is not None:
                break
        if spot is None:  # a small, crowded room: its centre is always clear of walls
            spot = (round((x0 + x1) / 2, 2), round((y0 + y1) / 2, 2))
        yaw = float(rng.integers(-179, 181))
        poses.append((spot[0], spot[1], yaw))
    return poses


def _poly(pts: np.ndarray) -> Polygon:
    return Polygon(finish(pts))


def _door_blocker(door_gap: Rect, axis: str, radius: float, rng: np.random.Generator) -> Polygon:
    """A box that leaves less than a robot width of the doorway free."""
    x0, y0, x1, y1 = door_gap.metres()
    d = (y1 - y0) if axis == "x" else (x1 - x0)
    hi = min(1.2, d - 0.06)
    lo = min(hi, max(0.3, d - 2 * radius + 0.1))
    wb, depth = float(rng.uniform(lo, hi)), float(rng.uniform(0.4, 0.9))
    j = max(0.0, (d - wb) / 2 - 0.03)
    cross = float(rng.uniform(-0.1, 0.1))
    along = float(rng.uniform(-j, j))
    if axis == "x":
        pts = rect_points(depth, wb)
        c = ((x0 + x1) / 2 + cross, (y0 + y1) / 2 + along)
    else:
        pts = rect_points(wb, depth)
        c = ((x0 + x1) / 2 + along, (y0 + y1) / 2 + cross)
    return _poly(pts + np.array(c))


def _corridor_blocker(corridor: Rect, radius: float, rng: np.random.Generator) -> Polygon:
    """A box across the corridor leaving (where the sizes allow) less than a robot width."""
    x0, y0, x1, y1 = corridor.metres()
    along_x = corridor.w >= corridor.h
    cw = (y1 - y0) if along_x else (x1 - x0)
    hi = min(1.2, cw - 0.06)
    lo = min(hi, max(0.3, cw - 2 * radius + 0.1))
    across, depth = float(rng.uniform(lo, hi)), float(rng.uniform(0.4, 0.9))
    j = max(0.0, (cw - across) / 2 - 0.03)
    if along_x:
        c = (
            float(rng.uniform(x0 + depth / 2 + 0.05, x1 - depth / 2 - 0.05)),
            (y0 + y1) / 2 + float(rng.uniform(-j, j)),
        )
        pts = rect_points(depth, across)
    else:
        c = (
            (x0 + x1) / 2 + float(rng.uniform(-j, j)),
            float(rng.uniform(y0 + depth / 2 + 0.05, y1 - depth / 2 - 0.05)),
        )
        pts = rect_points(across, depth)
    return _poly(pts + np.array(c))


def _furniture(cls: str, layout: Layout, rng: np.random.Generator) -> Polygon | None:
    """A candidate of class ``cls`` wholly inside a room (chosen by area); None if the
    drawn shape does not fit the drawn room."""
    areas = np.array([r.area for r in layout.rooms], dtype=float)
    room = layout.rooms[int(rng.choice(len(areas), p=areas / areas.sum()))]
    x0, y0, x1, y1 = room.metres()
    pts, yaw = shape(cls, rng)
    gap = 0.03
    if cls == "cabinet":  # against one of the room's walls, long side along it
        side = int(rng.integers(4))
        if side % 2:
            pts = pts[:, ::-1].copy()
    pts = rotate(pts, yaw)
    ex, ey = np.max(np.abs(pts), axis=0)
    if x1 - x0 < 2 * (ex + gap) or y1 - y0 < 2 * (ey + gap):
        return None
    cx = float(rng.uniform(x0 + ex + gap, x1 - ex - gap))
    cy = float(rng.uniform(y0 + ey + gap, y1 - ey - gap))
    if cls == "cabinet":
        if side == 0:
            cy = y0 + ey + gap
        elif side == 1:
            cx = x1 - ex - gap
        elif side == 2:
            cy = y1 - ey - gap
        else:
            cx = x0 + ex + gap
    return _poly(pts + np.array([cx, cy]))


def _reach_resolution(size: Size, resolution: float) -> float:
    res = max(0.05, resolution)
    cells = size[0] * size[1] / (res * res)
    return res if cells <= REACH_MAX_CELLS else math.sqrt(size[0] * size[1] / REACH_MAX_CELLS)


Placed = list[tuple[str, Polygon, bool]]  # class, polygon, blocks a doorway/the corridor


def _place_blockers(
    layout: Layout, placer: Placer, obstacles: int, o: WorldOptions, rng: np.random.Generator
) -> Placed:
    """White-listed boxes in doorways (one each) and across the corridor, about
    ``blocking_fraction`` of all obstacles (at least one when the fraction is positive)."""
    r = o.robot_radius
    n_block = round(o.blocking_fraction * obstacles)
    if o.blocking_fraction > 0 and obstacles > 0 and (layout.doorways or layout.corridor):
        n_block = max(1, n_block)
    n_corr = n_block // 2 if layout.corridor is not None else 0
    n_door = min(n_block - n_corr, len(layout.doorways))
    n_corr = n_block - n_door if layout.corridor is not None else 0
    placed: Placed = []
    for i in rng.permutation(len(layout.doorways)):
        if len(placed) >= n_door:
            break
        d = layout.doorways[int(i)]
        for _ in range(o.max_tries):
            poly = _door_blocker(d.gap, d.axis, r, rng)
            if placer.try_place(poly, doors=False, corridor=False, fixed=False):
                placed.append(("box", poly, True))
                break
    if layout.corridor is not None:
        for _ in range(n_corr):
            for _ in range(o.max_tries):
                poly = _corridor_blocker(layout.corridor, r, rng)
                if placer.try_place(poly, doors=True, corridor=False, fixed=False):
                    placed.append(("box", poly, True))
                    break
    return placed


def _place_furniture(
    layout: Layout, placer: Placer, n: int, o: WorldOptions, rng: np.random.Generator
) -> Placed:
    """``n`` ordinary obstacles by :func:`class_quota`, largest classes first; a class
    is given up after :data:`CLASS_GIVE_UP` obstacles in a row found no place."""
    quota = class_quota(n)
    placed: Placed = []
    for cls in CLASSES:
        fixed = cls not in MOVABLE_CLASSES
        failures = 0
        for _ in range(quota[cls]):
            if failures >= CLASS_GIVE_UP:
                break
            for _ in range(o.max_tries):
                poly = _furniture(cls, layout, rng)
                if poly is not None and placer.try_place(
                    poly, doors=True, corridor=True, fixed=fixed
                ):
                    placed.append((cls, poly, False))
                    failures = 0
                    break
            else:
                failures += 1
    return placed


def _extra_robot(
    layout: Layout,
    goals: int,
    radius: float,
    doors: list[Polygon],
    placer: Placer,
    labels: np.ndarray,
    home: int,
    taken: list[tuple[float, float]],
    rng: np.random.Generator,
    tries: int,
) -> list[tuple[float, float, float]] | None:
    """Start then goals of one more robot in the finished world, or None if none fit.

    Every pose is clear of walls (as for the first robot), of every obstacle by
    ``radius + DISC_MARGIN``, at least :func:`robot_gap` from every pose of the robots
    already placed (``taken``) and 1 m from its own other poses, in the free component
    ``home`` of ``labels`` (reachable from the first robot's start without moving an
    obstacle the robots may not move); outside the doorways when it can be.
    """
    rooms = layout.rooms
    start_room = int(rng.integers(len(rooms)))
    others = [int(i) for i in rng.permutation(len(rooms)) if i != start_room]
    order = [start_room] + [(others or [start_room])[j % max(1, len(others))] for j in range(goals)]
    keep_out = shapely.union_all([shapely.buffer(d, radius) for d in doors]) if doors else None
    gap = robot_gap(radius)
    grid = placer.grid
    poses: list[tuple[float, float, float]] = []

    def fits(x: float, y: float, strict: bool) -> bool:
        if strict and keep_out is not None and keep_out.contains(Point(x, y)):
            return False
        if any(math.hypot(x - p[0], y - p[1]) < 1.0 for p in poses):
            return False
        if any(math.hypot(x - p[0], y - p[1]) < gap for p in taken):
            return False
        if int(labels[grid.cell((x, y))]) != home:
            return False
        return placer.clear_of_obstacles((x, y), radius + DISC_MARGIN)

    for ri in order:
        spot: tuple[float, float] | None = None
        # the room drawn first, then (when it is full) every room in a drawn order
        for room in [ri, *(int(i) for i in rng.permutation(len(rooms)))]:
            x0, y0, x1, y1 = rooms[room].metres()
            m = radius + POSE_MARGIN
            if x1 - x0 <= 2 * m or y1 - y0 <= 2 * m:
                continue
            for strict in (True, False):
                for _ in range(tries):
                    x = round(float(rng.uniform(x0 + m, x1 - m)), 2)
                    y = round(float(rng.uniform(y0 + m, y1 - m)), 2)
                    if fits(x, y, strict):
                        spot = (x, y)
                        break
                if spot is not None:
                    break
            if spot is not None:
                break
        if spot is None:
            return None
        poses.append((spot[0], spot[1], float(rng.integers(-179, 181))))
    return poses


def robot_gap(radius: float) -> float:
    """Least distance between a pose of one robot and any pose of another (m): their
    discs apart by twice :data:`DISC_MARGIN`, and never under 1 m."""
    return max(1.0, 2 * radius + 2 * DISC_MARGIN)
