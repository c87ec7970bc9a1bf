"""Small hand-made worlds for planner and simulator tests (built in code, no files)."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

from shapely.geometry import Polygon, box

from snamo.geometry import Pose
from snamo.scenario.model import PlannerSettings, RobotSpec, Scenario, SensorSpec
from snamo.world.knowledge import Knowledge
from snamo.world.world import Obstacle, TabooZone, Wall, World

Box = tuple[float, float, float, float]


def rect(x0: float, y0: float, x1: float, y1: float) -> Polygon:
    return box(x0, y0, x1, y1)


def frame_walls(w: float, h: float, t: float = 0.2) -> list[Wall]:
    """Four walls of thickness t enclosing [0, w] x [0, h] (inner faces on the bounds)."""
    return [
        Wall("south", rect(-t, -t, w + t, 0.0)),
        Wall("north", rect(-t, h, w + t, h + t)),
        Wall("west", rect(-t, 0.0, 0.0, h)),
        Wall("east", rect(w, 0.0, w + t, h)),
    ]


def make_scenario(
    size: tuple[float, float],
    walls: Iterable[Wall] = (),
    obstacles: Iterable[Obstacle] = (),
    taboo: Iterable[TabooZone] = (),
    start: Pose = Pose(1.0, 1.0, 0.0),
    goals: Sequence[Pose] = (Pose(2.0, 2.0, 0.0),),
    movable: Iterable[str] = ("box",),
    push_only: Iterable[str] = ("box",),
    radius: float = 0.4,
    resolution: float = 0.1,
    semantic: SensorSpec = SensorSpec(0.0, 3.0, math.radians(180)),
    geometric: SensorSpec = SensorSpec(0.0, 3.0, math.radians(180)),
    push_cost: float = 1.0,
    algorithm: str = "snamo",
    knows: str = "everything",
    time_budget_s: float = 10.0,
) -> Scenario:
    w, h = size
    world = World(
        (-0.2, -0.2, w + 0.2, h + 0.2),
        tuple(frame_walls(w, h)) + tuple(walls),
        {o.id: o for o in obstacles},
        tuple(taboo),
    )
    robot = RobotSpec(
        radius,
        start,
        tuple(goals),
        frozenset(movable),
        frozenset(push_only),
        geometric,
        semantic,
        knows,  # type: ignore[arg-type]
    )
    return Scenario(
        "test",
        resolution,
        world,
        (robot,),
        PlannerSettings(algorithm, None, push_cost, time_budget_s),  # type: ignore[arg-type]
    )


def knowledge_of(s: Scenario, identified: bool = True) -> Knowledge:
    k = Knowledge.seeded(s.world, "everything", s.robot.movable_classes, s.robot.push_only_classes)
    if not identified:
        from dataclasses import replace

        k.obstacles = {i: replace(o, cls=None) for i, o in k.obstacles.items()}
    return k


def truth_of(s: Scenario) -> Knowledge:
    """What the diagnosis's checks know (:func:`snamo.sim.diagnose.truth_knowledge`):
    everything, and every physically fixed obstacle (``movable: false``) blacklisted."""
    k = knowledge_of(s)
    for oid, o in s.world.obstacles.items():
        if not o.movable:
            k.blacklist(oid)
    return k


def corridor_world(
    box_x: float = 5.5,
    cls: str = "box",
    taboo: Sequence[TabooZone] = (),
    start: Pose = Pose(2.0, 3.0, 0.0),
    goal: Pose = Pose(10.0, 1.5, 0.0),
    **kw,
) -> Scenario:
    """West room, a 1.4 m corridor (x 5..7, y 2.3..3.7), east room; a 1 m box in the corridor."""
    walls = [Wall("block_s", rect(5.0, 0.0, 7.0, 2.3)), Wall("block_n", rect(5.0, 3.7, 7.0, 6.0))]
    obstacles = [Obstacle("box_1", cls, rect(box_x, 2.5, box_x + 1.0, 3.5))]
    return make_scenario((12.0, 6.0), walls, obstacles, taboo, start=start, goals=(goal,), **kw)


def hall_document() -> dict[str, Any]:
    """A snamo/1 document (a fresh dict): a 10 m x 4 m hall split by a wall with a
    1.4 m door at x = 5, the robot (radius 0.25) from its west end to its east end,
    nobody in it (the people tests add their people)."""
    return {
        "format": "snamo/1",
        "name": "hall",
        "resolution": 0.05,
        "world": {
            "bounds": [0, 0, 10, 4],
            "walls": [
                {"id": "w_low", "polygon": [[4.8, 0], [5.2, 0], [5.2, 1.3], [4.8, 1.3]]},
                {"id": "w_high", "polygon": [[4.8, 2.7], [5.2, 2.7], [5.2, 4], [4.8, 4]]},
            ],
            "obstacles": [],
        },
        "robot": {
            "radius": 0.25,
            "start": [1, 2, 0],
            "goals": [[9, 2, 0]],
            "movable_classes": ["box"],
            "push_only_classes": ["box"],
            "knows": "everything",
        },
        "humans": [],
    }


def three_crates_in_a_corridor(
    crate_1_x0: float = 7.3, start: Pose = Pose(2.0, 3.0, 0.0)
) -> Scenario:
    """Three crates (movable, not push-only) in a row in a 1.4 m corridor from x = 7 to
    13.5 between two blocks, the goal (15.5, 1.5) past its east end, south of it;
    ``crate_1_x0``: where crate_1 begins (7.3: in the corridor's mouth)."""
    walls = [Wall("block_s", rect(7.0, 0.0, 13.5, 2.3)), Wall("block_n", rect(7.0, 3.7, 13.5, 8.0))]
    obstacles = [
        Obstacle("crate_1", "crate", rect(crate_1_x0, 2.5, crate_1_x0 + 1.0, 3.5)),
        Obstacle("crate_2", "crate", rect(9.6, 2.5, 10.6, 3.5)),
        Obstacle("crate_3", "crate", rect(12.0, 2.5, 13.0, 3.5)),
    ]
    return make_scenario(
        (17.0, 8.0), walls, obstacles, start=start,
        goals=(Pose(15.5, 1.5, 0.0),), movable=("crate",), push_only=(),
    )  # fmt: skip
