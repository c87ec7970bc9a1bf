"""Small hand-made multi-robot worlds (built in code, no files), and a random generator.

Every world is at 0.1 m with robots of radius 0.3 m; a "1-robot-wide" passage is 0.9 m
wide (two robots need 1.2 m to pass each other). Robots are listed in priority order
(first = highest), as in a ``robots:`` file.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np
import shapely
from shapely.geometry import Point

from snamo.geometry import Pose, wrap_angle
from snamo.scenario.model import (
    CoordinationSettings,
    PlannerSettings,
    RobotSpec,
    Scenario,
    SensorSpec,
)
from snamo.world.world import Obstacle, Wall, World
from worlds import frame_walls, rect

RADIUS = 0.3
#: Width of a passage one robot fits in and two cannot share.
LANE = 0.9
SENSOR = SensorSpec(0.0, 3.0, math.radians(180))


def robot(
    rid: str,
    start: Pose,
    goals: Sequence[Pose],
    radius: float = RADIUS,
    movable: Iterable[str] = ("box",),
    push_only: Iterable[str] = ("box",),
    sensor: SensorSpec = SENSOR,
    knows: str = "everything",
) -> RobotSpec:
    """One robot entry (same sensor for geometry and semantics)."""
    return RobotSpec(
        radius,
        start,
        tuple(goals),
        frozenset(movable),
        frozenset(push_only),
        sensor,
        sensor,
        knows,  # type: ignore[arg-type]
        id=rid,
    )


def multi_scenario(
    name: str,
    size: tuple[float, float],
    walls: Iterable[Wall],
    obstacles: Iterable[Obstacle],
    robots: Sequence[RobotSpec],
    coordination: CoordinationSettings | None = None,
    resolution: float = 0.1,
    push_cost: float = 1.0,
    algorithm: str = "snamo",
) -> Scenario:
    """A framed ``size`` world with extra ``walls``, ``obstacles`` and ``robots``."""
    w, h = size
    world = World(
        (-0.2, -0.2, w + 0.2, h + 0.2),
        tuple(frame_walls(w, h)) + tuple(walls),
        {o.id: o for o in obstacles},
        (),
    )
    return Scenario(
        name,
        resolution,
        world,
        tuple(robots),
        PlannerSettings(algorithm, None, push_cost, 10.0),  # type: ignore[arg-type]
        coordination=coordination or CoordinationSettings(),
    )


# ------------------------------------------------------------------------------ (a)

#: The corridor swap's side alcove (north of the corridor, in its middle).
ALCOVE = (2.55, LANE, 3.45, 2 * LANE)


def corridor_swap(coordination: CoordinationSettings | None = None) -> Scenario:
    """Two robots swap the ends of a 6 m corridor one robot wide (y in [0, 0.9]).

    A 0.9 x 0.9 m alcove opens north of its middle (:data:`ALCOVE`): the only place
    where one robot can stand out of the other's way. Each robot's goal is the other's
    start, so neither can reach it while the other stays in the corridor.
    """
    x0, y0, x1, y1 = ALCOVE
    walls = [Wall("north_w", rect(0.0, y0, x0, y1)), Wall("north_e", rect(x1, y0, 6.0, y1))]
    west, east = Pose(0.5, LANE / 2, 0.0), Pose(5.5, LANE / 2, math.pi)
    robots = [robot("robot_0", west, [east]), robot("robot_1", east, [west])]
    return multi_scenario("corridor-swap", (6.0, y1), walls, (), robots, coordination)


# ------------------------------------------------------------------------------ (b), (c)

#: The y range of the doorway of :func:`shared_box` and :func:`stolen_box`.
DOOR_Y = (2.0, 3.0)


def _door_world(wall_x: float) -> tuple[list[Wall], Obstacle]:
    """A north-south wall (0.2 m thick, west face at ``wall_x``) from y 0 to 5 with a
    1 m doorway (:data:`DOOR_Y`), and a 0.6 x 0.8 m box filling it (push only)."""
    d0, d1 = DOOR_Y
    walls = [
        Wall("wall_s", rect(wall_x, 0.0, wall_x + 0.2, d0)),
        Wall("wall_n", rect(wall_x, d1, wall_x + 0.2, 5.0)),
    ]
    box = Obstacle("door_box", "box", rect(wall_x - 0.2, d0 + 0.1, wall_x + 0.4, d1 - 0.1))
    return walls, box


def shared_box(coordination: CoordinationSettings | None = None) -> Scenario:
    """Two robots west of a wall whose only doorway a box blocks; both goals are east.

    ``robot_0`` starts 0.9 m from the box's push side, ``robot_1`` 1.7 m away: both
    plans push the same box; once ``robot_0`` has pushed it out of the doorway,
    ``robot_1`` can walk through without moving it.
    """
    walls, box = _door_world(3.9)
    robots = [
        robot("robot_0", Pose(2.5, 2.5, 0.0), [Pose(7.0, 1.0, 0.0)]),
        robot("robot_1", Pose(2.5, 4.2, 0.0), [Pose(7.0, 4.0, 0.0)]),
    ]
    return multi_scenario("shared-box", (8.0, 5.0), walls, [box], robots, coordination)


def stolen_box(coordination: CoordinationSettings | None = None) -> Scenario:
    """``robot_1`` plans to push the doorway's box, but ``robot_0``, next to it, pushes it
    first, while ``robot_1`` is still 7 m away (beyond its 3 m sensors): the box is not
    where it planned (a stolen obstacle) and it re-plans through the open doorway."""
    walls, box = _door_world(7.9)
    robots = [
        robot("robot_0", Pose(7.0, 2.5, 0.0), [Pose(11.0, 4.2, 0.0)]),
        robot("robot_1", Pose(0.8, 0.8, 0.0), [Pose(11.0, 0.8, 0.0)]),
    ]
    return multi_scenario("stolen-box", (12.0, 5.0), walls, [box], robots, coordination)


def opened_by_another(robot_0_pushes: bool = True, rounds: int = 0) -> Scenario:
    """The doorway of :func:`shared_box`, but ``robot_1`` may move no box: it has no plan
    until ``robot_0`` (which may) pushes the box out of the doorway on its way east.
    ``robot_0_pushes=False``: ``robot_0``'s goal stays west, so nobody ever opens it.
    ``rounds``: ``robot_0`` first goes ``rounds`` times along the south wall, 2.9 m west
    and back (:data:`ROUND_GOALS`), moving nothing ``robot_1`` knows, before it heads
    east (or, without the push, ends there)."""
    walls, box = _door_world(3.9)
    east = Pose(7.0, 1.0, 0.0) if robot_0_pushes else Pose(1.0, 1.0, 0.0)
    laps = [g for _ in range(rounds) for g in ROUND_GOALS]
    robots = [
        robot("robot_0", Pose(2.5, 2.5, 0.0), [*laps, east]),
        robot("robot_1", Pose(1.0, 4.2, 0.0), [Pose(7.0, 4.0, 0.0)], movable=(), push_only=()),
    ]
    return multi_scenario("opened-by-another", (8.0, 5.0), walls, [box], robots)


#: One round of :func:`opened_by_another`'s ``robot_0`` along the south wall.
ROUND_GOALS = (Pose(0.5, 0.5, math.pi), Pose(3.4, 0.5, 0.0))


# ------------------------------------------------------------------------------ (d)

#: The ring of :func:`three_cycle`: a square of side ``RING`` around a block (a pillar)
#: of side ``BLOCK``; its centre line runs ``LANE / 2`` from the walls.
BLOCK = 0.3
RING = BLOCK + 2 * LANE
#: The alcove north of the ring's north-west corner: a place to step aside.
RING_ALCOVE = (0.0, RING, LANE, RING + LANE)
#: Waits of :func:`three_cycle` (steps): long enough for the robot behind to arrive.
RING_WAITS = (30, 40)


def ring_point(s: float, turn: float = 0.0) -> Pose:
    """The point at arc length ``s`` along the ring's centre line, counter-clockwise from
    its south-west corner, heading counter-clockwise plus ``turn`` (radians)."""
    c0, c1 = LANE / 2, RING - LANE / 2
    side = c1 - c0
    s %= 4 * side
    k, u = int(s // side), round(s % side, 9)
    x, y = [(c0 + u, c0), (c1, c0 + u), (c1 - u, c1), (c0, c1 - u)][k]
    return Pose(round(x, 9), round(y, 9), wrap_angle(k * math.pi / 2 + turn))


def three_cycle(coordination: CoordinationSettings | None = None) -> Scenario:
    """Three robots on a ring one robot wide (4.8 m round) around a 0.3 m block; each
    robot's goal is the next one's start counter-clockwise, the shorter way (1.2, 1.4
    and 2.2 m).

    ``robot_1`` starts facing backwards: while it turns, ``robot_0`` catches up with it
    and waits; ``robot_2`` catches up with the waiting ``robot_0`` and waits;
    ``robot_1`` then has the waiting ``robot_2`` on its way. No re-plan around the
    robot ahead reaches a goal that robot stands on: a wait-for cycle of length 3.
    Waits are long (:data:`RING_WAITS`; the default coordination otherwise) so that
    each robot ahead is still there when the one behind arrives. An alcove north of
    the ring's north-west corner (:data:`RING_ALCOVE`) is on ``robot_2``'s way and no
    other's: a place to step aside.
    """
    if coordination is None:
        lo, hi = RING_WAITS
        coordination = CoordinationSettings(wait_min=lo, wait_max=hi)
    _, y0, x1, y1 = RING_ALCOVE
    walls = [
        Wall("block", rect(LANE, LANE, LANE + BLOCK, LANE + BLOCK)),
        Wall("north", rect(x1, y0, RING, y1)),
    ]
    spots = [ring_point(0.1), ring_point(1.3, math.pi), ring_point(2.7)]
    goals = [spots[1], spots[2], ring_point(0.1 + 4 * (RING - LANE))]
    robots = [robot(f"robot_{k}", spots[k], [goals[k]]) for k in range(3)]
    return multi_scenario("three-cycle", (RING, y1), walls, (), robots, coordination)


# ------------------------------------------------------------------------------ (f)

#: The long corridor of :func:`long_swap`: 8 m, one robot wide (y in [0, LANE]).
LONG = 8.0


def long_swap(
    alcove_at: str = "west",
    order: tuple[str, str] = ("west", "east"),
    walled: bool = False,
    coordination: CoordinationSettings | None = None,
    alcove_box: bool = False,
    apart: float | None = None,
    alcove_movable: bool = False,
) -> Scenario:
    """Two robots swap the ends of an 8 m corridor one robot wide; its only alcove (0.9 x
    0.9 m, north) opens 1 m from the ``alcove_at`` end, far from where they meet.

    ``order``: the robots' priority order (their ids are their starts). ``walled``: the
    world is 8 x 4 m and everything but the corridor and the alcove is wall (the map's
    bounds hold no free space). ``alcove_box``: an unmovable pillar fills the alcove:
    no robot can ever step aside, the swap is impossible. ``apart``: the robots start
    face to face in the corridor's middle, their centres this far apart (m), and go to
    its far ends. ``alcove_movable``: the pillar is a box instead, movable but out of
    every robot's reach (the static map has a place, nobody ever frees it).
    """
    a0 = 1.0 if alcove_at == "west" else LONG - 1.0 - LANE
    alcove = (a0, LANE, a0 + LANE, 2 * LANE)
    height = 4.0 if walled else 2 * LANE
    walls = [
        Wall("north_w", rect(0.0, LANE, a0, height)),
        Wall("north_e", rect(a0 + LANE, LANE, LONG, height)),
    ]
    if walled:
        walls.append(Wall("north_top", rect(a0, 2 * LANE, a0 + LANE, height)))
    obstacles = []
    if alcove_box or alcove_movable:
        x0, y0, x1, y1 = alcove
        pillar = rect(x0 + 0.05, y0 + 0.1, x1 - 0.05, y1 - 0.05)
        if alcove_movable:
            obstacles.append(Obstacle("box_alcove", "box", pillar, movable=True))
        else:
            obstacles.append(Obstacle("pillar", "pillar", pillar, movable=False))
    starts = {"west": Pose(0.5, LANE / 2, 0.0), "east": Pose(LONG - 0.5, LANE / 2, math.pi)}
    goals = {"west": starts["east"], "east": starts["west"]}
    if apart is not None:
        mid = LONG / 2
        starts = {
            "west": Pose(mid - apart / 2, LANE / 2, 0.0),
            "east": Pose(mid + apart / 2, LANE / 2, math.pi),
        }
    robots = [robot(rid, starts[rid], [goals[rid]]) for rid in order]
    name = (
        f"long-swap-{alcove_at}"
        + ("-walled" if walled else "")
        + ("-boxed" if alcove_box else "")
        + ("-box-in-alcove" if alcove_movable else "")
        + (f"-apart-{apart:g}" if apart is not None else "")
    )
    return multi_scenario(name, (LONG, height), walls, obstacles, robots, coordination)


def long_swap_alcove(alcove_at: str) -> tuple[float, float, float, float]:
    a0 = 1.0 if alcove_at == "west" else LONG - 1.0 - LANE
    return (a0, LANE, a0 + LANE, 2 * LANE)


#: The doorway of :func:`doorway_four`: x in [2.9, 3.1] (the wall), y in DOORWAY_Y.
DOORWAY_Y = (2.05, 2.95)


def doorway_four(coordination: CoordinationSettings | None = None) -> Scenario:
    """Four robots, two in each half of a 6 x 5 m room split by a wall with one doorway
    one robot wide (:data:`DOORWAY_Y`); each goes to the other half (two pairs swap)."""
    d0, d1 = DOORWAY_Y
    walls = [
        Wall("wall_s", rect(2.9, 0.0, 3.1, d0)),
        Wall("wall_n", rect(2.9, d1, 3.1, 5.0)),
    ]
    west = [Pose(1.5, 1.5, 0.0), Pose(1.5, 3.5, 0.0)]
    east = [Pose(4.5, 1.5, math.pi), Pose(4.5, 3.5, math.pi)]
    robots = [
        robot("robot_0", west[0], [east[1]]),
        robot("robot_1", east[0], [west[1]]),
        robot("robot_2", west[1], [east[0]]),
        robot("robot_3", east[1], [west[0]]),
    ]
    return multi_scenario("doorway-four", (6.0, 5.0), walls, (), robots, coordination)


# ------------------------------------------------------------------------------ (e)


def random_multi_scenario(seed: int, n_robots: int = 2, n_boxes: int = 2) -> Scenario:
    """A random room (5-7 x 4-5.5 m) split by a wall with one or two doorways, boxes
    (some in the doorways), and ``n_robots`` robots: starts and goals on random sides,
    every start and every goal at least a disc and 0.1 m from the other starts (goals:
    from the starts and goals) and from every wall and box. Same seed, same scenario."""
    rng = np.random.default_rng(seed)
    w, h = float(rng.uniform(5.0, 7.0)), float(rng.uniform(4.0, 5.5))
    wx = w / 2
    walls: list[Wall] = []
    doors: list[tuple[float, float]] = []
    y = 0.0
    for g in sorted(rng.uniform(0.6, h - 1.6, size=int(rng.integers(1, 3)))):
        if g <= y + 0.05:
            continue
        walls.append(Wall(f"w{len(walls)}", rect(wx - 0.1, y, wx + 0.1, g)))
        width = float(rng.uniform(0.8, 1.3))
        doors.append((g, min(g + width, h)))
        y = g + width
    if h - y > 0.05:
        walls.append(Wall(f"w{len(walls)}", rect(wx - 0.1, y, wx + 0.1, h)))
    taken = [shapely.union_all([wl.polygon for wl in walls])]
    obstacles: list[Obstacle] = []
    for i in range(n_boxes):
        for _ in range(30):
            if i < len(doors) and rng.random() < 0.7:
                d0, d1 = doors[i]
                cx, cy = wx + rng.uniform(-0.4, 0.4), (d0 + d1) / 2 + rng.uniform(-0.2, 0.2)
            else:
                cx, cy = rng.uniform(0.5, w - 0.5), rng.uniform(0.5, h - 0.5)
            bw, bh = rng.uniform(0.4, 0.8, size=2)
            poly = rect(cx - bw / 2, cy - bh / 2, cx + bw / 2, cy + bh / 2)
            if poly.within(rect(0.0, 0.0, w, h)) and all(poly.distance(t) > 0.01 for t in taken):
                obstacles.append(Obstacle(f"o{i}", "box" if rng.random() < 0.8 else "chair", poly))
                taken.append(poly)
                break
    solid = shapely.union_all(taken)
    frame = rect(0.0, 0.0, w, h).exterior

    def free_pose(side: int, avoid: list[Pose]) -> Pose:
        x0, x1 = (RADIUS + 0.1, wx - 0.2 - RADIUS) if side == 0 else (wx + 0.2 + RADIUS, w)
        for _ in range(300):
            x, y = rng.uniform(x0, x1 - RADIUS - 0.1), rng.uniform(RADIUS + 0.1, h - RADIUS - 0.1)
            p = Point(x, y)
            if p.distance(solid) <= RADIUS + 0.1 or p.distance(frame) <= RADIUS + 0.1:
                continue
            if all(math.hypot(x - q.x, y - q.y) > 2 * RADIUS + 0.1 for q in avoid):
                return Pose(float(x), float(y), float(rng.uniform(-math.pi, math.pi)))
        raise ValueError(f"seed {seed}: no free pose for {len(avoid) + 1} robots")

    starts: list[Pose] = []
    goals: list[Pose] = []
    for _ in range(n_robots):
        side = int(rng.integers(0, 2))
        starts.append(free_pose(side, starts))
        goals.append(free_pose(1 - side, starts + goals))
    robots = [robot(f"robot_{k}", starts[k], [goals[k]]) for k in range(n_robots)]
    return multi_scenario(
        f"random-multi-{seed}",
        (w, h),
        walls,
        obstacles,
        robots,
        push_cost=float(rng.choice([1.0, 2.0])),
    )
