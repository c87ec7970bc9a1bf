"""The grid-search kernels as they were before issue 13's rework (frozen, benchmark only).

``benchmarks/bench_search.py`` runs them beside :mod:`snamo.grid.kernels.search` on the same
queries, in the same process, so every report shows before and after on one machine:
a binary heap whose helpers (``_pop``, ``_sift_up``, ``_heuristic``) take arrays (numba
updates two atomic reference counts per array argument per call) and an integer
division per expansion. Same buffers, arguments, results and expansion order as the
current kernels (the benchmark checks it). Not imported by the library.
"""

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
# Indexed binary heap in preallocated arrays
# heap[i]  : cell index at heap slot i;  hf[i], hg[i]: its f and g keys
# pos[c]   : heap slot of cell c (valid while c is open in the current search)
# ----------------------------------------------------------------------------------------


@njit(cache=True)
def _before(fa: float, ga: float, na: int, fb: float, gb: float, nb: int) -> bool:
    """Heap order: smaller f first, then larger g (deeper), then smaller cell index."""
    if fa != fb:
        return fa < fb
    if ga != gb:
        return ga > gb
    return na < nb


@njit(cache=True)
def _sift_up(heap, hf, hg, pos, i):
    n = heap[i]
    f = hf[i]
    g = hg[i]
    while i > 0:
        p = (i - 1) >> 1
        if _before(f, g, n, hf[p], hg[p], heap[p]):
            heap[i] = heap[p]
            hf[i] = hf[p]
            hg[i] = hg[p]
            pos[heap[i]] = i
            i = p
        else:
            break
    heap[i] = n
    hf[i] = f
    hg[i] = g
    pos[n] = i


@njit(cache=True)
def _pop(heap, hf, hg, pos, size):
    """Remove the top entry; bottom-up: hole to a leaf, then sift the last entry up."""
    size -= 1
    if size == 0:
        return 0
    i = 0
    while True:
        c = 2 * i + 1
        if c >= size:
            break
        r = c + 1
        if r < size and _before(hf[r], hg[r], heap[r], hf[c], hg[c], heap[c]):
            c = r
        heap[i] = heap[c]
        hf[i] = hf[c]
        hg[i] = hg[c]
        pos[heap[i]] = i
        i = c
    heap[i] = heap[size]
    hf[i] = hf[size]
    hg[i] = hg[size]
    _sift_up(heap, hf, hg, pos, i)
    return size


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
        size = _pop(heap, hf, hg, pos, size)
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
        cy = cur // nx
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
                if ng < hg[i]:
                    if track:
                        parent[nb] = d
                    h = _heuristic(
                        cx + _NDX[d], cy + _NDY[d], nb, hmode, goals, k, bx0, by0, bx1, by1,
                        hfield, hscale,
                    )  # fmt: skip
                    hf[i] = ng + h
                    hg[i] = ng
                    _sift_up(heap, hf, hg, pos, i)
            else:
                h = _heuristic(
                    cx + _NDX[d], cy + _NDY[d], nb, hmode, goals, k, bx0, by0, bx1, by1,
                    hfield, hscale,
                )  # fmt: skip
                if h == np.inf:
                    continue  # the field proves the goal unreachable from there
                state[nb] = is_open + (st & S_GOAL if st >= base else 0)
                if track:
                    parent[nb] = d
                heap[size] = nb
                hf[size] = ng + h
                hg[size] = ng
                _sift_up(heap, hf, hg, pos, size)
                size += 1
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

    ``limit`` is only accepted, for today's call signature (a cost limit came later):
    the frozen search has none, and the benchmark passes inf.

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
        occ, hmode, goals, k, bx0, by0, bx1, by1, hfield, hscale, np.inf, state, pos,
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
