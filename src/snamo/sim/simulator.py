"""make-and-execute-plan: the simulated robot's sense-plan-act loop (notes, section 3).

The simulator owns the true world; the robot owns its knowledge ``w``. Each
step: execute one primitive (at most one step long), sense, check the plan's
validity, re-plan when it became invalid. The true world is checked at every
step (:class:`SafetyViolation` on any overlap: a bug, never a silent pass).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
import shapely
from shapely import STRtree
from shapely.geometry import Point, Polygon

from snamo.geometry import CONTACT_TOL, Pose, wrap_angle
from snamo.planners import Planner, make_planner
from snamo.planners.plan import Kind, Plan
from snamo.planners.social import TabooLayer
from snamo.scenario.model import Scenario
from snamo.sim.motion import Motion, plan_motions
from snamo.sim.report import GoalReport, MovedObstacle, RunReport
from snamo.sim.sensors import Sensors
from snamo.sim.trace import PlanRecord, Step, Trace
from snamo.world.knowledge import Knowledge, KnownObstacle, Movability
from snamo.world.world import Wall, World

#: Slack of the plan-validity check beyond the contact tolerance: floating-point
#: noise only. The planner keeps its paths (grid paths, the segments joining exact
#: end points to the grid, pushes) clear by the contact tolerance, and execution
#: tolerates exactly that: a path that grazes a known obstacle more is invalid.
VALIDITY_SLACK = 1e-6


class SafetyViolation(RuntimeError):
    """The true world was violated (robot or pushed obstacle overlapping something)."""


@dataclass(frozen=True)
class SimOptions:
    step_length: float | None = None  # metres per step; None = the grid resolution
    rotation_step: float = math.radians(22.5)  # radians per step when turning in place
    speed: float = 0.5  # m/s, converts steps into simulation time
    occlusion: bool = False  # sensors: walls and obstacles hide what is behind them
    max_steps_per_goal: int = 20_000
    max_plans_per_goal: int = 200
    record_trace: bool = True


@dataclass
class RunResult:
    report: RunReport
    trace: Trace
    truth: World
    knowledge: Knowledge


@dataclass
class _Exec:
    """The plan being executed and where we are in it."""

    record: int  # index in trace.plans
    plan: Plan
    motions: list[Motion]
    i: int = 0
    pushing: bool = False
    expected: Polygon | None = None  # the pushed obstacle's polygon as the robot moved it

    @property
    def done(self) -> bool:
        return self.i >= len(self.motions)

    @property
    def current(self) -> Motion:
        return self.motions[self.i]


@dataclass
class _GoalState:
    report: GoalReport
    start_poly: dict[str, Polygon] = field(default_factory=dict)
    moved_ids: list[str] = field(default_factory=list)
    t0: float = 0.0


class Simulation:
    """One run of a scenario with one planner. Deterministic for a scenario and seed."""

    def __init__(
        self,
        scenario: Scenario,
        planner: str | None = None,
        seed: int = 0,
        options: SimOptions | None = None,
        **planner_overrides: object,
    ) -> None:
        from snamo.grid.warmup import warm_up

        warm_up()  # numba compilation or cache load, kept out of the reported timings
        self.scenario = scenario
        self.options = options or SimOptions()
        self.seed = seed
        self.planner_name = planner or scenario.planner.algorithm
        self.planner: Planner = make_planner(self.planner_name, scenario, **planner_overrides)
        r = scenario.robot
        self.radius = r.radius
        self.truth = scenario.world.copy()
        self.knowledge = Knowledge.seeded(
            self.truth, r.knows, r.movable_classes, r.push_only_classes
        )
        self.sensors = Sensors(
            r.geometric, r.semantic, self.truth, self.options.occlusion, scenario.resolution
        )
        self.pose = r.start
        self.step_length = self.options.step_length or scenario.resolution
        self.dt = self.step_length / self.options.speed
        self.taboo = TabooLayer(self.truth.taboo_zones)
        self.trace = Trace(scenario.name, self.planner_name, seed, self.dt)
        self.moved_ever: set[str] = set()
        self._step = 0
        self._reached: tuple[int, ...] = ()
        self._wall_tree = (
            STRtree([w.polygon for w in self.truth.walls]) if self.truth.walls else None
        )
        self._obst_ids: list[str] = []
        self._obst_tree: STRtree | None = None
        self._rebuild_truth_tree()
        self._snap_version = -1
        self._snap: dict[str, KnownObstacle] = {}
        #: Wall time spent per activity (seconds), for benchmarks.
        self.timings = {"planning": 0.0, "sensing": 0.0, "safety": 0.0, "validity": 0.0}

    # -- truth ----------------------------------------------------------------------------
    def _rebuild_truth_tree(self) -> None:
        """Index the true obstacles (after a push moved one); also the trace's snapshot."""
        self._truth_snap = {i: o.polygon for i, o in self.truth.obstacles.items()}
        self._obst_ids = list(self.truth.obstacles)
        polys = [self.truth.obstacles[i].polygon for i in self._obst_ids]
        self._obst_tree = STRtree(polys) if polys else None

    def _truth_hits_disc(self, geom: shapely.Geometry, exclude: str | None) -> list[str]:
        """True entities the robot disc swept along ``geom`` overlaps (contact allowed)."""
        d = self.radius - CONTACT_TOL
        out: list[str] = []
        if self._wall_tree is not None:
            for i in self._wall_tree.query(geom, predicate="dwithin", distance=d):
                out.append("wall:" + self.truth.walls[int(i)].id)
        if self._obst_tree is not None:
            for i in self._obst_tree.query(geom, predicate="dwithin", distance=d):
                oid = self._obst_ids[int(i)]
                if oid != exclude:
                    out.append(oid)
        return out

    def _truth_hits_poly(self, poly: shapely.Geometry, exclude: str) -> list[str]:
        """True entities a (shrunk) obstacle footprint or sweep intersects."""
        out: list[str] = []
        if self._wall_tree is not None:
            for i in self._wall_tree.query(poly, predicate="intersects"):
                out.append("wall:" + self.truth.walls[int(i)].id)
        if self._obst_tree is not None:
            for i in self._obst_tree.query(poly, predicate="intersects"):
                oid = self._obst_ids[int(i)]
                if oid != exclude:
                    out.append(oid)
        xmin, ymin, xmax, ymax = self.truth.bounds
        bx0, by0, bx1, by1 = poly.bounds
        if bx0 < xmin - 1e-9 or by0 < ymin - 1e-9 or bx1 > xmax + 1e-9 or by1 > ymax + 1e-9:
            out.append("bounds")
        return out

    def _check_safety(self, pushed: str | None) -> None:
        """The safety invariant on the true world, after every step."""
        t0 = time.perf_counter()
        try:
            self._safety(pushed)
        finally:
            self.timings["safety"] += time.perf_counter() - t0

    def _safety(self, pushed: str | None) -> None:
        hits = self._truth_hits_disc(Point(self.pose.x, self.pose.y), pushed)
        if hits:
            raise SafetyViolation(
                f"step {self._step}: robot at {self.pose} overlaps {', '.join(hits)} "
                f"(planner {self.planner_name}, scenario {self.scenario.name})"
            )
        if pushed is not None:
            shrunk = self.truth.obstacles[pushed].polygon.buffer(-CONTACT_TOL, join_style="mitre")
            hits = self._truth_hits_poly(shrunk, pushed)
            if hits:
                raise SafetyViolation(
                    f"step {self._step}: pushed obstacle {pushed} overlaps {', '.join(hits)}"
                )

    # -- sensing --------------------------------------------------------------------------
    def _sense(self) -> list[str]:
        t0 = time.perf_counter()
        res = self.sensors.sense(self.truth, self.knowledge, self.pose)
        self.timings["sensing"] += time.perf_counter() - t0
        events = [f"seen {i}" for i in res.new]
        events += [f"identified {i} as {self.knowledge.obstacles[i].cls}" for i in res.identified]
        return events

    # -- plan validity --------------------------------------------------------------------
    def _invalid_reason(self, ex: _Exec, new_ids: set[str]) -> str | None:
        """Why the remaining plan is no longer valid in ``w``, or None (notes, section 3)."""
        t0 = time.perf_counter()
        try:
            return self._why_invalid(ex, new_ids)
        finally:
            self.timings["validity"] += time.perf_counter() - t0

    def _why_invalid(self, ex: _Exec, new_ids: set[str]) -> str | None:
        plan, k = ex.plan, self.knowledge
        oid = plan.obstacle_id
        if oid is not None and not ex.pushing and ex.i <= self._push_index(ex):
            o = k.obstacles.get(oid)
            if o is None:
                return "geometry change"
            mov = self._movability(o)
            if mov == Movability.BLACKLISTED:
                return "failed push"
            if mov == Movability.UNMOVABLE:
                return "identified unmovable"
            if o.polygon is not ex.expected:
                if not self._manip_still_valid(ex, o):
                    return "geometry change"
                ex.expected = o.polygon
        if self._remaining_collides(ex):
            return "new obstacle" if new_ids else "geometry change"
        return None

    def _manip_still_valid(self, ex: _Exec, o: KnownObstacle) -> bool:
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
        clearance = getattr(getattr(self.planner, "config", None), "manip_clearance", 0.01)
        for a in affordable_actions(o, self.radius, clearance, act.step, act.mode == "pull"):
            same_dir = abs(a.direction[0] - act.direction[0]) + abs(
                a.direction[1] - act.direction[1]
            )
            if a.mode == act.mode and same_dir < 1e-6 and a.q_manip.distance(q) < 0.1 * act.step:
                return True
        return False

    def _movability(self, o: KnownObstacle) -> Movability:
        if hasattr(self.planner, "movability"):
            return self.planner.movability(self.knowledge, o)  # type: ignore[attr-defined]
        return self.knowledge.social_movability(o)

    @staticmethod
    def _push_index(ex: _Exec) -> int:
        for j, m in enumerate(ex.motions):
            if m.op == "push":
                return j
        return -1

    def _remaining_collides(self, ex: _Exec) -> bool:
        """Does the rest of the plan now meet a known entity (exact polygons)?"""
        k = self.knowledge
        oid = ex.plan.obstacle_id
        pre: list[tuple[float, float]] = [self.pose.xy]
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
        tree = STRtree(geoms)
        d = self.radius - CONTACT_TOL - VALIDITY_SLACK

        def hits(path: list[tuple[float, float]], skip: str | None) -> bool:
            g = Point(path[0]) if len(path) == 1 else shapely.linestrings(path)
            return any(keys[int(i)] != skip or skip is None for i in tree.query(g, "dwithin", d))

        skip = oid if ex.pushing else None
        if hits(pre, skip):
            return True
        if push is None or oid is None or oid not in k.obstacles:
            return False
        (fx, fy), (tx, ty) = push
        o_now = k.obstacles[oid].polygon
        o_end = shapely.transform(o_now, lambda c: c + (tx - fx, ty - fy))
        sweep = shapely.union(o_now, o_end).convex_hull.buffer(-CONTACT_TOL - VALIDITY_SLACK)
        if any(keys[int(i)] != oid for i in tree.query(sweep, "intersects")):
            return True
        if hits([(fx, fy), (tx, ty)], oid):
            return True
        if ex.pushing:
            # Mid-push, only the push itself can invalidate the plan: stopping halfway
            # could leave the obstacle in a taboo zone it was being pushed through.
            # The rest is re-checked when the push ends (its last step changes w).
            return False
        return len(post) > 1 and (hits(post, oid) or shapely.linestrings(post).distance(o_end) < d)

    # -- execution ------------------------------------------------------------------------
    def _execute_step(self, ex: _Exec, g: _GoalState) -> tuple[str, str | None, list[str]]:
        """Advance the current motion by at most one step. Returns (action, pushed, events)."""
        m = ex.current
        x, y, yaw = self.pose.x, self.pose.y, self.pose.yaw
        if m.op == "rotate":
            diff = wrap_angle(m.yaw - yaw)
            if abs(diff) <= self.options.rotation_step + 1e-12:
                self.pose = Pose(x, y, m.yaw)
                self._advance(ex, g)
            else:
                self.pose = Pose(
                    x, y, wrap_angle(yaw + math.copysign(self.options.rotation_step, diff))
                )
            return "rotate", None, []
        dist = math.hypot(m.x - x, m.y - y)
        if dist <= self.step_length + 1e-12:
            nx, ny, finished = m.x, m.y, True
        else:
            f = self.step_length / dist
            nx, ny, finished = x + (m.x - x) * f, y + (m.y - y) * f, False
        seg = shapely.linestrings([(x, y), (nx, ny)])
        if m.op == "move":
            hits = self._truth_hits_disc(seg, None)
            if hits:
                return "blocked", None, self._contact(hits, nx, ny)
            self.pose = Pose(nx, ny, yaw)
            g.report.transit_length += math.hypot(nx - x, ny - y)
            if finished:
                self._advance(ex, g)
            return "transit", None, []
        # push (or pull): the obstacle moves with the robot
        oid = m.obstacle
        assert oid is not None
        true_o = self.truth.obstacles[oid]
        dx, dy = nx - x, ny - y
        moved = true_o.translated(dx, dy)
        blockers: list[str] = []
        if not true_o.movable:
            blockers = ["(does not move)"]
        else:
            sweep = shapely.union(true_o.polygon, moved.polygon).convex_hull
            blockers = self._truth_hits_poly(sweep.buffer(-CONTACT_TOL, join_style="mitre"), oid)
            blockers += self._truth_hits_disc(seg, oid)
        if blockers:
            self.knowledge.blacklist(oid)
            g.report.failed_pushes += 1
            return "failed-push", None, [f"push of {oid} failed: {', '.join(blockers)}"]
        if not ex.pushing:
            ex.pushing = True
            g.report.pushes += 1
        self.truth.obstacles[oid] = moved
        self._rebuild_truth_tree()
        self.moved_ever.add(oid)
        if oid not in g.moved_ids:
            g.moved_ids.append(oid)
        ko = self.knowledge.obstacles[oid]
        new_known = shapely.transform(ko.polygon, lambda c: c + (dx, dy))
        self.knowledge.move_obstacle(oid, new_known)
        ex.expected = self.knowledge.obstacles[oid].polygon
        self.pose = Pose(nx, ny, yaw)
        g.report.push_length += math.hypot(dx, dy)
        if finished:
            ex.pushing = False
            self._advance(ex, g)
        mode = ex.plan.action.mode if ex.plan.action is not None else "push"
        return mode, oid, []

    def _advance(self, ex: _Exec, g: _GoalState) -> None:
        m = ex.current
        if m.end_of_component and m.component == Kind.OBSERVATION:
            g.report.observations += 1
        ex.i += 1

    def _contact(self, hits: list[str], x: float, y: float) -> list[str]:
        """The robot touched something it did not know: learn its part within reach."""
        reach = Point(x, y).buffer(self.radius + 0.05)
        events = []
        for h in hits:
            if h.startswith("wall:"):
                wid = h[5:]
                wall = next(w for w in self.truth.walls if w.id == wid)
                known = self.knowledge.walls.get(wid)
                part = wall.polygon.intersection(reach)
                geom = part if known is None else shapely.union(known.polygon, part)
                if known is not None and geom.equals(known.polygon):
                    raise SafetyViolation(
                        f"step {self._step}: the plan drives into known wall {wid} at {self.pose}"
                    )
                self.knowledge.set_wall(Wall(wid, geom))
            else:
                truth = self.truth.obstacles[h].polygon
                known_o = self.knowledge.obstacles.get(h)
                part = truth.intersection(reach)
                if known_o is None:
                    self.knowledge.set_obstacle(KnownObstacle(h, part.convex_hull))
                else:
                    hull = shapely.union(known_o.polygon, part).convex_hull
                    if hull.equals(known_o.polygon):
                        raise SafetyViolation(
                            f"step {self._step}: the plan drives into known obstacle {h} "
                            f"at {self.pose}"
                        )
                    self.knowledge.set_obstacle(replace(known_o, polygon=hull))
            events.append(f"contact with {h}")
        return events

    # -- the loop ---------------------------------------------------------------------------
    def _make_plan(self, goal_index: int, goal: Pose, why: str, g: _GoalState) -> _Exec:
        t0 = time.perf_counter()
        plan = self.planner.make_plan(self.knowledge, self.pose, goal)
        self.timings["planning"] += time.perf_counter() - t0
        rep = g.report
        if rep.plans == 0:
            rep.first_plan_time_s = plan.stats.planning_time_s
        else:
            rep.replans += 1
            rep.replan_reasons[why] = rep.replan_reasons.get(why, 0) + 1
        rep.plans += 1
        rep.planning_time_s += plan.stats.planning_time_s
        rep.plans_timed_out += int(plan.timed_out)
        idx = len(self.trace.plans)
        self.trace.plans.append(PlanRecord(idx, goal_index, self._step, why, plan))
        expected = None
        if plan.obstacle_id is not None:
            expected = self.knowledge.obstacles[plan.obstacle_id].polygon
        motions = plan_motions(plan, self.pose.x, self.pose.y, self.pose.yaw) if plan.found else []
        if plan.follow_up is not None:  # a two-move plan: re-plan after its first push
            first_push = next(i for i, m in enumerate(motions) if m.op == "push")
            motions = motions[: first_push + 1]
        return _Exec(idx, plan, motions, expected=expected)

    def _record(
        self,
        gi: int,
        action: str,
        comp: str | None,
        plan: int,
        pushed: str | None,
        events: list[str],
    ) -> None:
        if not self.options.record_trace:
            return
        self.trace.steps.append(
            Step(
                self._step,
                gi,
                self._step * self.dt,
                self.pose,
                action,
                comp,
                plan,
                pushed,
                self._truth_snap,
                self._known_snapshot(),
                tuple(self.knowledge.walls),
                tuple(events),
                self._reached,
            )
        )

    def _known_snapshot(self) -> dict[str, KnownObstacle]:
        if self.knowledge.version != self._snap_version:
            self._snap = dict(self.knowledge.obstacles)
            self._snap_version = self.knowledge.version
        return self._snap

    def run_goal(
        self, gi: int, goal: Pose, progress: Callable[[int, int], None] | None
    ) -> GoalReport:
        opt = self.options
        rep = GoalReport(gi, [goal.x, goal.y, math.degrees(goal.yaw)])
        g = _GoalState(rep, dict(self._truth_snap))
        t0 = time.perf_counter()
        events = self._sense()
        self._record(gi, "idle", None, -1, None, ["goal " + str(gi + 1)] + events)
        ex = self._make_plan(gi, goal, "start", g)
        steps = 0
        while True:
            if not ex.plan.found:
                rep.failure = ex.plan.reason
                break
            if ex.done:
                if self.pose.distance(goal) < 1e-6:
                    rep.reached = True
                    self._reached = (*self._reached, gi)
                    break
                why = (
                    "next move" if ex.plan.follow_up is not None else "plan ended short of the goal"
                )
            else:
                version = self.knowledge.version
                m = ex.current
                action, pushed, events = self._execute_step(ex, g)
                steps += 1
                self._step += 1
                self._check_safety(pushed)
                events += self._sense()
                new_ids = {e.split()[1] for e in events if e.startswith("seen ")}
                self._record(gi, action, m.component.value, ex.record, pushed, events)
                if progress is not None:
                    progress(gi, steps)
                why = None
                if action == "failed-push":
                    why = "failed push"
                elif action == "blocked":
                    why = "new obstacle"
                elif self.knowledge.version != version:
                    why = self._invalid_reason(ex, new_ids)
                if why is None:
                    continue
            if steps >= opt.max_steps_per_goal:
                rep.failure = f"step limit ({opt.max_steps_per_goal}) reached"
                break
            if rep.plans >= opt.max_plans_per_goal:
                rep.failure = f"plan limit ({opt.max_plans_per_goal}) reached"
                break
            ex = self._make_plan(gi, goal, why, g)
        rep.steps = steps
        rep.sim_time_s = steps * self.dt
        self._close_goal(g)
        rep.wall_time_s = time.perf_counter() - t0
        return rep

    def _close_goal(self, g: _GoalState) -> None:
        rep = g.report
        for oid in g.moved_ids:
            a = g.start_poly[oid].centroid
            b = self.truth.obstacles[oid].polygon.centroid
            rep.moved.append(MovedObstacle(oid, a.distance(b), b.x - a.x, b.y - a.y))
        rep.obstacles_moved = len(g.moved_ids)
        for oid in sorted(self.moved_ever):
            area = self.taboo.intrusion_area(self.truth.obstacles[oid].polygon)
            if area > 0.0:
                rep.taboo_intrusions += 1
                rep.taboo_intrusion_area += area
                rep.taboo_intruders.append(oid)

    def run(self, progress: Callable[[int, int], None] | None = None) -> RunResult:
        from snamo import __version__

        t0 = time.perf_counter()
        s = self.scenario
        cfg = getattr(self.planner, "config", None)
        planner_info: dict[str, object] = {"name": self.planner_name}
        if cfg is not None:
            planner_info.update(
                {k: v for k, v in vars(cfg).items() if isinstance(v, (bool, int, float, str))}
            )
        report = RunReport(
            planner_info,
            {
                "name": s.name,
                "source": str(s.source) if s.source else None,
                "resolution": s.resolution,
                "obstacles": len(s.world.obstacles),
                "goals": len(s.robot.goals),
            },
            self.seed,
            snamo_version=__version__,
        )
        for gi, goal in enumerate(s.robot.goals):
            report.goals.append(self.run_goal(gi, goal, progress))
        report.wall_time_s = time.perf_counter() - t0
        report.timings = dict(self.timings)
        return RunResult(report, self.trace, self.truth, self.knowledge)


def run_scenario(
    scenario: Scenario,
    planner: str | None = None,
    seed: int = 0,
    options: SimOptions | None = None,
    **overrides: object,
) -> RunResult:
    """Run every goal of ``scenario`` in order with the named planner."""
    return Simulation(scenario, planner, seed, options, **overrides).run()


_ = np  # numpy is used through shapely arrays
