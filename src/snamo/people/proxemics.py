"""Personal space: THE one definition used by the metrics, the promises, the planner and
the drawings.

Distances are surface to surface (from the edge of the person's disc to the edge of
the robot's), as Hall measured them between bodies (Hall 1966, *The Hidden
Dimension*): intimate below :data:`INTIMATE_M`, personal up to :data:`PERSONAL_M`,
social up to :data:`SOCIAL_M`, public beyond.

A person's personal space is asymmetric (Kirby 2009, *Social robot navigation*,
and Kruse et al. 2013): it reaches ``personal_space_m`` beyond their disc behind
and beside them, and further in front of a walking person, by ``front_time_s``
seconds of their walk. At an angle ``phi`` from their heading, its edge is at a
surface distance of::

    extent(phi) = personal_space_m + front_time_s * speed * max(0, cos(phi))**2

(the square keeps the outline smooth at the sides). A person standing still has a
round space. :func:`personal_space_polygon` is that outline as a polygon (vertices on
the outline); :func:`personal_space_intrusion` says whether a robot disc enters it
(overlaps it by more than the contact tolerance, :data:`snamo.geometry.CONTACT_TOL`),
and :func:`personal_space_cost` is the matching asymmetric Gaussian cost (1 on the
person's disc, ``exp(-2)`` on the outline) for planners.

The threshold ``personal_space_m`` is a user setting: ``people.personal_space_m`` in a
scenario (docs/format.md), default :data:`DEFAULT_PERSONAL_SPACE_M`, Hall's inner limit
of the personal zone (closer is intimate distance, which a robot has no business
entering); ``people.front_time_s`` sets the front lobe.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np
import shapely
from shapely.geometry import Polygon

from snamo.geometry import CONTACT_TOL

#: Hall's proxemic distances (metres, surface to surface).
INTIMATE_M = 0.45
PERSONAL_M = 1.2
SOCIAL_M = 3.6

#: Default ``people.personal_space_m``: closer than this is an intrusion.
DEFAULT_PERSONAL_SPACE_M = INTIMATE_M
#: Default ``people.front_time_s``: the space reaches this many seconds of walk ahead.
DEFAULT_FRONT_TIME_S = 1.0
#: Below this speed (m/s) a person counts as standing: a round space.
STANDING_SPEED = 0.05
#: Vertices of :func:`personal_space_polygon`.
OUTLINE_VERTICES = 48


class PersonLike(Protocol):
    """A :class:`~snamo.people.state.HumanState` or :class:`~snamo.people.state.SeenHuman`."""

    @property
    def position(self) -> tuple[float, float]: ...
    @property
    def velocity(self) -> tuple[float, float]: ...
    @property
    def radius(self) -> float: ...


def surface_distance(ax: float, ay: float, ar: float, bx: float, by: float, br: float) -> float:
    """Surface-to-surface distance of two discs (negative when they overlap)."""
    return math.hypot(ax - bx, ay - by) - ar - br


def _motion(h: PersonLike) -> tuple[float, float]:
    """(heading, speed) of ``h``; speed 0 when standing."""
    vx, vy = h.velocity
    s = math.hypot(vx, vy)
    if s < STANDING_SPEED:
        return 0.0, 0.0
    return math.atan2(vy, vx), s


def extent(
    h: PersonLike,
    phi: np.ndarray | float,
    personal_space_m: float = DEFAULT_PERSONAL_SPACE_M,
    front_time_s: float = DEFAULT_FRONT_TIME_S,
) -> np.ndarray:
    """Surface distance of the space's edge at angle ``phi`` (radians, map frame)."""
    heading, speed = _motion(h)
    c = np.maximum(0.0, np.cos(np.asarray(phi, dtype=np.float64) - heading))
    return personal_space_m + front_time_s * speed * c * c


def personal_space_polygon(
    h: PersonLike,
    personal_space_m: float = DEFAULT_PERSONAL_SPACE_M,
    front_time_s: float = DEFAULT_FRONT_TIME_S,
    vertices: int = OUTLINE_VERTICES,
) -> Polygon:
    """The person's personal space (their disc and the region around it) as a polygon."""
    heading, speed = _motion(h)
    pts = outline_points(h.radius, heading, speed, personal_space_m, front_time_s, vertices)
    return Polygon(pts + h.position)


def outline_points(
    radius: float,
    heading: float,
    speed: float,
    personal_space_m: float = DEFAULT_PERSONAL_SPACE_M,
    front_time_s: float = DEFAULT_FRONT_TIME_S,
    vertices: int = OUTLINE_VERTICES,
) -> np.ndarray:
    """``(vertices, 2)``: the outline of :func:`personal_space_polygon`, centred on the
    person (a person of ``radius`` heading ``heading`` at ``speed``; 0: standing)."""
    phi = np.linspace(0.0, 2.0 * math.pi, vertices, endpoint=False)
    c = np.maximum(0.0, np.cos(phi - heading))
    r = radius + (personal_space_m + front_time_s * speed * c * c)
    return np.column_stack((r * np.cos(phi), r * np.sin(phi)))


def personal_space_intrusion(
    robot_xy: tuple[float, float],
    robot_radius: float,
    h: PersonLike,
    personal_space_m: float = DEFAULT_PERSONAL_SPACE_M,
    front_time_s: float = DEFAULT_FRONT_TIME_S,
) -> bool:
    """Does the robot disc enter ``h``'s personal space (overlap it by more than the
    contact tolerance)?"""
    x, y = h.position
    reach = h.radius + personal_space_m + front_time_s * _motion(h)[1] + robot_radius
    if math.hypot(robot_xy[0] - x, robot_xy[1] - y) >= reach:
        return False  # beyond the largest extent: cheap common case
    space = personal_space_polygon(h, personal_space_m, front_time_s)
    d = float(shapely.distance(shapely.points(robot_xy), space))
    return d < robot_radius - CONTACT_TOL


def personal_space_cost(
    xs: np.ndarray,
    ys: np.ndarray,
    h: PersonLike,
    personal_space_m: float = DEFAULT_PERSONAL_SPACE_M,
    front_time_s: float = DEFAULT_FRONT_TIME_S,
) -> np.ndarray:
    """Asymmetric Gaussian cost of points (centres of a robot disc of radius 0; add the
    robot's radius to ``personal_space_m`` for a disc): 1 on the person's disc,
    ``exp(-2)`` on the outline of the space, falling off with ``sigma = extent / 2``."""
    x, y = h.position
    dx = np.asarray(xs, dtype=np.float64) - x
    dy = np.asarray(ys, dtype=np.float64) - y
    s = np.maximum(0.0, np.hypot(dx, dy) - h.radius)
    sigma = 0.5 * extent(h, np.arctan2(dy, dx), personal_space_m, front_time_s)
    return np.exp(-0.5 * (s / np.maximum(sigma, 1e-9)) ** 2)
