"""List E's keys (Levihn 2014 iteration; docs/design.md, "List E's key"): admissible
lower bounds of any plan moving an obstacle, Euclidean and from the call's cost fields
(one numba kernel over every action), for :class:`~snamo.planners.wu_levihn.
WuLevihnPlanner` (a mixin).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from snamo.grid.kernels import bounds
from snamo.planners.call import Call
from snamo.planners.context import OBST, euclid
from snamo.planners.fields import SHARED_SLACK_CELLS, GoalField, own_goal_field, shared_goal_field
from snamo.planners.plan import Action
from snamo.world.knowledge import KnownObstacle

if TYPE_CHECKING:
    from snamo.planners.config import PlannerConfig
    from snamo.planners.context import GridWorld
    from snamo.planners.fields import FieldCache
    from snamo.planners.step_cache import StepCache

#: Subtracted from the field keys of list E (float rounding of the fields and steps).
_BOUND_EPS = 1e-6


class ListE:
    """The keys of list E (see the module doc)."""

    config: PlannerConfig
    gw: GridWorld
    field_cache: FieldCache | None
    step_cache: StepCache | None
    nested_step_cache: StepCache | None
    _max_push: float
    _actions: Callable[[KnownObstacle, bool], list[Action]]

    def _lower_bound(self, call: Call, o: KnownObstacle) -> float:
        """Key of list E: min over q_manip of ``|q_r - q_manip| + |q_manip - q_goal|``.

        A lower bound of any plan moving ``o``, as ``push_cost >= 1`` (the notes'
        key ``|q_manip - q_goal|`` plus the admissible ``|q_r - q_manip|``).
        """
        acts = self._actions(o, False)
        if not acts:
            return math.inf
        return min(
            euclid(call.q_r.xy, a.q_manip.xy) + euclid(a.q_manip.xy, call.q_goal.xy) for a in acts
        )

    def _field_bounds(self, call: Call, candidates: list[KnownObstacle]) -> list[float]:
        """Keys of list E from the call's cost fields, tighter than :meth:`_lower_bound`.

        Per obstacle, the least over its actions and push steps of ``c1 + push + c3``'s
        lower bounds: ``c1`` from the field from ``q_r``, ``c3`` from the shared goal
        field without every candidate, the very bounds that prune the steps of
        :meth:`_simulate` (:func:`~snamo.grid.kernels.bounds.action_bounds_kernel`). An
        obstacle none of whose steps both reaches and leads to the goal gets inf:
        when every key is inf (or above the transit plan), no one-move plan exists
        and the iteration ends before simulating a single push.
        """
        shared = shared_goal_field(self.gw, call) if call.start_cell is not None else None
        if shared is None:
            return [math.inf] * len(candidates)
        rows = [self._action_rows(call, o) for o in candidates]
        owner = np.repeat(np.arange(len(candidates)), [len(r) for r in rows])
        b = self._action_bounds(call, np.concatenate(rows), shared.field, self._shared_slack)
        out = np.full(len(candidates), np.inf)
        np.minimum.at(out, owner, b)
        return out.tolist()

    def _own_bound(self, call: Call, o: KnownObstacle) -> float | None:
        """The key of ``o`` from its own goal field (without just ``o``: much tighter
        than the shared one), when a field kept from an earlier call gives it without
        a new Dijkstra (``incremental``); else None. The kept field as it is first,
        when it is a lower bound of today's (nothing freed since): if that key already
        reaches ``p_opt``, ``o`` is pruned without repairing the field."""
        if self.field_cache is None or call.start_cell is None or call.nested:
            return None
        rows = self._action_rows(call, o)

        def key(f: GoalField) -> float:
            return float(self._action_bounds(call, rows, f.field, 0.0).min())

        own = own_goal_field(
            self.gw, call, OBST + o.id, "cached", prunes=lambda f: key(f) >= call.p_opt.cost
        )
        return None if own is None else key(own)

    def _action_rows(self, call: Call, o: KnownObstacle) -> np.ndarray:
        """``(q_manip x, y, direction x, y, step, k_max)`` of each affordable action of ``o``.

        ``k_max`` is the longest push, or, when the step cache keeps checks of the
        action showing a failed step (``incremental``), the last step before it: the
        simulation stops at the first failed step, so no plan pushes further.
        """
        allow_pull = not call.knowledge.push_only(o)
        cache = self.step_cache if not call.nested else self.nested_step_cache
        rows = []
        for a in self._actions(o, allow_pull):
            ux, uy = a.direction
            k_max = max(1, int(self._max_push / math.hypot(ux * a.step, uy * a.step)))
            if cache is not None:
                kept = cache.get((o.id, a.mode, a.edge), o.polygon, a.q_manip.xy, a.direction)
                if kept is not None and not kept.ok.all():
                    k_max = min(k_max, int(np.argmin(kept.ok)))
            rows.append((a.q_manip.x, a.q_manip.y, ux, uy, a.step, k_max))
        return np.array(rows, dtype=np.float64).reshape(-1, 6)

    @property
    def _shared_slack(self) -> float:
        return SHARED_SLACK_CELLS * self.gw.frame.resolution

    def _action_bounds(
        self, call: Call, rows: np.ndarray, goal: np.ndarray, slack: float
    ) -> np.ndarray:
        """Lower bounds of the plans of each action of ``rows`` (``goal``: a goal field,
        ``slack``: how far its goal cell may be from c3's, see
        :class:`~snamo.planners.fields.LazyGoalField`), less a float margin: a key must
        never exceed the cost of a plan it stands for."""
        assert call.robot_field is not None
        f, cfg = self.gw.frame, self.config
        out = np.empty(len(rows), dtype=np.float64)
        bounds.action_bounds(
            call.robot_field, goal, *(np.ascontiguousarray(rows[:, j]) for j in range(5)),
            rows[:, 5].astype(np.int64), f.xmin, f.ymin, f.resolution, call.q_goal.x,
            call.q_goal.y, cfg.push_cost, call.start_offset, slack, call.p_opt.cost, out,
        )  # fmt: skip
        return out - _BOUND_EPS

    # -- make-plan-for-obstacle -----------------------------------------------------------
