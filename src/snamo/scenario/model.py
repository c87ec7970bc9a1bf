"""The in-memory scenario: what a scenario file describes, after validation.

Built by :func:`snamo.scenario.load.load_snamo_file` from a ``snamo/1`` file
(or by an importer); every value is in SI units and radians.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

from snamo.geometry import Pose
from snamo.people.proxemics import DEFAULT_FRONT_TIME_S, DEFAULT_PERSONAL_SPACE_M
from snamo.people.state import HumanSpec
from snamo.scenario.limits import MAX_TIME_BUDGET_S, MIN_PUSH_STEP
from snamo.world.push_model import PushModel
from snamo.world.world import World

Knows = Literal["nothing", "walls", "everything"]
Algorithm = Literal["navigation", "namo", "snamo", "stilman"]


@dataclass(frozen=True, slots=True)
class SensorSpec:
    """A perfect annular-sector sensor centred on the robot's heading."""

    min_range: float
    max_range: float
    fov: float  # full opening angle, radians, in (0, 2*pi]


#: Ranges of the planner's numeric settings, one definition for scenario files (the
#: ``planner:`` section's schema) and planner specs (``PlannerConfig``): setting ->
#: (operator, limit, why). ``push_cost >= 1`` keeps ``C_est`` non-decreasing in the
#: push length and the lower bounds of the obstacle ordering admissible.
PLANNER_LIMITS: dict[str, tuple[tuple[str, float], ...]] = {
    "push_cost": ((">=", 1.0),),
    "push_step": ((">=", MIN_PUSH_STEP),),
    "time_budget_s": ((">", 0.0), ("<=", MAX_TIME_BUDGET_S)),
    "expansion_budget": ((">=", 1),),
    "max_moves": ((">=", 0),),
    "manip_clearance": ((">=", 0.0),),
    "max_push": ((">", 0.0),),
    "social_weight": ((">=", 0.0),),
    "auto_taboo": ((">", 0.0), ("<=", 1.0)),
    "rotation_unit_deg": ((">", 0.0), ("<=", 180.0)),
    "rotation_unit_cost": ((">=", 0.0),),
    "human_horizon_s": ((">=", 0.0), ("<=", 60.0)),
    "human_weight": ((">=", 0.0),),
    "push_pause_m": ((">=", 0.0),),
    "human_wait_max_s": ((">=", 0.0),),
    "human_replan_m": ((">", 0.0),),
    "robust_k": ((">=", 0.0),),
}

PLANNER_LIMIT_WHY = {
    "push_cost": "a push of length L costs push_cost * L, so push_cost must be at least 1",
    "max_moves": "a plan moves at most that many obstacles: 1 as in the paper, 0 as many as needed",
    "auto_taboo": "a threshold on the social cost, which lies in [0, 1]",
    "expansion_budget": "a number of grid cells expanded by the searches of one plan call",
}

_OPS = {">": float.__gt__, ">=": float.__ge__, "<": float.__lt__, "<=": float.__le__}


def planner_setting_problem(key: str, value: float | None) -> str | None:
    """Why ``value`` is not valid for planner setting ``key``, or None (see
    :data:`PLANNER_LIMITS`). ``None`` (= the default rule) is always valid."""
    if value is None or key not in PLANNER_LIMITS:
        return None
    v = float(value)
    for op, limit in PLANNER_LIMITS[key]:
        if not (v == v and _OPS[op](v, float(limit))):  # v == v: not NaN
            why = PLANNER_LIMIT_WHY.get(key)
            return f"{key} must be {op} {limit:g}" + (f" ({why})" if why else "")
    return None


def pydantic_limits(key: str) -> dict[str, float]:
    """The limits of ``key`` as pydantic ``Field`` keyword arguments (gt, ge, lt, le)."""
    names = {">": "gt", ">=": "ge", "<": "lt", "<=": "le"}
    return {names[op]: limit for op, limit in PLANNER_LIMITS[key]}


@dataclass(frozen=True)
class SocialCostSettings:
    """``planner.social_cost``: the social placement cost (beyond the paper).

    A plan pays ``weight * placement cost`` of the moved obstacle's final
    footprint (``snamo.social.layer``); ``auto_taboo`` turns cells whose cost is at
    least this threshold into taboo cells; ``layer`` holds the layer's own
    settings as written in the file (``decay``, ``decay_length``, ``spur_ratio``,
    ``spur_length``, ``table``, ``aggregate``: ``SocialCostParams`` fields)."""

    weight: float = 0.0
    auto_taboo: float | None = None
    layer: tuple[tuple[str, Any], ...] = ()


@dataclass(frozen=True)
class PlannerSettings:
    """``planner:`` section of a scenario file. ``push_step`` None means the grid resolution."""

    algorithm: Algorithm = "snamo"
    push_step: float | None = None
    push_cost: float = 2.0
    time_budget_s: float = 10.0
    #: Bound each plan call by this many grid search expansions instead of seconds
    #: (the same plans on any machine); None: ``time_budget_s``.
    expansion_budget: int | None = None
    #: Obstacles one plan may move: 1 as in the paper, N >= 2 for plans of up to N moves
    #: (extension), 0 for as many as needed (each obstacle moved at most once).
    max_moves: int = 1
    social_cost: SocialCostSettings = field(default_factory=SocialCostSettings)
    #: Uncertainty-aware planning (issue 23, ``robust``: the push model's expected cost
    #: and a drift margin of ``robust_k`` standard deviations from taboo zones).
    robust: bool = False
    robust_k: float = 2.0


@dataclass(frozen=True)
class RobotSpec:
    """One robot: its disc, start, goals (visited in order), white-list, sensors and
    prior knowledge. ``id`` names it in multi-robot scenarios (``robots:``); ``planner``
    holds its own planner settings, None = the scenario's ``planner:`` section."""

    radius: float
    start: Pose
    goals: tuple[Pose, ...]
    movable_classes: frozenset[str]
    push_only_classes: frozenset[str]
    geometric: SensorSpec
    semantic: SensorSpec
    knows: Knows = "walls"
    id: str = "robot_0"
    planner: PlannerSettings | None = None
    #: Level 3 (issue 22): ask a person who blocks the only way, or stands where the
    #: robot must push, to let it pass (:mod:`snamo.sim.people_guard`). Off by default.
    ask_to_pass: bool = False


@dataclass(frozen=True)
class CoordinationSettings:
    """``coordination:``: how several robots share the world (beyond the paper; see
    ``../shared/notes/multi-robot.md`` and :mod:`snamo.sim.multi`). Each part can be
    switched off for ablation; the hard collision guard (a robot never steps into
    another) always holds."""

    #: Detect conflicts between each robot's next ``horizon`` steps and the others' swept discs.
    conflicts: bool = True
    horizon: int = 40
    #: First reaction: wait a random number of steps in [wait_min, wait_max] (seeded).
    wait: bool = True
    wait_min: int = 2
    wait_max: int = 8
    #: Then re-plan with the other robot as an obstacle.
    replan: bool = True
    #: Find deadlocks as cycles of the wait-for graph, the step they close.
    deadlocks: bool = True
    #: Break a deadlock: the robot of the cycle with the shortest way to a place off the
    #: others' ways steps aside (any robot, any priority).
    evade: bool = True
    #: How the evasion place is chosen: nearest ("distance") or least social cost ("social").
    evade_by: Literal["distance", "social"] = "distance"
    evade_radius: float = 3.0  # metres: places within it (path length) are preferred
    evade_wait: int = 10  # steps waited at least at the evasion place (and until passed)


@dataclass(frozen=True)
class PeopleSettings:
    """``people:``: how people's personal space is measured (one definition:
    :mod:`snamo.people.proxemics`). ``personal_space_m``: a robot closer than this to a
    person (surface to surface, behind and beside them) intrudes on their personal
    space; ``front_time_s``: the space reaches further ahead of a walking person, by
    this many seconds of their walk."""

    personal_space_m: float = DEFAULT_PERSONAL_SPACE_M
    front_time_s: float = DEFAULT_FRONT_TIME_S


@dataclass
class Scenario:
    name: str
    resolution: float
    world: World
    #: The robots, in file order (their priority order in coordination: first = highest).
    #: One robot for a ``robot:`` file; ``robots:`` lists one or more.
    robots: tuple[RobotSpec, ...]
    planner: PlannerSettings = field(default_factory=PlannerSettings)
    description: str = ""
    source: Path | None = None  # the file it came from, None for in-memory scenarios
    coordination: CoordinationSettings = field(default_factory=CoordinationSettings)
    #: The people in the room (``humans:``), in file order; empty: nobody around.
    humans: tuple[HumanSpec, ...] = ()
    people: PeopleSettings = field(default_factory=PeopleSettings)
    #: ``push_model:`` (issue 23): how pushes drift, turn and slip per class; None: the
    #: file has none (pushes are exact unless ``--push-noise`` asks for the built-ins).
    push_model: PushModel | None = None

    def __post_init__(self) -> None:
        if not self.robots:
            raise ValueError("a scenario has at least one robot")

    @property
    def robot(self) -> RobotSpec:
        """The first robot (the only one of a one-robot scenario)."""
        return self.robots[0]

    @property
    def multi_robot(self) -> bool:
        return len(self.robots) > 1

    def planner_of(self, robot: RobotSpec) -> PlannerSettings:
        """The planner settings ``robot`` plans with (its own, else the scenario's)."""
        return robot.planner if robot.planner is not None else self.planner

    def for_robot(self, index: int) -> Scenario:
        """The one-robot view of robot ``index``: its spec and planner settings, the
        same world (shared, not copied)."""
        r = self.robots[index]
        return replace(self, robots=(r,), planner=self.planner_of(r))

    @property
    def push_step(self) -> float:
        return self.planner.push_step if self.planner.push_step is not None else self.resolution
