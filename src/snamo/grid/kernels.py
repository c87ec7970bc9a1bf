"""All numba kernels of snamo, in one module (numba's on-disk cache is per module).

Two families (notes §8 "Grids and geometry", §6 "Social movability evaluation"):

* Grid search: 8-connected A* (single and multi-goal) and Dijkstra over an
  ``int16`` occupancy array ``occ[iy, ix]`` (blocked iff ``!= 0``), step cost 1
  orthogonal and sqrt(2) diagonal, no corner cutting. The kernels never
  allocate grid-sized arrays: the caller (:class:`snamo.grid.search.GridSearch`)
  owns preallocated buffers, and a per-search *stamp* marks which entries are
  current, so nothing is cleared between searches. The open list is an indexed
  4-ary heap (decrease-key, so it never holds more than one entry per cell),
  ordered by ``(f asc, g desc, cell index asc)``: fully deterministic. Every
  search takes a *work cap* (expansions) and can stop early and be resumed
  from its buffers (the caller's deadline is enforced in bounded slices). With
  them, the cost field repair of incremental re-planning and the lower bounds
  of list E read from two cost fields (``action_bounds_kernel``).
* Polygon geometry and rasterisation: inflated polygon masks, point-polygon
  distances and the annular-sector containment test of the sensors.

Every ``@njit(cache=True)`` function is compiled lazily, at its first call (nothing
at import time). ``astar_kernel`` and ``dijkstra_kernel`` are called by
:class:`~snamo.grid.search.GridSearch`, which owns their buffers and checks their
inputs. The public geometry functions at the end are thin Python wrappers that coerce
their inputs to contiguous ``float64`` arrays (so each kernel is compiled for one type
signature only) and call the ``_underscored`` kernels. The two families never call
each other; they stay in one module all the same (a kernel calling a kernel of
another module can load a stale cached copy of it).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

SQRT2 = math.sqrt(2.0)
TWO_PI = 2.0 * math.pi

#: Multi-goal A* uses the heuristic ``min over the listed goals of the octile distance``
#: when at most this many goals are listed (blocked ones included: a min over more
#: goals is still admissible), and otherwise the octile distance to the bounding box
#: of the free goals. Both are consistent (a min of, or the distance to a convex set
#: under, the octile norm), so the first goal expanded is an optimal one.
EXACT_GOALS_MAX = 8

#: Tolerances of the sector test: a polygon touching a range circle or a boundary ray
#: of the cone (to within these) counts as inside.
DIST_TOL = 1e-9
ANGLE_TOL = 1e-9

# ----------------------------------------------------------------------------------------
# Indexed 4-ary heap in preallocated arrays (its operations are written out in _search)
# heap[i]  : cell index at heap slot i;  hf[i], hg[i]: its f and g keys
# pos[c]   : heap slot of cell c (valid while c is open in the current search)
# children of slot i: 4i+1 .. 4i+4; parent: (i-1) // 4
#
# Order: (f asc, g desc, cell asc), a strict total order on the open cells, so any exact
# priority queue pops them in the same sequence: the arity and the code change the speed,
# never a result. Keys stay float64: a cost is a + b sqrt(2) (integers a, b) summed in
# float64 along the path, and A* may be guided by a caller's float32 field; integer-scaled
# keys (a bucket or radix queue) would round them, which changes the winner among paths
# whose costs differ by less than the rounding and the float64 costs written to fields.
# ----------------------------------------------------------------------------------------


# ----------------------------------------------------------------------------------------
# Grid search
#
# Per-cell buffers, allocated once by the caller for an n-cell grid (cell c = iy * nx + ix),
# 9 bytes per cell:
#   state  int32 (n): 8 * stamp + flags is current (older values: unseen); flags are
#                     S_GOAL (bit 0: a goal of this search) plus S_OPEN or S_CLOSED
#   pos    int32 (n): heap slot of an open cell
#   parent int8 (n):  direction (index into the neighbour table) from the parent, -1
#                     at the root (A* only)
# Heap slots (any capacity >= 9; the kernel returns FULL before it could overflow, the
# caller grows them and resumes): heap int32 (cell), hf / hg float64 (f and g keys).
# The g of an open cell lives in its heap slot, the g of a closed one is final when it
# is closed (written to the cost field's output, or returned for the goal): no per-cell
# cost buffer. Nothing needs clearing between searches as long as each one uses a new
# stamp (the caller counts up and zeroes ``state`` when the count wraps).
#
# Status of a kernel call: DONE (finished: goal reached or none reachable), PAUSED
# (the work cap was reached: resume with the returned heap size), FULL (the heap slots
# may not hold the next expansion: grow them, then resume).
# ----------------------------------------------------------------------------------------

S_GOAL, S_OPEN, S_CLOSED = 1, 2, 4
DONE, PAUSED, FULL = 0, 1, 2
#: Heap slots needed beyond the current size before an expansion (it adds at most 7).
HEAP_MARGIN = 8

_H_NONE = 0  # Dijkstra
_H_EXACT = 1  # min over the (<= EXACT_GOALS_MAX) goals of the octile distance
_H_BOX = 2  # octile distance to the free goals' bounding box
_H_FIELD = 3  # a caller's lower-bound field (e.g. an exact cost-to-go in a freer grid)

# Neighbours: E, N, W, S, then NE, NW, SW, SE (a fixed order: deterministic ties).
_NDX = (1, 0, -1, 0, 1, -1, -1, 1)
_NDY = (0, 1, 0, -1, 1, 1, -1, -1)

#: float32 rounding: a value stored as float32 above its float64 original is replaced
#: by float32(v * (1 - 2**-22)), which is below it (so a float32 field of path costs is
#: a lower bound of the exact costs: an admissible heuristic, a sound pruning bound).
_F32_DOWN = 1.0 - 2.0**-22
#: A repaired field's costs are lowered by this factor (a few float32 ulps): its sums
#: run in another order than a fresh field's, whose values it must not exceed.
_REPAIR_DOWN = 1.0 - 2.0**-20
#: A cell whose cost stayed valid is only lowered by a repair for a real improvement,
#: below its cost by more than rounding (2**-19 of it: 0.1 mm at 50 m), not for the
#: rounding gap between two sums of equal-cost paths (lowering by that would ripple
#: through every cell behind it, equal-cost paths being everywhere on a grid).
_REPAIR_REAL = 1.0 - 2.0**-19


@njit(cache=True)
def _octile(dx: int, dy: int) -> float:
    """Octile distance for non-negative cell offsets."""
    if dx > dy:
        return (dx - dy) + SQRT2 * dy
    return (dy - dx) + SQRT2 * dx


@njit(cache=True)
def _heuristic(x, y, c, hmode, goals, k, bx0, by0, bx1, by1, hfield, hscale):
    """Consistent heuristic for cell ``(x, y)`` (flat index ``c``): octile (see
    :data:`EXACT_GOALS_MAX`), or ``hscale * hfield[c]`` for a caller's field."""
    if hmode == _H_NONE:
        return 0.0
    if hmode == _H_FIELD:
        return np.float64(hfield[c]) * hscale
    if hmode == _H_EXACT:
        # min over every listed goal, blocked ones included: a min over more goals is
        # smaller, so still admissible and consistent
        best = _octile(abs(goals[0, 0] - x), abs(goals[0, 1] - y))
        for j in range(1, k):
            h = _octile(abs(goals[j, 0] - x), abs(goals[j, 1] - y))
            if h < best:
                best = h
        return best
    return _octile(max(bx0 - x, 0, x - bx1), max(by0 - y, 0, y - by1))


@njit(cache=True)
def _seed(sx, sy, nx, hmode, goals, k, bx0, by0, bx1, by1, hfield, hscale, state, pos,
          parent, heap, hf, hg, stamp):  # fmt: skip
    """Open the start cell (keeping its goal mark); the heap size is then 1."""
    s = sy * nx + sx
    base = 8 * stamp
    st = state[s]
    state[s] = base + S_OPEN + (st & S_GOAL if st >= base else 0)
    parent[s] = -1
    heap[0] = s
    hf[0] = _heuristic(sx, sy, s, hmode, goals, k, bx0, by0, bx1, by1, hfield, hscale)
    hg[0] = 0.0
    pos[s] = 0


@njit(cache=True)
def _search(occ, hmode, goals, k, bx0, by0, bx1, by1, hfield, hscale, limit, state, pos,
            parent, heap, hf, hg, stamp, size, max_exp, out, res, max_cost, targets, tcost,
            remaining):  # fmt: skip
    """Best-first search core shared by A* and Dijkstra, from a heap of ``size`` entries.

    Returns ``(goal cell, its cost, expansions, heap size, status, remaining)``. Stops
    (DONE) at the first expanded cell marked as a goal, when the smallest key exceeds
    ``limit`` (cells) or when the heap is empty (goal cell -1); PAUSED after ``max_exp``
    expansions; FULL before an expansion that might overflow the heap slots. Expanded
    cells end closed; when ``out`` is not empty, each one's cost in metres
    (``g * res``) is written to it if it is ``<= max_cost``, rounded down to ``out``'s
    precision. Dijkstra (``_H_NONE``) does not stop at marked cells: they are the
    ``targets`` (sorted flat indices), whose costs (metres, if ``<= max_cost``) go to
    ``tcost``; it stops once the ``remaining`` ones are all expanded.

    The loop calls no function that takes an array (a numba call updates an atomic
    reference count twice per array argument: about a tenth of the A* time when the
    heap and the heuristic were helpers): the heap operations are written out in it,
    and the heuristic too (the same arithmetic as :func:`_heuristic`, so the same keys).
    """
    ny, nx = occ.shape
    o = occ.reshape(nx * ny)
    base = 8 * stamp
    is_open = base + S_OPEN
    is_closed = base + S_CLOSED
    cap = heap.shape[0]
    write = out.shape[0] > 0
    track = hmode != _H_NONE  # only A* reads parents (Dijkstra never touches them)
    offs = (1, nx, -1, -nx, nx + 1, nx - 1, -nx - 1, 1 - nx)
    inv_nx = 1.0 / nx
    # the first goal in locals: loads from an array are redone after every store
    g0x = goals[0, 0] if k > 0 else 0
    g0y = goals[0, 1] if k > 0 else 0
    expansions = 0
    while size > 0:
        if hf[0] > limit:
            break
        if expansions >= max_exp:
            return -1, np.inf, expansions, size, PAUSED, remaining
        if size + HEAP_MARGIN > cap:
            return -1, np.inf, expansions, size, FULL, remaining
        cur = heap[0]
        gc = hg[0]
        # -- pop: the hole goes down to a leaf, then the last entry goes up
        size -= 1
        if size > 0:
            i = 0
            while True:
                c = 4 * i + 1
                if c >= size:
                    break
                b = c
                fb = hf[c]
                gb = hg[c]
                for j in range(c + 1, min(c + 4, size)):
                    fj = hf[j]
                    gj = hg[j]
                    if fj < fb or (fj == fb and (gj > gb or (gj == gb and heap[j] < heap[b]))):
                        b = j
                        fb = fj
                        gb = gj
                m = heap[b]
                heap[i] = m
                hf[i] = fb
                hg[i] = gb
                pos[m] = i
                i = b
            n = heap[size]
            f = hf[size]
            g = hg[size]
            while i > 0:
                p = (i - 1) >> 2
                fp = hf[p]
                if f < fp or (f == fp and (g > hg[p] or (g == hg[p] and n < heap[p]))):
                    m = heap[p]
                    heap[i] = m
                    hf[i] = fp
                    hg[i] = hg[p]
                    pos[m] = i
                    i = p
                else:
                    break
            heap[i] = n
            hf[i] = f
            hg[i] = g
            pos[n] = i
        st = state[cur]
        state[cur] = st + (S_CLOSED - S_OPEN)
        expansions += 1
        if st & S_GOAL:
            if hmode != _H_NONE:
                return cur, gc, expansions, size, DONE, remaining
            v = gc * res
            if v <= max_cost:
                tcost[np.searchsorted(targets, cur)] = v
            remaining -= 1
            if remaining == 0:
                return -1, np.inf, expansions, size, DONE, 0
        if write:
            v = gc * res
            if v <= max_cost:
                out[cur] = v
                if out[cur] > v:
                    out[cur] = v * _F32_DOWN
        cy = int(cur * inv_nx)  # cur // nx without an integer division
        if cy * nx > cur:
            cy -= 1
        elif cy * nx + nx <= cur:
            cy += 1
        cx = cur - cy * nx
        fe = cx + 1 < nx and o[cur + 1] == 0
        fn = cy + 1 < ny and o[cur + nx] == 0
        fw = cx > 0 and o[cur - 1] == 0
        fs = cy > 0 and o[cur - nx] == 0
        # diagonals: no corner cutting, both orthogonal neighbours must be free
        ok = (
            fe,
            fn,
            fw,
            fs,
            fe and fn and o[cur + nx + 1] == 0,
            fw and fn and o[cur + nx - 1] == 0,
            fw and fs and o[cur - nx - 1] == 0,
            fe and fs and o[cur - nx + 1] == 0,
        )
        for d in range(8):
            if not ok[d]:
                continue
            nb = cur + offs[d]
            st = state[nb]
            if st >= is_closed:
                continue
            ng = gc + (1.0 if d < 4 else SQRT2)
            if ng > limit:
                continue
            if st >= is_open:
                i = pos[nb]
                if not ng < hg[i]:
                    continue
            # -- the heuristic (as _heuristic)
            x = cx + _NDX[d]
            y = cy + _NDY[d]
            if hmode == _H_NONE:
                h = 0.0
            elif hmode == _H_FIELD:
                h = np.float64(hfield[nb]) * hscale
            elif hmode == _H_EXACT:
                h = _octile(abs(g0x - x), abs(g0y - y))
                for j in range(1, k):
                    hj = _octile(abs(goals[j, 0] - x), abs(goals[j, 1] - y))
                    if hj < h:
                        h = hj
            else:
                h = _octile(max(bx0 - x, 0, x - bx1), max(by0 - y, 0, y - by1))
            if st < is_open:
                if h == np.inf:
                    continue  # the field proves the goal unreachable from there
                state[nb] = is_open + (st & S_GOAL if st >= base else 0)
                i = size
                size += 1
            if track:
                parent[nb] = d
            # -- decrease-key or push: up from slot i
            f = ng + h
            while i > 0:
                p = (i - 1) >> 2
                fp = hf[p]
                if f < fp or (f == fp and (ng > hg[p] or (ng == hg[p] and nb < heap[p]))):
                    m = heap[p]
                    heap[i] = m
                    hf[i] = fp
                    hg[i] = hg[p]
                    pos[m] = i
                    i = p
                else:
                    break
            heap[i] = nb
            hf[i] = f
            hg[i] = ng
            pos[nb] = i
    return -1, np.inf, expansions, size, DONE, remaining


@njit(cache=True)
def _trace_path(parent, goal_cell, nx):
    """Cells ``(k, 2)`` int32 of ``(ix, iy)`` from the search root to ``goal_cell``."""
    offs = (1, nx, -1, -nx, nx + 1, nx - 1, -nx - 1, 1 - nx)
    k = 1
    c = goal_cell
    while parent[c] >= 0:
        c -= offs[parent[c]]
        k += 1
    out = np.empty((k, 2), np.int32)
    c = goal_cell
    for i in range(k - 1, -1, -1):
        cy = c // nx
        out[i, 0] = c - cy * nx
        out[i, 1] = cy
        if i:
            c -= offs[parent[c]]
    return out


@njit(cache=True)
def astar_kernel(
    occ: np.ndarray,
    sx: int,
    sy: int,
    goals: np.ndarray,
    state: np.ndarray,
    pos: np.ndarray,
    parent: np.ndarray,
    heap: np.ndarray,
    hf: np.ndarray,
    hg: np.ndarray,
    stamp: int,
    hfield: np.ndarray,
    hscale: float,
    size: int,
    max_exp: int,
    limit: float,
) -> tuple[int, int, int, float, int, np.ndarray]:
    """A* from ``(sx, sy)`` to the nearest free cell among ``goals`` ((k, 2) int64 (ix, iy)).

    ``limit``: no path costing more (cells; inf for none): the search stops when the
    least key exceeds it (the heuristic being consistent, every path within it would
    have been found), so a hopeless search costs only the cells within the limit.

    ``hfield``: empty for the octile heuristic; else a flat float32 lower bound of the
    cost to the goals (``hscale * hfield`` in cells, inf = unreachable), which must be
    consistent, e.g. an exact cost-to-go computed in a grid with fewer blocked cells.

    ``occ``: C-contiguous ``(ny, nx)`` int16, blocked iff != 0. ``state`` ... ``hg``:
    the buffers described above; ``stamp`` > 0 and new for these buffers. ``size`` 0
    starts the search; a PAUSED or FULL search is resumed by calling again with the
    same arguments and the heap size it returned. At most ``max_exp`` expansions.

    Returns ``(status, heap size, expansions, cost in cells or inf, goal index or -1,
    cells (m, 2) int32 start..goal or (0, 2))``. Goals out of the grid or blocked are
    ignored; a goal listed twice reports its first index.
    """
    ny, nx = occ.shape
    none = np.empty((0, 2), np.int32)
    if size == 0 and occ[sy, sx] != 0:
        return DONE, 0, 0, np.inf, -1, none
    base = 8 * stamp
    k = goals.shape[0]
    nfree = 0
    bx0 = nx
    by0 = ny
    bx1 = -1
    by1 = -1
    for j in range(k):
        gx = goals[j, 0]
        gy = goals[j, 1]
        if gx < 0 or gx >= nx or gy < 0 or gy >= ny or occ[gy, gx] != 0:
            continue
        nfree += 1
        bx0 = min(bx0, gx)
        by0 = min(by0, gy)
        bx1 = max(bx1, gx)
        by1 = max(by1, gy)
        if size == 0:
            state[gy * nx + gx] = base + S_GOAL
    if nfree == 0:
        return DONE, 0, 0, np.inf, -1, none
    if hfield.shape[0] > 0:
        hmode = _H_FIELD
        if hfield[sy * nx + sx] == np.inf:
            return DONE, 0, 0, np.inf, -1, none
    else:
        hmode = _H_EXACT if k <= EXACT_GOALS_MAX else _H_BOX
    if size == 0:
        _seed(
            sx, sy, nx, hmode, goals, k, bx0, by0, bx1, by1, hfield, hscale, state, pos,
            parent, heap, hf, hg, stamp,
        )  # fmt: skip
        size = 1
    cell, cost, expansions, size, status, _ = _search(
        occ, hmode, goals, k, bx0, by0, bx1, by1, hfield, hscale, limit, state, pos,
        parent, heap, hf, hg, stamp, size, max_exp, np.empty(0, np.float32), 1.0, 0.0,
        np.empty(0, np.int64), np.empty(0), 0,
    )  # fmt: skip
    if status != DONE or cell < 0:
        return status, size, expansions, np.inf, -1, none
    cy = cell // nx
    cx = cell - cy * nx
    j = 0
    while goals[j, 0] != cx or goals[j, 1] != cy:
        j += 1
    return DONE, size, expansions, cost, j, _trace_path(parent, cell, nx)


@njit(cache=True)
def dijkstra_kernel(
    occ: np.ndarray,
    sx: int,
    sy: int,
    max_cost: float,
    res: float,
    out: np.ndarray,
    targets: np.ndarray,
    tcost: np.ndarray,
    remaining: int,
    state: np.ndarray,
    pos: np.ndarray,
    parent: np.ndarray,
    heap: np.ndarray,
    hf: np.ndarray,
    hg: np.ndarray,
    stamp: int,
    size: int,
    max_exp: int,
) -> tuple[int, int, int, int]:
    """Cost field from ``(sx, sy)`` into flat ``out`` (metres), which the caller filled
    with inf: each expanded cell's cost is written when it is expanded.

    Cells costing more than ``max_cost`` metres stay inf; all do if the start is
    blocked. A float32 ``out`` holds each cost rounded down (a lower bound). Same
    moves, buffers, work cap and resumption as :func:`astar_kernel`.

    ``targets``: sorted distinct flat cell indices (or empty): their costs in metres
    go to ``tcost`` (float64, inf-filled by the caller) and the search stops once every
    free one is expanded (``out`` may then be empty: no grid-sized output).
    ``remaining``: ignored when starting (``size`` 0), else as returned. Returns
    ``(status, heap size, expansions, remaining)``.
    """
    nx = occ.shape[1]
    if size == 0:
        if occ[sy, sx] != 0:
            return DONE, 0, 0, 0
        base = 8 * stamp
        remaining = 0
        for j in range(targets.shape[0]):
            c = targets[j]
            if occ[c // nx, c % nx] == 0:
                state[c] = base + S_GOAL
                remaining += 1
        if targets.shape[0] > 0 and remaining == 0:
            return DONE, 0, 0, 0
        _seed(
            sx, sy, nx, _H_NONE, np.empty((0, 2), np.int64), 0, 0, 0, 0, 0,
            np.empty(0, np.float32), 1.0, state, pos, parent, heap, hf, hg, stamp,
        )  # fmt: skip
        size = 1
    # a hair above max_cost in cells; the exact test, in metres, is at expansion
    limit = max_cost / res * (1.0 + 1e-12) + 1e-12
    _, _, expansions, size, status, remaining = _search(
        occ, _H_NONE, np.empty((0, 2), np.int64), 0, 0, 0, 0, 0, np.empty(0, np.float32),
        1.0, limit, state, pos, parent, heap, hf, hg, stamp, size, max_exp, out, res,
        max_cost, targets, tcost, remaining,
    )  # fmt: skip
    return status, size, expansions, remaining


@njit(cache=True)
def window_min_kernel(field, xs, ys, radius, out):
    """``out[i]`` = min of ``field`` over the cells within ``radius`` (Chebyshev) of
    ``(xs[i], ys[i])``, the window clipped to the grid (= ``minimum_filter`` with
    ``mode="nearest"`` at those cells), without a grid-sized array."""
    for i in range(xs.shape[0]):
        out[i] = window_min_at(field, xs[i], ys[i], radius)


@njit(cache=True)
def window_min_at(field, x, y, radius):
    """:func:`window_min_kernel` at one cell ``(x, y)``, as a float (no array argument
    built per call: the planner asks for one cell per simulated push step)."""
    ny, nx = field.shape
    m = math.inf
    for yy in range(max(y - radius, 0), min(y + radius, ny - 1) + 1):
        for xx in range(max(x - radius, 0), min(x + radius, nx - 1) + 1):
            v = field[yy, xx]
            if v < m:
                m = v
    return m


@njit(cache=True)
def action_bounds_kernel(
    robot_field, goal_field, qx, qy, ux, uy, step, kmax, xmin, ymin, res,
    gx, gy, push_cost, start_offset, slack, cap, out,
):  # fmt: skip
    """Admissible lower bounds of the plans of many actions, from two cost fields.

    Action ``i`` approaches ``(qx[i], qy[i])`` and pushes along ``(ux[i], uy[i])``
    in steps ``k * step[i]``, ``k = 1..kmax[i]``. Its plans cost at least
    ``c1 + push_cost * k * step + c3`` where ``c1 >= start_offset + min`` of the field
    from the robot over the 5x5 cells around ``q`` (the cell ``c1`` attaches to is
    among them) and ``c3 >= max(|q_sim - goal|, min of goal_field over the 5x5 cells
    around q_sim - slack)`` (the goal field is made without every candidate). A step
    whose window is unreachable ends no plan. ``out[i]`` is the least bound over the
    steps, or inf; steps stop once ``c1 + push`` alone reaches ``cap`` (a bound at
    or above ``cap`` prunes the action anyway, so ``out[i] >= cap`` is all it says).
    """
    ny, nx = robot_field.shape
    for i in range(qx.shape[0]):
        fx = min(max((qx[i] - xmin) / res, 0.0), nx - 1.0)
        fy = min(max((qy[i] - ymin) / res, 0.0), ny - 1.0)
        c1 = start_offset + window_min_at(robot_field, math.floor(fx), math.floor(fy), 2)
        best = math.inf
        if c1 < cap:
            for k in range(1, kmax[i] + 1):
                dist = k * step[i]
                push = push_cost * dist
                if c1 + push >= min(best, cap):
                    break  # later steps only cost more
                sx = qx[i] + ux[i] * dist
                sy = qy[i] + uy[i] * dist
                fx = min(max((sx - xmin) / res, 0.0), nx - 1.0)
                fy = min(max((sy - ymin) / res, 0.0), ny - 1.0)
                lb = window_min_at(goal_field, math.floor(fx), math.floor(fy), 2)
                if lb == math.inf:
                    continue
                c3 = max(math.hypot(sx - gx, sy - gy), lb - slack)
                if c1 + push + c3 < best:
                    best = c1 + push + c3
        out[i] = best


# ----------------------------------------------------------------------------------------
# Cost field repair (incremental re-planning)
#
# A cost field from a goal, made in an older grid, is brought to the current grid by
# touching only the cells whose cost changed: the cells of the old shortest-path tree
# below a newly blocked cell (or a move it forbids: no corner cutting) lose their
# value, then one Dijkstra, seeded from the valid cells bordering them and the freed
# cells, gives them (and whatever a freed cell makes cheaper) their new cost.
# ----------------------------------------------------------------------------------------


@njit(cache=True)
def _heap_push(hk, hc, size, key, cell):
    """Push onto a binary min-heap of (key, cell); returns the (maybe grown) arrays."""
    if size == hk.shape[0]:
        nk = np.empty(2 * size, np.float64)
        nc = np.empty(2 * size, np.int64)
        nk[:size] = hk
        nc[:size] = hc
        hk, hc = nk, nc
    i = size
    while i > 0:
        p = (i - 1) >> 1
        if key < hk[p] or (key == hk[p] and cell < hc[p]):
            hk[i] = hk[p]
            hc[i] = hc[p]
            i = p
        else:
            break
    hk[i] = key
    hc[i] = cell
    return hk, hc


@njit(cache=True)
def _append(a, size, v):
    """Append ``v`` to the first ``size`` entries of ``a``; returns the (maybe grown) array."""
    if size == a.shape[0]:
        b = np.empty(2 * size, a.dtype)
        b[:size] = a
        a = b
    a[size] = v
    return a


@njit(cache=True)
def _heap_pop(hk, hc, size):
    """Remove the head of a heap of ``size`` > 0 entries (the caller read it first)."""
    size -= 1
    k = hk[size]
    c = hc[size]
    i = 0
    while True:
        a = 2 * i + 1
        if a >= size:
            break
        b = a + 1
        if b < size and (hk[b] < hk[a] or (hk[b] == hk[a] and hc[b] < hc[a])):
            a = b
        if hk[a] < k or (hk[a] == k and hc[a] < c):
            hk[i] = hk[a]
            hc[i] = hc[a]
            i = a
        else:
            break
    if size > 0:
        hk[i] = k
        hc[i] = c
    return size


@njit(cache=True)
def _move_ok(o, nx, ny, x, y, d):
    """Is the move from free cell (x, y) in direction d allowed (free target, in the
    grid, no corner cutting)?"""
    tx = x + _NDX[d]
    ty = y + _NDY[d]
    if tx < 0 or tx >= nx or ty < 0 or ty >= ny or o[ty * nx + tx] != 0:
        return False
    if d >= 4:
        return o[y * nx + tx] == 0 and o[ty * nx + x] == 0
    return True


@njit(cache=True)
def repair_field_kernel(occ, field, changed, res, max_work):
    """Repair in place a float32 cost field from one goal cell (metres, flat ``field``
    of the ``(ny, nx)`` grid ``occ``), made in a grid that differs from ``occ`` at the
    flat cells ``changed`` (blocked since, or freed since), so that it holds the costs
    in ``occ`` (each, as a fresh field's, a lower bound within float32 rounding).

    Phase 1 takes, in increasing order of old cost, the cells that may have lost the
    move their old cost came through (neighbours of a newly blocked or invalidated
    cell) and invalidates a cell when no valid neighbour ``u`` with a move allowed in
    ``occ`` supports it (``f[u] + step <= f[v]`` up to rounding). Phase 2 sets them to
    inf and runs one Dijkstra seeded from every valid cell next to an invalidated or
    freed cell, relaxing only improvements (of a cell that stayed valid, only real
    ones, by more than ``2**-19`` of its cost: its value may then stay above a fresh
    field's by up to that, 0.1 mm at 50 m). Returns the number of heap pops, or -1 when
    ``max_work`` pops did not suffice, or phase 1 needed more than half of them (a
    big change: give up early); ``field`` is then half repaired: discard it.
    """
    ny, nx = occ.shape
    n = nx * ny
    o = occ.reshape(n)
    f = field
    steps = (res, res, res, res, res * SQRT2, res * SQRT2, res * SQRT2, res * SQRT2)
    offs = (1, nx, -1, -nx, nx + 1, nx - 1, -nx - 1, 1 - nx)
    mark = np.zeros(n, np.uint8)  # 1: invalid, 2: checked valid, 4: freed, 8: lowered
    hk = np.empty(1024, np.float64)
    hc = np.empty(1024, np.int64)
    size = 0
    work = 0
    inv = np.empty(1024, np.int64)  # the invalidated cells (no O(grid) scan)
    ninv = 0
    # -- phase 1: invalidate what lost its support
    for j in range(changed.shape[0]):
        c = changed[j]
        if o[c] != 0 and f[c] < np.inf:
            mark[c] = 1
            inv = _append(inv, ninv, c)
            ninv += 1
    for j in range(changed.shape[0]):
        c = changed[j]
        if o[c] == 0:
            continue
        cy = c // nx
        cx = c - cy * nx
        for d in range(8):
            x = cx + _NDX[d]
            y = cy + _NDY[d]
            if x < 0 or x >= nx or y < 0 or y >= ny:
                continue
            nb = y * nx + x
            if o[nb] == 0 and mark[nb] == 0 and f[nb] < np.inf:
                hk, hc = _heap_push(hk, hc, size, np.float64(f[nb]), nb)
                size += 1
    while size > 0:
        v = hc[0]
        fv = np.float64(f[v])
        size = _heap_pop(hk, hc, size)
        work += 1
        if 2 * work > max_work:  # phase 1 takes at most half the work
            return -1
        if mark[v] != 0:
            continue
        if fv == 0.0:  # the root
            mark[v] = 2
            continue
        vy = v // nx
        vx = v - vy * nx
        eps = max(1e-4 * res, 1e-6 * fv)
        supported = False
        for d in range(8):
            if not _move_ok(o, nx, ny, vx, vy, d):
                continue
            u = v + offs[d]
            if mark[u] != 1 and np.float64(f[u]) + steps[d] <= fv + eps:
                supported = True
                break
        if supported:
            mark[v] = 2
            continue
        mark[v] = 1
        inv = _append(inv, ninv, v)
        ninv += 1
        for d in range(8):
            x = vx + _NDX[d]
            y = vy + _NDY[d]
            if x < 0 or x >= nx or y < 0 or y >= ny:
                continue
            nb = y * nx + x
            if o[nb] == 0 and mark[nb] == 0 and f[nb] > f[v]:
                hk, hc = _heap_push(hk, hc, size, np.float64(f[nb]), nb)
                size += 1
    # -- phase 2: one Dijkstra from the valid border of the invalidated and freed cells
    for j in range(ninv):
        f[inv[j]] = np.inf
    for j in range(changed.shape[0]):
        c = changed[j]
        if o[c] != 0:
            f[c] = np.inf  # blocked (already inf unless it was invalidated)
        else:
            mark[c] = 4  # freed: to be reached from its neighbours
            inv = _append(inv, ninv, c)
            ninv += 1
    for j in range(ninv):
        c = inv[j]
        if o[c] != 0:
            continue
        cy = c // nx
        cx = c - cy * nx
        for d in range(8):
            if not _move_ok(o, nx, ny, cx, cy, d):
                continue
            u = c + offs[d]
            if mark[u] != 1 and f[u] < np.inf:
                hk, hc = _heap_push(hk, hc, size, np.float64(f[u]), u)
                size += 1
    while size > 0:
        u = hc[0]
        g = hk[0]
        size = _heap_pop(hk, hc, size)
        work += 1
        if work > max_work:
            return -1
        if _lowered32(g) > f[u]:
            continue  # a stale entry
        uy = u // nx
        ux = u - uy * nx
        for d in range(8):
            if not _move_ok(o, nx, ny, ux, uy, d):
                continue
            nb = u + offs[d]
            ng = g + steps[d]
            v = _lowered32(ng)
            if v < f[nb]:
                if mark[nb] & 13 == 0 and ng >= f[nb] * _REPAIR_REAL:
                    continue  # a cell that kept its cost: not a real improvement
                mark[nb] |= 8
                f[nb] = v
                hk, hc = _heap_push(hk, hc, size, ng, nb)
                size += 1
    return work


@njit(cache=True)
def _lowered32(g):
    """``g`` lowered by :data:`_REPAIR_DOWN` and rounded down to float32: a repaired
    cost sums its steps in another order than a fresh field's, and must stay below it."""
    v = g * _REPAIR_DOWN
    r = np.float32(v)
    if r > v:
        r = np.float32(v * _F32_DOWN)
    return r


# ----------------------------------------------------------------------------------------
# Polygon geometry
# ----------------------------------------------------------------------------------------


@njit(cache=True)
def _ring_len(verts) -> int:
    """Number of distinct ring vertices (drops a closing duplicate of the first)."""
    n = verts.shape[0]
    if n > 1 and verts[0, 0] == verts[n - 1, 0] and verts[0, 1] == verts[n - 1, 1]:
        n -= 1
    return n


@njit(cache=True)
def _inside(x, y, verts, n) -> bool:
    """Even-odd (crossing number) point-in-polygon test."""
    inside = False
    j = n - 1
    for i in range(n):
        yi = verts[i, 1]
        yj = verts[j, 1]
        if (yi > y) != (yj > y):
            xi = verts[i, 0]
            xj = verts[j, 0]
            if x < xi + (y - yi) * (xj - xi) / (yj - yi):
                inside = not inside
        j = i
    return inside


@njit(cache=True)
def _seg_dist2(px, py, ax, ay, bx, by) -> float:
    """Squared distance from a point to segment ``ab``."""
    dx = bx - ax
    dy = by - ay
    l2 = dx * dx + dy * dy
    t = 0.0
    if l2 > 0.0:
        t = ((px - ax) * dx + (py - ay) * dy) / l2
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
    qx = ax + t * dx - px
    qy = ay + t * dy - py
    return qx * qx + qy * qy


@njit(cache=True)
def _boundary_dist2(x, y, verts, n) -> float:
    best = np.inf
    j = n - 1
    for i in range(n):
        d2 = _seg_dist2(x, y, verts[j, 0], verts[j, 1], verts[i, 0], verts[i, 1])
        if d2 < best:
            best = d2
        j = i
    return best


@njit(cache=True)
def _wrap(a) -> float:
    """Wrap an angle to (-pi, pi]."""
    a = a + math.pi
    a = a - TWO_PI * math.floor(a / TWO_PI)  # [0, 2 pi]
    if a <= 0.0:
        a += TWO_PI
    return a - math.pi


@njit(cache=True)
def _bearing_lift(x, y, verts, n):
    """Range ``(lo, hi)`` of the continuous bearing of the ring as seen from ``(x, y)``.

    Walks the ring accumulating the signed angle each edge subtends (< pi in size
    unless the point is on the edge). For a point outside the polygon the walk
    closes (winding 0) and the polygon's bearings are exactly the arc ``[lo, hi]``
    (mod 2 pi): each edge sweeps the minor arc between its end bearings, and the
    extremes are at vertices. ``hi - lo >= 2 pi`` means every direction is covered.
    """
    t0 = math.atan2(verts[0, 1] - y, verts[0, 0] - x)
    phi = t0
    lo = t0
    hi = t0
    prev = t0
    for i in range(1, n + 1):
        k = i if i < n else 0
        t = math.atan2(verts[k, 1] - y, verts[k, 0] - x)
        d = t - prev
        if d > math.pi:
            d -= TWO_PI
        elif d <= -math.pi:
            d += TWO_PI
        phi += d
        if phi < lo:
            lo = phi
        if phi > hi:
            hi = phi
        prev = t
    return lo, hi


@njit(cache=True)
def _insertion_sort(a, m):
    for i in range(1, m):
        v = a[i]
        j = i - 1
        while j >= 0 and a[j] > v:
            a[j + 1] = a[j]
            j -= 1
        a[j + 1] = v


@njit(cache=True)
def _inflated_polygon_mask(verts, xmin, ymin, res, ix0, iy0, nxw, nyw, radius):
    mask = np.zeros((nyw, nxw), np.bool_)
    n = _ring_len(verts)
    if n == 0 or nxw <= 0 or nyw <= 0:
        return mask
    # 1. Interior (even-odd) by scanlines through the cell centres; the crossing
    #    abscissae are computed exactly as in _inside, so both agree cell by cell.
    if n >= 3:
        xs = np.empty(n, np.float64)
        for r in range(nyw):
            y = ymin + (iy0 + r + 0.5) * res
            m = 0
            j = n - 1
            for i in range(n):
                yi = verts[i, 1]
                yj = verts[j, 1]
                if (yi > y) != (yj > y):
                    xi = verts[i, 0]
                    xj = verts[j, 0]
                    xs[m] = xi + (y - yi) * (xj - xi) / (yj - yi)
                    m += 1
                j = i
            if m == 0:
                continue
            _insertion_sort(xs, m)
            k = 0
            for c in range(nxw):
                x = xmin + (ix0 + c + 0.5) * res
                while k < m and xs[k] <= x:
                    k += 1
                if k == m:
                    break
                if k & 1:
                    mask[r, c] = True
    # 2. Cells within radius of an edge: scan each edge's inflated bounding box.
    if radius < 0.0:
        return mask
    r2 = radius * radius
    j = n - 1
    for i in range(n):
        ax = verts[j, 0]
        ay = verts[j, 1]
        bx = verts[i, 0]
        by = verts[i, 1]
        j = i
        c0 = max(0, math.floor((min(ax, bx) - radius - xmin) / res - 0.5) - ix0 - 1)
        c1 = min(nxw - 1, math.ceil((max(ax, bx) + radius - xmin) / res - 0.5) - ix0 + 1)
        r0 = max(0, math.floor((min(ay, by) - radius - ymin) / res - 0.5) - iy0 - 1)
        r1 = min(nyw - 1, math.ceil((max(ay, by) + radius - ymin) / res - 0.5) - iy0 + 1)
        for r in range(r0, r1 + 1):
            y = ymin + (iy0 + r + 0.5) * res
            for c in range(c0, c1 + 1):
                if mask[r, c]:
                    continue
                x = xmin + (ix0 + c + 0.5) * res
                if _seg_dist2(x, y, ax, ay, bx, by) <= r2:
                    mask[r, c] = True
    return mask


@njit(cache=True)
def _points_polygon_distance(px, py, verts):
    m = px.shape[0]
    out = np.empty(m, np.float64)
    n = _ring_len(verts)
    for i in range(m):
        if n >= 3 and _inside(px[i], py[i], verts, n):
            out[i] = 0.0
        elif n == 0:
            out[i] = np.inf
        else:
            out[i] = math.sqrt(_boundary_dist2(px[i], py[i], verts, n))
    return out


@njit(cache=True)
def _points_in_polygon(px, py, verts):
    m = px.shape[0]
    out = np.zeros(m, np.bool_)
    n = _ring_len(verts)
    if n < 3:
        return out
    for i in range(m):
        out[i] = _inside(px[i], py[i], verts, n)
    return out


@njit(cache=True)
def _polygon_in_sector_many(px, py, yaw, verts, rmin, rmax, fov):
    m = px.shape[0]
    out = np.zeros(m, np.bool_)
    n = _ring_len(verts)
    if n == 0:
        return out
    full = fov >= TWO_PI - ANGLE_TOL
    half = 0.5 * fov
    rmax2 = (rmax + DIST_TOL) ** 2
    for i in range(m):
        x = px[i]
        y = py[i]
        # A sensor inside (or on the boundary of) the polygon never sees it whole.
        if _inside(x, y, verts, n):
            continue
        d2 = _boundary_dist2(x, y, verts, n)
        if d2 <= 0.0:
            continue
        # Nearest point (on an edge, possibly mid-edge) must be beyond rmin.
        if math.sqrt(d2) < rmin - DIST_TOL:
            continue
        # Farthest point of a polygon from a point is a vertex.
        far = False
        for k in range(n):
            dx = verts[k, 0] - x
            dy = verts[k, 1] - y
            if dx * dx + dy * dy > rmax2:
                far = True
                break
        if far:
            continue
        if full:
            out[i] = True
            continue
        # Angular: the boundary's bearings form the arc [lo, hi] (exact, edges included,
        # so an edge crossing the excluded wedge of a fov > pi cone is caught); it must
        # fit in [yaw - fov/2, yaw + fov/2] modulo 2 pi.
        lo, hi = _bearing_lift(x, y, verts, n)
        span = hi - lo
        if span > fov + ANGLE_TOL:
            continue
        s = lo - (yaw[i] - half)
        s = s - TWO_PI * math.floor(s / TWO_PI)  # [0, 2 pi]
        if s > TWO_PI - ANGLE_TOL:
            s -= TWO_PI
        out[i] = s + span <= fov + ANGLE_TOL
    return out


@njit(cache=True)
def _bearing_span_many(px, py, verts):
    m = px.shape[0]
    yaw = np.zeros(m, np.float64)
    span = np.zeros(m, np.float64)
    n = _ring_len(verts)
    if n == 0:
        return yaw, span
    for i in range(m):
        lo, hi = _bearing_lift(px[i], py[i], verts, n)
        yaw[i] = _wrap(0.5 * (lo + hi))
        span[i] = hi - lo
    return yaw, span


# ----------------------------------------------------------------------------------------
# Public wrappers (coerce inputs, then call the kernels)
# ----------------------------------------------------------------------------------------


def _verts(verts: np.ndarray) -> np.ndarray:
    v = np.ascontiguousarray(verts, dtype=np.float64)
    if v.ndim != 2 or v.shape[1] != 2:
        raise ValueError(f"polygon vertices must be an (n, 2) array, got shape {v.shape}")
    return v


def _vec(a: np.ndarray | float, m: int | None = None) -> np.ndarray:
    """A contiguous float64 vector; a scalar is broadcast to length ``m`` when given."""
    v = np.asarray(a, dtype=np.float64)
    if v.ndim == 0 and m is not None:
        return np.full(m, float(v))
    v = np.ascontiguousarray(v.reshape(-1))
    if m is not None and v.shape[0] != m:
        raise ValueError(f"expected {m} values, got {v.shape[0]}")
    return v


def inflated_polygon_mask(
    verts: np.ndarray,
    xmin: float,
    ymin: float,
    res: float,
    ix0: int,
    iy0: int,
    nxw: int,
    nyw: int,
    radius: float,
) -> np.ndarray:
    """Boolean ``(nyw, nxw)`` window (cells from ``(ix0, iy0)``): centre within ``radius``.

    A cell is True when its centre ``(xmin + (ix + .5) res, ymin + (iy + .5) res)`` is
    inside the polygon (even-odd rule; any simple polygon; ``verts`` an open or closed
    ring) or at distance ``<= radius`` from its boundary. ``radius = 0`` rasterises
    the centres inside (and exactly on) the polygon. Cost: O(window + sum over edges
    of their inflated bounding boxes).
    """
    return _inflated_polygon_mask(
        _verts(verts),
        float(xmin),
        float(ymin),
        float(res),
        int(ix0),
        int(iy0),
        int(nxw),
        int(nyw),
        float(radius),
    )


def points_polygon_distance(px: np.ndarray, py: np.ndarray, verts: np.ndarray) -> np.ndarray:
    """Euclidean distance ``(m,)`` from each point to the polygon (0 inside, even-odd)."""
    x = _vec(px)
    return _points_polygon_distance(x, _vec(py, x.shape[0]), _verts(verts))


def points_in_polygon(px: np.ndarray, py: np.ndarray, verts: np.ndarray) -> np.ndarray:
    """Even-odd point-in-polygon test ``(m,)`` bool (boundary points: either answer)."""
    x = _vec(px)
    return _points_in_polygon(x, _vec(py, x.shape[0]), _verts(verts))


def polygon_in_sector_many(
    px: np.ndarray,
    py: np.ndarray,
    yaw: np.ndarray | float,
    verts: np.ndarray,
    rmin: float,
    rmax: float,
    fov: float,
) -> np.ndarray:
    """For each sensor pose ``(px[i], py[i], yaw[i])``: is the WHOLE polygon in its cone?

    The cone is the annular sector ``rmin <= dist <= rmax``, ``|bearing - yaw| <= fov/2``
    (``fov`` the full opening, ``0 < fov <= 2 pi``); boundaries count as inside to
    within :data:`DIST_TOL` / :data:`ANGLE_TOL`. A sensor inside or on the polygon
    never sees it whole. Exact for any simple polygon and any fov: the nearest point
    may be mid-edge (inner disc), the farthest is a vertex, and the angular test uses
    the exact bearing arc of the boundary (so an edge crossing the excluded wedge of a
    fov > pi cone with both ends outside it is rejected). ``yaw`` may be a scalar.
    """
    x = _vec(px)
    return _polygon_in_sector_many(
        x,
        _vec(py, x.shape[0]),
        _vec(yaw, x.shape[0]),
        _verts(verts),
        float(rmin),
        float(rmax),
        float(fov),
    )


def polygon_bearing_span_many(
    px: np.ndarray, py: np.ndarray, verts: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``(yaw, span)``: bisector and width of the smallest bearing arc holding the polygon.

    Seen from each point (outside the polygon), the polygon fits a cone of opening
    ``fov`` iff ``span <= fov``, and then with heading ``yaw``. For points inside the
    polygon ``span >= 2 pi`` and ``yaw`` is meaningless.
    """
    x = _vec(px)
    return _bearing_span_many(x, _vec(py, x.shape[0]), _verts(verts))


def centring_yaw_many(px: np.ndarray, py: np.ndarray, verts: np.ndarray) -> np.ndarray:
    """Heading ``(m,)`` in (-pi, pi] that centres the polygon in a cone at each point.

    The bisector of the smallest angular interval containing the polygon's bearings.
    Computed from the continuous bearing along the boundary (not just the vertex
    bearings): identical for convex polygons, and still right for non-convex ones
    whose bearing arc exceeds pi (where the largest gap between vertex bearings can
    lie *inside* the polygon's arc).
    """
    return polygon_bearing_span_many(px, py, verts)[0]


# ----------------------------------------------------------------------------------------
# Social occupation cost layer (snamo.social): exact Euclidean distance transform,
# Zhang-Suen thinning, spur pruning, max-product spreading, footprint aggregation.
# Called by snamo.social.layer only (a third family: it calls neither of the others).
# Every grid is indexed [iy, ix]; the layer pads its grids with one blocked cell.
# ----------------------------------------------------------------------------------------

_SOC_INF = 1e30


@njit(cache=True)
def _social_edt_1d(f, n, d, v, z):
    """Felzenszwalb-Huttenlocher lower envelope: d[q] = min_p (q - p)^2 + f[p]."""
    k = 0
    v[0] = 0
    z[0] = -_SOC_INF
    z[1] = _SOC_INF
    for q in range(1, n):
        if f[q] >= _SOC_INF:
            continue
        if f[v[0]] >= _SOC_INF:
            v[0] = q
            continue
        s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * q - 2.0 * v[k])
        while s <= z[k]:
            k -= 1
            s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * q - 2.0 * v[k])
        k += 1
        v[k] = q
        z[k] = s
        z[k + 1] = _SOC_INF
    if f[v[0]] >= _SOC_INF:
        for q in range(n):
            d[q] = _SOC_INF
        return
    k = 0
    for q in range(n):
        while z[k + 1] < q:
            k += 1
        d[q] = (q - v[k]) * (q - v[k]) + f[v[k]]


@njit(cache=True)
def social_edt(free):
    """Squared distance (cells) from each cell centre to the nearest blocked cell centre."""
    ny, nx = free.shape
    m = max(nx, ny)
    out = np.empty((ny, nx), np.float64)
    f = np.empty(m, np.float64)
    d = np.empty(m, np.float64)
    v = np.empty(m, np.int64)
    z = np.empty(m + 1, np.float64)
    for iy in range(ny):  # along x: 0 on blocked cells, inf elsewhere
        for ix in range(nx):
            f[ix] = _SOC_INF if free[iy, ix] else 0.0
        _social_edt_1d(f, nx, d, v, z)
        for ix in range(nx):
            out[iy, ix] = d[ix]
    for ix in range(nx):  # then along y
        for iy in range(ny):
            f[iy] = out[iy, ix]
        _social_edt_1d(f, ny, d, v, z)
        for iy in range(ny):
            out[iy, ix] = d[iy]
    return out


@njit(cache=True)
def _social_nbrs(img, iy, ix, p):
    """p[0..7] = P2..P9 of Zhang-Suen: N, NE, E, SE, S, SW, W, NW (north = +y)."""
    p[0] = img[iy + 1, ix]
    p[1] = img[iy + 1, ix + 1]
    p[2] = img[iy, ix + 1]
    p[3] = img[iy - 1, ix + 1]
    p[4] = img[iy - 1, ix]
    p[5] = img[iy - 1, ix - 1]
    p[6] = img[iy, ix - 1]
    p[7] = img[iy + 1, ix - 1]


@njit(cache=True)
def _social_crossings(p):
    """A(P1): number of 0 -> 1 transitions in the cyclic sequence P2..P9, P2."""
    a = 0
    for i in range(8):
        if not p[i] and p[(i + 1) % 8]:
            a += 1
    return a


@njit(cache=True)
def _social_thin_luts():
    """Deletability by Zhang-Suen of a cell from its neighbour code, per sub-iteration.

    Bit ``i`` of the code is ``P(i + 2)``: N, NE, E, SE, S, SW, W, NW (north = +y).
    """
    lut = np.zeros((2, 256), np.bool_)
    p = np.zeros(8, np.bool_)
    for code in range(256):
        b = 0
        for i in range(8):
            p[i] = (code >> i) & 1
            b += p[i]
        if b < 2 or b > 6 or _social_crossings(p) != 1:
            continue
        lut[0, code] = not (p[0] and p[2] and p[4]) and not (p[2] and p[4] and p[6])
        lut[1, code] = not (p[0] and p[2] and p[6]) and not (p[0] and p[4] and p[6])
    return lut


@njit(cache=True)
def _social_code(img, c, off):
    code = 0
    for i in range(8):
        if img[c + off[i]]:
            code |= 1 << i
    return code


@njit(cache=True)
def social_thin(free):
    """Zhang-Suen thinning (1984) of a padded boolean image (border cells must be False).

    Parallel sub-iterations as published; only cells whose 8-neighbourhood changed
    since they were last examined in both sub-iterations are re-examined, which
    gives the same fixpoint as full sweeps in O(cells) work.
    """
    ny, nx = free.shape
    n = nx * ny
    img = free.copy().ravel()
    lut = _social_thin_luts()
    # P2..P9: N, NE, E, SE, S, SW, W, NW as flat offsets (row iy + 1 is north)
    off = np.array([nx, nx + 1, 1, -nx + 1, -nx, -nx - 1, -1, nx - 1], np.int64)
    cand = np.empty(n, np.int64)
    nxt = np.empty(n, np.int64)
    dels = np.empty(n, np.int64)
    fails = np.zeros(n, np.int8)
    seen = np.zeros(n, np.int64)
    changed = np.zeros(n, np.int64)
    m = 0
    for iy in range(1, ny - 1):
        for ix in range(1, nx - 1):
            c = iy * nx + ix
            if img[c] and _social_code(img, c, off) != 255:
                cand[m] = c
                m += 1
    sub = 0
    idle = 0
    it = 0
    while m > 0 and idle < 2:
        it += 1
        nd = 0
        for k in range(m):
            c = cand[k]
            if lut[sub, _social_code(img, c, off)]:
                dels[nd] = c
                nd += 1
        for k in range(nd):
            c = dels[k]
            img[c] = False
            changed[c] = it
            for i in range(8):
                changed[c + off[i]] = it
        mm = 0
        for k in range(m):  # examined cells: drop those examined twice with no change
            c = cand[k]
            if not img[c]:
                continue
            if changed[c] == it:
                fails[c] = 0
            else:
                fails[c] += 1
            if fails[c] < 2 and seen[c] != it:
                seen[c] = it
                nxt[mm] = c
                mm += 1
        for k in range(nd):  # and the live neighbours of deleted cells
            c = dels[k]
            for i in range(8):
                q = c + off[i]
                if img[q] and seen[q] != it:
                    seen[q] = it
                    fails[q] = 0
                    nxt[mm] = q
                    mm += 1
        for k in range(mm):  # (copied, not swapped: numba optimises fixed arrays better)
            cand[k] = nxt[k]
        m = mm
        idle = idle + 1 if nd == 0 else 0
        sub = 1 - sub
    return img.reshape(ny, nx)


@njit(cache=True)
def social_prune(skel, clear, res, ratio, length):
    """Remove the spurs of a padded skeleton; ``clear`` is the clearance (metres).

    A cell is an end point when A(P1) == 1, a junction when A(P1) >= 3 (crossing
    numbers, robust to the 4-connected corners thinning leaves). A spur is an
    8-connected component of non-junction cells holding an end point and touching a
    junction; with ``J`` its touching junction of largest clearance (lowest index on
    ties), it is removed when every cell lies within ``ratio * clear[J] + length``
    metres of ``J``. One pass, all spurs judged on the unpruned skeleton.
    """
    ny, nx = skel.shape
    n = nx * ny
    kind = np.zeros(n, np.int8)  # 0 none, 1 path, 2 end, 3 junction
    p = np.zeros(8, np.bool_)
    for iy in range(1, ny - 1):
        for ix in range(1, nx - 1):
            if skel[iy, ix]:
                _social_nbrs(skel, iy, ix, p)
                a = _social_crossings(p)
                kind[iy * nx + ix] = 3 if a >= 3 else (2 if a == 1 else 1)
    out = skel.copy()
    comp = np.zeros(n, np.int64)  # component label + 1
    stack = np.empty(n, np.int64)
    members = np.empty(n, np.int64)
    label = 0
    for s in range(n):
        if kind[s] == 0 or kind[s] == 3 or comp[s] != 0:
            continue
        label += 1
        comp[s] = label
        top = 0
        stack[0] = s
        top = 1
        nm = 0
        has_end = False
        best = -1
        while top > 0:
            top -= 1
            c = stack[top]
            members[nm] = c
            nm += 1
            if kind[c] == 2:
                has_end = True
            for dy in range(-1, 2):
                for dx in range(-1, 2):
                    if dy == 0 and dx == 0:
                        continue
                    q = c + dy * nx + dx
                    if kind[q] == 3:
                        qy = q // nx
                        qx = q - qy * nx
                        by = best // nx
                        bx = best - by * nx
                        if (
                            best < 0
                            or clear[qy, qx] > clear[by, bx]
                            or (clear[qy, qx] == clear[by, bx] and q < best)
                        ):
                            best = q
                    elif kind[q] != 0 and comp[q] == 0:
                        comp[q] = label
                        stack[top] = q
                        top += 1
        if not has_end or best < 0:
            continue
        jy = best // nx
        jx = best - jy * nx
        r = ratio * clear[jy, jx] + length
        r2 = r * r
        inside = True
        for k in range(nm):
            c = members[k]
            cy = c // nx
            cx = c - cy * nx
            ddx = (cx - jx) * res
            ddy = (cy - jy) * res
            if ddx * ddx + ddy * ddy > r2:
                inside = False
                break
        if inside:
            for k in range(nm):
                c = members[k]
                cy = c // nx
                out[cy, c - cy * nx] = False
    return out


@njit(cache=True)
def social_spread(free, seed, step):
    """Multi-source shortest paths of ``key = seed + step * path length (cells)``.

    ``seed`` holds each source's key (``inf`` elsewhere); moves over free cells,
    8-connected, of length 1 or sqrt(2), a diagonal only when both orthogonal cells
    are free (no corner cutting). Exact Dijkstra with three FIFO queues instead of a
    heap (the sorted sources, the orthogonal and the diagonal relaxations): cells
    are settled in non-decreasing key order, so each queue receives non-decreasing
    keys and the least of the three heads is the next cell. O(cells) after sorting
    the sources. Returns the least key per cell (inf where no source reaches).
    The border cells must be blocked.
    """
    ny, nx = free.shape
    n = nx * ny
    freef = free.ravel()
    seedf = seed.ravel()
    key = np.full(n, np.inf)
    done = np.zeros(n, np.bool_)
    src = np.flatnonzero(freef & (seedf < np.inf))
    order = np.argsort(seedf[src], kind="mergesort")
    src = src[order]
    ns = src.shape[0]
    for i in range(ns):
        key[src[i]] = seedf[src[i]]
    # a cell enters each queue at most once: the keys a queue receives do not
    # decrease, so a second entry would not improve the first (no growth needed)
    oc = np.empty(n, np.int32)
    ok = np.empty(n, np.float64)
    dc = np.empty(n, np.int32)
    dk = np.empty(n, np.float64)
    no = 0
    nd = 0
    io = 0
    idg = 0
    isrc = 0
    diag = step * math.sqrt(2.0)
    # orthogonal moves, then diagonal ones with their two orthogonal cells
    orth = np.array([-nx, -1, 1, nx], np.int64)
    dgo = np.array([-nx - 1, -nx + 1, nx - 1, nx + 1], np.int64)
    dgx = np.array([-1, 1, -1, 1], np.int64)
    dgy = np.array([-nx, -nx, nx, nx], np.int64)
    while True:
        # the least head of the three queues (ties: sources, orthogonal, diagonal)
        best = np.inf
        which = -1
        if isrc < ns:
            best = seedf[src[isrc]]
            which = 0
        if io < no and ok[io] < best:
            best = ok[io]
            which = 1
        if idg < nd and dk[idg] < best:
            best = dk[idg]
            which = 2
        if which < 0:
            break
        if which == 0:
            c = src[isrc]
            isrc += 1
        elif which == 1:
            c = np.int64(oc[io])
            io += 1
        else:
            c = np.int64(dc[idg])
            idg += 1
        if done[c] or best > key[c]:
            continue
        done[c] = True
        k1 = best + step
        for t in range(4):
            q = c + orth[t]
            if freef[q] and k1 < key[q]:
                key[q] = k1
                oc[no] = q
                ok[no] = k1
                no += 1
        k2 = best + diag
        for t in range(4):
            q = c + dgo[t]
            if freef[q] and k2 < key[q] and freef[c + dgx[t]] and freef[c + dgy[t]]:
                key[q] = k2
                dc[nd] = q
                dk[nd] = k2
                nd += 1
    return key.reshape(ny, nx)


@njit(cache=True)
def social_footprints(cost, xmin, ymin, res, coords, starts, dx, dy):
    """Sum, max and count of ``cost`` over the cells whose centre is inside each polygon.

    Polygon ``i`` is ``coords[starts[i]:starts[i+1]]`` (a ring, closed or not)
    translated by ``(dx[i], dy[i])``; even-odd rule by scanlines through the cell
    centres, cells off the grid ignored. A polygon containing no cell centre is given
    the cell holding its vertex mean (clamped onto the grid): count 1.
    """
    ny, nx = cost.shape
    m = starts.shape[0] - 1
    total = np.zeros(m, np.float64)
    peak = np.zeros(m, np.float64)
    count = np.zeros(m, np.int64)
    xs = np.empty(max(1, coords.shape[0]), np.float64)
    for i in range(m):
        a = starts[i]
        b = starts[i + 1]
        nv = b - a
        if nv >= 2 and coords[a, 0] == coords[b - 1, 0] and coords[a, 1] == coords[b - 1, 1]:
            nv -= 1
        if nv < 1:
            continue
        ox = dx[i]
        oy = dy[i]
        lo = np.inf
        hi = -np.inf
        for k in range(a, a + nv):
            lo = min(lo, coords[k, 1] + oy)
            hi = max(hi, coords[k, 1] + oy)
        r0 = max(0, math.ceil((lo - ymin) / res - 0.5) - 1)
        r1 = min(ny - 1, math.floor((hi - ymin) / res - 0.5) + 1)
        s = 0.0
        pk = 0.0
        cnt = 0
        for r in range(r0, r1 + 1):
            y = ymin + (r + 0.5) * res
            nc = 0
            j = a + nv - 1
            for k in range(a, a + nv):
                yk = coords[k, 1] + oy
                yj = coords[j, 1] + oy
                if (yk > y) != (yj > y):
                    xk = coords[k, 0] + ox
                    xj = coords[j, 0] + ox
                    xs[nc] = xk + (y - yk) * (xj - xk) / (yj - yk)
                    nc += 1
                j = k
            # insertion sort of the crossings
            for u in range(1, nc):
                t = xs[u]
                w = u - 1
                while w >= 0 and xs[w] > t:
                    xs[w + 1] = xs[w]
                    w -= 1
                xs[w + 1] = t
            for u in range(0, nc - 1, 2):
                c0 = max(0, math.ceil((xs[u] - xmin) / res - 0.5))
                c1 = min(nx - 1, math.ceil((xs[u + 1] - xmin) / res - 0.5) - 1)
                for c in range(c0, c1 + 1):
                    v = cost[r, c]
                    s += v
                    if cnt == 0 or v > pk:
                        pk = v
                    cnt += 1
        if cnt == 0:
            mx = 0.0
            my = 0.0
            for k in range(a, a + nv):
                mx += coords[k, 0] + ox
                my += coords[k, 1] + oy
            fx = min(max((mx / nv - xmin) / res, 0.0), nx - 1.0)
            fy = min(max((my / nv - ymin) / res, 0.0), ny - 1.0)
            v = cost[math.floor(fy), math.floor(fx)]
            s = v
            pk = v
            cnt = 1
        total[i] = s
        peak[i] = pk
        count[i] = cnt
    return total, peak, count
