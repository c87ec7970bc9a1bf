"""Grid search on the occupancy grid: A*, multi-goal A* and cost fields.

The planner runs thousands of searches per plan on one grid that changes a
little between them (notes §3-§6), so :class:`GridSearch` allocates every
grid-sized buffer once per :class:`~snamo.grid.frame.GridFrame` (9 bytes per
cell, plus heap slots that grow with the largest open list) and the numba
kernels (:mod:`snamo.grid.kernels.search`) reuse them, telling current entries from
stale ones by a per-search stamp instead of clearing.

Moves (notes §8): 8-connected, cost 1 orthogonal and sqrt(2) diagonal (in cells;
reported in metres, i.e. times the resolution), no corner cutting (a diagonal
move needs both orthogonally adjacent cells free). A cell is blocked iff
``occ[iy, ix] != 0``. A blocked start or goal has no path (the authors' A*
treated a blocked goal as free: a bug, notes §8).

Deadlines. Every search takes an optional ``deadline`` (absolute, on
:attr:`GridSearch.clock`, by default :func:`time.perf_counter`; or
:attr:`GridSearch.deadline` for every search). The kernel then runs in slices of
bounded work (:attr:`GridSearch.slice_s` seconds of expansions at the measured
rate, and never more than the time left) and the clock is read between slices,
so a search overshoots its deadline by at most about one slice whatever the
grid size. A search that runs out of time returns a *timed-out* result, never a
wrong one: a :class:`GridPath` with ``timed_out`` set (and no path), or a cost
field that is inf everywhere (a read-only view: nothing reachable, so every bound
derived from it prunes everything), and :attr:`GridSearch.timed_out` is set.

Memory. Cost fields are float32 by default (4 bytes per cell; each value rounded
*down* from the exact float64 cost, so a field is still a lower bound of the true
costs and an admissible A* heuristic); :meth:`GridSearch.costs_to` gives the costs
to a few cells with no grid-sized output, and :class:`WindowMin` a field's 5x5
minimum on demand, with no second field.
"""

from __future__ import annotations

import math
import operator
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from snamo.grid.frame import GridFrame
from snamo.grid.kernels import bounds, proxemics
from snamo.grid.kernels import search as kernels

#: Stamps are reset (``state`` cleared once) before ``8 * stamp + 7`` leaves int32.
STAMP_LIMIT = 2**28 - 2
#: Default dtype of cost fields.
FIELD_DTYPE = np.float32
#: Default work per slice of a search with a deadline (seconds, at the measured rate).
SLICE_S = 0.002
#: Cells filled per step when a cost field's output is initialised to inf.
FILL_CHUNK = 1 << 18
#: Initial heap slots (they double when a search needs more, up to the grid's size).
HEAP_MIN = 4096
#: No work cap (a search without a deadline runs in one kernel call).
UNLIMITED = 2**62

Clock = Callable[[], float]

_NO_FIELD = np.empty(0, np.float32)
_NO_OUT = np.empty(0, np.float32)
_NO_TARGETS = np.empty(0, np.int64)
_NO_COST = np.empty(0, np.float64)


class ExpansionRate:
    """Running estimate of the kernels' expansions per second (``time.perf_counter``).

    Updated by every kernel call of at least :attr:`MIN_SAMPLE` expansions: it drops
    at once to a slower measurement and rises by 30 % of the gap, so that slices are
    sized for the slow end (a larger grid misses the cache more, another process may
    share the core).
    """

    MIN_SAMPLE = 4096

    def __init__(self, initial: float = 2.0e6) -> None:
        self.value = float(initial)
        self.samples = 0

    def update(self, expansions: int, seconds: float) -> None:
        if expansions < self.MIN_SAMPLE or seconds <= 0.0:
            return
        m = expansions / seconds
        self.value = min(m, 0.7 * self.value + 0.3 * m)
        self.samples += 1


#: The process-wide estimate (used by every :class:`GridSearch` with no fixed rate).
RATE = ExpansionRate()


@dataclass(frozen=True, slots=True)
class GridPath:
    """A grid path: ``cells`` ``(k, 2)`` int32 ``(ix, iy)`` from start to goal inclusive."""

    cost: float  # metres (cells * resolution); math.inf if no path
    cells: np.ndarray  # (k, 2) int32; (0, 2) if no path
    goal_index: int = -1  # astar_multi: index into its goals array of the goal reached
    #: The search ran out of time (so ``cost`` is inf but a path may exist).
    timed_out: bool = False

    @property
    def found(self) -> bool:
        return math.isfinite(self.cost)


def _no_path(timed_out: bool = False) -> GridPath:
    return GridPath(math.inf, np.empty((0, 2), np.int32), -1, timed_out)


def inf_field(shape: tuple[int, int], dtype: Any = FIELD_DTYPE) -> np.ndarray:
    """A read-only field that is inf everywhere, without allocating it (a broadcast view)."""
    return np.broadcast_to(np.array(np.inf, dtype=dtype), shape)


def as_field32(field: np.ndarray) -> np.ndarray:
    """A float32 copy of a cost field, each value rounded down (still a lower bound)."""
    a = np.asarray(field, dtype=np.float64)
    out = a.astype(np.float32)
    up = out > a
    if up.any():
        out[up] = (a[up] * kernels._F32_DOWN).astype(np.float32)
    return out


def window_min(field: np.ndarray, ix: Any, iy: Any, radius: int = 2) -> Any:
    """Minimum of ``field`` over the cells within ``radius`` (Chebyshev) of ``(ix, iy)``.

    ``ix``, ``iy``: ints (gives a float) or integer arrays (gives a float array). Equals
    ``minimum_filter(field, size=2 * radius + 1, mode="nearest")`` at those cells, in
    O(radius**2) per cell and without a grid-sized array.
    """
    scalar = np.ndim(ix) == 0 and np.ndim(iy) == 0
    bx, by = np.broadcast_arrays(np.asarray(ix), np.asarray(iy))
    const = bounds.constant_value(field)
    if const is not None:  # a timed-out search's inf field: no kernel, no copy
        return const if scalar else np.full(bx.shape, const, dtype=field.dtype)
    x = np.ascontiguousarray(bx.ravel(), dtype=np.int64)
    y = np.ascontiguousarray(by.ravel(), dtype=np.int64)
    out = np.empty(x.shape[0], dtype=np.float64)
    k = bounds.kernel_field(field)
    bounds.window_min_kernel(k, x, y, int(radius), out)  # one numba loop
    return float(out[0]) if scalar else out.astype(field.dtype).reshape(bx.shape)


class WindowMin:
    """A lazy ``minimum_filter(field, size=2 * radius + 1, mode="nearest")``.

    Indexed like the array it stands for (``lower[iy, ix]``, ints or integer arrays),
    each value computed on demand by :func:`window_min`: no grid-sized array, and no
    O(grid) pass when the field is made.
    """

    __slots__ = ("_const", "_kernel_field", "field", "radius")

    def __init__(self, field: np.ndarray, radius: int = 2) -> None:
        self.field = field
        self.radius = int(radius)
        self._const = bounds.constant_value(field)
        self._kernel_field = field if self._const is not None else bounds.kernel_field(field)

    @property
    def shape(self) -> tuple[int, ...]:
        return self.field.shape

    def __getitem__(self, index: tuple[Any, Any]) -> Any:
        iy, ix = index
        if type(ix) is int and type(iy) is int:  # one cell: no arrays built
            if self._const is not None:
                return self._const
            return float(bounds.window_min_at(self._kernel_field, ix, iy, self.radius))
        return window_min(self._kernel_field, ix, iy, self.radius)


class GridSearch:
    """Reusable search buffers and wrappers for one grid frame (not thread-safe).

    Allocates 9 bytes per cell once (1.4 MB for 400 x 400; the pages are only used
    once a search reaches them) and heap slots (20 bytes each) that grow to the
    largest open list seen; each search then only allocates its result.

    ``clock``: the clock of deadlines (injectable, e.g. a fake clock in tests).
    """

    def __init__(self, frame: GridFrame, clock: Clock = time.perf_counter) -> None:
        self.frame = frame
        self._shape = frame.shape
        n = frame.size
        self._state = np.zeros(n, np.int32)
        self._pos = np.zeros(n, np.int32)
        self._parent = np.zeros(n, np.int8)
        cap = min(n, HEAP_MIN) + kernels.HEAP_MARGIN
        self._heap = np.zeros(cap, np.int32)
        self._hf = np.zeros(cap, np.float64)
        self._hg = np.zeros(cap, np.float64)
        self._goal1 = np.empty((1, 2), np.int64)
        self._stamp = 0
        self._deadline: float | None = None
        #: Clock of the deadlines.
        self.clock: Clock = clock
        #: A search has run out of time since :attr:`deadline` was last set.
        self.timed_out = False
        #: Work per slice of a search with a deadline, in seconds at the expansion rate.
        self.slice_s = SLICE_S
        #: Fixed expansions per second of :attr:`clock` (None: measured, :data:`RATE`).
        self.expansions_per_s: float | None = None
        #: Number of searches run so far (astar, astar_multi and cost_field).
        self.calls = 0
        #: Total number of cells expanded by those searches.
        self.expansions = 0
        #: Number of searches that ran out of time.
        self.timeouts = 0
        #: Number of kernel calls (a search with a deadline makes one per slice).
        self.slices = 0
        #: Stop every search once :attr:`expansions` reaches this count (a work budget
        #: that does not depend on the machine, as a deadline does); None: no limit.
        #: A search stopped so is timed out, exactly as by a deadline.
        self.expansion_limit: int | None = None
        #: Buffers of :meth:`astar_cost` (allocated on its first use).
        self._px_g: np.ndarray | None = None
        self._px_parent = self._px_state = self._px_hk = self._px_hc = _NO_TARGETS
        self._px_stamp = 0

    @property
    def nbytes(self) -> int:
        """Bytes held by the search buffers."""
        bufs = (self._state, self._pos, self._parent, self._heap, self._hf, self._hg)
        return sum(b.nbytes for b in bufs)

    # -- deadline -------------------------------------------------------------------------
    @property
    def deadline(self) -> float | None:
        """Deadline (on :attr:`clock`) of searches not given one; None = no limit.

        Setting it (even to the same value) clears :attr:`timed_out`.
        """
        return self._deadline

    @deadline.setter
    def deadline(self, value: float | None) -> None:
        self._deadline = None if value is None else float(value)
        self.timed_out = False

    def _timeout(self) -> None:
        self.timed_out = True
        self.timeouts += 1

    def _slice(self, deadline: float) -> int:
        """Expansions allowed before the clock is read again; 0 if the time is up."""
        remaining = deadline - self.clock()
        if remaining <= 0.0:
            return 0
        rate = self.expansions_per_s if self.expansions_per_s is not None else RATE.value
        return max(1, int(rate * min(self.slice_s, remaining)))

    def _grow(self) -> None:
        cap = self._heap.shape[0]
        new = min(2 * cap, self.frame.size + kernels.HEAP_MARGIN)
        for name in ("_heap", "_hf", "_hg"):
            old = getattr(self, name)
            buf = np.zeros(new, old.dtype)
            buf[:cap] = old
            setattr(self, name, buf)

    def _drive(
        self, step: Callable[[int, int], tuple[Any, ...]], deadline: float | None
    ) -> tuple[Any, ...] | None:
        """Run ``step(size, max_exp)`` (a kernel call) until it is DONE, in slices.

        Returns the kernel's last result, or None if the deadline passed first.
        """
        if deadline is None:
            deadline = self._deadline
        size, budget = 0, 0
        while True:
            if deadline is None:
                budget = UNLIMITED
            elif budget <= 0:
                budget = self._slice(deadline)
                if budget <= 0:
                    self._timeout()
                    return None
            if self.expansion_limit is not None:
                left = self.expansion_limit - self.expansions
                if left <= 0:
                    self._timeout()
                    return None
                budget = min(budget, left)
            t = time.perf_counter()
            r = step(size, budget)
            dt = time.perf_counter() - t
            status, size, exp = r[0], r[1], r[2]
            self.slices += 1
            self.expansions += exp
            budget -= exp
            if self.expansions_per_s is None:
                RATE.update(exp, dt)
            if status == kernels.DONE:
                return r
            if status == kernels.FULL:
                self._grow()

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

    def _check_field(self, heuristic: np.ndarray) -> np.ndarray:
        """A heuristic field as a flat contiguous float32 array (metres)."""
        if heuristic.shape != self._shape or heuristic.dtype.kind != "f":
            raise ValueError(f"heuristic must be a float {self._shape} field (metres)")
        if heuristic.dtype != np.float32:
            heuristic = as_field32(heuristic)  # slow path: one grid-sized copy
        return np.ascontiguousarray(heuristic).reshape(-1)

    def _next_stamp(self) -> int:
        self._stamp += 1
        if self._stamp >= STAMP_LIMIT:
            self._state.fill(0)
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
        heuristic: np.ndarray | None,
        deadline: float | None,
        max_cost: float = math.inf,
    ) -> GridPath:
        if heuristic is None:
            hfield, hscale = _NO_FIELD, 1.0
        else:
            hfield, hscale = self._check_field(heuristic), 1.0 / self.frame.resolution
        stamp = self._next_stamp()
        self.calls += 1
        # a hair above max_cost, in cells (the kernel's keys)
        limit = max_cost / self.frame.resolution * (1.0 + 1e-12) + 1e-9

        def step(size: int, max_exp: int) -> tuple[Any, ...]:
            return kernels.astar_kernel(
                occ, sx, sy, goals, self._state, self._pos, self._parent, self._heap,
                self._hf, self._hg, stamp, hfield, hscale, size, max_exp, limit,
            )  # fmt: skip

        r = self._drive(step, deadline)
        if r is None:
            return _no_path(timed_out=True)
        _, _, _, cost, j, cells = r
        if j < 0:
            return GridPath(math.inf, cells, -1)
        return GridPath(cost * self.frame.resolution, cells, j if multi else -1)

    def astar(
        self,
        occ: np.ndarray,
        start: tuple[int, int],
        goal: tuple[int, int],
        heuristic: np.ndarray | None = None,
        *,
        deadline: float | None = None,
        max_cost: float = math.inf,
    ) -> GridPath:
        """Shortest path from ``start`` to ``goal`` (cells ``(ix, iy)``), or none when it
        would cost more than ``max_cost`` metres (then only the cells within it are
        searched).

        The heuristic is octile, or ``heuristic``: a float ``(ny, nx)`` field of
        lower bounds of the cost to ``goal`` in metres (inf = unreachable), which
        must be consistent — typically :meth:`cost_field` from ``goal`` in a grid
        with the same or fewer blocked cells (the planner's "obstacle removed" grid).
        A float32 field is used as is (a float64 one is first rounded down to a
        float32 copy); its float32 rounding may make the path's cost exceed the
        optimum by a few float32 ulps of the field's values (in practice never).
        ``deadline``: see the module doc (default :attr:`deadline`).
        Raises ValueError for an out-of-grid start or goal or a wrongly shaped ``occ``.
        ``goal_index`` of the result is -1.
        """
        occ = self._check_occ(occ)
        sx, sy = self._check_cell(start, "start")
        gx, gy = self._check_cell(goal, "goal")
        g1 = self._goal1
        g1[0, 0] = gx
        g1[0, 1] = gy
        return self._run(occ, sx, sy, g1, False, heuristic, deadline, max_cost)

    def astar_multi(
        self,
        occ: np.ndarray,
        start: tuple[int, int],
        goals: np.ndarray,
        *,
        deadline: float | None = None,
    ) -> GridPath:
        """Shortest path from ``start`` to the nearest (by path cost) free cell of ``goals``.

        ``goals`` is a ``(k, 2)`` integer array of ``(ix, iy)``; blocked goals are
        ignored, out-of-grid ones raise ValueError. One search: the heuristic is the
        min of the octile distances to the goals when at most
        :data:`~snamo.grid.kernels.search.EXACT_GOALS_MAX` are listed, else the octile
        distance to the free goals' bounding box (both consistent, so the cost is
        exactly the min over single searches). ``goal_index`` is the index in
        ``goals`` of the goal reached (the first index among duplicates); which of
        several goals at exactly equal cost is reached is deterministic but
        unspecified. ``deadline``: see the module doc.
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
        return self._run(occ, sx, sy, g, True, None, deadline)

    def cost_field(
        self,
        occ: np.ndarray,
        start: tuple[int, int],
        max_cost: float = math.inf,
        *,
        deadline: float | None = None,
        dtype: Any = FIELD_DTYPE,
    ) -> np.ndarray:
        """Path cost (metres) from ``start`` to every cell: ``(ny, nx)`` of ``dtype``.

        inf where unreachable, blocked, or costing more than ``max_cost``; all inf
        if ``start`` is blocked. float32 (the default) rounds each cost down; float64
        is exact. Allocates its output. If the ``deadline`` (see the module doc)
        passes first: :func:`inf_field` (read-only) and :attr:`timed_out` is set.
        """
        occ = self._check_occ(occ)
        sx, sy = self._check_cell(start, "start")
        dtype = np.dtype(dtype)
        if dtype not in (np.float32, np.float64):
            raise ValueError(f"a cost field is float32 or float64, not {dtype}")
        if deadline is None:
            deadline = self._deadline
        self.calls += 1
        n = self.frame.size
        out = np.empty(n, dtype)
        for i in range(0, n, FILL_CHUNK):
            if deadline is not None and self.clock() > deadline:
                self._timeout()
                return inf_field(self._shape, dtype)
            out[i : i + FILL_CHUNK] = np.inf
        if self._dijkstra(occ, sx, sy, float(max_cost), out, _NO_TARGETS, _NO_COST, deadline):
            return out.reshape(self._shape)
        return inf_field(self._shape, dtype)

    def costs_to(
        self,
        occ: np.ndarray,
        start: tuple[int, int],
        cells: np.ndarray,
        max_cost: float = math.inf,
        *,
        deadline: float | None = None,
    ) -> np.ndarray:
        """Path costs (metres, float64 ``(k,)``) from ``start`` to each of ``cells``.

        ``cells``: a ``(k, 2)`` integer array of ``(ix, iy)`` (out-of-grid ones raise
        ValueError). Equal to ``cost_field(occ, start, max_cost, dtype=np.float64)`` at
        those cells (inf: blocked, unreachable or above ``max_cost``), from one Dijkstra
        that stops once every one of them is reached, with no grid-sized output. If
        the deadline passes first: all inf, and :attr:`timed_out` is set.
        """
        occ = self._check_occ(occ)
        sx, sy = self._check_cell(start, "start")
        c = np.asarray(cells)
        if c.size and c.dtype.kind not in "iu":
            raise TypeError(f"cells must be integer cells, got dtype {c.dtype}")
        c = c.astype(np.int64) if c.size else np.empty((0, 2), np.int64)
        if c.ndim != 2 or c.shape[1] != 2:
            raise ValueError(f"cells must be a (k, 2) array of (ix, iy), got shape {c.shape}")
        nx, ny = self.frame.nx, self.frame.ny
        if ((c < 0) | (c >= (nx, ny))).any():
            raise ValueError(f"a cell is outside the {nx}x{ny} grid")
        self.calls += 1
        costs = np.full(c.shape[0], np.inf)
        if c.shape[0] == 0:
            return costs
        flat, inverse = np.unique(c[:, 1] * nx + c[:, 0], return_inverse=True)
        tcost = np.full(flat.shape[0], np.inf)
        if self._dijkstra(occ, sx, sy, float(max_cost), _NO_OUT, flat, tcost, deadline):
            costs = tcost[inverse.reshape(-1)]
        return costs

    def _dijkstra(
        self,
        occ: np.ndarray,
        sx: int,
        sy: int,
        max_cost: float,
        out: np.ndarray,
        targets: np.ndarray,
        tcost: np.ndarray,
        deadline: float | None,
    ) -> bool:
        """One Dijkstra (see :func:`~snamo.grid.kernels.search.dijkstra_kernel`); False if it
        ran out of time."""
        stamp = self._next_stamp()
        res = self.frame.resolution
        remaining = 0

        def step(size: int, max_exp: int) -> tuple[Any, ...]:
            nonlocal remaining
            r = kernels.dijkstra_kernel(
                occ, sx, sy, max_cost, res, out, targets, tcost, remaining, self._state,
                self._pos, self._parent, self._heap, self._hf, self._hg, stamp, size, max_exp,
            )  # fmt: skip
            remaining = r[3]
            return r

        return self._drive(step, deadline) is not None

    def astar_cost(
        self,
        occ: np.ndarray,
        cost: np.ndarray,
        start: tuple[int, int],
        goal: tuple[int, int],
    ) -> GridPath:
        """Cheapest path from ``start`` to ``goal`` when a move also pays the per-cell
        ``cost`` layer (float32 ``(ny, nx)``, >= 0; people's personal space,
        :mod:`snamo.grid.kernels.proxemics`): a move costs its length times
        ``1 + (cost[a] + cost[b]) / 2``. ``cost`` is the path's total in metres.

        Its buffers (17 bytes per cell and a heap) are allocated on first use. It counts
        in :attr:`calls` and :attr:`expansions` and stops at :attr:`expansion_limit`
        (timed out, as every search); it is not sliced by a deadline (one search of a
        grid, run after the planner's own searches).
        """
        occ = self._check_occ(occ)
        sx, sy = self._check_cell(start, "start")
        gx, gy = self._check_cell(goal, "goal")
        if cost.shape != self._shape or cost.dtype != np.float32:
            raise ValueError(f"cost must be a float32 {self._shape} layer")
        cost = np.ascontiguousarray(cost)
        n = self.frame.size
        if self._px_g is None:
            self._px_g = np.zeros(n, np.float64)
            self._px_parent = np.zeros(n, np.int32)
            self._px_state = np.zeros(n, np.int32)
            self._px_stamp = 0
            cap = min(8 * n, HEAP_MIN) + 16
            self._px_hk = np.zeros(cap, np.float64)
            self._px_hc = np.zeros(cap, np.int64)
        self.calls += 1
        while True:
            self._px_stamp += 1
            if self._px_stamp >= 2**30 - 2:
                self._px_state.fill(0)
                self._px_stamp = 1
            budget = UNLIMITED
            if self.expansion_limit is not None:
                budget = self.expansion_limit - self.expansions
                if budget <= 0:
                    self._timeout()
                    return _no_path(timed_out=True)
            status, c, exp, cells = proxemics.astar_cost_kernel(
                occ, cost, sx, sy, gx, gy, self._px_g, self._px_parent, self._px_state,
                self._px_stamp, self._px_hk, self._px_hc, budget,
            )  # fmt: skip
            self.expansions += exp
            self.slices += 1
            if status == proxemics.PX_FULL:
                cap = min(2 * self._px_hk.shape[0], 8 * n + 16)
                self._px_hk = np.zeros(cap, np.float64)
                self._px_hc = np.zeros(cap, np.int64)
                continue
            if status == proxemics.PX_PAUSED:
                self._timeout()
                return _no_path(timed_out=True)
            if not math.isfinite(c):
                return _no_path()
            return GridPath(c * self.frame.resolution, cells, -1)

    def points(self, path: GridPath) -> np.ndarray:
        """World coordinates ``(k, 2)`` float64 of the centres of the path's cells."""
        return self.frame.cells_to_world(path.cells)
