"""Several robots in one world: lock-step simulation and implicit coordination.

Beyond the paper: the authors' multi-robot follow-up (``notes/multi-robot.md``)
runs one NAMO planner per robot and coordinates them implicitly. Here every
robot is a one-robot :class:`~snamo.sim.simulator.Simulation` (its own sensors,
knowledge and planner) acting in one shared true world; a :class:`Coordinator`
is consulted before each of its steps. What the robots share, as robots on one
network would: their poses, their current plans, and where they moved an
obstacle (a robot that knows the obstacle updates its footprint). Other robots
are never movable obstacles: they enter a robot's planning only as unmovable
discs, in the copy of its knowledge it plans with after a conflict.

One tick: every robot that is still active does one step (move, rotate, push or
wait), in priority order (file order: the first robot has the highest priority).

Coordination (each part switchable, :class:`~snamo.scenario.model.CoordinationSettings`):

- **conflicts** over a horizon: each robot's next ``horizon`` steps against the
  others' predicted steps, as swept discs moving linearly within a step (so near
  misses between steps count, not only equal poses), and against the obstacles
  the others carry. Kinds: :data:`CONFLICT_KINDS`.
- **reactions**: wait a seeded random number of steps; then re-plan with the
  other robots as obstacles (and obstacles others are pushing as unmovable); a
  re-plan that fails or still conflicts makes the wait *hard*.
- **deadlocks**: a cycle of hard waits in the wait-for graph (any length),
  found the step it closes. The lowest-priority robot of the cycle **evades**:
  it moves to a nearby place off the others' remaining paths (nearest, or least
  social cost), waits there, then re-plans. Its wait-for edges are gone and the
  place is off every other member's path, so the cycle is broken.
- **hard collision guard** (always on): a step that would make two robots
  overlap, or push an obstacle into a robot, or grab an obstacle another robot is
  pushing, is not taken (the robot waits).

The safety invariant is checked after every step on the exact geometry: no two
robot discs overlap, no robot overlaps a wall or obstacle, no pushed obstacle
overlaps a robot (:class:`~snamo.sim.safety.SafetyViolation`).
"""

from __future__ import annotations

import math
import random
import time
from collections.abc import Callable, Generator
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import shapely
from shapely import STRtree
from shapely.geometry import Polygon

from snamo.geometry import CONTACT_TOL, Pose, wrap_angle
from snamo.planners import Planner, make_planner
from snamo.planners.plan import Plan
from snamo.scenario.model import CoordinationSettings, Scenario
from snamo.sim.report import MultiRunReport
from snamo.sim.safety import SafetyViolation
from snamo.sim.simulator import RunResult, SimOptions, Simulation, _GoalState, whole_run_timings
from snamo.sim.validity import Exec, invalid_reason
from snamo.world.knowledge import Knowledge, KnownObstacle
from snamo.world.world import World

__all__ = [
    "CONFLICT_KINDS",
    "CoordEvent",
    "Coordinator",
    "MultiRunResult",
    "MultiSimulation",
    "run_multi",
]

CONFLICT_KINDS = (
    "robot-robot",  # another robot is, or stays, where my plan goes
    "simultaneous-space-access",  # our next steps enter the same space
    "robot-obstacle",  # an obstacle moved (or carried) by another robot blocks my plan
    "stolen-obstacle",  # the obstacle I meant to move was moved by another robot
    "concurrent-grab",  # another robot is moving, or about to grab, my obstacle
)

#: Id prefix of other robots' discs in a planning copy of the knowledge.
ROBOT_PREFIX = "robot:"


@dataclass(frozen=True)
class CoordEvent:
    """Something the coordination did or found, at a tick."""

    tick: int
    kind: str  # a conflict kind, or wait, replan, deadlock, evade, evaded, deadlock-resolved
    robots: tuple[str, ...]  # the robot concerned first, then the others involved
    detail: str = ""


@dataclass
class MultiRunResult:
    report: MultiRunReport
    runs: dict[str, RunResult]  # robot id -> its one-robot result (shared final truth)
    truth: World
    events: list[CoordEvent] = field(default_factory=list)


@dataclass
class _Evasion:
    members: tuple[str, ...]  # the deadlock's robots (or the robot this one blocks)
    deadlock: int | None  # index in the deadlocks found, None when yielding while parked
    phase: str = "plan"  # plan -> go -> wait
    exec: Exec | None = None
    wait_left: int = 0
    held: int = 0  # steps held by the collision guard while going


@dataclass
class _State:
    """The coordinator's view of one robot."""

    phase: str = "free"  # free | waited | replanned
    wait_left: int = 0
    waiting_on: frozenset[str] = frozenset()
    hard: bool = False
    episode: frozenset[tuple[str, str]] = frozenset()  # (kind, other) counted already
    avoid: frozenset[str] = frozenset()  # robots planned around in the current plan
    pending: str | None = None  # a re-plan asked for by what another robot did
    #: The last plan towards the goal that was found (what the others keep off when
    #: stepping aside), and the plans the coordinator made (around robots).
    intent: Exec | None = None
    ours: Exec | None = None
    retry: bool = False  # waited after a failed plan around robots: plan again
    planned_around: frozenset[str] = frozenset()  # the robots in the last coordinator plan
    intent_pose: Pose | None = None  # where the robot was when it last followed ``intent``
    #: The robots (and their poses) a plan around them last failed for: not tried again
    #: until one of them moved.
    failed_around: tuple[tuple[str, Pose], ...] | None = None
    evade: _Evasion | None = None
    parked: bool = False


@dataclass
class _Forecast:
    """A robot's next steps: positions ``(H+1, 2)`` (row 0 = now) and, per step, the
    obstacle it carries (id, offset from now) or None."""

    pos: np.ndarray
    carried: list[tuple[str, float, float] | None]
    pushes: frozenset[str]  # obstacles it pushes within the horizon
    moving: bool


def _disc(x: float, y: float, r: float) -> Polygon:
    return shapely.Point(x, y).buffer(r, quad_segs=8)


def _swept_min_dist(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per step t (1..H), the least distance between two points moving linearly from
    ``a[t-1]`` to ``a[t]`` and from ``b[t-1]`` to ``b[t]`` in the same time."""
    rel0 = a[:-1] - b[:-1]
    d = (a[1:] - a[:-1]) - (b[1:] - b[:-1])
    dd = np.einsum("ij,ij->i", d, d)
    s = np.where(dd > 1e-18, -np.einsum("ij,ij->i", rel0, d) / np.maximum(dd, 1e-18), 0.0)
    s = np.clip(s, 0.0, 1.0)
    return np.hypot(rel0[:, 0] + s * d[:, 0], rel0[:, 1] + s * d[:, 1])


class Coordinator:
    """Conflicts, reactions, the wait-for graph and evasions of a multi-robot run."""

    def __init__(self, sim: MultiSimulation, settings: CoordinationSettings, seed: int) -> None:
        self.sim = sim
        self.cfg = settings
        self.rng = random.Random(seed)
        self.state: dict[str, _State] = {a.id: _State() for a in sim.agents}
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
        self._cache: dict[str, tuple[tuple[Any, ...], _Forecast]] = {}

    # -- bookkeeping ------------------------------------------------------------------------
    def _event(self, kind: str, robots: tuple[str, ...], detail: str = "") -> None:
        self.events.append(CoordEvent(self.sim.tick, kind, robots, detail))

    def _count_conflicts(self, a: Simulation, g: _GoalState, found: list[tuple[str, str]]) -> None:
        st = self.state[a.id]
        new = [c for c in found if c not in st.episode]
        for kind, other in new:
            g.report.conflicts[kind] = g.report.conflicts.get(kind, 0) + 1
            self._event(kind, (a.id, other))
        st.episode = st.episode | frozenset(new)

    # -- forecasts ----------------------------------------------------------------------------
    def forecast(self, a: Simulation) -> _Forecast:
        """``a``'s next ``horizon`` steps as it would take them (waits first)."""
        st = self.state[a.id]
        ex = a.ex
        key = (a.pose, id(ex), ex.i if ex else -1, st.wait_left, st.parked, self.cfg.horizon)
        hit = self._cache.get(a.id)
        if hit is not None and hit[0] == key:
            return hit[1]
        h = self.cfg.horizon
        x, y, yaw = a.pose.x, a.pose.y, a.pose.yaw
        pos: list[tuple[float, float]] = [(x, y)]
        carried: list[tuple[str, float, float] | None] = [None]
        pushes: set[str] = set()
        for _ in range(min(st.wait_left, h)):
            pos.append((x, y))
            carried.append(None)
        if ex is not None and ex.plan.found and not st.parked:
            x0, y0 = x, y
            rot, step = a.options.rotation_step, a.step_length
            for m in ex.motions[ex.i :]:
                if len(pos) > h:
                    break
                if m.op == "rotate":
                    n = max(1, math.ceil(abs(wrap_angle(m.yaw - yaw)) / rot - 1e-9))
                    yaw = m.yaw
                    for _ in range(n):
                        pos.append((x, y))
                        carried.append(None)
                    continue
                while len(pos) <= h:
                    dist = math.hypot(m.x - x, m.y - y)
                    if dist <= step + 1e-12:
                        x, y = m.x, m.y
                    else:
                        x, y = x + (m.x - x) * step / dist, y + (m.y - y) * step / dist
                    pos.append((x, y))
                    if m.op == "push" and m.obstacle is not None:
                        pushes.add(m.obstacle)
                        carried.append((m.obstacle, x - x0, y - y0))
                    else:
                        carried.append(None)
                    if dist <= step + 1e-12:
                        break
        while len(pos) <= h:
            pos.append(pos[-1])
            carried.append(None)
        arr = np.asarray(pos[: h + 1], dtype=float)
        moving = bool(np.any(np.abs(arr - arr[0]) > 1e-12))
        fc = _Forecast(arr, carried[: h + 1], frozenset(pushes), moving)
        self._cache[a.id] = (key, fc)
        return fc

    def conflicts(self, a: Simulation, ex: Exec) -> list[tuple[str, str]]:
        """``(kind, other robot)`` for every conflict of ``a``'s next steps."""
        me = self.forecast(a)
        if not me.moving and not me.pushes:
            return []
        out: list[tuple[str, str]] = []
        margin = 0.5 * a.step_length
        truth = self.sim.truth
        for b in self.sim.agents:
            if b is a:
                continue
            other = self.forecast(b)
            reach = a.radius + b.radius + margin
            if me.moving:
                d = _swept_min_dist(me.pos, other.pos)
                if np.any(d < reach):
                    t = int(np.argmax(d < reach))
                    still = not np.any(np.abs(other.pos[: t + 2] - other.pos[0]) > 1e-12)
                    out.append(("robot-robot" if still else "simultaneous-space-access", b.id))
                    continue
            if self._carried_hits(other, me.pos, a.radius + margin, truth):
                out.append(("robot-obstacle", b.id))
                continue
            if self._carried_hits(me, other.pos, b.radius + margin, truth):
                out.append(("robot-robot", b.id))
                continue
            oid = ex.plan.obstacle_id
            if oid is not None and not ex.pushing and oid in me.pushes and self._grabbed(b, oid, a):
                out.append(("concurrent-grab", b.id))
        return out

    @staticmethod
    def _carried_hits(fc: _Forecast, pos: np.ndarray, r: float, truth: World) -> bool:
        idx = [t for t, c in enumerate(fc.carried) if c is not None]
        if not idx:
            return False
        oid = fc.carried[idx[0]][0]  # type: ignore[index]
        poly = truth.obstacles[oid].polygon
        polys = [shapely.transform(poly, lambda c, t=t: c + fc.carried[t][1:]) for t in idx]  # type: ignore[index]
        pts = shapely.points(pos[idx])
        return bool(np.any(shapely.distance(np.asarray(polys), pts) < r))

    def _grabbed(self, b: Simulation, oid: str, a: Simulation) -> bool:
        """Is ``oid`` being pushed by ``b``, or about to be by ``b`` with priority over ``a``?"""
        bex = b.ex
        if bex is None or bex.plan.obstacle_id != oid:
            return False
        if bex.pushing:
            return True
        return oid in self.forecast(b).pushes and self.sim.priority[b.id] < self.sim.priority[a.id]

    def locked(self, a: Simulation) -> set[str]:
        """Obstacles others are pushing now (not pushable by ``a``)."""
        return {
            b.ex.plan.obstacle_id
            for b in self.sim.agents
            if b is not a and b.ex is not None and b.ex.pushing and b.ex.plan.obstacle_id
        }

    # -- the collision guard --------------------------------------------------------------------
    def guard(self, a: Simulation, ex: Exec) -> list[str]:
        """Robots (or the lock) that forbid ``a``'s next step, exactly as it would be taken."""
        m = ex.current
        if m.op == "rotate":
            return []
        x, y = a.pose.x, a.pose.y
        dist = math.hypot(m.x - x, m.y - y)
        f = 1.0 if dist <= a.step_length + 1e-12 else a.step_length / dist
        nx, ny = x + (m.x - x) * f, y + (m.y - y) * f
        seg = shapely.linestrings([(x, y), (nx, ny)])
        out = []
        sweep = None
        if m.op == "push" and m.obstacle is not None:
            for b in self.sim.agents:
                bex = b.ex
                grabbed = bex is not None and bex.pushing and bex.plan.obstacle_id == m.obstacle
                if b is not a and grabbed:
                    out.append(f"{b.id} pushes {m.obstacle}")
            poly = self.sim.truth.obstacles[m.obstacle].polygon
            moved = shapely.transform(poly, lambda c: c + (nx - x, ny - y))
            sweep = shapely.union(poly, moved).convex_hull
        for b in self.sim.agents:
            if b is a:
                continue
            c = shapely.points(b.pose.x, b.pose.y)
            hit = shapely.distance(seg, c) < a.radius + b.radius - CONTACT_TOL
            if sweep is not None:
                hit = hit or shapely.distance(sweep, c) < b.radius - CONTACT_TOL
            if hit:
                out.append(b.id)
        return out

    # -- planning around robots -------------------------------------------------------------------
    def planning_knowledge(self, a: Simulation, avoid: frozenset[str]) -> Knowledge:
        """``a``'s knowledge with the robots ``avoid`` (and parked ones) as unmovable discs
        and the obstacles others are pushing as unmovable."""
        k = a.knowledge.copy()
        margin = 0.5 * a.step_length
        for b in self.sim.agents:
            if b is a or not (b.id in avoid or self.state[b.id].parked):
                continue
            key = (b.id, b.pose.x, b.pose.y)
            disc = self._discs.get(key)
            if disc is None:  # one polygon per robot pose: failed plans are then recognised
                disc = self._discs[key] = _disc(b.pose.x, b.pose.y, b.radius + margin)
            k.set_obstacle(
                KnownObstacle(ROBOT_PREFIX + b.id, disc, "robot", complete=True, blacklisted=True)
            )
        for oid in self.locked(a):
            if oid in k.obstacles:
                k.blacklist(oid)
        return k

    def replan(
        self, a: Simulation, gi: int, goal: Pose, g: _GoalState, why: str, avoid: frozenset[str]
    ) -> Exec:
        st = self.state[a.id]
        st.avoid = avoid
        parked = {b.id for b in self.sim.agents if b is not a and self.state[b.id].parked}
        st.planned_around = frozenset(avoid | parked)
        self._event("replan", (a.id, *sorted(avoid)), why)
        st.ours = a._plan_once(gi, goal, why, g, knowledge=self.planning_knowledge(a, avoid))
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
    def _resumable(a: Simulation, st: _State) -> bool:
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
        return tuple((r, self.sim.by_id[r].pose) for r in sorted(robots))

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
        self, a: Simulation, gi: int, goal: Pose, ex: Exec, g: _GoalState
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
        found = self.conflicts(a, ex) if self.cfg.conflicts else []
        if found:
            self._count_conflicts(a, g, found)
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
        held = self.guard(a, ex)
        if held:
            robots = frozenset(h for h in held if h in self.sim.by_id)
            if not found and robots:
                self._count_conflicts(a, g, [("robot-robot", r) for r in robots])
            return self._wait(a, robots or st.waiting_on, True, "held: " + ", ".join(held))
        if st.phase != "free" or st.waiting_on:
            self._maybe_resolved(a)
        st.phase, st.hard, st.waiting_on, st.episode = "free", False, frozenset(), frozenset()
        return None

    def _pushing(self, a: Simulation, ex: Exec, g: _GoalState) -> list[str] | None:
        """Mid-push the plan is never replaced (the push's end is a promise checked when
        it ends): a conflict or the guard only pauses it."""
        st = self.state[a.id]
        if st.wait_left > 0:
            st.wait_left -= 1
            return [f"wait for {', '.join(sorted(st.waiting_on))} (pushing)"]
        found = self.conflicts(a, ex) if self.cfg.conflicts else []
        held = self.guard(a, ex)
        if found:
            self._count_conflicts(a, g, found)
        if found or held:
            on = frozenset(o for _, o in found) | frozenset(h for h in held if h in self.sim.by_id)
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
        cycle = _cycle_through(a.id, edges)
        if cycle is None:
            # a hard wait on a parked robot: that robot steps aside (it has nowhere to go)
            parked = sorted(o for o in edges.get(a.id, ()) if self.state[o].parked)
            if parked and self.cfg.evade and self.state[parked[0]].evade is None:
                p = parked[0]
                poses = self._around(frozenset((p, a.id)))
                if self._yield_tried.get((p, a.id)) == poses:
                    return  # it found no place from there already
                self._yield_tried[(p, a.id)] = poses
                self.state[p].evade = _Evasion((p, a.id), None)
                self._event("evade", (p, a.id), "parked robot yields")
                self.sim.wake(p)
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
        for rid in sorted(cycle, key=lambda i: -self.sim.priority[i]):  # lowest priority first
            st, rex = self.state[rid], self.sim.by_id[rid].ex
            if st.evade is None and not st.parked and not (rex is not None and rex.pushing):
                st.evade = _Evasion(cycle, idx)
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
        self, a: Simulation, gi: int, goal: Pose, ex: Exec, g: _GoalState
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
                held = self.guard(a, ex)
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

    def evasion_exec(self, a: Simulation, gi: int, g: _GoalState, ev: _Evasion) -> Exec | None:
        """Plan ``a``'s move to the best nearby place that is off every other member's
        remaining path and free of known obstacles and robots (None if there is none)."""
        others = [b for b in self.sim.agents if b is not a]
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
            discs = [_disc(x, y, a.radius) for x, y, _ in cands]
            cost = a.placement.layer.placement_cost(discs)
            order = sorted(range(len(cands)), key=lambda i: (float(cost[i]), cands[i][2]))
        else:
            order = sorted(range(len(cands)), key=lambda i: cands[i][2])
        nav = self._nav.get(a.id)
        if nav is None:
            nav = self._nav[a.id] = make_planner("navigation", a.scenario)
        t0 = time.perf_counter()
        try:
            for i in order[:12]:  # the tries are not plans of the run: only the one followed
                x, y, _ = cands[i]
                plan = nav.make_plan(k, a.pose, Pose(x, y, a.pose.yaw))
                if plan.found:
                    return a.exec_of(plan, gi, "evade", g, k)
            return None
        finally:
            a.timings["planning"] += time.perf_counter() - t0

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


def _cycle_through(start: str, edges: dict[str, frozenset[str]]) -> tuple[str, ...] | None:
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


class MultiSimulation:
    """A run of a scenario with several robots. Deterministic for a scenario and seed."""

    def __init__(
        self,
        scenario: Scenario,
        planner: str | None = None,
        seed: int = 0,
        options: SimOptions | None = None,
        coordination: CoordinationSettings | None = None,
        **planner_overrides: object,
    ) -> None:
        #: When the run began (its report's ``wall_time_s`` counts from here).
        self.t_created = time.perf_counter()
        self.scenario = scenario
        self.seed = seed
        self.truth = scenario.world.copy()
        self.agents = [
            Simulation(
                scenario.for_robot(i), planner, seed, options, self.truth, **planner_overrides
            )
            for i in range(len(scenario.robots))
        ]
        self.by_id = {a.id: a for a in self.agents}
        self.priority = {a.id: i for i, a in enumerate(self.agents)}
        self.settings = coordination or scenario.coordination
        self.coord = Coordinator(self, self.settings, seed)
        for a in self.agents:
            a.coord = self.coord
        self.tick = 0
        self.finish: dict[str, int] = {}
        self._machines: dict[str, Generator[None, None, None] | None] = {}
        self._check_start()

    def _check_start(self) -> None:
        for i, a in enumerate(self.agents):
            for b in self.agents[i + 1 :]:
                if a.pose.distance(b.pose) < a.radius + b.radius - CONTACT_TOL:
                    raise ValueError(f"robots {a.id} and {b.id} overlap at their start")

    # -- the shared world ----------------------------------------------------------------------
    def wake(self, rid: str) -> None:
        """A parked robot was asked to step aside: give it a machine again."""
        if self._machines.get(rid) is None:
            self._machines[rid] = self._parked_evasion(self.by_id[rid])

    def _parked_evasion(self, a: Simulation) -> Generator[None, None, None]:
        st = self.coord.state[a.id]
        g = a.goal_state
        assert g is not None and st.evade is not None
        gi = g.report.index
        ex = self.coord.evasion_exec(a, gi, g, st.evade)
        if ex is None:
            self.coord._event("evade", (a.id,), "no place to step aside")
            st.evade = None
            return
        g.report.evasions += 1
        st.parked, a.evading = False, True
        held = 0
        while not ex.done and held < 4 * self.settings.wait_max + 10:
            a.ex = ex
            if self.coord.guard(a, ex):
                held += 1
                a.wait_step(gi, ex, g, ["held while stepping aside"])
                yield
                continue
            if a._step_once(gi, ex, g, None) is not None:
                yield
                break
            yield
        a.evading = False
        length = sum(c.length for c in ex.plan.components) if ex.done else 0.0
        g.report.evasion_length += length
        self.coord._event("evaded", (a.id,), f"{length:.2f} m")
        st.evade, st.parked = None, True
        self.finish[a.id] = max(self.finish.get(a.id, 0), self.tick)

    def _agent_machine(
        self, a: Simulation, progress: Callable[[int, int], None] | None
    ) -> Generator[None, None, None]:
        yield from a.machine(None)
        self.finish[a.id] = self.tick
        self.coord.state[a.id].parked = True
        a.ex = None

    def _after_step(self, a: Simulation, before: dict[str, Any]) -> None:
        """Share what ``a`` moved; check the multi-robot safety invariant."""
        moved = [i for i, p in before.items() if self.truth.obstacles[i] is not p]
        for oid in moved:
            p0 = before[oid].polygon.centroid
            p1 = self.truth.obstacles[oid].polygon.centroid
            offset = np.array([p1.x - p0.x, p1.y - p0.y])
            for b in self.agents:
                if b is a:
                    continue
                b.truth_index.rebuild()
                ko = b.knowledge.obstacles.get(oid)
                if ko is not None:
                    moved_k = shapely.transform(ko.polygon, lambda c, o=offset: c + o)
                    b.knowledge.move_obstacle(oid, moved_k)
                    self._shared_move(b, a, oid)
        where = f"tick {self.tick} ({self.scenario.name})"
        for b in self.agents:
            if b is a:
                continue
            d = a.pose.distance(b.pose)
            if d < a.radius + b.radius - CONTACT_TOL:
                raise SafetyViolation(
                    f"{where}: robots {a.id} and {b.id} overlap (distance {d:.4f})"
                )
            c = shapely.points(b.pose.x, b.pose.y)
            for oid in moved:
                if shapely.distance(self.truth.obstacles[oid].polygon, c) < b.radius - CONTACT_TOL:
                    raise SafetyViolation(
                        f"{where}: obstacle {oid} pushed by {a.id} overlaps {b.id}"
                    )

    def _shared_move(self, b: Simulation, mover: Simulation, oid: str) -> None:
        """``mover`` moved ``oid``, which ``b`` knows: does ``b``'s plan still hold?"""
        ex = b.ex
        if ex is None or not ex.plan.found or ex.done or ex.pushing:
            return
        st = self.coord.state[b.id]
        g = b.goal_state
        kind = None
        if ex.plan.obstacle_id == oid:
            kind = "stolen-obstacle"
        elif invalid_reason(b, ex, set()) is not None:
            kind = "robot-obstacle"
        if kind is not None and g is not None:
            self.coord._count_conflicts(b, g, [(kind, mover.id)])
            st.pending = kind

    # -- the loop ----------------------------------------------------------------------------------
    def run(self, progress: Callable[[int], None] | None = None) -> MultiRunResult:
        from snamo import __version__

        for a in self.agents:
            a.new_report()
            self._machines[a.id] = self._agent_machine(a, None)
        # Every goal ends by itself (reached, failed, or its step or plan limit: a wait is a
        # step), and a parked robot only steps aside while another one waits for it; so the
        # run ends well before this bound. Reaching it is a bug, said loudly.
        limit = 1000 + 2 * sum(
            a.options.max_steps_per_goal * max(1, len(a.scenario.robot.goals)) for a in self.agents
        )
        while any(m is not None for m in self._machines.values()):
            if self.tick >= limit:
                alive = sorted(i for i, m in self._machines.items() if m is not None)
                msg = f"internal error: {', '.join(alive)} still running after {limit} ticks"
                raise RuntimeError(msg)
            for a in self.agents:
                m = self._machines.get(a.id)
                if m is None:
                    continue
                a._step = self.tick
                oid = a.ex.plan.obstacle_id if a.ex is not None else None
                before = {oid: self.truth.obstacles[oid]} if oid else {}
                try:
                    next(m)
                except StopIteration:
                    self._machines[a.id] = None
                self._after_step(a, before)
            self.tick += 1
            if progress is not None:
                progress(self.tick)
        for a in self.agents:
            a.report.timings = dict(a.timings)  # type: ignore[union-attr]
        s = self.scenario
        report = MultiRunReport(
            {
                "name": s.name,
                "source": str(s.source) if s.source else None,
                "resolution": s.resolution,
                "obstacles": len(s.world.obstacles),
                "robots": len(s.robots),
                "goals": sum(len(r.goals) for r in s.robots),
            },
            self.seed,
            [(a.id, a.report) for a in self.agents],  # type: ignore[misc]
            self.agents[0].dt,
            coordination=asdict(self.settings),
            events=_count(e.kind for e in self.coord.events),
            finish_steps=dict(self.finish),
            deadlocks_found=len(self.coord.deadlocks),
            deadlocks_resolved=len(self.coord.resolved),
            deadlock_cycles=[len(c) for c in self.coord.deadlocks],
            ticks=self.tick,
            snamo_version=__version__,
            options=self.agents[0].options_header(),
        )
        report.wall_time_s = time.perf_counter() - self.t_created
        report.timings = whole_run_timings(
            _sum_timings(a.timings for a in self.agents), report.wall_time_s
        )
        runs = {
            a.id: RunResult(a.report, a.trace, self.truth, a.knowledge)  # type: ignore[arg-type]
            for a in self.agents
        }
        return MultiRunResult(report, runs, self.truth, list(self.coord.events))


def _count(kinds: Any) -> dict[str, int]:
    out: dict[str, int] = {}
    for k in kinds:
        out[k] = out.get(k, 0) + 1
    return out


def _sum_timings(ts: Any) -> dict[str, float]:
    out: dict[str, float] = {}
    for t in ts:
        for k, v in t.items():
            out[k] = out.get(k, 0.0) + v
    return out


def run_multi(
    scenario: Scenario,
    planner: str | None = None,
    seed: int = 0,
    options: SimOptions | None = None,
    coordination: CoordinationSettings | None = None,
    **overrides: object,
) -> MultiRunResult:
    """Run every robot of ``scenario`` to the end of its goals, in lock-step."""
    return MultiSimulation(scenario, planner, seed, options, coordination, **overrides).run()
