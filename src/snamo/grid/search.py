"""Grid search on the occupancy grid: A*, multi-goal A* and cost fields.

The planner runs thousands of searches per plan on one grid that changes a
little between them (notes §3-§6), so :class:`GridSearch` allocates every
grid-sized buffer once per :class:`~snamo.grid.frame.GridFrame` and the numba
kernels (:mod:`snamo.grid.kernels`) reuse them, telling current entries from
stale ones by a per-search stamp instead of clearing.

Moves (notes §8): 8-connected, cost 1 orthogonal and sqrt(2) diagonal (in cells;
reported in metres, i.e. times the resolution), no corner cutting (a diagonal
move needs both orthogonally adjacent cells free). A cell is blocked iff
``occ[iy, ix] != 0``. A blocked start or goal has no path (the authors' A*
treated a blocked goal as free: a bug, notes §8).
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass

import numpy as np

from snamo.grid import kernels
from snamo.grid.frame import GridFrame

#: Stamps are reset (buffers cleared once) before ``2 * stamp + 1`` leaves int32.
STAMP_LIMIT = 2**30 - 2


_NO_FIELD = np.empty(0)


@dataclass(frozen=True, slots=True)
class GridPath:
    """A grid path: ``cells`` ``(k, 2)`` int32 ``(ix, iy)`` from start to goal inclusive."""

    cost: float  # metres (cells * resolution); math.inf if no path
    cells: np.ndarray  # (k, 2) int32; (0, 2) if no path
    goal_index: int = -1  # astar_multi: index into its goals array of the goal reached

    @property
    def found(self) -> bool:
        return math.isfinite(self.cost)


def _no_path() -> GridPath:
    return GridPath(math.inf, np.empty((0, 2), np.int32), -1)


class GridSearch:
    """Reusable search buffers and wrappers for one grid frame (not thread-safe).

    Allocates 48 bytes per cell once (7.7 MB for 400 x 400); each search then only
    allocates its result.
    """

    def __init__(self, frame: GridFrame) -> None:
        self.frame = frame
        self._shape = frame.shape
        n = frame.size
        self._fbuf = np.zeros((kernels.N_FBUF, n), np.float64)
        self._ibuf = np.zeros((kernels.N_IBUF, n), np.int32)
        self._goal1 = np.empty((1, 2), np.int64)
        self._stamp = 0
        #: Number of searches run so far (astar, astar_multi and cost_field).
        self.calls = 0
        #: Total number of cells expanded by those searches.
        self.expansions = 0

    # -- input checks -------------------------------------------------------------------
    def _check_occ(self, occ: np.ndarray) -> np.ndarray:
        """The occupancy array as C-contiguous int16; no copy when it already is."""
        if type(occ) is not np.ndarray:
            occ = np.asarray(occ)
        if occ.shape != self._shape:
            raise ValueError(f"occupancy shape {occ.shape} does not match the grid {self._shape}")
        if occ.dtype != np.int16:
            if occ.dtype.kind not in "biuf":
                raise ValueError(f"occupancy dtype {occ.dtype} is not numeric or boolean")
            occ = (occ != 0).astype(np.int16)  # not a cast: 65536 must stay blocked
        elif not occ.flags.c_contiguous:
            occ = np.ascontiguousarray(occ)
        return occ

    def _check_cell(self, cell: tuple[int, int], what: str) -> tuple[int, int]:
        ix, iy = cell
        ix = operator.index(ix)
        iy = operator.index(iy)
        if not (0 <= ix < self.frame.nx and 0 <= iy < self.frame.ny):
            raise ValueError(
                f"{what} cell {(ix, iy)} is outside the {self.frame.nx}x{self.frame.ny} grid"
            )
        return ix, iy

    def _next_stamp(self) -> int:
        self._stamp += 1
        if self._stamp >= STAMP_LIMIT:
            self._ibuf[kernels.I_STATE].fill(0)
            self._ibuf[kernels.I_GOAL_STAMP].fill(0)
            self._stamp = 1
        return self._stamp

    # -- searches -----------------------------------------------------------------------
    def _run(
        self,
        occ: np.ndarray,
        sx: int,
        sy: int,
        goals: np.ndarray,
        multi: bool,
        heuristic: np.ndarray | None = None,
    ) -> GridPath:
        if heuristic is None:
            hfield, hscale = _NO_FIELD, 1.0
        else:
            if heuristic.shape != self._shape or heuristic.dtype != np.float64:
                raise ValueError(f"heuristic must be a float64 {self._shape} field (metres)")
            hfield, hscale = heuristic.reshape(-1), 1.0 / self.frame.resolution
        cost, j, cells, exp = kernels.astar_kernel(
            occ, sx, sy, goals, self._fbuf, self._ibuf, self._next_stamp(), hfield, hscale
        )
        self.calls += 1
        self.expansions += exp
        if j < 0:
            return GridPath(math.inf, cells, -1)
        return GridPath(cost * self.frame.resolution, cells, j if multi else -1)

    def astar(
        self,
        occ: np.ndarray,
        start: tuple[int, int],
        goal: tuple[int, int],
        heuristic: np.ndarray | None = None,
    ) -> GridPath:
        """Shortest path from ``start`` to ``goal`` (cells ``(ix, iy)``).

        The heuristic is octile, or ``heuristic``: a float64 ``(ny, nx)`` field of
        lower bounds of the cost to ``goal`` in metres (inf = unreachable), which
        must be consistent — typically :meth:`cost_field` from ``goal`` in a grid
        with the same or fewer blocked cells (the planner's "obstacle removed" grid).
        Raises ValueError for an out-of-grid start or goal or a wrongly shaped ``occ``.
        ``goal_index`` of the result is -1.
        """
        occ = self._check_occ(occ)
        sx, sy = self._check_cell(start, "start")
        gx, gy = self._check_cell(goal, "goal")
        g1 = self._goal1
        g1[0, 0] = gx
        g1[0, 1] = gy
        return self._run(occ, sx, sy, g1, False, heuristic)

    def astar_multi(self, occ: np.ndarray, start: tuple[int, int], goals: np.ndarray) -> GridPath:
        """Shortest path from ``start`` to the nearest (by path cost) free cell of ``goals``.

        ``goals`` is a ``(k, 2)`` integer array of ``(ix, iy)``; blocked goals are
        ignored, out-of-grid ones raise ValueError. One search: the heuristic is the
        min of the octile distances to the goals when at most
        :data:`~snamo.grid.kernels.EXACT_GOALS_MAX` are listed, else the octile
        distance to the free goals' bounding box (both consistent, so the cost is
        exactly the min over single searches). ``goal_index`` is the index in
        ``goals`` of the goal reached (the first index among duplicates); which of
        several goals at exactly equal cost is reached is deterministic but
        unspecified.
        """
        occ = self._check_occ(occ)
        sx, sy = self._check_cell(start, "start")
        g = np.asarray(goals)
        if g.size and g.dtype.kind not in "iu":
            raise TypeError(f"goals must be integer cells, got dtype {g.dtype}")
        g = np.ascontiguousarray(g, dtype=np.int64)
        if g.size == 0:
            self.calls += 1
            return _no_path()
        if g.ndim != 2 or g.shape[1] != 2:
            raise ValueError(f"goals must be a (k, 2) array of (ix, iy), got shape {g.shape}")
        gx = g[:, 0]
        gy = g[:, 1]
        if gx.min() < 0 or gy.min() < 0 or gx.max() >= self.frame.nx or gy.max() >= self.frame.ny:
            raise ValueError(f"a goal cell is outside the {self.frame.nx}x{self.frame.ny} grid")
        return self._run(occ, sx, sy, g, True)

    def cost_field(
        self, occ: np.ndarray, start: tuple[int, int], max_cost: float = math.inf
    ) -> np.ndarray:
        """Path cost (metres) from ``start`` to every cell: float64 ``(ny, nx)``.

        inf where unreachable, blocked, or costing more than ``max_cost``; all inf
        if ``start`` is blocked. Allocates its output.
        """
        occ = self._check_occ(occ)
        sx, sy = self._check_cell(start, "start")
        out = np.empty(self.frame.size)
        exp = kernels.dijkstra_kernel(
            occ,
            sx,
            sy,
            float(max_cost),
            self.frame.resolution,
            out,
            self._fbuf,
            self._ibuf,
            self._next_stamp(),
        )
        self.calls += 1
        self.expansions += exp
        return out.reshape(self._shape)

    def points(self, path: GridPath) -> np.ndarray:
        """World coordinates ``(k, 2)`` float64 of the centres of the path's cells."""
        return self.frame.cells_to_world(path.cells)
