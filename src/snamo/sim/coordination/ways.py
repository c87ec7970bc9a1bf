"""Where the robots of a multi-robot run are going, and where one can give way: each
robot's remaining way to its goal (its last plan towards it, else a navigation path in
its knowledge), the rest of the plan it follows now, the sweeps of the obstacles it will
push; the grid places a robot can reach off the others' ways (:mod:`.deadlocks`), on
the map as it is or on the static map only (whether a deadlock can ever be broken);
and whether the others have moved past a robot standing aside."""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from snamo.geometry import CONTACT_TOL, Pose
from snamo.planners import Planner, make_planner
from snamo.scenario.model import CoordinationSettings
from snamo.sim.coordination.conflicts import disc
from snamo.sim.coordination.deadlocks import Spot, path_zone, reachable_cells, spots
from snamo.sim.coordination.state import Evasion, RobotState
from snamo.sim.planning import plan_with
from snamo.sim.simulator import Simulation
from snamo.sim.validity import movability
from snamo.social.static import static_polygons
from snamo.world.world import World


def _length(points: list[tuple[float, float]]) -> float:
    return sum(math.dist(p, q) for p, q in itertools.pairwise(points))


def _geom(points: list[tuple[float, float]]) -> BaseGeometry:
    return shapely.points(points[0]) if len(points) == 1 else shapely.linestrings(points)


class Ways:
    """The robots' remaining ways and the places off them, read from the coordinator's
    view of each robot (``state``: its last plan towards its goal, parked or not)."""

    def __init__(
        self,
        agents: Sequence[Simulation],
        state: dict[str, RobotState],
        truth: World,
        settings: CoordinationSettings,
    ) -> None:
        self.agents = list(agents)
        self.by_id = {a.id: a for a in self.agents}
        self.state = state
        self.truth = truth
        self.cfg = settings
        self._nav: dict[str, Planner] = {}
        self._ways: dict[tuple[Any, ...], list[tuple[float, float]]] = {}

    def nav_of(self, a: Simulation) -> Planner:
        """``a``'s navigation planner (robots as they are: no obstacle moved)."""
        nav = self._nav.get(a.id)
        if nav is None:
            nav = self._nav[a.id] = make_planner("navigation", a.scenario)
        return nav

    def way(self, m: Simulation) -> list[tuple[float, float]]:
        """``m``'s remaining way to its goal: its last plan towards it (else a path in its
        knowledge, robots ignored), from where it is."""
        pts = [(m.pose.x, m.pose.y)]
        ex = self.state[m.id].intent
        if ex is None or ex.done or self.state[m.id].parked:
            g = m.goal_state
            if self.state[m.id].parked or g is None:
                return pts
            key = (m.id, m.pose, m.knowledge.version)
            cached = self._ways.get(key)
            if cached is None:
                gx, gy, gyaw = g.report.goal
                plan = plan_with(m, self.nav_of(m), m.knowledge, Pose(gx, gy, gyaw))
                cached = [q for c in plan.components for q in c.points] if plan.found else []
                self._ways[key] = cached
            return pts + cached
        return pts + [(q.x, q.y) for q in ex.motions[ex.i :] if q.op != "rotate"]

    def way_length(self, m: Simulation) -> float:
        """The length of ``m``'s remaining way (:meth:`way`)."""
        return _length(self.way(m))

    def sweeps(self, m: Simulation) -> list[BaseGeometry]:
        """Where the obstacles ``m``'s last plan towards its goal pushes sweep."""
        ex = self.state[m.id].intent
        if ex is None or ex.done or self.state[m.id].parked:
            return []
        out = []
        x, y = m.pose.x, m.pose.y
        for q in ex.motions[ex.i :]:
            if q.op == "push" and q.obstacle is not None and q.obstacle in self.truth.obstacles:
                poly = self.truth.obstacles[q.obstacle].polygon
                moved = shapely.transform(poly, lambda c, d=(q.x - x, q.y - y): c + d)
                out.append(shapely.union(poly, moved).convex_hull)
            if q.op != "rotate":
                x, y = q.x, q.y
        return out

    def now(self, m: Simulation) -> list[tuple[float, float]]:
        """The rest of the plan ``m`` follows now (towards its goal or around robots)."""
        ex = m.ex
        if ex is None or ex.done or not ex.plan.found or m.evading or self.state[m.id].parked:
            return []
        return [(m.pose.x, m.pose.y)] + [(q.x, q.y) for q in ex.motions[ex.i :] if q.op != "rotate"]

    def keep_off(self, a: Simulation, members: tuple[str, ...]) -> BaseGeometry | None:
        """Where ``a`` may not give way: near the other members' remaining ways (their
        last plans towards their goals, and the plans they follow now) and the sweeps of
        the obstacles they will push."""
        margin = 0.5 * a.step_length
        zones = []
        for b in self.agents:
            if b is a or b.id not in members:
                continue
            zones.append(path_zone(self.way(b), a.radius + b.radius + margin))
            if now := self.now(b):
                zones.append(path_zone(now, a.radius + b.radius + margin))
            zones += [sw.buffer(a.radius + margin, quad_segs=8) for sw in self.sweeps(b)]
        return shapely.union_all(zones) if zones else None

    def cells(self, a: Simulation, static: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The grid cells ``a`` can reach with the others where they are (``static``: on
        the static map only: walls and the obstacles it deems unmovable)."""
        margin = 0.5 * a.step_length
        robots = [
            disc(b.pose.x, b.pose.y, a.radius + b.radius + margin - CONTACT_TOL)
            for b in self.agents
            if b is not a
        ]
        fixed = None
        if static:
            fixed = frozenset(
                k.split(":", 1)[1]
                for k in static_polygons(a.knowledge, lambda o: movability(a, o))
                if k.startswith("obstacle:")
            )
        x0, y0, x1, y1 = a.knowledge.bounds
        cell = max(a.scenario.resolution, a.radius / 3, math.sqrt((x1 - x0) * (y1 - y0) / 60_000))
        return reachable_cells(
            a.knowledge, a.pose.x, a.pose.y, a.radius, margin, robots, cell, fixed
        )

    def spots(self, a: Simulation, members: tuple[str, ...]) -> list[Spot]:
        """Places for ``a`` off the other members' ways, reachable: within
        ``evade_radius`` first (nearest, or least social cost), then the others."""
        xs, ys, way = self.cells(a, static=False)
        places = spots(xs, ys, way, self.keep_off(a, members), limit=400)
        near = [p for p in places if p.way <= self.cfg.evade_radius]
        far = [p for p in places if p.way > self.cfg.evade_radius]
        if self.cfg.evade_by == "social" and near:
            cost = a.placement.layer.placement_cost([disc(p.x, p.y, a.radius) for p in near])
            order = sorted(range(len(near)), key=lambda i: (float(cost[i]), near[i].way))
            near = [near[i] for i in order]
        return near + far

    def impossible(self, cycle: tuple[str, ...]) -> bool:
        """No robot of the cycle can reach, on the static map, a place off the others'
        ways: the deadlock can never be broken while they stay."""
        for rid in cycle:
            b = self.by_id[rid]
            xs, ys, way = self.cells(b, static=True)
            if spots(xs, ys, way, self.keep_off(b, cycle), limit=1):
                return False
        return True

    def passed(self, a: Simulation, ev: Evasion) -> bool:
        """Have the other members moved past ``a``, which stands aside? Each is parked, or
        its remaining way keeps off ``a``'s way to its goal, or runs along it away from
        ``a`` (the same way, ahead of it): no longer towards ``a``."""
        if ev.route is None:
            ev.route = self.way(a)
        route = _geom(ev.route)
        margin = 0.5 * a.step_length
        for b in self.agents:
            if b is a or b.id not in ev.members or self.state[b.id].parked:
                continue
            reach = a.radius + b.radius + margin
            way = self.way(b)
            near = shapely.distance(route, shapely.points(way)) < reach
            if not near.any():
                continue
            along = shapely.line_locate_point(route, shapely.points(way)[near])
            if len(ev.route) < 2 or np.any(np.diff(along) < -1e-6):
                return False  # it still comes towards ``a``
        return True
