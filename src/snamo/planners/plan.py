"""Plans: a transit path, or the chain c0 -> c1 -> c2 -> c3 (notes, section 1)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from snamo.geometry import Pose


class Kind(StrEnum):
    """Plan components, in execution order."""

    OBSERVATION = "c0"  # transit to an observation configuration (S-NAMO)
    TRANSIT = "c1"  # transit to q_manip (or to the goal, in a transit-only plan)
    PUSH = "c2"  # push or pull of the obstacle, q_manip -> q_sim
    TRANSIT_AFTER = "c3"  # transit q_sim -> q_goal, obstacle moved


@dataclass(frozen=True)
class Component:
    """One component: a polyline in world coordinates, its length and its cost."""

    kind: Kind
    points: np.ndarray  # (k, 2) float64, first = start, last = end
    length: float
    cost: float
    #: Heading the robot must have at the end (observation yaw, manipulation yaw, goal yaw).
    end_yaw: float | None = None
    #: A transfer of a held obstacle (``stilman``): the robot's heading at each point
    #: (k,). Between two points the robot either translates along its heading (a push,
    #: or a pull backwards) or turns in place, the obstacle rigidly held (a rotation,
    #: a new kind of manipulation). None: a straight push at ``end_yaw``.
    yaws: np.ndarray | None = None

    @property
    def start(self) -> tuple[float, float]:
        return (float(self.points[0, 0]), float(self.points[0, 1]))

    @property
    def end(self) -> tuple[float, float]:
        return (float(self.points[-1, 0]), float(self.points[-1, 1]))


@dataclass(frozen=True)
class Action:
    """A unit manipulation of an obstacle from one edge (notes, section 4)."""

    obstacle_id: str
    edge: int  # index of the obstacle's edge the robot faces
    mode: str  # "push" (towards the obstacle) or "pull" (away from it)
    direction: tuple[float, float]  # unit vector of the obstacle's motion
    q_manip: Pose  # manipulation configuration (facing the edge)
    step: float  # unit step length, metres
    #: obstacles the push may push ahead of it (a chain push, ``stilman``; issue 21)
    chained: tuple[str, ...] = ()


@dataclass
class PlanStats:
    astar_calls: int = 0
    obstacles_evaluated: int = 0
    actions_evaluated: int = 0
    steps_simulated: int = 0
    c3_searches: int = 0
    #: Goal cost fields computed (Dijkstra) and reused from earlier calls (incremental).
    fields_computed: int = 0
    fields_reused: int = 0
    #: Grid cells expanded by the call's searches (what ``expansion_budget`` bounds).
    expansions: int = 0
    planning_time_s: float = 0.0


@dataclass
class Plan:
    """The planner's answer. ``components`` is empty when no plan was found."""

    components: list[Component] = field(default_factory=list)
    obstacle_id: str | None = None
    action: Action | None = None
    push_distance: float = 0.0
    push_cost_factor: float = 1.0
    #: Why this plan: "transit-only", "push <id> <d> m from its edge <i>", or why none was found.
    reason: str = "no plan"
    #: True when the budget (time or expansions) ran out: the best plan found so far.
    timed_out: bool = False
    stats: PlanStats = field(default_factory=PlanStats)
    #: Plans of several moves (``max_moves != 1``, ``stilman``): the plan from the end
    #: of the first move on, moving the others; ``components`` holds them all.
    #: Executors re-plan after the first move (the notes: a new plan after each push).
    follow_up: Plan | None = None
    #: ``social_weight * placement cost`` of the moved obstacles' final footprints
    #: (the social placement cost, beyond the paper; 0 when the weight is 0).
    social_cost: float = 0.0
    #: People-aware planning (:mod:`snamo.planners.people`): what the transit legs and
    #: the push leg pay beyond their length for passing through people's personal space
    #: (proxemics; the push's share from the action evaluation, ``human_actions``).
    people_cost: float = 0.0
    #: People whose personal space the plan must cross, no way around them being known:
    #: the executor waits (or asks them to let it pass) before it enters their space.
    blocked_by: tuple[str, ...] = ()
    #: ``robust`` (issue 23): the push's expected cost beyond success, its slip
    #: probability times the cost of recovering (snamo.planners.robust).
    uncertainty_cost: float = 0.0
    #: ``robust`` with a push model and social placement: the drift margin (standard
    #: deviations, ``robust_k`` or less, see the margin ladder) the plan's placements
    #: keep from taboo zones, at their ends and along their sweeps; None otherwise.
    margin_k: float | None = None
    #: ``robust``: what the plan pays for the margin it does not keep (the margin
    #: ladder as one ranking: ``MARGIN_PENALTY x`` the fraction of ``robust_k`` not
    #: kept, snamo.planners.robust); 0 when it keeps the whole margin.
    margin_cost: float = 0.0
    #: A look when no plan was found (:mod:`snamo.planners.stuck_look`): the obstacle
    #: whose unseen part it looks at; the plan is that look alone (``c0``), and the
    #: robot plans again at its end. None: a plan to the goal.
    looks_at: str | None = None

    # -- cost -------------------------------------------------------------------------
    @property
    def found(self) -> bool:
        return bool(self.components)

    @property
    def cost(self) -> float:
        if not self.components:
            return math.inf
        extra = self.social_cost + self.uncertainty_cost + self.people_cost + self.margin_cost
        return sum(c.cost for c in self.components) + extra

    def component(self, kind: Kind) -> Component | None:
        for c in self.components:
            if c.kind == kind:
                return c
        return None

    @property
    def breakdown(self) -> dict[str, float]:
        """Cost split into transit, push and observation (metres, push weighted), the
        weighted social placement cost and (when not 0) the expected cost of a push
        that can fail and the penalty of a drift margin not kept (``robust``)."""
        out = {"observation": 0.0, "transit": 0.0, "push": 0.0, "social": self.social_cost}
        if self.people_cost:
            out["people"] = self.people_cost
        if self.uncertainty_cost:
            out["uncertainty"] = self.uncertainty_cost
        if self.margin_cost:
            out["margin"] = self.margin_cost
        for c in self.components:
            if c.kind == Kind.OBSERVATION:
                out["observation"] += c.cost
            elif c.kind == Kind.PUSH:
                out["push"] += c.cost
            else:
                out["transit"] += c.cost
        return out

    @property
    def is_transit_only(self) -> bool:
        return self.found and self.obstacle_id is None and self.looks_at is None

    @property
    def min_cost(self) -> float:
        """``push_cost * |c2| + |c3|``: what the obstacle contributes from anywhere."""
        return sum(c.cost for c in self.components if c.kind in (Kind.PUSH, Kind.TRANSIT_AFTER))

    def __str__(self) -> str:
        if not self.found:
            return f"Plan(none: {self.reason})"
        parts = ", ".join(f"{c.kind.value} {c.length:.2f} m" for c in self.components)
        return f"Plan(cost {self.cost:.3f}: {parts}; {self.reason})"
