"""Why the 8-robot fleet's ``robot_6`` needs another robot for its first goal (seed 0 of
``benchmarks/bench_multi.py --only fleets``; docs/benchmarks.md, "Several robots").

An independent check on the generated world's geometry (shapely and numpy only, nothing
of the planners or the simulator): the argument of the docs, fact by fact.

1. With every movable obstacle removed, the robot's disc can go from its start to the
   goal (so the goal is not ``unreachable``).
2. ``box_1`` is a cut: with it alone added back, no way exists; every way goes through
   the doorway it fills.
3. Of ``box_1``'s four sides, the robot (on the north side of the doorway, every other
   movable obstacle removed, which only adds room) can stand at the north one only, so
   the only move it can give ``box_1`` is a push south (boxes are push-only).
4. Every end of such a push, straight south until the box meets a wall, and every turn
   of it by whole 15-degree units about its centre that meets no wall, still meets the
   taboo zone of the doorway: S-NAMO's rules (no move ends in a taboo zone) forbid every
   move of ``box_1`` by this robot, so with any number of moves it can never pass.
5. A robot on the south side can push ``box_1`` north out of the zone (the fleet's
   ``robot_4`` does): the goal is reachable for the fleet, not for ``robot_6`` alone.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.ndimage as ndi
import shapely
from shapely import affinity

#: The fleet world of benchmarks/bench_multi.py (WORLD) with 8 robots, seed 0.
WORLD = (6, 30, (20.0, 20.0))
CELL = 0.05
TOL = 1e-3  # the contact tolerance of every exact check


@pytest.fixture(scope="module")
def fleet() -> dict[str, object]:
    from snamo.worldgen import generate_world

    rooms, obstacles, size = WORLD
    s = generate_world(rooms, obstacles, size, 0, robots=8, goals=2)
    w = s.world
    r6 = next(r for r in s.robots if r.id == "robot_6")
    walls = shapely.union_all([wl.polygon for wl in w.walls])
    fixed = shapely.union_all([o.polygon for o in w.obstacles.values() if not o.movable])
    return {
        "r": r6.radius,
        "start": (r6.start.x, r6.start.y),
        "goal": (r6.goals[0].x, r6.goals[0].y),
        "static": shapely.union_all([walls, fixed]),
        "walls": walls,
        "box": w.obstacles["box_1"].polygon,
        "zone": next(
            z.polygon for z in w.taboo_zones if z.polygon.intersects(w.obstacles["box_1"].polygon)
        ),
        "bounds": w.bounds,
        "push_only": "box" in r6.push_only_classes,
    }


def _free(f: dict[str, object], extra: object = None) -> tuple[np.ndarray, np.ndarray]:
    """Cell centres and which of them the robot's disc may occupy (8-connected labels)."""
    x0, y0, x1, y1 = f["bounds"]  # type: ignore[misc]
    xs = np.arange(x0 + CELL / 2, x1, CELL)
    ys = np.arange(y0 + CELL / 2, y1, CELL)
    gx, gy = np.meshgrid(xs, ys)
    blocked = f["static"] if extra is None else shapely.union_all([f["static"], extra])
    grown = shapely.buffer(blocked, float(f["r"]) + CELL)  # type: ignore[arg-type]
    free = ~shapely.contains_xy(grown, gx, gy)
    labels, _ = ndi.label(free, structure=np.ones((3, 3)))
    return np.stack([gx, gy]), labels


def _label_at(grid: np.ndarray, labels: np.ndarray, p: tuple[float, float]) -> int:
    d = (grid[0] - p[0]) ** 2 + (grid[1] - p[1]) ** 2
    d[labels == 0] = np.inf
    i = np.unravel_index(np.argmin(d), d.shape)
    assert d[i] < (2 * CELL) ** 2, "no free cell near the point"
    return int(labels[i])


def test_free_path_with_the_movables_removed(fleet: dict[str, object]) -> None:
    grid, labels = _free(fleet)
    s = _label_at(grid, labels, fleet["start"])  # type: ignore[arg-type]
    assert s == _label_at(grid, labels, fleet["goal"])  # type: ignore[arg-type]


def test_box_1_is_a_cut(fleet: dict[str, object]) -> None:
    grid, labels = _free(fleet, fleet["box"])
    s = _label_at(grid, labels, fleet["start"])  # type: ignore[arg-type]
    assert s != _label_at(grid, labels, fleet["goal"])  # type: ignore[arg-type]


def _sides(box: object, r: float) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """(where the robot stands to push the side, the push direction) per side."""
    pts = list(box.exterior.coords)[:-1]  # type: ignore[attr-defined]
    c = box.centroid  # type: ignore[attr-defined]
    out = []
    for a, b in zip(pts, pts[1:] + pts[:1], strict=True):
        mx, my = (a[0] + b[0]) / 2, (a[1] + b[1]) / 2
        nx, ny = b[1] - a[1], a[0] - b[0]
        n = math.hypot(nx, ny)
        nx, ny = nx / n, ny / n
        if nx * (mx - c.x) + ny * (my - c.y) < 0:
            nx, ny = -nx, -ny  # outward
        out.append(((mx + nx * (r + 0.02), my + ny * (r + 0.02)), (-nx, -ny)))
    return out


def test_the_robot_reaches_the_north_side_only(fleet: dict[str, object]) -> None:
    grid, labels = _free(fleet, fleet["box"])
    mine = _label_at(grid, labels, fleet["start"])  # type: ignore[arg-type]
    grown = shapely.buffer(
        shapely.union_all([fleet["static"], fleet["box"]]),
        float(fleet["r"]),  # type: ignore[arg-type]
    )
    reach = []
    for at, push in _sides(fleet["box"], float(fleet["r"])):  # type: ignore[arg-type]
        free = not shapely.contains_xy(grown, *at)
        if free and _label_at(grid, labels, at) == mine:
            reach.append(push)
    assert fleet["push_only"] and reach == [pytest.approx((0.0, -1.0), abs=1e-9)]


def _meets(p: object, zone: object) -> bool:
    return bool(shapely.buffer(p, -TOL, join_style="mitre").intersects(zone))  # type: ignore[arg-type]


def _ends(box: object, walls: object, direction: tuple[float, float]) -> list[object]:
    """The box after every push of 1 cm steps along ``direction`` until it meets a wall."""
    assert not _meets(box, walls)
    out, d = [], 0.0
    while d < 5.0:
        p = affinity.translate(box, direction[0] * d, direction[1] * d)  # type: ignore[arg-type]
        if _meets(p, walls):
            break
        out.append(p)
        d += 0.01
    return out


def test_every_push_south_ends_in_the_doorway_zone(fleet: dict[str, object]) -> None:
    box, walls, zone = fleet["box"], fleet["walls"], fleet["zone"]
    ends = _ends(box, walls, (0.0, -1.0))
    assert len(ends) > 100  # the push goes 1 m and more south before the wall
    turned = 0
    for p in ends:
        assert _meets(p, zone)
        for k in range(1, 24):
            q = affinity.rotate(p, 15 * k, origin="centroid")  # type: ignore[arg-type]
            if shapely.intersection(q, walls).area <= 1e-9:  # type: ignore[arg-type]
                turned += 1
                assert _meets(q, zone)
    assert turned > 0  # some turns are possible, none leaves the zone


def test_a_push_north_from_the_south_side_clears_the_zone(fleet: dict[str, object]) -> None:
    box, walls, zone = fleet["box"], fleet["walls"], fleet["zone"]
    assert any(not _meets(p, zone) for p in _ends(box, walls, (0.0, 1.0)))
