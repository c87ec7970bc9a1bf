"""People as data: what a scenario says of a person, where a person is, what a robot saw.

The leaf vocabulary of :mod:`snamo.people` (imports nothing of snamo but the
geometry), so that the scenario model and the robot's knowledge can name people
without importing the pedestrian model.

* :class:`HumanSpec`: one entry of a scenario's ``humans:`` list (docs/format.md).
* :class:`HumanState`: one person at one instant of a run, in the true world
  (:class:`~snamo.people.crowd.Crowd` holds them; the trace records them).
* :class:`SeenHuman`: what a robot's geometric sensor saw of a person, the last
  time it saw them (``Knowledge.humans``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

Point = tuple[float, float]

#: Defaults of the optional keys of a ``humans:`` entry.
DEFAULT_SPEED = 1.0  # m/s: a relaxed indoor walk (1.2-1.4 m/s outdoors)
DEFAULT_YIELD_DELAY_S = 2.0


@dataclass(frozen=True, slots=True)
class HumanSpec:
    """A person of a scenario: a disc of ``radius`` at ``start`` that walks ``route``
    (waypoints, in order) at ``speed`` m/s, waits ``waits[i]`` seconds at waypoint
    ``i`` (empty: no waits), then stays at the last waypoint. An empty route: the
    person stands still at ``start``. ``yields``: whether the person steps aside
    when a robot asks them to let it pass, ``yield_delay_s`` seconds after being
    asked (:meth:`~snamo.people.crowd.Crowd.ask_to_yield`)."""

    id: str
    radius: float
    start: Point
    route: tuple[Point, ...] = ()
    speed: float = DEFAULT_SPEED
    waits: tuple[float, ...] = ()
    yields: bool = True
    yield_delay_s: float = DEFAULT_YIELD_DELAY_S

    def wait_at(self, i: int) -> float:
        """Seconds the person waits on reaching waypoint ``i``."""
        return self.waits[i] if i < len(self.waits) else 0.0

    @property
    def initial_heading(self) -> float:
        """Facing the first waypoint (0, east, for a person who stands still)."""
        for p in self.route:
            if math.hypot(p[0] - self.start[0], p[1] - self.start[1]) > 1e-9:
                return math.atan2(p[1] - self.start[1], p[0] - self.start[0])
        return 0.0


class Activity(StrEnum):
    """What a person is doing (:class:`HumanState.activity`)."""

    WALKING = "walking"  # towards route[waypoint]
    WAITING = "waiting"  # at a waypoint, for its ``waits`` entry
    STANDING = "standing"  # route done (or empty): stays
    ASKED = "asked"  # asked to let a robot pass, not yet moving (the yield delay)
    STEPPING_ASIDE = "stepping aside"  # walking to the spot out of the robot's way
    ASIDE = "aside"  # at that spot, until the robot passed (or the time-out)


@dataclass(frozen=True, slots=True)
class HumanState:
    """One person at one instant: centre ``position``, ``velocity`` (m/s), ``heading``
    (radians, the direction the person faces: their last direction of motion), and
    where they are on their route (``waypoint``: index of the next waypoint,
    ``len(route)`` once done; ``until_s``: end of the current wait, delay or stay)."""

    id: str
    position: Point
    velocity: Point
    radius: float
    heading: float
    activity: Activity = Activity.STANDING
    waypoint: int = 0
    until_s: float = 0.0
    #: While stepping aside or aside: the spot the person walks to.
    aside: Point | None = None

    @property
    def speed(self) -> float:
        return math.hypot(self.velocity[0], self.velocity[1])

    @property
    def x(self) -> float:
        return self.position[0]

    @property
    def y(self) -> float:
        return self.position[1]


@dataclass(frozen=True, slots=True)
class SeenHuman:
    """What a robot perceived of a person: centre, velocity, radius, and when
    (``time_s``, simulated time of the step it was last seen at); ``facing``: the
    direction they face (radians; a people tracker's body orientation; None when not
    perceived)."""

    id: str
    position: Point
    velocity: Point
    radius: float
    time_s: float
    facing: float | None = None

    @property
    def heading(self) -> float | None:
        """Direction of motion (None for a person seen standing)."""
        vx, vy = self.velocity
        return math.atan2(vy, vx) if math.hypot(vx, vy) > 1e-6 else None

    def predicted(self, t_s: float) -> Point:
        """Constant-velocity guess of the centre at simulated time ``t_s``."""
        dt = max(0.0, t_s - self.time_s)
        return (self.position[0] + self.velocity[0] * dt, self.position[1] + self.velocity[1] * dt)
