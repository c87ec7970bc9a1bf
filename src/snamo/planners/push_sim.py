"""The push simulation of Algorithm 1 (is-step-success, not-in-taboo, over-the-goal),
unit step by unit step in vectorised batches, for :class:`~snamo.planners.wu_levihn.
WuLevihnPlanner` (a mixin: the planner's ``config``, ``robot``, ``gw``, caches).

A step succeeds when the obstacle's swept footprint (:mod:`snamo.world.sweep`, the
executor's rule) and the robot's swept disc miss every other known entity and stay in
bounds. With ``incremental``, checks come from the step cache while valid. The loop
over an action's steps (:meth:`PushSimulation.run_push`) runs the planner's loop body
only on the steps a vectorised pre-pass cannot prove it would skip. Also robust
planning's push risk and margin terms, the ``c3`` search with the path cache, and the
look before a push into a taboo zone (:mod:`snamo.planners.lookahead`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
import shapely
from shapely.geometry import Polygon

from snamo.geometry import CONTACT_TOL, Pose
from snamo.grid.search import GridPath, WindowMin
from snamo.planners.call import Call
from snamo.planners.lookahead import needs_look
from snamo.planners.plan import Action
from snamo.planners.robust import MARGIN_PENALTY, NoiseModel, PushRisk, margin_kept, push_risk
from snamo.planners.social import Observation, compute_c0_c1
from snamo.world.knowledge import KnownObstacle
from snamo.world.sweep import swept_hulls

if TYPE_CHECKING:
    from snamo.planners.config import PlannerConfig, RobotModel
    from snamo.planners.context import GridWorld
    from snamo.planners.fields import LazyGoalField
    from snamo.planners.step_cache import PathCache, StepCache

CHUNK = 16  # push steps checked per vectorised batch

#: What the loop body of a push simulation says after a step (:meth:`PushSimulation.
#: run_push`): stop the simulation, or skip to the next step.
STOP, SKIP = 0, 1

#: Margin of the vectorised pre-pass over a batch of push steps (metres): a step
#: within it of a bound goes through the exact loop body, which decides.
_MARGIN = 1e-7


class PushStep(NamedTuple):
    """One simulated unit step of an action (Algorithm 1, l.10-12)."""

    dist: float  # push length so far (metres)
    ok: bool  # is-step-success: the step (and every one before it) succeeds
    over_goal: bool  # the step's sweep, inflated by r, passes over the goal
    not_taboo: bool  # not-in-taboo of the footprint after the step
    social: float  # social_weight x placement cost of that footprint (0 when off)
    #: robust: the fraction of the drift margin the push to here keeps, end and sweep
    #: (:func:`~snamo.planners.robust.margin_kept`; 1.0 without a push model)
    kept: float = 1.0


class PushBatch(NamedTuple):
    """Consecutive unit steps of an action, as arrays (the fields of :class:`PushStep`)."""

    dist: np.ndarray
    ok: np.ndarray
    over_goal: np.ndarray
    not_taboo: np.ndarray
    social: np.ndarray
    kept: np.ndarray


class PushSimulation:
    """The push simulation's methods of the planner (see the module doc)."""

    config: PlannerConfig
    robot: RobotModel
    gw: GridWorld
    step_cache: StepCache | None
    nested_step_cache: StepCache | None
    path_cache: PathCache | None
    _max_push: float
    #: The push model pushes are executed with (``robust``; None: exact pushes).
    push_model: NoiseModel | None
    _risks: dict[str, tuple[tuple[str | None, float], Polygon, PushRisk | None]]
    _margin_k: float

    def push_risk(self, call: Call, oid: str) -> PushRisk | None:
        """With ``robust``, what the push model says of pushing ``oid`` (None: exact
        pushes; :mod:`snamo.planners.robust`), kept for the call."""
        if not self.config.robust or self.push_model is None:
            return None
        o = call.knowledge.obstacles[oid]
        key = (o.cls, self._margin_k)
        kept = self._risks.get(oid)
        if kept is not None and kept[0] == key and kept[1] is o.polygon:
            return kept[2]
        cfg = self.config
        risk = push_risk(
            self.push_model, o.cls, o.polygon, self.robot.radius, cfg.manip_clearance,
            cfg.push_cost, self._margin_k,
        )  # fmt: skip
        self._risks[oid] = (key, o.polygon, risk)
        return risk

    def _robust_on(self) -> bool:
        """Robust planning is on for this call: ``robust``, a push model, social placement."""
        cfg = self.config
        return cfg.robust and self.push_model is not None and cfg.social_placement

    def margin_terms(self, prisk: PushRisk | None, kept: float) -> tuple[float, float | None]:
        """Robust planning's margin ladder, in one search: a placement keeping the
        fraction ``kept`` of the drift margin (:func:`~snamo.planners.robust.margin_kept`:
        1, 1/2, 1/4 or 0 of ``robust_k`` sigma, end and sweep) pays ``MARGIN_PENALTY x
        (1 - kept)``, so that every plan keeping a larger margin ranks before any
        keeping a smaller one and a goal is never lost for a margin (docs/design.md,
        robust planning). (penalty, the margin kept in sigma; None: not robust)."""
        if not self._robust_on():
            return 0.0, None
        if prisk is None:  # this obstacle's pushes do not drift: the margin is 0 m
            return 0.0, self.config.robust_k
        return MARGIN_PENALTY * (1.0 - kept), self.config.robust_k * kept

    def _unobserved(
        self, call: Call, o: KnownObstacle, act: Action, dx: float, dy: float
    ) -> np.ndarray | None:
        """Social placement: is moving ``o`` by (dx, dy) a push into a taboo zone over
        space the robot will not have observed when ``o`` enters the zone
        (:func:`~snamo.planners.lookahead.needs_look`: the poses where it senses along the
        push from ``q_manip`` before that count)? The unobserved points, or None."""
        if not self.config.social_placement:
            return None
        q = act.q_manip
        k, sensor, res = call.knowledge, self.robot.geometric, self.gw.frame.resolution
        pose, step = (q.x, q.y, q.yaw), k.sense_step or act.step
        sweep = self.config.robust and self.push_model is not None  # robust: the sweep too
        return needs_look(k, call.taboo, sensor, o.polygon, dx, dy, res, pose, step, sweep)

    def _look_at(
        self, call: Call, act: Action, target: np.ndarray, max_cost: float
    ) -> Observation | None:
        """The cheapest ``c0`` + ``c1`` through a configuration from which the geometric
        cone holds the polygon ``target`` whole (``compute-c0-c1`` with that sensor);
        the grid must hold the obstacle where it is."""
        assert self.robot.geometric is not None and call.robot_field is not None
        gw, q = self.gw, act.q_manip
        return compute_c0_c1(
            gw.grid, gw.search, target, self.robot.geometric, call.q_r.xy, q.xy, q.yaw,
            call.robot_field, max_cost, call.index.segment_clear,
        )  # fmt: skip

    def push_steps(
        self,
        call: Call,
        io: int,
        shrunk_v: np.ndarray,
        act: Action,
        reach: WindowMin,
        footprint: Polygon,
    ) -> Iterator[PushStep]:
        """The unit steps of :meth:`push_batches`, one :class:`PushStep` at a time."""
        for b in self.push_batches(call, io, shrunk_v, act, reach, footprint):
            for j in range(len(b.dist)):
                yield PushStep(
                    float(b.dist[j]), bool(b.ok[j]), bool(b.over_goal[j]),
                    bool(b.not_taboo[j]), float(b.social[j]), float(b.kept[j]),
                )  # fmt: skip

    def step_cache_of(self, call: Call) -> StepCache | None:
        """The step cache of ``call``: the planner's, or for a nested call (a many-move
        plan's later moves, ``call.nested``) the nested calls' own, which the nested
        call synchronised to its world (:func:`snamo.planners.many_moves.after_first_move`)."""
        return self.step_cache if not call.nested else self.nested_step_cache

    def push_batches(
        self,
        call: Call,
        io: int,
        shrunk_v: np.ndarray,
        act: Action,
        reach: WindowMin,
        footprint: Polygon,
    ) -> Iterator[PushBatch]:
        """The unit steps of one action, checked in vectorised batches of :data:`CHUNK`.

        Yields a :class:`PushBatch` for k = 1, 2, ... up to the longest push that
        can end a plan: the last step whose ``q_sim`` has a finite ``reach`` (the
        shared goal field's lower bound: no ``c3`` starts where it is infinite, so
        longer pushes cannot give a plan; an action with none yields nothing).
        Stops early when the time budget runs out. Callers stop at the first
        failure. With a social layer, each step carries the weighted placement
        cost of ``footprint`` (the obstacle's known polygon) after it. With
        ``incremental``, the checks come from the step cache when still valid.
        """
        ux, uy = act.direction
        step, q_m = act.step, act.q_manip
        r, gx, gy = self.robot.radius, call.q_goal.x, call.q_goal.y
        cache = self.step_cache_of(call)
        risk = self.push_risk(call, act.obstacle_id) if self.config.social_placement else None
        ckey = (act.obstacle_id, act.mode, act.edge)
        if cache is not None:  # the same shared field (kept exact): the same last step
            k_max = cache.last_step(ckey, reach, q_m.xy, act.direction, step)
            if k_max is None:
                k_max = self._last_useful_step(reach, q_m, ux * step, uy * step)
                cache.set_last_step(ckey, reach, q_m.xy, act.direction, step, k_max)
        else:
            k_max = self._last_useful_step(reach, q_m, ux * step, uy * step)
        kept = cache.get(ckey, footprint, q_m.xy, act.direction) if cache is not None else None
        k = 0
        while k < k_max and not call.out_of_time():
            ks = np.arange(k + 1, min(k + CHUNK, k_max) + 1, dtype=np.float64)
            last = int(ks[-1])
            if kept is not None and kept.k >= last:
                ok, over_goal, not_taboo = (
                    a[k:last] for a in (kept.ok, kept.over_goal, kept.not_taboo)
                )
                cache.reused += 1  # type: ignore[union-attr]
            else:
                ok, over_goal, not_taboo = self._check_steps(
                    call, io, shrunk_v, ks, ux * step, uy * step, q_m, gx, gy, r
                )
                if cache is not None:
                    cache.checked += 1
                    box = self._steps_box(shrunk_v, q_m, ux * step * last, uy * step * last, r)
                    cache.store(
                        ckey, footprint, q_m.xy, act.direction, k + 1, ok, over_goal,
                        not_taboo, box,
                    )  # fmt: skip
                    kept = cache.get(ckey, footprint, q_m.xy, act.direction)
            if call.social is not None:
                offsets = ks[:, None] * np.array([ux * step, uy * step])
                social = self.config.social_weight * call.social.placement_cost_translated(
                    footprint, offsets
                )
            else:
                social = np.zeros(len(ks))
            if risk is not None:  # robust: the margin kept, at the end and along the sweep
                offsets = ks[:, None] * np.array([ux * step, uy * step])
                kept_m = margin_kept(call.taboo.tree, shrunk_v, offsets, risk.margin(ks * step))
            else:
                kept_m = np.ones(len(ks))
            yield PushBatch(
                ks * step, ok, over_goal, not_taboo, np.asarray(social, dtype=float), kept_m
            )
            k = last

    def run_push(
        self,
        call: Call,
        act: Action,
        leg_cost: float,
        goal: LazyGoalField,
        prisk: PushRisk | None,
        batches: Iterator[PushBatch],
        body: Callable[[PushStep], int],
        prefetch: Callable[[np.ndarray, np.ndarray], None] | None = None,
    ) -> None:
        """The push simulation of one action: the loop body ``body`` (Algorithm 1,
        l.9-19; :data:`STOP` or :data:`SKIP`) over the steps of ``batches`` that can
        matter, in order, until it stops or a step fails or passes ``C_est``.

        ``leg_cost`` is the cost up to ``q_manip`` (``c0`` + ``c1``) and ``goal`` the
        action's goal fields. Each batch gets a vectorised pre-pass with a margin: the
        steps it proves the body would skip are counted, not run; the pass is redone
        after a step that changed ``p_opt`` or the obstacle's own goal field.
        ``prefetch`` (optional) is told, before the body runs on them, the push lengths
        and ``over_goal`` flags of the steps the pass keeps (the body's pure per-step
        checks can then be made for them at once; it changes no answer).
        """
        cfg, frame = self.config, self.gw.frame
        ux, uy = act.direction
        q_m = act.q_manip
        gx, gy = call.q_goal.x, call.q_goal.y
        for b in batches:
            n, j0 = len(b.dist), 0
            while j0 < n:
                # Which steps of the batch can matter, in one vectorised pass with a
                # margin (the exact loop body decides for every step that may): the
                # others are skipped exactly as the body would skip them.
                p_cost, own_before = call.p_opt.cost, goal._own
                dist = b.dist[j0:]
                sx = q_m.x + ux * dist
                sy = q_m.y + uy * dist
                e = np.hypot(sx - gx, sy - gy)
                base = leg_cost + cfg.push_cost * dist
                c_est = base + e
                halt = ~b.ok[j0:]
                maybe = np.zeros(n - j0, dtype=bool)
                if cfg.cost_bound:
                    halt |= c_est > p_cost + _MARGIN
                    maybe |= np.abs(c_est - p_cost) <= _MARGIN
                s_ = int(np.argmax(halt)) if halt.any() else n - j0
                keep = np.ones(s_, dtype=bool)
                if cfg.social_placement:
                    keep &= b.not_taboo[j0 : j0 + s_]
                so_far = base[:s_] + b.social[j0 : j0 + s_]
                if prisk is not None:
                    so_far = so_far + prisk.expected_extra(dist[:s_])
                    if self._robust_on():
                        so_far = so_far + MARGIN_PENALTY * (1.0 - b.kept[j0 : j0 + s_])
                if cfg.cost_bound:
                    keep &= so_far + e[:s_] <= p_cost + _MARGIN
                if keep.any():
                    cells = frame.worlds_to_cells(np.stack([sx[:s_], sy[:s_]], axis=1))
                    for f, slack in ((goal.shared, goal.shared_slack), (own_before, 0.0)):
                        if f is None:
                            continue
                        lb = np.asarray(f.lower[cells[:, 1], cells[:, 0]], dtype=np.float64)
                        keep &= np.isfinite(lb)
                        if cfg.cost_bound:
                            keep &= so_far + lb - slack <= p_cost + _MARGIN
                keep |= maybe[:s_]
                if prefetch is not None and keep.any():
                    idx = j0 + np.flatnonzero(keep)
                    prefetch(b.dist[idx], b.over_goal[idx])
                restart = False
                # the exact loop body over the steps that may matter, in order
                done_upto = j0
                for jj in np.flatnonzero(keep).tolist():
                    j = j0 + jj
                    call.stats.steps_simulated += j - done_upto  # skipped: passed C_est, ok
                    st = PushStep(
                        float(b.dist[j]), bool(b.ok[j]), bool(b.over_goal[j]),
                        bool(b.not_taboo[j]), float(b.social[j]), float(b.kept[j]),
                    )  # fmt: skip
                    done_upto = j + 1
                    if body(st) == STOP:
                        return
                    if call.p_opt.cost != p_cost or goal._own is not own_before:
                        restart = True  # the bounds changed: redo the pass after j
                        break
                if restart:
                    j0 = done_upto
                    continue
                call.stats.steps_simulated += j0 + s_ - done_upto
                if s_ < n - j0:
                    return  # the body stops at step j0 + s_ (C_est or a failed step)
                j0 = n

    def _c3_search(
        self, call: Call, o: KnownObstacle, dx: float, dy: float, heuristic: np.ndarray | None
    ) -> Callable[[tuple[int, int], tuple[int, int], float], GridPath] | None:
        """The c3 grid search with ``o`` moved by (dx, dy), answered from the path cache
        when it holds one still valid (``incremental``; not in nested calls)."""
        cache = self.path_cache
        if cache is None or call.nested:
            return None
        gw = self.gw

        def search(a: tuple[int, int], b: tuple[int, int], max_cost: float) -> GridPath:
            key = (o.id, dx, dy, a, b)
            occ, res = gw.grid.occ, gw.frame.resolution
            kept = cache.get(key, o.polygon, occ, res, max_cost)  # type: ignore[union-attr]
            if kept is not None:
                return kept
            path = gw.search.astar(occ, a, b, heuristic, max_cost=max_cost)
            cache.put(key, o.polygon, path, max_cost)  # type: ignore[union-attr]
            return path

        return search

    @staticmethod
    def _steps_box(
        shrunk_v: np.ndarray, q_m: Pose, dx: float, dy: float, r: float
    ) -> tuple[float, float, float, float]:
        """Bounding box of everything the checks of steps up to a shift (dx, dy) test:
        the obstacle from where it is to there, and the robot's disc (radius r)."""
        xs = np.concatenate([shrunk_v[:, 0], shrunk_v[:, 0] + dx])
        ys = np.concatenate([shrunk_v[:, 1], shrunk_v[:, 1] + dy])
        m = 1e-6
        return (
            min(float(xs.min()), q_m.x + min(dx, 0.0) - r) - m,
            min(float(ys.min()), q_m.y + min(dy, 0.0) - r) - m,
            max(float(xs.max()), q_m.x + max(dx, 0.0) + r) + m,
            max(float(ys.max()), q_m.y + max(dy, 0.0) + r) + m,
        )

    def _last_useful_step(self, reach: WindowMin, q_m: Pose, sx: float, sy: float) -> int:
        """The largest k (up to the longest push) whose ``q_sim`` cell has a finite
        ``reach``, or 0: a cheap proof that longer pushes cannot end a plan."""
        k_max = max(1, int(self._max_push / math.hypot(sx, sy)))
        ks = np.arange(1, k_max + 1, dtype=np.float64)
        pts = np.stack([q_m.x + ks * sx, q_m.y + ks * sy], axis=1)
        cells = self.gw.frame.worlds_to_cells(pts)
        finite = np.flatnonzero(np.isfinite(reach[cells[:, 1], cells[:, 0]]))
        return int(finite[-1]) + 1 if finite.size else 0

    @staticmethod
    def _goal_hit(moved: np.ndarray, gx: float, gy: float, r: float) -> bool:
        """Would the moved obstacle overlap the robot disc at the goal?"""
        from snamo.grid.kernels.polygon import points_polygon_distance

        d = points_polygon_distance(np.array([gx]), np.array([gy]), moved)
        return bool(d[0] < r - CONTACT_TOL)

    def _check_steps(
        self,
        call: Call,
        io: int,
        shrunk_v: np.ndarray,
        ks: np.ndarray,
        sx: float,
        sy: float,
        q_m: Pose,
        gx: float,
        gy: float,
        r: float,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Vectorised step checks for steps ``ks`` (Algorithm 1, is-step-success).

        A step succeeds when the obstacle's swept footprint
        (:func:`~snamo.world.sweep.swept_hulls`, the executor's rule) and the robot's
        swept disc miss every other known entity (exact polygons, contact tolerance),
        and both stay inside the bounds.
        Also returns, per step, whether the step's sweep inflated by ``r`` passes
        over the goal, and ``not-in-taboo`` of the footprint after it (the plain rule:
        robust planning's margins are :func:`~snamo.planners.robust.margin_kept`'s).
        """
        index = call.index
        n = len(ks)
        prev = (ks - 1.0)[:, None, None] * np.array([sx, sy])
        cur = ks[:, None, None] * np.array([sx, sy])
        after = shrunk_v[None, :, :] + cur
        hulls = swept_hulls(shrunk_v, prev[:, 0, :], cur[:, 0, :])  # the executor's rule
        ok = np.ones(n, dtype=bool)
        hits = index.tree.query(hulls, predicate="intersects")
        bad = hits[0][hits[1] != io]
        ok[bad] = False
        robot_a = np.array([q_m.x, q_m.y]) + prev[:, 0, :]
        robot_b = np.array([q_m.x, q_m.y]) + cur[:, 0, :]
        segs = shapely.linestrings(np.stack([robot_a, robot_b], axis=1))
        hits = index.tree.query(segs, predicate="dwithin", distance=r - CONTACT_TOL)
        bad = hits[0][hits[1] != io]
        ok[bad] = False
        xmin, ymin, xmax, ymax = index.bounds
        inside = (
            (after[:, :, 0].min(axis=1) >= xmin)
            & (after[:, :, 0].max(axis=1) <= xmax)
            & (after[:, :, 1].min(axis=1) >= ymin)
            & (after[:, :, 1].max(axis=1) <= ymax)
            & (robot_b[:, 0] >= xmin)
            & (robot_b[:, 0] <= xmax)
            & (robot_b[:, 1] >= ymin)
            & (robot_b[:, 1] <= ymax)
        )
        ok &= inside
        # Once a step fails, every later step fails (the push stops there).
        ok = np.logical_and.accumulate(ok)
        over_goal = shapely.dwithin(hulls, shapely.points(gx, gy), r)
        not_taboo = call.taboo.not_in_taboo(shapely.polygons(after))
        return ok, np.asarray(over_goal, dtype=bool), not_taboo
