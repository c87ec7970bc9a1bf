"""Reading a run back step by step, for pictures and ROS 2 logs (no drawing here).

At each trace step: the state of every known obstacle under the planner's
movability policy (notes §6), the plan being executed and where it moves its
obstacle, the goals reached so far, and whether the knowledge or the true
world changed at that step. Shared by :mod:`snamo.outputs.animate` and
:mod:`snamo.outputs.mcap_log`, so pictures and bags always agree.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import shapely

from snamo.world.knowledge import Knowledge, KnownObstacle, Movability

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
        return self._k.social_movability(o) if self.social else self._k.namo_movability(o)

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
        plan's step translated by ``action.direction * push_distance``."""
        plan = record.plan
        if plan.obstacle_id is None or plan.action is None or not plan.found:
            return None
        st = self._step_at.get(record.step)
        known = st.known.get(plan.obstacle_id) if st is not None else None
        if known is None:
            return None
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
