"""Plan validity during execution (notes, section 3): is the rest of the plan still
valid in what the robot now knows?

Checked whenever the knowledge changed. A plan becomes invalid when its
remaining path meets a known entity, when the obstacle to move became
unmovable, unidentifiable or blacklisted, when its perceived shape moved the
action's ``q_manip``, or (social placement) when the grown outline of the
obstacle would end the push in a taboo zone. Mid-push, only the push itself
can invalidate the plan (stopping halfway could leave the obstacle in a zone
it is being pushed through), with one exception: the push is stopped before
the obstacle enters a zone its end placement would no longer leave.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import shapely
from shapely.geometry import Point, Polygon

from snamo.geometry import CONTACT_TOL, PieceTree, Pose, wrap_angle
from snamo.planners.lookahead import UNOBSERVED_PLACEMENT, entry_distance, needs_look
from snamo.planners.plan import Kind, Plan
from snamo.sim.motion import Motion
from snamo.world.chain import known_chain_push
from snamo.world.knowledge import Knowledge, KnownObstacle, Movability
from snamo.world.sweep import rotate_about, swept_footprint, swept_rotation

if TYPE_CHECKING:
    from snamo.sim.robot import Robot

#: Slack of the plan-validity check beyond the contact tolerance: floating-point
#: noise only. The planner keeps its paths (grid paths, the segments joining exact
#: end points to the grid, pushes) clear by the contact tolerance, and execution
#: tolerates exactly that: a path that grazes a known obstacle more is invalid.
VALIDITY_SLACK = 1e-6

#: Re-plan reasons that stop a push halfway because of something the robot learned.
PUSH_BLOCKED = "push blocked"
TABOO_PLACEMENT = "taboo placement"


@dataclass
class Exec:
    """The plan being executed and where we are in it."""

    record: int  # index in trace.plans
    plan: Plan
    motions: list[Motion]
    i: int = 0
    pushing: bool = False
    expected: Polygon | None = None  # the pushed obstacle's polygon as the robot moved it
    #: The observation component c0 ended at the last step.
    looked: bool = False
    #: Noisy pushes (issue 23, :mod:`snamo.sim.push_noise`): the randomness of the push
    #: under way (drawn at its first step), the metres pushed so far, the pushed
    #: obstacle's known polygon when it started (where the plan moves it from), and the
    #: plan's end placement of it (what the placement promise checks under noise).
    draw: Any = None
    pushed: float = 0.0
    push_start: Polygon | None = None
    planned_end: Polygon | None = None
    #: The closed loop found the pushed obstacle beyond the drift tolerance.
    drifted: bool = False
    #: Steering the push under way (:class:`snamo.sim.steering.Steering`; None: the
    #: robot only re-centres) and ``c**2`` of the true footprint's limit surface (how
    #: pushing it off its centre turns it, :func:`snamo.sim.steering.offset_turn`).
    steer: Any = None
    push_c2: float = 1.0
    #: The obstacles the push under way pushed ahead of it (a chain push, issue 21).
    chain_moved: list[str] = field(default_factory=list)

    @property
    def done(self) -> bool:
        return self.i >= len(self.motions)

    @property
    def current(self) -> Motion:
        return self.motions[self.i]

    def push_index(self) -> int:
        for j, m in enumerate(self.motions):
            if m.op in ("push", "turn"):
                return j
        return -1

    def finishing_push(self, over: int, step_length: float) -> bool:
        """Past the step limit by ``over`` steps: is a push under way that must be
        finished first? A push stopped halfway could leave its obstacle in a taboo zone
        it is crossing, and a push is bounded: it gets at most twice its planned steps
        beyond the limit (several robots: waits count), then the limit holds anyway."""
        if not self.pushing:
            return False
        planned = math.ceil(self.plan.push_distance / step_length - 1e-9)
        return over < 2 * max(planned, 1)

    def has_turns(self) -> bool:
        """Does the rest of the plan turn a held obstacle (a ``stilman`` transfer)?"""
        return any(m.op == "turn" for m in self.motions[self.i :])

    def push_span(
        self, x: float, y: float
    ) -> tuple[tuple[float, float], tuple[float, float]] | None:
        """(from, to) of the rest of the push, for the robot at (x, y); None if no push left."""
        start = (x, y)
        for m in self.motions[self.i :]:
            if m.op == "push":
                return (start, (m.x, m.y))
            if m.op == "move":
                start = (m.x, m.y)
        return None


class FailedLooks:
    """Observations that ended without identifying their obstacle (position, outline)."""

    def __init__(self, tol: float) -> None:
        self.tol = tol
        self._looks: dict[str, list[tuple[float, float, Polygon]]] = {}

    def record(self, oid: str, x: float, y: float, outline: Polygon) -> None:
        self._looks.setdefault(oid, []).append((x, y, outline))

    def repeated(self, plan: Plan, k: Knowledge) -> str | None:
        """The obstacle the plan would look at again from where a look already failed (within
        ``tol``), knowing nothing more of it (the plan's obstacle, or a body its chain push
        pushes ahead): the planner cannot identify it. Else None."""
        obs = next((c for c in plan.components if c.kind == Kind.OBSERVATION), None)
        if plan.obstacle_id is None or obs is None:
            return None
        ahead = plan.action.chained if plan.action is not None else ()  # a chain's bodies
        for oid in (plan.obstacle_id, *ahead):
            if oid not in self._looks or oid not in k.obstacles:
                continue
            (ox, oy), outline = obs.end, k.obstacles[oid].polygon
            for x, y, seen in self._looks[oid]:
                if seen is outline and math.hypot(ox - x, oy - y) <= self.tol + 1e-9:
                    return oid
        return None


class FailedGoals:
    """Goals whose plan was "no plan found", with what was known then.

    The planner is deterministic: planning again for the same goal from the same
    pose, with nothing new known (the same walls and obstacles, polygon for polygon,
    the same classes and marks, the same taboo zones), gives the same answer. So
    :meth:`known` answers such a re-plan at once with the plan that failed. A plan
    that ran out of time is not recorded (more time could find one).

    ``snamo.sim.planning.plan_once`` asks it before planning and records every answer; one
    instance per robot (its own goals and knowledge). With one robot a failed plan
    ends the goal, so it serves the diagnosis and, with several robots, the re-plans
    of a robot waiting for others (their discs are the same polygons while they stay).
    """

    def __init__(self) -> None:
        self._failed: dict[tuple[float, float, float], tuple[tuple[float, ...], tuple, Plan]] = {}

    @staticmethod
    def _seen(k: Knowledge) -> tuple:
        return (
            tuple(w.polygon for w in k.walls.values()),
            tuple(
                (o.id, o.polygon, o.cls, o.blacklisted, o.unidentifiable)
                for o in k.obstacles.values()
            ),
            tuple(z.polygon for z in k.taboo_zones),
            k.keep_clear,
        )

    @staticmethod
    def _same(a: tuple, b: tuple) -> bool:
        """Element by element, geometries by identity (a polygon is replaced, never
        edited, when the robot learns more of it)."""
        if len(a) != len(b):
            return False
        for x, y in zip(a, b, strict=True):
            if isinstance(x, tuple):
                if not isinstance(y, tuple) or not FailedGoals._same(x, y):
                    return False
            elif isinstance(x, str) or x is None or isinstance(x, bool):
                if x != y:
                    return False
            elif x is not y:
                return False
        return True

    def record(self, goal: Pose, pose: Pose, k: Knowledge, plan: Plan) -> None:
        key = (goal.x, goal.y, goal.yaw)
        if plan.found or plan.timed_out:
            self._failed.pop(key, None)
        else:
            self._failed[key] = ((pose.x, pose.y, pose.yaw), self._seen(k), plan)

    def known(self, goal: Pose, pose: Pose, k: Knowledge) -> Plan | None:
        """The failed plan of ``goal`` if nothing changed since (same pose, same knowledge)."""
        e = self._failed.get((goal.x, goal.y, goal.yaw))
        if e is None or e[0] != (pose.x, pose.y, pose.yaw):
            return None
        return e[2] if self._same(e[1], self._seen(k)) else None


#: Why a plan moving an obstacle cannot start (or go on), by its movability.
_NOT_PUSHABLE = {
    Movability.UNKNOWN: "not identified",
    Movability.UNIDENTIFIABLE: "unidentifiable",
    Movability.UNMOVABLE: "identified unmovable",
    Movability.BLACKLISTED: "failed push",
}


def not_pushable(sim: Robot, ex: Exec) -> str | None:
    """Under social movability, why the plan's obstacle, or a body its chain push may
    push ahead (``Action.chained``), may not be pushed now (or None)."""
    hit = unpushable_body(sim, ex)
    return None if hit is None else hit[1]


def unpushable_body(sim: Robot, ex: Exec) -> tuple[str, str] | None:
    """Under social movability, the first of the plan's obstacle and the bodies its
    chain push may push ahead that may not be pushed now, and why (or None)."""
    oid = ex.plan.obstacle_id
    if not sim.social_movability or oid is None:
        return None
    act = ex.plan.action
    for bid in (oid, *(act.chained if act is not None else ())):
        o = sim.knowledge.obstacles.get(bid)
        if o is None:
            return bid, "geometry change"
        why = _NOT_PUSHABLE.get(movability(sim, o))
        if why is not None:
            return bid, why
    return None


def movability(sim: Robot, o: KnownObstacle) -> Movability:
    """The run's planner's movability policy applied to ``o``."""
    if hasattr(sim.planner, "movability"):
        return sim.planner.movability(sim.knowledge, o)  # type: ignore[attr-defined]
    return sim.knowledge.social_movability(o)


def invalid_reason(sim: Robot, ex: Exec, new_ids: set[str]) -> str | None:
    """Why the remaining plan is no longer valid in ``w``, or None (notes, section 3)."""
    plan, k = ex.plan, sim.knowledge
    oid = plan.obstacle_id
    o = k.obstacles.get(oid) if oid is not None else None
    if oid is not None and not ex.pushing and ex.i <= ex.push_index():
        if o is None:
            return "geometry change"
        mov = movability(sim, o)
        if mov == Movability.BLACKLISTED:
            return "failed push"
        if mov == Movability.UNMOVABLE:
            return "identified unmovable"
        if mov == Movability.UNIDENTIFIABLE:
            return "unidentifiable"
        if o.polygon is not ex.expected:
            if not manip_still_valid(sim, ex, o):
                return "geometry change"
            if end_in_taboo(sim, ex, o):
                return TABOO_PLACEMENT
            ex.expected = o.polygon
    if ex.pushing and o is not None and o.polygon is not ex.expected:
        # The outline grew mid-push: re-check where the push now ends.
        if end_in_taboo(sim, ex, o):
            return TABOO_PLACEMENT
        ex.expected = o.polygon
    if remaining_collides(sim, ex):
        if ex.pushing:
            return PUSH_BLOCKED
        return "new obstacle" if new_ids else "geometry change"
    return None


def end_in_taboo(sim: Robot, ex: Exec, o: KnownObstacle) -> bool:
    """Social placement: would the rest of the push end with ``o``'s known outline in a zone?"""
    if not sim.social_placement:
        return False
    if ex.has_turns():
        held = held_rest(sim, ex, o.polygon)
        return held is not None and sim.taboo.intrusion_area(held.end) > 0.0
    span = ex.push_span(sim.pose.x, sim.pose.y)
    if span is None:
        return False
    (fx, fy), (tx, ty) = span
    end = shapely.transform(o.polygon, lambda c: c + (tx - fx, ty - fy))
    return sim.taboo.intrusion_area(end) > 0.0


def unobserved_placement(sim: Robot, ex: Exec) -> str | None:
    """At the end of an observation: the plan's push goes into a taboo zone over space
    still not observed (:mod:`snamo.planners.lookahead`: an identification look that
    did not also see it). The plan is then re-made, with a look of its own."""
    plan, k = ex.plan, sim.knowledge
    oid, act = plan.obstacle_id, plan.action
    if not sim.social_placement or oid is None or act is None or oid not in k.obstacles:
        return None
    ux, uy = act.direction
    d, q = plan.push_distance, act.q_manip
    sensor = sim.scenario.robot.geometric
    poly, res, step = k.obstacles[oid].polygon, sim.scenario.resolution, k.sense_step or act.step
    pose, sweep = (q.x, q.y, q.yaw), plan.margin_k is not None  # robust: the sweep too
    missing = needs_look(k, sim.taboo, sensor, poly, ux * d, uy * d, res, pose, step, sweep)
    return None if missing is None else UNOBSERVED_PLACEMENT


def entering_unobserved(sim: Robot, ex: Exec, nx: float, ny: float) -> str | None:
    """Before a push step to (nx, ny): would it carry the obstacle into a taboo zone
    that its footprint does not meet now, while the push's end placement is still not
    observed from where the robot sensed (``Knowledge.looks`` only), and the push is
    not recoverable from where the robot stands (an unknown obstacle on the unseen
    part of the rest of the sweep could stop it in the zone)? The executor's side of
    :mod:`snamo.planners.lookahead`: the planner predicted the looks of the push, this
    checks the ones the robot made. ``unobserved placement`` (the push stops before
    the obstacle enters the zone and the robot re-plans), or None."""
    plan, k, m = ex.plan, sim.knowledge, ex.current
    oid = m.obstacle
    if not sim.social_placement or oid is None or oid not in k.obstacles or m.op != "push":
        return None
    span = ex.push_span(sim.pose.x, sim.pose.y)
    if span is None or plan.action is None:
        return None
    (fx, fy), (tx, ty) = span
    poly = k.obstacles[oid].polygon
    sx, sy = nx - fx, ny - fy
    one = math.hypot(sx, sy)
    if one <= 0.0 or entry_distance(sim.taboo, poly, sx, sy, one) is None:
        return None  # this step enters no zone the obstacle is not in already
    sensor = sim.scenario.robot.geometric
    res = sim.scenario.resolution
    # From where the robot stands (its looks so far, this pose one of them): the
    # points of the end an unknown obstacle could not strand the obstacle at need none.
    here = (sim.pose.x, sim.pose.y, sim.pose.yaw)
    step = k.sense_step or plan.action.step
    sweep = plan.margin_k is not None  # a robust plan: what it sweeps in the zone too
    missing = needs_look(k, sim.taboo, sensor, poly, tx - fx, ty - fy, res, here, step, sweep)
    return None if missing is None else UNOBSERVED_PLACEMENT


def manip_still_valid(sim: Robot, ex: Exec, o: KnownObstacle) -> bool:
    """Does the refined obstacle still offer the plan's action from the same q_manip?

    The perceived polygon grows as more of it is seen; the plan stays valid
    while an edge with the same normal keeps ``q_manip`` within a tenth of
    the step length (notes, section 3: re-plan when q_manip moved).
    """
    from snamo.planners.wu_levihn import affordable_actions

    act = ex.plan.action
    if act is None:
        return False
    q = act.q_manip
    clearance = getattr(getattr(sim.planner, "config", None), "manip_clearance", 0.01)
    for a in affordable_actions(o, sim.radius, clearance, act.step, act.mode == "pull"):
        same_dir = abs(a.direction[0] - act.direction[0]) + abs(a.direction[1] - act.direction[1])
        if a.mode == act.mode and same_dir < 1e-6 and a.q_manip.distance(q) < 0.1 * act.step:
            return True
    return False


def remaining_collides(sim: Robot, ex: Exec) -> bool:
    """Does the rest of the plan now meet a known entity (exact polygons)?"""
    k = sim.knowledge
    oid = ex.plan.obstacle_id
    pre: list[tuple[float, float]] = [sim.pose.xy]
    post: list[tuple[float, float]] = []
    push: tuple[tuple[float, float], tuple[float, float]] | None = None
    for m in ex.motions[ex.i :]:
        if m.op == "rotate":
            continue
        if m.op == "push":
            push = (pre[-1], (m.x, m.y))
            post = [(m.x, m.y)]
        elif push is None:
            pre.append((m.x, m.y))
        else:
            post.append((m.x, m.y))
    geoms = [w.polygon for w in k.walls.values()]
    keys: list[str | None] = [None] * len(geoms)
    for o in k.obstacles.values():
        geoms.append(o.polygon)
        keys.append(o.id)
    if not geoms:
        return False
    tree = PieceTree(geoms)
    d = sim.radius - CONTACT_TOL - VALIDITY_SLACK

    def hits(path: list[tuple[float, float]], skip: str | None) -> bool:
        g = Point(path[0]) if len(path) == 1 else shapely.linestrings(path)
        return any(keys[int(i)] != skip or skip is None for i in tree.query(g, "dwithin", d))

    skip = oid if ex.pushing else None
    if ex.has_turns() and oid is not None and oid in k.obstacles:
        held = held_rest(sim, ex, k.obstacles[oid].polygon)
        if held is not None:
            return _transfer_collides(ex, held, tree, keys, oid, d, hits)
    if hits(pre, skip):
        return True
    if push is None or oid is None or oid not in k.obstacles:
        return False
    (fx, fy), (tx, ty) = push
    o_now = k.obstacles[oid].polygon
    o_end = shapely.transform(o_now, lambda c: c + (tx - fx, ty - fy))
    sweep = swept_footprint(o_now, tx - fx, ty - fy, CONTACT_TOL + VALIDITY_SLACK)
    chain = ex.plan.action.chained if ex.plan.action is not None else ()
    if any(keys[int(i)] not in {oid, *chain} for i in tree.query(sweep, "intersects")):
        return True
    if chain:
        res = known_chain_push(k, oid, chain, tx - fx, ty - fy)
        if res.short_of(math.hypot(tx - fx, ty - fy)):
            return True  # a chain push: what it pushes ahead meets what the robot knows now
        if _chain_robot_hits(k, res.length, res.pushed, (fx, fy), (tx, ty), d):
            return True
        ahead = {oid, *(n for n, _ in res.pushed)}
        if any(keys[int(i)] not in ahead for i in tree.query(
                shapely.linestrings([(fx, fy), (tx, ty)]), "dwithin", d)):  # fmt: skip
            return True
    elif hits([(fx, fy), (tx, ty)], oid):
        return True
    if ex.pushing:
        # Mid-push, only the push itself can invalidate the plan: stopping halfway
        # could leave the obstacle in a taboo zone it was being pushed through.
        # The rest is re-checked when the push ends (its last step changes w).
        return False
    return len(post) > 1 and (hits(post, oid) or shapely.linestrings(post).distance(o_end) < d)


def _chain_robot_hits(
    k: Knowledge,
    length: float,
    pushed: tuple[tuple[str, float], ...],
    start: tuple[float, float],
    end: tuple[float, float],
    d: float,
) -> bool:
    """Does the robot, pushing ``length`` from ``start`` to ``end``, come within ``d`` of
    a body the chain rule pushes ahead (``pushed``: name, displacement)? Each stays where
    it is until the held obstacle has moved ``length - displacement``, then moves with the
    robot: the robot's path up to there against where it is, its end against where the
    body ends (the robot crosses where a chained body was: issue 21,
    ``gen-r3-o10-8x8-s0-46.yaml#1``, where that read as a blocked push, step after step)."""
    (fx, fy), (tx, ty) = start, end
    ux, uy = (tx - fx) / length, (ty - fy) / length
    for name, disp in pushed:
        poly = k.obstacles[name].polygon
        a = max(0.0, length - disp)
        g = (
            Point(fx, fy)
            if a <= 0.0
            else shapely.linestrings([(fx, fy), (fx + a * ux, fy + a * uy)])
        )
        moved = shapely.transform(poly, lambda c, m=disp: c + (m * ux, m * uy))
        if shapely.dwithin(g, poly, d) or shapely.dwithin(Point(tx, ty), moved, d):
            return True
    return False


@dataclass
class HeldRest:
    """The rest of a transfer (``stilman``) simulated on a known outline: the robot's
    path before it, the held obstacle's swept footprints (shrunk by the validity
    tolerance, the planner's rule), the robot's translations holding it, the
    obstacle's end footprint and the robot's path after it."""

    pre: list[tuple[float, float]]
    sweeps: list[shapely.Geometry]
    segments: list[tuple[tuple[float, float], tuple[float, float]]]
    end: Polygon
    post: list[tuple[float, float]]


def held_rest(sim: Robot, ex: Exec, polygon: Polygon) -> HeldRest | None:
    """The rest of the plan's first transfer with the held obstacle's outline ``polygon``
    (where it is now); None if none is left."""
    x, y = sim.pose.x, sim.pose.y
    pre: list[tuple[float, float]] = [(x, y)]
    sweeps: list[shapely.Geometry] = []
    segments: list[tuple[tuple[float, float], tuple[float, float]]] = []
    post: list[tuple[float, float]] = []
    yaw, held, done = sim.pose.yaw, polygon, False
    tol = CONTACT_TOL + VALIDITY_SLACK
    for m in ex.motions[ex.i :]:
        if done:
            if m.op == "move":
                post.append((m.x, m.y))
            continue
        if m.op == "turn":
            d = wrap_angle(m.yaw - yaw)
            sweeps.append(swept_rotation(held, x, y, d, tol))
            held = rotate_about(held, x, y, d)
            yaw = m.yaw
        elif m.op == "push":
            dx, dy = m.x - x, m.y - y
            sweeps.append(swept_footprint(held, dx, dy, tol))
            held = shapely.transform(held, lambda c, dx=dx, dy=dy: c + (dx, dy))
            segments.append(((x, y), (m.x, m.y)))
            x, y = m.x, m.y
        else:
            if m.op == "move":
                pre.append((m.x, m.y))
                x, y = m.x, m.y
            yaw = m.yaw
            continue
        if m.end_of_component:
            done = True
            post = [(x, y)]
    if not sweeps:
        return None
    return HeldRest(pre, sweeps, segments, held, post)


def _transfer_collides(
    ex: Exec,
    held: HeldRest,
    tree: PieceTree,
    keys: list[str | None],
    oid: str,
    d: float,
    hits: Callable[[list[tuple[float, float]], str | None], bool],
) -> bool:
    """:func:`remaining_collides` for the rest of a transfer (``held``)."""
    if hits(held.pre, oid if ex.pushing else None):
        return True
    chained = {oid, *(ex.plan.action.chained if ex.plan.action is not None else ())}
    for sweep in held.sweeps:
        if any(keys[int(i)] not in chained for i in tree.query(sweep, "intersects")):
            return True
    if any(hits([a, b], oid) for a, b in held.segments):
        return True
    if ex.pushing:
        return False  # mid-transfer, as mid-push: the rest is re-checked when it ends
    post = held.post
    return len(post) > 1 and (hits(post, oid) or shapely.linestrings(post).distance(held.end) < d)
