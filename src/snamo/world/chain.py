"""Chain pushes (issue 21): a pushed obstacle that meets another one the robot may
move pushes it ahead of it. The one rule by which the planner (``stilman``'s
manipulation search) and the simulator (the exact executor) decide what a push
step does when a chain is allowed.

Quasi-static and in a straight line: during a push (a translation of the held
obstacle away from the robot, along the step), the first entity that a moving
body's swept footprint (:mod:`snamo.world.sweep`: the footprint shrunk by the
contact tolerance, swept) meets is found exactly (:func:`contact_distance`); if it
is an obstacle the caller says may be pushed and the chain holds fewer than
``max_bodies`` bodies, it joins the chain :data:`CHAIN_GAP` before the two bodies'
true footprints touch (so that they never overlap: neither, shrunk, ever meets the
other, the safety invariant on every moved body, and once the push ends either may be
pushed again along their contact, which a body left overlapping the other by more than
the contact tolerance could not: issue 21, ``gen-r3-o10-8x8-s0-8.yaml#1``), and
from there moves with the held obstacle by what is left of the step, in the step's
direction; else every body stops :data:`CHAIN_GAP` before the contact (the step is
cut short there, and what stopped it is named). Every moving body's sweep is thus
clear of everything outside the chain, and no body moves farther than the step.
The contact distance is exact (vertex-edge contacts along the direction) and a step
looks :data:`CHAIN_GAP` beyond its end, so a push cut into other step lengths (the
planner's ``push_step``, the simulator's step) chains the same bodies at the same
place and stops at the same place.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from snamo.world.knowledge import Knowledge
from snamo.world.sweep import shrunk_vertices, swept_footprint

__all__ = [
    "BOUNDS",
    "CHAIN_BODIES",
    "CHAIN_GAP",
    "LENGTH_TOL",
    "ChainPush",
    "chain_push",
    "contact_distance",
    "known_chain_push",
    "moved_polygon",
]

#: Bodies one push moves at most: the held obstacle and the ones it pushes ahead of it.
CHAIN_BODIES = 3
#: A body joins the chain (or the chain stops) this far before the exact contact
#: (metres; well below the contact tolerance: the bodies never overlap by more).
CHAIN_GAP = 1e-4
#: A push stopped less than this short of its length is not stopped (metres: the
#: rounding of a length summed step by step; the planner's and executor's one rule).
LENGTH_TOL = 1e-9
#: The name ``hits`` gives the world's bounds.
BOUNDS = "bounds"


@dataclass(frozen=True)
class ChainPush:
    """What one push step does: the held obstacle moves ``length`` along the step
    (the whole step unless ``blockers`` name what stopped it), and each body of
    ``pushed`` (its name, its displacement along the step) moves ahead of it."""

    length: float
    pushed: tuple[tuple[str, float], ...] = ()
    blockers: tuple[str, ...] = ()

    def short_of(self, want: float) -> bool:
        """Did the rule stop a push of ``want`` metres short of it (beyond the rounding
        of a push's length summed step by step, :data:`LENGTH_TOL`)?"""
        return bool(self.blockers) and self.length < want - LENGTH_TOL


def _first_along(
    starts: np.ndarray, ux: float, uy: float, length: float, target: BaseGeometry
) -> float:
    """The least distance along (ux, uy), up to ``length``, from any point of ``starts``
    to ``target`` (inf: none within it)."""
    if len(starts) == 0:
        return math.inf
    ends = starts + (length * ux, length * uy)
    rays = shapely.linestrings(np.stack([starts, ends], axis=1))
    cut = shapely.intersection(rays, target)
    pts, owner = shapely.get_coordinates(cut, return_index=True)
    if len(pts) == 0:
        return math.inf
    d = (pts[:, 0] - starts[owner, 0]) * ux + (pts[:, 1] - starts[owner, 1]) * uy
    return float(max(0.0, d.min()))


def contact_distance(
    moving: np.ndarray, other: BaseGeometry, ux: float, uy: float, length: float
) -> float:
    """How far the convex polygon of vertices ``moving`` (open ring) translates along
    the unit vector (ux, uy) before it meets ``other`` (0: it meets it already; inf:
    not within ``length``). Exact: a first contact of two polygons is a vertex of one
    on an edge of the other."""
    p = shapely.polygons(moving)
    if shapely.intersects(p, other):
        return 0.0
    a = _first_along(moving, ux, uy, length, other.boundary)
    ov = np.asarray(shapely.get_coordinates(other), dtype=np.float64)
    b = _first_along(ov, -ux, -uy, length, p.boundary)
    t = min(a, b)
    return t if t <= length else math.inf


def _bounds_distance(
    moving: np.ndarray, ux: float, uy: float, bounds: tuple[float, float, float, float]
) -> float:
    """How far the points ``moving`` translate along (ux, uy) before one leaves ``bounds``."""
    xmin, ymin, xmax, ymax = bounds
    t = math.inf
    for u, lo, hi, c in ((ux, xmin, xmax, moving[:, 0]), (uy, ymin, ymax, moving[:, 1])):
        if u > 1e-15:
            t = min(t, float(((hi - c) / u).min()))
        elif u < -1e-15:
            t = min(t, float(((lo - c) / u).min()))
    return max(0.0, t)


def chain_push(
    held: str,
    dx: float,
    dy: float,
    polygon_of: Callable[[str], BaseGeometry],
    hits: Callable[[BaseGeometry], list[str]],
    may_push: Callable[[str], bool],
    bounds: tuple[float, float, float, float],
    max_bodies: int = CHAIN_BODIES,
) -> ChainPush:
    """One push step of obstacle ``held`` by (dx, dy) under the chain rule (module doc).

    ``polygon_of(name)``: the footprint of an entity where it is now (an obstacle
    pushed in this step: where it was before it); ``hits(geometry)``: the names of the
    entities ``geometry`` meets (:data:`BOUNDS` for the world's bounds); ``may_push``:
    may the robot move this obstacle by pushing another one into it (movable under the
    caller's rules, known; a wall never)."""
    length = math.hypot(dx, dy)
    if length <= 0.0:
        return ChainPush(0.0)
    ux, uy = dx / length, dy / length
    joined: dict[str, float] = {held: 0.0}  # body -> how far ``held`` had moved when it joined
    shrunk: dict[str, np.ndarray] = {held: shrunk_vertices(polygon_of(held))}
    done = 0.0
    blockers: tuple[str, ...] = ()
    while done < length:
        rem = length - done
        first, what, joining = math.inf, "", False
        for name, at in joined.items():
            off = done - at
            poly = polygon_of(name)
            if off > 0.0:
                poly = shapely.transform(poly, lambda c, o=off: c + (o * ux, o * uy))
            v = shrunk[name] + (off * ux, off * uy)
            # what lies within the step and the gap beyond it: a body joins (or stops the
            # chain) ``CHAIN_GAP`` before the contact, wherever the steps are cut
            reach = rem + CHAIN_GAP
            sweep = swept_footprint(poly, reach * ux, reach * uy, 0.0)
            for e in sorted(set(hits(sweep)) - set(joined)):
                if e == BOUNDS:
                    t = _bounds_distance(v, ux, uy, bounds)
                    joins = False
                else:
                    other = polygon_of(e)
                    t = contact_distance(v, other, ux, uy, reach)
                    joins = len(joined) < max_bodies and may_push(e)
                    if joins:  # at the true contact: the bodies never overlap (module doc)
                        hull = shrunk_vertices(poly, 0.0)
                        t = min(t, contact_distance(hull, other, ux, uy, reach))
                if t < first or (t == first and e < what):
                    first, what, joining = t, e, joins
        if not what or first - CHAIN_GAP >= rem:
            done = length
            break
        stop = done + max(0.0, first - CHAIN_GAP)
        if joining:
            joined[what] = stop
            shrunk[what] = shrunk_vertices(polygon_of(what))
            done = stop
            continue
        done, blockers = stop, (what,)
        break
    pushed = tuple((n, done - at) for n, at in joined.items() if n != held and done - at > 0.0)
    return ChainPush(done, pushed, blockers)


def moved_polygon(polygon: Polygon, d: float, dx: float, dy: float) -> Polygon:
    """``polygon`` moved ``d`` along the direction of (dx, dy) (a chained body's end)."""
    n = math.hypot(dx, dy)
    ox, oy = d * dx / n, d * dy / n
    return shapely.transform(polygon, lambda c: c + (ox, oy))  # type: ignore[no-any-return]


def known_chain_push(
    k: Knowledge, held: str, chained: Collection[str], dx: float, dy: float
) -> ChainPush:
    """The chain rule for a push of ``held`` by (dx, dy) in what the robot knows ``k``
    (walls and obstacles as known; ``chained``: what the push may push ahead of it)."""
    names = ["wall:" + w for w in k.walls] + list(k.obstacles)
    geoms = np.array(
        [w.polygon for w in k.walls.values()] + [o.polygon for o in k.obstacles.values()],
        dtype=object,
    )
    polys = dict(zip(names, geoms, strict=True))
    xmin, ymin, xmax, ymax = k.bounds

    def hits(g: BaseGeometry) -> list[str]:
        out = [n for n, hit in zip(names, shapely.intersects(geoms, g), strict=True) if hit]
        bx0, by0, bx1, by1 = g.bounds
        if bx0 < xmin - 1e-9 or by0 < ymin - 1e-9 or bx1 > xmax + 1e-9 or by1 > ymax + 1e-9:
            out.append(BOUNDS)
        return [n for n in out if n != held]

    allowed = set(chained)
    return chain_push(held, dx, dy, polys.__getitem__, hits, allowed.__contains__, k.bounds)
