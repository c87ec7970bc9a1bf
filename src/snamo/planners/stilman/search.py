"""One make-plan call of ``stilman``: the goal, the budget, the work done."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from snamo.geometry import Pose
from snamo.grid.search import GridSearch
from snamo.planners.plan import PlanStats


@dataclass
class _Search:
    """One make-plan call: the goal, the deadline, the statistics."""

    q_goal: Pose
    deadline: float
    stats: PlanStats
    clock: Callable[[], float]
    timed_out: bool = False
    nodes: int = 0
    #: ``expansion_budget``: the grid searches' expansions (and the manipulation
    #: searches' configurations) at which the call ends; None: the deadline only.
    search: GridSearch | None = None
    expansion_limit: int | None = None
    manip_expansions: int = 0
    #: The one-move searches' work (their grid expansions, :meth:`StilmanPlanner._one_move`).
    one_move_expansions: int = 0
    #: The release tests' work (the grid cells their floods visited).
    release_cells: int = 0

    def work(self) -> int:
        """The work done so far (what ``expansion_budget`` bounds)."""
        assert self.search is not None
        return (
            self.search.expansions
            + self.manip_expansions
            + self.one_move_expansions
            + self.release_cells
        )

    def out_of_time(self) -> bool:
        if not self.timed_out:
            if self.clock() > self.deadline:
                self.timed_out = True
            elif self.expansion_limit is not None and self.search is not None:
                self.timed_out = self.work() >= self.expansion_limit
        return self.timed_out
