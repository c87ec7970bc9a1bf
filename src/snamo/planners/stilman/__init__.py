"""Stilman & Kuffner 2005: select-connect over free-space components (``stilman``).

The planner of namosim's main agent (``Stilman2005Agent``), in snamo's terms:

- **Select-Connect (SC)**, a depth-first search with backtracking: from the robot's
  state, if a transit path reaches the goal the plan ends there; else the connect
  step's first candidate is Wu & Levihn's one-move search from that state (the
  paper's ``namo``, or ``snamo`` under the social rules: one move, then the goal;
  beyond Stilman, so that a plan of one move NAMO finds is always within reach, and
  deeper, SC's moves may end with the best single move); else the **RCH**
  (:mod:`.rch`) names the first obstacle on the cheapest path that may cross
  movable obstacles, and the cell past it the robot must reach; **Manip-Search**
  (:mod:`.manip`) finds transfers of that obstacle (grab at an edge, pushes, pulls
  and rotations, release) after which the robot reaches that cell's free-space
  component in the node (Stilman's target component: the obstacle released may
  cover the cell itself) or the goal; SC recurses from each release (the obstacle
  moved, never moved again: Stilman's class LP1). When no transfer leads to a plan,
  SC moves first what keeps the robot from that obstacle's grasps (for each grasp it
  cannot reach, the first obstacle on the RCH path to it), then the obstacle goes on
  the node's avoid list (the RCH may no longer cross it) and the RCH names the next
  one (local backtracking); when no obstacle is left, the node fails (global
  backtracking).
- Costs: metres of transit, plus ``push_cost`` (namosim's transfer coefficient,
  2) times the transfer: its translations, and ``rotation_unit_cost`` (namosim: 2)
  translation steps per rotation unit (``rotation_unit_deg``, namosim: 15 deg).
- The plan has the shapes of the other planners' (:class:`~snamo.planners.plan.Plan`):
  per move a transit ``c1`` to the grasp and a push component ``c2`` carrying the
  robot's headings (the transfer), then the transit to the goal; a plan of several
  moves has a ``follow_up``, which the robot goes on with while it stays valid.
- Social rules (off in ``stilman``, on with ``social_movability`` /
  ``social_placement`` / ``social_weight``), S-NAMO's on every move: white-listed
  obstacles are candidates, and unidentified ones, each grasp of which is reached
  through S-NAMO's observation detour (``c0`` to where the semantic sensor sees the
  obstacle whole, then ``c1``: :func:`~snamo.planners.social.get_last_look_q`, else
  :func:`~snamo.planners.social.compute_c0_c1`; the simulator re-plans once it is
  identified, and never pushes it before); no release leaves its obstacle in a taboo
  zone (the file's and, with ``auto_taboo``, the social layer's); with ``social_weight``
  a transfer pays the weighted placement cost of its release, and the transfers kept
  for backtracking are ordered by that total.

Anytime: SC stops at the time budget (or ``expansion_budget``: grid expansions plus
the manipulation searches' configurations, the one-move searches' expansions
included) with no plan, or at the first plan found (greedy, as Stilman's; not the least
cost one); a pass of SC without a plan is followed by one keeping more transfers.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Collection
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely

from snamo.geometry import CONTACT_TOL, Pose
from snamo.grid.reach import Reach, Releases
from snamo.planners.actions import ccw_vertices
from snamo.planners.config import PlannerConfig, RobotModel
from snamo.planners.context import OBST, ExactIndex, GridWorld
from snamo.planners.plan import Component, Kind, Plan, PlanStats
from snamo.planners.social import Observation, TabooCache
from snamo.planners.stilman import chain as chn
from snamo.planners.stilman import chain_release as chr_
from snamo.planners.stilman import clearing as clr
from snamo.planners.stilman.manip import ManipSearch, Transfer, access_cells, grasps
from snamo.planners.stilman.moves import Identify, Move, PlacementRule, look_at, move_of
from snamo.planners.stilman.rch import RCHResult, access_hits, rch, rch_grids
from snamo.planners.stilman.search import _Search
from snamo.planners.transit import attach, attach_offset, transit
from snamo.planners.wu_levihn import WuLevihnPlanner  # imported here, not in a plan's clock
from snamo.world.knowledge import Knowledge, KnownObstacle, Movability
from snamo.world.world import TabooZone

if TYPE_CHECKING:
    from snamo.social import SocialCostLayer

#: The RCH names the first obstacle after which its path leaves what the robot reaches
#: (not one whose corner the path cuts, back into the robot's component: a move of it
#: would open nothing). False: the first obstacle the path crosses.
RCH_SEPARATES = True
#: Transfers of one obstacle kept per SC node for backtracking, per pass of SC (after a
#: pass without a plan, the next keeps more: far releases), and their spread (x r).
TRANSFERS_PER_OBSTACLE = (3, 8)
SPREAD_RADII = 2.0
#: Skip the grid search of a release while the obstacle still covers the RCH path's
#: cells it covered (faster; loses releases that open another way round).
KEYHOLE_FILTER = False
#: A release lets the robot reach the RCH's target cell, or any cell of that cell's
#: free-space component in the node's grid (Stilman's target: the component past the
#: obstacle, not one cell of it, which the released obstacle may cover).
TARGET_COMPONENT = True
#: The release tests of one manipulation search prove a no from the one before where
#: they can (:class:`~snamo.grid.reach.Releases`: the same answers as the flood from
#: the robot, which they ask otherwise; a cut the held obstacle keeps costs its cells).
CLOSED_RELEASE = True
#: When no transfer of the RCH's obstacle leads to a plan, SC moves first what keeps
#: the robot from that obstacle's grasps (an obstacle on the RCH path to a grasp it
#: cannot reach; :func:`~snamo.planners.stilman.rch.access_hits`), then tries again.
ACCESS_MOVES = True
#: A node connects through one obstacle towards one target cell once: a second RCH or
#: access hit of the same pair (the same transfers, the same subtrees) is not searched again.
CONNECT_MEMO = True
#: S-NAMO's placement rule: the plan's first move looks before a push into a taboo zone
#: over unobserved space (:func:`.moves.unobserved_ends`); without it the executor stops
#: that push at the zone and select-connect, knowing no more, plans it again.
PLACEMENT_LOOK = True
#: What entering a candidate's cells costs the RCH, beyond ``push_cost`` (per metre).
RCH_OBSTACLE_WEIGHT = 1.0
#: The connect step tries Wu & Levihn's one-move search first (``_one_move``), with
#: this share of what is left of the budget below the root.
ONE_MOVE_STEP = True
ONE_MOVE_SHARE = 0.5


class StilmanPlanner:
    """Stilman & Kuffner 2005 (module doc); ``make_plan`` as every planner."""

    #: The robot goes on with a plan's next move while it stays valid (sim.planning.go_on).
    keeps_follow_up = True

    def __init__(
        self,
        config: PlannerConfig,
        robot: RobotModel,
        bounds: tuple[float, float, float, float],
        resolution: float,
        clock: Callable[[], float] = time.perf_counter,
        social_settings: dict[str, Any] | None = None,
    ) -> None:
        self.config = config
        self.robot = robot
        self.resolution = resolution
        self.bounds = bounds
        self.gw = GridWorld(bounds, resolution, robot.radius)
        self._reach = Reach(self.gw.frame)
        self._chain_reach = Reach(self.gw.frame)  # chain pushes' release tests, their own
        self.clock = clock
        self._social_settings = social_settings or {}
        self._social: SocialCostLayer | None = None
        #: The call's social layer (``social_weight``) and auto taboo zones.
        self._layer: SocialCostLayer | None = None
        self._auto_taboo: tuple[TabooZone, ...] = ()
        self._looks: dict[tuple[str, int, int], Observation] = {}  # grasps' c0, per SC node
        self._one: WuLevihnPlanner | None = None  # SC's one-move planner, built on use
        self._stops: dict[tuple[int, str], clr.Stops] = {}  # per (node's index, obstacle)
        self._taboo = TabooCache()  # the call's zones' layer, for all its searches

    @property
    def name(self) -> str:
        return self.config.name

    # -- policy -----------------------------------------------------------------------
    def movability(self, k: Knowledge, o: KnownObstacle) -> Movability:
        return k.movability(o, self.config.social_movability)

    def is_candidate(self, k: Knowledge, o: KnownObstacle) -> bool:
        """Movable, or unknown under social movability (reached through the
        observation detour, module doc); never unmovable or blacklisted."""
        return self.movability(k, o) in (Movability.MOVABLE, Movability.UNKNOWN)

    def _sync_social(self, k: Knowledge) -> None:
        """The social layer of the static map as the policy sees it (``social_weight``,
        ``auto_taboo``), as S-NAMO's (:mod:`snamo.planners.call_setup`)."""
        cfg = self.config
        self._layer = None
        if cfg.social_weight <= 0 and cfg.auto_taboo is None:
            return
        from snamo.social import SocialCostLayer, SocialCostParams, static_polygons

        if self._social is None:
            self._social = SocialCostLayer(self.gw.frame, SocialCostParams(**self._social_settings))
        changed = self._social.update(static_polygons(k, lambda o: self.movability(k, o)))
        wants_zones = cfg.auto_taboo is not None and cfg.social_placement
        if wants_zones and (changed or not self._auto_taboo):
            assert cfg.auto_taboo is not None
            self._auto_taboo = self._social.taboo_zones(cfg.auto_taboo)
        if cfg.social_weight > 0:
            self._layer = self._social

    # -- make-plan ----------------------------------------------------------------------
    def make_plan(self, knowledge: Knowledge, q_r: Pose, q_goal: Pose) -> Plan:
        t0 = self.clock()
        cfg = self.config
        search = self.gw.search
        calls0, exp0 = search.calls, search.expansions
        work = cfg.expansion_budget  # bounds the call by search work instead of seconds
        deadline = t0 + cfg.time_budget_s if work is None else math.inf
        s = _Search(q_goal, deadline, PlanStats(), self.clock, search=search)
        s.expansion_limit = None if work is None else exp0 + work
        search.clock, search.deadline = self.clock, None if work is not None else deadline
        search.expansion_limit = s.expansion_limit
        try:
            self._looks.clear()
            self._stops.clear()
            self._wanted = TRANSFERS_PER_OBSTACLE[0]  # this pass's (the committed one's)
            self._sync_social(knowledge)
            found = None
            committed = frozenset(knowledge.committed) & knowledge.obstacles.keys()
            if committed:  # LP1 across re-plans first: on half the budget
                found = self._committed(s, knowledge, q_r, committed)
            for self._wanted in TRANSFERS_PER_OBSTACLE:
                if found is None and not s.out_of_time():
                    found = self._select_connect(s, knowledge, q_r, frozenset(), 0)
        finally:
            search.deadline = None
            search.expansion_limit = None
            self.gw.sync(knowledge)
        s.timed_out = s.timed_out or search.timed_out
        s.out_of_time()
        if found is None:
            plan = Plan(reason="no plan found (select-connect)")
        else:
            plan = self._plan_of(*found)
        plan.timed_out = s.timed_out
        if s.timed_out:
            what = "time" if work is None else "expansion"
            plan.reason += f" ({what} budget exhausted: best plan so far)"
        plan.push_cost_factor = cfg.push_cost
        s.stats.astar_calls += search.calls - calls0
        s.stats.expansions = search.expansions - exp0 + s.one_move_expansions + s.release_cells
        s.stats.planning_time_s = self.clock() - t0
        plan.stats = s.stats
        return plan

    def _committed(
        self, s: _Search, k: Knowledge, q: Pose, committed: frozenset[str]
    ) -> tuple[list[Move], Component | Plan] | None:
        """SC with the obstacles the goal's earlier plans moved and went on from
        (``Knowledge.committed``: Stilman's LP1 across re-plans, sim.planning.go_on) not
        moved again, on half of what is left of the budget; None: SC without them
        (the caller's), the budget's other half and what this one left."""
        search, limit, deadline = s.search, s.expansion_limit, s.deadline
        assert search is not None
        if limit is not None:
            s.expansion_limit = search.expansion_limit = (s.work() + limit) // 2
        else:
            s.deadline = search.deadline = (self.clock() + deadline) / 2
        try:
            return self._select_connect(s, k, q, committed, 0)
        finally:
            s.expansion_limit, s.deadline, s.timed_out = limit, deadline, False
            search.expansion_limit = limit
            search.deadline = None if limit is not None else deadline  # clears timed_out

    def _plan_of(self, moves: list[Move], last: Component | Plan) -> Plan:
        """The plan of ``moves`` then ``last`` (the transit to the goal, or the one-move
        plan of :meth:`_one_move`), with follow-ups."""
        if not moves:
            if isinstance(last, Plan):
                return replace(last, reason=f"stilman: one move: {last.reason}")
            return Plan([last], reason="transit-only")
        m = moves[0]
        rest = self._plan_of(moves[1:], last) if len(moves) > 1 else None
        t = m.transfer
        pts = np.array([p.xy for p in t.poses], dtype=np.float64)
        yaws = np.array([p.yaw for p in t.poses], dtype=np.float64)
        c2 = Component(Kind.PUSH, pts, t.translation, t.transfer_cost, float(yaws[-1]), yaws)
        what = (
            f"transfer {m.obstacle_id} from its edge {t.grasp.edge} "
            f"({t.translation:.2f} m, {math.degrees(t.rotation):.0f} deg turned{t.ahead})"
        )
        comps = [c for c in (m.c0, m.c1, c2) if c is not None]
        if rest is None and isinstance(last, Plan):
            rest = self._plan_of([], last)
        if rest is None:
            assert isinstance(last, Component)
            kind_last = Component(Kind.TRANSIT_AFTER, last.points, last.length, last.cost,
                                  last.end_yaw)  # fmt: skip
            comps.append(kind_last)
            reason = f"stilman: {what}"
        else:
            comps += rest.components
            reason = f"stilman: {what}, then {rest.reason.removeprefix('stilman: ')}"
        return Plan(
            comps,
            obstacle_id=m.obstacle_id,
            action=m.action,
            push_distance=t.translation,
            reason=reason,
            follow_up=rest,
            social_cost=t.social + (rest.social_cost if rest is not None else 0.0),
        )

    # -- select-connect -------------------------------------------------------------------
    def _select_connect(
        self, s: _Search, k: Knowledge, q: Pose, moved: frozenset[str], depth: int
    ) -> tuple[list[Move], Component | Plan] | None:
        """SC from the robot at ``q`` in ``k`` (``moved``: obstacles moved already)."""
        cfg, gw, r = self.config, self.gw, self.robot.radius
        s.nodes += 1
        gw.sync(k)
        index = ExactIndex(k, r)
        goal = s.q_goal
        if index.disc_free(goal.x, goal.y):
            last = transit(gw.grid, gw.search, q.xy, goal.xy, Kind.TRANSIT, goal.yaw,
                           clear=index.segment_clear)  # fmt: skip
            if last is not None:
                return [], last
        limit = cfg.max_moves if cfg.max_moves > 0 else len(k.obstacles)
        if not cfg.allow_moves or depth >= limit or s.out_of_time():
            return None
        if ONE_MOVE_STEP:
            one = self._one_move(s, k, q, depth)
            gw.sync(k)
            if one is not None:
                return [], one
            if s.out_of_time():
                return None
        start = attach(gw.grid, q.x, q.y, index.segment_clear)
        if start is None:
            return None
        candidates = [
            o for o in k.obstacles.values() if o.id not in moved and self.is_candidate(k, o)
        ]
        if not candidates:
            return None
        weight, owner = rch_grids(gw.grid, candidates, RCH_OBSTACLE_WEIGHT + cfg.push_cost)
        field = gw.search.cost_field(gw.grid.occ, start)
        offset = attach_offset(gw.grid, start, q.x, q.y)
        gcell = gw.frame.world_to_cell(goal.x, goal.y)
        frame = gw.frame
        reached = np.isfinite(field) if RCH_SEPARATES else None
        ident = Identify(gw, self.robot.semantic, q, field)  # the node's looks, per body
        failed: set[tuple[str, tuple[int, int]]] = set()  # (obstacle, target) tried in vain
        cleared: set[tuple[str, int]] = set()  # clearing moves tried (clearing.py)

        def connect(h: RCHResult) -> tuple[list[Move], Component | Plan] | None:
            """:meth:`_connect` through ``h``, unless this node tried it in vain already (the
            same obstacle and target: the same transfers and subtrees, :data:`CONNECT_MEMO`)."""
            key = (candidates[h.obstacle].id, h.target)
            if CONNECT_MEMO and key in failed:
                return None
            found = self._connect(s, k, index, q, candidates[h.obstacle], field, offset, h,
                                  moved, depth, ident)  # fmt: skip
            stops = self._stops.pop((id(index), key[0]), None)
            if found is None and not s.out_of_time():  # first what stopped its transfers
                found = clr.clear_then_connect(self, s, k, index, q, candidates[h.obstacle],
                                               field, offset, h, moved, depth, ident, stops,
                                               cleared)  # fmt: skip
            failed.add(key)  # (no plan, or out of budget: the caller returns)
            return found

        while not s.out_of_time():
            hit = rch(weight, owner, start, gcell, frame.resolution, reached)
            if hit is None:
                return None
            found = connect(hit)
            if found is not None or s.out_of_time():
                return found
            if ACCESS_MOVES:  # then what keeps the robot from o's grasps, if anything
                o = candidates[hit.obstacle]
                cells = access_cells(index, frame, o.polygon, r, cfg.manip_clearance, field)
                for h in access_hits(weight, owner, start, hit.obstacle, cells, frame.resolution):
                    found = connect(h)
                    if found is not None or s.out_of_time():
                        return found
            weight[owner == hit.obstacle] = np.inf  # the avoid list: next obstacle
        return None

    def _connect(
        self,
        s: _Search,
        k: Knowledge,
        index: ExactIndex,
        q: Pose,
        o: KnownObstacle,
        field: np.ndarray,
        offset: float,
        hit: RCHResult,
        moved: frozenset[str],
        depth: int,
        ident: Identify,
    ) -> tuple[list[Move], Component | Plan] | None:
        """SC's connect step through ``o`` (the RCH's ``hit``): its transfers, and SC
        from each release in turn (the first plan found, or None; ``ident``: the node's
        looks at unidentified bodies a chain push may push ahead)."""
        gw = self.gw
        s.stats.obstacles_evaluated += 1
        for t in self._manip(s, k, index, q, o, field, offset, hit.target, hit.crossed, ident):
            k2 = k.copy()
            k2.obstacles[o.id] = replace(o, polygon=t.released)
            done = moved | {o.id} | chn.move_known(k2, t.chained)  # and what o pushed
            rest = self._select_connect(s, k2, t.poses[-1], done, depth + 1)
            gw.sync(k)
            if rest is not None:
                move = self._move(index, k, q, o, t, field, depth == 0)
                if move is not None:
                    return [move, *rest[0]], rest[1]
            if s.out_of_time():
                return None
        return None

    def _one_move(self, s: _Search, k: Knowledge, q: Pose, depth: int) -> Plan | None:
        """The connect step's first candidate: Wu & Levihn's one-move search from this
        node (the ``namo`` or ``snamo`` planner of the same rules, one move, no turn), so
        that a plan of one move the paper's planner finds is always within SC's reach:
        at the root it is NAMO's own plan, deeper it ends SC's moves with the best
        single move to the goal (that move may take an obstacle SC moved already).
        It may spend what is left of the budget at the root, half of it deeper (the
        RCH-guided transfers keep the rest)."""
        share = 1.0 if depth == 0 else ONE_MOVE_SHARE
        if s.expansion_limit is not None:
            left = int((s.expansion_limit - s.work()) * share)
            if left < 1:
                return None
            budget = {"expansion_budget": left}
        else:
            left_s = (s.deadline - self.clock()) * share
            if left_s <= 0.0:
                return None
            budget = {"time_budget_s": left_s, "expansion_budget": None}
        plan = self._one_planner(budget).make_plan(k, q, s.q_goal)
        st = plan.stats
        s.one_move_expansions += st.expansions
        s.stats.obstacles_evaluated += st.obstacles_evaluated
        s.stats.actions_evaluated += st.actions_evaluated
        s.stats.steps_simulated += st.steps_simulated
        s.stats.c3_searches += st.c3_searches
        s.stats.astar_calls += st.astar_calls
        if plan.timed_out and depth == 0:
            s.timed_out = True  # it had the whole budget
        return plan if plan.found else None

    def _one_planner(self, budget: dict[str, Any]) -> WuLevihnPlanner:
        """The Wu & Levihn planner of the same rules, one move, no turn (built on first
        use), with ``budget`` (its ``expansion_budget`` / ``time_budget_s``)."""
        if self._one is None:
            one_cfg = self.config.with_(max_moves=1, rotations=False, **budget)
            self._one = WuLevihnPlanner(
                one_cfg, self.robot, self.bounds, self.resolution,
                clock=self.clock, social_settings=self._social_settings,
            )  # fmt: skip
        else:
            self._one.config = self._one.config.with_(**budget)
        return self._one

    def stuck_look(
        self, knowledge: Knowledge, q_r: Pose, q_goal: Pose, tried: Collection[str] = ()
    ) -> Plan:
        """The look when stuck (:mod:`snamo.planners.stuck_look`, the planner setting
        ``look_when_stuck``) after a call with no plan: the same look as the one-move
        planner's of the same rules, within this planner's whole budget. A look goes
        where an obstacle known only in part could open a way; what the obstacle is
        moved by afterwards is select-connect's choice."""
        cfg = self.config
        budget = {"expansion_budget": cfg.expansion_budget, "time_budget_s": cfg.time_budget_s}
        return self._one_planner(budget).stuck_look(knowledge, q_r, q_goal, tried)

    def _manip(
        self,
        s: _Search,
        k: Knowledge,
        index: ExactIndex,
        q: Pose,
        o: KnownObstacle,
        field: np.ndarray,
        offset: float,
        target: tuple[int, int],
        crossed: np.ndarray,
        ident: Identify | None = None,
        clear: Callable[[np.ndarray], bool] | None = None,
        wanted: int | None = None,
    ) -> list[Transfer]:
        """Transfers of ``o`` after which the robot reaches ``target`` (a cell) or the
        goal (with :data:`KEYHOLE_FILTER`, only once the obstacle left the RCH path's
        cells it covered, ``crossed``); an unidentified ``o`` (social movability) is
        grasped after the observation detour, whose cost its grasps' start costs hold."""
        cfg, gw, r = self.config, self.gw, self.robot.radius
        io = index.obstacle_index(o.id)
        unknown = cfg.social_movability and o.cls is None
        verts = ccw_vertices(o.polygon)
        starts = []
        for g in grasps(o.polygon, r, cfg.manip_clearance):
            if not index.in_bounds(g.pose.x, g.pose.y, r) or not index.disc_free(*g.pose.xy, io):
                continue
            cell = attach(gw.grid, g.pose.x, g.pose.y, index.segment_clear)
            if cell is None or not math.isfinite(field[cell[1], cell[0]]):
                continue
            c1 = offset + float(field[cell[1], cell[0]]) + attach_offset(gw.grid, cell, *g.pose.xy)
            if unknown:
                look = self._look(index, q, verts, g.pose, field)
                if look is None:
                    continue  # no configuration sees it whole on the way: never grasped
                self._looks[(o.id, g.edge, g.slot)] = look
                c1 = look.c0.cost + look.c1.cost
            starts.append((g, c1))
        if not starts:
            return []
        s.stats.actions_evaluated += len(starts)
        push_only = k.push_only(o)
        taboo = self._taboo.layer(k.taboo_zones, self._auto_taboo) if cfg.social_placement else None
        grid = gw.grid
        inflation = grid.inflation
        keyhole = shapely.points(gw.frame.cells_to_world(crossed))
        # The release: the robot reaches the RCH's cell past the obstacle, or the goal (the
        # move may open another way round), in this node's grid with the obstacle where it
        # is held (:class:`~snamo.grid.reach.Reach`: ``base`` without it, plus its mask).
        base = grid.occ.copy()
        own = grid.mask(OBST + o.id)
        h, w = own.mask.shape
        if h and w:
            base[own.iy0 : own.iy0 + h, own.ix0 : own.ix0 + w] -= own.mask
        reach = self._reach
        region = None
        if TARGET_COMPONENT and clear is None:
            cells = reach.visited
            region = reach.component(grid.occ, target)
            s.release_cells += reach.visited - cells

        releases = Releases(reach, base, s.q_goal.xy, target, region)
        chain_tests = chr_.ChainReleases(self._chain_reach, base, grid, s.q_goal.xy, target,
                                         region)  # fmt: skip

        def is_release(verts: np.ndarray, x: float, y: float, chained: chn.Chained = ()) -> bool:
            s.stats.steps_simulated += 1
            if taboo is not None and chained and chn.in_taboo(taboo, chained):
                return False  # a body a chain push moved may not end in a zone either
            poly = shapely.polygons(verts) if KEYHOLE_FILTER or taboo is not None else None
            if KEYHOLE_FILTER and bool(
                np.any(shapely.distance(poly, keyhole) < inflation - CONTACT_TOL)
            ):
                return False
            if taboo is not None:
                shrunk = poly.buffer(-CONTACT_TOL, join_style="mitre")
                if not taboo.not_in_taboo(np.array([shrunk], dtype=object))[0]:
                    return False
            if clear is not None:  # a clearing move's release (clearing.py)
                return clear(verts)
            s.stats.c3_searches += 1
            cells = reach.visited
            m = grid.mask_for(verts, checked=False)
            if chr_.CHAIN_PROOF and CLOSED_RELEASE and chained:
                ok = chain_tests.test(m, (x, y), chained)  # the proof, bodies in the mask
            elif chained:  # what a chain push moved, moved in place: the plain flood
                chn.move_in(base, grid, chained)
                ok = reach.reachable(base, m, (x, y), s.q_goal.xy, target, region)
                chn.move_in(base, grid, chained, -1)  # (base is this search's own copy)
            elif CLOSED_RELEASE:
                ok = releases.test(m, (x, y))
            else:
                ok = reach.reachable(base, m, (x, y), s.q_goal.xy, target, region)
            s.release_cells += reach.visited - cells + chain_tests.take_work()
            return ok

        ident = ident if cfg.social_movability else None
        chain = chn.chain_world(index, k, o.id, lambda c: self.movability(k, c), ident)
        ms = ManipSearch(
            index, io, r, cfg.push_step, math.radians(cfg.rotation_unit_deg),
            cfg.rotation_unit_cost, cfg.push_cost, not push_only,
            cfg.rotations and not push_only, s.out_of_time, chain,
        )  # fmt: skip
        if clr.CLEARING and clear is None:
            ms.stops = clr.stops_for(self._stops, index, o.id,
                                     lambda b: self.is_candidate(k, k.obstacles[b]))  # fmt: skip
        n_out = self._wanted if wanted is None else wanted
        out = ms.run(o.polygon, starts, is_release, n_out, SPREAD_RADII * r)
        s.manip_expansions += ms.expansions
        if self._layer is not None and out:
            # The social placement cost of each release, weighted: backtracking tries
            # the transfers in order of their whole cost.
            costs = self._layer.placement_cost([t.released for t in out])
            out = [
                replace(t, social=cfg.social_weight * float(c))
                for t, c in zip(out, costs, strict=True)
            ]
            out.sort(key=lambda t: t.cost + t.social)
        return out

    def _look(
        self, index: ExactIndex, q: Pose, verts: np.ndarray, grasp: Pose, field: np.ndarray
    ) -> Observation | None:
        """S-NAMO's observation detour to a grasp of an unidentified obstacle (:func:`.moves.
        look_at`: the grid holds SC's node)."""
        return look_at(self.gw, self.robot.semantic, index, q, verts, grasp, field)

    def _move(
        self, index: ExactIndex, k: Knowledge, q: Pose, o: KnownObstacle, t: Transfer,
        field: np.ndarray, first: bool = False,
    ) -> Move | None:  # fmt: skip
        """The move of transfer ``t`` from the robot at ``q`` (:func:`.moves.move_of`;
        ``first``: the plan's first move, which looks before a risky push)."""
        g, cfg, geo = t.grasp, self.config, self.robot.geometric
        held_look = self._looks.get((o.id, g.edge, g.slot))
        rule = None
        if first and PLACEMENT_LOOK and cfg.social_placement and geo is not None:
            rule = PlacementRule(
                self._taboo.layer(k.taboo_zones, self._auto_taboo),
                geo,
                self.gw.frame.resolution,
                k.sense_step or cfg.push_step,
            )
        return move_of(self.gw, self.robot.semantic, cfg.social_movability, cfg.push_step,
                       held_look, index, k, q, o, t, field, rule)  # fmt: skip


__all__ = ["Move", "StilmanPlanner"]
