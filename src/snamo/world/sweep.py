"""The swept footprint of a translated obstacle: the one rule by which the planner's
push simulation, the simulator's execution and the plan-validity check decide
whether a push (or a part of it) meets another entity.

An obstacle moved along a segment collides with an entity when its footprint, at
some instant of the move, overlaps the entity by more than the contact tolerance
(:data:`~snamo.geometry.CONTACT_TOL`, the safety invariant's rule for a footprint at
rest). That is: when the footprint *shrunk* by the tolerance, *swept* along the
segment, meets the entity. For a convex footprint the sweep is the convex hull of
the shrunk footprint at both ends of the segment (of its convex hull, for any other
outline: a conservative sweep, never smaller).

Why this order (shrink, then sweep) and not the other (sweep, then shrink): the
sweep of a translation is then exactly the union of the sweeps of its parts (a
Minkowski sum with a segment splits along the segment), so a push checked in the
planner's unit steps (``push_step``) and executed in the simulator's steps (the step
length, typically another length) is judged the same, step for step; and a push is
stopped only where the footprint at rest would break the safety invariant. Shrinking
the swept hull instead is stricter near the footprint's corners (by up to
``tol / sin(a / 2)`` at a corner of angle ``a``), so the executor stopped pushes the
planner had accepted.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Polygon

from snamo.geometry import CONTACT_TOL

__all__ = ["shrunk_vertices", "swept_footprint", "swept_hulls"]


def shrunk_vertices(polygon: Polygon, tol: float = CONTACT_TOL) -> np.ndarray:
    """Vertices ``(n, 2)`` of the convex hull of ``polygon`` shrunk by ``tol`` (exact for
    a convex polygon: every edge moved in by ``tol``). A footprint too thin to shrink
    keeps its own hull's vertices."""
    hull = polygon.convex_hull
    shrunk = hull.buffer(-tol, join_style="mitre")
    if shrunk.is_empty or not isinstance(shrunk, Polygon):
        shrunk = hull
    v = np.asarray(shrunk.exterior.coords, dtype=np.float64)[:-1]
    return np.ascontiguousarray(v)


def swept_hulls(shrunk_v: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """The swept footprints of several translations at once: footprint vertices
    ``shrunk_v`` (from :func:`shrunk_vertices`) moved from offset ``start[i]`` to
    ``end[i]`` (``(n, 2)`` each). Returns ``n`` convex polygons (shapely array)."""
    start = np.asarray(start, dtype=np.float64).reshape(-1, 1, 2)
    end = np.asarray(end, dtype=np.float64).reshape(-1, 1, 2)
    before = shrunk_v[None, :, :] + start
    after = shrunk_v[None, :, :] + end
    return shapely.convex_hull(shapely.multipoints(np.concatenate([before, after], axis=1)))


def swept_footprint(
    polygon: Polygon, dx: float, dy: float, tol: float = CONTACT_TOL
) -> shapely.Geometry:
    """The region ``polygon`` sweeps, shrunk by ``tol``, when translated by (dx, dy):
    what must meet no other entity for the move to be free."""
    v = shrunk_vertices(polygon, tol)
    return swept_hulls(v, np.zeros((1, 2)), np.array([[dx, dy]]))[0]
