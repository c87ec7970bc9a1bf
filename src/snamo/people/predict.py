"""Where the people the robot has seen will be: constant-velocity prediction over a
short horizon, stopped by known walls (issue 22, item 2).

The robot's sensors give each seen person a position and a velocity
(:class:`~snamo.people.SeenHuman`). The prediction walks them on at that velocity for
``horizon_s`` seconds (the planner setting ``human_horizon_s``), sampled every
``dt``, from the time they were last seen (a person out of sight is extrapolated
from there, so their prediction spreads as it ages); a person does not walk through
a wall, so a prediction stops where the body would first meet a known wall. This is
the model the social-navigation planners use for a short horizon (Kruse et al. 2013,
constant velocity; a pedestrian model's intent is not known to the robot).

The planner uses a prediction as *discs*: the body at each sampled time
(:meth:`Prediction.swept`, the capsule they sweep), and the executor re-plans when a
person's prediction moved beyond a tolerance (:func:`moved_beyond`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import shapely
from shapely.geometry import LineString, Point
from shapely.geometry.base import BaseGeometry

from snamo.people.proxemics import STANDING_SPEED

#: Default prediction horizon (seconds) and sampling step.
HORIZON_S = 3.0
DT_S = 0.25


class Tracked(Protocol):
    """What a prediction needs of a seen person."""

    id: str
    radius: float

    @property
    def position(self) -> tuple[float, float]: ...

    @property
    def velocity(self) -> tuple[float, float]: ...


@dataclass(frozen=True)
class Prediction:
    """One person's predicted positions: ``points[i]`` at ``times[i]`` seconds from now."""

    id: str
    radius: float
    times: np.ndarray  # (k,) float64, times[0] == 0
    points: np.ndarray  # (k, 2) float64
    velocity: tuple[float, float]

    @property
    def now(self) -> tuple[float, float]:
        return (float(self.points[0, 0]), float(self.points[0, 1]))

    @property
    def position(self) -> tuple[float, float]:
        """Where the person is now (a prediction is person-like, as
        :mod:`snamo.people.proxemics` reads one)."""
        return self.now

    @property
    def speed(self) -> float:
        return math.hypot(*self.velocity)

    @property
    def heading(self) -> tuple[float, float] | None:
        """Unit vector of the motion, None for a person standing still."""
        s = self.speed
        if s < 1e-6:
            return None
        return (self.velocity[0] / s, self.velocity[1] / s)

    def at(self, t: float) -> tuple[float, float]:
        """Predicted position ``t`` seconds from now (held at the horizon's end)."""
        x = float(np.interp(t, self.times, self.points[:, 0]))
        y = float(np.interp(t, self.times, self.points[:, 1]))
        return (x, y)

    def path(self) -> BaseGeometry:
        """The predicted track: a point (standing) or a polyline."""
        pts = self.points
        if len(pts) < 2 or float(np.abs(pts[-1] - pts[0]).max()) < 1e-9:
            return Point(*self.now)
        return LineString(pts)

    def swept(self, grow: float = 0.0) -> BaseGeometry:
        """The discs of the body (``radius + grow``) along the predicted track."""
        return self.path().buffer(self.radius + grow, quad_segs=8)


def stale(h: Any, t: float, horizon_s: float) -> bool:
    """A walker (a sighting of ``h``, :class:`~snamo.people.state.SeenHuman`) last
    seen more than ``horizon_s`` ago at time ``t``: where they are is not known (the
    prediction ends there; waiting for where it ends waits for no one): the executor's
    guard (:mod:`snamo.sim.people_guard`) neither waits for nor gives way to them."""
    return math.hypot(*h.velocity) >= STANDING_SPEED and t - h.time_s > horizon_s


def sighting_age(h: Any, t: float, horizon_s: float) -> float:
    """Seconds since the sighting ``h`` at time ``t``, at most ``horizon_s``: a person
    out of sight is predicted from there (:func:`predict`'s ``age_s``)."""
    return min(max(0.0, t - float(h.time_s)), horizon_s)


def predict(
    h: Tracked,
    horizon_s: float = HORIZON_S,
    dt: float = DT_S,
    age_s: float = 0.0,
    walls: BaseGeometry | None = None,
) -> Prediction:
    """Constant-velocity prediction of ``h`` seen ``age_s`` seconds ago, over the next
    ``horizon_s`` seconds, stopped where the body would first meet ``walls`` (known
    wall polygons, one geometry). Deterministic."""
    x0, y0 = h.position
    vx, vy = h.velocity
    n = max(1, math.ceil(horizon_s / dt - 1e-9))
    times = np.linspace(0.0, n * dt, n + 1)
    times[-1] = horizon_s
    t = times + age_s
    pts = np.stack([x0 + vx * t, y0 + vy * t], axis=1)
    if walls is not None and not walls.is_empty and math.hypot(vx, vy) > 1e-9:
        discs = shapely.buffer(shapely.points(pts), h.radius, quad_segs=4)
        hit = shapely.intersects(discs, walls)
        if hit.any():
            first = int(np.argmax(hit))
            keep = max(first - 1, 0)  # the last sample clear of every wall
            pts[keep:] = pts[keep]
    return Prediction(h.id, float(h.radius), times, pts, (float(vx), float(vy)))


def moved_beyond(old: Prediction, new: Prediction, tol: float) -> bool:
    """Did ``new`` move away from ``old`` by more than ``tol`` metres at some time both
    predict (the first samples of each, as many as the shorter has)? A prediction made
    earlier is first brought to now by :func:`shifted`."""
    k = min(len(old.points), len(new.points))
    d = np.hypot(*(old.points[:k] - new.points[:k]).T)
    return bool(d.max() > tol) if k else False


def shifted(p: Prediction, elapsed_s: float) -> Prediction:
    """``p`` as it stands ``elapsed_s`` seconds later: the samples it still covers (its
    times from now on, up to its horizon; at least the last one)."""
    t = p.times + elapsed_s
    keep = max(1, int(np.count_nonzero(t <= p.times[-1] + 1e-9)))
    xs = np.interp(t[:keep], p.times, p.points[:, 0])
    ys = np.interp(t[:keep], p.times, p.points[:, 1])
    pts = np.stack([xs, ys], axis=1)
    return Prediction(p.id, p.radius, p.times[:keep], pts, p.velocity)
