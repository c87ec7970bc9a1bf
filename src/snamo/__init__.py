"""snamo: Socially-aware Navigation Among Movable Obstacles.

The public API in one place::

    from snamo import load_scenario
    scenario = load_scenario()            # the embedded two-room experiment
    scenario.world.obstacles["box_1"].polygon
"""

from __future__ import annotations

from snamo.errors import ScenarioError
from snamo.geometry import Pose
from snamo.scenario.model import PlannerSettings, RobotSpec, Scenario, SensorSpec
from snamo.world.world import Obstacle, TabooZone, Wall, World

__version__ = "0.1.0"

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


def __getattr__(name: str):  # lazy: no work at import time
    if name == "load_scenario":
        from snamo.scenario.load import load_scenario

        return load_scenario
    raise AttributeError(name)
