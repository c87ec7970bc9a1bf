"""make-and-execute-plan: the simulated robot's sense-plan-act loop (notes, section 3).

The simulator owns the true world; the robot owns its knowledge ``w``. Each step:
execute one primitive (at most one step long: :mod:`snamo.sim.stepping`), sense, check
the plan's validity (:mod:`snamo.sim.validity`), re-plan when it became invalid. The
true world is checked at every step (:class:`SafetyViolation` on any overlap), and so
are S-NAMO's promises (:class:`~snamo.sim.promises.PromiseViolation`): a bug, never a
silent pass. An unreached goal gets a failure class (:mod:`snamo.sim.diagnose`).

People (a scenario's ``humans:``, issue 22) walk in the same true world
(:class:`~snamo.people.crowd.Crowd`, stepped once per tick before the robots). The
robot sees them with its geometric sensor (``Knowledge.humans``), never moves into
one, nor moves an obstacle into one: a step that would (its swept disc, or the moved
obstacle's swept footprint by :mod:`snamo.world.sweep`'s rule) is a wait instead
(``human_wait_s``), the plan kept (:mod:`snamo.sim.people_step`); and the people
promise is checked after every step (:func:`snamo.sim.promises.check_people`).
Planning around people is the planner's (``humans`` setting).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Generator, Iterable
from dataclasses import dataclass, field
from typing import Any, Protocol

from shapely.geometry import Polygon

from snamo.geometry import Pose
from snamo.people.crowd import Crowd, RobotDisc
from snamo.people.state import HumanState
from snamo.planners import Planner, make_planner
from snamo.planners.social import TabooLayer
from snamo.scenario.model import Scenario
from snamo.sim import promises
from snamo.sim.diagnose import diagnose_goal
from snamo.sim.executor import Executor, make_executor
from snamo.sim.held_steps import push_ended
from snamo.sim.look_when_stuck import look_failed, look_when_stuck
from snamo.sim.loop import Lockstep, tick_limit
from snamo.sim.next_goal import keep_next_goal, strands_at_push
from snamo.sim.options import SimOptions
from snamo.sim.people_step import (
    PERSON_IN_THE_WAY,
    PERSON_REPLAN_S,
    people_in_the_way,
    plan_around_people,
)
from snamo.sim.planning import go_on, plan_once
from snamo.sim.push_noise import PushSampler
from snamo.sim.report import GoalReport, PeopleMeter, RunReport, run_options
from snamo.sim.safety import SafetyViolation, TruthIndex
from snamo.sim.sensors import Sensors
from snamo.sim.stepping import entering_unobserved_step, execute_step
from snamo.sim.taboo_ends import taboo_ends
from snamo.sim.trace import Trace
from snamo.sim.validity import (
    VALIDITY_SLACK,
    Exec,
    FailedGoals,
    FailedLooks,
    invalid_reason,
    not_pushable,
)
from snamo.social.metrics import PlacementMetrics
from snamo.world.knowledge import Knowledge
from snamo.world.push_model import effective_model
from snamo.world.world import World

__all__ = [
    "VALIDITY_SLACK",
    "GoalState",
    "Referee",
    "RunResult",
    "SafetyViolation",
    "SimOptions",
    "Simulation",
]


@dataclass
class RunResult:
    report: RunReport
    trace: Trace
    truth: World
    knowledge: Knowledge


@dataclass
class GoalState:
    """The goal being pursued: its report, and what its pushes moved."""

    report: GoalReport
    start_poly: dict[str, Polygon] = field(default_factory=dict)
    moved_ids: list[str] = field(default_factory=list)
    t0: float = 0.0
    #: The robot's pose when the goal started (the diagnosis plans from there too).
    start_pose: Pose | None = None
    #: Slips per obstacle in this goal (issue 23).
    slips: dict[str, int] = field(default_factory=dict)
    #: The obstacles looked at when stuck in this goal (:mod:`snamo.planners.stuck_look`).
    looked: list[str] = field(default_factory=list)
    #: Keep the next goal (:mod:`snamo.sim.next_goal`): the placements checked (the
    #: knowledge's version then, and True: it would strand the next goal), how many
    #: checks were made, how many placements refused, and whether the
    #: refusals were dropped for this goal (they left no plan).
    next_goal_checked: dict[tuple[str, int, int, int, int], tuple[int, bool]] = field(
        default_factory=dict
    )
    next_goal_checks: int = 0
    next_goal_refused: int = 0
    next_goal_given_up: bool = False
    #: The goal's last step spent waiting for people (its step count then) and who they
    #: were: a goal that ends on its limit at that step is class ``people``
    #: (:mod:`snamo.sim.diagnose`).
    people_wait: tuple[int, tuple[str, ...]] = (-1, ())


class Referee(Protocol):
    """Consulted before every step of a robot that shares the world with others
    (:mod:`snamo.sim.coordination`): None (go on), a new plan to follow, or the events
    of one step waited."""

    def decide(
        self, sim: Simulation, gi: int, goal: Pose, ex: Exec, g: GoalState
    ) -> Exec | list[str] | None: ...


class Simulation:
    """One run of a scenario with one planner. Deterministic for a scenario and seed."""

    def __init__(
        self,
        scenario: Scenario,
        planner: str | None = None,
        seed: int = 0,
        options: SimOptions | None = None,
        truth: World | None = None,
        crowd: Crowd | None = None,
        **planner_overrides: object,
    ) -> None:
        """``truth``: the true world to act in, shared with other robots (several-robot
        runs, :mod:`snamo.sim.multi`); None = a copy of the scenario's world. ``crowd``:
        the people in it, shared likewise; None = the scenario's people (if any) in
        ``truth``, stepped by this robot's run."""
        from snamo.sim.warmup import warm_up

        #: When the run began (its report's ``wall_time_s`` counts from here).
        self.t_created = time.perf_counter()
        warm_up()  # numba compile or cache load, out of the plans' clocks
        warm_s = time.perf_counter() - self.t_created
        self.scenario = scenario
        self.options = options or SimOptions()
        self.seed = seed
        self.planner_name = planner or scenario.planner.algorithm
        self.planner_overrides = dict(planner_overrides)
        self.planner: Planner = make_planner(self.planner_name, scenario, **planner_overrides)
        cfg = getattr(self.planner, "config", None)
        self.social_movability = bool(getattr(cfg, "social_movability", False))
        self.social_placement = bool(getattr(cfg, "social_placement", False))
        r = scenario.robot
        self.radius = r.radius
        self.id = r.id
        self.truth = scenario.world.copy() if truth is None else truth
        self.knowledge = Knowledge.seeded(
            self.truth, r.knows, r.movable_classes, r.push_only_classes
        )
        t_sensors = time.perf_counter()
        self.sensors = Sensors(
            r.geometric,
            r.semantic,
            self.truth,
            self.options.occlusion,
            scenario.resolution,
            mark_unidentifiable=self.social_movability,
        )
        sensors_s = time.perf_counter() - t_sensors
        self.pose = r.start
        self.step_length = self.options.step_length or scenario.resolution
        self.knowledge.sense_step = self.step_length  # where it senses along a push
        self.dt = self.step_length / self.options.speed
        self.taboo = TabooLayer(self.truth.taboo_zones)
        if crowd is None and scenario.humans:
            crowd = Crowd(scenario.humans, self.truth, self.dt, seed)
        #: The people of the run (None: nobody around).
        self.crowd: Crowd | None = crowd
        self.people_meter = PeopleMeter(
            scenario.people.personal_space_m, scenario.people.front_time_s
        )
        #: Crowd events (a person stops, waits, steps aside) for the next trace step.
        self.people_events: list[str] = []
        self._tick_xy = (r.start.x, r.start.y)
        self._person_waits = 0  # consecutive steps waited for people
        #: How held obstacles respond (kinematic, physics: :mod:`snamo.sim.executor`).
        self.executor: Executor = make_executor(self.options.executor, self.dt, self.options.speed)
        #: The push model pushes are executed with (None: exact pushes), its scale, and
        #: the run's seeded sampler (issue 23, :mod:`snamo.sim.push_noise`).
        self.push_model, self.push_noise = effective_model(
            scenario.push_model, self.options.push_noise
        )
        self.push_sampler: PushSampler | None = None
        if self.push_model is not None and self.executor.exact:  # physics: the engine decides
            self.push_sampler = PushSampler(self.push_model, self.push_noise, seed, r.id)
        use_model = getattr(self.planner, "use_push_model", None)
        if use_model is not None:  # robust planning reads the model pushes run under
            use_model(self.push_model)
        self.placement = PlacementMetrics(scenario)  # report metrics (lazy layer)
        self.trace = Trace(scenario.name, self.planner_name, seed, self.dt)
        self.moved_ever: set[str] = set()
        #: Per obstacle, its last push's planned end placement and planned length (what
        #: the planner could have known of a taboo end: ``taboo_ends``, docs/report.md).
        self.last_push: dict[str, tuple[Polygon | None, float]] = {}
        self._step = 0
        self._reached: tuple[int, ...] = ()
        self.truth_index = TruthIndex(self.truth, self.radius)
        #: Where a look failed to identify an obstacle (:class:`~snamo.sim.validity.FailedLooks`).
        self.failed_looks = FailedLooks(self.step_length)
        #: The goals' last "no plan" answers (:class:`~snamo.sim.validity.FailedGoals`).
        self.failed_goals = FailedGoals()
        #: Wall time spent per part of the run (seconds; docs/report.md, ``timings_s``).
        self.timings = {
            "warm_up": warm_s,
            "sensors": sensors_s,
            "planning": 0.0,
            "sensing": 0.0,
            "safety": 0.0,
            "validity": 0.0,
            "diagnosis": 0.0,
        }
        #: Several robots: the coordinator consulted before every step (None: one robot).
        self.coord: Referee | None = None
        #: People in the scenario: the people guard consulted before every step
        #: (:mod:`snamo.sim.people_guard`; None: nobody around).
        self.people_guard: Referee | None = None
        if getattr(scenario, "humans", ()):
            from snamo.sim.people_guard import PeopleGuard

            self.people_guard = PeopleGuard(self)
        #: The plan being executed and the current goal's state (read by the coordinator).
        self.ex: Exec | None = None
        self.goal_state: GoalState | None = None
        #: Stepping aside for another robot (trace steps say component "evade").
        self.evading = False
        self.report: RunReport | None = None

    @property
    def step_index(self) -> int:
        return self._step

    def set_tick(self, tick: int) -> None:
        """The loop's tick: the index of the next step (with one robot, the steps so far)."""
        self._step = tick
        self._tick_xy = (self.pose.x, self.pose.y)

    def humans(self) -> tuple[HumanState, ...]:
        """The people now (empty without people)."""
        return self.crowd.snapshot() if self.crowd is not None else ()

    def disc(self) -> RobotDisc:
        """This robot as the people see it: where it is, at the velocity of its last step."""
        x0, y0 = self._tick_xy
        x, y = self.pose.x, self.pose.y
        return RobotDisc(self.id, x, y, self.radius, (x - x0) / self.dt, (y - y0) / self.dt)

    def step_people(self, tick: int) -> None:
        """The loop's ``each_tick`` of a one-robot run: the people walk one tick."""
        if self.crowd is not None:
            self.people_events += self.crowd.step(self.dt, [self.disc()])

    def person_wait_step(
        self, gi: int, ex: Exec, g: GoalState, events: list[str], ids: Iterable[str] | None = None
    ) -> None:
        """Spend one step in place because of people ``ids`` (default: those the people
        guard waits for; ``human_wait_s``, ``GoalState.people_wait``); the plan is kept."""
        self._step += 1
        g.report.steps += 1
        g.report.human_wait_s += self.dt
        if ids is None:
            ids = self.people_guard.waited_for if self.people_guard is not None else ()
        g.people_wait = (g.report.steps, tuple(ids))
        self._check_safety(None)
        events = events + self._sense()
        self._record(gi, "wait", None, ex.record, None, events)

    def world_changed(self) -> None:
        """Another robot moved an obstacle of the shared true world."""
        self.truth_index.rebuild()

    def _check_safety(self, pushed: str | None) -> None:
        """The safety invariant on the true world, after every step."""
        t0 = time.perf_counter()
        try:
            where = f"step {self._step} (planner {self.planner_name}, {self.scenario.name})"
            self.truth_index.check(self.pose.x, self.pose.y, pushed, where)
            if self.crowd is not None:
                humans = self.crowd.snapshot()
                promises.check_people(self, pushed, humans)
                if self.goal_state is not None:
                    self.people_meter.observe(
                        self.goal_state.report, self.pose.x, self.pose.y, self.radius,
                        humans, self.dt,
                    )  # fmt: skip
        finally:
            self.timings["safety"] += time.perf_counter() - t0

    # -- sensing --------------------------------------------------------------------------
    def _sense(self) -> list[str]:
        t0 = time.perf_counter()
        res = self.sensors.sense(self.truth, self.knowledge, self.pose)
        self.knowledge.note_look(self.pose.x, self.pose.y, self.pose.yaw)
        self.timings["sensing"] += time.perf_counter() - t0
        events = [f"seen {i}" for i in res.new]
        events += [f"identified {i} as {self.knowledge.obstacles[i].cls}" for i in res.identified]
        events += [f"unidentifiable {i}" for i in res.unidentifiable]
        if self.crowd is not None:
            first = self.sensors.see_humans(
                self.crowd.snapshot(), self.knowledge, self.pose, self._step * self.dt
            )
            events += [f"saw person {i}" for i in first]
        return events

    def _invalid_reason(self, ex: Exec, new_ids: set[str]) -> str | None:
        t0 = time.perf_counter()
        try:
            return invalid_reason(self, ex, new_ids)
        finally:
            self.timings["validity"] += time.perf_counter() - t0

    def _make_plan(self, goal_index: int, goal: Pose, why: str, g: GoalState) -> Exec:
        ex = plan_once(self, goal_index, goal, why, g)
        oid = self.failed_looks.repeated(ex.plan, self.knowledge)
        if oid is not None:
            # that plan is never executed: plan again, the obstacle now unmovable
            self.knowledge.mark_unidentifiable(oid)
            self._record(goal_index, "idle", None, ex.record, None, [f"unidentifiable {oid}"])
            ex = plan_once(self, goal_index, goal, "unidentifiable", g)
        return keep_next_goal(self, goal_index, goal, g, ex)

    def _record(
        self,
        gi: int,
        action: str,
        comp: str | None,
        plan: int,
        pushed: str | None,
        events: list[str],
    ) -> None:
        if self.people_events:
            events = self.people_events + events
            self.people_events = []
        if self.options.record_trace:
            t, snap = self._step, self.truth_index.snapshot
            step = (t, gi, t * self.dt, self.pose, action, comp, plan, pushed, snap)
            self.trace.record(
                *step, self.knowledge, tuple(events), self._reached, humans=self.humans()
            )

    def step_once(
        self, gi: int, ex: Exec, g: GoalState, progress: Callable[[int, int], None] | None
    ) -> str | None:
        """Execute one step of ``ex``, sense, and say why the plan is now invalid (or None)."""
        m = ex.current
        if m.op in ("push", "turn") and not ex.pushing:
            why = not_pushable(self, ex) or strands_at_push(self, gi, g, ex)
            if why is not None:
                return why  # never start a push the promises forbid: re-plan instead
        if m.op == "push":
            why = entering_unobserved_step(self, ex)
            if why is not None:  # stop before the obstacle enters the zone: re-plan
                if ex.pushing:
                    stop = push_ended(self, ex, why)
                    self._record(gi, "idle", m.component.value, ex.record, None, stop)
                return why
        if self.crowd is not None:
            blocking = people_in_the_way(self, ex)
            if blocking:  # never move into a person: wait (a push pauses), keep the plan
                self.person_wait_step(gi, ex, g, [f"waiting for {', '.join(blocking)}"], blocking)
                if progress is not None:
                    progress(gi, g.report.steps)
                self._person_waits += 1
                if self._person_waits * self.dt >= PERSON_REPLAN_S - 1e-9 and not ex.pushing:
                    self._person_waits = 0
                    return PERSON_IN_THE_WAY
                return None
            self._person_waits = 0
        version = self.knowledge.version
        action, pushed, events = execute_step(self, ex, g)
        self._step += 1
        g.report.steps += 1
        self._check_safety(pushed)
        events += self._sense()
        new_ids = {e.split()[1] for e in events if e.startswith("seen ")}
        why = None
        if action == "failed-push":
            why = "failed push"
        elif action == "slip":
            why = promises.SLIP
        elif ex.drifted:
            ex.drifted = False
            why = promises.DRIFT
            g.report.drift_replans += 1
        elif action == "blocked":
            why = "new obstacle"
        elif ex.looked:
            why = look_failed(self, ex)
        if why is None and self.knowledge.version != version:
            why = self._invalid_reason(ex, new_ids)
        if why is not None and ex.pushing:
            events += push_ended(self, ex, why)  # stopped halfway
        comp = "evade" if self.evading else m.component.value
        self._record(gi, action, comp, ex.record, pushed, events)
        if progress is not None:
            progress(gi, g.report.steps)
        return why

    def wait_step(self, gi: int, ex: Exec, g: GoalState, events: list[str]) -> None:
        """Spend one step in place (several robots: waiting for another one)."""
        self._step += 1
        g.report.steps += 1
        g.report.wait_steps += 1
        self._check_safety(None)
        events = events + self._sense()
        self._record(gi, "wait", None, ex.record, None, events)

    def run_goal(
        self, gi: int, goal: Pose, progress: Callable[[int, int], None] | None
    ) -> GoalReport:
        machine = self.goal_machine(gi, goal, progress)
        while True:
            try:
                next(machine)
            except StopIteration as stop:
                return stop.value  # type: ignore[no-any-return]

    def goal_machine(
        self, gi: int, goal: Pose, progress: Callable[[int, int], None] | None
    ) -> Generator[None, None, GoalReport]:
        """Pursue goal ``gi`` until reached or given up; yields after every step (so that
        several robots can act in lock-step) and returns the goal's report."""
        opt = self.options
        rep = GoalReport(gi, [goal.x, goal.y, math.degrees(goal.yaw)])
        g = GoalState(rep, dict(self.truth_index.snapshot), start_pose=self.pose)
        self.goal_state = g
        self.knowledge.keep_clear = self.knowledge.committed = ()  # held for one goal
        self.people_meter.start_goal()
        t0 = time.perf_counter()
        events = self._sense()
        self._record(gi, "idle", None, -1, None, ["goal " + str(gi + 1)] + events)
        ex = self._make_plan(gi, goal, "start", g)
        while True:
            self.ex = ex
            d: Exec | list[str] | None = None
            wait = self.wait_step
            if self.people_guard is not None:  # people first: wait, pause, ask, re-plan
                d = self.people_guard.decide(self, gi, goal, ex, g)
                wait = self.person_wait_step  # a wait for people: human_wait_s
            if d is None and self.coord is not None:
                d = self.coord.decide(self, gi, goal, ex, g)
                wait = self.wait_step
            if d is not None:
                if isinstance(d, Exec):  # planned again (around robots or people, aside)
                    ex = d
                    if rep.plans >= opt.max_plans_per_goal:
                        rep.failure = f"plan limit ({opt.max_plans_per_goal}) reached"
                        break
                    continue
                wait(gi, ex, g, d)  # wait one step, for the reason given
                if progress is not None:
                    progress(gi, rep.steps)
                yield
                if rep.steps >= opt.max_steps_per_goal and not ex.finishing_push(
                    rep.steps - opt.max_steps_per_goal, self.step_length
                ):
                    rep.failure = f"step limit ({opt.max_steps_per_goal}) reached"
                    break
                continue
            if not ex.plan.found:
                look = look_when_stuck(self, gi, goal, g, ex.plan)
                if look is not None:  # go and look at what could open a way, then re-plan
                    ex = look
                    continue
                rep.failure = ex.plan.reason
                break
            if ex.done:
                if self.pose.distance(goal) < 1e-6:
                    rep.reached = True
                    self._reached = (*self._reached, gi)
                    break
                ex, why = go_on(self, ex)  # the plan's next move, or why to plan again
                if why is None:
                    continue
            else:
                taken = rep.steps
                why = self.step_once(gi, ex, g, progress)
                if rep.steps != taken:  # one yield per step taken: the loop's tick is the step
                    yield
                if why is None and (
                    rep.steps < opt.max_steps_per_goal
                    or ex.finishing_push(rep.steps - opt.max_steps_per_goal, self.step_length)
                ):
                    continue  # past the step limit, a push under way is finished first
            if rep.steps >= opt.max_steps_per_goal:
                rep.failure = f"step limit ({opt.max_steps_per_goal}) reached"
                break
            if rep.plans >= opt.max_plans_per_goal:
                rep.failure = f"plan limit ({opt.max_plans_per_goal}) reached"
                break
            assert why is not None
            if why == PERSON_IN_THE_WAY:
                ex = plan_around_people(self, gi, goal, g) or ex
                continue
            ex = self._make_plan(gi, goal, why, g)
        rep.sim_time_s = rep.steps * self.dt
        rep.close(g.start_poly, g.moved_ids, self.moved_ever, self.truth, self.knowledge,
                  self.placement.measure, self.taboo.intrusion_area)  # fmt: skip
        rep.taboo_ends = taboo_ends(
            rep.taboo_intruders, self.truth, self.last_push, self.push_model
        )
        if not rep.reached and opt.diagnose and rep.failure_class is None:
            rep.failure_class, rep.diagnosis = diagnose_goal(self, gi, goal, rep, progress)
        rep.wall_time_s = time.perf_counter() - t0
        return rep

    def options_header(self) -> dict[str, Any]:
        """Every option that changes the run's behaviour (report header ``options``)."""
        return run_options(
            self.options, self.scenario, self.step_length, self.planner_name, self.planner_overrides
        )

    def new_report(self) -> RunReport:
        """The run's report, goals still empty."""
        cfg = getattr(self.planner, "config", None)
        report = RunReport.start(
            self.planner_name, cfg, self.scenario, self.seed, self.options_header()
        )
        self.trace.options = report.options
        self.report = report
        return report

    def machine(
        self, progress: Callable[[int, int], None] | None = None
    ) -> Generator[None, None, None]:
        """Every goal in order, one step per ``next``; the goals' reports go to ``self.report``."""
        report = self.report if self.report is not None else self.new_report()
        for gi, goal in enumerate(self.scenario.robot.goals):
            report.goals.append((yield from self.goal_machine(gi, goal, progress)))
        report.timings = dict(self.timings)

    def result(self) -> RunResult:
        assert self.report is not None
        return RunResult(self.report, self.trace, self.truth, self.knowledge)

    def run(self, progress: Callable[[int, int], None] | None = None) -> RunResult:
        """The run of this one robot: the lock-step loop of :mod:`snamo.sim.loop` with
        one robot (``progress(goal, steps)`` after every step, and with ``steps``
        :data:`~snamo.sim.diagnose.DIAGNOSING` before a goal not reached is diagnosed)."""
        report = self.new_report()
        loop = Lockstep([self], tick_limit([self]))
        loop.start(self.id, self.machine(progress))
        loop.run(each_tick=self.step_people if self.crowd is not None else None)
        report.wall_time_s = time.perf_counter() - self.t_created
        report.timings = whole_run_timings(self.timings, report.wall_time_s)
        return self.result()


def whole_run_timings(parts: dict[str, float], wall_s: float) -> dict[str, float]:
    """``parts`` and ``other``: the rest of ``wall_s`` (executing steps, the trace,
    bookkeeping), so that the parts add up to the whole run."""
    out = dict(parts)
    out["other"] = max(0.0, wall_s - sum(parts.values()))
    return out
