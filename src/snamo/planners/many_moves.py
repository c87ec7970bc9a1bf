"""Plans of several moves: an extension beyond the paper (``PlannerConfig.max_moves``).

The paper's planner moves one obstacle per plan (class L1, as Wu & Levihn). When
no such plan exists, :func:`many_moves` searches plans moving two obstacles in
sequence, then three, ... (iterative deepening) up to ``max_moves`` (0: as many as
there are candidates; every obstacle moved at most once, Stilman's class LP1).
A plan of ``n`` moves is a first move and, from where it ends, a nested make-plan
of at most ``n - 1`` moves in ``w`` with the first obstacle moved: the social
rules apply to every move (white-list and identification, no end in a taboo
zone, the social placement cost, the observation detour ``c0`` of a first move
whose obstacle is not identified yet) and a move never leaves its obstacle where
the later moves fail (they are planned with it there). The simulator executes
the first move, then re-plans (the notes: a new plan after each push), which
finds the next one.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
import shapely

from snamo.geometry import Pose
from snamo.grid.occupancy import OccupancyGrid
from snamo.planners.actions import affordable_actions, ccw_vertices
from snamo.planners.call import Call
from snamo.planners.components import joined, label_free, label_near
from snamo.planners.context import OBST
from snamo.planners.fields import SHARED_SLACK_CELLS, Leg, shared_goal_field
from snamo.planners.plan import Kind, Plan
from snamo.planners.social import compute_c0_c1, get_last_look_q
from snamo.planners.transit import straight
from snamo.world.knowledge import KnownObstacle
from snamo.world.sweep import shrunk_vertices

if TYPE_CHECKING:  # the planner core never imports this module: it is plugged in
    from snamo.planners.wu_levihn import WuLevihnPlanner

#: First moves tried per action (two-move plans); deeper searches try fewer.
PLACEMENTS = 4
PLACEMENTS_DEEP = 3
#: First moves tried per action when none opens a keyhole (see :func:`pick_placements`),
#: in two-move searches only (deeper ones would multiply the nested plans).
UNOPENED = 2


def move_limit(planner: WuLevihnPlanner, call: Call) -> int:
    """The most obstacles one plan may move: ``max_moves``, or with 0 every candidate."""
    n = planner.config.max_moves
    if n > 0:
        return n
    k = call.knowledge
    return sum(1 for o in k.obstacles.values() if planner.is_candidate(k, o))


def many_moves(planner: WuLevihnPlanner, call: Call) -> None:
    """Plans moving 2, 3, ... obstacles in sequence, when no one-move plan exists.

    Iterative deepening: the first depth with a plan gives the answer (the least
    cost plan of that many moves found within the budget), so a plan never moves
    more obstacles than needed. Anytime: bounded by the call's time budget.
    """
    for depth in range(2, move_limit(planner, call) + 1):
        if call.out_of_time() or call.p_opt.found:
            return
        search_moves(planner, call, depth)


def two_moves(planner: WuLevihnPlanner, call: Call) -> None:
    """Plans of exactly two moves (:func:`search_moves` at depth 2)."""
    search_moves(planner, call, 2)


def search_moves(planner: WuLevihnPlanner, call: Call, depth: int) -> None:
    """Plans moving at most ``depth`` (>= 2) obstacles whose first move is any candidate.

    For each candidate ``o1`` (sorted by its lower bound) and action, the
    placements that pass ``not-in-taboo`` and open a keyhole (the robot, from where
    the move ends, reaches a free-space component, the goal or a ``q_manip`` of another
    candidate it could not reach before, :mod:`~snamo.planners.components`; at most
    :data:`PLACEMENTS` per action, see :func:`pick_placements`: a later move may need
    the room a longer one leaves) are tried as a first move; from each, a nested
    make-plan in ``w`` with ``o1`` moved (``o1``
    no longer a candidate) of at most ``depth - 1`` moves gives the rest. Bounded by
    the best plan so far (``C_est`` with the Euclidean or the field bound) and by
    the call's time budget. Sets ``call.p_opt`` when it finds a plan.
    """
    cfg, r = planner.config, planner.robot.radius
    k, index = call.knowledge, call.index
    shared = shared_goal_field(planner.gw, call)
    if shared is None or call.robot_field is None or call.start_cell is None:
        return
    candidates = [
        o for o in k.obstacles.values() if o.id not in call.exclude and planner.is_candidate(k, o)
    ]
    candidates.sort(key=lambda o: planner._lower_bound(call, o))
    best = Plan(reason=f"no plan found moving at most {depth} obstacles")
    gx, gy = call.q_goal.x, call.q_goal.y
    frame = planner.gw.frame
    placements = PLACEMENTS if depth <= 2 else PLACEMENTS_DEEP
    unopened = UNOPENED if depth <= 2 else 0  # deeper: too many nested plans
    grid = planner.gw.grid
    before = label_free(grid.occ)
    own = label_near(before, frame, *call.q_r.xy)
    targets = grasp_targets(planner, call, candidates, before, own)
    for o1 in candidates:
        io = index.obstacle_index(o1.id)
        verts = ccw_vertices(o1.polygon)
        shrunk_v = shrunk_vertices(o1.polygon)
        key = OBST + o1.id
        unknown = cfg.social_movability and o1.cls is None
        allow_pull = not k.push_only(o1)
        prisk = planner.push_risk(call, o1.id)  # robust: expected cost beyond success
        for act in affordable_actions(o1, r, cfg.manip_clearance, cfg.push_step, allow_pull):
            if call.out_of_time():
                break
            q_m = act.q_manip
            if not index.in_bounds(q_m.x, q_m.y, 0.0) or not index.disc_free(q_m.x, q_m.y, io):
                continue
            leg = Leg.of(planner.gw, call, act)
            if leg is None:
                continue
            if unknown and not _observe_first(planner, call, leg, verts, act.q_manip, best.cost):
                continue
            ux, uy = act.direction
            steps: list[tuple[float, float]] = []  # (length, social) of each placement
            for st in planner.push_steps(call, io, shrunk_v, act, shared.lower, o1.polygon):
                dist = st.dist
                sx, sy = q_m.x + ux * dist, q_m.y + uy * dist
                so_far = leg.cost + cfg.push_cost * dist
                if not st.ok or so_far + math.hypot(sx - gx, sy - gy) >= best.cost:
                    break
                if cfg.social_placement and not st.not_taboo:
                    continue
                cx, cy = frame.world_to_cell(sx, sy)
                lb = shared.lower[cy, cx] - SHARED_SLACK_CELLS * frame.resolution
                if math.isfinite(lb) and so_far + st.social + lb < best.cost:
                    steps.append((dist, st.social))

            others = [t for oid, t in targets.items() if oid != o1.id]
            far = np.concatenate(others) if others else np.zeros((0, 2), dtype=np.int64)
            opens = Keyhole(grid, key, verts, q_m, act.direction, before, own, call.q_goal.xy, far)
            for dist, social in pick_placements(steps, opens, placements, unopened):
                if call.out_of_time():
                    break
                sx, sy = q_m.x + ux * dist, q_m.y + uy * dist
                unc = 0.0 if prisk is None else float(prisk.expected_extra(dist))
                so_far = leg.cost + cfg.push_cost * dist + social + unc
                if so_far + math.hypot(sx - gx, sy - gy) >= best.cost:
                    continue
                moved = verts + (ux * dist, uy * dist)
                rest = after_first_move(planner, call, o1, moved, Pose(sx, sy, q_m.yaw), depth)
                c1 = None
                if rest is not None and so_far + rest.cost < best.cost:
                    c1 = leg.materialise(planner.gw, call)
                if rest is not None and c1 is not None:
                    c2 = straight(Kind.PUSH, q_m.xy, (sx, sy), cfg.push_cost, q_m.yaw)
                    first = [c for c in (leg.c0, c1, c2) if c is not None]
                    best = Plan(
                        [*first, *rest.components],
                        obstacle_id=o1.id,
                        action=act,
                        push_distance=dist,
                        reason=f"{act.mode} {o1.id} {dist:.2f} m, then {rest.reason}",
                        follow_up=rest,
                        social_cost=social + rest.social_cost,
                        uncertainty_cost=unc + rest.uncertainty_cost,
                    )
    if best.found and best.cost < call.p_opt.cost:
        call.p_opt = best


@dataclass(frozen=True)
class Keyhole:
    """Does a move of ``length`` along ``direction`` open a keyhole: the robot, where
    the move ends, reaches a component of ``before`` other than its own (``own``)?"""

    grid: OccupancyGrid
    key: str
    verts: np.ndarray
    q_manip: Pose
    direction: tuple[float, float]
    before: np.ndarray
    own: int
    goal: tuple[float, float]
    #: Cells where the robot must stand to move another candidate, unreachable before.
    targets: np.ndarray

    def __call__(self, length: float) -> bool:
        ux, uy = self.direction
        grid, q = self.grid, self.q_manip
        saved = grid.set_mask(self.key, grid.mask_for(self.verts + (ux * length, uy * length)))
        try:
            x, y = q.x + ux * length, q.y + uy * length
            opened = joined(
                self.before, grid.occ, grid.frame, x, y, self.own, self.goal, self.targets
            )
            return bool(opened)
        finally:
            grid.restore(self.key, saved)


def grasp_targets(
    planner: WuLevihnPlanner,
    call: Call,
    candidates: list[KnownObstacle],
    before: np.ndarray,
    own: int,
) -> dict[str, np.ndarray]:
    """Per candidate, the cells of its actions' ``q_manip`` the robot cannot reach now
    (free cells of another component, or blocked ones: an obstacle in the way)."""
    frame = planner.gw.frame
    out: dict[str, np.ndarray] = {}
    for o in candidates:
        acts = planner._actions(o, not call.knowledge.push_only(o))
        if not acts:
            out[o.id] = np.zeros((0, 2), dtype=np.int64)
            continue
        pts = np.array([a.q_manip.xy for a in acts], dtype=np.float64)
        cells = frame.worlds_to_cells(pts)
        far = before[cells[:, 1], cells[:, 0]] != own
        out[o.id] = np.asarray(cells[far], dtype=np.int64).reshape(-1, 2)
    return out


def pick_placements(
    steps: list[tuple[float, float]], opens: Callable[[float], bool], n: int, unopened: int = 0
) -> list[tuple[float, float]]:
    """At most ``n`` of an action's placements ``(length, social)`` (in push order) to try
    as a first move: the shortest that opens a keyhole, the longest (the most room for
    the later moves), and evenly spaced ones between, each checked with ``opens``.
    When none opens a keyhole, the move may still make room for a later one (an
    obstacle standing where another must be pushed): ``unopened`` of them, the
    longest and evenly spaced shorter ones."""
    first = next((i for i, (d, _) in enumerate(steps) if opens(d)), None)
    if first is None:
        if not steps or unopened < 1:
            return []
        picks = np.unique(np.linspace(len(steps) - 1, 0, unopened + 1)[:unopened].round())
        return [steps[int(i)] for i in picks[::-1]]
    out = [steps[first]]
    rest = steps[first + 1 :]
    if rest and n > 1:
        picks = np.unique(np.linspace(len(rest) - 1, 0, n - 1).round().astype(int))[::-1]
        out += [rest[i] for i in picks if opens(rest[i][0])]
    return out


def _observe_first(
    planner: WuLevihnPlanner,
    call: Call,
    leg: Leg,
    verts: np.ndarray,
    q_m: Pose,
    bound: float,
) -> bool:
    """An unidentified first obstacle: ``c0`` to where the semantic sensor sees it whole,
    then ``c1`` (as make-plan-for-obstacle does); the leg carries both. False: none."""
    gw = planner.gw
    c1 = leg.materialise(gw, call)
    if c1 is None:
        return False
    obs = get_last_look_q(c1, verts, planner.robot.semantic)
    if obs is None:
        assert call.robot_field is not None
        obs = compute_c0_c1(
            gw.grid, gw.search, verts, planner.robot.semantic, call.q_r.xy, q_m.xy, q_m.yaw,
            call.robot_field, bound, call.index.segment_clear,
        )  # fmt: skip
    if obs is None:
        return False
    leg.c0, leg.c1 = obs.c0, obs.c1
    leg.cost = obs.c0.cost + obs.c1.cost
    return True


def after_first_move(
    planner: WuLevihnPlanner,
    call: Call,
    o1: KnownObstacle,
    moved: np.ndarray,
    q_sim: Pose,
    depth: int = 2,
) -> Plan | None:
    """A nested make-plan from ``q_sim`` with ``o1`` at ``moved``: one move, and, when
    none exists and ``depth > 2``, plans of up to ``depth - 1`` moves."""
    k2 = call.knowledge.copy()
    k2.obstacles[o1.id] = replace(o1, polygon=shapely.polygons(moved))
    nested = planner._new_call(
        k2, q_sim, call.q_goal, call.deadline, call.exclude | {o1.id}, call.stats
    )
    try:
        planner._plan_in(nested)
        for d in range(2, depth):
            if nested.p_opt.found or nested.out_of_time():
                break
            search_moves(planner, nested, d)
    finally:
        planner.gw.sync(call.knowledge)  # o1 back where it is in w
        call.timed_out = call.timed_out or nested.timed_out
    return nested.p_opt if nested.p_opt.found else None
