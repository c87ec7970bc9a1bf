"""The robot's knowledge ``w`` (notes, section 1 and 6).

Not the truth: the simulator holds the true :class:`~snamo.world.world.World`;
the robot learns it through its sensors and the outcome of its actions.
Knowledge stores facts (what was seen, what was identified, what failed); the
planner's policy turns facts into movability:

- S-NAMO (social movability evaluation): an obstacle is *unknown* until the
  semantic sensor identified it, then *movable* if its class is white-listed,
  *unmovable* otherwise; blacklisted after a failed push. An unidentified
  obstacle the robot can never identify (its known outline fits the semantic
  cone at no pose, or the planner's only observation of it failed) is
  *unidentifiable*, and unmovable (paper, section 3: anything that does not fit
  the semantic field of view is unmovable).
- plain NAMO: everything is movable until a push fails (then blacklisted).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from enum import StrEnum

from shapely.geometry import Polygon

from snamo.people.state import SeenHuman
from snamo.world.world import TabooZone, Wall, World

#: Id prefix of other robots' discs in a robot's planning copy of its knowledge (several
#: robots): unmovable obstacles for planning, never part of the static map.
ROBOT_PREFIX = "robot:"
#: Id prefix of people's discs in a planning copy of the knowledge (people-aware
#: planning, :mod:`snamo.planners.people`; a robot waiting for a person plans around
#: them): unmovable obstacles for planning, never part of the static map.
PERSON_PREFIX = "person:"
#: Id prefix of the taboo zones a planning copy adds for people (their personal space and
#: predicted path): the placement rule applies, but no box is ever "left" in one.
PERSONAL_ZONE_PREFIX = "personal:"


class Movability(StrEnum):
    UNKNOWN = "unknown"
    MOVABLE = "movable"
    UNMOVABLE = "unmovable"
    BLACKLISTED = "blacklisted"
    #: Not identified, and never will be: treated as unmovable (not a candidate).
    UNIDENTIFIABLE = "unidentifiable"


@dataclass(frozen=True, slots=True)
class KnownObstacle:
    """What the robot knows of one obstacle.

    ``polygon`` is the footprint as perceived (the convex hull of the parts
    seen so far); ``complete`` once the whole true footprint has been inside
    the geometric cone. ``cls`` is None until the semantic sensor identified it.
    """

    id: str
    polygon: Polygon
    cls: str | None = None
    complete: bool = False
    blacklisted: bool = False
    unidentifiable: bool = False

    @property
    def identified(self) -> bool:
        return self.cls is not None


@dataclass
class Knowledge:
    """``w``: known walls, known obstacles, taboo zones, and the white-list."""

    bounds: tuple[float, float, float, float]
    movable_classes: frozenset[str]
    push_only_classes: frozenset[str]
    walls: dict[str, Wall] = field(default_factory=dict)
    obstacles: dict[str, KnownObstacle] = field(default_factory=dict)
    taboo_zones: tuple[TabooZone, ...] = ()
    #: Bumped on every change, so planners can tell stale caches.
    version: int = 0
    #: Poses (x, y, yaw) the robot's geometric sensor has looked from, in order (the
    #: simulator adds one per step it moved or turned): what it has observed.
    looks: list[tuple[float, float, float]] = field(default_factory=list)
    #: The robot senses every ``sense_step`` metres along a push (the simulator's step
    #: length; 0: not known, the planner's push step is taken).
    sense_step: float = 0.0
    #: The robot knew every obstacle from the start (``robot.knows: everything``).
    knew_every_obstacle: bool = False
    #: Obstacles the robot has moved (:meth:`move_obstacle`).
    moved: set[str] = field(default_factory=set)
    #: Where no obstacle moved by a plan of the current goal may end: the end
    #: placements the simulator refused because they would strand the robot's next
    #: goal (issue 19, ``keep_next_goal``; :mod:`snamo.sim.next_goal`). Emptied at
    #: every goal's start.
    keep_clear: tuple[Polygon, ...] = ()
    #: Obstacles the current goal's plans of several moves moved and planned to go on
    #: from (a planner that keeps its plans, ``stilman``: Stilman's LP1 across re-plans,
    #: not moved again while a plan without moving them exists; :mod:`snamo.sim.planning`).
    committed: tuple[str, ...] = ()
    #: People the geometric sensor saw, each as last seen (id -> :class:`SeenHuman`).
    #: People move all the time: seeing one does not bump :attr:`version` (that would
    #: invalidate every plan at every step); :attr:`humans_version` counts these updates.
    humans: dict[str, SeenHuman] = field(default_factory=dict)
    humans_version: int = 0

    # -- construction -------------------------------------------------------------------
    @classmethod
    def seeded(
        cls,
        truth: World,
        knows: str,
        movable_classes: frozenset[str],
        push_only_classes: frozenset[str],
    ) -> Knowledge:
        """Initial knowledge from a scenario's ``robot.knows`` (nothing | walls | everything).

        Taboo zones are a map layer given by people (paper, section 3), so they
        are always known.
        """
        k = cls(truth.bounds, movable_classes, push_only_classes, taboo_zones=truth.taboo_zones)
        if knows in ("walls", "everything"):
            k.walls = {w.id: w for w in truth.walls}
        if knows == "everything":
            k.knew_every_obstacle = True
            k.obstacles = {
                o.id: KnownObstacle(o.id, o.polygon, o.cls, complete=True)
                for o in truth.obstacles.values()
            }
        return k

    def copy(self) -> Knowledge:
        return replace(
            self,
            walls=dict(self.walls),
            obstacles=dict(self.obstacles),
            looks=list(self.looks),
            moved=set(self.moved),
            humans=dict(self.humans),
        )

    def note_look(self, x: float, y: float, yaw: float) -> None:
        """The geometric sensor looked from (x, y, yaw) (kept once per distinct pose)."""
        if not self.looks or self.looks[-1] != (x, y, yaw):
            self.looks.append((x, y, yaw))

    # -- movability policies --------------------------------------------------------------
    def social_movability(self, o: KnownObstacle) -> Movability:
        """S-NAMO: white-list of classes (paper, section 3, social movability evaluation)."""
        if o.blacklisted:
            return Movability.BLACKLISTED
        if o.cls is None:
            return Movability.UNIDENTIFIABLE if o.unidentifiable else Movability.UNKNOWN
        return Movability.MOVABLE if o.cls in self.movable_classes else Movability.UNMOVABLE

    def namo_movability(self, o: KnownObstacle) -> Movability:
        """Wu & Levihn: movable until a manipulation failed."""
        return Movability.BLACKLISTED if o.blacklisted else Movability.MOVABLE

    def movability(self, o: KnownObstacle, social: bool) -> Movability:
        """The policy of a planner: S-NAMO's white-list when ``social`` (its
        ``social_movability`` setting), else Wu & Levihn's."""
        return self.social_movability(o) if social else self.namo_movability(o)

    def push_only(self, o: KnownObstacle) -> bool:
        """Pull is allowed only for an identified class that is not push-only."""
        return o.cls is None or o.cls in self.push_only_classes

    # -- updates (used by sensors and execution) ------------------------------------------
    def _touch(self) -> None:
        self.version += 1

    def set_wall(self, wall: Wall) -> None:
        self.walls[wall.id] = wall
        self._touch()

    def set_obstacle(self, o: KnownObstacle) -> None:
        self.obstacles[o.id] = o
        self._touch()

    def move_obstacle(self, obstacle_id: str, polygon: Polygon) -> None:
        self.obstacles[obstacle_id] = replace(self.obstacles[obstacle_id], polygon=polygon)
        self.moved.add(obstacle_id)
        self._touch()

    def mark_unidentifiable(self, obstacle_id: str) -> None:
        self.obstacles[obstacle_id] = replace(self.obstacles[obstacle_id], unidentifiable=True)
        self._touch()

    def see_human(self, h: SeenHuman) -> None:
        """The sensor saw person ``h.id`` now (replaces what was known of them)."""
        self.humans[h.id] = h
        self.humans_version += 1

    def blacklist(self, obstacle_id: str) -> None:
        self.obstacles[obstacle_id] = replace(self.obstacles[obstacle_id], blacklisted=True)
        self._touch()
