"""check-new-opening, polygon form (Levihn & Stilman 2011; notes, section 5).

A cheap local filter: skip the c3 search when moving the obstacle cannot have
opened a passage. Two fixes from the notes: open space (no blocking area
before) cannot be judged, so it returns true; and a step whose move passes
over the goal is always evaluated (handled by the caller, which has the swept
step hulls).
"""

from __future__ import annotations

import shapely
from shapely.geometry import Point, Polygon

from snamo.geometry import PieceTree


class OpeningCheck:
    """check-new-opening for one obstacle ``old`` among the other entities of ``tree``
    (non-inflated polygons, split into pieces: blocking areas are made from the pieces
    near the ring, never from a whole wall outline)."""

    def __init__(
        self,
        old: Polygon,
        tree: PieceTree,
        exclude: int,
        radius: float,
        goal: tuple[float, float],
    ) -> None:
        self.r = radius
        self.goal = Point(goal)
        self.old_ring = old.buffer(2.0 * radius)
        self.tree = tree
        self.exclude = exclude
        #: Rule 1: the obstacle sat on the way to the goal: every step is worth a look.
        self.always = bool(self.old_ring.contains(self.goal))
        self.before = tree.clipped(self.old_ring, exclude)
        #: Rule 3 (fix): open space, the filter cannot judge.
        self.open_space = self.before.size == 0

    def __call__(self, new: Polygon, dx: float, dy: float) -> bool:
        """Is it worth searching c3 with the obstacle at ``new`` (= old moved by dx, dy)?"""
        if self.always:
            return True
        # Rule 2: it would now sit on the goal.
        if new.distance(self.goal) < self.r:
            return False
        if self.open_space:
            return True
        new_ring = shapely.transform(self.old_ring, lambda c: c + (dx, dy))
        after = self.tree.clipped(new_ring, self.exclude)
        if after.size == 0:
            return True  # every blocking area before is gone
        # Rule 5: some blocking area before touches no blocking area after.
        meets = shapely.intersects(self.before[:, None], after[None, :])
        return bool((~meets.any(axis=1)).any())
