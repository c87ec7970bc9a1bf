"""S-NAMO's two social promises, checked at run time like the safety invariant.

A broken promise raises :class:`PromiseViolation` (a bug, never a silent pass).
Stated exactly in docs/design.md ("The promises"):

* **Movability** (``social_movability``): a push or pull step is only ever
  executed on an obstacle the robot has identified, whose class is on the
  white-list (and, checked on the truth, whose true class is).
* **Placement** (``social_placement``): every push ends with the pushed
  obstacle's footprint outside every taboo zone (shrunk by the contact
  tolerance, it meets no zone) — its *true* footprint when the robot knows the
  obstacle completely (always, under social movability: identification sees it
  whole), else its known outline — unless the push was stopped before its
  planned end: by a failed step, by an entity learned during the push on the
  rest of its sweep (``push blocked``), before a step that would carry it into a
  zone it is not in while its end placement is still unobserved (``unobserved
  placement``, :mod:`snamo.planners.lookahead`), or, for a partially known
  obstacle, by its outline growing so that the push would end in a zone (``taboo
  placement``).
* **People** (issue 22, whenever a scenario has people, whatever the planner):
  after every step of a robot, its disc touches no person and the obstacle it
  moved touches no person (:func:`check_people`), by the project's one contact
  rule (overlap by more than :data:`~snamo.geometry.CONTACT_TOL`; the moved
  obstacle's footprint shrunk by it, as :mod:`snamo.world.sweep` and the safety
  invariant judge it). People stand still while a robot steps (robots step
  first in a tick, then the crowd), so a contact found here is the robot's move;
  people never move into contact (the crowd's guard, :mod:`snamo.people.crowd`),
  so a robot that stopped is never blamed for a person walking into it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import shapely

from snamo.geometry import CONTACT_TOL
from snamo.sim.validity import PUSH_BLOCKED, TABOO_PLACEMENT, UNOBSERVED_PLACEMENT

if TYPE_CHECKING:
    from shapely.geometry import Polygon

    from snamo.people.state import HumanState
    from snamo.sim.robot import Robot

#: How a push ends: at its planned end, or stopped for one of these reasons.
END = "end"
FAILED = "failed push"
#: Noisy pushes (issue 23): the obstacle left the contact; the closed loop stopped a
#: push whose obstacle drifted beyond the tolerance (both are also re-plan reasons).
SLIP = "slip"
DRIFT = "drift"
#: Stops after which the obstacle may be left in a taboo zone (see the module doc); an
#: ``unobserved placement`` stop comes before a step into a zone the obstacle is not in.
EXEMPT = frozenset({FAILED, PUSH_BLOCKED, SLIP, DRIFT, UNOBSERVED_PLACEMENT})


class PromiseViolation(RuntimeError):
    """An S-NAMO promise was broken: an unidentified or not white-listed obstacle was
    pushed, a push ended in a taboo zone without an allowed reason, or a robot (or
    what it moved) touched a person."""


def people_touched(
    x: float,
    y: float,
    radius: float,
    pushed: shapely.Geometry | None,
    humans: Sequence[HumanState],
) -> list[str]:
    """Contacts of a robot disc at (x, y) and of the footprint it moves (``pushed``, or
    None) with people: "robot touches h1", "moved obstacle touches h2"."""
    out = []
    shrunk = None
    if pushed is not None:
        shrunk = pushed.buffer(-CONTACT_TOL, join_style="mitre")
    for h in humans:
        d = math.hypot(x - h.x, y - h.y) - radius - h.radius
        if d < -CONTACT_TOL:
            out.append(f"robot touches {h.id} (overlap {-d:.4f} m)")
        if (
            shrunk is not None
            and not shrunk.is_empty
            and shapely.distance(shrunk, shapely.points(h.position)) < h.radius
        ):
            out.append(f"moved obstacle touches {h.id}")
    return out


def check_people(sim: Robot, pushed: str | None, humans: Sequence[HumanState]) -> None:
    """People promise, after every step of the robot: it touched no person, nor did the
    obstacle it moved (``pushed``, this step)."""
    if not humans:
        return
    poly = sim.truth.obstacles[pushed].polygon if pushed is not None else None
    hits = people_touched(sim.pose.x, sim.pose.y, sim.radius, poly, humans)
    if hits:
        raise PromiseViolation(
            f"step {sim.step_index}: {sim.planner_name} at ({sim.pose.x:.3f}, {sim.pose.y:.3f}): "
            f"{'; '.join(hits)} (scenario {sim.scenario.name})"
        )


def check_push_step(sim: Robot, oid: str) -> None:
    """Movability promise, before every push or pull step of ``oid``."""
    if not sim.social_movability:
        return
    k = sim.knowledge.obstacles.get(oid)
    white = sim.scenario.robot.movable_classes
    true_cls = sim.truth.obstacles[oid].cls
    if k is None or k.cls is None or k.cls not in white or k.blacklisted or true_cls not in white:
        state = "unknown" if k is None else sim.knowledge.social_movability(k).value
        raise PromiseViolation(
            f"step {sim.step_index}: {sim.planner_name} pushes {oid} (class {true_cls!r}, "
            f"known as {state}) without having identified it as white-listed "
            f"(scenario {sim.scenario.name})"
        )


def check_push_end(sim: Robot, oid: str, how: str, planned_end: Polygon | None = None) -> None:
    """Placement promise, when a push of ``oid`` ends (``how``: :data:`END` or a reason).

    Noisy pushes (``planned_end`` given, issue 23): where the obstacle truly ends is
    not the planner's to promise (it is measured: ``taboo_ends`` in the report); the
    promise is that the plan's end placement, the footprint an exact execution of the
    plan would leave, is in no zone, except for the same stops."""
    if not sim.social_placement:
        return
    if planned_end is not None:
        area = sim.taboo.intrusion_area(planned_end)
        if area > 0.0 and how not in EXEMPT and how != TABOO_PLACEMENT:
            raise PromiseViolation(
                f"step {sim.step_index}: {sim.planner_name} planned a push of {oid} ({how}) "
                f"ending {area:.4f} m² inside a taboo zone (scenario {sim.scenario.name})"
            )
        return
    k = sim.knowledge.obstacles.get(oid)
    complete = k is not None and k.complete
    footprint = sim.truth.obstacles[oid].polygon if complete or k is None else k.polygon
    area = sim.taboo.intrusion_area(footprint)
    if area <= 0.0 or how in EXEMPT or (how == TABOO_PLACEMENT and not complete):
        return
    which = "true footprint" if complete else "known outline"
    raise PromiseViolation(
        f"step {sim.step_index}: {sim.planner_name} ended a push of {oid} ({how}) with its "
        f"{which} {area:.4f} m² inside a taboo zone (scenario {sim.scenario.name})"
    )
