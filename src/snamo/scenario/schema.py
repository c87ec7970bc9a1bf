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
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
)
from pydantic_core import PydanticCustomError

from snamo.scenario.limits import MAX_COORD, MAX_RESOLUTION, MIN_RESOLUTION
from snamo.scenario.model import PlannerSettings, pydantic_limits

FORMAT = "snamo/1"

_PLANNER_DEFAULTS = PlannerSettings()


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
Id = Annotated[str, Field(min_length=1)]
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
    (:mod:`snamo.importers.rosmap`); the loader expands it before these checks, so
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
    algorithm: Literal["navigation", "namo", "snamo"] = _PLANNER_DEFAULTS.algorithm
    # Ranges: snamo.scenario.model.PLANNER_LIMITS, shared with planner specs.
    push_step: PushStep | None = _PLANNER_DEFAULTS.push_step
    push_cost: Annotated[Num, Field(**pydantic_limits("push_cost"))] = _PLANNER_DEFAULTS.push_cost
    time_budget_s: Annotated[Num, Field(**pydantic_limits("time_budget_s"))] = (
        _PLANNER_DEFAULTS.time_budget_s
    )
    max_moves: Annotated[int, Field(**pydantic_limits("max_moves"))] = _PLANNER_DEFAULTS.max_moves
    social_cost: SocialCostModel | None = None


class ScenarioFile(_Model):
    """The whole file."""

    format: Literal["snamo/1"]
    name: Annotated[str, Field(min_length=1)]
    description: str = ""
    resolution: Annotated[
        Num, Field(gt=0.0, le=MAX_RESOLUTION), _at_least(MIN_RESOLUTION, "resolution")
    ]
    world: WorldModel
    robot: RobotModel
    planner: PlannerModel = Field(default_factory=PlannerModel)
