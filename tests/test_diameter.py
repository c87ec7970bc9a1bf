"""``snamo.geometry.diameter`` against all pairwise distances (an oracle that imports
nothing from snamo), and the sensors' use of it on an outline of many vertices."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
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


@given(arrays(np.float64, st.tuples(st.integers(1, 40), st.just(2)), elements=coords))
def test_diameter_equals_the_largest_pairwise_distance(v: np.ndarray) -> None:
    assert math.isclose(diameter(v), brute_diameter(v), rel_tol=1e-9, abs_tol=1e-9)


def test_diameter_of_collinear_and_repeated_points() -> None:
    assert diameter(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]])) == math.sqrt(8.0)
    assert diameter(np.array([[1.0, 2.0], [1.0, 2.0]])) == 0.0
    assert diameter(np.zeros((0, 2))) == 0.0


def test_a_sensor_entity_of_many_vertices_takes_linear_memory() -> None:
    """A wall of 200,000 vertices: all pairwise distances would need 640 GB."""
    from shapely.geometry import Polygon

    from snamo.sim.sensors import _entity

    t = np.linspace(0.0, 2.0 * math.pi, 200_000, endpoint=False)
    ring = np.c_[10.0 + 5.0 * np.cos(t), 10.0 + 5.0 * np.sin(t)]
    e = _entity("w", Polygon(ring))
    assert math.isclose(e.diameter, 10.0, rel_tol=1e-6)
