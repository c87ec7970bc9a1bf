"""The state of one ``make_plan`` call (and of a nested one, for two-move plans)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from snamo.geometry import Pose
from snamo.planners.context import ExactIndex
from snamo.planners.plan import Plan, PlanStats
from snamo.planners.social import TabooLayer
from snamo.world.knowledge import Knowledge

if TYPE_CHECKING:  # fields.py imports this module, not the reverse
    from snamo.grid.search import GridSearch
    from snamo.planners.fields import FieldCache, GoalField
    from snamo.social import SocialCostLayer


@dataclass
class Call:
    """What one make-plan call knows: ``w``, its exact index, ``q_r``, ``q_goal``,
    ``p_opt`` so far, the deadline (on ``clock``) and the cost fields made so far."""

    knowledge: Knowledge
    index: ExactIndex
    taboo: TabooLayer
    q_r: Pose
    q_goal: Pose
    deadline: float
    p_opt: Plan
    stats: PlanStats
    clock: Callable[[], float] = time.perf_counter
    timed_out: bool = False
    #: Cost field from q_r's cell (metres), and that cell with its offset from q_r.
    robot_field: np.ndarray | None = None
    start_cell: tuple[int, int] | None = None
    start_offset: float = 0.0
    candidate_keys: tuple[str, ...] = ()
    goal_field: GoalField | None = None
    goal_field_failed: bool = False
    #: Obstacles that are not candidates (the one a two-move plan moved first).
    exclude: frozenset[str] = field(default_factory=frozenset)
    #: A nested call of a many-move plan (planned in ``w`` with earlier moves made):
    #: it keeps the nested step cache and no field of the outer call's.
    nested: bool = False
    #: A nested call's plans are of use only below this cost (the outer plan so far
    #: beats them otherwise): the field from ``q_r`` stops there (inf: no ceiling).
    ceiling: float = math.inf
    #: The social cost layer of ``w``'s static map, when the plan pays placement costs.
    social: SocialCostLayer | None = None
    #: Goal fields kept across calls (``PlannerConfig.incremental``), or None.
    cache: FieldCache | None = None
    #: Make the goal field with nothing removed at the first obstacle field this call
    #: needs (a donor for them, see :func:`~snamo.planners.fields.own_goal_field`).
    donor_wanted: bool = False
    #: ``expansion_budget``: the call ends once ``search`` has expanded this many cells
    #: in all (an absolute count of its ``expansions``); None: only the deadline.
    expansion_limit: int | None = None
    search: GridSearch | None = None

    def out_of_time(self) -> bool:
        """Has the budget run out (the deadline passed, or the expansion limit was
        reached)? Sticky: once out of budget, always out of budget."""
        if not self.timed_out:
            if self.clock() > self.deadline:
                self.timed_out = True
            elif self.expansion_limit is not None and self.search is not None:
                self.timed_out = self.search.expansions >= self.expansion_limit
        return self.timed_out
