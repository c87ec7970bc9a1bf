"""Pydantic models of a ``snamo/1`` scenario file: structure, types and value ranges.

These models mirror the file, key for key (yaw in degrees, points as lists).
They check only what one value (or one small record) can tell; the geometry
across entries (overlaps, collisions, bounds, grid size) is in
:mod:`snamo.scenario.checks`. Strict-ish types: a string where a number is
expected is an error, ints are accepted for floats, NaN and infinities are not, and
every number is within ±:data:`~snamo.scenario.limits.MAX_COORD` (the other limits
are in :mod:`snamo.scenario.limits`).
"""

from __future__ import annotations

import itertools
import re
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
)
from pydantic_core import PydanticCustomError

from snamo.people.proxemics import DEFAULT_FRONT_TIME_S, DEFAULT_PERSONAL_SPACE_M
from snamo.people.state import DEFAULT_SPEED, DEFAULT_YIELD_DELAY_S
from snamo.scenario.limits import (
    MAX_COORD,
    MAX_HUMAN_RADIUS,
    MAX_HUMAN_SPEED,
    MAX_HUMAN_WAIT_S,
    MAX_HUMANS,
    MAX_ID_CHARS,
    MAX_RESOLUTION,
    MAX_ROBOTS,
    MAX_STEPS_SETTING,
    MIN_HUMAN_RADIUS,
    MIN_RESOLUTION,
)
from snamo.scenario.model import CoordinationSettings, PlannerSettings, pydantic_limits

FORMAT = "snamo/1"

_PLANNER_DEFAULTS = PlannerSettings()
_COORD_DEFAULTS = CoordinationSettings()

#: A robot id: it names ROS topics and tf frames (``/ID/snamo/robot``, ``ID/base_link``).
ROBOT_ID = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _none_to_empty(v: Any) -> Any:
    """``key:`` with no value (YAML null) means an empty list."""
    return [] if v is None else v


def _check_bounds(b: list[float]) -> list[float]:
    if not (b[0] < b[2] and b[1] < b[3]):
        raise PydanticCustomError(
            "bounds_order",
            "bounds are xmin, ymin, xmax, ymax with xmin < xmax and ymin < ymax (got {bounds})",
            {"bounds": b},
        )
    return b


def _sane(v: float) -> float:
    if abs(v) > MAX_COORD:
        raise PydanticCustomError(
            "out_of_range",
            "{value} is out of range: numbers in a scenario must be within ±{limit}",
            {"value": f"{v:g}", "limit": f"{MAX_COORD:g}"},
        )
    return v


def _at_least(minimum: float, what: str) -> AfterValidator:
    def check(v: float) -> float:
        if 0 < v < minimum:
            raise PydanticCustomError(
                "too_fine",
                "{what} must be at least {minimum} m (got {value})",
                {"what": what, "minimum": f"{minimum:g}", "value": f"{v:g}"},
            )
        return v

    return AfterValidator(check)


#: A finite number within ±MAX_COORD (coordinates, angles, ranges, costs: every number).
Num = Annotated[float, Field(strict=True, allow_inf_nan=False), AfterValidator(_sane)]
Point = Annotated[list[Num], Field(min_length=2, max_length=2)]
PoseDeg = Annotated[list[Num], Field(min_length=3, max_length=3)]
Bounds = Annotated[list[Num], Field(min_length=4, max_length=4), AfterValidator(_check_bounds)]


def _id_length(v: str) -> str:
    if len(v) > MAX_ID_CHARS:
        raise PydanticCustomError(
            "id_too_long",
            "an id of {n} characters is longer than the limit of {limit} ({start}...)",
            {"n": f"{len(v):,}", "limit": MAX_ID_CHARS, "start": repr(v[:20])},
        )
    return v


Id = Annotated[str, Field(min_length=1), AfterValidator(_id_length)]


def _robot_id(v: str) -> str:
    if v and not ROBOT_ID.fullmatch(v):
        raise PydanticCustomError(
            "robot_id",
            "robot id {id} must be letters, digits and underscores, not starting with a digit "
            "(it names the robot's ROS topics and tf frame, /ID/snamo/robot and ID/base_link)",
            {"id": repr(v) if len(v) <= 40 else repr(v[:40] + "...")},
        )
    return v


RobotId = Annotated[str, Field(min_length=1), AfterValidator(_id_length), AfterValidator(_robot_id)]
Polygon = list[Point]


_OrEmpty = BeforeValidator(_none_to_empty)
StrList = Annotated[list[str], _OrEmpty]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)


class WallModel(_Model):
    id: Id
    polygon: Polygon


class ObstacleModel(_Model):
    id: Id
    cls: str = Field(alias="class")
    polygon: Polygon
    movable: bool = True


class TabooZoneModel(_Model):
    id: Id
    polygon: Polygon


class WorldModel(_Model):
    """``map`` names a ROS ``map_server`` map YAML whose occupied cells become walls
    (:mod:`snamo.scenario.rosmap`); the loader expands it before these checks, so
    ``walls`` may then be omitted."""

    bounds: Bounds | None = None
    map: Annotated[str, Field(min_length=1)] | None = None
    map_unknown: Literal["occupied", "free"] = "occupied"
    walls: Annotated[list[WallModel], _OrEmpty]
    obstacles: Annotated[list[ObstacleModel], _OrEmpty] = Field(default_factory=list)
    taboo_zones: Annotated[list[TabooZoneModel], _OrEmpty] = Field(default_factory=list)


class SensorModel(_Model):
    """An annular sector: ``fov_deg`` is the full opening angle.

    ``min_range < max_range`` is checked in :mod:`snamo.scenario.checks` (so that it is
    reported even when another key of the sensor is wrong).
    """

    min_range: Annotated[Num, Field(ge=0.0)] = 0.0
    max_range: Annotated[Num, Field(gt=0.0)] = 2.4
    fov_deg: Annotated[Num, Field(gt=0.0, le=360.0)] = 180.0


class SensorsModel(_Model):
    geometric: SensorModel = Field(default_factory=SensorModel)
    semantic: SensorModel = Field(default_factory=SensorModel)


class RobotModel(_Model):
    radius: Annotated[Num, Field(gt=0.0)]
    start: PoseDeg
    goals: Annotated[list[PoseDeg], Field(min_length=1)]
    movable_classes: StrList = Field(default_factory=list)
    push_only_classes: StrList = Field(default_factory=list)
    sensors: SensorsModel = Field(default_factory=SensorsModel)
    knows: Literal["nothing", "walls", "everything"] = "walls"
    ask_to_pass: bool = False


PushStep = Annotated[Num, Field(**pydantic_limits("push_step"))]  # >= MIN_PUSH_STEP


def _check_table(t: list[list[float]]) -> list[list[float]]:
    xs = [p[0] for p in t]
    if any(b <= a for a, b in itertools.pairwise(xs)) or any(x < 0 for x in xs):
        raise PydanticCustomError(
            "table_order", "clearances must be >= 0 and strictly increasing (got {xs})", {"xs": xs}
        )
    if any(not (0.0 < p[1] <= 1.0) for p in t):
        raise PydanticCustomError("table_value", "values must be in (0, 1]", {})
    return t


class SocialCostModel(_Model):
    """``planner.social_cost``: the weight, auto-taboo threshold and the layer's settings
    (None: the layer's default, see snamo.social.layer)."""

    weight: Annotated[Num, Field(**pydantic_limits("social_weight"))] = 0.0
    auto_taboo: Annotated[Num, Field(**pydantic_limits("auto_taboo"))] | None = None
    decay: Annotated[Num, Field(gt=0.0, le=1.0)] | None = None
    decay_length: Annotated[Num, Field(gt=0.0)] | None = None
    spur_ratio: Annotated[Num, Field(ge=0.0)] | None = None
    spur_length: Annotated[Num, Field(ge=0.0)] | None = None
    table: Annotated[list[Point], Field(min_length=1), AfterValidator(_check_table)] | None = None
    aggregate: Literal["sum", "mean", "max"] | None = None


class PlannerModel(_Model):
    algorithm: Literal["navigation", "namo", "snamo", "stilman"] = _PLANNER_DEFAULTS.algorithm
    # Ranges: snamo.scenario.model.PLANNER_LIMITS, shared with planner specs.
    push_step: PushStep | None = _PLANNER_DEFAULTS.push_step
    push_cost: Annotated[Num, Field(**pydantic_limits("push_cost"))] = _PLANNER_DEFAULTS.push_cost
    time_budget_s: Annotated[Num, Field(**pydantic_limits("time_budget_s"))] = (
        _PLANNER_DEFAULTS.time_budget_s
    )
    max_moves: Annotated[int, Field(**pydantic_limits("max_moves"))] = _PLANNER_DEFAULTS.max_moves
    expansion_budget: Annotated[int, Field(**pydantic_limits("expansion_budget"))] | None = None
    social_cost: SocialCostModel | None = None
    robust: bool = _PLANNER_DEFAULTS.robust
    robust_k: Annotated[Num, Field(**pydantic_limits("robust_k"))] = _PLANNER_DEFAULTS.robust_k


class RobotEntryModel(RobotModel):
    """One entry of ``robots:``: the keys of ``robot:``, a required ``id`` and optional
    planner settings of its own (the keys and limits of the top-level ``planner:``)."""

    id: RobotId
    planner: PlannerModel | None = None


Steps = Annotated[int, Field(ge=0, le=MAX_STEPS_SETTING)]


class CoordinationModel(_Model):
    """``coordination:``: the :class:`~snamo.scenario.model.CoordinationSettings` fields.

    ``wait_min <= wait_max`` is checked in :mod:`snamo.scenario.checks` (so that it is
    reported against the defaults too)."""

    conflicts: bool = _COORD_DEFAULTS.conflicts
    horizon: Annotated[int, Field(ge=1, le=MAX_STEPS_SETTING)] = _COORD_DEFAULTS.horizon
    wait: bool = _COORD_DEFAULTS.wait
    wait_min: Steps = _COORD_DEFAULTS.wait_min
    wait_max: Steps = _COORD_DEFAULTS.wait_max
    replan: bool = _COORD_DEFAULTS.replan
    deadlocks: bool = _COORD_DEFAULTS.deadlocks
    evade: bool = _COORD_DEFAULTS.evade
    evade_by: Literal["distance", "social"] = _COORD_DEFAULTS.evade_by
    evade_radius: Annotated[Num, Field(gt=0.0)] = _COORD_DEFAULTS.evade_radius
    evade_wait: Steps = _COORD_DEFAULTS.evade_wait


def _count(n: int, one: str, many: str | None = None) -> str:
    return f"{n} {one if n == 1 else (many or one + 's')}"


def _check_waits(h: HumanModel) -> HumanModel:
    if h.waits and len(h.waits) != len(h.route):
        raise PydanticCustomError(
            "waits_length",
            "waits has {n} but the route has {m}: give one wait (seconds) per waypoint, or none",
            {"n": _count(len(h.waits), "entry", "entries"), "m": _count(len(h.route), "waypoint")},
        )
    return h


class HumanModel(_Model):
    """One entry of ``humans:`` (a person). ``route`` is walked in order, then the
    person stays at its last point; empty: the person stands still at ``start``.
    ``waits``: seconds at each waypoint (one per waypoint, or none)."""

    id: Id
    radius: Annotated[Num, Field(ge=MIN_HUMAN_RADIUS, le=MAX_HUMAN_RADIUS)]
    start: Point
    route: Annotated[list[Point], _OrEmpty] = Field(default_factory=list)
    speed: Annotated[Num, Field(gt=0.0, le=MAX_HUMAN_SPEED)] = DEFAULT_SPEED
    waits: Annotated[list[Annotated[Num, Field(ge=0.0, le=MAX_HUMAN_WAIT_S)]], _OrEmpty] = Field(
        default_factory=list
    )
    yields: bool = True
    yield_delay_s: Annotated[Num, Field(ge=0.0, le=MAX_HUMAN_WAIT_S)] = DEFAULT_YIELD_DELAY_S


CheckedHuman = Annotated[HumanModel, AfterValidator(_check_waits)]


class PeopleModel(_Model):
    """``people:``: the :class:`~snamo.scenario.model.PeopleSettings` fields."""

    personal_space_m: Annotated[Num, Field(ge=0.0, le=10.0)] = DEFAULT_PERSONAL_SPACE_M
    front_time_s: Annotated[Num, Field(ge=0.0, le=10.0)] = DEFAULT_FRONT_TIME_S


_OrEmptyMap = BeforeValidator(lambda v: {} if v is None else v)


class PushNoiseModel(_Model):
    """One entry of ``push_model:`` (:class:`snamo.world.push_model.PushNoise`): keys
    left out take the built-in value of the class (or of ``default``)."""

    drift: Annotated[Num, Field(ge=0.0)] | None = None
    turn_deg: Annotated[Num, Field(ge=0.0)] | None = None
    slip: Annotated[Num, Field(ge=0.0, le=1.0)] | None = None


#: ``push_model:``: obstacle class (or ``default``) -> its push model.
PushModelMap = Annotated[dict[Id, PushNoiseModel], _OrEmptyMap]


def _not_null(v: Any) -> Any:
    """``robot:`` given with no value is a wrong type, not an absent key."""
    if v is None:
        raise PydanticCustomError("model_type", "Input should be a valid dictionary", {})
    return v


class ScenarioFile(_Model):
    """The whole file. Exactly one of ``robot`` (one robot, id ``robot_0``) and ``robots``
    (one or more, in priority order) is given: checked by the loader, which names both."""

    format: Literal["snamo/1"]
    name: Annotated[str, Field(min_length=1)]
    description: str = ""
    resolution: Annotated[
        Num, Field(gt=0.0, le=MAX_RESOLUTION), _at_least(MIN_RESOLUTION, "resolution")
    ]
    world: WorldModel
    robot: Annotated[RobotModel | None, BeforeValidator(_not_null)] = None
    robots: Annotated[
        Annotated[list[RobotEntryModel], Field(min_length=1, max_length=MAX_ROBOTS)] | None,
        _OrEmpty,  # ``robots:`` with no value is an empty list
    ] = None
    planner: PlannerModel = Field(default_factory=PlannerModel)
    coordination: CoordinationModel = Field(default_factory=CoordinationModel)
    humans: Annotated[list[CheckedHuman], Field(max_length=MAX_HUMANS), _OrEmpty] = Field(
        default_factory=list
    )
    people: PeopleModel = Field(default_factory=PeopleModel)
    push_model: PushModelMap | None = None
