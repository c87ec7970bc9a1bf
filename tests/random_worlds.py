"""Random small worlds for property tests: a room split by a wall with doorways,
boxes (some in the doorways), taboo zones, a start on one side and a goal on the other."""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import Point, Polygon

from snamo.geometry import Pose
from snamo.scenario.model import Scenario, SensorSpec
from snamo.world.world import Obstacle, TabooZone, Wall
from worlds import make_scenario, rect


def _convex(rng: np.random.Generator, cx: float, cy: float, size: float) -> Polygon:
    if rng.random() < 0.6:  # rotated rectangle
        w, h = size * rng.uniform(0.6, 1.0), size * rng.uniform(0.6, 1.0)
        a = rng.uniform(0, math.pi)
        pts = np.array([[-w, -h], [w, -h], [w, h], [-w, h]]) / 2
        rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        pts = pts @ rot.T
    else:  # random convex hull
        pts = rng.uniform(-size / 2, size / 2, size=(7, 2))
    poly = shapely.convex_hull(shapely.multipoints(pts + (cx, cy)))
    return shapely.set_precision(poly, 1e-6).normalize()


def random_scenario(seed: int, radius: float = 0.3, n_boxes: int = 3) -> Scenario:
    rng = np.random.default_rng(seed)
    w, h = float(rng.uniform(5.0, 7.0)), float(rng.uniform(4.0, 5.5))
    wx = w / 2
    # Dividing wall with one or two doorways.
    gaps = sorted(rng.uniform(0.6, h - 1.6, size=int(rng.integers(1, 3))))
    walls: list[Wall] = []
    y = 0.0
    doors: list[tuple[float, float]] = []
    for g in gaps:
        if g - y > 0.05:
            walls.append(Wall(f"w{len(walls)}", rect(wx - 0.1, y, wx + 0.1, g)))
        width = float(rng.uniform(0.8, 1.2))
        doors.append((g, g + width))
        y = g + width
    if h - y > 0.05:
        walls.append(Wall(f"w{len(walls)}", rect(wx - 0.1, y, wx + 0.1, h)))
    solid = shapely.union_all([wl.polygon for wl in walls])
    obstacles: list[Obstacle] = []
    taken = [solid]
    classes = ["box", "box", "chair"]
    for i in range(n_boxes):
        for _ in range(30):
            if i < len(doors) and rng.random() < 0.8:  # block a doorway
                d0, d1 = doors[i]
                cx, cy = wx + rng.uniform(-0.6, 0.6), (d0 + d1) / 2 + rng.uniform(-0.2, 0.2)
            else:
                cx, cy = rng.uniform(0.5, w - 0.5), rng.uniform(0.5, h - 0.5)
            poly = _convex(rng, cx, cy, float(rng.uniform(0.4, 0.9)))
            inside = poly.within(rect(0.0, 0.0, w, h))
            if inside and all(poly.intersection(t).area < 1e-9 for t in taken):
                obstacles.append(Obstacle(f"o{i}", classes[int(rng.integers(0, 3))], poly))
                taken.append(poly)
                break
    taboo = [
        TabooZone(f"t{j}", rect(x0, y0, x0 + rng.uniform(0.5, 1.5), y0 + rng.uniform(0.5, 1.5)))
        for j in range(int(rng.integers(0, 3)))
        for x0, y0 in [(rng.uniform(0, w - 1), rng.uniform(0, h - 1))]
    ]
    everything = shapely.union_all(taken)

    def free_pose(x0: float, x1: float) -> Pose:
        for _ in range(200):
            x, y = rng.uniform(x0, x1), rng.uniform(radius, h - radius)
            if Point(x, y).distance(everything) > radius + 0.02:
                return Pose(float(x), float(y), float(rng.uniform(-math.pi, math.pi)))
        return Pose(radius + 0.05, radius + 0.05, 0.0)

    start = free_pose(radius + 0.05, wx - 0.1 - radius - 0.05)
    goal = free_pose(wx + 0.1 + radius + 0.05, w - radius - 0.05)
    return make_scenario(
        (w, h),
        walls,
        obstacles,
        taboo,
        start=start,
        goals=(goal,),
        movable=("box",),
        push_only=("box",) if rng.random() < 0.5 else (),
        radius=radius,
        resolution=0.1,
        semantic=SensorSpec(float(rng.choice([0.0, 0.5])), 2.5, math.radians(100)),
        push_cost=float(rng.choice([1.0, 2.0])),
    )


#: Classes of :func:`small_world`: white-listed (box, cart, bench) or not (chair, plant).
SMALL_MOVABLE = ("box", "cart", "bench")
SMALL_CLASSES = ("box", "cart", "bench", "chair", "plant")


def _small_shape(rng: np.random.Generator, cx: float, cy: float) -> Polygon:
    kind = rng.random()
    if kind < 0.3:  # long and thin: wider than the semantic cone from close by
        w, h = rng.uniform(0.8, 1.4), rng.uniform(0.15, 0.25)
    elif kind < 0.8:
        w, h = rng.uniform(0.2, 0.5), rng.uniform(0.2, 0.5)
    else:
        pts = rng.uniform(-0.25, 0.25, size=(6, 2))
        poly = shapely.convex_hull(shapely.multipoints(pts + (cx, cy)))
        return shapely.set_precision(poly, 1e-6).normalize()
    a = float(rng.choice([0.0, math.pi / 2])) if rng.random() < 0.7 else rng.uniform(0, math.pi)
    pts = np.array([[-w, -h], [w, -h], [w, h], [-w, h]]) / 2
    rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    poly = shapely.convex_hull(shapely.multipoints(pts @ rot.T + (cx, cy)))
    return shapely.set_precision(poly, 1e-6).normalize()


def small_world(seed: int, n_obstacles: int, radius: float = 0.2) -> Scenario:
    """A 4 x 3 m room split by a wall with one or two doorways, at 0.1 m.

    ``n_obstacles`` (0-6) of varied sizes (some longer than the semantic cone is
    wide), white-listed and other classes, pullable and push-only ones, some in
    the doorways; taboo zones beside the doorways and elsewhere; the start west
    of the wall, the goal east of it. For the reference-planner oracle.
    """
    rng = np.random.default_rng(seed)
    w, h = 4.0, 3.0
    wx = float(rng.uniform(1.6, 2.4))
    t = 0.15
    walls: list[Wall] = []
    doors: list[tuple[float, float]] = []
    y = 0.0
    for g in sorted(rng.uniform(0.3, h - 1.2, size=int(rng.integers(1, 3)))):
        if g <= y + 0.05:
            continue
        walls.append(Wall(f"w{len(walls)}", rect(wx - t / 2, y, wx + t / 2, g)))
        width = float(rng.uniform(0.5, 0.9))
        doors.append((g, min(g + width, h)))
        y = g + width
    if h - y > 0.05:
        walls.append(Wall(f"w{len(walls)}", rect(wx - t / 2, y, wx + t / 2, h)))
    taken = [shapely.union_all([wl.polygon for wl in walls])]
    room = rect(0.0, 0.0, w, h)
    obstacles: list[Obstacle] = []
    for i in range(n_obstacles):
        for _ in range(40):
            if i < len(doors) and rng.random() < 0.7:
                d0, d1 = doors[i]
                cx, cy = wx + rng.uniform(-0.4, 0.4), (d0 + d1) / 2 + rng.uniform(-0.15, 0.15)
            else:
                cx, cy = rng.uniform(0.3, w - 0.3), rng.uniform(0.3, h - 0.3)
            poly = _small_shape(rng, cx, cy)
            if poly.within(room) and all(poly.distance(q) > 0.01 for q in taken):
                cls = SMALL_CLASSES[int(rng.integers(0, len(SMALL_CLASSES)))]
                obstacles.append(Obstacle(f"o{i}", cls, poly))
                taken.append(poly)
                break
    taboo: list[TabooZone] = []
    for d0, d1 in doors:
        if rng.random() < 0.5:
            side = float(rng.choice([-1.0, 1.0]))
            x0 = wx + side * t / 2
            x1 = x0 + side * rng.uniform(0.3, 0.8)
            taboo.append(
                TabooZone(f"t{len(taboo)}", rect(min(x0, x1), d0 - 0.1, max(x0, x1), d1 + 0.1))
            )
    if rng.random() < 0.4:
        x0, y0 = rng.uniform(0.0, w - 0.8), rng.uniform(0.0, h - 0.8)
        taboo.append(
            TabooZone(
                f"t{len(taboo)}",
                rect(x0, y0, x0 + rng.uniform(0.4, 0.8), y0 + rng.uniform(0.4, 0.8)),
            )
        )
    everything = shapely.union_all(taken)

    def free_pose(x0: float, x1: float) -> Pose:
        for _ in range(300):
            x, y = rng.uniform(x0, x1), rng.uniform(radius + 0.02, h - radius - 0.02)
            if Point(x, y).distance(everything) > radius + 0.02:
                return Pose(float(x), float(y), float(rng.uniform(-math.pi, math.pi)))
        return Pose(radius + 0.05, radius + 0.05, 0.0)

    start = free_pose(radius + 0.02, wx - t / 2 - radius - 0.02)
    goal = free_pose(wx + t / 2 + radius + 0.02, w - radius - 0.02)
    push_only = tuple(c for c in ("box", "bench") if rng.random() < 0.5)
    return make_scenario(
        (w, h),
        walls,
        obstacles,
        taboo,
        start=start,
        goals=(goal,),
        movable=SMALL_MOVABLE,
        push_only=push_only,
        radius=radius,
        resolution=0.1,
        semantic=SensorSpec(
            float(rng.choice([0.0, 0.3])),
            float(rng.uniform(1.2, 2.5)),
            math.radians(float(rng.uniform(60.0, 120.0))),
        ),
        push_cost=float(rng.choice([1.0, 2.0])),
        time_budget_s=60.0,
    )
