"""The one-move search's batched checks answer exactly what the one-at-a-time checks
answer (issue 21: a faster search, the same plans): ``PieceTree.clipped_many`` gives
the geometries ``clipped`` gives, region by region, and ``OpeningCheck.prefetch`` /
``at`` the answers of ``OpeningCheck.__call__``, move by move, on random worlds with
a wall outline big enough to be split into pieces (whose fragments are merged)."""

from __future__ import annotations

import math

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

from snamo.geometry import PieceTree
from snamo.planners.actions import ccw_vertices
from snamo.planners.opening import OpeningCheck

R = 0.3


def _world(seed: int) -> tuple[Polygon, list[Polygon], np.random.Generator]:
    """An obstacle among a star-shaped wall of 300 vertices (several pieces) and boxes."""
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0.0, 2.0 * math.pi, 300))
    r = rng.uniform(2.0, 2.6, 300)
    star = Polygon(np.c_[5.0 + r * np.cos(t), 5.0 + r * np.sin(t)])
    boxes = []
    for _ in range(4):
        x, y = rng.uniform(1.0, 9.0, 2)
        w, h = rng.uniform(0.2, 1.2, 2)
        boxes.append(shapely.box(x, y, x + w, y + h))
    ox, oy = 5.0 + rng.uniform(-3.2, 3.2), 5.0 + rng.uniform(-3.2, 3.2)
    s = rng.uniform(0.3, 0.9)
    obstacle = shapely.box(ox, oy, ox + s, oy + s * rng.uniform(0.5, 1.5))
    return obstacle, [star, *boxes], rng


@settings(max_examples=max(1, settings.default.max_examples // 4))
@given(st.integers(0, 100_000))
def test_batched_opening_checks_answer_as_one_at_a_time(seed: int) -> None:
    obstacle, others, rng = _world(seed)
    tree = PieceTree([obstacle, *others])
    assert len(tree.parts) > len(others) + 1  # the star is split: fragments get merged
    goal = (float(rng.uniform(0.0, 10.0)), float(rng.uniform(0.0, 10.0)))
    a = rng.uniform(0.0, 2.0 * math.pi)
    ux, uy = math.cos(a), math.sin(a)
    dists = np.arange(1, 33, dtype=np.float64) * 0.05
    # the same regions, one by one and at once
    ring = obstacle.buffer(2.0 * R)
    rings = np.array(
        [shapely.transform(ring, lambda c, d=d: c + (ux * d, uy * d)) for d in dists.tolist()],
        dtype=object,
    )
    many = tree.clipped_many(rings, 0)
    for region, got in zip(rings, many, strict=True):
        want = tree.clipped(region, 0)
        assert [g.wkb for g in got] == [g.wkb for g in want]
    # the opening check: prefetched in two overlapping batches, then asked one by one
    verts = ccw_vertices(obstacle)
    batched = OpeningCheck(obstacle, tree, 0, R, goal)
    single = OpeningCheck(obstacle, tree, 0, R, goal)
    batched.prefetch(verts, ux, uy, dists[:20])
    batched.prefetch(verts, ux, uy, dists[10:])
    answers = []
    for d in dists.tolist():
        dx, dy = ux * d, uy * d
        moved = verts + (dx, dy)
        answers.append(single(shapely.polygons(moved), dx, dy))
        assert batched.at(moved, dx, dy) == answers[-1]
    if not (batched.always or batched.open_space):
        assert len(batched._kept) == len(dists)  # every answer came from the batches
