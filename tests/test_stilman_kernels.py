"""The two kernels that make ``stilman``'s manipulation search cheap decide what the
slow paths they replace decided.

* :class:`snamo.grid.reach.Reach` (the release test, a flood) against a plain-Python
  breadth-first search written here (attach to the nearest free cell of the 2-ring,
  8-connected moves without corner cutting), and against the A* it replaced
  (:func:`snamo.planners.transit.attach` + :meth:`GridSearch.astar_multi`).
* :class:`snamo.planners.context.Screen` (the sweep rule's screen) against GEOS's
  ``intersects`` and ``dwithin`` on the same geometry, touching cases included (those
  the kernel leaves undecided and hands to GEOS).
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
import shapely
from hypothesis import example, given, settings
from hypothesis import strategies as st

from snamo.grid.frame import GridFrame
from snamo.grid.occupancy import EntityMask, OccupancyGrid
from snamo.grid.reach import Reach
from snamo.grid.search import GridSearch
from snamo.planners.context import ExactIndex, Screen
from snamo.planners.transit import attach
from snamo.world.knowledge import Knowledge
from snamo.world.world import Wall, World

# -- an independent reference of the release test ------------------------------------


def _ref_reachable(blocked, xmin, ymin, res, point, goal, target) -> bool:
    """Plain Python: attach ``point`` and ``goal`` to the nearest free cell of their cell's
    2-ring (own cell first; ties: the least ix, then iy), flood from the point."""
    ny, nx = len(blocked), len(blocked[0])

    def cell_of(px, py):
        fx = min(max((px - xmin) / res, 0.0), nx - 1.0)
        fy = min(max((py - ymin) / res, 0.0), ny - 1.0)
        return math.floor(fx), math.floor(fy)

    def attached(px, py):
        ix, iy = cell_of(px, py)
        if not blocked[iy][ix]:
            return (ix, iy)
        best = None
        for dx in range(-2, 3):
            for dy in range(-2, 3):
                cx, cy = ix + dx, iy + dy
                if (dx or dy) and 0 <= cx < nx and 0 <= cy < ny and not blocked[cy][cx]:
                    d = math.hypot(xmin + (cx + 0.5) * res - px, ymin + (cy + 0.5) * res - py)
                    if best is None or (d, cx, cy) < best:
                        best = (d, cx, cy)
        return None if best is None else (best[1], best[2])

    start = attached(*point)
    if start is None:
        return False
    goals = set()
    if not blocked[target[1]][target[0]]:
        goals.add(tuple(target))
    g = attached(*goal)
    if g is not None:
        goals.add(g)
    if not goals:
        return False
    seen = {start}
    todo = deque([start])
    while todo:
        cx, cy = todo.popleft()
        if (cx, cy) in goals:
            return True
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                x, y = cx + dx, cy + dy
                if (dx or dy) and 0 <= x < nx and 0 <= y < ny and (x, y) not in seen:
                    if blocked[y][x]:
                        continue
                    if dx and dy and (blocked[cy][x] or blocked[y][cx]):
                        continue
                    seen.add((x, y))
                    todo.append((x, y))
    return False


@st.composite
def _release_case(draw):
    nx = draw(st.integers(3, 14))
    ny = draw(st.integers(3, 14))
    density = draw(st.sampled_from([0.0, 0.2, 0.35, 0.5]))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    base = (rng.random((ny, nx)) < density).astype(np.int16) * draw(st.integers(1, 3))
    mw = draw(st.integers(0, 5))
    mh = draw(st.integers(0, 5))
    ix0 = draw(st.integers(0, nx - 1))
    iy0 = draw(st.integers(0, ny - 1))
    mw, mh = min(mw, nx - ix0), min(mh, ny - iy0)
    mask = rng.random((mh, mw)) < 0.7
    res = draw(st.sampled_from([0.1, 0.15, 1.0]))
    pts = draw(
        st.lists(
            st.tuples(st.floats(-0.5, nx * res + 0.5), st.floats(-0.5, ny * res + 0.5)),
            min_size=2,
            max_size=2,
        )
    )
    target = (draw(st.integers(0, nx - 1)), draw(st.integers(0, ny - 1)))
    return base, EntityMask(ix0, iy0, np.ascontiguousarray(mask)), res, pts[0], pts[1], target


def _blocked(base, m: EntityMask):
    b = base != 0
    h, w = m.mask.shape
    b[m.iy0 : m.iy0 + h, m.ix0 : m.ix0 + w] |= m.mask
    return b.tolist()


@settings(max_examples=max(20, settings.default.max_examples))
@given(_release_case())
@example(  # a wall with a diagonal gap only: no corner cutting, so no way through
    (
        np.array([[0, 0, 1, 0], [0, 1, 0, 0], [1, 0, 0, 0], [0, 0, 0, 0]], dtype=np.int16),
        EntityMask(3, 0, np.zeros((0, 0), dtype=bool)),
        1.0,
        (0.5, 0.5),
        (3.5, 3.5),
        (3, 3),
    )
)
def test_release_flood_matches_a_plain_bfs(case) -> None:
    base, m, res, point, goal, target = case
    ny, nx = base.shape
    reach = Reach(GridFrame(0.0, 0.0, res, nx, ny))
    got = reach.reachable(base, m, point, goal, target)
    assert got == _ref_reachable(_blocked(base, m), 0.0, 0.0, res, point, goal, target)
    # the stamps: a second test on the same buffers answers the same
    assert reach.reachable(base, m, point, goal, target) == got


def test_the_diagonal_gap_example_is_closed_and_a_free_world_open() -> None:
    base = np.array([[0, 0, 1, 0], [0, 1, 0, 0], [1, 0, 0, 0], [0, 0, 0, 0]], dtype=np.int16)
    empty = EntityMask(0, 0, np.zeros((0, 0), dtype=bool))
    reach = Reach(GridFrame(0.0, 0.0, 1.0, 4, 4))
    assert not reach.reachable(base, empty, (0.5, 0.5), (3.5, 3.5), (3, 3))
    assert reach.reachable(np.zeros_like(base), empty, (0.5, 0.5), (3.5, 3.5), (3, 3))
    # the mask closes what base leaves open
    wall = EntityMask(2, 0, np.ones((4, 1), dtype=bool))
    assert not reach.reachable(np.zeros_like(base), wall, (0.5, 0.5), (3.5, 3.5), (3, 3))


def _ref_component(blocked, cell) -> set[tuple[int, int]]:
    """Plain Python: the cells joined to ``cell`` (8-connected, no corner cutting)."""
    ny, nx = len(blocked), len(blocked[0])
    if blocked[cell[1]][cell[0]]:
        return set()
    seen = {tuple(cell)}
    todo = deque([tuple(cell)])
    while todo:
        cx, cy = todo.popleft()
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                x, y = cx + dx, cy + dy
                if (dx or dy) and 0 <= x < nx and 0 <= y < ny and (x, y) not in seen:
                    if blocked[y][x] or (dx and dy and (blocked[cy][x] or blocked[y][cx])):
                        continue
                    seen.add((x, y))
                    todo.append((x, y))
    return seen


@settings(max_examples=max(20, settings.default.max_examples))
@given(_release_case(), st.integers(0, 13), st.integers(0, 13))
def test_target_component_and_the_release_test_with_it_match_a_plain_bfs(case, cx, cy) -> None:
    """The release test's region (Stilman's target component, in the grid before the
    move: ``base`` alone): a flood from a cell, and a release reaching any free cell
    of it, or the target or the goal, with the moved entity's mask added."""
    base, m, res, point, goal, target = case
    ny, nx = base.shape
    cell = (min(cx, nx - 1), min(cy, ny - 1))
    reach = Reach(GridFrame(0.0, 0.0, res, nx, ny))
    region = reach.component(base, cell)
    want = _ref_component((base != 0).tolist(), cell)
    got = {(int(i % nx), int(i // nx)) for i in np.flatnonzero(region.cells)}
    assert got == want and region.count == len(want)
    blocked = _blocked(base, m)
    ok = _ref_reachable(blocked, 0.0, 0.0, res, point, goal, target)
    if not ok:  # else: the point's component holds a free cell of the region
        for t in want:
            if not blocked[t[1]][t[0]] and _ref_reachable(blocked, 0.0, 0.0, res, point, goal, t):
                ok = True
                break
    assert reach.reachable(base, m, point, goal, target, region) == ok


@settings(max_examples=max(10, settings.default.max_examples // 2))
@given(_release_case())
def test_release_flood_matches_the_astar_it_replaced(case) -> None:
    base, m, res, point, goal, target = case
    ny, nx = base.shape
    frame = GridFrame(0.0, 0.0, res, nx, ny)
    grid = OccupancyGrid(frame, 0.0)
    grid.occ[:] = np.asarray(_blocked(base, m), dtype=np.int16)
    a = attach(grid, *point)
    want = False
    if a is not None:
        g = attach(grid, *goal)
        ends = np.array([target, g if g is not None else target], dtype=np.int64)
        want = GridSearch(frame).astar_multi(grid.occ, a, ends).found
    assert Reach(frame).reachable(base, m, point, goal, target) == want


# -- the sweep screen against GEOS -----------------------------------------------------


def _index(polys) -> ExactIndex:
    """An index whose entity ``i`` is ``polys[i]`` (walls: any shape)."""
    world = World(
        bounds=(-20.0, -20.0, 20.0, 20.0),
        walls=tuple(Wall(f"w{i}", p) for i, p in enumerate(polys)),
    )
    return ExactIndex(Knowledge.seeded(world, "everything", frozenset(), frozenset()), 0.3)


_coord = st.floats(-3.0, 3.0, allow_nan=False).map(lambda v: round(v, 1))


@st.composite
def _convex(draw, lo=3, hi=7):
    pts = draw(st.lists(st.tuples(_coord, _coord), min_size=lo, max_size=hi))
    h = shapely.convex_hull(shapely.multipoints(pts))
    if not isinstance(h, shapely.Polygon) or h.area < 1e-6:
        return shapely.box(-0.5, -0.5, 0.5, 0.5)
    return h


@st.composite
def _pieces(draw):
    polys = draw(st.lists(_convex(), min_size=1, max_size=4))
    if draw(st.booleans()):  # a non-convex one (an L), always handed to GEOS
        polys.append(shapely.Polygon([(0, 0), (2, 0), (2, 0.5), (0.5, 0.5), (0.5, 2), (0, 2)]))
    return polys


@settings(max_examples=max(20, settings.default.max_examples))
@given(_pieces(), st.lists(_convex(), min_size=1, max_size=4), st.integers(-1, 2))
@example(  # touching along an edge, and at a corner: GEOS says they meet
    [shapely.box(0, 0, 1, 1)], [shapely.box(1, 0, 2, 1), shapely.box(1, 1, 2, 2)], -1
)
def test_sweep_screen_decides_as_geos_intersects(pieces, rings, exclude) -> None:
    index = _index(pieces)
    arrays = [np.asarray(r.exterior.coords, dtype=np.float64)[:-1] for r in rings]
    ring_at = np.concatenate([[0], np.cumsum([len(a) for a in arrays])]).astype(np.int64)
    got = Screen(index).sweeps_clear(np.concatenate(arrays), ring_at, exclude)
    want = [not any(i != exclude and r.intersects(p) for i, p in enumerate(pieces)) for r in rings]
    assert got.tolist() == want


@settings(max_examples=max(20, settings.default.max_examples))
@given(
    _pieces(),
    st.lists(st.tuples(_coord, _coord, _coord, _coord), min_size=1, max_size=4),
    st.sampled_from([0.0, 0.3, 0.5]),
    st.integers(-1, 2),
)
@example([shapely.box(0, 0, 1, 1)], [(1.5, -1.0, 1.5, 2.0), (0.5, 1.5, 0.5, 1.5)], 0.5, -1)
def test_segment_screen_decides_as_geos_dwithin(pieces, segs, d, exclude) -> None:
    index = _index(pieces)
    ends = np.array(segs, dtype=np.float64)
    got = Screen(index).segments_clear(ends, exclude, d)
    lines = [shapely.LineString([(a, b), (c, e)]) for a, b, c, e in segs]
    want = [
        not any(i != exclude and shapely.dwithin(ln, p, d) for i, p in enumerate(pieces))
        for ln in lines
    ]
    assert got.tolist() == want
