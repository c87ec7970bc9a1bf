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

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

import shapely
from shapely.geometry import Polygon

from snamo.world.sweep import rotate_about

if TYPE_CHECKING:
    from snamo.sim.safety import TruthIndex
    from snamo.world.world import World

#: The executors by name (``snamo run --executor``, a batch's ``executor`` setting).
EXECUTORS: tuple[str, ...] = ("kinematic", "physics")


@dataclass(frozen=True)
class HeldMove:
    """What one step of a held obstacle did.

    ``blockers`` non-empty: the step cannot be taken (nothing moved; the push failed).
    Else the obstacle turned by ``dtheta`` (radians) about ``(cx, cy)``, then moved
    by ``(dx, dy)``; ``events`` are the executor's own remarks for the trace.
    """

    blockers: tuple[str, ...] = ()
    dtheta: float = 0.0
    cx: float = 0.0
    cy: float = 0.0
    dx: float = 0.0
    dy: float = 0.0
    events: tuple[str, ...] = field(default_factory=tuple)

    @property
    def failed(self) -> bool:
        return bool(self.blockers)

    def apply(self, polygon: Polygon) -> Polygon:
        """``polygon`` moved as the obstacle moved (the true footprint or a known outline)."""
        out = polygon
        if self.dtheta != 0.0:
            out = rotate_about(out, self.cx, self.cy, self.dtheta)
        if self.dx != 0.0 or self.dy != 0.0:
            dx, dy = self.dx, self.dy
            out = shapely.transform(out, lambda c: c + (dx, dy))
        return out

    @property
    def displacement(self) -> float:
        return math.hypot(self.dx, self.dy)


class Executor(Protocol):
    """Executes the steps of a held obstacle in the true world (see the module doc)."""

    #: ``kinematic`` or ``physics`` (the report's ``executor`` option).
    name: str
    #: Does a push go exactly where it was planned? (the placement promise is a
    #: promise only then; otherwise a push's end is measured, not asserted)
    exact: bool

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
        """The robot moves from (x, y) to (nx, ny) pushing (``grasp``: holding, a
        pull) obstacle ``oid``; ``release``: the push ends with this step."""
        ...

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
        """The robot at (x, y) turns in place by ``dtheta`` holding obstacle ``oid``."""
        ...

    def push_stopped(self) -> None:
        """The push under way ended or stopped (an executor may carry state across steps)."""
        ...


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


class ExecutorUnavailable(RuntimeError):
    """An executor needs an optional dependency that is not installed."""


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
