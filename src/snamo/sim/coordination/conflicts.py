"""Conflicts between robots: forecasts of their next steps, swept-disc checks, and the
collision guard (beyond the paper; ``docs/multi_robot.md``, "Conflicts").

Each robot's next ``horizon`` steps, as it would take them (waits first, then its
motions one step at a time), are checked against every other robot's: two robots
moving linearly within a step conflict when the least distance between their centres
during that step is below the sum of their radii plus half a step. The check is on
the swept discs, so two robots that cross between two steps are in conflict.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely
from shapely.geometry import Polygon

from snamo.geometry import CONTACT_TOL, wrap_angle
from snamo.sim.simulator import Simulation
from snamo.sim.validity import Exec
from snamo.world.world import World

CONFLICT_KINDS = (
    "robot-robot",  # another robot is, or stays, where my plan goes
    "simultaneous-space-access",  # our next steps enter the same space
    "robot-obstacle",  # an obstacle moved (or carried) by another robot blocks my plan
    "stolen-obstacle",  # the obstacle I meant to move was moved by another robot
    "concurrent-grab",  # another robot is moving, or about to grab, my obstacle
)


@dataclass
class Forecast:
    """A robot's next steps: positions ``(H+1, 2)`` (row 0 = now) and, per step, the
    obstacle it carries (id, offset from now) or None."""

    pos: np.ndarray
    carried: list[tuple[str, float, float] | None]
    pushes: frozenset[str]  # obstacles it pushes within the horizon
    moving: bool


def disc(x: float, y: float, r: float) -> Polygon:
    return shapely.Point(x, y).buffer(r, quad_segs=8)


def swept_min_dist(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per step t (1..H), the least distance between two points moving linearly from
    ``a[t-1]`` to ``a[t]`` and from ``b[t-1]`` to ``b[t]`` in the same time. ``b`` may be
    a stack of paths ``(n, H+1, 2)``: then ``(n, H)``, one row per path (one numpy pass
    for every other robot)."""
    rel0 = a[:-1] - b[..., :-1, :]
    d = (a[1:] - a[:-1]) - (b[..., 1:, :] - b[..., :-1, :])
    dd = np.einsum("...j,...j->...", d, d)
    s = np.where(dd > 1e-18, -np.einsum("...j,...j->...", rel0, d) / np.maximum(dd, 1e-18), 0.0)
    s = np.clip(s, 0.0, 1.0)
    return np.hypot(rel0[..., 0] + s * d[..., 0], rel0[..., 1] + s * d[..., 1])


class Conflicts:
    """The conflicts of one robot's next steps with the others', and the guard.

    ``plan_state(robot id)``: how many steps the robot still waits, and whether it is
    parked (its forecast then stays where it is)."""

    def __init__(
        self,
        agents: Sequence[Simulation],
        truth: World,
        priority: dict[str, int],
        horizon: int,
        plan_state: Callable[[str], tuple[int, bool]],
    ) -> None:
        self.agents = agents
        self.truth = truth
        self.priority = priority
        self.horizon = horizon
        self.plan_state = plan_state
        #: Per robot: the key of its last forecast, the forecast, and the plan execution
        #: the key's id() names (held, so that no new one takes its id while cached).
        self._cache: dict[str, tuple[tuple[Any, ...], Forecast, Any]] = {}

    def forecast(self, a: Simulation) -> Forecast:
        """``a``'s next ``horizon`` steps as it would take them (waits first)."""
        wait_left, parked = self.plan_state(a.id)
        ex = a.ex
        key = (a.pose, id(ex), ex.i if ex else -1, wait_left, parked, self.horizon)
        hit = self._cache.get(a.id)
        if hit is not None and hit[0] == key and hit[2] is ex:
            return hit[1]
        h = self.horizon
        x, y, yaw = a.pose.x, a.pose.y, a.pose.yaw
        pos: list[tuple[float, float]] = [(x, y)]
        carried: list[tuple[str, float, float] | None] = [None]
        pushes: set[str] = set()
        for _ in range(min(wait_left, h)):
            pos.append((x, y))
            carried.append(None)
        if ex is not None and ex.plan.found and not parked:
            rot, step = a.options.rotation_step, a.step_length
            for m in ex.motions[ex.i :]:
                if len(pos) > h:
                    break
                if m.op == "rotate":
                    n = max(1, math.ceil(abs(wrap_angle(m.yaw - yaw)) / rot - 1e-9))
                    yaw = m.yaw
                    for _ in range(n):
                        pos.append((x, y))
                        carried.append(None)
                    continue
                x0, y0 = x, y  # a pushed obstacle moves with the robot from here
                while len(pos) <= h:
                    dist = math.hypot(m.x - x, m.y - y)
                    if dist <= step + 1e-12:
                        x, y = m.x, m.y
                    else:
                        x, y = x + (m.x - x) * step / dist, y + (m.y - y) * step / dist
                    pos.append((x, y))
                    if m.op == "push" and m.obstacle is not None:
                        pushes.add(m.obstacle)
                        carried.append((m.obstacle, x - x0, y - y0))
                    else:
                        carried.append(None)
                    if dist <= step + 1e-12:
                        break
        while len(pos) <= h:
            pos.append(pos[-1])
            carried.append(None)
        arr = np.asarray(pos[: h + 1], dtype=float)
        moving = bool(np.any(np.abs(arr - arr[0]) > 1e-12))
        fc = Forecast(arr, carried[: h + 1], frozenset(pushes), moving)
        self._cache[a.id] = (key, fc, ex)
        return fc

    def conflicts(self, a: Simulation, ex: Exec) -> list[tuple[str, str]]:
        """``(kind, other robot)`` for every conflict of ``a``'s next steps."""
        me = self.forecast(a)
        if not me.moving and not me.pushes:
            return []
        out: list[tuple[str, str]] = []
        margin = 0.5 * a.step_length
        truth = self.truth
        others = [b for b in self.agents if b is not a]
        fcs = [self.forecast(b) for b in others]
        close = None
        if me.moving and others:  # every other robot's swept distances in one pass
            reach = np.array([a.radius + b.radius + margin for b in others])
            close = swept_min_dist(me.pos, np.stack([f.pos for f in fcs])) < reach[:, None]
        for n, (b, other) in enumerate(zip(others, fcs, strict=True)):
            if close is not None and close[n].any():
                t = int(np.argmax(close[n]))
                still = not np.any(np.abs(other.pos[: t + 2] - other.pos[0]) > 1e-12)
                out.append(("robot-robot" if still else "simultaneous-space-access", b.id))
                continue
            if self._carried_hits(other, me.pos, a.radius + margin, truth):
                out.append(("robot-obstacle", b.id))
                continue
            if self._carried_hits(me, other.pos, b.radius + margin, truth):
                out.append(("robot-robot", b.id))
                continue
            oid = ex.plan.obstacle_id
            if oid is not None and not ex.pushing and oid in me.pushes and self._grabbed(b, oid, a):
                out.append(("concurrent-grab", b.id))
        return out

    @staticmethod
    def _carried_hits(fc: Forecast, pos: np.ndarray, r: float, truth: World) -> bool:
        idx = [t for t, c in enumerate(fc.carried) if c is not None]
        if not idx:
            return False
        oid = fc.carried[idx[0]][0]  # type: ignore[index]
        poly = truth.obstacles[oid].polygon
        offsets = np.array([fc.carried[t][1:] for t in idx])  # type: ignore[index]
        # a conservative reject first: the carried polygon lies within ``extent`` of its
        # first vertex, so a point farther than ``extent + r`` from every moved first
        # vertex is clear of every moved polygon (no polygon built)
        xy = shapely.get_coordinates(poly.exterior)
        extent = float(np.max(np.hypot(*(xy - xy[0]).T)))
        gap = np.hypot(*(pos[idx] - (xy[0] + offsets)).T)
        if not np.any(gap < extent + r):
            return False
        polys = [shapely.transform(poly, lambda c, o=o: c + o) for o in offsets]
        pts = shapely.points(pos[idx])
        return bool(np.any(shapely.distance(np.asarray(polys), pts) < r))

    def _grabbed(self, b: Simulation, oid: str, a: Simulation) -> bool:
        """Is ``oid`` being pushed by ``b``, or about to be by ``b`` with priority over ``a``?"""
        bex = b.ex
        if bex is None or bex.plan.obstacle_id != oid:
            return False
        if bex.pushing:
            return True
        return oid in self.forecast(b).pushes and self.priority[b.id] < self.priority[a.id]

    def locked(self, a: Simulation) -> set[str]:
        """Obstacles others are pushing now (not pushable by ``a``)."""
        return {
            b.ex.plan.obstacle_id
            for b in self.agents
            if b is not a and b.ex is not None and b.ex.pushing and b.ex.plan.obstacle_id
        }

    def guard(self, a: Simulation, ex: Exec) -> list[str]:
        """Robots (or the lock) that forbid ``a``'s next step, exactly as it would be taken."""
        m = ex.current
        if m.op == "rotate":
            return []
        x, y = a.pose.x, a.pose.y
        dist = math.hypot(m.x - x, m.y - y)
        f = 1.0 if dist <= a.step_length + 1e-12 else a.step_length / dist
        nx, ny = x + (m.x - x) * f, y + (m.y - y) * f
        seg = shapely.linestrings([(x, y), (nx, ny)])
        out = []
        sweep = None
        if m.op == "push" and m.obstacle is not None:
            for b in self.agents:
                bex = b.ex
                grabbed = bex is not None and bex.pushing and bex.plan.obstacle_id == m.obstacle
                if b is not a and grabbed:
                    out.append(f"{b.id} pushes {m.obstacle}")
            poly = self.truth.obstacles[m.obstacle].polygon
            moved = shapely.transform(poly, lambda c: c + (nx - x, ny - y))
            sweep = shapely.union(poly, moved).convex_hull
        others = [b for b in self.agents if b is not a]
        if not others:
            return out
        # every other robot at once: the step's segment against their centres
        c = shapely.points(np.array([(b.pose.x, b.pose.y) for b in others]))
        reach = np.array([a.radius + b.radius for b in others]) - CONTACT_TOL
        hit = shapely.distance(seg, c) < reach
        if sweep is not None:
            hit |= shapely.distance(sweep, c) < np.array([b.radius for b in others]) - CONTACT_TOL
        out += [b.id for b, h in zip(others, hit, strict=True) if h]
        return out
