"""The S-NAMO planner: Wu & Levihn's NAMO for unknown worlds, with the paper's
social movability evaluation and social placement choice (paper, Algorithm 1;
notes, sections 3-7).

``make_plan`` first plans a transit path avoiding every obstacle, then iterates
over candidate obstacles in Levihn 2014 order, calling
``make_plan_for_obstacle`` while a candidate's lower bound can still beat the
best plan. Only one obstacle is moved per plan (class L1); the two-move
extension lives in :mod:`snamo.planners.many_moves`, the cost fields and legs in
:mod:`snamo.planners.fields`. The planner's other parts are mixins, each a concept of
its own: the push simulation's step checks and step loop
(:mod:`snamo.planners.push_sim`), list E's keys (:mod:`snamo.planners.list_e`), a
call's set-up (:mod:`snamo.planners.call_setup`); beyond the paper, the look before
a push into a taboo zone
(:mod:`snamo.planners.lookahead`), a box left in a zone first
(:mod:`snamo.planners.obligation`) and, with no plan, a look at what could open a
way (:mod:`snamo.planners.stuck_look`).
"""

from __future__ import annotations

import heapq
import math
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely
from shapely.geometry import Polygon

from snamo.geometry import Pose
from snamo.grid.search import inf_field
from snamo.planners.actions import affordable_actions, ccw_vertices
from snamo.planners.call import Call
from snamo.planners.call_setup import CallSetup
from snamo.planners.config import PlannerConfig, RobotModel
from snamo.planners.context import OBST, GridWorld
from snamo.planners.fields import (
    FieldCache,
    LazyGoalField,
    Leg,
    shared_goal_field,
)
from snamo.planners.list_e import ListE
from snamo.planners.lookahead import look_target
from snamo.planners.obligation import first_obligation
from snamo.planners.opening import OpeningCheck
from snamo.planners.plan import Action, Kind, Plan
from snamo.planners.push_sim import CHUNK, SKIP, STOP, PushSimulation, PushStep
from snamo.planners.robust import NoiseModel
from snamo.planners.social import compute_c0_c1, get_last_look_q, keeps_clear
from snamo.planners.step_cache import PathCache, StepCache
from snamo.planners.stuck_look import StuckLook
from snamo.planners.transit import (
    attach,
    attach_offset,
    straight,
    transit,
    transit_from_field,
)
from snamo.world.knowledge import Knowledge, KnownObstacle, Movability
from snamo.world.sweep import shrunk_vertices
from snamo.world.world import TabooZone

if TYPE_CHECKING:
    from snamo.social import SocialCostLayer

#: What the planner calls when no one-move plan exists (the two-move extension).
Fallback = Callable[["WuLevihnPlanner", Call], None]

__all__ = ["CHUNK", "WuLevihnPlanner", "affordable_actions", "ccw_vertices"]


class WuLevihnPlanner(CallSetup, ListE, PushSimulation, StuckLook):
    """One planner, switchable parts (see :class:`~snamo.planners.config.PlannerConfig`)."""

    #: People-aware action evaluation (issue 22, ``human_actions``): set by
    #: :class:`~snamo.planners.people.PeopleAware` for a call with people seen,
    #: ``(ax, ay, bx, by, verts, dx, dy) -> extra cost`` of a push leg from a to b moving
    #: the obstacle ``verts`` by (dx, dy) (inf: not allowed); None: people are not seen.
    people_term: Callable[..., float] | None = None
    #: The robot goes on with a plan's next move while it stays valid (sim.planning.go_on):
    #: set with the select-connect fallback (``max_moves`` 0), whose plans commit to moves.
    keeps_follow_up = False

    def __init__(
        self,
        config: PlannerConfig,
        robot: RobotModel,
        bounds: tuple[float, float, float, float],
        resolution: float,
        fallback: Fallback | None = None,
        clock: Callable[[], float] = time.perf_counter,
        social_settings: dict[str, Any] | None = None,
    ) -> None:
        """``fallback`` is called when no one-move plan exists (the two-move
        extension plugs in here); ``clock`` measures the time budget (injectable);
        ``social_settings`` are the social cost layer's (``SocialCostParams``)."""
        self.config = config
        self.robot = robot
        self.resolution = resolution
        self.gw = GridWorld(bounds, resolution, robot.radius)
        xmin, ymin, xmax, ymax = bounds
        self._max_push = config.max_push or math.hypot(xmax - xmin, ymax - ymin)
        self.fallback = fallback
        self.clock = clock
        self._social_settings = social_settings or {}
        self._social: SocialCostLayer | None = None
        self._auto_taboo: tuple[TabooZone, ...] = ()
        #: Goal fields and push step checks kept across calls (None: from scratch).
        self.field_cache: FieldCache | None = FieldCache() if config.incremental else None
        self.step_cache: StepCache | None = StepCache() if config.incremental else None
        #: The nested calls' step checks (many-move plans: the world with a first move
        #: made), kept from one nested call to the next while nothing near them moved.
        self.nested_step_cache: StepCache | None = StepCache() if config.incremental else None
        self.path_cache: PathCache | None = PathCache() if config.incremental else None
        self._action_memo: dict[tuple[str, bool], tuple[Polygon, list[Action]]] = {}
        #: The current call's expansion limit (``expansion_budget``; nested calls too).
        self._expansion_limit: int | None = None
        #: ``robust``: the push model pushes are executed with (:meth:`use_push_model`).
        self.push_model: NoiseModel | None = None
        self._risks = {}
        #: The drift margin (standard deviations) of the current call (robust).
        self._margin_k = config.robust_k

    def use_push_model(self, model: NoiseModel | None) -> None:
        """Plan for pushes executed under ``model`` (already scaled by ``--push-noise``;
        None: exact pushes). Only ``robust`` planners read it."""
        if model is self.push_model:
            return
        self.push_model = model
        self._risks.clear()
        if self.step_cache is not None:  # the taboo checks' margins may change
            self.step_cache = StepCache()
            self.nested_step_cache = StepCache()

    @property
    def name(self) -> str:
        return self.config.name

    # -- policy -----------------------------------------------------------------------
    def movability(self, k: Knowledge, o: KnownObstacle) -> Movability:
        return k.movability(o, self.config.social_movability)

    def is_candidate(self, k: Knowledge, o: KnownObstacle) -> bool:
        """Movable, or unknown under social movability; never unmovable or blacklisted."""
        return self.movability(k, o) in (Movability.MOVABLE, Movability.UNKNOWN)

    # -- make-plan ----------------------------------------------------------------------
    def make_plan(self, knowledge: Knowledge, q_r: Pose, q_goal: Pose) -> Plan:
        """Best plan from ``q_r`` to ``q_goal`` in ``knowledge`` (notes, section 3).

        ``p_opt`` starts as the transit plan avoiding all obstacles; candidates
        are popped from list ``E`` (sorted admissible lower bounds) while its head
        is below ``cost(p_opt)``. Levihn 2014's list ``M`` is not kept: see
        docs/design.md. When no one-move plan exists, the fallback (the many-move
        extension, ``max_moves != 1``) searches plans moving several obstacles.
        """
        cfg = self.config
        search = self.gw.search
        work = cfg.expansion_budget
        call, t0, calls0, exp0 = self._open_call(knowledge, q_r, q_goal)
        self._plan_call(call, knowledge, q_goal, work)
        plan = call.p_opt
        if plan.margin_k is not None and plan.margin_k < cfg.robust_k:
            kept, k = plan.margin_k, cfg.robust_k
            plan.reason += f" (drift margin {kept:g} sigma: no plan keeps {k:g})"
        call.timed_out = call.timed_out or search.timed_out
        call.out_of_time()  # a call that went over for any reason says so
        plan.timed_out = call.timed_out
        if call.timed_out:
            what = "time" if work is None else "expansion"
            plan.reason += f" ({what} budget exhausted: best plan so far)"
        plan.push_cost_factor = cfg.push_cost
        return self._close_call(call, plan, t0, calls0, exp0)

    def _open_call(
        self, knowledge: Knowledge, q_r: Pose, q_goal: Pose
    ) -> tuple[Call, float, int, int]:
        """Start a plan call under the planner's budget: seconds, or search work when
        ``expansion_budget`` is set (then no clock). Returns the call, its start time and
        the search's call and expansion counters before it (for :meth:`_close_call`)."""
        t0 = self.clock()
        cfg, search = self.config, self.gw.search
        calls0, exp0 = search.calls, search.expansions
        work = cfg.expansion_budget
        self._expansion_limit = None if work is None else exp0 + work
        deadline = t0 + cfg.time_budget_s if work is None else math.inf
        return self._new_call(knowledge, q_r, q_goal, deadline), t0, calls0, exp0

    def _close_call(self, call: Call, plan: Plan, t0: float, calls0: int, exp0: int) -> Plan:
        """``plan`` with the call's statistics: searches, expansions and time since ``t0``."""
        search = self.gw.search
        s = call.stats
        s.astar_calls = search.calls - calls0
        s.expansions = search.expansions - exp0
        s.planning_time_s = self.clock() - t0
        plan.stats = s
        return plan

    def _plan_call(self, call: Call, knowledge: Knowledge, q_goal: Pose, work: int | None) -> None:
        """One planning call's search (the obligation, one move, the fallback)."""
        cfg, search = self.config, self.gw.search
        if self.step_cache is not None:
            zones = knowledge.taboo_zones + self._auto_taboo
            self.step_cache.sync(knowledge, q_goal.xy, zones)
        if self.path_cache is not None:
            self.path_cache.start(self.gw.epoch, self.gw.freed_epoch, self.gw.freed)
        # Every grid search checks the deadline in bounded slices (snamo.grid.search).
        search.clock = self.clock
        search.deadline = None if work is not None else call.deadline
        search.expansion_limit = self._expansion_limit
        try:
            duty = first_obligation(self, call)  # a box left in a taboo zone comes first
            if duty is not None:
                call.p_opt = duty
            else:
                self._plan_in(call)
            if (
                self.fallback is not None
                and cfg.allow_moves
                and not call.p_opt.found
                and not call.out_of_time()
            ):
                self.fallback(self, call)
        finally:
            search.deadline = None
            search.expansion_limit = None

    def _plan_in(self, call: Call) -> None:
        """The transit plan, then the iteration over obstacles (one move per plan)."""
        cfg, index, gw = self.config, call.index, self.gw
        q_r, q_goal = call.q_r, call.q_goal
        if call.out_of_time():  # the grid or the social layer took the whole budget
            return
        if index.n_walls and not self._goal_clear_of_walls(index, q_goal):
            call.p_opt = Plan(reason="goal overlaps a wall")
            return
        limit = math.inf
        if cfg.allow_moves:
            # One Dijkstra from q_r: the cost of every c1 of this call, and an
            # exact heuristic to materialise any of them (notes, section 4).
            call.start_cell = attach(gw.grid, *q_r.xy, index.segment_clear)
            if call.start_cell is not None:
                limit = self._robot_field_limit(call)
                call.robot_field = gw.search.cost_field(gw.grid.occ, call.start_cell, limit)
                call.start_offset = attach_offset(gw.grid, call.start_cell, *q_r.xy)
            else:
                call.robot_field = inf_field(gw.frame.shape)
        if index.disc_free(q_goal.x, q_goal.y):
            if call.start_cell is not None:
                c = transit_from_field(
                    gw.grid, gw.search, call.robot_field, q_r.xy, call.start_cell,
                    q_goal.xy, Kind.TRANSIT, q_goal.yaw, index.segment_clear,
                )  # fmt: skip
            elif cfg.allow_moves:
                c = None
            else:
                c = transit(
                    gw.grid, gw.search, q_r.xy, q_goal.xy, Kind.TRANSIT, q_goal.yaw,
                    clear=index.segment_clear,
                )  # fmt: skip
            if c is not None:
                call.p_opt = Plan([c], reason="transit-only")
        if cfg.allow_moves:
            if call.start_cell is not None and limit < call.ceiling and not call.p_opt.found:
                # The limit stands for a transit plan that did not come (the goal's
                # disc is not free, or its segment not clear): the whole field (up to
                # a nested call's ceiling).
                call.robot_field = gw.search.cost_field(gw.grid.occ, call.start_cell, call.ceiling)
            self._iterate_obstacles(call)

    def _iterate_obstacles(self, call: Call) -> None:
        """Levihn 2014 iteration over candidates, list E (notes, section 3).

        Candidates are popped in increasing order of an admissible lower bound;
        the iteration stops when the head's bound reaches ``cost(p_opt)``.
        """
        k, cfg = call.knowledge, self.config
        candidates = [
            o for o in k.obstacles.values() if o.id not in call.exclude and self.is_candidate(k, o)
        ]
        call.candidate_keys = tuple(OBST + o.id for o in candidates)
        keys = [self._lower_bound(call, o) for o in candidates]
        if cfg.obstacle_ordering and candidates:
            fields = self._field_bounds(call, candidates)
            keys = [max(a, b) for a, b in zip(keys, fields, strict=True)]
        E = [(key, i, o.id) for i, (key, o) in enumerate(zip(keys, candidates, strict=True))]
        heapq.heapify(E)
        refined: set[str] = set()
        while E:
            if call.out_of_time():
                return
            bound, order, oid = E[0]
            if cfg.obstacle_ordering and bound >= min(call.p_opt.cost, call.ceiling):
                return  # no remaining candidate can beat p_opt (or a nested call's ceiling)
            if cfg.obstacle_ordering and oid not in refined:
                # A tighter key from o's own kept goal field: back into E if it grew.
                refined.add(oid)
                own = self._own_bound(call, k.obstacles[oid])
                if own is not None and own > bound:
                    heapq.heapreplace(E, (own, order, oid))
                    continue
            heapq.heappop(E)
            p = self.make_plan_for_obstacle(call, k.obstacles[oid])
            call.stats.obstacles_evaluated += 1
            if p.found and p.cost < call.p_opt.cost:
                call.p_opt = p

    def _actions(self, o: KnownObstacle, allow_pull: bool) -> list[Action]:
        """:func:`affordable_actions` of ``o``, kept while its known polygon is the same
        object (the planner asks for them several times per call, and across calls)."""
        key = (o.id, allow_pull)
        kept = self._action_memo.get(key)
        if kept is not None and kept[0] is o.polygon:
            return kept[1]
        cfg = self.config
        acts = affordable_actions(
            o, self.robot.radius, cfg.manip_clearance, cfg.push_step, allow_pull
        )
        if len(self._action_memo) > 4096:
            self._action_memo.clear()
        self._action_memo[key] = (o.polygon, acts)
        return acts

    def make_plan_for_obstacle(self, call: Call, o: KnownObstacle) -> Plan:
        """Best plan moving ``o`` (paper, Algorithm 1, make-plan-for-obstacle).

        For each affordable action: ``c1`` (its cost from the call's field from
        ``q_r``; with ``c0`` first when ``o`` is unknown), then unit steps simulated
        while ``C_est <= cost(p_opt)`` and the step succeeds; each placement that
        passes ``check-new-opening`` and ``not-in-taboo`` gets a ``c3`` search.
        Updates ``call.p_opt``.
        """
        cfg, gw, r = self.config, self.gw, self.robot.radius
        index = call.index
        io = index.obstacle_index(o.id)
        p_best = Plan(reason=f"no plan moving {o.id}")
        # The goal must be reachable once o is out of the way.
        if not index.disc_free(call.q_goal.x, call.q_goal.y, exclude=io):
            return p_best
        if call.start_cell is None or call.robot_field is None:
            return p_best
        key = OBST + o.id
        shared = shared_goal_field(gw, call)
        if shared is None:
            return p_best
        goal = LazyGoalField(gw, call, key, shared)
        unknown = cfg.social_movability and o.cls is None
        allow_pull = not call.knowledge.push_only(o)
        actions = self._actions(o, allow_pull)
        verts = ccw_vertices(o.polygon)
        shrunk_v = shrunk_vertices(o.polygon)
        opening = (
            OpeningCheck(o.polygon, index.tree, io, r, call.q_goal.xy)
            if cfg.opening_filter
            else None
        )
        for act in actions:
            if call.out_of_time():
                break
            call.stats.actions_evaluated += 1
            q_m = act.q_manip
            if not index.in_bounds(q_m.x, q_m.y, 0.0) or not index.disc_free(q_m.x, q_m.y, io):
                continue
            leg = Leg.of(gw, call, act)
            if leg is None:
                continue
            if unknown:
                c1 = leg.materialise(gw, call)
                if c1 is None:
                    continue
                obs = get_last_look_q(c1, verts, self.robot.semantic)
                if obs is None:
                    obs = compute_c0_c1(
                        gw.grid,
                        gw.search,
                        verts,
                        self.robot.semantic,
                        call.q_r.xy,
                        q_m.xy,
                        q_m.yaw,
                        call.robot_field,
                        call.p_opt.cost if cfg.cost_bound else math.inf,
                        index.segment_clear,
                    )
                if obs is None:
                    continue
                leg.c0, leg.c1 = obs.c0, obs.c1
                leg.cost = obs.c0.cost + obs.c1.cost
            saved = gw.grid.mask(key)
            try:
                p_best = self._simulate(
                    call, o, act, verts, shrunk_v, opening, leg, goal, p_best, saved
                )
            finally:
                gw.grid.restore(key, saved)
        return p_best

    def _simulate(
        self,
        call: Call,
        o: KnownObstacle,
        act: Action,
        verts: np.ndarray,
        shrunk_v: np.ndarray,
        opening: OpeningCheck | None,
        leg: Leg,
        goal: LazyGoalField,
        best: Plan,
        in_place: np.ndarray,
    ) -> Plan:
        """The unit-step push simulation of one action (Algorithm 1, l.9-19): the loop
        body ``one``, run by :meth:`~snamo.planners.push_sim.PushSimulation.run_push`.

        ``in_place`` is the grid mask of ``o`` where it is: ``c1`` is planned with
        it (the grid holds ``o`` at the simulated place during each ``c3`` search).
        """
        cfg, gw, r = self.config, self.gw, self.robot.radius
        io = call.index.obstacle_index(o.id)
        ux, uy = act.direction
        q_m = act.q_manip
        gx, gy = call.q_goal.x, call.q_goal.y
        key = OBST + o.id
        frame = gw.frame
        reach = goal.shared.lower
        # robust: a push's expected cost beyond success (P(fail) x recovery), >= 0
        prisk = self.push_risk(call, o.id)

        def one(st: PushStep) -> int:
            """Step ``st`` as the paper's loop body: :data:`STOP` the simulation or go on."""
            nonlocal best
            if gw.search.timed_out:  # a search ran out of budget: no more searches
                call.timed_out = True
                return STOP
            dist = st.dist
            sx, sy = q_m.x + ux * dist, q_m.y + uy * dist
            # C_est (Algorithm 1, l.9): non-decreasing in k as push_cost >= 1. The
            # social term is >= 0 but not monotone: it only skips single steps.
            c_est = leg.cost + cfg.push_cost * dist + math.hypot(sx - gx, sy - gy)
            if cfg.cost_bound and c_est > call.p_opt.cost:
                return STOP
            if not st.ok:
                return STOP
            call.stats.steps_simulated += 1
            if cfg.social_placement and not st.not_taboo:
                return SKIP  # the push goes on: a longer push may leave the zone
            unc = 0.0 if prisk is None else float(prisk.expected_extra(dist))
            # people (issue 22): the push leg's personal-space cost; inf: its sweep
            # crosses someone's space or a walker's track (so does any longer push)
            ppl = 0.0
            if self.people_term is not None:
                ppl = self.people_term(q_m.x, q_m.y, sx, sy, verts, ux * dist, uy * dist)
                if math.isinf(ppl):
                    return STOP
            pen, kept_k = self.margin_terms(prisk, st.kept)
            so_far = leg.cost + cfg.push_cost * dist + st.social + unc + pen + ppl
            if cfg.cost_bound and so_far + math.hypot(sx - gx, sy - gy) > call.p_opt.cost:
                return SKIP
            cx, cy = frame.world_to_cell(sx, sy)
            if not goal.may_improve(cx, cy, so_far, cfg.cost_bound):
                return SKIP  # no c3 from here, or none cheap enough
            dx, dy = ux * dist, uy * dist
            moved = verts + (dx, dy)
            if opening is not None and not st.over_goal and not opening.at(moved, dx, dy):
                return SKIP
            if self._goal_hit(moved, gx, gy, r):
                return SKIP
            moved_poly = shapely.polygons(moved)
            if call.knowledge.keep_clear and not keeps_clear(call.knowledge, moved_poly):
                return SKIP  # it would strand the next goal (issue 19, keep_next_goal)
            # c3 in w with o at its new place (grid: only o's window changes).
            own = goal.own()
            if own is None:
                return SKIP
            gw.grid.set_mask(key, gw.grid.mask_for(moved))
            call.stats.c3_searches += 1

            def clear(ax: float, ay: float, bx: float, by: float, _m: Polygon = moved_poly) -> bool:
                return call.index.segment_clear(ax, ay, bx, by, io, _m)

            # The goal attaches in the grid c3 is planned in: when o at its new place
            # covers the cell it attached to without o, it re-attaches (and the field
            # to that other cell is no heuristic for it: plain A*).
            goal_cell, heuristic = own.cell, own.field
            if gw.grid.occ[goal_cell[1], goal_cell[0]] != 0:
                goal_cell, heuristic = attach(gw.grid, gx, gy, clear), None
                if goal_cell is None:
                    return SKIP
            # Only a c3 whose total beats this obstacle's best (and p_opt, with the
            # cost bound) can change anything: the search stops beyond that.
            c3_max = best.cost - so_far
            if cfg.cost_bound:
                c3_max = min(c3_max, call.p_opt.cost - so_far)
            c3 = transit(
                gw.grid,
                gw.search,
                (sx, sy),
                (gx, gy),
                Kind.TRANSIT_AFTER,
                call.q_goal.yaw,
                goal_cell=goal_cell,
                heuristic=heuristic,
                clear=clear,
                astar=self._c3_search(call, o, dx, dy, heuristic),
                max_cost=c3_max,
            )
            if c3 is None:
                return SKIP
            tx, ty = frame.cell_to_world(*goal_cell)
            if not clear(tx, ty, gx, gy):
                return SKIP  # the goal's joining segment meets o at its new place
            total = so_far + c3.cost
            if total >= best.cost:
                return SKIP
            if leg.c1 is None:
                gw.grid.set_mask(key, in_place)  # c1 with o where it is
            c1 = leg.materialise(gw, call)
            if c1 is None:
                return SKIP
            c0 = leg.c0
            missing = self._unobserved(call, o, act, dx, dy) if c0 is None else None
            if missing is not None:
                # A push into a taboo zone over space it will not have seen when the
                # obstacle enters the zone (lookahead): look first; no look, no plan.
                gw.grid.set_mask(key, in_place)
                target = look_target(missing, frame.resolution)
                bound = min(best.cost, call.p_opt.cost) if cfg.cost_bound else best.cost
                look = self._look_at(call, act, target, bound - (total - leg.cost))
                if look is None:
                    return SKIP
                c0, c1 = look.c0, look.c1
            c2 = straight(Kind.PUSH, q_m.xy, (sx, sy), cfg.push_cost, q_m.yaw)
            p = Plan(
                [c for c in (c0, c1, c2, c3) if c is not None],
                obstacle_id=o.id,
                action=act,
                push_distance=dist,
                reason=f"{act.mode} {o.id} {dist:.2f} m from its edge {act.edge}",
                social_cost=st.social,
                uncertainty_cost=unc,
                margin_cost=pen,
                margin_k=kept_k,
                people_cost=ppl,
            )
            if p.cost < best.cost:
                best = p
                if p.cost < call.p_opt.cost:
                    call.p_opt = p
            return SKIP

        def prefetch(dists: np.ndarray, over_goal: np.ndarray) -> None:
            """The opening checks of the steps the body is about to run (those whose
            sweep passes over the goal need none), in one vectorised pass."""
            assert opening is not None
            opening.prefetch(verts, ux, uy, dists[~over_goal])

        batches = self.push_batches(call, io, shrunk_v, act, reach, o.polygon)
        ahead = prefetch if opening is not None else None
        self.run_push(call, act, leg.cost, goal, prisk, batches, one, ahead)
        return best
