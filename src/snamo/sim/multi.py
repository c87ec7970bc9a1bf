"""Several robots in one world: the lock-step run (one robot is the case of one).

Beyond the paper: the authors' multi-robot follow-up (``notes/multi-robot.md``)
runs one NAMO planner per robot and coordinates them implicitly. Here every
robot is a one-robot :class:`~snamo.sim.simulator.Simulation` (its own sensors,
knowledge and planner) acting in one shared true world, stepped by the one loop
of :mod:`snamo.sim.loop`; a :class:`~snamo.sim.coordination.Coordinator` is
consulted before each of its steps (:mod:`snamo.sim.coordination`). What the
robots share, as robots on one network would: their poses, their current plans,
and where they moved an obstacle (a robot that knows the obstacle updates its
footprint). Other robots are never movable obstacles: they enter a robot's
planning only as unmovable discs, in the copy of its knowledge it plans with
after a conflict.

One tick: every robot that is still active does one step (move, rotate, push or
wait), in priority order (file order: the first robot has the highest priority).

The safety invariant is checked after every step on the exact geometry: no two
robot discs overlap, no robot overlaps a wall or obstacle, no pushed obstacle
overlaps a robot (:class:`~snamo.sim.safety.SafetyViolation`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Generator
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import shapely

from snamo.geometry import CONTACT_TOL
from snamo.people.crowd import Crowd
from snamo.scenario.model import CoordinationSettings, Scenario
from snamo.sim.coordination import CONFLICT_KINDS, CoordEvent, Coordinator
from snamo.sim.coordination.evasion import step_aside
from snamo.sim.loop import Lockstep, tick_limit
from snamo.sim.report import MultiRunReport
from snamo.sim.safety import SafetyViolation
from snamo.sim.simulator import RunResult, SimOptions, Simulation, whole_run_timings
from snamo.world.world import World

__all__ = [
    "CONFLICT_KINDS",
    "CoordEvent",
    "Coordinator",
    "MultiRunResult",
    "MultiSimulation",
    "run_multi",
    "run_scenario",
]


@dataclass
class MultiRunResult:
    report: MultiRunReport
    runs: dict[str, RunResult]  # robot id -> its one-robot result (shared final truth)
    truth: World
    events: list[CoordEvent] = field(default_factory=list)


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
        #: The people, one crowd in the shared world (each robot sees and avoids them).
        self.crowd = (
            Crowd(scenario.humans, self.truth, self.agents[0].dt, seed) if scenario.humans else None
        )
        for a in self.agents:
            a.crowd = self.crowd
        self.by_id = {a.id: a for a in self.agents}
        self.priority = {a.id: i for i, a in enumerate(self.agents)}
        self.settings = coordination or scenario.coordination
        self.loop = Lockstep(self.agents, tick_limit(self.agents))
        self.coord = Coordinator(
            self.agents, self.truth, self.settings, seed, lambda: self.loop.tick, self.wake
        )
        for a in self.agents:
            a.coord = self.coord
        self.finish: dict[str, int] = {}
        self._check_start()

    def _check_start(self) -> None:
        for i, a in enumerate(self.agents):
            for b in self.agents[i + 1 :]:
                if a.pose.distance(b.pose) < a.radius + b.radius - CONTACT_TOL:
                    raise ValueError(f"robots {a.id} and {b.id} overlap at their start")

    @property
    def tick(self) -> int:
        return self.loop.tick

    # -- the shared world ----------------------------------------------------------------------
    def wake(self, rid: str) -> None:
        """A parked robot was asked to step aside: give it a machine again."""
        if self.loop.idle(rid):
            self.loop.start(rid, self._parked_evasion(self.by_id[rid]))

    def _parked_evasion(self, a: Simulation) -> Generator[None, None, None]:
        yield from step_aside(self.coord, a)
        self.finish[a.id] = max(self.finish.get(a.id, 0), self.tick)

    def _agent_machine(self, a: Simulation) -> Generator[None, None, None]:
        yield from a.machine(None)
        self.finish[a.id] = self.tick
        self.coord.state[a.id].parked = True
        a.ex = None

    def _before_step(self, a: Simulation) -> dict[str, Any]:
        oid = a.ex.plan.obstacle_id if a.ex is not None else None
        return {oid: self.truth.obstacles[oid]} if oid else {}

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
                b.world_changed()
                ko = b.knowledge.obstacles.get(oid)
                if ko is not None:
                    moved_k = shapely.transform(ko.polygon, lambda c, o=offset: c + o)
                    b.knowledge.move_obstacle(oid, moved_k)
                    self.coord.shared_move(b, a, oid)
        where = f"tick {self.tick} ({self.scenario.name})"
        for b in self.agents:
            if b is a:
                continue
            d = a.pose.distance(b.pose)
            if d < a.radius + b.radius - CONTACT_TOL:
                raise SafetyViolation(
                    f"{where}: robots {a.id} and {b.id} overlap (distance {d:.4f})"
                )
            if not moved:
                continue
            c = shapely.points(b.pose.x, b.pose.y)  # only when something moved (a push)
            for oid in moved:
                if shapely.distance(self.truth.obstacles[oid].polygon, c) < b.radius - CONTACT_TOL:
                    raise SafetyViolation(
                        f"{where}: obstacle {oid} pushed by {a.id} overlaps {b.id}"
                    )

    def _step_people(self, tick: int) -> None:
        """The people walk one tick, every robot an obstacle to them (their events go to
        the first robot's trace)."""
        assert self.crowd is not None
        self.agents[0].people_events += self.crowd.step(
            self.agents[0].dt, [a.disc() for a in self.agents]
        )

    # -- the loop ----------------------------------------------------------------------------------
    def run(self, progress: Callable[[int], None] | None = None) -> MultiRunResult:
        from snamo import __version__

        for a in self.agents:
            a.new_report()
            self.loop.start(a.id, self._agent_machine(a))
        self.loop.run(
            self._before_step,
            self._after_step,
            progress,
            each_tick=self._step_people if self.crowd is not None else None,
        )
        self.coord.resolve_finished()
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
                "humans": len(s.humans),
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
        runs = {a.id: a.result() for a in self.agents}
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


def run_scenario(
    scenario: Scenario,
    planner: str | None = None,
    seed: int = 0,
    options: SimOptions | None = None,
    coordination: CoordinationSettings | None = None,
    **overrides: object,
) -> RunResult | MultiRunResult:
    """Run every goal of ``scenario`` in order with the named planner: a
    :class:`RunResult` for one robot, a :class:`MultiRunResult` for several
    (``coordination``: None = the scenario's settings). Both are the one lock-step
    loop of :mod:`snamo.sim.loop`."""
    if scenario.multi_robot:
        return run_multi(scenario, planner, seed, options, coordination, **overrides)
    return Simulation(scenario, planner, seed, options, **overrides).run()
