"""Oracle tests of the numba grid searches against plain Python and scipy."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reference_search import (
    SQRT2,
    RefGrid,
    astar_multi_ref,
    astar_ref,
    csgraph_costs,
    dijkstra_ref,
)
from snamo.grid import search as search_mod
from snamo.grid.frame import GridFrame
from snamo.grid.search import GridPath, GridSearch

RES = 0.25  # a power of two: metres / RES is exact
TOL = 1e-9

# One GridSearch per grid shape, shared by all examples: every example also checks that
# buffers left by earlier searches on other grids do not leak into the next one.
_SEARCHES: dict[tuple[int, int], GridSearch] = {}


def searcher(nx: int, ny: int) -> GridSearch:
    gs = _SEARCHES.get((nx, ny))
    if gs is None:
        gs = _SEARCHES[(nx, ny)] = GridSearch(GridFrame(-1.5, 2.0, RES, nx, ny))
    return gs


@st.composite
def grids(draw: st.DrawFn) -> np.ndarray:
    nx = draw(st.integers(1, 40))
    ny = draw(st.integers(1, 40))
    density = draw(st.floats(0.0, 0.6))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    occ = (rng.random((ny, nx)) < density).astype(np.int16)
    occ *= rng.integers(1, 4, size=occ.shape, dtype=np.int16)  # counts, not just 0/1
    return occ


def cells(draw: st.DrawFn, occ: np.ndarray, k: int) -> list[tuple[int, int]]:
    ny, nx = occ.shape
    return [(draw(st.integers(0, nx - 1)), draw(st.integers(0, ny - 1))) for _ in range(k)]


@st.composite
def queries(draw: st.DrawFn) -> tuple[np.ndarray, tuple[int, int], tuple[int, int]]:
    occ = draw(grids())
    start, goal = cells(draw, occ, 2)
    if draw(st.booleans()):  # mostly free ends, sometimes blocked ones
        occ[start[1], start[0]] = 0
        occ[goal[1], goal[0]] = 0
    return occ, start, goal


def check_path(occ: np.ndarray, path: GridPath, start, goal) -> None:
    """A valid path: endpoints, 8-adjacent free cells, no corner cut, cost = sum of steps."""
    c = path.cells
    assert c.dtype == np.int32 and c.ndim == 2 and c.shape[1] == 2
    assert tuple(c[0]) == tuple(start) and tuple(c[-1]) == tuple(goal)
    assert np.all(occ[c[:, 1], c[:, 0]] == 0)
    d = np.diff(c.astype(np.int64), axis=0)
    assert np.all(np.abs(d).max(axis=1) == 1), "consecutive cells must be 8-adjacent"
    diag = (d[:, 0] != 0) & (d[:, 1] != 0)
    a = c[:-1][diag]
    b = c[1:][diag]
    assert np.all(occ[a[:, 1], b[:, 0]] == 0) and np.all(occ[b[:, 1], a[:, 0]] == 0), "corner cut"
    steps = np.where(diag, SQRT2, 1.0).sum()
    assert math.isclose(path.cost / RES, steps, rel_tol=0, abs_tol=TOL)


@settings(max_examples=200, deadline=None)
@given(queries())
def test_astar_matches_references(q) -> None:
    occ, start, goal = q
    ny, nx = occ.shape
    gs = searcher(nx, ny)
    path = gs.astar(occ, start, goal)
    ref_cost, ref_path = astar_ref(occ, start, goal)
    sp = csgraph_costs(occ, start)[goal[1], goal[0]]
    if occ[goal[1], goal[0]] != 0:
        sp = math.inf
    if math.isinf(ref_cost):
        assert not path.found and math.isinf(path.cost) and math.isinf(sp)
        assert path.cells.shape == (0, 2)
        return
    assert path.found
    assert math.isclose(path.cost / RES, ref_cost, rel_tol=0, abs_tol=TOL)
    assert math.isclose(ref_cost, sp, rel_tol=0, abs_tol=TOL)
    check_path(occ, path, start, goal)
    assert path.goal_index == -1
    # points(): the cell centres in world coordinates
    pts = gs.points(path)
    assert pts.shape == (len(path.cells), 2)
    np.testing.assert_allclose(pts, gs.frame.cells_to_world(path.cells))
    assert len(ref_path) >= 1


@settings(max_examples=200, deadline=None)
@given(queries(), st.floats(0.0, 1.5), st.booleans())
def test_astar_within_a_cost_bound(q, frac: float, with_field: bool) -> None:
    """``max_cost``: the same path when it costs at most that, else none (the
    reference's cost decides), with the octile heuristic or a cost field."""
    occ, start, goal = q
    ny, nx = occ.shape
    gs = searcher(nx, ny)
    ref_cost, _ = astar_ref(occ, start, goal)
    if math.isinf(ref_cost):
        ref_cost = 10.0 * (nx + ny)
    bound = frac * ref_cost * RES
    field = gs.cost_field(occ, goal) if with_field and occ[goal[1], goal[0]] == 0 else None
    free = gs.astar(occ, start, goal, field)
    path = gs.astar(occ, start, goal, field, max_cost=bound)
    if free.found and free.cost <= bound:
        assert path.found and path.cost == free.cost
        assert np.array_equal(path.cells, free.cells)
    else:
        assert not path.found and path.cells.shape == (0, 2)


@st.composite
def multi_queries(draw: st.DrawFn):
    occ = draw(grids())
    (start,) = cells(draw, occ, 1)
    k = draw(st.integers(1, 30))  # <= 8 free goals: exact heuristic; more: bounding box
    goals = cells(draw, occ, k)
    if draw(st.booleans()):
        occ[start[1], start[0]] = 0
    for gx, gy in goals:
        if draw(st.integers(0, 3)):  # most goals free, some blocked
            occ[gy, gx] = 0
    if k > 1 and draw(st.booleans()):
        goals.append(goals[0])  # a duplicate
    return occ, start, np.array(goals, dtype=np.int64)


@settings(max_examples=200, deadline=None)
@given(multi_queries())
def test_astar_multi_is_min_over_single_searches(q) -> None:
    occ, start, goals = q
    ny, nx = occ.shape
    gs = searcher(nx, ny)
    path = gs.astar_multi(occ, start, goals)
    grid = RefGrid(occ)
    ref_cost, _ = astar_multi_ref(grid, start, goals)
    singles = [gs.astar(occ, start, (int(x), int(y))).cost for x, y in goals]
    assert math.isclose(min(singles), ref_cost * RES, rel_tol=0, abs_tol=TOL) or (
        math.isinf(ref_cost) and math.isinf(min(singles))
    )
    if math.isinf(ref_cost):
        assert not path.found and path.goal_index == -1 and path.cells.shape == (0, 2)
        return
    assert path.found
    assert math.isclose(path.cost / RES, ref_cost, rel_tol=0, abs_tol=TOL)
    j = path.goal_index
    assert 0 <= j < len(goals)
    goal = tuple(int(v) for v in goals[j])
    assert occ[goal[1], goal[0]] == 0
    assert math.isclose(singles[j], path.cost, rel_tol=0, abs_tol=TOL)
    # a duplicated goal reports its first index
    assert j == min(i for i in range(len(goals)) if tuple(goals[i]) == goal)
    check_path(occ, path, start, goal)


@settings(max_examples=150, deadline=None)
@given(grids(), st.data())
def test_cost_field_matches_scipy(occ, data) -> None:
    ny, nx = occ.shape
    (start,) = cells(data.draw, occ, 1)
    if data.draw(st.booleans()):
        occ[start[1], start[0]] = 0
    gs = searcher(nx, ny)
    field = gs.cost_field(occ, start, dtype=np.float64)
    assert field.shape == (ny, nx) and field.dtype == np.float64
    ref = csgraph_costs(occ, start)
    ref[occ != 0] = math.inf
    assert np.array_equal(np.isinf(field), np.isinf(ref))
    fin = np.isfinite(ref)
    np.testing.assert_allclose(field[fin] / RES, ref[fin], rtol=0, atol=TOL)
    # the default float32 field: the same costs rounded down (a lower bound)
    f32 = gs.cost_field(occ, start)
    assert f32.dtype == np.float32 and np.array_equal(np.isinf(f32), np.isinf(ref))
    assert np.all(f32[fin].astype(np.float64) <= field[fin])
    np.testing.assert_allclose(f32[fin], field[fin], rtol=3e-7, atol=0)  # 2**-22 + 2**-24
    # and with a cost bound (in metres)
    max_cost = data.draw(st.floats(0.0, 12.0))
    bounded = gs.cost_field(occ, start, max_cost=max_cost, dtype=np.float64)
    keep = fin & (ref * RES <= max_cost - 1e-9)
    drop = ~fin | (ref * RES > max_cost + 1e-9)
    np.testing.assert_allclose(bounded[keep], field[keep], rtol=0, atol=TOL)
    assert np.all(np.isinf(bounded[drop]))


@settings(max_examples=150, deadline=None)
@given(grids(), st.data())
def test_costs_to_equals_the_field_at_those_cells(occ, data) -> None:
    ny, nx = occ.shape
    (start,) = cells(data.draw, occ, 1)
    if data.draw(st.booleans()):
        occ[start[1], start[0]] = 0
    targets = np.array(cells(data.draw, occ, data.draw(st.integers(1, 12))), np.int64)
    targets = np.concatenate([targets, targets[:2]])  # duplicates
    for t in targets[: len(targets) // 2]:
        occ[t[1], t[0]] = 0  # mostly free targets, some maybe blocked
    max_cost = data.draw(st.sampled_from([math.inf, 0.0, 1.0, 3.3]))
    gs = searcher(nx, ny)
    field = gs.cost_field(occ, start, max_cost=max_cost, dtype=np.float64)
    e0 = gs.expansions
    got = gs.costs_to(occ, start, targets, max_cost=max_cost)
    assert got.dtype == np.float64 and got.shape == (len(targets),)
    assert np.array_equal(got, field[targets[:, 1], targets[:, 0]])
    assert gs.expansions - e0 <= np.isfinite(field).sum() + len(targets)


def test_costs_to_checks_its_cells() -> None:
    gs = searcher(5, 4)
    occ = np.zeros((4, 5), np.int16)
    assert gs.costs_to(occ, (0, 0), np.empty((0, 2), np.int64)).shape == (0,)
    with pytest.raises(ValueError, match="outside"):
        gs.costs_to(occ, (0, 0), np.array([[5, 0]]))
    with pytest.raises(ValueError, match=r"\(k, 2\)"):
        gs.costs_to(occ, (0, 0), np.array([1, 2, 3]))
    with pytest.raises(TypeError):
        gs.costs_to(occ, (0, 0), np.array([[0.5, 1.0]]))
    # it stops once every target is reached: far fewer expansions than the field
    big = searcher(40, 40)
    e0 = big.expansions
    assert big.costs_to(np.zeros((40, 40), np.int16), (0, 0), np.array([[1, 1]]))[0] == RES * SQRT2
    assert big.expansions - e0 < 40


def test_buffers_reused_across_many_grids_and_calls() -> None:
    """Many consecutive mixed searches on one GridSearch, each checked: no stale state."""
    rng = np.random.default_rng(7)
    nx, ny = 23, 17
    gs = GridSearch(GridFrame(0.0, 0.0, RES, nx, ny))
    for it in range(300):
        occ = (rng.random((ny, nx)) < rng.uniform(0.0, 0.5)).astype(np.int16)
        s = (int(rng.integers(nx)), int(rng.integers(ny)))
        t = (int(rng.integers(nx)), int(rng.integers(ny)))
        occ[s[1], s[0]] = 0
        if it % 5:
            occ[t[1], t[0]] = 0
        ref = csgraph_costs(occ, s)
        ref[occ != 0] = math.inf
        kind = it % 3
        if kind == 0:
            p = gs.astar(occ, s, t)
            assert math.isclose(p.cost / RES, ref[t[1], t[0]], abs_tol=TOL) or (
                math.isinf(p.cost) and math.isinf(ref[t[1], t[0]])
            )
            if p.found:
                check_path(occ, p, s, t)
        elif kind == 1:
            goals = rng.integers(0, [nx, ny], size=(int(rng.integers(1, 15)), 2))
            p = gs.astar_multi(occ, s, goals)
            best = ref[goals[:, 1], goals[:, 0]].min()
            assert math.isclose(p.cost / RES, best, abs_tol=TOL) or (
                math.isinf(p.cost) and math.isinf(best)
            )
        else:
            f = gs.cost_field(occ, s, dtype=np.float32 if it % 2 else np.float64)
            assert np.array_equal(np.isinf(f), np.isinf(ref))
            rtol = 3e-7 if it % 2 else 0.0  # float32: rounded down by at most 2**-22 + 2**-24
            fin = np.isfinite(ref)
            np.testing.assert_allclose(f[fin] / RES, ref[fin], rtol=rtol, atol=TOL)
    assert gs.calls == 300
    assert gs.expansions > 0


def test_stamp_wraparound_resets_buffers() -> None:
    rng = np.random.default_rng(3)
    gs = GridSearch(GridFrame(0.0, 0.0, 1.0, 12, 9))
    for _ in range(4):  # leave marks of stamps 1..4 in the buffers
        gs.astar(np.zeros((9, 12), np.int16), (0, 0), (11, 8))
    gs._stamp = search_mod.STAMP_LIMIT - 3
    for i in range(8):
        occ = (rng.random((9, 12)) < 0.3).astype(np.int16)
        occ[4, : 6 + i] = 1  # a wall the early, obstacle-free searches went through
        occ[0, 0] = occ[8, 11] = 0
        p = gs.astar(occ, (0, 0), (11, 8))
        ref, _ = astar_ref(occ, (0, 0), (11, 8))
        assert math.isclose(p.cost, ref, abs_tol=TOL) or (math.isinf(p.cost) and math.isinf(ref))
        np.testing.assert_allclose(
            gs.cost_field(occ, (0, 0), dtype=np.float64), dijkstra_ref(occ, (0, 0))
        )
    assert gs._stamp < 20  # it wrapped


# -- hand-written cases and the wrapper's checks ---------------------------------------------


def test_simple_cases() -> None:
    gs = GridSearch(GridFrame(10.0, -3.0, 0.5, 6, 5))
    occ = np.zeros((5, 6), np.int16)
    p = gs.astar(occ, (2, 2), (2, 2))
    assert p.found and p.cost == 0.0 and p.cells.tolist() == [[2, 2]]
    p = gs.astar(occ, (0, 0), (5, 4))
    assert math.isclose(p.cost, 0.5 * (1 + 4 * SQRT2))
    # no corner cutting: a diagonal between two blocked orthogonal cells is forbidden
    occ2 = np.zeros((2, 2), np.int16)
    occ2[0, 1] = 1
    gs2 = GridSearch(GridFrame(0.0, 0.0, 1.0, 2, 2))
    assert gs2.astar(occ2, (0, 0), (1, 1)).cost == 2.0
    occ2[1, 0] = 1
    assert not gs2.astar(occ2, (0, 0), (1, 1)).found
    # blocked start / goal
    occ[2, 2] = 1
    assert not gs.astar(occ, (2, 2), (0, 0)).found
    assert not gs.astar(occ, (0, 0), (2, 2)).found
    assert not gs.astar(occ, (2, 2), (2, 2)).found
    assert np.all(np.isinf(gs.cost_field(occ, (2, 2))))
    # a wall splitting the grid
    occ[:, 3] = 1
    p = gs.astar(occ, (0, 0), (5, 0))
    assert not p.found and p.cells.shape == (0, 2) and p.goal_index == -1
    # multi-goal with every goal blocked or unreachable, and with an empty goal list
    assert not gs.astar_multi(occ, (0, 0), np.array([[3, 0], [5, 4]])).found
    assert not gs.astar_multi(occ, (0, 0), np.empty((0, 2), np.int64)).found
    p = gs.astar_multi(occ, (0, 0), np.array([[5, 4], [0, 0], [1, 1]]))
    assert p.found and p.cost == 0.0 and p.goal_index == 1


def test_input_validation_and_conversion() -> None:
    gs = GridSearch(GridFrame(0.0, 0.0, 1.0, 5, 4))
    occ = np.zeros((4, 5), np.int16)
    for bad in [(-1, 0), (5, 0), (0, 4), (0, -1)]:
        with pytest.raises(ValueError, match="outside"):
            gs.astar(occ, bad, (0, 0))
        with pytest.raises(ValueError, match="outside"):
            gs.astar(occ, (0, 0), bad)
        with pytest.raises(ValueError, match="outside"):
            gs.cost_field(occ, bad)
        with pytest.raises(ValueError, match="outside"):
            gs.astar_multi(occ, (0, 0), np.array([[1, 1], bad]))
    with pytest.raises(ValueError, match="shape"):
        gs.astar(np.zeros((5, 4), np.int16), (0, 0), (1, 1))
    with pytest.raises(ValueError, match=r"\(k, 2\)"):
        gs.astar_multi(occ, (0, 0), np.array([1, 2, 3]))
    with pytest.raises(TypeError):
        gs.astar(occ, (0.5, 0), (1, 1))
    with pytest.raises(TypeError):
        gs.astar_multi(occ, (0, 0), np.array([[1.5, 1.0]]))
    # goals as a list of tuples
    assert gs.astar_multi(occ, (0, 0), [(4, 3), (1, 0)]).goal_index == 1
    # numpy integers are fine
    assert gs.astar(occ, (np.int64(0), np.int32(0)), (np.int16(4), 3)).found
    # the common path makes no copy
    assert gs._check_occ(occ) is occ
    # other dtypes are converted by "!= 0", never by a wrapping cast
    wide = np.zeros((4, 5), np.int32)
    wide[:, 2] = 65536
    assert gs._check_occ(wide).dtype == np.int16
    assert not gs.astar(wide, (0, 0), (4, 0)).found
    assert not gs.astar(wide.astype(bool), (0, 0), (4, 0)).found
    assert not gs.astar(wide.astype(np.float64), (0, 0), (4, 0)).found
    # non-contiguous int16 input
    big = np.zeros((8, 10), np.int16)
    big[0:6:2, 4] = 1  # view[0:3, 2]: a wall with a gap at the top
    view = big[::2, ::2]
    assert not view.flags.c_contiguous
    ref, _ = astar_ref(view, (0, 0), (4, 3))
    assert math.isclose(gs.astar(view, (0, 0), (4, 3)).cost, ref)


def test_deterministic_and_counters() -> None:
    rng = np.random.default_rng(11)
    occ = (rng.random((30, 30)) < 0.25).astype(np.int16)
    occ[0, 0] = occ[29, 29] = 0
    a = GridSearch(GridFrame(0.0, 0.0, 1.0, 30, 30))
    b = GridSearch(GridFrame(0.0, 0.0, 1.0, 30, 30))
    b.cost_field(occ, (3, 3))  # different history
    pa = a.astar(occ, (0, 0), (29, 29))
    pb = b.astar(occ, (0, 0), (29, 29))
    assert pa.cost == pb.cost and np.array_equal(pa.cells, pb.cells)
    assert a.calls == 1 and b.calls == 2
    e = a.expansions
    a.astar(occ, (0, 0), (29, 29))
    assert a.expansions == 2 * e and a.calls == 2


def test_astar_multi_many_goals_on_larger_grids() -> None:
    """Bounding-box heuristic (> EXACT_GOALS_MAX goals): still the exact minimum."""
    rng = np.random.default_rng(5)
    nx, ny = 60, 45
    gs = GridSearch(GridFrame(0.0, 0.0, RES, nx, ny))
    for _ in range(60):
        occ = (rng.random((ny, nx)) < rng.uniform(0.1, 0.4)).astype(np.int16)
        s = (int(rng.integers(nx)), int(rng.integers(ny)))
        occ[s[1], s[0]] = 0
        k = int(rng.integers(9, 40))
        if rng.random() < 0.5:  # a cluster (like the ring of observation cells)
            c = rng.integers(0, [nx, ny])
            goals = np.clip(c + rng.integers(-6, 7, size=(k, 2)), 0, [nx - 1, ny - 1])
        else:
            goals = rng.integers(0, [nx, ny], size=(k, 2))
        ref = csgraph_costs(occ, s)
        ref[occ != 0] = math.inf
        best = ref[goals[:, 1], goals[:, 0]].min()
        p = gs.astar_multi(occ, s, goals)
        if math.isinf(best):
            assert not p.found
            continue
        assert math.isclose(p.cost / RES, best, rel_tol=0, abs_tol=TOL)
        check_path(occ, p, s, tuple(goals[p.goal_index]))


@settings(max_examples=200, deadline=None)
@given(queries(), st.integers(0, 2**32 - 1))
def test_guided_astar_with_a_freer_grids_field_is_exact(q, seed) -> None:
    """A* guided by the cost field of a grid with fewer blocked cells (the planner's
    "obstacle removed" grid) returns the reference cost, or no path when there is none."""
    occ, start, goal = q
    ny, nx = occ.shape
    gs = searcher(nx, ny)
    rng = np.random.default_rng(seed)
    freer = occ.copy()
    freer[rng.random(occ.shape) < 0.5] = 0  # unblock about half of the blocked cells
    freer[goal[1], goal[0]] = occ[goal[1], goal[0]]
    h = gs.cost_field(freer, goal)
    path = gs.astar(occ, start, goal, heuristic=h)
    ref_cost, _ = astar_ref(occ, start, goal)
    if math.isinf(ref_cost):
        assert not path.found
        return
    assert path.found
    assert math.isclose(path.cost / RES, ref_cost, rel_tol=0, abs_tol=1e-7)
    check_path(occ, path, start, goal)
    # The exact field of the same grid makes the search expand only near the path.
    exact = gs.cost_field(occ, goal)
    before = gs.expansions
    again = gs.astar(occ, start, goal, heuristic=exact)
    assert math.isclose(again.cost, path.cost, abs_tol=1e-9)
    assert gs.expansions - before <= 9 * len(again.cells)


def test_guided_astar_rejects_a_wrong_field() -> None:
    gs = searcher(5, 4)
    occ = np.zeros((4, 5), np.int16)
    with pytest.raises(ValueError):
        gs.astar(occ, (0, 0), (4, 3), heuristic=np.zeros((5, 4)))


# -- the documented expansion order, replayed in plain Python ----------------------------------

_MOVES = ((1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (-1, 1), (-1, -1), (1, -1))


def ordered_search(
    occ: np.ndarray, start: tuple[int, int], goal: tuple[int, int] | None
) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """The kernels' search as specified: open cells popped by ``(f asc, g desc, cell asc)``
    (any exact priority queue pops that total order in the same sequence; here a lazy
    ``heapq``), neighbours E N W S NE NW SW SE, float64 sums ``g + 1`` / ``g + sqrt(2)``,
    the octile heuristic ``(dx - dy) + sqrt(2) dy``; ``goal`` None: Dijkstra.

    Returns the float64 ``g`` of every expanded cell (inf elsewhere) and the path to
    ``goal`` by the parents (empty without a goal or a path).
    """
    import heapq

    ny, nx = occ.shape
    g = np.full((ny, nx), math.inf)
    closed = np.zeros((ny, nx), bool)
    parent: dict[tuple[int, int], tuple[int, int]] = {}

    def h(x: int, y: int) -> float:
        if goal is None:
            return 0.0
        dx, dy = abs(goal[0] - x), abs(goal[1] - y)
        return (dx - dy) + SQRT2 * dy if dx > dy else (dy - dx) + SQRT2 * dx

    def free(x: int, y: int) -> bool:
        return 0 <= x < nx and 0 <= y < ny and occ[y, x] == 0

    sx, sy = start
    if not free(sx, sy) or (goal is not None and not free(*goal)):
        return np.full((ny, nx), math.inf), []
    best = {start: 0.0}
    heap = [(h(sx, sy), -0.0, sy * nx + sx)]
    while heap:
        _, ng, c = heapq.heappop(heap)
        x, y = c % nx, c // nx
        if closed[y, x] or -ng != best[(x, y)]:
            continue  # a stale entry: the indexed heap would have updated it
        closed[y, x] = True
        gc = g[y, x] = best[(x, y)]
        if (x, y) == goal:
            path = [(x, y)]
            while path[-1] != start:
                path.append(parent[path[-1]])
            return g, path[::-1]
        for d, (dx, dy) in enumerate(_MOVES):
            bx, by = x + dx, y + dy
            if not free(bx, by) or closed[by, bx]:
                continue
            if d >= 4 and not (free(x + dx, y) and free(x, y + dy)):
                continue
            cand = gc + (1.0 if d < 4 else SQRT2)
            if cand < best.get((bx, by), math.inf):
                best[(bx, by)] = cand
                parent[(bx, by)] = (x, y)
                heapq.heappush(heap, (cand + h(bx, by), -cand, by * nx + bx))
    return g, []


@settings(max_examples=120, deadline=None)
@given(queries())
def test_kernels_follow_the_documented_order_exactly(q) -> None:
    """Same path cell for cell and the same float64 costs bit for bit as the ordered
    replay: the heap's shape and code are free, the results are not."""
    occ, start, goal = q
    ny, nx = occ.shape
    gs = searcher(nx, ny)
    _, path = ordered_search(occ, start, goal)
    got = gs.astar(occ, start, goal)
    assert [tuple(int(v) for v in c) for c in got.cells] == path
    field, _ = ordered_search(occ, start, None)
    assert np.array_equal(gs.cost_field(occ, start, dtype=np.float64), field * RES)
