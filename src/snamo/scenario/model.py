"""The in-memory scenario: what a scenario file describes, after validation.

Built by :func:`snamo.scenario.load.load_scenario` from a ``snamo/1`` file
(or by an importer); every value is in SI units and radians.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from snamo.geometry import Pose
from snamo.world.world import World

Knows = Literal["nothing", "walls", "everything"]
Algorithm = Literal["navigation", "namo", "snamo"]


@dataclass(frozen=True, slots=True)
class SensorSpec:
    """A perfect annular-sector sensor centred on the robot's heading."""

    min_range: float
    max_range: float
    fov: float  # full opening angle, radians, in (0, 2*pi]


@dataclass(frozen=True)
class RobotSpec:
    radius: float
    start: Pose
    goals: tuple[Pose, ...]
    movable_classes: frozenset[str]
    push_only_classes: frozenset[str]
    geometric: SensorSpec
    semantic: SensorSpec
    knows: Knows = "walls"


@dataclass(frozen=True)
class PlannerSettings:
    """``planner:`` section of a scenario file. ``push_step`` None means the grid resolution."""

    algorithm: Algorithm = "snamo"
    push_step: float | None = None
    push_cost: float = 2.0
    time_budget_s: float = 10.0
    #: Obstacles one plan may move: 1 as in the paper, 2 for two-move plans (extension).
    max_moves: int = 1


@dataclass
class Scenario:
    name: str
    resolution: float
    world: World
    robot: RobotSpec
    planner: PlannerSettings = field(default_factory=PlannerSettings)
    description: str = ""
    source: Path | None = None  # the file it came from, None for in-memory scenarios

    @property
    def push_step(self) -> float:
        return self.planner.push_step if self.planner.push_step is not None else self.resolution
