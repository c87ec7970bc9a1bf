"""What the robot has watched each person do (issue 22): who may walk off at once.

A person the robot sees standing may be pausing: at a turn of their way, in a door, for
someone in their way. When they walk on, their personal space grows at once by its
front lobe (:mod:`snamo.people.proxemics`: ``front_time_s`` seconds of their walk,
about 1 m), so a robot that waits at the border of a *standing* person's space is
inside a walker's space the moment they start. Their route is not known to the robot,
only what it has seen of them:

- their walking pace: the fastest it saw them walk (:data:`DEFAULT_PACE` when it never
  saw them walk); standing is slower than :data:`~snamo.people.proxemics.STANDING_SPEED`
  (the round space);
- how long they have stood: since it last saw them walk, or since it first saw them;
- where they face (``SeenHuman.facing``, the sensor's body orientation; else the way
  they last walked: a person stops facing where they went).

A person seen standing, or held back below :data:`HELD` of their pace, for less than
:data:`PAUSE_S` **may walk on**, at their pace, in a direction the robot cannot know for
sure (the next leg of their way). The guard then keeps the robot out of the space they
would have at once, in any direction (:meth:`Watch.may_walk`: a standing disc of their
body grown by the front lobe of their pace and their first steps), and out of the way
they face (:meth:`Watch.walk_on`: that person walking on, predicted over the horizon as
any walker): it does not step into that disc, and it waits or gives way out of both
(:mod:`snamo.sim.people_guard`, looking ahead). A person who stood longer stands on
(the rules for someone standing in the way), and so does one the robot has waited
for, as someone who may walk on, for :data:`PAUSE_WAIT_MAX_S` in a goal: a walker
jammed in a door stops and starts for minutes, and a robot that waits for them on every
stop would wait as long.

A walker slowed down (by the crowd, by the robot in their way) walks on at their pace:
the look-ahead predicts a walker at the fastest of their speed now and their pace
(:meth:`Watch.at_pace`), the front lobe included.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from shapely.geometry import Point

from snamo.people.predict import Prediction, predict
from snamo.people.proxemics import STANDING_SPEED, surface_distance
from snamo.people.state import DEFAULT_SPEED

#: A person seen standing for less than this (s) may walk on at once (module doc). The
#: generated people wait up to 3 s at their waypoints; a jammed walker (the crowd
#: model) steps aside after 3 s.
PAUSE_S = 4.0
#: The robot waits (or gives way) for a person who may walk on at most this long (s)
#: per goal; after that they are taken to stand (module doc).
PAUSE_WAIT_MAX_S = 8.0
#: A person slower than this fraction of their pace is held back (by the crowd, by a
#: robot in their way): they may start off again at once, in any direction, as one who
#: stands (the crowd model's jammed walkers step aside at their pace).
HELD = 0.5
#: A person stands where they stood while they are within this distance (m) of it (the
#: people guard keeps the seconds waited for them, its module doc, 3; a pass that did
#: not get past them holds, :mod:`snamo.sim.back_out`).
STOOD_M = 0.3
#: ... and walk slower than this (m/s): a standing person nudged aside as the robot
#: passes (the crowd model keeps people off the robot) still stands there.
STOOD_SPEED = 0.3
#: A person walks at this pace (m/s) until the robot has seen them walk.
DEFAULT_PACE = DEFAULT_SPEED
#: ... and gets this far (seconds of their pace) before the robot, standing, can react:
#: the space they may have is grown by that much more.
START_S = 0.3


@dataclass
class _Seen:
    first_s: float
    walked_s: float = -math.inf  # last sighting at a walk
    pace: float = 0.0  # fastest walk seen (m/s)
    heading: tuple[float, float] | None = None  # unit vector of the last walk seen
    facing: tuple[float, float] | None = None  # unit vector they face, last seen
    last_s: float = -math.inf  # the sighting last read


class Person:
    """A seen person where the guard thinks they are now (person-like)."""

    __slots__ = ("id", "position", "radius", "velocity")

    def __init__(
        self, hid: str, position: tuple[float, float], velocity: tuple[float, float], radius: float
    ) -> None:
        self.id = hid
        self.position = position
        self.velocity = velocity
        self.radius = radius

    def after(self, dt: float) -> Person:
        """The same person ``dt`` seconds on, at constant velocity."""
        x, y = self.position
        vx, vy = self.velocity
        return Person(self.id, (x + vx * dt, y + vy * dt), self.velocity, self.radius)


class Watch:
    """Per robot and run: what it has seen of each person (module doc)."""

    def __init__(self, front_time_s: float) -> None:
        self.front_time_s = float(front_time_s)
        self._people: dict[str, _Seen] = {}
        #: Per goal: seconds waited for each person who may walk on; who the rules of
        #: this step involved (:meth:`spend` counts the step for them).
        self.waited_s: dict[str, float] = {}
        self.involved: set[str] = set()

    def new_goal(self) -> None:
        self.waited_s = {}

    def spend(self, dt: float) -> None:
        """The robot waited ``dt`` for the people :attr:`involved` this step."""
        for hid in self.involved:
            self.waited_s[hid] = self.waited_s.get(hid, 0.0) + dt
        self.involved = set()

    def update(self, humans: dict[str, Any]) -> None:
        """Read the robot's sightings (``Knowledge.humans``: id -> SeenHuman)."""
        for hid, h in humans.items():
            w = self._people.get(hid)
            if w is None:
                w = self._people[hid] = _Seen(first_s=float(h.time_s))
            if h.time_s <= w.last_s:
                continue  # not seen again since
            w.last_s = float(h.time_s)
            speed = math.hypot(*h.velocity)
            facing = getattr(h, "facing", None)
            if facing is not None:
                w.facing = (math.cos(facing), math.sin(facing))
            if speed >= STANDING_SPEED:
                w.pace = max(w.pace, speed)
            if speed >= self._held(w):
                w.walked_s = float(h.time_s)
                w.heading = (h.velocity[0] / speed, h.velocity[1] / speed)

    @staticmethod
    def _held(w: _Seen) -> float:
        """Slower than this (m/s) a person stands or is held back (module doc)."""
        return max(STANDING_SPEED, HELD * w.pace)

    def pace(self, hid: str) -> float:
        w = self._people.get(hid)
        return w.pace if w is not None and w.pace > 0.0 else DEFAULT_PACE

    def pausing(self, h: Any, t: float) -> bool:
        """Is ``h`` (a sighting, or a :class:`Person`) standing, seen so for less than
        :data:`PAUSE_S` at time ``t``, and waited for less than :data:`PAUSE_WAIT_MAX_S`
        in this goal?"""
        w = self._people.get(h.id)
        if w is None or math.hypot(*h.velocity) >= self._held(w):
            return False
        if self.waited_s.get(h.id, 0.0) >= PAUSE_WAIT_MAX_S - 1e-9:
            return False
        return t - max(w.first_s, w.walked_s) < PAUSE_S

    def may_walk(self, h: Any, extra: float = 0.0) -> Person:
        """The space ``h`` would have at once on walking off at their pace, in any
        direction: a standing disc of their body grown by the front lobe (and the
        first :data:`START_S` of their walk; and by ``extra`` metres)."""
        grow = (self.front_time_s + START_S) * self.pace(h.id) + extra
        return Person(h.id, tuple(h.position), (0.0, 0.0), float(h.radius) + grow)  # type: ignore[arg-type]

    def walk_on(self, h: Any) -> Person | None:
        """``h`` walking on where they face (else the way they last walked), at their
        pace (None when the robot knows neither): where a person who stopped on their
        way most likely goes."""
        w = self._people.get(h.id)
        d = None if w is None else (w.facing or w.heading)
        if d is None:
            return None
        p = self.pace(h.id)
        v = (d[0] * p, d[1] * p)
        return Person(h.id, tuple(h.position), v, float(h.radius))  # type: ignore[arg-type]

    def predictions(
        self,
        seen: list[Any],
        t: float,
        xy: tuple[float, float],
        horizon_s: float,
        near_m: float,
        walls: Any,
    ) -> list[Prediction]:
        """For the people of ``seen`` who may walk on at once and could come within
        ``near_m`` (plus their body and their reach over the horizon) of ``xy``: the
        space they would have (:meth:`may_walk`, a standing prediction) and their walk
        on (:meth:`walk_on`, predicted over ``horizon_s`` as a walker's, stopped at
        ``walls``)."""
        out = []
        for h in seen:
            if not self.pausing(h, t):
                continue
            pace = self.pace(h.id)
            reach = (self.front_time_s + START_S + horizon_s) * pace
            if math.dist(h.position, xy) > near_m + h.radius + reach:
                continue
            out.append(predict(self.may_walk(h), horizon_s))
            on = self.walk_on(h)
            if on is not None:
                out.append(predict(on, horizon_s, walls=walls))
        return out

    def at_pace(self, hid: str, velocity: tuple[float, float]) -> tuple[float, float]:
        """A walker's ``velocity`` brought up to their pace (same heading)."""
        s = math.hypot(*velocity)
        p = self.pace(hid)
        if s < STANDING_SPEED or s >= p:
            return velocity
        return (velocity[0] * p / s, velocity[1] * p / s)


def speed(h: Any) -> float:
    """How fast ``h`` (anything with a ``velocity``) walks (m/s)."""
    return math.hypot(*h.velocity)


def gap(x: float, y: float, poly: Any, h: Any, radius: float) -> float:
    """Surface distance from person ``h`` to a robot of ``radius`` at (x, y) or to the
    polygon ``poly`` (None: the robot only)."""
    d = surface_distance(x, y, radius, h.position[0], h.position[1], h.radius)
    if poly is not None:
        d = min(d, float(poly.distance(Point(*h.position))) - h.radius)
    return d


def next_xy(sim: Any, m: Any) -> tuple[float, float]:
    """Where the centre of the robot of ``sim`` is after the step of motion ``m`` (as
    the executor moves it: ``step_length`` at most)."""
    x, y = sim.pose.x, sim.pose.y
    if m.op not in ("move", "push"):
        return x, y
    d = math.hypot(m.x - x, m.y - y)
    if d <= sim.step_length + 1e-12:
        return m.x, m.y
    f = sim.step_length / d
    return x + (m.x - x) * f, y + (m.y - y) * f
