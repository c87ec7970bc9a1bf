"""Chain pushes in ``stilman``'s manipulation search (issue 21): the world rule of
:mod:`snamo.world.chain` asked about the known world of one search (its
:class:`~snamo.planners.context.ExactIndex`), with the bodies a chain pushed so far
where it left them."""

from __future__ import annotations

import math
from collections.abc import Callable, Collection
from dataclasses import replace
from typing import Any

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from snamo.geometry import CONTACT_TOL
from snamo.planners.context import OBST, ExactIndex
from snamo.world.chain import BOUNDS, ChainPush, chain_push, moved_polygon
from snamo.world.knowledge import Knowledge, KnownObstacle, Movability

#: The manipulation search lets a pushed obstacle push the obstacles the robot may
#: move (known, movable under the planner's rules) ahead of it (issue 21). False: a
#: push stops at them (the behaviour before).
CHAIN_PUSH = True

#: A chain push pushes an unidentified body ahead (social movability) only if an
#: observation detour from the search's node sees it whole (:class:`.moves.Identify`):
#: no transfer through a body no detour can see is found, to be dropped after SC's
#: recursion from it (:func:`.moves.move_of` has no detour then). False: any
#: unidentified candidate is chainable (its transfers found, then dropped).
IDENTIFIABLE_FILTER = True

#: A chain node's bodies: (obstacle id, displacement along the robot's heading).
ChainState = tuple[tuple[str, float], ...]
#: The bodies a chain push moved, where it left them.
Chained = tuple[tuple[str, Polygon], ...]


class ChainWorld:
    """The known world of one manipulation search of obstacle ``held``, for chain
    pushes of the obstacles ``chainable``, and of those of ``pending`` that ``may``
    (asked once per body, at its first contact: :func:`chain_world`)."""

    def __init__(
        self,
        index: ExactIndex,
        held: str,
        chainable: Collection[str],
        pending: Collection[str] = (),
        may: Callable[[str], bool] | None = None,
    ) -> None:
        self.index = index
        self.held = held
        self.chainable = frozenset(chainable)
        self.pending = frozenset(pending) if may is not None else frozenset()
        self._may = may
        self._io = index.obstacle_index(held)

    def may_push(self, name: str) -> bool:
        """May a chain push push ``name`` ahead of the held obstacle?"""
        if name in self.chainable:
            return True
        return name in self.pending and self._may is not None and self._may(name)

    def _name(self, i: int) -> str:
        key = self.index.keys[i]
        return key.removeprefix(OBST) if key.startswith(OBST) else key

    def polygons(self, state: ChainState, c: float, s: float) -> dict[str, Polygon]:
        """The chain's bodies where ``state`` leaves them (the robot heading (c, s))."""
        out = {}
        for oid, d in state:
            g = self.index.geoms[self.index.obstacle_index(oid)]
            out[oid] = moved_polygon(g, d, c, s)
        return out

    def step(
        self, held_poly: Polygon, state: ChainState, x: float, y: float, dx: float, dy: float
    ) -> tuple[ChainPush, ChainState]:
        """One push step by (dx, dy) of the held obstacle at ``held_poly``, the robot at
        (x, y), the chain's earlier bodies at ``state``: the rule's answer and the chain's
        new state (every body's displacement since the grasp). A step whose robot
        disc would meet something is cut to nothing (``blockers`` "(robot)")."""
        n = math.hypot(dx, dy)
        c, s = dx / n, dy / n
        moved = self.polygons(state, c, s)
        idx = self.index
        tree = idx.tree
        xmin, ymin, xmax, ymax = idx.bounds

        def polygon_of(name: str) -> BaseGeometry:
            if name == self.held:
                return held_poly
            if name in moved:
                return moved[name]
            i = idx.obstacle_index(name) if not name.startswith("wall:") else idx.index_of[name]
            return idx.geoms[i]

        def hits(g: BaseGeometry) -> list[str]:
            owners = set(tree.owner[tree.tree.query(g, predicate="intersects")].tolist())
            out = [self._name(i) for i in sorted(owners) if i != self._io]
            out = [e for e in out if e not in moved]
            out += [oid for oid, p in moved.items() if shapely.intersects(g, p)]
            bx0, by0, bx1, by1 = g.bounds
            if bx0 < xmin - 1e-9 or by0 < ymin - 1e-9 or bx1 > xmax + 1e-9 or by1 > ymax + 1e-9:
                out.append(BOUNDS)
            return out

        res = chain_push(self.held, dx, dy, polygon_of, hits, self.may_push, idx.bounds)
        if res.length <= 0.0:
            return res, state
        total = dict(state)
        for oid, d in res.pushed:
            total[oid] = total.get(oid, 0.0) + d
        new_state = tuple(sorted(total.items()))
        # the robot's swept disc: clear of everything but the held obstacle, the chain's
        # bodies where they are after the step (they move ahead of the held one)
        ex, ey = x + c * res.length, y + s * res.length
        seg = shapely.linestrings([(x, y), (ex, ey)])
        r = idx.radius - CONTACT_TOL
        near = tree.owner[tree.tree.query(seg, predicate="dwithin", distance=r)]
        skip = {idx.obstacle_index(o) for o in total} | {self._io}
        blocked = any(int(i) not in skip for i in near)
        after = self.polygons(new_state, c, s)
        blocked = blocked or any(p.distance(seg) < r for p in after.values())
        if blocked:
            return ChainPush(0.0, (), ("(robot)",)), state
        return res, new_state


def state_key(state: ChainState) -> tuple[tuple[str, int], ...]:
    """A chain state's key for the search's closed set (to a micrometre)."""
    return tuple((oid, round(d * 1e6)) for oid, d in state)


def released_bodies(
    world: ChainWorld, state: ChainState, yaw: float
) -> tuple[tuple[str, Polygon], ...]:
    """The chain's bodies where ``state`` leaves them, the robot heading ``yaw``."""
    c, s = math.cos(yaw), math.sin(yaw)
    return tuple(world.polygons(state, c, s).items())


def vertices(p: Polygon) -> np.ndarray:
    """The open vertex ring of ``p``."""
    return np.asarray(p.exterior.coords, dtype=np.float64)[:-1]


def chain_world(
    index: ExactIndex,
    k: Knowledge,
    held: str,
    movability: Callable[[KnownObstacle], Movability],
    identifiable: Callable[[KnownObstacle], bool] | None = None,
) -> ChainWorld | None:
    """The chain world of a manipulation search of ``held`` (None: :data:`CHAIN_PUSH`
    off, or nothing the robot may move by a chain): the known obstacles that are
    candidates under the planner's rules (``movability``: movable, or under the social
    ones not identified yet: a move pushing one ahead goes through the observation
    detour that identifies it first, :mod:`.moves`), never an unmovable, blacklisted or
    unidentifiable one. An unidentified one is pushed ahead only if ``identifiable``
    says an observation detour from the search's node sees it whole (asked at its first
    contact: :class:`.moves.Identify`, cached per node); without ``identifiable``, any.
    With :data:`IDENTIFIABLE_FILTER` off, any too (the behaviour before)."""
    if not CHAIN_PUSH:
        return None
    known, unknown = [], []
    for o in k.obstacles.values():
        if o.id != held:
            m = movability(o)
            if m == Movability.MOVABLE:
                known.append(o.id)
            elif m == Movability.UNKNOWN:
                unknown.append(o.id)
    if identifiable is None or not IDENTIFIABLE_FILTER:
        known, unknown = known + unknown, []
    if not (known or unknown):
        return None
    may = None if identifiable is None else (lambda oid: identifiable(k.obstacles[oid]))
    return ChainWorld(index, held, known, unknown, may)


def move_in(
    base: np.ndarray, grid: Any, chained: tuple[tuple[str, Polygon], ...], sign: int = 1
) -> None:
    """Move, in place, the obstacles a chain push moved in ``base`` (a node's grid counts
    without the held obstacle; ``grid``: the node's occupancy grid) to where ``chained``
    leaves them (``sign`` -1: back again), over their masks' windows only: no copy of
    the grid in the manipulation search's loop."""
    for cid, poly in chained:
        for m, s in ((grid.mask(OBST + cid), -sign), (grid.mask_for(vertices(poly)), sign)):
            h, w = m.mask.shape
            if h and w:
                base[m.iy0 : m.iy0 + h, m.ix0 : m.ix0 + w] += s * m.mask


def move_known(k: Knowledge, chained: Chained) -> frozenset[str]:
    """Move the bodies of ``chained`` in ``k`` (an SC node's copy); their ids."""
    for cid, poly in chained:
        k.obstacles[cid] = replace(k.obstacles[cid], polygon=poly)
    return frozenset(cid for cid, _ in chained)


def in_taboo(taboo: Any, chained: Chained) -> bool:
    """Does a body of ``chained`` (shrunk by the contact tolerance) meet a zone of
    ``taboo`` (a :class:`~snamo.planners.social.TabooLayer`)?"""
    sh = [p.buffer(-CONTACT_TOL, join_style="mitre") for _, p in chained]
    return not bool(np.all(taboo.not_in_taboo(np.array(sh, dtype=object))))
