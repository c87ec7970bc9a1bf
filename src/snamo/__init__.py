"""snamo: Socially-aware Navigation Among Movable Obstacles.

The public API in one place::

    from snamo import load_scenario
    scenario = load_scenario()            # the embedded two-room experiment
    scenario.world.obstacles["box_1"].polygon

Every name is imported on first use, so ``import snamo`` (and ``snamo --help``)
pulls in no heavy dependency (numpy, shapely, pydantic).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from snamo._lazy import lazy_exports

if TYPE_CHECKING:  # for type checkers and IDEs; at run time the names load lazily
    from snamo.errors import ScenarioError
    from snamo.geometry import Pose
    from snamo.importers import load_scenario
    from snamo.scenario.model import PlannerSettings, RobotSpec, Scenario, SensorSpec
    from snamo.world.world import Obstacle, TabooZone, Wall, World

__version__ = "0.1.0"

_EXPORTS = {
    "Obstacle": "snamo.world.world",
    "PlannerSettings": "snamo.scenario.model",
    "Pose": "snamo.geometry",
    "RobotSpec": "snamo.scenario.model",
    "Scenario": "snamo.scenario.model",
    "ScenarioError": "snamo.errors",
    "SensorSpec": "snamo.scenario.model",
    "TabooZone": "snamo.world.world",
    "Wall": "snamo.world.world",
    "World": "snamo.world.world",
    "load_scenario": "snamo.importers",
}

__getattr__, _ = lazy_exports("snamo", _EXPORTS)

__all__ = [
    "Obstacle",
    "PlannerSettings",
    "Pose",
    "RobotSpec",
    "Scenario",
    "ScenarioError",
    "SensorSpec",
    "TabooZone",
    "Wall",
    "World",
    "__version__",
    "load_scenario",
]
