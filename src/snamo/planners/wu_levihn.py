"""The S-NAMO planner: Wu & Levihn's NAMO for unknown worlds, with the paper's
social movability evaluation and social placement choice (paper, Algorithm 1;
notes, sections 3-7).

``make_plan`` first plans a transit path avoiding every obstacle, then iterates
over candidate obstacles in Levihn 2014 order, calling
``make_plan_for_obstacle`` while a candidate's lower bound can still beat the
best plan. Only one obstacle is moved per plan (class L1); the two-move
extension lives in :mod:`snamo.planners.many_moves`, the cost fields and legs in
:mod:`snamo.planners.fields`.
"""

from __future__ import annotations

import heapq
import math
import time
from collections.abc import Callable, Iterator
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
import shapely
from shapely.geometry import Polygon

from snamo.geometry import CONTACT_TOL, Pose
from snamo.grid.kernels import bounds
from snamo.grid.search import GridPath, WindowMin, inf_field
from snamo.planners.actions import affordable_actions, ccw_vertices
from snamo.planners.call import Call
from snamo.planners.config import PlannerConfig, RobotModel
from snamo.planners.context import OBST, ExactIndex, GridWorld, euclid
from snamo.planners.fields import (
    SHARED_SLACK_CELLS,
    FieldCache,
    GoalField,
    LazyGoalField,
    Leg,
    goal_field,
    own_goal_field,
    shared_goal_field,
)
from snamo.planners.lookahead import look_target, needs_look
from snamo.planners.obligation import first_obligation
from snamo.planners.opening import OpeningCheck
from snamo.planners.plan import Action, Kind, Plan, PlanStats
from snamo.planners.social import Observation, TabooLayer, compute_c0_c1, get_last_look_q
from snamo.planners.step_cache import PathCache, StepCache
from snamo.planners.transit import (
    attach,
    attach_offset,
    straight,
    transit,
    transit_from_field,
)
from snamo.world.knowledge import Knowledge, KnownObstacle, Movability
from snamo.world.sweep import shrunk_vertices, swept_hulls
from snamo.world.world import TabooZone

if TYPE_CHECKING:
    from snamo.social import SocialCostLayer

CHUNK = 16  # push steps checked per vectorised batch


class PushStep(NamedTuple):
    """One simulated unit step of an action (Algorithm 1, l.10-12)."""

    dist: float  # push length so far (metres)
    ok: bool  # is-step-success: the step (and every one before it) succeeds
    over_goal: bool  # the step's sweep, inflated by r, passes over the goal
    not_taboo: bool  # not-in-taboo of the footprint after the step
    social: float  # social_weight x placement cost of that footprint (0 when off)


class PushBatch(NamedTuple):
    """Consecutive unit steps of an action, as arrays (the fields of :class:`PushStep`)."""

    dist: np.ndarray
    ok: np.ndarray
    over_goal: np.ndarray
    not_taboo: np.ndarray
    social: np.ndarray


#: Margin of the vectorised pre-pass over a batch of push steps (metres): a step
#: within it of a bound goes through the exact loop body, which decides.
_MARGIN = 1e-7
#: Subtracted from the field keys of list E (float rounding of the fields and steps).
_BOUND_EPS = 1e-6

#: What the planner calls when no one-move plan exists (the two-move extension).
Fallback = Callable[["WuLevihnPlanner", Call], None]

__all__ = ["CHUNK", "WuLevihnPlanner", "affordable_actions", "ccw_vertices"]


class WuLevihnPlanner:
    """One planner, switchable parts (see :class:`~snamo.planners.config.PlannerConfig`)."""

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
        self.path_cache: PathCache | None = PathCache() if config.incremental else None
        self._action_memo: dict[tuple[str, bool], tuple[Polygon, list[Action]]] = {}
        #: The current call's expansion limit (``expansion_budget``; nested calls too).
        self._expansion_limit: int | None = None

    @property
    def name(self) -> str:
        return self.config.name

    # -- policy -----------------------------------------------------------------------
    def movability(self, k: Knowledge, o: KnownObstacle) -> Movability:
        if self.config.social_movability:
            return k.social_movability(o)
        return k.namo_movability(o)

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
        t0 = self.clock()
        cfg = self.config
        search = self.gw.search
        calls0, exp0 = search.calls, search.expansions
        # expansion_budget bounds the call by search work instead of seconds.
        work = cfg.expansion_budget
        self._expansion_limit = None if work is None else exp0 + work
        deadline = t0 + cfg.time_budget_s if work is None else math.inf
        call = self._new_call(knowledge, q_r, q_goal, deadline)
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
        plan = call.p_opt
        call.timed_out = call.timed_out or search.timed_out
        call.out_of_time()  # a call that went over for any reason says so
        plan.timed_out = call.timed_out
        if call.timed_out:
            what = "time" if work is None else "expansion"
            plan.reason += f" ({what} budget exhausted: best plan so far)"
        plan.push_cost_factor = cfg.push_cost
        s = call.stats
        s.astar_calls = search.calls - calls0
        s.expansions = search.expansions - exp0
        s.planning_time_s = self.clock() - t0
        plan.stats = s
        return plan

    def _new_call(
        self,
        knowledge: Knowledge,
        q_r: Pose,
        q_goal: Pose,
        deadline: float,
        exclude: frozenset[str] = frozenset(),
        stats: PlanStats | None = None,
    ) -> Call:
        """A call's state, with the grid (and the social layer) synchronised to ``knowledge``.
        Building the grid counts against the call's deadline: a call whose deadline
        passes while it rasterises is out of time before it plans (the next call goes
        on rasterising)."""
        clock = self.clock
        synced = self.gw.sync(knowledge, lambda: clock() > deadline)
        social = self._sync_social(knowledge) if synced else None
        call = Call(
            knowledge,
            ExactIndex(knowledge, self.robot.radius),
            TabooLayer(knowledge.taboo_zones + self._auto_taboo),
            q_r,
            q_goal,
            deadline,
            Plan(reason="no plan found"),
            stats or PlanStats(),
            clock=self.clock,
            exclude=exclude,
            social=social if self.config.social_weight > 0 else None,
            cache=self.field_cache,
            expansion_limit=self._expansion_limit,
            search=self.gw.search,
        )
        call.timed_out = not synced
        return call

    def _sync_social(self, knowledge: Knowledge) -> SocialCostLayer | None:
        """The social cost layer of the static map as the planner's policy sees it
        (walls, and obstacles it deems unmovable), recomputed only when that map
        changed; with ``auto_taboo``, the cells at or above the threshold as taboo
        zones. None when neither the weight nor auto-taboo asks for it."""
        cfg = self.config
        if cfg.social_weight <= 0 and cfg.auto_taboo is None:
            return None
        from snamo.social import SocialCostLayer, SocialCostParams, static_polygons

        if self._social is None:
            self._social = SocialCostLayer(self.gw.frame, SocialCostParams(**self._social_settings))
        changed = self._social.update(
            static_polygons(knowledge, lambda o: self.movability(knowledge, o))
        )
        wants_zones = cfg.auto_taboo is not None and cfg.social_placement
        if wants_zones and (changed or not self._auto_taboo):
            assert cfg.auto_taboo is not None
            self._auto_taboo = self._social.taboo_zones(cfg.auto_taboo)
        return self._social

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
            if call.start_cell is not None and limit < math.inf and not call.p_opt.found:
                # The limit stands for a transit plan that did not come (the goal's
                # disc is not free, or its segment not clear): the whole field.
                call.robot_field = gw.search.cost_field(gw.grid.occ, call.start_cell)
            self._iterate_obstacles(call)

    def _robot_field_limit(self, call: Call) -> float:
        """How far the field from ``q_r`` must reach: every ``c1`` of a plan cheaper
        than the transit plan costs less than the transit's grid cost plus the goal's
        joining segment (at most 2.5 * sqrt(2) cells; 4 taken). That grid cost is read
        from the kept goal field with nothing removed (grid distances are symmetric),
        so the Dijkstra stops there instead of flooding the building (``incremental``
        with ``cost_bound``; else, or with no transit plan, no limit)."""
        cache = self.field_cache
        if cache is None or not self.config.cost_bound or call.exclude:
            return math.inf
        assert call.start_cell is not None
        # Not on a goal's first call (nothing kept: a Dijkstra more would cost what it
        # saves; it is made there only if an obstacle's field is needed, as a donor);
        # from its second call on, kept and repaired.
        if not cache.knows_goal(call.q_goal.xy):
            call.donor_wanted = True
            return math.inf
        full = goal_field(self.gw, call, (), call.index.segment_clear, cache_key="")
        if full is None:
            return math.inf
        c = float(full.field[call.start_cell[1], call.start_cell[0]])
        return c + 4.0 * self.gw.frame.resolution if math.isfinite(c) else math.inf

    def _goal_clear_of_walls(self, index: ExactIndex, q: Pose) -> bool:
        hits = index.tree.query(
            shapely.points(q.x, q.y), predicate="dwithin", distance=self.robot.radius - CONTACT_TOL
        )
        return not bool((hits < index.n_walls).any())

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
            if cfg.obstacle_ordering and bound >= call.p_opt.cost:
                return  # no remaining candidate can beat p_opt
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

    def _lower_bound(self, call: Call, o: KnownObstacle) -> float:
        """Key of list E: min over q_manip of ``|q_r - q_manip| + |q_manip - q_goal|``.

        A lower bound of any plan moving ``o``, as ``push_cost >= 1`` (the notes'
        key ``|q_manip - q_goal|`` plus the admissible ``|q_r - q_manip|``).
        """
        acts = self._actions(o, False)
        if not acts:
            return math.inf
        return min(
            euclid(call.q_r.xy, a.q_manip.xy) + euclid(a.q_manip.xy, call.q_goal.xy) for a in acts
        )

    def _field_bounds(self, call: Call, candidates: list[KnownObstacle]) -> list[float]:
        """Keys of list E from the call's cost fields, tighter than :meth:`_lower_bound`.

        Per obstacle, the least over its actions and push steps of ``c1 + push + c3``'s
        lower bounds: ``c1`` from the field from ``q_r``, ``c3`` from the shared goal
        field without every candidate, the very bounds that prune the steps of
        :meth:`_simulate` (:func:`~snamo.grid.kernels.bounds.action_bounds_kernel`). An
        obstacle none of whose steps both reaches and leads to the goal gets inf:
        when every key is inf (or above the transit plan), no one-move plan exists
        and the iteration ends before simulating a single push.
        """
        shared = shared_goal_field(self.gw, call) if call.start_cell is not None else None
        if shared is None:
            return [math.inf] * len(candidates)
        rows = [self._action_rows(call, o) for o in candidates]
        owner = np.repeat(np.arange(len(candidates)), [len(r) for r in rows])
        b = self._action_bounds(call, np.concatenate(rows), shared.field, self._shared_slack)
        out = np.full(len(candidates), np.inf)
        np.minimum.at(out, owner, b)
        return out.tolist()

    def _own_bound(self, call: Call, o: KnownObstacle) -> float | None:
        """The key of ``o`` from its own goal field (without just ``o``: much tighter
        than the shared one), when a field kept from an earlier call gives it without
        a new Dijkstra (``incremental``); else None. The kept field as it is first,
        when it is a lower bound of today's (nothing freed since): if that key already
        reaches ``p_opt``, ``o`` is pruned without repairing the field."""
        if self.field_cache is None or call.start_cell is None or call.exclude:
            return None
        rows = self._action_rows(call, o)

        def key(f: GoalField) -> float:
            return float(self._action_bounds(call, rows, f.field, 0.0).min())

        own = own_goal_field(
            self.gw, call, OBST + o.id, "cached", prunes=lambda f: key(f) >= call.p_opt.cost
        )
        return None if own is None else key(own)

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

    def _action_rows(self, call: Call, o: KnownObstacle) -> np.ndarray:
        """``(q_manip x, y, direction x, y, step, k_max)`` of each affordable action of ``o``.

        ``k_max`` is the longest push, or, when the step cache keeps checks of the
        action showing a failed step (``incremental``), the last step before it: the
        simulation stops at the first failed step, so no plan pushes further.
        """
        allow_pull = not call.knowledge.push_only(o)
        cache = self.step_cache if not call.exclude else None
        rows = []
        for a in self._actions(o, allow_pull):
            ux, uy = a.direction
            k_max = max(1, int(self._max_push / math.hypot(ux * a.step, uy * a.step)))
            if cache is not None:
                kept = cache.get((o.id, a.mode, a.edge), o.polygon, a.q_manip.xy, a.direction)
                if kept is not None and not kept.ok.all():
                    k_max = min(k_max, int(np.argmin(kept.ok)))
            rows.append((a.q_manip.x, a.q_manip.y, ux, uy, a.step, k_max))
        return np.array(rows, dtype=np.float64).reshape(-1, 6)

    @property
    def _shared_slack(self) -> float:
        return SHARED_SLACK_CELLS * self.gw.frame.resolution

    def _action_bounds(
        self, call: Call, rows: np.ndarray, goal: np.ndarray, slack: float
    ) -> np.ndarray:
        """Lower bounds of the plans of each action of ``rows`` (``goal``: a goal field,
        ``slack``: how far its goal cell may be from c3's, see
        :class:`~snamo.planners.fields.LazyGoalField`), less a float margin: a key must
        never exceed the cost of a plan it stands for."""
        assert call.robot_field is not None
        f, cfg = self.gw.frame, self.config
        out = np.empty(len(rows), dtype=np.float64)
        bounds.action_bounds(
            call.robot_field, goal, *(np.ascontiguousarray(rows[:, j]) for j in range(5)),
            rows[:, 5].astype(np.int64), f.xmin, f.ymin, f.resolution, call.q_goal.x,
            call.q_goal.y, cfg.push_cost, call.start_offset, slack, call.p_opt.cost, out,
        )  # fmt: skip
        return out - _BOUND_EPS

    # -- make-plan-for-obstacle -----------------------------------------------------------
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
        """The unit-step push simulation of one action (Algorithm 1, l.9-19).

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
        stop, skip = 0, 1

        def one(st: PushStep) -> int:
            """Step ``st`` as the paper's loop body: ``stop`` the simulation or go on."""
            nonlocal best
            if gw.search.timed_out:  # a search ran out of budget: no more searches
                call.timed_out = True
                return stop
            dist = st.dist
            sx, sy = q_m.x + ux * dist, q_m.y + uy * dist
            # C_est (Algorithm 1, l.9): non-decreasing in k as push_cost >= 1. The
            # social term is >= 0 but not monotone: it only skips single steps.
            c_est = leg.cost + cfg.push_cost * dist + math.hypot(sx - gx, sy - gy)
            if cfg.cost_bound and c_est > call.p_opt.cost:
                return stop
            if not st.ok:
                return stop
            call.stats.steps_simulated += 1
            if cfg.social_placement and not st.not_taboo:
                return skip  # the push goes on: a longer push may leave the zone
            so_far = leg.cost + cfg.push_cost * dist + st.social
            if cfg.cost_bound and so_far + math.hypot(sx - gx, sy - gy) > call.p_opt.cost:
                return skip
            cx, cy = frame.world_to_cell(sx, sy)
            if not goal.may_improve(cx, cy, so_far, cfg.cost_bound):
                return skip  # no c3 from here, or none cheap enough
            dx, dy = ux * dist, uy * dist
            moved = verts + (dx, dy)
            moved_poly = shapely.polygons(moved)
            if opening is not None and not st.over_goal and not opening(moved_poly, dx, dy):
                return skip
            if self._goal_hit(moved, gx, gy, r):
                return skip
            # c3 in w with o at its new place (grid: only o's window changes).
            own = goal.own()
            if own is None:
                return skip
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
                    return skip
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
                return skip
            tx, ty = frame.cell_to_world(*goal_cell)
            if not clear(tx, ty, gx, gy):
                return skip  # the goal's joining segment meets o at its new place
            total = so_far + c3.cost
            if total >= best.cost:
                return skip
            if leg.c1 is None:
                gw.grid.set_mask(key, in_place)  # c1 with o where it is
            c1 = leg.materialise(gw, call)
            if c1 is None:
                return skip
            c0, risk = leg.c0, 0.0
            missing = self._unobserved(call, o, act, dx, dy) if c0 is None else None
            if missing is not None:
                # A push into a taboo zone over space not seen yet (lookahead): look
                # first, or, blind, the risk weight (its push cost once more).
                risk = cfg.push_cost * dist
                gw.grid.set_mask(key, in_place)
                target = look_target(missing, frame.resolution)
                rest = total - leg.cost
                look = self._look_at(call, act, target, min(best.cost - rest, leg.cost + risk))
                if look is not None:
                    c0, c1, risk = look.c0, look.c1, 0.0
                elif total + risk >= best.cost:
                    return skip
            c2 = straight(Kind.PUSH, q_m.xy, (sx, sy), cfg.push_cost, q_m.yaw)
            p = Plan(
                [c for c in (c0, c1, c2, c3) if c is not None],
                obstacle_id=o.id,
                action=act,
                push_distance=dist,
                reason=f"{act.mode} {o.id} {dist:.2f} m from its edge {act.edge}",
                social_cost=st.social,
                risk_cost=risk,
            )
            if p.cost < best.cost:
                best = p
                if p.cost < call.p_opt.cost:
                    call.p_opt = p
            return skip

        for b in self.push_batches(call, io, shrunk_v, act, reach, o.polygon):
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
                base = leg.cost + cfg.push_cost * dist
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
                restart = False
                # the exact loop body over the steps that may matter, in order
                done_upto = j0
                for jj in np.flatnonzero(keep).tolist():
                    j = j0 + jj
                    call.stats.steps_simulated += j - done_upto  # skipped: passed C_est, ok
                    st = PushStep(
                        float(b.dist[j]), bool(b.ok[j]), bool(b.over_goal[j]),
                        bool(b.not_taboo[j]), float(b.social[j]),
                    )  # fmt: skip
                    done_upto = j + 1
                    if one(st) == stop:
                        return best
                    if call.p_opt.cost != p_cost or goal._own is not own_before:
                        restart = True  # the bounds changed: redo the pass after j
                        break
                if restart:
                    j0 = done_upto
                    continue
                call.stats.steps_simulated += j0 + s_ - done_upto
                if s_ < n - j0:
                    return best  # the body stops at step j0 + s_ (C_est or a failed step)
                j0 = n
        return best

    def _unobserved(
        self, call: Call, o: KnownObstacle, act: Action, dx: float, dy: float
    ) -> np.ndarray | None:
        """Social placement: is moving ``o`` by (dx, dy) a push into a taboo zone over
        space the robot has not observed (:func:`~snamo.planners.lookahead.needs_look`;
        ``q_manip`` facing ``o`` counts: the robot senses there before pushing)? The
        unobserved points, or None."""
        if not self.config.social_placement:
            return None
        q = act.q_manip
        at_manip = ((q.x, q.y, q.yaw),)
        k, sensor, res = call.knowledge, self.robot.geometric, self.gw.frame.resolution
        return needs_look(k, call.taboo, sensor, o.polygon, dx, dy, res, at_manip)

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
                    bool(b.not_taboo[j]), float(b.social[j]),
                )  # fmt: skip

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
        cache = self.step_cache if not call.exclude else None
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
            yield PushBatch(ks * step, ok, over_goal, not_taboo, np.asarray(social, dtype=float))
            k = last

    def _c3_search(
        self, call: Call, o: KnownObstacle, dx: float, dy: float, heuristic: np.ndarray | None
    ) -> Callable[[tuple[int, int], tuple[int, int], float], GridPath] | None:
        """The c3 grid search with ``o`` moved by (dx, dy), answered from the path cache
        when it holds one still valid (``incremental``; not in nested calls)."""
        cache = self.path_cache
        if cache is None or call.exclude:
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
        over the goal, and ``not-in-taboo`` of the footprint after it.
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
