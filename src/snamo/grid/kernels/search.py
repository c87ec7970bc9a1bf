"""Grid search kernels: 8-connected A* (single and multi-goal) and Dijkstra (notes §8).

Over an ``int16`` occupancy array ``occ[iy, ix]`` (blocked iff ``!= 0``), step cost 1
orthogonal and sqrt(2) diagonal, no corner cutting. The kernels never allocate
grid-sized arrays: the caller (:class:`snamo.grid.search.GridSearch`, which checks
their inputs) owns preallocated buffers, and a per-search *stamp* marks which entries
are current, so nothing is cleared between searches. The open list is an indexed 4-ary
heap (decrease-key, so it never holds more than one entry per cell), ordered by
``(f asc, g desc, cell index asc)``: fully deterministic. Every search takes a *work
cap* (expansions) and can stop early and be resumed from its buffers (the caller's
deadline is enforced in bounded slices).

Self-contained (see :mod:`snamo.grid.kernels`): the kernels here call only kernels of
this module and read only constants defined here, so numba's cache of each one, which
is checked against this file alone, can never hold a stale copy of code from another
file. :data:`SIGNATURES` gives each kernel its one type signature.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

SQRT2 = math.sqrt(2.0)

#: Multi-goal A* uses the heuristic ``min over the listed goals of the octile distance``
#: when at most this many goals are listed (blocked ones included: a min over more
#: goals is still admissible), and otherwise the octile distance to the bounding box
#: of the free goals. Both are consistent (a min of, or the distance to a convex set
#: under, the octile norm), so the first goal expanded is an optimal one.
EXACT_GOALS_MAX = 8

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


# ----------------------------------------------------------------------------------------
# The one type signature of each kernel (compiled, callees first, by snamo.sim.warmup)
# ----------------------------------------------------------------------------------------

_OCC = "int16[:, ::1]"
_GOALS = "int64[:, ::1]"
_BUFS = "int32[::1], int32[::1], int8[::1], int32[::1], float64[::1], float64[::1]"

#: Every kernel of this module and its argument types, callees before their callers.
SIGNATURES: dict[str, str] = {
    "_octile": "(int64, int64)",
    "_heuristic": f"(int64, int64, int64, int64, {_GOALS}, int64, int64, int64, int64, int64,"
    " float32[::1], float64)",
    "_seed": f"(int64, int64, int64, int64, {_GOALS}, int64, int64, int64, int64, int64,"
    f" float32[::1], float64, {_BUFS}, int64)",
    "_search": f"({_OCC}, int64, {_GOALS}, int64, int64, int64, int64, int64, float32[::1],"
    f" float64, float64, {_BUFS}, int64, int64, int64, float32[::1], float64, float64,"
    " int64[::1], float64[::1], int64)",
    "_trace_path": "(int8[::1], int64, int64)",
    "astar_kernel": f"({_OCC}, int64, int64, {_GOALS}, {_BUFS}, int64, float32[::1], float64,"
    " int64, int64, float64)",
    "dijkstra_kernel": f"({_OCC}, int64, int64, float64, float64, float32[::1], int64[::1],"
    f" float64[::1], int64, {_BUFS}, int64, int64, int64)",
}
