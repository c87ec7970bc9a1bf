"""What the run-time checks read of a simulated robot.

:mod:`~snamo.sim.validity`, :mod:`~snamo.sim.promises` and
:mod:`~snamo.sim.diagnose` check one robot's plan, pushes and failures; the
:class:`~snamo.sim.simulator.Simulation` that runs the robot calls them. They
see it through this protocol, so that ``sim/`` imports downward only (the
checks never import the simulator).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    from snamo.geometry import Pose
    from snamo.planners import Planner
    from snamo.planners.social import TabooLayer
    from snamo.scenario.model import Scenario
    from snamo.sim.executor import Executor
    from snamo.world.knowledge import Knowledge
    from snamo.world.world import World


class Robot(Protocol):
    """One simulated robot: its scenario view, the true world it acts in, its own
    knowledge and planner, and where it is."""

    scenario: Scenario
    truth: World
    knowledge: Knowledge
    planner: Planner
    planner_name: str
    planner_overrides: dict[str, object]
    pose: Pose
    radius: float
    social_movability: bool
    social_placement: bool
    taboo: TabooLayer
    executor: Executor
    #: Wall time per part of the run (seconds): ``planning``, ``diagnosis``, ...
    timings: dict[str, float]

    @property
    def step_index(self) -> int: ...
