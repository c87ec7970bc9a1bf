"""The people's layer kernels (snamo.grid.kernels.proxemics) against independent
references: the personal-space cost painted cell by cell in numpy, and the weighted
grid search against a plain Dijkstra written here (nothing imported from the kernels
it checks)."""

from __future__ import annotations

import heapq
import itertools
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from snamo.grid.frame import GridFrame
from snamo.grid.kernels import proxemics as K
from snamo.grid.search import GridSearch


def reference_paint(shape, x0, y0, res, rows, peak):
    """Cell by cell: the cost ``peak * exp(-s^2 / (2 sigma^2))`` of the surface distance
    ``s`` with ``sigma`` half the reach ``base + lobe * max(0, cos)^2``; inside below it."""
    ny, nx = shape
    cost = np.zeros(shape)
    inside = np.zeros(shape, bool)
    for iy in range(ny):
        for ix in range(nx):
            cx, cy = x0 + (ix + 0.5) * res, y0 + (iy + 0.5) * res
            for px, py, hx, hy, rad, base, lobe in rows:
                dx, dy = cx - px, cy - py
                d = math.hypot(dx, dy)
                c = max(0.0, (dx * hx + dy * hy) / d) if d > 0 else 0.0
                reach = base + lobe * c * c
                s = max(0.0, d - rad)
                if s < 2.0 * reach:
                    cost[iy, ix] = max(cost[iy, ix], peak * math.exp(-0.5 * (2 * s / reach) ** 2))
                inside[iy, ix] |= s < reach
    return cost, inside


def reference_weighted(occ, cost, start, goal):
    """Dijkstra with the same moves: 8-connected, no corner cutting, a move costs its
    length times 1 + the mean of the two cells' costs."""
    ny, nx = occ.shape
    dist = {start: 0.0}
    heap = [(0.0, start)]
    done = set()
    while heap:
        d, (x, y) = heapq.heappop(heap)
        if (x, y) in done:
            continue
        done.add((x, y))
        if (x, y) == goal:
            return d
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                if dx == dy == 0:
                    continue
                a, b = x + dx, y + dy
                if not (0 <= a < nx and 0 <= b < ny) or occ[b, a]:
                    continue
                if dx and dy and (occ[y, a] or occ[b, x]):
                    continue
                step = math.sqrt(2.0) if dx and dy else 1.0
                nd = d + step * (1.0 + 0.5 * (cost[y, x] + cost[b, a]))
                if nd < dist.get((a, b), math.inf):
                    dist[(a, b)] = nd
                    heapq.heappush(heap, (nd, (a, b)))
    return math.inf


people = st.tuples(
    st.floats(-1.0, 3.0),
    st.floats(-1.0, 3.0),
    st.floats(-math.pi, math.pi),
    st.floats(0.15, 0.35),
    st.floats(0.2, 1.0),
    st.sampled_from([0.0, 0.0, 0.5, 1.2]),
)


@settings(max_examples=max(5, settings.default.max_examples // 5))
@given(st.lists(people, min_size=1, max_size=3))
def test_painted_layer_equals_the_reference(ps) -> None:
    rows = np.array(
        [(x, y, math.cos(a), math.sin(a), r, b, lobe) for x, y, a, r, b, lobe in ps], np.float64
    )
    shape, x0, y0, res = (24, 30), -0.5, -0.4, 0.1
    cost = np.zeros(shape, np.float32)
    inside = np.zeros(shape, np.int16)
    win = K.paint_kernel(cost, inside, x0, y0, res, rows, 3.0)
    ref_cost, ref_inside = reference_paint(shape, x0, y0, res, rows, 3.0)
    np.testing.assert_allclose(cost, ref_cost, rtol=1e-5, atol=1e-6)
    # a cell on the outline may go either way by rounding: compare away from it
    assert np.count_nonzero((inside != 0) != ref_inside) <= 2
    ix0, iy0, ix1, iy1 = win
    outside = np.ones(shape, bool)
    outside[iy0:iy1, ix0:ix1] = False
    assert not cost[outside].any(), "painted outside the returned window"


def test_a_standing_person_is_round_a_walking_one_reaches_further_ahead() -> None:
    shape, res = (41, 41), 0.1
    for lobe, ahead_more in ((0.0, False), (1.0, True)):
        cost = np.zeros(shape, np.float32)
        inside = np.zeros(shape, np.int16)
        K.paint_kernel(
            cost, inside, 0.0, 0.0, res, np.array([[2.05, 2.05, 1, 0, 0.25, 0.5, lobe]]), 1.0
        )
        row = inside[20]
        ahead = int(np.count_nonzero(row[21:]))
        behind = int(np.count_nonzero(row[:20]))
        assert (ahead > behind + 3) == ahead_more, (ahead, behind)


@settings(max_examples=max(5, settings.default.max_examples // 4))
@given(st.integers(0, 2**31 - 1))
def test_weighted_search_cost_equals_dijkstra(seed: int) -> None:
    rng = np.random.default_rng(seed)
    nx, ny = int(rng.integers(4, 14)), int(rng.integers(4, 14))
    occ = (rng.random((ny, nx)) < 0.25).astype(np.int16)
    cost = (rng.random((ny, nx)) * rng.choice([0.0, 1.0, 4.0])).astype(np.float32)
    free = np.argwhere(occ == 0)
    if len(free) < 2:
        return
    (sy, sx), (gy, gx) = free[rng.choice(len(free), 2, replace=False)]
    search = GridSearch(GridFrame(0.0, 0.0, 0.1, nx, ny))
    path = search.astar_cost(occ, cost, (int(sx), int(sy)), (int(gx), int(gy)))
    ref = reference_weighted(occ, cost.astype(np.float64), (int(sx), int(sy)), (int(gx), int(gy)))
    if math.isinf(ref):
        assert not path.found
        return
    assert path.found
    assert math.isclose(path.cost, 0.1 * ref, rel_tol=1e-9, abs_tol=1e-9)
    cells = path.cells
    assert tuple(cells[0]) == (sx, sy) and tuple(cells[-1]) == (gx, gy)
    # the path's own cost, move by move, is what the search reports
    total = 0.0
    for (ax, ay), (bx, by) in itertools.pairwise(cells):
        assert max(abs(bx - ax), abs(by - ay)) == 1 and occ[by, bx] == 0
        step = math.sqrt(2.0) if ax != bx and ay != by else 1.0
        total += step * (1.0 + 0.5 * (float(cost[ay, ax]) + float(cost[by, bx])))
    assert math.isclose(path.cost, 0.1 * total, rel_tol=1e-9)


def test_a_zero_layer_gives_the_plain_search_cost() -> None:
    rng = np.random.default_rng(3)
    occ = (rng.random((30, 40)) < 0.2).astype(np.int16)
    occ[0, 0] = occ[29, 39] = 0
    search = GridSearch(GridFrame(0.0, 0.0, 0.05, 40, 30))
    plain = search.astar(occ, (0, 0), (39, 29))
    paying = search.astar_cost(occ, np.zeros((30, 40), np.float32), (0, 0), (39, 29))
    assert plain.found == paying.found
    if plain.found:
        assert math.isclose(plain.cost, paying.cost, rel_tol=1e-9)


def test_the_weighted_search_honours_the_expansion_limit() -> None:
    occ = np.zeros((50, 50), np.int16)
    search = GridSearch(GridFrame(0.0, 0.0, 0.1, 50, 50))
    search.expansion_limit = search.expansions + 10
    p = search.astar_cost(occ, np.zeros((50, 50), np.float32), (0, 0), (49, 49))
    assert not p.found and p.timed_out and search.timed_out
