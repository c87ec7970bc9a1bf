"""Reachability with one entity moved, for tests asked many times per plan (the
``stilman`` planner's release test): the buffers of :mod:`snamo.grid.kernels.reach`,
allocated once per grid frame."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from snamo.grid.frame import GridFrame
from snamo.grid.kernels.reach import RING2, flood_kernel, reach_kernel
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
        if self._stamp >= STAMP_LIMIT:
            self._seen[:] = 0
            self._stamp = 0
        self._stamp += 1
        f = self.frame
        cells, count = (self._none, 0) if region is None else (region.cells, region.count)
        ok, n = reach_kernel(
            base, mask.mask, int(mask.ix0), int(mask.iy0), f.xmin, f.ymin, f.resolution,
            float(point[0]), float(point[1]), float(goal[0]), float(goal[1]),
            int(target[0]), int(target[1]), cells, count, RING2, self._seen,
            np.int32(self._stamp), self._queue,
        )  # fmt: skip
        self.visited += int(n)
        return bool(ok)
