"""The coordinator of several robots: reactions to conflicts, the wait-for graph,
deadlocks and evasions (beyond the paper; ``docs/multi_robot.md``); the robots' ways
and the places off them: :mod:`.ways`; stepping aside: :mod:`.evasion`."""

from __future__ import annotations

import random
from collections.abc import Callable, Sequence

from shapely.geometry import Polygon

from snamo.geometry import CONTACT_TOL, Pose
from snamo.planners.plan import Plan
from snamo.scenario.model import CoordinationSettings
from snamo.sim.coordination.conflicts import Conflicts, disc
from snamo.sim.coordination.deadlocks import Spot, cycle_through
from snamo.sim.coordination.evasion import evading
from snamo.sim.coordination.state import CoordEvent, Evasion, RobotState
from snamo.sim.coordination.ways import Ways
from snamo.sim.diagnose import MESSAGES
from snamo.sim.planning import plan_once
from snamo.sim.simulator import GoalState, Simulation
from snamo.sim.validity import Exec, invalid_reason
from snamo.world.knowledge import ROBOT_PREFIX, Knowledge, KnownObstacle
from snamo.world.world import World

#: Steps a robot whose own planner found no plan waits, while no other robot moves an
#: obstacle it knows, no other active robot moves and no push is under way, before it
#: gives its goal up (``docs/multi_robot.md``, "No plan, for now"); also the steps after
#: which robots still stuck in a deadlock give up when no robot moved.
QUIET_STEPS = 100
#: Plans such a robot makes again, per goal, after others moved obstacles it knows.
WORLD_RETRIES = 6
#: Times a parked robot gives way to the same waiting robot that is still not free.
MAX_YIELDS = 3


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
        #: Where the robots are going, and the places off their ways.
        self.ways = Ways(self.agents, self.state, truth, settings)
        self.events: list[CoordEvent] = []
        self.deadlocks: list[tuple[str, ...]] = []
        self.resolved: set[int] = set()
        self.evaders: dict[int, str] = {}  # deadlock index -> the robot that stepped aside
        #: Unresolved deadlocks by their robots, and the robots' poses when last tried.
        self._open: dict[frozenset[str], int] = {}
        self._yield_tried: dict[tuple[str, str], tuple[tuple[str, Pose], ...]] = {}
        self._open_poses: dict[frozenset[str], tuple[tuple[str, Pose], ...]] = {}
        self._discs: dict[tuple[str, float, float, float], Polygon] = {}
        #: Per deadlock, the (robot, place) evasions already tried.
        self.tried: dict[int, set[tuple[str, float, float]]] = {}
        #: Times a parked robot gave way to a waiting one (parked, waiting) since the waiting
        #: one last went on freely, and the robots given way to.
        self._yields: dict[tuple[str, str], int] = {}
        self._yielded_to: set[str] = set()
        #: Per robot, the moves of obstacles it knows that others made, and the last one's tick.
        self._moves_seen: dict[str, tuple[int, int]] = {}
        #: Per deadlock, the goal (index) each of its robots pursued when it was found.
        self._goals_then: dict[int, dict[str, int]] = {}
        #: Every robot's pose when last seen, and the tick one of them last changed.
        self._poses_seen: tuple[Pose, ...] = ()
        self._moved_at = 0

    def _plan_state(self, rid: str) -> tuple[int, bool]:
        st = self.state[rid]
        return st.wait_left, st.parked

    # -- bookkeeping ------------------------------------------------------------------------
    def event(self, kind: str, robots: tuple[str, ...], detail: str = "") -> None:
        self.events.append(CoordEvent(self.clock(), kind, robots, detail))

    def count_conflicts(self, a: Simulation, g: GoalState, found: list[tuple[str, str]]) -> None:
        st = self.state[a.id]
        new = [c for c in found if c not in st.episode]
        for kind, other in new:
            g.report.conflicts[kind] = g.report.conflicts.get(kind, 0) + 1
            self.event(kind, (a.id, other))
        st.episode = st.episode | frozenset(new)

    # -- planning around robots -------------------------------------------------------------------
    def planning_knowledge(self, a: Simulation, avoid: frozenset[str]) -> Knowledge:
        """``a``'s knowledge with the robots ``avoid`` (and parked ones) as unmovable discs
        and the obstacles others are pushing as unmovable."""
        k = a.knowledge.copy()
        # the conflict check's reach (radii plus half a step), and a quarter step more
        # so that a plan around a robot is not itself a conflict with it; but never over
        # ``a``'s own disc: robots that stopped closer than that (the collision guard lets
        # them come to contact) could otherwise never plan around each other, nor step
        # aside (every plan would start in collision)
        margin = 0.75 * a.step_length
        for b in self.agents:
            if b is a or not (b.id in avoid or self.state[b.id].parked):
                continue
            gap = a.pose.distance(b.pose) - a.radius - 2 * CONTACT_TOL
            r = min(b.radius + margin, max(gap, 0.5 * b.radius))
            key = (b.id, b.pose.x, b.pose.y, r)
            shape = self._discs.get(key)
            if shape is None:  # one polygon per robot pose: failed plans are then recognised
                shape = self._discs[key] = disc(b.pose.x, b.pose.y, r)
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
        self.event("replan", (a.id, *sorted(avoid)), why)
        st.ours = plan_once(a, gi, goal, why, g, knowledge=self.planning_knowledge(a, avoid))
        return st.ours

    def _stuck_behind_parked(self, a: Simulation, others: frozenset[str]) -> bool:
        """Every robot ``a`` waits for is parked (or waits for the world) and already failed
        to step aside from where they all are now, or gave way :data:`MAX_YIELDS` times
        without ``a`` getting free: waiting longer cannot help."""
        if not self.cfg.evade:
            return False
        for p in others:
            st = self.state[p]
            tried = self._yield_tried.get((p, a.id)) == self._around(frozenset((p, a.id)))
            tried = tried or self._yields.get((p, a.id), 0) >= MAX_YIELDS
            if not (st.parked or st.stalled is not None) or st.evade is not None or not tried:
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

    def wait(self, a: Simulation, on: frozenset[str], hard: bool, why: str) -> list[str]:
        st = self.state[a.id]
        st.phase, st.hard, st.waiting_on = "waited", hard, on
        n = self.rng.randint(self.cfg.wait_min, self.cfg.wait_max) if self.cfg.wait else 1
        st.wait_left = max(0, n - 1)
        self.event("wait", (a.id, *sorted(on)), f"{why}, {n} steps" + (" (hard)" if hard else ""))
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
        if ex is st.ended:  # its deadlock ended the goal: at once, no waiting for the world
            return None
        if ex.pushing:
            return self._pushing(a, ex, g)
        poses = tuple(b.pose for b in self.agents)
        if poses != self._poses_seen:  # some robot moved (or pushed) since last seen
            self._poses_seen, self._moved_at = poses, self.clock()
        last = g.report.steps + 1 >= a.options.max_steps_per_goal
        if st.doom is None and (last or self.clock() - self._moved_at > QUIET_STEPS):
            self._stuck_for_good(a, last)  # never on the step limit while deadlocked
        if st.doom is not None:  # no resolution of its deadlock exists: give up at once
            return self._doomed(a, g)
        if st.evade is not None:
            return evading(self, a, gi, goal, ex, g)
        if st.pending is not None:
            why, st.pending = st.pending, None
            return self.replan(a, gi, goal, g, why, st.avoid)
        if st.wait_left > 0:
            st.wait_left -= 1
            return [f"wait for {', '.join(sorted(st.waiting_on))}"]
        if ex.plan.found:
            st.stalled = None  # it has a plan again: it no longer waits for the world
            if ex is not st.ours or not st.avoid:
                st.intent, st.intent_pose = ex, a.pose
        elif ex is st.ours:  # no way around the robots: wait for them, then plan again
            on = st.planned_around or st.waiting_on
            if on and self._stuck_behind_parked(a, on):
                names = ", ".join(sorted(on))
                return Exec(-1, Plan(reason=f"blocked by parked robot {names}"), [])
            if not st.retry:
                st.retry = True
                if st.avoid:
                    st.failed_around = self._around(st.avoid)
                on = st.planned_around or st.waiting_on
                return self.wait(a, on, True, "no plan around robots")
            st.retry = False
            if self._resumable(a, st):
                assert st.intent is not None
                self.event("resume", (a.id,), "the plan before the conflict")
                st.ours, st.avoid = None, frozenset()
                return st.intent  # still where it left it: resume the plan, no new search
            return self.replan(a, gi, goal, g, "after waiting", frozenset())
        else:
            return self._no_plan(a, gi, goal, ex, g)
        if ex.done:
            return None
        found = self.found.conflicts(a, ex) if self.cfg.conflicts else []
        if found:
            self.count_conflicts(a, g, found)
            others = frozenset(o for _, o in found)
            if st.phase == "free" and self.cfg.wait:
                return self.wait(a, others, False, "conflict")
            tried = self._around(st.avoid | others) == st.failed_around
            if st.phase in ("free", "waited") and self.cfg.replan and not tried:
                st.phase, st.waiting_on = "replanned", others
                return self.replan(a, gi, goal, g, "robot conflict", st.avoid | others)
            if tried and self._stuck_behind_parked(a, others):
                names = ", ".join(sorted(others))
                return Exec(-1, Plan(reason=f"blocked by parked robot {names}"), [])
            return self.wait(a, others, True, "conflict persists")
        held = self.found.guard(a, ex)
        if held:
            robots = frozenset(h for h in held if h in self.by_id)
            if not found and robots:
                self.count_conflicts(a, g, [("robot-robot", r) for r in robots])
            return self.wait(a, robots or st.waiting_on, True, "held: " + ", ".join(held))
        st.phase, st.hard, st.waiting_on, st.episode = "free", False, frozenset(), frozenset()
        if a.id in self._yielded_to:  # it goes on freely: the robots that gave way helped
            self._yielded_to.discard(a.id)
            self._yields = {k: n for k, n in self._yields.items() if k[1] != a.id}
        return None

    def _no_plan(
        self, a: Simulation, gi: int, goal: Pose, ex: Exec, g: GoalState
    ) -> Exec | list[str] | None:
        """``a``'s own planner found no plan (``ex``). Alone, that is the goal's end; among
        robots that still move obstacles it may not last: ``a`` waits, and plans again
        once another robot has moved an obstacle ``a`` knows and no push is under way (at
        most :data:`WORLD_RETRIES` times per goal). It gives up (None) when no other robot
        is active any more, when its retries are used up, when for :data:`QUIET_STEPS`
        steps no such move came, no other active robot moved and no push was under way
        (the others are stuck too: nothing will change), or one step before its step
        limit (so that the goal ends on "no plan", not on the limit)."""
        st = self.state[a.id]
        now, moves = self.clock(), self._moves_seen.get(a.id, (0, 0))
        active = [b for b in self.agents if b is not a and not self.state[b.id].parked]
        if st.stalled is None or st.stalled[0] is not ex:
            st.stalled = (ex, moves[0], now)
            st.others_seen, st.others_moved = (), now
        _, moves_then, since = st.stalled
        tries = st.world_tries[1] if st.world_tries[0] == gi else 0
        pushing = any(b.ex is not None and b.ex.pushing for b in active)
        others = tuple((b.id, b.pose) for b in active)
        if others != st.others_seen or pushing:  # the others still go on: wait for them
            st.others_seen, st.others_moved = others, now
        quiet = now - max(since, moves[1], st.others_moved) > QUIET_STEPS
        last = g.report.steps + 1 >= a.options.max_steps_per_goal
        if not active or tries >= WORLD_RETRIES or quiet or last:
            st.stalled = None
            return None
        if moves[0] != moves_then and not pushing:
            st.stalled, st.world_tries = None, (gi, tries + 1)
            return plan_once(a, gi, goal, "world changed", g)
        names = ", ".join(sorted(b.id for b in active))
        st.phase, st.hard, st.waiting_on = "free", False, frozenset()
        return [f"no plan: waits for {names} to change the world"]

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
            return self.wait(a, on, True, "pushing: " + ", ".join(sorted(on) or held))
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
            # a hard wait on a parked robot (or one with no plan, waiting for the world to
            # change): that robot steps aside (it has nowhere to go)
            parked = sorted(
                o
                for o in edges.get(a.id, ())
                if self.state[o].parked or self.state[o].stalled is not None
            )
            if not self.cfg.evade:
                return
            for p in parked:  # the first that may still help
                poses = self._around(frozenset((p, a.id)))
                if self.state[p].evade is not None or self._yield_tried.get((p, a.id)) == poses:
                    continue  # stepping aside already, or it found no place from there
                if self._yields.get((p, a.id), 0) >= MAX_YIELDS:
                    continue  # it gave way that often and ``a`` is still stuck: no more
                self._yield_tried[(p, a.id)] = poses
                self._yields[(p, a.id)] = self._yields.get((p, a.id), 0) + 1
                self._yielded_to.add(a.id)
                self.state[p].evade = Evasion((p, a.id), None)
                self.event("evade", (p, a.id), "parked robot yields")
                self.wake(p)
                return
            return
        members = frozenset(cycle)
        poses = self._around(members)
        idx = self._open.get(members)
        if idx is None:
            idx = len(self.deadlocks)
            self.deadlocks.append(cycle)
            self._open[members] = idx
            self._goals_then[idx] = {r: self._goal_index(r) for r in cycle}
            x, y = self._place(cycle)
            detail = f"wait-for cycle of length {len(cycle)} near ({x:.2f}, {y:.2f})"
            self.event("deadlock", cycle, detail)
        elif self._open_poses.get(members) == poses and any(
            self.state[r].evade is not None for r in cycle
        ):
            return  # the same deadlock, being broken: nothing new to try
        if self._open_poses.get(members) != poses:
            self.tried[idx] = set()  # the robots moved: every place may be tried again
        self._open_poses[members] = poses
        if self.cfg.evade:
            self.give_way(idx, cycle)

    def _place(self, robots: tuple[str, ...]) -> tuple[float, float]:
        """Where robots are: the mean of their positions."""
        xs = [self.by_id[r].pose.x for r in robots]
        ys = [self.by_id[r].pose.y for r in robots]
        return sum(xs) / len(xs), sum(ys) / len(ys)

    def give_way(self, idx: int, cycle: tuple[str, ...]) -> None:
        """The robot of the cycle with the shortest way to a place off the others' paths
        steps aside (places and robots already tried excluded); none: the static map
        decides whether the deadlock can ever be broken."""
        tried = self.tried.setdefault(idx, set())
        best: tuple[float, int, str, list[Spot]] | None = None
        for rid in cycle:
            b, st = self.by_id[rid], self.state[rid]
            if st.evade is not None or st.parked or (b.ex is not None and b.ex.pushing):
                continue
            places = [p for p in self.ways.spots(b, cycle) if (rid, p.x, p.y) not in tried]
            if places:
                cost = (places[0].way, -self.priority[rid])
                if best is None or cost < best[:2]:
                    best = (*cost, rid, places)
        if best is None:
            if self.ways.impossible(cycle):
                self._doom(cycle)
            else:
                self.event("evade", cycle, "no place to step aside")
            return
        _, _, rid, places = best
        self.state[rid].evade = Evasion(cycle, idx, spots=places)
        self.evaders[idx] = rid
        p = places[0]
        detail = f"breaks the deadlock: {p.way:.2f} m to ({p.x:.2f}, {p.y:.2f})"
        self.event("evade", (rid, *[c for c in cycle if c != rid]), detail)

    def _doom(self, cycle: tuple[str, ...]) -> None:
        x, y = self._place(cycle)
        names = ", ".join(sorted(cycle))
        msg = (
            f"deadlock: robots {names} cannot pass each other near ({x:.2f}, {y:.2f}): "
            "none of them can reach a place off the others' paths"
        )
        self.event("deadlock-unresolvable", cycle, msg)
        for rid in cycle:
            where = {"robots": sorted(cycle), "place": [x, y], "message": MESSAGES["deadlock"]}
            self.state[rid].doom = (msg, where)

    def _stuck_for_good(self, a: Simulation, last: bool) -> None:
        """``a`` is one step before its step limit, or no robot moved for
        :data:`QUIET_STEPS` steps (nothing will change any more). When it is still stuck
        in a deadlock not resolved (it waits for robots of the cycle, or gives way for
        it), every try to break it failed: the goals of the cycle's robots still stuck in
        it end now with class ``deadlock`` and the message, never on the limit. (With
        ``evade: false``, an ablation, nothing tries: the goals end on the limit.)"""
        if not (self.cfg.deadlocks and self.cfg.evade):
            return
        for members, idx in self._open.items():
            if a.id not in members or idx in self.resolved or not self._stuck_in(a.id, idx):
                continue
            cycle = self.deadlocks[idx]
            x, y = self._place(cycle)
            names = ", ".join(sorted(cycle))
            why = (
                f"{a.id} is at its last step" if last else f"no robot moved for {QUIET_STEPS} steps"
            )
            msg = (
                f"deadlock: robots {names} still cannot pass each other near "
                f"({x:.2f}, {y:.2f}): every try to give way failed and {why}"
            )
            self.event("deadlock-unresolvable", cycle, msg)
            where = {"robots": sorted(cycle), "place": [x, y], "message": MESSAGES["deadlock"]}
            for rid in cycle:
                if rid == a.id or self._stuck_in(rid, idx):
                    self.state[rid].doom = (msg, where)
            return

    def _stuck_in(self, rid: str, idx: int) -> bool:
        """Is ``rid`` still held by deadlock ``idx``: giving way for it, or not gone on
        freely since it last waited for one of its robots?"""
        st = self.state[rid]
        if st.parked:
            return False
        if st.evade is not None:
            return st.evade.deadlock == idx
        return bool(st.waiting_on & (set(self.deadlocks[idx]) - {rid}))

    def _doomed(self, a: Simulation, g: GoalState) -> Exec:
        st = self.state[a.id]
        assert st.doom is not None
        msg, where = st.doom
        st.doom, st.evade, st.pending, st.wait_left = None, None, None, 0
        st.hard, st.waiting_on = False, frozenset()
        g.report.failure_class, g.report.diagnosis = "deadlock", where
        st.ended = Exec(-1, Plan(reason=msg), [])
        return st.ended

    def mark_resolved(self, ev: Evasion, a: Simulation) -> None:
        """The others of ``ev``'s deadlock have moved past ``a``, which stepped aside."""
        idx = ev.deadlock
        if idx is None or idx in self.resolved:
            return
        self.resolved.add(idx)
        cycle = self.deadlocks[idx]
        self._open.pop(frozenset(cycle), None)
        self.event("deadlock-resolved", cycle, f"{a.id} stepped aside, the others passed")

    def _goal_index(self, rid: str) -> int:
        g = self.by_id[rid].goal_state
        return g.report.index if g is not None else 0

    def resolve_finished(self) -> None:
        """Deadlocks whose robots all reached their goals from the one each pursued when
        the deadlock was found are resolved (they moved past each other, whoever gave way;
        a goal that failed before the deadlock, for its own reasons, does not count)."""
        for idx, cycle in enumerate(self.deadlocks):
            if idx in self.resolved:
                continue
            then = self._goals_then.get(idx, {})
            runs = [(self.by_id[r].report, then.get(r, 0)) for r in cycle]
            if all(
                r is not None
                and any(g.index >= i for g in r.goals)
                and all(g.reached for g in r.goals if g.index >= i)
                for r, i in runs
            ):
                self.resolved.add(idx)
                self._open.pop(frozenset(cycle), None)
                self.event("deadlock-resolved", cycle, "the robots reached their goals")

    # -- what others moved ------------------------------------------------------------------
    def shared_move(self, b: Simulation, mover: Simulation, oid: str) -> None:
        """``mover`` moved ``oid``, which ``b`` knows: does ``b``'s plan still hold?"""
        n, _ = self._moves_seen.get(b.id, (0, 0))
        self._moves_seen[b.id] = (n + 1, self.clock())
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
