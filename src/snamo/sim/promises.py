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
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from snamo.sim.validity import PUSH_BLOCKED, TABOO_PLACEMENT, UNOBSERVED_PLACEMENT

if TYPE_CHECKING:
    from snamo.sim.robot import Robot

#: How a push ends: at its planned end, or stopped for one of these reasons.
END = "end"
FAILED = "failed push"
#: Stops after which the obstacle may be left in a taboo zone (see the module doc); an
#: ``unobserved placement`` stop comes before a step into a zone the obstacle is not in.
EXEMPT = frozenset({FAILED, PUSH_BLOCKED, UNOBSERVED_PLACEMENT})


class PromiseViolation(RuntimeError):
    """An S-NAMO promise was broken: an unidentified or not white-listed obstacle was
    pushed, or a push ended in a taboo zone without an allowed reason."""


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


def check_push_end(sim: Robot, oid: str, how: str) -> None:
    """Placement promise, when a push of ``oid`` ends (``how``: :data:`END` or a reason)."""
    if not sim.social_placement:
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
