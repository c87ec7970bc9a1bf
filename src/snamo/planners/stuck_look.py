"""Look when stuck (issue 19; beyond the paper, like its observation detour).

When a planning call finds no plan, the robot may be stuck on what it has not seen
rather than on the world: an obstacle known only in part has the actions of its
known outline (its partial edge's midpoint can put the robot into a wall beside a
doorway, where the whole edge's would not), so no plan moves it, although one
would once it is seen whole. A careful robot then goes and looks before it gives up:

* **Which obstacles.** A candidate of the planner (movable, or not identified under
  social movability; never unmovable, blacklisted or unidentifiable) known only in
  part (``complete`` false). First those that *could open a way*: the goal is
  reachable from the robot in the grid with it taken out (a plan moving one obstacle
  implies a way without it: the robot's path to ``q_manip``, the push and ``c3`` are
  all free of the others); then the others, whose unseen
  part can still change the planner's options: a partial outline is pruned by the
  opening filter where the whole one is not (gen-r6-o30-12x12-s0-5: a table known
  in part beside the bin to push makes the bin's placements open nothing new).
* **What to look at.** The points near its known outline (within
  :data:`LOOK_REACH` metres, less known walls and other known obstacles, in the
  world) that no pose the robot sensed from held in its geometric cone
  (:func:`snamo.planners.lookahead.unobserved`): where its unseen part can be.
* **From where.** The reachable configuration whose geometric cone (heading
  centring those points) holds the most of them, the cheapest of those holding at
  least :data:`COVER_SHARE` of the best; the look is an observation component
  ``c0`` to it (the planner's grid path), the plan's only component
  (``Plan.looks_at`` names the obstacle); of the obstacles of a group, the cheapest
  look. The simulator executes it and plans again.
* **Bounded.** The simulator asks for a look only after a call with no plan that did
  not run out of budget, at most once per obstacle and goal (``tried``) and
  :data:`MAX_LOOKS_PER_GOAL` times per goal, and only when the look's steps fit in what
  is left of the goal's step limit (a goal still ends by itself, with "no plan
  found", not on its limit); an obstacle whose nearby points were all observed has
  nothing to look at. Geometric cones without occlusion: with occlusion on, the look
  may see less than the planner assumed.

The planner setting ``look_when_stuck`` (on by default for ``namo``, ``snamo`` and
``stilman``, whose look is this one of its one-move planner; ``navigation`` never moves
anything, so a look cannot open its way) switches it.
It never changes a plan the planner found: the paper's plans are the same.
"""

from __future__ import annotations

import math
from collections.abc import Collection
from typing import TYPE_CHECKING

import numpy as np
import shapely

from snamo.geometry import Pose
from snamo.grid.kernels.polygon import centring_yaw_many
from snamo.planners.context import OBST
from snamo.planners.lookahead import look_target, unobserved
from snamo.planners.plan import Kind, Plan
from snamo.planners.transit import attach, transit
from snamo.scenario.model import SensorSpec
from snamo.world.knowledge import Knowledge, KnownObstacle

if TYPE_CHECKING:
    from snamo.planners.call import Call
    from snamo.planners.wu_levihn import WuLevihnPlanner

#: How far from an obstacle's known outline its unseen part is looked for (metres).
LOOK_REACH = 0.6
#: A look pose holds at least this share of the most points any reachable pose holds.
COVER_SHARE = 0.9
#: Looks when stuck per goal, at most (the simulator's bound).
MAX_LOOKS_PER_GOAL = 4
#: Points scored per candidate pose, at most (a regular subsample of the unseen points).
_SCORED = 256

__all__ = ["LOOK_REACH", "MAX_LOOKS_PER_GOAL", "StuckLook", "unseen_near"]


def unseen_near(
    k: Knowledge, o: KnownObstacle, sensor: SensorSpec, spacing: float, reach: float = LOOK_REACH
) -> np.ndarray:
    """The points ``(m, 2)`` within ``reach`` of ``o``'s known outline where its unseen
    part can be: in the world, in no known wall or other known obstacle, and held by
    none of the robot's looks (``Knowledge.looks``). Empty: nothing left to look at."""
    x0, y0, x1, y1 = k.bounds
    region = shapely.intersection(o.polygon.buffer(reach, quad_segs=4), shapely.box(x0, y0, x1, y1))
    others = [w.polygon for w in k.walls.values()]
    others += [p.polygon for p in k.obstacles.values() if p.id != o.id]
    near = [g for g in others if g.intersects(region)]
    region = shapely.difference(region, shapely.union_all([o.polygon, *near]))
    if region.is_empty or region.area <= 0.0:
        return np.zeros((0, 2))
    looks = np.array(k.looks, dtype=np.float64).reshape(-1, 3)
    pts = unobserved(looks, region, spacing, sensor)
    # unobserved() adds the region's vertices: keep the points strictly clear of others
    if near and pts.shape[0]:
        blocked = shapely.union_all(near)
        pts = pts[~shapely.contains_xy(blocked, pts[:, 0], pts[:, 1])]
    return pts


def cone_counts(
    px: np.ndarray, py: np.ndarray, yaw: np.ndarray, pts: np.ndarray, sensor: SensorSpec
) -> np.ndarray:
    """For each pose (px, py, yaw) ``(n,)``: how many of ``pts`` ``(m, 2)`` its cone holds."""
    out = np.zeros(px.shape[0], dtype=np.int64)
    full = sensor.fov >= 2.0 * math.pi - 1e-9
    for j in range(0, px.shape[0], 1024):
        dx = pts[None, :, 0] - px[j : j + 1024, None]
        dy = pts[None, :, 1] - py[j : j + 1024, None]
        d = np.hypot(dx, dy)
        inside = (d <= sensor.max_range) & (d >= sensor.min_range)
        if not full:
            rel = np.abs(np.angle(np.exp(1j * (np.arctan2(dy, dx) - yaw[j : j + 1024, None]))))
            inside &= rel <= sensor.fov / 2.0
        out[j : j + 1024] = inside.sum(axis=1)
    return out


class StuckLook:
    """The look when stuck of :class:`~snamo.planners.wu_levihn.WuLevihnPlanner` (a
    mixin; see the module doc)."""

    def stuck_look(
        self: WuLevihnPlanner,
        knowledge: Knowledge,
        q_r: Pose,
        q_goal: Pose,
        tried: Collection[str] = (),
    ) -> Plan:
        """A plan that only looks (``c0``, ``Plan.looks_at``) at the obstacle whose
        unseen part could open a way to ``q_goal``, from a reachable pose that sees it;
        not found (``reason`` says why) when there is none. ``tried``: the obstacles
        already looked at (not again). Within the planner's budget, like a plan call."""
        cfg = self.config
        none = Plan(reason="no look: nothing unseen could open a way")
        if not (cfg.look_when_stuck and cfg.allow_moves) or self.robot.geometric is None:
            return none
        search = self.gw.search
        work = cfg.expansion_budget
        call, t0, calls0, exp0 = self._open_call(knowledge, q_r, q_goal)
        search.clock = self.clock
        search.deadline = None if work is not None else call.deadline
        search.expansion_limit = self._expansion_limit
        try:
            plan = none if call.out_of_time() else self._stuck_look_in(call, frozenset(tried))
        finally:
            search.deadline = None
            search.expansion_limit = None
        plan.timed_out = call.out_of_time() or search.timed_out
        return self._close_call(call, plan, t0, calls0, exp0)

    def _stuck_look_in(self: WuLevihnPlanner, call: Call, tried: frozenset[str]) -> Plan:
        none = Plan(reason="no look: nothing unseen could open a way")
        k, gw, index = call.knowledge, self.gw, call.index
        sensor = self.robot.geometric
        assert sensor is not None
        q_r = call.q_r
        start = attach(gw.grid, *q_r.xy, index.segment_clear)
        if start is None:
            return none
        partial = [
            o for o in k.obstacles.values()
            if not o.complete and self.is_candidate(k, o) and o.id not in tried
        ]  # fmt: skip
        if not partial:
            return none
        field = gw.search.cost_field(gw.grid.occ, start, math.inf)
        res = gw.frame.resolution
        ranked: list[tuple[int, float, str, tuple[int, int, float]]] = []
        for o in partial:
            if call.out_of_time():
                return none
            pts = unseen_near(k, o, sensor, res)
            if pts.shape[0] == 0:
                continue  # every point near it was observed: nothing to look at
            look = self._look_pose(field, pts, sensor, res)
            if look is None:
                continue
            opens = self._opens_a_way(call, o, start) is not None
            cost = float(field[look[1], look[0]])
            ranked.append((0 if opens else 1, cost, o.id, look))
        ranked.sort(key=lambda t: (t[0], t[1], t[2]))
        for _, _, oid, (cx, cy, yaw) in ranked:
            xy = gw.frame.cell_to_world(cx, cy)
            c0 = transit(
                gw.grid, gw.search, q_r.xy, xy, Kind.OBSERVATION, yaw,
                goal_cell=(cx, cy), clear=index.segment_clear,
            )  # fmt: skip
            if c0 is None:
                continue
            why = f"look at {oid}: no plan found, its unseen part may open a way"
            return Plan([c0], reason=why, looks_at=oid)
        return none

    def _opens_a_way(
        self: WuLevihnPlanner, call: Call, o: KnownObstacle, start: tuple[int, int]
    ) -> float | None:
        """The grid cost from the robot to the goal with ``o`` taken out, or None when
        the goal stays out of reach (or its disc meets a wall or another obstacle)."""
        gw, index = self.gw, call.index
        io = index.obstacle_index(o.id)
        if not index.disc_free(call.q_goal.x, call.q_goal.y, exclude=io):
            return None
        key = OBST + o.id
        saved = gw.grid.remove(key)
        try:
            goal = attach(gw.grid, *call.q_goal.xy, index.segment_clear)
            if goal is None:
                return None
            field = gw.search.cost_field(gw.grid.occ, start, math.inf)
            c = float(field[goal[1], goal[0]])
        finally:
            gw.grid.restore(key, saved)
        return c if math.isfinite(c) else None

    def _look_pose(
        self: WuLevihnPlanner,
        field: np.ndarray,
        pts: np.ndarray,
        sensor: SensorSpec,
        res: float,
    ) -> tuple[int, int, float] | None:
        """The reachable cell (finite ``field``) and heading whose cone holds the most of
        ``pts`` (centring their hull), the cheapest within :data:`COVER_SHARE` of the
        best; None when no reachable pose holds any."""
        f = self.gw.frame
        ix0, iy0, ix1, iy1 = f.cell_window(
            float(pts[:, 0].min()) - sensor.max_range,
            float(pts[:, 1].min()) - sensor.max_range,
            float(pts[:, 0].max()) + sensor.max_range,
            float(pts[:, 1].max()) + sensor.max_range,
        )
        sub = field[iy0:iy1, ix0:ix1]
        iy, ix = np.nonzero(np.isfinite(sub) & (self.gw.grid.occ[iy0:iy1, ix0:ix1] == 0))
        if ix.size == 0:
            return None
        ix, iy = ix + ix0, iy + iy0
        px = np.ascontiguousarray(f.xmin + (ix + 0.5) * f.resolution)
        py = np.ascontiguousarray(f.ymin + (iy + 0.5) * f.resolution)
        scored = pts[:: max(1, pts.shape[0] // _SCORED)]
        target = look_target(scored, res)
        yaw = centring_yaw_many(px, py, np.ascontiguousarray(target))
        counts = cone_counts(px, py, yaw, scored, sensor)
        best = int(counts.max())
        if best == 0:
            return None
        good = np.flatnonzero(counts >= COVER_SHARE * best)
        costs = field[iy[good], ix[good]]
        j = int(good[int(np.argmin(costs))])
        return int(ix[j]), int(iy[j]), float(yaw[j])
