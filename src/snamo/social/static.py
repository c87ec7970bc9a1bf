"""The static map the social layer is computed from: walls and unmovable obstacles."""

from __future__ import annotations

from collections.abc import Callable

from shapely.geometry.base import BaseGeometry

from snamo.world.knowledge import PERSON_PREFIX, ROBOT_PREFIX, Knowledge, KnownObstacle, Movability
from snamo.world.world import World

#: Movabilities that make a known obstacle part of the static map.
STATIC = frozenset({Movability.UNMOVABLE, Movability.UNIDENTIFIABLE, Movability.BLACKLISTED})


def static_polygons(
    knowledge: Knowledge, movability: Callable[[KnownObstacle], Movability] | None = None
) -> dict[str, BaseGeometry]:
    """``{key: polygon}`` of the known walls and of the known obstacles the policy deems
    unmovable, unidentifiable or blacklisted (default policy: social movability). Other
    robots' discs (:data:`~snamo.world.knowledge.ROBOT_PREFIX`) and people's
    (``PERSON_PREFIX``) are never part of it: the map is the same wherever they stand.

    Keys are ``wall:<id>`` and ``obstacle:<id>``; polygons are the knowledge's own
    objects, so :meth:`SocialCostLayer.update` sees an unchanged map as unchanged.
    """
    policy = movability or knowledge.social_movability
    out: dict[str, BaseGeometry] = {"wall:" + w.id: w.polygon for w in knowledge.walls.values()}
    for o in knowledge.obstacles.values():
        if not o.id.startswith((ROBOT_PREFIX, PERSON_PREFIX)) and policy(o) in STATIC:
            out["obstacle:" + o.id] = o.polygon
    return out


def world_static_polygons(
    world: World, movable_classes: frozenset[str] | None = None
) -> dict[str, BaseGeometry]:
    """The true static map: walls and the obstacles that are not movable in truth.

    No planner can move those, so the map is the same for every planner and run (the
    reports' placement costs compare). With ``movable_classes``, obstacles whose class
    is not white-listed count as static too (the S-NAMO robot's view of the truth).
    """
    out: dict[str, BaseGeometry] = {"wall:" + w.id: w.polygon for w in world.walls}
    for o in world.obstacles.values():
        if not o.movable or (movable_classes is not None and o.cls not in movable_classes):
            out["obstacle:" + o.id] = o.polygon
    return out
