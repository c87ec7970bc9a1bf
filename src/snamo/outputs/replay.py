"""Reading a run back step by step, for pictures and ROS 2 logs (no drawing here).

At each trace step: the state of every known obstacle under the planner's
movability policy (notes §6), the plan being executed and where it moves its
obstacle, the goals reached so far, and whether the knowledge or the true
world changed at that step (:class:`Replay`); for a run of several robots, the
same tick by tick (:class:`MultiReplay`). Shared by :mod:`snamo.outputs.animate` and
:mod:`snamo.outputs.mcap_log`, so pictures and bags always agree.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol, TypeGuard

import numpy as np
import shapely

from snamo.planners.plan import Kind
from snamo.world.knowledge import Knowledge, KnownObstacle, Movability
from snamo.world.sweep import held_through

if TYPE_CHECKING:
    from shapely.geometry import Polygon

    from snamo.scenario.model import Scenario
    from snamo.sim.simulator import RunResult
    from snamo.sim.trace import PlanRecord, Step


def drawn_state(state: Movability) -> Movability:
    """The state whose colour and legend entry show ``state``: an obstacle that can never
    be identified is treated as unmovable, and drawn so."""
    return Movability.UNMOVABLE if state.value == "unidentifiable" else state


@dataclass(frozen=True)
class KnowledgePolicy:
    """The planner's movability policy (notes §6) applied to a known obstacle.

    ``social``: S-NAMO's white-list (unknown until identified); otherwise plain
    NAMO (movable until a push failed). Uses the same
    :class:`~snamo.world.knowledge.Knowledge` methods as the planners.
    """

    social: bool
    _k: Knowledge = field(repr=False)

    @classmethod
    def of(cls, scenario: Scenario, result: RunResult) -> KnowledgePolicy:
        """The policy of the run's planner (its ``social_movability`` setting)."""
        social = result.report.planner.get("social_movability")
        if not isinstance(social, bool):
            social = result.trace.planner == "snamo"
        r = scenario.robot
        return cls(social, Knowledge(scenario.world.bounds, r.movable_classes, r.push_only_classes))

    def __call__(self, o: KnownObstacle) -> Movability:
        return self._k.movability(o, self.social)

    @property
    def states(self) -> tuple[Movability, ...]:
        """The states this policy can give, in legend order."""
        if self.social:
            return tuple(dict.fromkeys(drawn_state(s) for s in Movability))
        return (Movability.MOVABLE, Movability.BLACKLISTED)


class Replay:
    """A run's trace with the per-step lookups every output needs."""

    def __init__(self, scenario: Scenario, result: RunResult) -> None:
        trace = result.trace
        if not trace.steps:
            raise ValueError("the run has no trace steps (was record_trace off?)")
        self.scenario = scenario
        self.trace = trace
        self.steps: list[Step] = trace.steps
        self.planner = trace.planner
        self.policy = KnowledgePolicy.of(scenario, result)
        #: the last trace step of each step index: the state a plan made then saw
        self._step_at: dict[int, Step] = {st.index: st for st in trace.steps}
        # A goal is reached at its last trace step (recorded before the goal check).
        done = {g.index for g in result.report.goals if g.reached}
        last_of_goal = {st.goal: i for i, st in enumerate(trace.steps)}
        self._reached_at = {i: g for g, i in last_of_goal.items() if g in done}
        self._plans_of_goal: dict[int, list[PlanRecord]] = {}
        for r in trace.plans:
            self._plans_of_goal.setdefault(r.goal, []).append(r)

    def __len__(self) -> int:
        return len(self.steps)

    def reached(self, k: int) -> tuple[int, ...]:
        """Goals reached at trace step ``k`` (0-based, in order)."""
        st = self.steps[k]
        g = self._reached_at.get(k)
        return st.reached if g is None or g in st.reached else (*st.reached, g)

    def plan_record(self, k: int) -> PlanRecord | None:
        """The plan executed at trace step ``k`` (at a goal's first step, the
        plan made right after it)."""
        st = self.steps[k]
        if st.plan >= 0:
            return self.trace.plans[st.plan]
        best = None
        for r in self._plans_of_goal.get(st.goal, []):
            if r.step <= st.index:
                best = r
        return best

    def executing(self, k: int) -> PlanRecord | None:
        """The plan being executed at trace step ``k``, or None once it is over: at the
        step that reaches its goal and at the run's last step (a final picture shows the
        final state, not the last plan)."""
        if k == len(self.steps) - 1 or self.steps[k].goal in self.reached(k):
            return None
        return self.plan_record(k)

    def target_polygon(self, record: PlanRecord) -> Polygon | None:
        """Where the plan moves its obstacle: the obstacle's known polygon at the
        plan's step translated by ``action.direction * push_distance``, or, for a
        transfer with rotations (``stilman``), carried along the transfer's poses."""
        plan = record.plan
        if plan.obstacle_id is None or plan.action is None or not plan.found:
            return None
        st = self._step_at.get(record.step)
        known = st.known.get(plan.obstacle_id) if st is not None else None
        if known is None:
            return None
        c2 = plan.component(Kind.PUSH)
        if c2 is not None and c2.yaws is not None:
            return held_through(known.polygon, c2.points, c2.yaws)
        dx, dy = plan.action.direction
        d = plan.push_distance
        return shapely.transform(known.polygon, lambda c: c + (dx * d, dy * d))

    def knowledge_changed(self, k: int) -> bool:
        """True at step 0 and whenever the robot's knowledge changed at step ``k``
        (a new snapshot of its obstacles, or a new known wall)."""
        if k == 0:
            return True
        a, b = self.steps[k - 1], self.steps[k]
        return b.known is not a.known or b.known_walls != a.known_walls

    def truth_changed(self, k: int) -> bool:
        """True at step 0 and whenever an obstacle was moved at step ``k``."""
        return k == 0 or self.steps[k].pushed is not None

    def state(self, o: KnownObstacle) -> Movability:
        return self.policy(o)


# ---------------------------------------------------------------------------
# Several robots


class MultiResult(Protocol):
    """What the outputs read of a multi-robot run (``snamo.sim.multi.MultiRunResult``):
    its report (``totals()`` over all robots), each robot's one-robot run by id (traces
    indexed by the global tick) and the coordination events (``tick``, ``kind``,
    ``robots``, ``detail``)."""

    @property
    def report(self) -> Any: ...

    @property
    def runs(self) -> Mapping[str, RunResult]: ...

    @property
    def events(self) -> Sequence[Any]: ...


def is_multi(result: object) -> TypeGuard[MultiResult]:
    """True for a multi-robot run result (it has ``runs``), False for a :class:`RunResult`."""
    return hasattr(result, "runs")


#: An obstacle's drawn state across robots: the most informed robot's wins.
_STATE_RANK = {
    Movability.UNKNOWN: 0,
    Movability.MOVABLE: 1,
    Movability.UNMOVABLE: 1,
    Movability.BLACKLISTED: 2,
}


class MultiReplay:
    """A multi-robot run read tick by tick: frame ``k`` is the ``k``-th tick at which
    some robot recorded a step; at tick ``t`` each robot is at its last step with index
    ``<= t`` (its first step before it started, its last one once it is done)."""

    def __init__(self, scenario: Scenario, result: MultiResult) -> None:
        missing = [r.id for r in scenario.robots if r.id not in result.runs]
        if missing:
            raise ValueError(f"the run has no trace of robot(s) {', '.join(missing)}")
        self.scenario = scenario
        self.ids: tuple[str, ...] = tuple(r.id for r in scenario.robots)
        self.replays: tuple[Replay, ...] = tuple(
            Replay(scenario.for_robot(i), result.runs[rid]) for i, rid in enumerate(self.ids)
        )
        self._indices = [np.array([st.index for st in rp.steps]) for rp in self.replays]
        self.ticks: tuple[int, ...] = tuple(sorted({int(t) for ix in self._indices for t in ix}))
        self.dt = self.replays[0].trace.dt
        self.events: dict[int, list[Any]] = {}
        for e in result.events:
            self.events.setdefault(int(e.tick), []).append(e)

    def __len__(self) -> int:
        return len(self.ticks)

    def positions(self, k: int) -> tuple[int, ...]:
        """Each robot's trace step at frame ``k``."""
        t = self.ticks[k]
        return tuple(max(0, int(np.searchsorted(ix, t, side="right")) - 1) for ix in self._indices)

    def active(self, k: int) -> tuple[bool, ...]:
        """Which robots recorded a step at frame ``k``'s tick."""
        t = self.ticks[k]
        return tuple(bool(np.any(ix == t)) for ix in self._indices)

    def steps(self, k: int) -> tuple[Step, ...]:
        """Each robot's step at frame ``k``."""
        return tuple(rp.steps[p] for rp, p in zip(self.replays, self.positions(k), strict=True))

    def truth(self, k: int) -> dict[str, Polygon]:
        """The true obstacles at frame ``k``: the latest step's snapshot (robots act in
        priority order within a tick, so the last robot's is the newest)."""
        steps = self.steps(k)
        latest = max(range(len(steps)), key=lambda i: (steps[i].index, i))
        return steps[latest].truth

    def known(self, k: int) -> dict[str, tuple[KnownObstacle, Movability]]:
        """What the robots know at frame ``k``, merged: for each obstacle some robot
        knows, the most informed robot's view (blacklisted > identified > unknown; ties
        to the robot of higher priority) and its state under that robot's policy."""
        out: dict[str, tuple[KnownObstacle, Movability]] = {}
        for rp, st in zip(self.replays, self.steps(k), strict=True):
            for oid, o in st.known.items():
                state = drawn_state(rp.state(o))
                best = out.get(oid)
                if best is None or _STATE_RANK.get(state, 0) > _STATE_RANK.get(best[1], 0):
                    out[oid] = (o, state)
        return out

    def seen_completely(self, k: int) -> frozenset[str]:
        """Obstacles some robot has seen completely at frame ``k``."""
        return frozenset(oid for st in self.steps(k) for oid, o in st.known.items() if o.complete)

    def executing(self, k: int) -> tuple[PlanRecord | None, ...]:
        """Each robot's plan being executed at frame ``k`` (None once it is over)."""
        return tuple(rp.executing(p) for rp, p in zip(self.replays, self.positions(k), strict=True))

    @property
    def states(self) -> tuple[Movability, ...]:
        """The states the robots' policies can give, in legend order."""
        return tuple(dict.fromkeys(s for rp in self.replays for s in rp.policy.states))
