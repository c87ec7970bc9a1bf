"""A pass's legs kept out of the passed people's personal space where the exact geometry
leaves room (issue 22; :class:`~snamo.planners.people.PeopleAware`).

When the robot passes someone standing in the way for good (the guard's ``passing``),
its transit legs are found on the planner's grid (5 cm cells, the cost layer paying
people): along a wall or an obstacle beside the person, the grid's nearest free column
can be up to a cell nearer the person than the exact free space allows, and a passage
that leaves 0.46 m beside a person's body (their personal space: 0.45 m) was driven at
0.42 m (seed 7 of the benchmark with 5 people, twice). Here each point of such a leg
inside a passed person's space (the robot's centre nearer than ``reach``: body, personal
space, robot radius and :data:`OUT_M`) is moved straight away from them, as far as
``reach`` or as the robot's disc stays clear of everything it knows (exact, on a disc
:data:`KEEP_M` larger than the robot, as a refuge keeps); pieces that no longer check
clear get their points back (the leg as found is clear); the moved stretch is then cut
into the fewest straight pieces that are clear and come no nearer anyone passed than the
points they replace (each corner is a rotation in place: time inside). The ends of a
leg never move. The leg is taken only if it then keeps out of every passed person's
space; where the room is less than that, the leg stays as found: pulled only partway
out (in development), it gave no fewer entries and more time inside (seed 5 of the
benchmark with 5 people: 18.8 s to 32.4 s, the robot given way out of and back into
the space of the person it passed; seed 6: 1.6 s to 2.4 s, corners inside).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from snamo.planners.plan import Component

if TYPE_CHECKING:
    from snamo.world.knowledge import Knowledge

#: Metres beyond the outline a moved point is put (the metric counts an entry from an
#: overlap of more than the contact tolerance, 1 mm).
OUT_M = 0.003
#: Points at most this far apart (m) along a leg before moving them.
SPACING_M = 0.05
#: The exact checks' disc is this much larger than the robot (m).
KEEP_M = 1e-4
#: How far (m) a straight piece may cut into a reach (:data:`OUT_M` beyond the outline)
#: past the points it replaces: the chord of an arc of points moved onto it.
CHORD_M = OUT_M - 1e-3
#: Bisection steps along a point's way out.
BISECT = 10

#: (x, y, reach): a passed person's centre and the centre distance out of their space.
Passed = tuple[float, float, float]
Clear = Callable[[float, float, float, float], bool]


def densify(points: np.ndarray, step: float) -> np.ndarray:
    """The polyline's points with extra points at most ``step`` apart."""
    pts = np.asarray(points, dtype=np.float64)
    if len(pts) < 2:
        return pts
    out = [pts[:1]]
    for a, b in itertools.pairwise(pts):
        n = max(1, math.ceil(float(np.hypot(*(b - a))) / step))
        t = np.linspace(0.0, 1.0, n + 1)[1:, None]
        out.append(a + (b - a) * t)
    return np.concatenate(out)


def _depth(x: float, y: float, people: Sequence[Passed]) -> float:
    """How far (m) the centre (x, y) is inside the reach of the passed people (0: out)."""
    return max((r - math.hypot(x - cx, y - cy) for cx, cy, r in people), default=0.0)


def _moved(p: np.ndarray, people: Sequence[Passed], clear: Clear) -> np.ndarray:
    """Point ``p`` moved straight away from the passed person it is deepest inside, as far
    as their reach or as a clear disc allows (``p`` itself if it is not inside)."""
    best, far = None, 0.0
    for cx, cy, r in people:
        d = math.hypot(p[0] - cx, p[1] - cy)
        if d < r and d > 1e-9 and r - d > far:
            best, far = (cx, cy, r, d), r - d
    if best is None:
        return p
    cx, cy, r, d = best
    target = np.array([cx + (p[0] - cx) * r / d, cy + (p[1] - cy) * r / d])
    if clear(target[0], target[1], target[0], target[1]):
        return target
    lo, hi = 0.0, 1.0
    for _ in range(BISECT):
        mid = (lo + hi) / 2
        q = p + (target - p) * mid
        lo, hi = (mid, hi) if clear(q[0], q[1], q[0], q[1]) else (lo, mid)
    return p + (target - p) * lo if lo > 0.0 else p


def pulled_out(points: np.ndarray, people: Sequence[Passed], clear: Clear) -> np.ndarray | None:
    """The leg's points kept out of the passed ``people``'s space, ``clear`` (the robot's
    disc swept from a to b is clear of what it knows) permitting, or None when no point
    of the leg is inside or no such leg keeps out of every such space (the leg as found)."""
    pts = np.asarray(points, dtype=np.float64)
    if len(pts) < 2 or not people:
        return None
    dense = densify(pts, SPACING_M)
    depth = [_depth(float(x), float(y), people) for x, y in dense]
    if max(depth[1:-1], default=0.0) <= 0.0:
        return None
    out = dense.copy()
    for i in range(1, len(dense) - 1):
        if depth[i] > 0.0:
            out[i] = _moved(dense[i], people, clear)
    changed = True
    while changed:  # a piece that no longer checks clear: its points back
        changed = False
        for i in range(1, len(out)):
            a, b = out[i - 1], out[i]
            same = np.array_equal(a, dense[i - 1]) and np.array_equal(b, dense[i])
            if not same and not clear(a[0], a[1], b[0], b[1]):
                j = i if i < len(out) - 1 and not np.array_equal(b, dense[i]) else i - 1
                if j <= 0 or np.array_equal(out[j], dense[j]):
                    return None  # cannot happen (the leg as found is clear): keep it
                out[j] = dense[j]
                changed = True
    out = _straightened(out, dense, people, clear)
    if not all(_out_of(a, b, people) for a, b in itertools.pairwise(out)):
        return None  # no room out of their space: the leg as found (see the module doc)
    return out


def _out_of(a: np.ndarray, b: np.ndarray, people: Sequence[Passed]) -> bool:
    """Does the straight piece a-b keep the robot's centre out of every passed person's
    space (their reach less :data:`OUT_M`: their outline itself)?"""
    ab = b - a
    L2 = float(ab @ ab)
    for cx, cy, r in people:
        c = np.array([cx, cy])
        t = 0.0 if L2 == 0.0 else min(1.0, max(0.0, float((c - a) @ ab) / L2))
        if float(np.hypot(*(a + ab * t - c))) < r - OUT_M:
            return False
    return True


def _straightened(
    out: np.ndarray, dense: np.ndarray, people: Sequence[Passed], clear: Clear
) -> np.ndarray:
    """The fewest straight pieces through ``out`` where its points are near a passed
    person (within their reach and a metre): each from its first point to the farthest
    one it reaches clear and no deeper into anyone's reach than the points it skips."""
    near = [_depth(float(x), float(y), people) > -1.0 for x, y in dense]
    keep = [0]
    i = 0
    n = len(out)
    while i < n - 1:
        j = i + 1
        while j + 1 < n and near[j] and _straight_ok(out, i, j + 1, people, clear):
            j += 1
        keep.append(j)
        i = j
    return out[keep]


def _straight_ok(out: np.ndarray, i: int, j: int, people: Sequence[Passed], clear: Clear) -> bool:
    a, b = out[i], out[j]
    if not clear(a[0], a[1], b[0], b[1]):
        return False
    worst = max(_depth(float(x), float(y), people) for x, y in out[i : j + 1])
    ab = b - a
    L2 = float(ab @ ab)
    for cx, cy, r in people:
        c = np.array([cx, cy])
        t = 0.0 if L2 == 0.0 else min(1.0, max(0.0, float((c - a) @ ab) / L2))
        d = float(np.hypot(*(a + ab * t - c)))
        if r - d > max(worst, CHORD_M):  # a chord of their arc: out of the outline still
            return False
    return True


def passed(
    preds: Sequence[Any], passing: frozenset[str], space: Any, radius: float
) -> list[Passed]:
    """The passed people among ``preds`` as :data:`Passed` (their reach: body, personal
    space with its front lobe at their speed, the robot's radius and :data:`OUT_M`)."""
    return [
        (
            float(p.now[0]),
            float(p.now[1]),
            p.radius + space.personal_space_m + space.front_time_s * p.speed + radius + OUT_M,
        )
        for p in preds
        if p.id in passing
    ]


def enters(components: Sequence[Component], people: Sequence[Passed]) -> bool:
    """Does the robot's centre, along the straight pieces of ``components``, come into a
    passed person's space (:func:`_out_of`: their outline, the exact reach less
    :data:`OUT_M`)? The guard's ``human_pass=false`` takes a pass only if not."""
    if not people:
        return False
    for c in components:
        pts = np.asarray(c.points, dtype=np.float64)
        if len(pts) == 1 and not _out_of(pts[0], pts[0], people):
            return True
        if not all(_out_of(a, b, people) for a, b in itertools.pairwise(pts)):
            return True
    return False


def leg(c: Component, people: Sequence[Passed], k: Knowledge, radius: float) -> Component:
    """Transit leg ``c`` pulled out of the passed ``people``'s space as far as the exact
    geometry of knowledge ``k`` (its walls, obstacles and the people's bodies of the
    planning copy) leaves room (:func:`pulled_out`), or ``c`` itself."""
    from snamo.planners.context import ExactIndex

    index = ExactIndex(k, radius + KEEP_M)
    margin = radius + KEEP_M

    def clear(ax: float, ay: float, bx: float, by: float) -> bool:
        return (
            index.in_bounds(ax, ay, margin)
            and index.in_bounds(bx, by, margin)
            and index.segment_clear(ax, ay, bx, by)
        )

    pts = pulled_out(c.points, people, clear)
    if pts is None:
        return c
    length = float(np.hypot(*np.diff(pts, axis=0).T).sum())
    return replace(c, points=pts, length=length)
