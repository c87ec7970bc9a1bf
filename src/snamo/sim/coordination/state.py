"""What the coordinator keeps per robot, and what it records."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from snamo.geometry import Pose
from snamo.sim.coordination.deadlocks import Spot
from snamo.sim.validity import Exec


@dataclass(frozen=True)
class CoordEvent:
    """Something the coordination did or found, at a tick."""

    tick: int
    kind: str  # a conflict kind, or wait, replan, deadlock, evade, evaded, deadlock-resolved
    robots: tuple[str, ...]  # the robot concerned first, then the others involved
    detail: str = ""


@dataclass
class Evasion:
    members: tuple[str, ...]  # the deadlock's robots (or the robot this one blocks)
    deadlock: int | None  # index in the deadlocks found, None when yielding while parked
    phase: str = "plan"  # plan -> go -> wait
    exec: Exec | None = None
    wait_left: int = 0
    held: int = 0  # steps held by the collision guard while going
    #: The places to try, best first (None: found when it sets off).
    spots: list[Spot] | None = None
    #: Its way to its goal from the place aside (what the others must have passed).
    route: list[tuple[float, float]] | None = None
    waited: int = 0  # steps waited aside
    cap: float = 0.0  # steps it waits aside at most


@dataclass
class RobotState:
    """The coordinator's view of one robot."""

    phase: str = "free"  # free | waited | replanned
    wait_left: int = 0
    waiting_on: frozenset[str] = frozenset()
    hard: bool = False
    episode: frozenset[tuple[str, str]] = frozenset()  # (kind, other) counted already
    avoid: frozenset[str] = frozenset()  # robots planned around in the current plan
    pending: str | None = None  # a re-plan asked for by what another robot did
    #: The last plan towards the goal that was found (what the others keep off when
    #: stepping aside), and the plans the coordinator made (around robots).
    intent: Exec | None = None
    ours: Exec | None = None
    retry: bool = False  # waited after a failed plan around robots: plan again
    planned_around: frozenset[str] = frozenset()  # the robots in the last coordinator plan
    intent_pose: Pose | None = None  # where the robot was when it last followed ``intent``
    #: The robots (and their poses) a plan around them last failed for: not tried again
    #: until one of them moved.
    failed_around: tuple[tuple[str, Pose], ...] | None = None
    evade: Evasion | None = None
    parked: bool = False
    #: Its deadlock has no resolution: (the failure, the robots and place) ends its goal.
    doom: tuple[str, dict[str, Any]] | None = None
    ended: Exec | None = None  # the plan-less Exec that ended its goal so (ends it at once)
    #: Its own planner found no plan while others still change the world: (the plan that
    #: failed, the others' moves of obstacles it knows then, the tick).
    stalled: tuple[Exec, int, int] | None = None
    world_tries: tuple[int, int] = (-1, 0)  # (goal index, plans made again for it so)
    #: While stalled: the other active robots' poses last seen, and the tick they last
    #: changed (others still on their way may yet open its way).
    others_seen: tuple[tuple[str, Pose], ...] = ()
    others_moved: int = 0
