"""check-new-opening, polygon form (Levihn & Stilman 2011; notes, section 5).

A cheap local filter: skip the c3 search when moving the obstacle cannot have
opened a passage. Two fixes from the notes: open space (no blocking area
before) cannot be judged, so it returns true; and a step whose move passes
over the goal is always evaluated (handled by the caller, which has the swept
step hulls).
"""

from __future__ import annotations

import numpy as np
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
        #: Answers of :meth:`prefetch`, by the move (dx, dy) they are for.
        self._kept: dict[tuple[float, float], bool] = {}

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

    def at(self, moved: np.ndarray, dx: float, dy: float) -> bool:
        """``self(polygons(moved), dx, dy)`` for the obstacle's vertices moved by (dx, dy),
        answered by :meth:`prefetch` when it was asked for that move."""
        kept = self._kept.get((dx, dy))
        return self(shapely.polygons(moved), dx, dy) if kept is None else kept

    def prefetch(self, verts: np.ndarray, ux: float, uy: float, dists: np.ndarray) -> None:
        """The answers for the obstacle (its vertices ``verts``, the polygon ``new`` of
        :meth:`__call__` being ``polygons(verts + (dx, dy))``) moved by (ux d, uy d) for
        each push length d of ``dists``, kept for :meth:`at`: the same GEOS operations on
        the same coordinates as one call per move, in a few vectorised calls (a push
        simulation asks for the steps of a batch one by one)."""
        if self.always or self.open_space:
            return  # answered at once by __call__
        moves = [(ux * d, uy * d) for d in np.asarray(dists, dtype=np.float64).tolist()]
        moves = [m for m in dict.fromkeys(moves) if m not in self._kept]
        if not moves:
            return
        off = np.array(moves, dtype=np.float64)
        news = shapely.polygons(verts[None, :, :] + off[:, None, :])
        near = shapely.distance(news, self.goal) < self.r  # rule 2
        todo = np.flatnonzero(~near)
        n = int(shapely.get_num_coordinates(self.old_ring))
        rings = shapely.transform(
            np.full(len(todo), self.old_ring, dtype=object),
            lambda c: c + np.repeat(off[todo], n, axis=0),
        )
        afters = self.tree.clipped_many(rings, self.exclude)
        answer = dict.fromkeys(moves, False)
        pairs: list[tuple[int, int]] = []  # (move, its after's first index) for rule 5
        flat: list[np.ndarray] = []
        for t, after in zip(todo.tolist(), afters, strict=True):
            if after.size == 0:
                answer[moves[t]] = True
            else:
                pairs.append((t, len(flat)))
                flat.append(after)
        if flat:
            nb = len(self.before)
            sizes = np.array([len(a) for a in flat], dtype=np.int64)
            cat = np.concatenate(flat)
            # every (before area i, after area j) pair of every move, in one call: the
            # pairs of a move with s after areas are i * s + j, as a (nb, s) matrix
            per = sizes * nb
            base = np.repeat(np.cumsum(sizes) - sizes, per)  # the move's first after
            local = np.arange(int(per.sum())) - np.repeat(np.cumsum(per) - per, per)
            s_of = np.repeat(sizes, per)
            meets = shapely.intersects(self.before[local // s_of], cat[base + local % s_of])
            at = 0
            for (t, _), s in zip(pairs, sizes.tolist(), strict=True):
                m = meets[at : at + s * nb].reshape(nb, s)
                answer[moves[t]] = bool((~m.any(axis=1)).any())
                at += s * nb
        self._kept.update(answer)
