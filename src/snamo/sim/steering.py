"""Steering a pushed obstacle (issue 23, item 2; docs/design.md "Pushes that can go
wrong"): a push off the obstacle's centre turns it, and a careful robot uses that to
keep a drifting box square to its planned push.

**The response** (:func:`offset_turn`): a quasi-static push by a point contact normal
to the pushed face, on an obstacle whose support pressure is uniform over its
footprint, with the ellipsoidal approximation of the limit surface (Lee & Cutkosky
1991; Lynch, Maekawa & Tanie 1992): the obstacle's twist is proportional to
``(f_x, f_y, m / c**2)``, ``c = m_max / f_max`` being the mean distance of the
footprint's points from its centroid (:func:`limit_surface_c2`). A push of force ``f``
along the heading whose contact is ``e`` metres to the left of the line through the
centroid has the moment ``m = -e f`` and turns the obstacle by ``-e / (c**2 + e**2)``
radians per metre the contact advances (clockwise when pushed left of its centre).
The push model (``--push-noise``) adds this to the push's drawn turn; the physics
executor needs no model: pymunk turns a box pushed off its centre by itself.

**The controller** (:class:`Steering`): at each push step, from what the robot senses
of the obstacle, its yaw error (the turn of the face it pushes since the push began,
the plan's pushes being translations) and the turn it saw in the last step, the robot
estimates the push's disturbance (the turn rate the world adds to what its own offset
causes) and picks the contact offset that cancels it and removes the error (beyond
:data:`STEER_DEADBAND`) within :data:`STEER_LENGTH` metres of push; the offset is
bounded (:data:`MAX_OFFSET_FRACTION` of the face, at most ``c``: beyond it the contact
slides), and the robot moves to it at most half a step per step. Until it has seen a
step, the robot assumes the contact it starts with keeps the obstacle square: it moves
only for a turn it sees (under physics a contact slid along the face drags the
obstacle sideways). Only the robot's line changes: the obstacle's response is the
executor's, checked by the one sweep rule as every step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon

from snamo.geometry import wrap_angle
from snamo.sim.push_noise import facing_index, lateral

__all__ = [
    "MAX_OFFSET_FRACTION",
    "STEER_LENGTH",
    "FacingEdge",
    "Steering",
    "facing_edge",
    "limit_surface_c2",
    "offset_turn",
]

#: The robot removes a yaw error over this many metres of push.
STEER_LENGTH = 0.15
#: The contact offset stays within this fraction of the pushed face's half-length
#: from the centroid's line (and within ``c``), so the contact stays on the face.
MAX_OFFSET_FRACTION = 0.5
#: A yaw error beyond this (radians) is not steered: the facing edge may have changed.
MAX_STEER_ERROR = math.radians(30.0)
#: A yaw error within this (radians) is not steered (the corners of a 1 m box move
#: 2 mm): the contact stays where it is (under physics a contact slid along the face
#: drags the obstacle sideways, so the robot slides only for a turn worth it).
STEER_DEADBAND = math.radians(0.2)
#: Sample points per axis of the footprint's grid (:func:`limit_surface_c2`).
_GRID = 24


def limit_surface_c2(polygon: Polygon) -> float:
    """``c**2`` of the footprint's ellipsoidal limit surface: ``c`` the mean distance of
    its points from its centroid (uniform pressure), from a grid of sample points."""
    x0, y0, x1, y1 = polygon.bounds
    w, h = x1 - x0, y1 - y0
    if w <= 0.0 or h <= 0.0:
        return 1e-6
    xs = x0 + (np.arange(_GRID) + 0.5) * (w / _GRID)
    ys = y0 + (np.arange(_GRID) + 0.5) * (h / _GRID)
    gx, gy = np.meshgrid(xs, ys)
    inside = shapely.contains_xy(polygon, gx, gy)
    if not inside.any():
        return 1e-6
    c = polygon.centroid
    c_mean = float(np.mean(np.hypot(gx[inside] - c.x, gy[inside] - c.y)))
    return max(c_mean * c_mean, 1e-6)


def offset_turn(e: float, c2: float) -> float:
    """Turn (radians, counter-clockwise) per metre pushed of a push whose contact is
    ``e`` metres left of the centroid's line along the heading (module docstring)."""
    return -e / (c2 + e * e)


def offset_for_turn(rate: float, c2: float, e_max: float) -> float:
    """The contact offset (within ``[-e_max, e_max]``) whose :func:`offset_turn` is
    ``rate`` (the nearest reachable one: ``|offset_turn|`` peaks at ``e = c``)."""
    e_max = min(e_max, math.sqrt(c2))
    if e_max <= 0.0:
        return 0.0
    best = offset_turn(e_max, c2)  # the most clockwise turn within reach
    if abs(rate) >= abs(best):
        return math.copysign(e_max, -rate)
    # -e / (c2 + e^2) = rate  ->  rate e^2 + e + rate c2 = 0, the root nearest 0, in
    # the form without cancellation ((-1 + sqrt(disc)) / (2 rate) loses every digit
    # for a small rate: 3.8e-8 for 1e-8)
    disc = 1.0 - 4.0 * rate * rate * c2
    return -2.0 * rate * c2 / (1.0 + math.sqrt(max(disc, 0.0)))


@dataclass(frozen=True, slots=True)
class FacingEdge:
    """The edge of an outline facing a robot at a heading."""

    angle: float  # direction of its outward normal (radians)
    mid_offset: float  # its midpoint's lateral offset from the robot's line (left +)
    lo: float  # its lateral extent from the robot's line (left +)
    hi: float


def facing_edge(polygon: Polygon, x: float, y: float, hx: float, hy: float) -> FacingEdge | None:
    """The edge of ``polygon`` whose outward normal is most opposite the heading (hx, hy)
    of a robot at (x, y); None: no edge within 60 degrees of facing it."""
    found = facing_index(polygon, hx, hy)
    if found is None:
        return None
    a, b, nx_, ny_, j = found
    la = float(lateral(a[j][0], a[j][1], x, y, hx, hy))
    lb = float(lateral(b[j][0], b[j][1], x, y, hx, hy))
    return FacingEdge(
        angle=math.atan2(float(ny_[j]), float(nx_[j])),
        mid_offset=0.5 * (la + lb),
        lo=min(la, lb),
        hi=max(la, lb),
    )


@dataclass(slots=True)
class Steering:
    """The steering state of one push: the face's direction when it began, the
    footprint's ``c**2``, the last step's yaw and contact offset, the estimated
    disturbance (turn rate per metre the world adds) and the offset held while the
    obstacle is square."""

    angle0: float
    c2: float
    last_yaw: float = 0.0
    last_e: float = 0.0
    last_d: float = 0.0
    disturbance: float = 0.0
    hold: float = 0.0  # the contact's offset from the centroid's line kept when square

    @classmethod
    def start(cls, polygon: Polygon, x: float, y: float, hx: float, hy: float) -> Steering | None:
        edge = facing_edge(polygon, x, y, hx, hy)
        if edge is None:
            return None
        c2 = limit_surface_c2(polygon)
        # until it sees otherwise, the robot assumes its contact as it is keeps the
        # obstacle square (it moves only for a turn it sees: under physics a contact
        # slid along the face drags the obstacle sideways)
        c = polygon.centroid
        e0 = -lateral(c.x, c.y, x, y, hx, hy)  # the robot's line left of the centroid's
        return cls(angle0=edge.angle, c2=c2, disturbance=-offset_turn(e0, c2), hold=e0)

    def target_shift(
        self, polygon: Polygon, x: float, y: float, hx: float, hy: float, sign: float
    ) -> float | None:
        """How far (metres, to the left of the heading) the robot's line should move to
        push ``polygon`` (as the robot senses it) at the offset that steers it back
        square; ``sign``: +1 a push, -1 a pull (the contact behind: no steering, the
        robot re-centres). None: no facing edge (no correction)."""
        edge = facing_edge(polygon, x, y, hx, hy)
        if edge is None:
            return None
        if sign < 0.0:
            return edge.mid_offset
        yaw = wrap_angle(edge.angle - self.angle0)
        if abs(yaw) > MAX_STEER_ERROR:
            return edge.mid_offset
        if self.last_d > 1e-9:  # what the world added to the turn the robot commanded
            seen = wrap_angle(yaw - self.last_yaw) / self.last_d
            self.disturbance = seen - offset_turn(self.last_e, self.c2)
        self.last_yaw = yaw
        half = 0.5 * (edge.hi - edge.lo)
        lo, hi = edge.lo + 0.25 * half, edge.hi - 0.25 * half  # on the face, off its corners
        c = polygon.centroid
        centre = lateral(c.x, c.y, x, y, hx, hy)  # the centroid's line, left +
        e_max = MAX_OFFSET_FRACTION * half
        if abs(yaw) > STEER_DEADBAND:  # steer: the offset that turns it back square
            want = -self.disturbance - yaw / STEER_LENGTH  # turn rate per metre wanted
            self.hold = offset_for_turn(-self.disturbance, self.c2, e_max)
            return min(max(centre + offset_for_turn(want, self.c2, e_max), lo), hi)
        # square enough: keep the offset that cancels the turn last seen (at first the
        # one the push started with), following the obstacle's drift
        return min(max(centre + self.hold, lo), hi)

    def stepped(self, e: float, d: float) -> None:
        """The step was pushed ``d`` metres with its contact ``e`` left of the centroid."""
        self.last_e, self.last_d = e, d
