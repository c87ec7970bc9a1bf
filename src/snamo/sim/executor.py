"""How a step of a held obstacle is executed: the seam between the simulator's loop
and the model of the world's response (issue 23).

The loop (:mod:`snamo.sim.simulator`) decides *what* the robot does at each step
(its plan's motions, one step long); an executor decides *what the pushed obstacle
does* in return, and whether the step can be taken at all. Every executor answers
with a :class:`HeldMove`: the step's blockers (non-empty: the step fails and nothing
moves, as when a push meets something), else the rigid motion of the obstacle
(a rotation about a point, then a translation). The loop applies that motion to the
true footprint and to the robot's known outline alike (the robot holds or touches
the obstacle: it feels it move), then runs every promise check of a step.

* :class:`KinematicExecutor` (``--executor kinematic``, the default): the obstacle
  moves exactly with the robot, the paper's model. Its blockers are the one
  swept-footprint rule's (:mod:`snamo.world.sweep`).
* :class:`~snamo.sim.physics.PhysicsExecutor` (``--executor physics``): a 2D rigid
  body simulation (pymunk, optional extra ``physics``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from snamo.sim.held import Executor, ExecutorUnavailable, HeldMove

if TYPE_CHECKING:
    from snamo.sim.safety import TruthIndex
    from snamo.world.world import World

__all__ = [
    "EXECUTORS",
    "Executor",
    "ExecutorUnavailable",
    "HeldMove",
    "KinematicExecutor",
    "make_executor",
]

#: The executors by name (``snamo run --executor``, a batch's ``executor`` setting).
EXECUTORS: tuple[str, ...] = ("kinematic", "physics")


class KinematicExecutor:
    """The obstacle moves exactly with the robot (the paper's model)."""

    name = "kinematic"
    exact = True

    def push_step(
        self,
        truth: World,
        index: TruthIndex,
        oid: str,
        x: float,
        y: float,
        nx: float,
        ny: float,
        grasp: bool,
        release: bool,
    ) -> HeldMove:
        blockers = index.push_blockers(oid, x, y, nx, ny)
        if blockers:
            return HeldMove(tuple(blockers))
        return HeldMove(dx=nx - x, dy=ny - y)

    def turn_step(
        self,
        truth: World,
        index: TruthIndex,
        oid: str,
        x: float,
        y: float,
        dtheta: float,
        release: bool,
    ) -> HeldMove:
        blockers = index.turn_blockers(oid, x, y, dtheta)
        if blockers:
            return HeldMove(tuple(blockers))
        return HeldMove(dtheta=dtheta, cx=x, cy=y)

    def push_stopped(self) -> None:
        return None


def make_executor(name: str, dt: float = 0.1, speed: float = 0.5) -> Executor:
    """The executor called ``name`` (one of :data:`EXECUTORS`), for steps of ``dt``
    seconds at ``speed`` m/s. Raises ValueError for an unknown name,
    :class:`ExecutorUnavailable` when ``physics`` lacks pymunk."""
    if name == "kinematic":
        return KinematicExecutor()
    if name == "physics":
        from snamo.sim.physics import PhysicsExecutor

        return PhysicsExecutor(dt=dt, speed=speed)
    raise ValueError(f"unknown executor {name!r}; choose one of {', '.join(EXECUTORS)}")
