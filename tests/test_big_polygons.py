"""``snamo.geometry.diameter`` against all pairwise distances (an oracle that imports
nothing from snamo), and the sensors' use of it on an outline of many vertices."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from snamo.geometry import diameter


def brute_diameter(v: np.ndarray) -> float:
    best = 0.0
    for i in range(len(v)):
        for j in range(i + 1, len(v)):
            best = max(best, math.hypot(v[i, 0] - v[j, 0], v[i, 1] - v[j, 1]))
    return best


coords = st.floats(-50.0, 50.0, allow_nan=False, allow_infinity=False, width=32)


#: A hull that shapely gives clockwise (found by a seeded numpy search: the orientation
#: test once compared a numpy bool with ``is False``).
CLOCKWISE_HULL = np.array(
    [[0.091477, -0.140873], [-0.437304, 0.053181], [-0.013739, -0.015536],
     [-0.176563, -0.167059], [0.248364, 0.210381], [0.006781, 0.032628],
     [0.16547, 0.398049], [-0.479468, 0.253174], [-0.042659, -0.226273],
     [-0.073323, 0.06875]]
)  # fmt: skip


@example(CLOCKWISE_HULL)
@given(arrays(np.float64, st.tuples(st.integers(1, 40), st.just(2)), elements=coords))
def test_diameter_equals_the_largest_pairwise_distance(v: np.ndarray) -> None:
    assert math.isclose(diameter(v), brute_diameter(v), rel_tol=1e-9, abs_tol=1e-9)


def test_diameter_on_seeded_random_point_sets() -> None:
    rng = np.random.default_rng(1)
    for n in (3, 5, 10, 60):
        for k in range(60):
            v = rng.normal(size=(n, 2)) * rng.uniform(0.1, 10.0)
            if k % 3 == 0:
                v = np.round(v, 1)  # repeated and collinear points
            assert math.isclose(diameter(v), brute_diameter(v), rel_tol=1e-9, abs_tol=1e-9)


def test_diameter_of_collinear_and_repeated_points() -> None:
    assert diameter(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]])) == math.sqrt(8.0)
    assert diameter(np.array([[1.0, 2.0], [1.0, 2.0]])) == 0.0
    assert diameter(np.zeros((0, 2))) == 0.0


def test_a_sensor_entity_of_many_vertices_takes_linear_memory() -> None:
    """A wall of 60,000 vertices: all pairwise distances would need 58 GB."""
    from shapely.geometry import Polygon

    from snamo.sim.sensors import _entity

    t = np.linspace(0.0, 2.0 * math.pi, 60_000, endpoint=False)
    ring = np.c_[10.0 + 5.0 * np.cos(t), 10.0 + 5.0 * np.sin(t)]
    e = _entity("w", Polygon(ring))
    assert math.isclose(e.diameter, 10.0, rel_tol=1e-6)


def _star(n: int, seed: int) -> object:
    from shapely.geometry import Polygon

    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0.0, 2.0 * math.pi, n))
    r = rng.uniform(2.0, 5.0, n)
    return Polygon(np.c_[10.0 + r * np.cos(t), 10.0 + r * np.sin(t)])


@settings(max_examples=max(1, settings.default.max_examples // 10))
@given(st.integers(0, 10_000))
def test_piece_tree_answers_what_the_whole_polygons_answer(seed: int) -> None:
    """Queries on the split polygons equal shapely's predicates on the whole ones."""
    import shapely

    from snamo.geometry import PieceTree, pieces

    polys = [_star(400, seed), _star(30, seed + 1), shapely.box(0.0, 0.0, 1.0, 1.0)]
    ps = pieces(polys[0])
    assert len(ps) > 1 and max(shapely.get_num_coordinates(p) for p in ps) <= 100
    assert math.isclose(shapely.union_all(ps).area, polys[0].area, rel_tol=1e-9)
    tree = PieceTree(polys)
    rng = np.random.default_rng(seed)
    xy = rng.uniform(0.0, 20.0, (60, 2))
    segs = shapely.linestrings(np.stack([xy[:30], xy[30:]], axis=1))
    boxes = shapely.box(xy[:, 0], xy[:, 1], xy[:, 0] + 0.3, xy[:, 1] + 0.2)
    for geoms, pred, dist in ((segs, "dwithin", 0.25), (boxes, "intersects", None)):
        hits = tree.query(geoms, predicate=pred, distance=dist)
        got = {(int(a), int(b)) for a, b in hits.T}
        if pred == "dwithin":
            want = {(a, b) for a in range(len(geoms)) for b in range(3)
                    if shapely.dwithin(geoms[a], polys[b], dist)}  # fmt: skip
        else:
            want = {(a, b) for a in range(len(geoms)) for b in range(3)
                    if shapely.intersects(geoms[a], polys[b])}  # fmt: skip
        assert got == want
