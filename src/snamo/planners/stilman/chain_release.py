"""The release tests of one manipulation search once a chain push moved other bodies.

A transfer whose held obstacle pushes other bodies ahead (:mod:`.chain`) asked the
plain flood from the robot (:meth:`~snamo.grid.reach.Reach.reachable`) at each
release test, with those bodies moved in the base: in a large room each "no" flooded
the robot's whole side (on ``gen-r8-o50-15x15-s0-27.yaml#1`` from where the goal
started, 17.1 of the 19.5 million cells of a 20 million expansion budget, 784 tests of
two manipulation searches). :class:`ChainReleases` answers them with the closed-set
proof of :class:`~snamo.grid.reach.Releases` instead: its base holds neither the held
obstacle nor any body a chain push of this search has moved so far, and the moving
entity of every test is the union of the held obstacle's mask and those bodies' masks
(where the chain left them, or where they rest). A body met for the first time leaves
the base, and the proof starts again from a plain flood. The same answers as the plain
flood (``tests/test_stilman_chain_release.py``), for less work.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from snamo.grid.occupancy import EntityMask, OccupancyGrid
from snamo.grid.reach import Reach, Region, Releases
from snamo.planners.context import OBST

if TYPE_CHECKING:
    from shapely.geometry import Polygon

#: Chain pushes' release tests use the closed-set proof (False: the plain flood).
CHAIN_PROOF = True


def union_mask(masks: list[EntityMask]) -> EntityMask:
    """One mask covering every cell of ``masks`` (their windows' bounding window)."""
    parts = [m for m in masks if m.mask.shape[0] and m.mask.shape[1]]
    if len(parts) <= 1:
        return parts[0] if parts else masks[0]
    ix0 = min(m.ix0 for m in parts)
    iy0 = min(m.iy0 for m in parts)
    ix1 = max(m.ix0 + m.mask.shape[1] for m in parts)
    iy1 = max(m.iy0 + m.mask.shape[0] for m in parts)
    out = np.zeros((iy1 - iy0, ix1 - ix0), dtype=np.bool_)
    for m in parts:
        h, w = m.mask.shape
        out[m.iy0 - iy0 : m.iy0 - iy0 + h, m.ix0 - ix0 : m.ix0 - ix0 + w] |= m.mask
    return EntityMask(ix0, iy0, out)


class ChainReleases:
    """The release tests of one manipulation search's chain pushes (module doc): ``reach``
    their own buffers (the other tests keep theirs, and their closed set), ``base`` the
    search's grid counts without the held obstacle (copied at the first test, not
    changed), ``grid`` the node's grid (the bodies' masks at rest)."""

    def __init__(
        self,
        reach: Reach,
        base: np.ndarray,
        grid: OccupancyGrid,
        goal: tuple[float, float],
        target: tuple[int, int],
        region: Region | None,
    ) -> None:
        self.reach, self.grid = reach, grid
        self.goal, self.target, self.region = goal, target, region
        self._base = base
        self.base: np.ndarray | None = None  # the copy, made at the first test
        #: The bodies a chain push of this search moved, and their masks at rest.
        self.rest: dict[str, EntityMask] = {}
        self.releases: Releases | None = None
        self._visited = reach.visited

    def take_work(self) -> int:
        """The cells this search's chain tests visited since the last call."""
        n = self.reach.visited - self._visited
        self._visited = self.reach.visited
        return n

    def test(
        self, mask: EntityMask, point: tuple[float, float], chained: tuple[tuple[str, Polygon], ...]
    ) -> bool:
        """Does a grid path join ``point`` to a goal with the held obstacle at ``mask`` and
        the bodies of ``chained`` where the chain push left them (the others at rest)?"""
        grid = self.grid
        if self.base is None:
            self.base = self._base.copy()
        for cid, _ in chained:
            if cid not in self.rest:  # a new body: out of the base, the proof starts again
                m = grid.mask(OBST + cid)
                h, w = m.mask.shape
                if h and w:
                    self.base[m.iy0 : m.iy0 + h, m.ix0 : m.ix0 + w] -= m.mask
                self.rest[cid] = m
                self.releases = None
        if self.releases is None:
            self.releases = Releases(self.reach, self.base, self.goal, self.target, self.region)
        moved = dict(chained)
        parts = [mask]
        for cid, m in self.rest.items():
            poly = moved.get(cid)
            if poly is None:
                parts.append(m)
            else:
                verts = np.asarray(poly.exterior.coords, dtype=np.float64)[:-1]
                parts.append(grid.mask_for(verts, checked=False))
        return self.releases.test(union_mask(parts), point)
