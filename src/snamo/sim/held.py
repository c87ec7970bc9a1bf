"""What one step of a held obstacle did, and what executes it: the vocabulary shared by
the executors (:mod:`snamo.sim.executor`, :mod:`snamo.sim.physics`) and the loop, in a
module of its own so that the executors import it and not each other."""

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


class ExecutorUnavailable(RuntimeError):
    """An executor needs an optional dependency that is not installed."""
