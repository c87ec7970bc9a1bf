"""Reachability with one entity moved, for tests asked many times per plan (the
``stilman`` planner's release test): the buffers of :mod:`snamo.grid.kernels.reach`,
allocated once per grid frame."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from snamo.grid.frame import GridFrame
from snamo.grid.kernels.reach import RING2, closed_kernel, flood_kernel, reach_kernel
from snamo.grid.occupancy import EntityMask

#: Stamps restart (``seen`` cleared once) before they leave int32.
STAMP_LIMIT = 2**31 - 2


@dataclass(frozen=True)
class Region:
    """Cells of the grid (one boolean per cell, flat) and how many they are."""

    cells: np.ndarray
    count: int


class Reach:
    """``reachable(...)``: is a goal reachable from a point in ``base`` plus one
    entity's mask (module doc of :mod:`snamo.grid.kernels.reach`)?"""

    def __init__(self, frame: GridFrame) -> None:
        self.frame = frame
        self._seen = np.zeros(frame.size, dtype=np.int32)
        self._queue = np.empty(frame.size, dtype=np.int64)
        #: The closed sets of :class:`Releases` (a stamp each, as ``_seen``'s).
        self._kseen = np.zeros(frame.size, dtype=np.int32)
        self._kstamp = 0
        self._stamp = 0
        #: The empty region (no cell), for a test without one.
        self._none = np.zeros(frame.size, dtype=np.bool_)
        #: Cells visited by every test and flood so far (the work they did).
        self.visited = 0

    def component(self, occ: np.ndarray, cell: tuple[int, int]) -> Region:
        """The cells joined to ``cell`` in ``occ`` (int16 counts, C-contiguous, the
        frame's shape; blocked where non-zero) by the moves of :meth:`reachable`: none
        when ``cell`` is blocked."""
        out = np.zeros(self.frame.size, dtype=np.bool_)
        n = int(flood_kernel(occ, int(cell[0]), int(cell[1]), out, self._queue))
        self.visited += n
        return Region(out, n)

    def reachable(
        self,
        base: np.ndarray,
        mask: EntityMask,
        point: tuple[float, float],
        goal: tuple[float, float],
        target: tuple[int, int],
        region: Region | None = None,
    ) -> bool:
        """Does a grid path join ``point``'s attached cell to the cell ``target``, to
        ``goal``'s attached cell (the target when the goal attaches nowhere) or to a free
        cell of ``region`` (:meth:`component`), in ``base``
        (int16 counts, C-contiguous, the frame's shape) with ``mask`` added?"""
        return self._flood(base, mask, point, goal, target, region)[0]

    def _flood(
        self,
        base: np.ndarray,
        mask: EntityMask,
        point: tuple[float, float],
        goal: tuple[float, float],
        target: tuple[int, int],
        region: Region | None,
    ) -> tuple[bool, int]:
        """:meth:`reachable`, and the cells its flood popped (the queue's first ones)."""
        self._next_stamp()
        f = self.frame
        cells, count = (self._none, 0) if region is None else (region.cells, region.count)
        ok, n = reach_kernel(
            base, mask.mask, int(mask.ix0), int(mask.iy0), f.xmin, f.ymin, f.resolution,
            float(point[0]), float(point[1]), float(goal[0]), float(goal[1]),
            int(target[0]), int(target[1]), cells, count, RING2, self._seen,
            np.int32(self._stamp), self._queue,
        )  # fmt: skip
        self.visited += int(n)
        return bool(ok), int(n)

    def _next_stamp(self) -> None:
        if self._stamp >= STAMP_LIMIT:
            self._seen[:] = 0
            self._stamp = 0
        self._stamp += 1

    def _next_kstamp(self) -> int:
        if self._kstamp >= STAMP_LIMIT:
            self._kseen[:] = 0
            self._kstamp = 0
        self._kstamp += 1
        return self._kstamp


class Releases:
    """The release tests of one manipulation search: :meth:`Reach.reachable`'s answers
    for one ``base``, goal, target and region and many masks of the moved entity
    (:meth:`test`), a no proved from an earlier one where it can be.

    After a no, the cells the flood popped (the point's component) are a closed set
    with no goal; at the next test, :func:`~snamo.grid.kernels.reach.closed_kernel`
    scans that set's cells next to the ones the earlier mask covered and floods only
    from what the change opened: when that flood meets no goal and the point is in
    the set or the flood, the answer is no (the work counted: the scan and the flood).
    Else, or at the first test, the plain flood of :meth:`Reach.reachable` answers. The
    same answers as :meth:`Reach.reachable` (a cut kept by the held obstacle costs its
    few cells, not the robot's side); ``region`` is a component of a grid that blocks
    at least what ``base`` blocks, or None (:meth:`Reach.reachable`)."""

    def __init__(
        self,
        reach: Reach,
        base: np.ndarray,
        goal: tuple[float, float],
        target: tuple[int, int],
        region: Region | None = None,
    ) -> None:
        self.reach = reach
        self.base = base
        self.goal = goal
        self.target = target
        self.region = region
        #: The closed set's stamp in ``reach._kseen`` and the mask it is closed with.
        self._kstamp = -1
        self._prev: EntityMask | None = None
        #: Tests answered by the proof, and by the flood.
        self.proved = 0
        self.flooded = 0

    def test(self, mask: EntityMask, point: tuple[float, float]) -> bool:
        """Does a grid path join ``point``'s attached cell to a goal with ``mask`` added
        (:meth:`Reach.reachable` with this search's base, goal, target and region)?"""
        r, region = self.reach, self.region
        prev = self._prev
        if prev is not None and r._kstamp == self._kstamp:  # the set is still marked
            r._next_stamp()
            f = r.frame
            cells, count = (r._none, 0) if region is None else (region.cells, region.count)
            code, n = closed_kernel(
                self.base, mask.mask, int(mask.ix0), int(mask.iy0), prev.mask,
                int(prev.ix0), int(prev.iy0), f.xmin, f.ymin, f.resolution,
                float(point[0]), float(point[1]), float(self.goal[0]), float(self.goal[1]),
                int(self.target[0]), int(self.target[1]), cells, count, RING2, r._kseen,
                np.int32(self._kstamp), r._seen, np.int32(r._stamp), r._queue,
            )  # fmt: skip
            r.visited += int(n)
            if code == 2:  # no goal or no start: a no, but K is not closed with ``mask``
                self.proved += 1
                return False
            if code == 0:
                self.proved += 1
                self._prev = mask
                return False
        self.flooded += 1
        ok, n = r._flood(self.base, mask, point, self.goal, self.target, region)
        if not ok and n > 0:  # the point's component: closed, no goal in it
            self._kstamp = r._next_kstamp()
            r._kseen[r._queue[:n]] = self._kstamp
            self._prev = mask
        return ok
