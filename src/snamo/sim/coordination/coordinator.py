"""The coordinator of several robots: reactions to conflicts, the wait-for graph,
deadlocks and evasions (beyond the paper; ``docs/multi_robot.md``)."""

from __future__ import annotations

import random
from collections.abc import Callable, Generator, Sequence

import numpy as np
import shapely
from shapely import STRtree
from shapely.geometry import Polygon

from snamo.geometry import Pose
from snamo.planners import Planner, make_planner
from snamo.planners.plan import Plan
from snamo.scenario.model import CoordinationSettings
from snamo.sim.coordination.conflicts import Conflicts, disc
from snamo.sim.coordination.state import CoordEvent, Evasion, RobotState
from snamo.sim.simulator import GoalState, Simulation
from snamo.sim.validity import Exec, invalid_reason
from snamo.world.knowledge import Knowledge, KnownObstacle
from snamo.world.world import World

#: Id prefix of other robots' discs in a planning copy of the knowledge.
ROBOT_PREFIX = "robot:"


class Coordinator:
    """Conflicts, reactions, the wait-for graph and evasions of a multi-robot run.

    ``clock()``: the current tick; ``wake(robot id)``: give a parked robot a machine
    again (it was asked to step aside)."""

    def __init__(
        self,
        agents: Sequence[Simulation],
        truth: World,
        settings: CoordinationSettings,
        seed: int,
        clock: Callable[[], int],
        wake: Callable[[str], None],
    ) -> None:
        self.agents = list(agents)
        self.by_id = {a.id: a for a in self.agents}
        self.priority = {a.id: i for i, a in enumerate(self.agents)}
        self.truth = truth
        self.clock = clock
        self.wake = wake
        self.cfg = settings
        self.rng = random.Random(seed)
        self.state: dict[str, RobotState] = {a.id: RobotState() for a in self.agents}
        self.found = Conflicts(
            self.agents, truth, self.priority, settings.horizon, self._plan_state
        )
        self.events: list[CoordEvent] = []
        self.deadlocks: list[tuple[str, ...]] = []
        self.resolved: set[int] = set()
        self.evaders: dict[int, str] = {}  # deadlock index -> the robot that stepped aside
        #: Unresolved deadlocks by their robots, and the robots' poses when last tried.
        self._open: dict[frozenset[str], int] = {}
        self._yield_tried: dict[tuple[str, str], tuple[tuple[str, Pose], ...]] = {}
        self._open_poses: dict[frozenset[str], tuple[tuple[str, Pose], ...]] = {}
        self._nav: dict[str, Planner] = {}
        self._discs: dict[tuple[str, float, float], Polygon] = {}

    def _plan_state(self, rid: str) -> tuple[int, bool]:
        st = self.state[rid]
        return st.wait_left, st.parked

    # -- bookkeeping ------------------------------------------------------------------------
    def _event(self, kind: str, robots: tuple[str, ...], detail: str = "") -> None:
        self.events.append(CoordEvent(self.clock(), kind, robots, detail))

    def count_conflicts(self, a: Simulation, g: GoalState, found: list[tuple[str, str]]) -> None:
        st = self.state[a.id]
        new = [c for c in found if c not in st.episode]
        for kind, other in new:
            g.report.conflicts[kind] = g.report.conflicts.get(kind, 0) + 1
            self._event(kind, (a.id, other))
        st.episode = st.episode | frozenset(new)

    # -- planning around robots -------------------------------------------------------------------
    def planning_knowledge(self, a: Simulation, avoid: frozenset[str]) -> Knowledge:
        """``a``'s knowledge with the robots ``avoid`` (and parked ones) as unmovable discs
        and the obstacles others are pushing as unmovable."""
        k = a.knowledge.copy()
        margin = 0.5 * a.step_length
        for b in self.agents:
            if b is a or not (b.id in avoid or self.state[b.id].parked):
                continue
            key = (b.id, b.pose.x, b.pose.y)
            shape = self._discs.get(key)
            if shape is None:  # one polygon per robot pose: failed plans are then recognised
                shape = self._discs[key] = disc(b.pose.x, b.pose.y, b.radius + margin)
            k.set_obstacle(
                KnownObstacle(ROBOT_PREFIX + b.id, shape, "robot", complete=True, blacklisted=True)
            )
        for oid in self.found.locked(a):
            if oid in k.obstacles:
                k.blacklist(oid)
        return k

    def replan(
        self, a: Simulation, gi: int, goal: Pose, g: GoalState, why: str, avoid: frozenset[str]
    ) -> Exec:
        st = self.state[a.id]
        st.avoid = avoid
        parked = {b.id for b in self.agents if b is not a and self.state[b.id].parked}
        st.planned_around = frozenset(avoid | parked)
        self._event("replan", (a.id, *sorted(avoid)), why)
        st.ours = a.plan_once(gi, goal, why, g, knowledge=self.planning_knowledge(a, avoid))
        return st.ours

    def _stuck_behind_parked(self, a: Simulation, others: frozenset[str]) -> bool:
        """Every robot ``a`` waits for is parked and already failed to step aside from
        where they all are now: waiting longer cannot help."""
        if not self.cfg.evade:
            return False
        for p in others:
            st = self.state[p]
            tried = self._yield_tried.get((p, a.id))
            if not st.parked or st.evade is not None or tried != self._around(frozenset((p, a.id))):
                return False
        return True

    @staticmethod
    def _resumable(a: Simulation, st: RobotState) -> bool:
        """Can ``a`` resume the plan it had before the conflict? Only from where it left
        it, with its obstacle unmoved and the plan still valid in what it now knows."""
        ex = st.intent
        if ex is None or ex.done or st.intent_pose != a.pose:
            return False
        oid = ex.plan.obstacle_id
        if oid is not None:
            ko = a.knowledge.obstacles.get(oid)
            if ko is None or ex.expected is None or not ko.polygon.equals(ex.expected):
                return False
        return invalid_reason(a, ex, set()) is None

    def _around(self, robots: frozenset[str]) -> tuple[tuple[str, Pose], ...]:
        return tuple((r, self.by_id[r].pose) for r in sorted(robots))

    def _wait(self, a: Simulation, on: frozenset[str], hard: bool, why: str) -> list[str]:
        st = self.state[a.id]
        st.phase, st.hard, st.waiting_on = "waited", hard, on
        n = self.rng.randint(self.cfg.wait_min, self.cfg.wait_max) if self.cfg.wait else 1
        st.wait_left = max(0, n - 1)
        self._event("wait", (a.id, *sorted(on)), f"{why}, {n} steps" + (" (hard)" if hard else ""))
        if hard:
            self._check_deadlock(a)
        return [f"wait for {', '.join(sorted(on))} ({why})"]

    # -- the decision before each step ------------------------------------------------------------
    def decide(
        self, a: Simulation, gi: int, goal: Pose, ex: Exec, g: GoalState
    ) -> Exec | list[str] | None:
        """Before ``a``'s next step: None (go on), a new Exec (planned around others or
        aside), or a list of events (wait one step)."""
        st = self.state[a.id]
        if ex.pushing:
            return self._pushing(a, ex, g)
        if st.evade is not None:
            return self._evading(a, gi, goal, ex, g)
        if st.pending is not None:
            why, st.pending = st.pending, None
            return self.replan(a, gi, goal, g, why, st.avoid)
        if st.wait_left > 0:
            st.wait_left -= 1
            return [f"wait for {', '.join(sorted(st.waiting_on))}"]
        if ex.plan.found:
            if ex is not st.ours or not st.avoid:
                st.intent, st.intent_pose = ex, a.pose
        elif ex is st.ours:  # no way around the robots: wait for them, then plan again
            if not st.retry:
                st.retry = True
                if st.avoid:
                    st.failed_around = self._around(st.avoid)
                on = st.planned_around or st.waiting_on
                return self._wait(a, on, True, "no plan around robots")
            st.retry = False
            if self._resumable(a, st):
                assert st.intent is not None
                self._event("resume", (a.id,), "the plan before the conflict")
                st.ours, st.avoid = None, frozenset()
                return st.intent  # still where it left it: resume the plan, no new search
            return self.replan(a, gi, goal, g, "after waiting", frozenset())
        else:
            return None
        if ex.done:
            return None
        found = self.found.conflicts(a, ex) if self.cfg.conflicts else []
        if found:
            self.count_conflicts(a, g, found)
            others = frozenset(o for _, o in found)
            if st.phase == "free" and self.cfg.wait:
                return self._wait(a, others, False, "conflict")
            tried = self._around(st.avoid | others) == st.failed_around
            if st.phase in ("free", "waited") and self.cfg.replan and not tried:
                st.phase, st.waiting_on = "replanned", others
                return self.replan(a, gi, goal, g, "robot conflict", st.avoid | others)
            if tried and self._stuck_behind_parked(a, others):
                names = ", ".join(sorted(others))
                return Exec(-1, Plan(reason=f"blocked by parked robot {names}"), [])
            return self._wait(a, others, True, "conflict persists")
        held = self.found.guard(a, ex)
        if held:
            robots = frozenset(h for h in held if h in self.by_id)
            if not found and robots:
                self.count_conflicts(a, g, [("robot-robot", r) for r in robots])
            return self._wait(a, robots or st.waiting_on, True, "held: " + ", ".join(held))
        if st.phase != "free" or st.waiting_on:
            self._maybe_resolved(a)
        st.phase, st.hard, st.waiting_on, st.episode = "free", False, frozenset(), frozenset()
        return None

    def _pushing(self, a: Simulation, ex: Exec, g: GoalState) -> list[str] | None:
        """Mid-push the plan is never replaced (the push's end is a promise checked when
        it ends): a conflict or the guard only pauses it."""
        st = self.state[a.id]
        if st.wait_left > 0:
            st.wait_left -= 1
            return [f"wait for {', '.join(sorted(st.waiting_on))} (pushing)"]
        found = self.found.conflicts(a, ex) if self.cfg.conflicts else []
        held = self.found.guard(a, ex)
        if found:
            self.count_conflicts(a, g, found)
        if found or held:
            on = frozenset(o for _, o in found) | frozenset(h for h in held if h in self.by_id)
            return self._wait(a, on, True, "pushing: " + ", ".join(sorted(on) or held))
        st.phase, st.hard, st.waiting_on, st.episode = "free", False, frozenset(), frozenset()
        return None

    # -- deadlocks ------------------------------------------------------------------------------
    def _hard_edges(self) -> dict[str, frozenset[str]]:
        return {i: s.waiting_on for i, s in self.state.items() if s.hard and s.evade is None}

    def _check_deadlock(self, a: Simulation) -> None:
        if not self.cfg.deadlocks:
            return
        edges = self._hard_edges()
        cycle = cycle_through(a.id, edges)
        if cycle is None:
            # a hard wait on a parked robot: that robot steps aside (it has nowhere to go)
            parked = sorted(o for o in edges.get(a.id, ()) if self.state[o].parked)
            if parked and self.cfg.evade and self.state[parked[0]].evade is None:
                p = parked[0]
                poses = self._around(frozenset((p, a.id)))
                if self._yield_tried.get((p, a.id)) == poses:
                    return  # it found no place from there already
                self._yield_tried[(p, a.id)] = poses
                self.state[p].evade = Evasion((p, a.id), None)
                self._event("evade", (p, a.id), "parked robot yields")
                self.wake(p)
            return
        members = frozenset(cycle)
        poses = self._around(members)
        idx = self._open.get(members)
        if idx is not None and idx not in self.resolved:
            if self._open_poses.get(members) == poses:
                return  # the same deadlock, nothing moved since: nothing new to try
            self._open_poses[members] = poses  # still the same deadlock: try again
        else:
            idx = len(self.deadlocks)
            self.deadlocks.append(cycle)
            self._open[members], self._open_poses[members] = idx, poses
            self._event("deadlock", cycle, f"wait-for cycle of length {len(cycle)}")
        if not self.cfg.evade:
            return
        for rid in sorted(cycle, key=lambda i: -self.priority[i]):  # lowest priority first
            st, rex = self.state[rid], self.by_id[rid].ex
            if st.evade is None and not st.parked and not (rex is not None and rex.pushing):
                st.evade = Evasion(cycle, idx)
                self.evaders[idx] = rid
                self._event("evade", (rid, *[c for c in cycle if c != rid]), "breaks the deadlock")
                return

    def _maybe_resolved(self, a: Simulation) -> None:
        """A member of a deadlock other than its evader goes on freely once the evader
        has set off: the deadlock is resolved."""
        for idx, cycle in enumerate(self.deadlocks):
            evader = self.evaders.get(idx)
            if idx in self.resolved or a.id not in cycle or evader is None or a.id == evader:
                continue
            ev = self.state[evader].evade
            if ev is not None and ev.deadlock == idx and ev.phase == "plan":
                continue
            self.resolved.add(idx)
            self._event("deadlock-resolved", cycle, f"{evader} stepped aside")

    # -- evasion ----------------------------------------------------------------------------------
    def _evading(
        self, a: Simulation, gi: int, goal: Pose, ex: Exec, g: GoalState
    ) -> Exec | list[str] | None:
        st = self.state[a.id]
        ev = st.evade
        assert ev is not None
        if ev.phase == "plan":
            st.phase, st.hard, st.waiting_on, st.wait_left = "free", False, frozenset(), 0
            new = self.evasion_exec(a, gi, g, ev)
            if new is None:
                st.evade = None
                self._event("evade", (a.id,), "no place to step aside")
                return self._wait(a, frozenset(ev.members) - {a.id}, True, "cannot step aside")
            ev.phase, ev.exec = "go", new
            g.report.evasions += 1
            a.evading = True
            return new
        if ev.phase == "go":
            if ex is not ev.exec:  # the evasion was given up (re-planned for another reason)
                st.evade, a.evading = None, False
                return None
            if ex.done or not ex.plan.found:
                a.evading = False
                ev.phase, ev.wait_left = "wait", self.cfg.evade_wait
                length = sum(c.length for c in ex.plan.components)
                g.report.evasion_length += length
                self._event("evaded", (a.id,), f"{length:.2f} m")
            else:
                held = self.found.guard(a, ex)
                if not held:
                    return None
                ev.held += 1
                if ev.held > 4 * self.cfg.wait_max + 10:
                    st.evade, a.evading = None, False
                    return self.replan(a, gi, goal, g, "evasion blocked", frozenset())
                return [f"held while stepping aside: {', '.join(held)}"]
        if ev.wait_left > 0:
            ev.wait_left -= 1
            return ["wait aside"]
        st.evade = None
        return self.replan(a, gi, goal, g, "after evasion", frozenset())

    def evasion_exec(self, a: Simulation, gi: int, g: GoalState, ev: Evasion) -> Exec | None:
        """Plan ``a``'s move to the best nearby place that is off every other member's
        remaining path and free of known obstacles and robots (None if there is none)."""
        others = [b for b in self.agents if b is not a]
        k = self.planning_knowledge(a, frozenset(b.id for b in others))
        margin = 0.5 * a.step_length
        keep_off = []
        for b in others:
            if b.id not in ev.members:
                continue
            pts = [(b.pose.x, b.pose.y)]
            way = self.state[b.id].intent
            if way is not None:
                pts += [(m.x, m.y) for m in way.motions[way.i :] if m.op != "rotate"]
            geom = shapely.points(pts[0]) if len(pts) == 1 else shapely.linestrings(pts)
            keep_off.append(geom.buffer(a.radius + b.radius + margin))
        block = shapely.union_all(keep_off) if keep_off else None
        cands = self._candidates(a, k, block)
        if not cands:
            return None
        if self.cfg.evade_by == "social":
            discs = [disc(x, y, a.radius) for x, y, _ in cands]
            cost = a.placement.layer.placement_cost(discs)
            order = sorted(range(len(cands)), key=lambda i: (float(cost[i]), cands[i][2]))
        else:
            order = sorted(range(len(cands)), key=lambda i: cands[i][2])
        nav = self._nav.get(a.id)
        if nav is None:
            nav = self._nav[a.id] = make_planner("navigation", a.scenario)
        for i in order[:12]:  # the tries are not plans of the run: only the one followed
            x, y, _ = cands[i]
            plan = a.plan_with(nav, k, Pose(x, y, a.pose.yaw))
            if plan.found:
                return a.exec_of(plan, gi, "evade", g, k)
        return None

    def _candidates(
        self, a: Simulation, k: Knowledge, block: shapely.Geometry | None
    ) -> list[tuple[float, float, float]]:
        """Free places within ``evade_radius`` of ``a``: (x, y, distance)."""
        r, res = a.radius, a.scenario.resolution
        step = max(res, r / 2)
        n = int(self.cfg.evade_radius / step)
        xs = a.pose.x + step * np.arange(-n, n + 1)
        ys = a.pose.y + step * np.arange(-n, n + 1)
        gx, gy = np.meshgrid(xs, ys)
        gx, gy = gx.ravel(), gy.ravel()
        d = np.hypot(gx - a.pose.x, gy - a.pose.y)
        x0, y0, x1, y1 = k.bounds
        ok = (d <= self.cfg.evade_radius) & (d > 1e-9)
        ok &= (gx - r >= x0) & (gx + r <= x1) & (gy - r >= y0) & (gy + r <= y1)
        gx, gy, d = gx[ok], gy[ok], d[ok]
        if gx.size == 0:
            return []
        pts = shapely.points(gx, gy)
        free = np.ones(gx.size, dtype=bool)
        polys = [w.polygon for w in k.walls.values()] + [o.polygon for o in k.obstacles.values()]
        if polys:
            tree = STRtree(polys)
            hit = tree.query(pts, predicate="dwithin", distance=r + 0.5 * a.step_length)
            free[np.unique(hit[0])] = False
        if block is not None:
            free &= ~shapely.intersects(block, pts)
        keep = zip(gx[free], gy[free], d[free], strict=True)
        return [(float(x), float(y), float(dd)) for x, y, dd in keep]

    # -- a parked robot steps aside ---------------------------------------------------------
    def step_aside(self, a: Simulation) -> Generator[None, None, None]:
        """The steps of parked robot ``a`` asked to step aside (:meth:`_check_deadlock`)."""
        st = self.state[a.id]
        g = a.goal_state
        assert g is not None and st.evade is not None
        gi = g.report.index
        ex = self.evasion_exec(a, gi, g, st.evade)
        if ex is None:
            self._event("evade", (a.id,), "no place to step aside")
            st.evade = None
            return
        g.report.evasions += 1
        st.parked, a.evading = False, True
        held = 0
        while not ex.done and held < 4 * self.cfg.wait_max + 10:
            a.ex = ex
            if self.found.guard(a, ex):
                held += 1
                a.wait_step(gi, ex, g, ["held while stepping aside"])
                yield
                continue
            if a.step_once(gi, ex, g, None) is not None:
                yield
                break
            yield
        a.evading = False
        length = sum(c.length for c in ex.plan.components) if ex.done else 0.0
        g.report.evasion_length += length
        self._event("evaded", (a.id,), f"{length:.2f} m")
        st.evade, st.parked = None, True

    # -- what others moved ------------------------------------------------------------------
    def shared_move(self, b: Simulation, mover: Simulation, oid: str) -> None:
        """``mover`` moved ``oid``, which ``b`` knows: does ``b``'s plan still hold?"""
        ex = b.ex
        if ex is None or not ex.plan.found or ex.done or ex.pushing:
            return
        st = self.state[b.id]
        g = b.goal_state
        kind = None
        if ex.plan.obstacle_id == oid:
            kind = "stolen-obstacle"
        elif invalid_reason(b, ex, set()) is not None:
            kind = "robot-obstacle"
        if kind is not None and g is not None:
            self.count_conflicts(b, g, [(kind, mover.id)])
            st.pending = kind


def cycle_through(start: str, edges: dict[str, frozenset[str]]) -> tuple[str, ...] | None:
    """A cycle of the wait-for graph through ``start`` (its robots from ``start``), or None."""
    stack: list[tuple[str, list[str]]] = [(start, [start])]
    seen: set[str] = set()
    while stack:
        node, path = stack.pop()
        for nxt in sorted(edges.get(node, ())):
            if nxt == start:
                return tuple(path)
            if nxt not in seen:
                seen.add(nxt)
                stack.append((nxt, [*path, nxt]))
    return None
