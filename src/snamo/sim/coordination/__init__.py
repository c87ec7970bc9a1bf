"""Implicit coordination of several robots sharing one world (beyond the paper).

The authors' multi-robot follow-up (``notes/multi-robot.md``) runs one NAMO
planner per robot and coordinates them implicitly; so does snamo
(``docs/multi_robot.md``). Each part is switchable
(:class:`~snamo.scenario.model.CoordinationSettings`):

- **conflicts** over a horizon (:mod:`.conflicts`): each robot's next
  ``horizon`` steps against the others' predicted steps, as swept discs moving
  linearly within a step (so near misses between steps count, not only equal
  poses), and against the obstacles the others carry. Kinds:
  :data:`~.conflicts.CONFLICT_KINDS`.
- **reactions** (:mod:`.coordinator`): wait a seeded random number of steps;
  then re-plan with the other robots as obstacles (and obstacles others are
  pushing as unmovable); a re-plan that fails or still conflicts makes the
  wait *hard*.
- **deadlocks**: a cycle of hard waits in the wait-for graph (any length),
  found the step it closes; one robot of the cycle steps aside to a place off
  the others' remaining paths (:mod:`.ways`: the robots' ways and the places off
  them; :mod:`.evasion`: stepping aside).
- **hard collision guard** (always on): a step that would make two robots
  overlap, or push an obstacle into a robot, or grab an obstacle another robot
  is pushing, is not taken (the robot waits).

Imports downward only: this package uses :class:`~snamo.sim.simulator.Simulation`'s
public methods; :mod:`snamo.sim.multi` runs the robots with it.
"""

from snamo.sim.coordination.conflicts import CONFLICT_KINDS
from snamo.sim.coordination.coordinator import Coordinator
from snamo.sim.coordination.state import CoordEvent

__all__ = ["CONFLICT_KINDS", "CoordEvent", "Coordinator"]
