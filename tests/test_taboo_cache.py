"""The taboo layer a planner keeps for its call (:class:`snamo.planners.social.TabooCache`):
the same zone tuples give the same layer, other ones a layer of their zones."""

from __future__ import annotations

import numpy as np
from shapely.geometry import box

from snamo.planners.social import TabooCache
from snamo.world.world import TabooZone


def _inside(layer: object, x: float, y: float) -> bool:
    """Is a small square at (x, y) in a zone of ``layer``? (Not through the cache.)"""
    sq = np.array([box(x - 0.1, y - 0.1, x + 0.1, y + 0.1)], dtype=object)
    return not bool(layer.not_in_taboo(sq)[0])  # type: ignore[attr-defined]


def test_the_same_zones_keep_their_layer_and_new_zones_get_theirs() -> None:
    a = (TabooZone("a", box(0, 0, 1, 1)),)
    b = (TabooZone("b", box(5, 5, 6, 6)),)
    cache = TabooCache()
    first = cache.layer(a, ())
    assert cache.layer(a, ()) is first  # nothing rebuilt for the same tuples
    assert _inside(first, 0.5, 0.5) and not _inside(first, 5.5, 5.5)
    both = cache.layer(a, b)  # the automatic zones changed: a new layer of both sets
    assert both is not first
    assert _inside(both, 0.5, 0.5) and _inside(both, 5.5, 5.5)
    equal = (TabooZone("b", box(5, 5, 6, 6)),)  # an equal tuple, another object: rebuilt
    only_b = cache.layer(equal, ())
    assert not _inside(only_b, 0.5, 0.5) and _inside(only_b, 5.5, 5.5)
    assert not _inside(cache.layer((), ()), 0.5, 0.5)
