"""Look before a push into a taboo zone (issue 19, item 5; beyond the paper).

S-NAMO plans optimistically: what the robot has not seen is free. A push that
carries its obstacle *into* a taboo zone (one its footprint did not already
intrude where it stands) and then out again is only safe if nothing unknown
stops it on the way: stopped there, the obstacle is stranded in the zone (the
placement promise allows the stop, people do not). The rule, one function for
the planner and the executor:

* such a push is *risky*: its swept footprint (:mod:`snamo.world.sweep`) meets a
  taboo zone that its footprint at the start does not meet;
* a risky push needs its end placement *observed by the time its obstacle enters
  the zone* (the obstacle's footprint at the end of the push, less where it
  stands now): every point of it (the centres of a grid at the planning
  resolution, and its vertices) was inside the geometric sensor's cone at one of
  the poses the robot has sensed from (``Knowledge.looks``), or will be at one of
  the poses where it senses along the push before the obstacle's sweep meets the
  new zone (``q_manip`` facing the obstacle, then every push step: the robot
  keeps its heading; :func:`entry_distance`, :func:`push_poses`). What it sees
  there before the obstacle enters the zone stops the push while the obstacle is
  still out of it (``push blocked``);
* or it is *recoverable*, pushed on through (:func:`recoverable`): every point of its
  sweep (less where the obstacle stands) still unobserved at that time is one where an
  unknown obstacle would stop the push only where the obstacle can still be pushed on
  to a placement out of every new zone before meeting it (stopped where the robot
  first sees the point, or short of it when it never does). Blocked there, the push
  ends out of the zone: the re-plan's first obligation
  (:mod:`snamo.planners.obligation`) pushes it on. Typically a long push through a
  short zone into a room the cone does not reach yet;
* otherwise the planner adds a look: an observation component ``c0`` to a
  configuration from which the geometric cone holds the unobserved part whole
  (the machinery of ``compute-c0-c1``), whose cost counts like any other; with no
  such configuration there is no plan with that push (a *blind* push: it is never
  made, whatever it would gain). For an obstacle still to identify,
  whose ``c0`` is the identification look, the simulator checks at the end of
  that look and re-plans if the end placement is still not observed (reason
  ``unobserved placement``); the new plan has a look of its own.

What the look finds there (typically an obstacle beyond a corridor, where the
push would end) invalidates the plan before the obstacle enters the zone. Only
the end placement is required (with the robot's cone ahead of it, a seen end
placement mostly means a seen sweep): requiring the whole sweep observed forbids
every push through a zone longer than the sensor's reach; an unknown obstacle
met halfway can still stop a push. Off when the robot knew
every obstacle from the start (``robot.knows: everything``) or the planner has no
social placement. Not a proof with occlusion on (a point in the cone may be
hidden behind another entity); see docs/design.md.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import Polygon

from snamo.planners.social import TabooLayer
from snamo.scenario.model import SensorSpec
from snamo.world.knowledge import Knowledge
from snamo.world.sweep import shrunk_vertices, swept_hulls

_TOL = 1e-9

#: Re-plan reason when an observation ended and a risky push's end is still unobserved.
UNOBSERVED_PLACEMENT = "unobserved placement"


def _new_zones(taboo: TabooLayer, v: np.ndarray) -> set[int]:
    """Indices of the zones the footprint of shrunk vertices ``v`` does not meet."""
    assert taboo.tree is not None
    met = set(taboo.tree.query(shapely.polygons(v), predicate="intersects").tolist())
    return set(range(len(taboo.tree.geometries))) - met


def enters_a_zone(taboo: TabooLayer, polygon: Polygon, dx: float, dy: float) -> bool:
    """Does moving ``polygon`` by (dx, dy) sweep it into a taboo zone its footprint
    at the start does not intrude (both shrunk by the contact tolerance)?"""
    return entry_distance(taboo, polygon, dx, dy, math.hypot(dx, dy)) is not None


def entry_distance(
    taboo: TabooLayer, polygon: Polygon, dx: float, dy: float, step: float
) -> float | None:
    """How far the obstacle can be moved along (dx, dy), in whole ``step`` lengths,
    before its sweep meets a taboo zone its footprint at the start does not meet: the
    last multiple of ``step`` whose sweep from the start is still clear of every such
    zone (0 when the first step enters one). None when the whole move enters none."""
    if taboo.tree is None:
        return None
    length = math.hypot(dx, dy)
    if length <= 0.0:
        return None
    v = shrunk_vertices(polygon)
    fresh = _new_zones(taboo, v)
    if not fresh:
        return None
    ux, uy = dx / length, dy / length
    whole = swept_hulls(v, np.zeros((1, 2)), np.array([[dx, dy]]))[0]
    hit = set(taboo.tree.query(whole, predicate="intersects").tolist()) & fresh
    if not hit:
        return None
    step = max(step, 1e-6)
    ts = np.append(np.arange(0.0, length, step), length)
    a = np.stack([ts[:-1] * ux, ts[:-1] * uy], axis=1)
    b = np.stack([ts[1:] * ux, ts[1:] * uy], axis=1)
    parts = swept_hulls(v, a, b)
    zones = taboo.tree.geometries.take(sorted(hit))
    meets = shapely.intersects(parts[:, None], zones[None, :]).any(axis=1)
    first = int(np.argmax(meets))  # the sweep from ts[first] to ts[first + 1] enters
    return float(ts[first])


def through_region(
    taboo: TabooLayer, polygon: Polygon, dx: float, dy: float, entry: float, step: float
) -> shapely.Geometry:
    """What the obstacle sweeps while it is *in* the zones it enters (robust planning's
    rule for a push through a zone): its swept footprint from where it enters a zone
    its start footprint does not meet (``entry``, :func:`entry_distance`) to one
    ``step`` past the last step whose footprint still meets one (the whole rest of the
    push when it ends in one). Stopped anywhere in there by something unseen, the
    obstacle would be left in the zone."""
    length = math.hypot(dx, dy)
    ux, uy = dx / length, dy / length
    v = shrunk_vertices(polygon)
    fresh = sorted(_new_zones(taboo, v))
    step = max(step, 1e-6)
    ts = np.append(np.arange(entry, length, step), length)
    at = shapely.polygons(v[None, :, :] + np.stack([ts * ux, ts * uy], axis=1)[:, None, :])
    zones = taboo.tree.geometries.take(fresh)  # type: ignore[union-attr]
    inside = np.flatnonzero(shapely.intersects(at[:, None], zones[None, :]).any(axis=1))
    upto = min(float(ts[inside[-1]]) + step, length) if inside.size else min(entry + step, length)
    a = np.array([[entry * ux, entry * uy]])
    return swept_hulls(v, a, np.array([[upto * ux, upto * uy]]))[0]


def push_poses(
    q_manip: tuple[float, float, float], dx: float, dy: float, upto: float, step: float
) -> np.ndarray:
    """The robot's poses ``(n, 3)`` where it senses during a push from ``q_manip``
    (x, y, yaw: the robot keeps its heading) along (dx, dy), every ``step`` from the
    start up to ``upto`` metres of it."""
    length = math.hypot(dx, dy)
    ts = np.arange(0.0, upto + 1e-9, max(step, 1e-6)) if length > 0.0 else np.zeros(1)
    x, y, yaw = q_manip
    ux, uy = (dx / length, dy / length) if length > 0.0 else (0.0, 0.0)
    return np.stack([x + ts * ux, y + ts * uy, np.full_like(ts, yaw)], axis=1)


def covered(looks: np.ndarray, points: np.ndarray, sensor: SensorSpec) -> np.ndarray:
    """For each point ``(m, 2)``: is it inside the sensor's cone at one of ``looks``
    (``(n, 3)``: x, y, yaw)? The annular sector, boundaries included."""
    out = np.zeros(points.shape[0], dtype=bool)
    if looks.shape[0] == 0 or points.shape[0] == 0:
        return out
    lo, hi = points.min(axis=0) - sensor.max_range, points.max(axis=0) + sensor.max_range
    near = looks[
        (looks[:, 0] >= lo[0])
        & (looks[:, 0] <= hi[0])
        & (looks[:, 1] >= lo[1])
        & (looks[:, 1] <= hi[1])
    ]
    full = sensor.fov >= 2.0 * math.pi - 1e-9
    for j in range(0, near.shape[0], 256):
        p = near[j : j + 256]
        dx = points[:, 0:1] - p[None, :, 0]
        dy = points[:, 1:2] - p[None, :, 1]
        d = np.hypot(dx, dy)
        inside = (d <= sensor.max_range + _TOL) & (d >= sensor.min_range - _TOL)
        if not full:
            rel = np.abs(np.angle(np.exp(1j * (np.arctan2(dy, dx) - p[None, :, 2]))))
            inside &= rel <= sensor.fov / 2.0 + 1e-9
        out |= inside.any(axis=1)
    return out


def unobserved(
    looks: np.ndarray, region: shapely.Geometry, spacing: float, sensor: SensorSpec
) -> np.ndarray:
    """The points of ``region`` (its vertices and the centres of a grid of ``spacing``)
    that no look covered: ``(m, 2)``, empty when the region was observed."""
    x0, y0, x1, y1 = region.bounds
    xs = np.arange(x0 + spacing / 2, x1, spacing)
    ys = np.arange(y0 + spacing / 2, y1, spacing)
    gx, gy = np.meshgrid(xs, ys)
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    pts = pts[shapely.contains_xy(region, pts[:, 0], pts[:, 1])]
    rings = [np.asarray(g.exterior.coords)[:-1] for g in getattr(region, "geoms", [region])]
    pts = np.concatenate([pts, *rings]) if rings else pts
    return pts[~covered(looks, pts, sensor)]


def first_covered(poses: np.ndarray, points: np.ndarray, sensor: SensorSpec) -> np.ndarray:
    """For each point ``(m, 2)``: the index of the first of ``poses`` (``(n, 3)``, in
    order) whose cone holds it (:func:`covered`), or ``n`` when none does."""
    out = np.full(points.shape[0], poses.shape[0], dtype=np.int64)
    for i in range(poses.shape[0]):
        todo = out == poses.shape[0]
        if not todo.any():
            break
        hit = covered(poses[i : i + 1], points[todo], sensor)
        out[np.flatnonzero(todo)[hit]] = i
    return out


def hit_distance(polygon: Polygon, points: np.ndarray, ux: float, uy: float) -> np.ndarray:
    """For each point ``(m, 2)``: how far ``polygon`` moves along the unit (ux, uy)
    before its footprint reaches the point (0 inside it; inf when it never does)."""
    x0, y0, x1, y1 = polygon.bounds
    far = math.hypot(x1 - x0, y1 - y0) + float(
        np.max(np.hypot(points[:, 0] - x0, points[:, 1] - y0), initial=0.0)
    )
    back = points - far * np.array([ux, uy])
    rays = shapely.linestrings(np.stack([points, back], axis=1))
    met = shapely.intersection(rays, polygon)
    d = shapely.distance(shapely.points(points), met)
    return np.where(shapely.is_empty(met), np.inf, d)


def recoverable(
    taboo: TabooLayer,
    polygon: Polygon,
    dx: float,
    dy: float,
    missing: np.ndarray,
    q_manip: tuple[float, float, float],
    step: float,
    sensor: SensorSpec,
) -> np.ndarray:
    """For each unobserved point ``missing`` ``(m, 2)`` of a risky push's end placement:
    would an unknown obstacle there leave the obstacle out of every zone it was not in,
    when the push is stopped where the robot first sees the point (at a push step,
    :func:`push_poses` from ``q_manip``; :func:`first_covered`) or at the last push
    step before the obstacle meets it (unseen), then pushed on as far as the point
    allows? That is: some push step (multiples of ``step``) from that stop up to the
    last one before the footprint reaches the point (:func:`hit_distance`) places the
    footprint (shrunk, as every placement check) in no zone its footprint at the start
    does not meet. Such a point needs no look: the push, blocked there, ends out of the
    zone (the re-plan's first obligation, :mod:`snamo.planners.obligation`)."""
    length = math.hypot(dx, dy)
    out = np.zeros(missing.shape[0], dtype=bool)
    if length <= 0.0 or missing.shape[0] == 0 or taboo.tree is None:
        return out
    step = max(step, 1e-6)
    ux, uy = dx / length, dy / length
    ts = np.append(np.arange(0.0, length, step), length)
    v = shrunk_vertices(polygon)
    fresh = sorted(_new_zones(taboo, v))
    placed = shapely.polygons(v[None, :, :] + ts[:, None, None] * np.array([ux, uy]))
    zones = taboo.tree.geometries.take(fresh)
    free = ~shapely.intersects(placed[:, None], zones[None, :]).any(axis=1)
    poses = push_poses(q_manip, dx, dy, length, step)
    seen_at = first_covered(poses, missing, sensor)
    seen = np.where(seen_at < poses.shape[0], seen_at * step, np.inf)
    # the last push step short of the point, where the obstacle stops unless stopped sooner
    last = np.searchsorted(ts, hit_distance(polygon, missing, ux, uy) - _TOL, side="left") - 1
    hi = np.where(last >= 0, ts[np.clip(last, 0, None)], -np.inf)
    lo = np.minimum(seen, hi)
    ok_ts = ts[free]
    for j in range(missing.shape[0]):
        out[j] = bool(np.any((ok_ts >= lo[j] - _TOL) & (ok_ts <= hi[j] + _TOL)))
    return out


def applies(k: Knowledge, sensor: SensorSpec | None) -> bool:
    """Is the rule on for this knowledge (some obstacle may be unknown) and robot?"""
    return sensor is not None and not k.knew_every_obstacle and bool(k.taboo_zones)


def needs_look(
    k: Knowledge,
    taboo: TabooLayer,
    sensor: SensorSpec | None,
    polygon: Polygon,
    dx: float,
    dy: float,
    spacing: float,
    q_manip: tuple[float, float, float] | None = None,
    step: float = 0.0,
    sweep: bool = False,
) -> np.ndarray | None:
    """Is moving ``polygon`` by (dx, dy) a risky push whose end placement (less where
    the obstacle stands) the robot will not have wholly observed when the obstacle
    enters the new zone? Observed: from ``k.looks``, or, pushed from ``q_manip`` (x, y,
    yaw), from the poses where it senses along the push (every ``step``) before its
    obstacle's sweep enters a zone (:func:`entry_distance`, :func:`push_poses`). With
    ``sweep`` (robust planning, :mod:`snamo.planners.robust`), what it sweeps while in
    the zone (:func:`through_region`) must be observed too: a push through a zone
    cannot then be stopped inside it by something unseen. The unobserved points
    (:func:`unobserved`), or None."""
    if not applies(k, sensor):
        return None
    assert sensor is not None
    entry = entry_distance(taboo, polygon, dx, dy, step if step > 0.0 else spacing)
    if entry is None:
        return None
    end = shapely.transform(polygon, lambda c: c + (dx, dy))
    region = shapely.difference(end, polygon)
    if sweep:
        through = through_region(taboo, polygon, dx, dy, entry, step if step > 0.0 else spacing)
        region = shapely.union(region, shapely.difference(through, polygon))
    if region.is_empty or region.area <= 0.0:
        return None
    also = (
        push_poses(q_manip, dx, dy, entry, step if step > 0.0 else spacing)
        if q_manip is not None
        else np.zeros((0, 3))
    )
    poses = np.concatenate([np.array(k.looks, dtype=np.float64).reshape(-1, 3), also])
    missing = unobserved(poses, region, spacing, sensor)
    if missing.shape[0] == 0:
        return None
    if q_manip is not None:
        # Pushed on through: every point of the sweep unobserved at the entry, where an
        # unknown obstacle would stop the push, lets the obstacle end out of the zone.
        swept = shapely.difference(shapely.convex_hull(shapely.union(polygon, end)), polygon)
        unseen = unobserved(poses, swept, spacing, sensor)
        step_ = step if step > 0.0 else spacing
        if recoverable(taboo, polygon, dx, dy, unseen, q_manip, step_, sensor).all():
            return None
    return missing


def look_target(missing: np.ndarray, spacing: float) -> np.ndarray:
    """The polygon a look must hold whole to observe the points ``missing``: their
    convex hull, grown by half the spacing (vertices ``(n, 2)``)."""
    hull = shapely.convex_hull(shapely.multipoints(missing)).buffer(
        spacing / 2, quad_segs=2, join_style="mitre"
    )
    return np.asarray(hull.exterior.coords, dtype=np.float64)[:-1]
