"""Plans of several moves: an extension beyond the paper (``PlannerConfig.max_moves``).

The paper's planner moves one obstacle per plan (class L1, as Wu & Levihn). When
no such plan exists, :func:`many_moves` searches plans moving two obstacles in
sequence, then three, ... (iterative deepening) up to ``max_moves`` (0: as many as
there are candidates). A plan of ``n`` moves is a first move and, from where it
ends, a nested make-plan of at most ``n - 1`` moves in ``w`` with the first
obstacle moved, which may push it again (``move_again``; off: every obstacle moved
at most once, Stilman's class LP1): the social
rules apply to every move (white-list and identification, no end in a taboo
zone, the social placement cost, the observation detour ``c0`` of a first move
whose obstacle is not identified yet) and a move never leaves its obstacle where
the later moves fail (they are planned with it there). The simulator executes
the first move, then re-plans (the notes: a new plan after each push), which
finds the next one.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np
import shapely

from snamo.geometry import Pose, wrap_angle
from snamo.grid.occupancy import OccupancyGrid
from snamo.planners.actions import affordable_actions, ccw_vertices
from snamo.planners.call import Call
from snamo.planners.components import joined_in, label_free, label_near
from snamo.planners.context import OBST
from snamo.planners.fields import SHARED_SLACK_CELLS, Leg, shared_goal_field
from snamo.planners.plan import Action, Component, Kind, Plan
from snamo.planners.social import compute_c0_c1, get_last_look_q
from snamo.planners.transit import straight
from snamo.world.knowledge import KnownObstacle
from snamo.world.sweep import rotate_points, rotation_points, shrunk_vertices

if TYPE_CHECKING:  # the planner core never imports this module: it is plugged in
    from snamo.planners.wu_levihn import WuLevihnPlanner

#: An action's placements ``(push length, social cost)``, in push order.
Placements = list[tuple[float, float]]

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
    # At least 2: a first move the one-move planner does not try (a turn, a move that
    # only makes room) then the rest, even with a single candidate.
    return max(2, sum(1 for o in k.obstacles.values() if planner.is_candidate(k, o)))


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
    make-plan in ``w`` with ``o1`` moved (with ``move_again`` still a candidate, else
    no longer one) of at most ``depth - 1`` moves gives the rest. First moves
    that open no keyhole (they may only make room for a later move: :data:`UNOPENED`
    per action, two-move searches only) are tried after every candidate's opening ones,
    so that they never use up the budget before a move that opens a keyhole is tried;
    with ``move_again``, those whose only keyhole is a grasp of ``o1`` itself the robot
    could not reach before (moved with it) come last. Bounded by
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
    grasps = grasp_points(planner, call, candidates, before, own)
    targets = {oid: frame.worlds_to_cells(p) for oid, p in grasps.items()}
    # move_again: a first move after which the robot reaches a place to move the same
    # obstacle from that it could not reach before (moved with the obstacle) opens a
    # keyhole too: the obstacle may then be pushed again, another way.
    own_grasps = grasps if cfg.move_again else {}
    turning = cfg.rotations  # turns of a held obstacle (off by default, as the paper)
    unit = math.radians(cfg.rotation_unit_deg)
    # First moves that open a keyhole, over every candidate, before those that do not
    # (only room made for a later move): these are tried last, if time remains.
    deferred: list[tuple[KnownObstacle, Action, Leg, Placements]] = []
    # move_again: first moves whose only keyhole is a grasp of the same obstacle the
    # robot could not reach before, tried last (after the unopened ones), so that the
    # plans found without them are found as soon, within the same budget.
    regrasp: list[tuple[KnownObstacle, Action, Leg, Placements]] = []
    looked: dict[int, bool] = {}  # per leg: its observation detour found (unidentified o1)
    # robust: the margin a first move keeps, per (action, length) (penalty, sigma kept)
    margin_of: dict[tuple[int, float], tuple[float, float | None]] = {}
    # The legs and actions those id() keys name, held for the whole search: an object
    # freed mid-search may give its id to a new one, which would read the old's entry.
    held: list[object] = []

    def try_first(
        o1: KnownObstacle, act: Action, leg: Leg, picks: Placements, turns: Sequence[Turn] = ()
    ) -> None:
        nonlocal best
        q_m = act.q_manip
        ux, uy = act.direction
        verts = ccw_vertices(o1.polygon)
        if cfg.social_movability and o1.cls is None:
            # The observation detour, only for an action with first moves to try (the
            # placements were chosen with c1 alone, a lower bound of c0 + c1).
            if id(leg) not in looked:
                held.append(leg)
                looked[id(leg)] = _observe_first(planner, call, leg, verts, q_m, best.cost)
            if not looked[id(leg)]:
                return
        tried = [Turn(d, 0, 0.0, soc, verts + (ux * d, uy * d)) for d, soc in picks]
        prisk = planner.push_risk(call, o1.id)  # robust: expected cost beyond success
        for t in [*tried, *turns]:
            if call.out_of_time():
                break
            dist, social = t.dist, t.social
            plain = t.units == 0  # a turned placement has its own checks, no margin
            pen, kept_k = margin_of.get((id(act), dist), (0.0, None)) if plain else (0.0, None)
            sx, sy = q_m.x + ux * dist, q_m.y + uy * dist
            unc = 0.0 if prisk is None else float(prisk.expected_extra(dist))
            so_far = leg.cost + cfg.push_cost * dist + t.cost + social + unc
            if so_far + math.hypot(sx - gx, sy - gy) >= best.cost:
                continue
            yaw = wrap_angle(q_m.yaw + t.units * unit)
            rest = after_first_move(
                planner, call, o1, t.verts, Pose(sx, sy, yaw), depth, best.cost - so_far
            )
            c1 = None
            if rest is not None and so_far + rest.cost < best.cost:
                c1 = leg.materialise(planner.gw, call)
            if rest is not None and c1 is not None:
                c2 = straight(Kind.PUSH, q_m.xy, (sx, sy), cfg.push_cost, q_m.yaw)
                what = f"{act.mode} {o1.id} {dist:.2f} m"
                if t.units:
                    c2 = turn_component(c2, q_m.yaw, t.units, unit, t.cost)
                    deg = f"{math.degrees(t.units * unit):+.0f} deg"
                    what = f"{what} and turn it {deg}" if dist > 0 else f"turn {o1.id} {deg}"
                first = [c for c in (leg.c0, c1, c2) if c is not None]
                best = Plan(
                    [*first, *rest.components],
                    obstacle_id=o1.id,
                    action=act,
                    push_distance=dist,
                    reason=f"{what}, then {rest.reason}",
                    follow_up=rest,
                    social_cost=social - pen + rest.social_cost,
                    uncertainty_cost=unc + rest.uncertainty_cost,
                    margin_cost=pen + rest.margin_cost,
                    margin_k=_least(kept_k, rest.margin_k),
                )

    for o1 in candidates:
        io = index.obstacle_index(o1.id)
        verts = ccw_vertices(o1.polygon)
        shrunk_v = shrunk_vertices(o1.polygon)
        key = OBST + o1.id
        allow_pull = not k.push_only(o1)
        for act in affordable_actions(o1, r, cfg.manip_clearance, cfg.push_step, allow_pull):
            if call.out_of_time():
                break
            q_m = act.q_manip
            if not index.in_bounds(q_m.x, q_m.y, 0.0) or not index.disc_free(q_m.x, q_m.y, io):
                continue
            leg = Leg.of(planner.gw, call, act)
            if leg is None:
                continue
            ux, uy = act.direction
            steps: list[tuple[float, float]] = []  # (length, social) of each placement
            prisk1 = planner.push_risk(call, o1.id)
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
                pen, kept_k = planner.margin_terms(prisk1, st.kept)  # robust: 0 when kept
                if math.isfinite(lb) and so_far + st.social + pen + lb < best.cost:
                    steps.append((dist, st.social + pen))  # ranked with the penalty
                    if kept_k is not None:
                        held.append(act)
                        margin_of[(id(act), dist)] = (pen, kept_k)

            others = [t for oid, t in targets.items() if oid != o1.id]
            far = np.concatenate(others) if others else np.zeros((0, 2), dtype=np.int64)
            mine = own_grasps.get(o1.id, NO_POINTS)
            opens = Keyhole(
                grid, key, verts, q_m, act.direction, before, own, call.q_goal.xy, far, mine
            )
            picks = pick_placements(steps, opens, placements)
            turns: list[Turn] = []
            if turning and allow_pull:  # a turn needs a grasp: never a push-only obstacle
                dists = [0.0, *(d for d, _ in picks)]
                turns = turned_placements(planner, call, o1, io, act, dists, steps, opens)
            if picks or turns:
                try_first(o1, act, leg, picks, turns)
                continue
            # the labellings of the first pass are kept (opens.memo): none is made again
            again = pick_placements(steps, opens.again, placements) if len(mine) else []
            if again:  # it only lets the robot get at o1 another way: last
                regrasp.append((o1, act, leg, again))
            elif unopened > 0 and steps:
                deferred.append((o1, act, leg, unopened_placements(steps, unopened)))
    for o1, act, leg, picks in [*deferred, *regrasp]:
        if call.out_of_time():
            break
        try_first(o1, act, leg, picks)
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
    #: ``move_again``: points (world) where the robot must stand to move this obstacle,
    #: unreachable before; moved with it, reaching one opens a keyhole too (:meth:`again`).
    own_grasps: np.ndarray
    #: Per length, :meth:`answer`'s (each a labelling of the whole grid: asked once).
    memo: dict[float, tuple[bool, bool]] = field(default_factory=dict, compare=False)

    def __call__(self, length: float) -> bool:
        return self.answer(length)[0]

    def again(self, length: float) -> bool:
        """Does the move open a keyhole, or let the robot reach one of ``own_grasps``?"""
        opened, own = self.answer(length)
        return opened or own

    def answer(self, length: float) -> tuple[bool, bool]:
        """``(opens a keyhole, reaches one of own_grasps)`` for a move of ``length``."""
        hit = self.memo.get(length)
        if hit is None:
            ux, uy = self.direction
            q = self.q_manip
            shift = (ux * length, uy * length)
            hit = self._at(self.verts + shift, q.x + shift[0], q.y + shift[1], shift)
            self.memo[length] = hit
        return hit

    def at(self, moved: np.ndarray, x: float, y: float) -> bool:
        """The same question for the obstacle at ``moved`` (vertices) and the robot at
        (x, y): a push then a turn (its own grasps are not followed then)."""
        return self._at(moved, x, y, None)[0]

    def _at(
        self, moved: np.ndarray, x: float, y: float, shift: tuple[float, float] | None
    ) -> tuple[bool, bool]:
        grid = self.grid
        saved = grid.set_mask(self.key, grid.mask_for(moved))
        try:
            after = label_free(grid.occ)
            lab = label_near(after, grid.frame, x, y)
            opened = joined_in(self.before, after, lab, grid.frame, self.own, self.goal,
                               self.targets)  # fmt: skip
            own = False
            if shift is not None and lab != 0 and len(self.own_grasps):
                cells = grid.frame.worlds_to_cells(self.own_grasps + shift)
                own = bool(np.any(after[cells[:, 1], cells[:, 0]] == lab))
            return bool(opened), own
        finally:
            grid.restore(self.key, saved)


@dataclass(frozen=True)
class Turn:
    """A first move that pushes (or pulls) ``dist`` then turns the held obstacle by
    ``units`` rotation units (signed; 0: no turn) about the robot: its extra cost
    (``rotation_unit_cost`` steps per unit, times ``push_cost``), the social cost of
    where it ends and its vertices there."""

    dist: float
    units: int
    cost: float
    social: float
    verts: np.ndarray


#: The largest turn of a first move each way (degrees).
MAX_TURN_DEG = 90.0
#: Turned first moves tried per action (per direction the least turn opening a keyhole).
TURNS = 2


def turned_placements(
    planner: WuLevihnPlanner,
    call: Call,
    o1: KnownObstacle,
    io: int,
    act: Action,
    dists: list[float],
    steps: Placements,
    opens: Keyhole,
) -> list[Turn]:
    """With ``rotations`` on: first moves that push ``o1`` by one of ``dists`` (0: turn
    at the grasp; the longest valid push of ``steps`` is added), then turn it held,
    by whole rotation units each way up to :data:`MAX_TURN_DEG`. Each unit's sweep is
    checked by the executor's rule (:func:`~snamo.world.sweep.rotation_points` of the
    shrunk footprint about the robot: it meets no other known entity, the obstacle
    stays in bounds); the footprint after the turn must pass ``not-in-taboo`` (social
    placement) and open a keyhole. At most :data:`TURNS`: per direction the least
    turn, from the shortest push, that does."""
    cfg = planner.config
    unit = math.radians(cfg.rotation_unit_deg)
    n_max = max(1, int(MAX_TURN_DEG / cfg.rotation_unit_deg + 1e-9))
    unit_cost = cfg.rotation_unit_cost * cfg.push_step * cfg.push_cost
    q_m, (ux, uy) = act.q_manip, act.direction
    index = call.index
    xmin, ymin, xmax, ymax = index.bounds
    verts0, shrunk0 = ccw_vertices(o1.polygon), shrunk_vertices(o1.polygon)
    valid = {round(d, 9) for d, _ in steps} | {0.0}
    last = {round(steps[-1][0], 9)} if steps else set()
    todo = sorted({round(d, 9) for d in dists} | last)
    out: list[Turn] = []
    for sign in (1, -1):
        for dist in todo:
            if dist not in valid or call.out_of_time():
                continue  # only from a push the simulation found valid (or none)
            sx, sy = q_m.x + ux * dist, q_m.y + uy * dist
            v, sv = verts0 + (ux * dist, uy * dist), shrunk0 + (ux * dist, uy * dist)
            found = None
            for j in range(1, n_max + 1):
                pts = rotation_points(sv, sx, sy, sign * unit)
                hull = shapely.convex_hull(shapely.multipoints(pts))
                hits = np.atleast_1d(index.tree.query(hull, predicate="intersects"))
                v = rotate_points(v, sx, sy, sign * unit)
                sv = rotate_points(sv, sx, sy, sign * unit)
                inside = (
                    v[:, 0].min() >= xmin and v[:, 1].min() >= ymin
                    and v[:, 0].max() <= xmax and v[:, 1].max() <= ymax
                )  # fmt: skip
                if not inside or any(int(h) != io for h in hits):
                    break  # this unit's sweep meets something: no larger turn either
                shrunk = shapely.polygons(sv)
                if cfg.social_placement and not call.taboo.not_in_taboo(np.array([shrunk]))[0]:
                    continue
                if opens.at(v, sx, sy):
                    found = (j, v.copy())
                    break
            if found is not None:
                j, vt = found
                social = 0.0
                if call.social is not None:
                    cost = call.social.placement_cost([shapely.polygons(vt)])
                    social = cfg.social_weight * float(cost[0])
                out.append(Turn(dist, sign * j, j * unit_cost, social, vt))
                break
    return out[:TURNS]


def turn_component(c2: Component, yaw: float, units: int, unit: float, cost: float) -> Component:
    """The push component ``c2`` followed by a turn of ``units`` rotation units in place,
    holding the obstacle: a transfer (a push component with headings, as ``stilman``'s),
    which the simulator executes and sweeps by the one rule."""
    end = c2.points[-1]
    sign = 1 if units > 0 else -1
    yaws = [yaw, yaw] + [wrap_angle(yaw + sign * unit * j) for j in range(1, abs(units) + 1)]
    pts = np.vstack([c2.points[:1], np.repeat(end[None, :], 1 + abs(units), axis=0)])
    return Component(Kind.PUSH, pts, c2.length, c2.cost + cost, yaws[-1], np.array(yaws))


#: No points (an ``(0, 2)`` array of world coordinates).
NO_POINTS = np.zeros((0, 2), dtype=np.float64)


def grasp_points(
    planner: WuLevihnPlanner,
    call: Call,
    candidates: list[KnownObstacle],
    before: np.ndarray,
    own: int,
) -> dict[str, np.ndarray]:
    """Per candidate, its actions' ``q_manip`` (world points) the robot cannot reach now
    (in free cells of another component, or blocked ones: an obstacle in the way)."""
    frame = planner.gw.frame
    out: dict[str, np.ndarray] = {}
    for o in candidates:
        acts = planner._actions(o, not call.knowledge.push_only(o))
        if not acts:
            out[o.id] = NO_POINTS
            continue
        pts = np.array([a.q_manip.xy for a in acts], dtype=np.float64)
        cells = frame.worlds_to_cells(pts)
        out[o.id] = pts[before[cells[:, 1], cells[:, 0]] != own].reshape(-1, 2)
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
        return unopened_placements(steps, unopened)
    out = [steps[first]]
    rest = steps[first + 1 :]
    if rest and n > 1:
        picks = np.unique(np.linspace(len(rest) - 1, 0, n - 1).round().astype(int))[::-1]
        out += [rest[i] for i in picks if opens(rest[i][0])]
    return out


def unopened_placements(steps: Placements, unopened: int) -> Placements:
    """``unopened`` placements of an action none of which opens a keyhole: the longest
    and evenly spaced shorter ones (:func:`pick_placements`)."""
    if not steps or unopened < 1:
        return []
    picks = np.unique(np.linspace(len(steps) - 1, 0, unopened + 1)[:unopened].round())
    return [steps[int(i)] for i in picks[::-1]]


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
    ceiling: float = math.inf,
) -> Plan | None:
    """A nested make-plan from ``q_sim`` with ``o1`` at ``moved``: one move, and, when
    none exists and ``depth > 2``, plans of up to ``depth - 1`` moves. ``ceiling``: the
    cost from which its plans are of no use (the best plan so far, less the first
    move's cost): the field from ``q_sim``, a Dijkstra, stops there."""
    k2 = call.knowledge.copy()
    k2.obstacles[o1.id] = replace(o1, polygon=shapely.polygons(moved))
    # move_again: o1 stays a candidate of the later moves (pushed again, in another
    # direction); else every obstacle is moved at most once (Stilman's class LP1).
    exclude = call.exclude if planner.config.move_again else call.exclude | {o1.id}
    nested = planner._new_call(k2, q_sim, call.q_goal, call.deadline, exclude, call.stats)
    nested.nested = True
    nested.ceiling = ceiling
    cache = planner.nested_step_cache
    if cache is not None:
        # The step checks of the last nested call, less those near what differs here
        # (o1 elsewhere): the same goal and zones as the outer call.
        cache.sync(k2, call.q_goal.xy, k2.taboo_zones + planner._auto_taboo)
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


def _least(a: float | None, b: float | None) -> float | None:
    """The smaller of two kept margins (None: not robust, or no placement)."""
    if a is None or b is None:
        return a if b is None else b
    return min(a, b)
