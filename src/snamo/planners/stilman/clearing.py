"""Select-connect's clearing move (issue 21): a move that opens nothing by itself, but
lets the next transfer of the obstacle the RCH named get further.

Select-connect keeps only transfers that let the robot past (their release joins a
free-space component), so a plan whose first move only makes room for another one's
transfer is out of its reach (Stilman 2007's keyholes, Nieuwenhuisen's clearing): on
``gen-r6-o30-12x12-s0-12.yaml`` box_3 (push-only) pushed east along the corridor pushes
box_2 ahead, which jams on the doorway's wall; box_2 must first go about 0.5 m south.

What stopped a transfer is recorded during Manip-Search (:class:`Stops`, cheap: once per
what stopped which chain in which direction): a push of the held obstacle cut short by
the chain rule (:mod:`snamo.world.chain`) names what stopped it, and

- a body the chain pushed ahead of the held one, which met what stopped it (box_2 on the
  wall): cleared once its footprint, swept :data:`CLEAR_LENGTH` along the push, misses
  what stopped it;
- the stopper itself, when it is a body the robot may move (the chain could not take it:
  :data:`~snamo.world.chain.CHAIN_BODIES`): cleared once its footprint is out of the
  region the chain's bodies sweep :data:`CLEAR_LENGTH` further along the push;
- the held obstacle itself, when it met a fixed obstacle (not a wall: a corner that clips
  its push, :data:`CLEAR_HELD`): cleared once its footprint swept along the push misses
  that obstacle (``gen-r3-o10-8x8-s0-2.yaml#0``: box_2, pushed north out of its doorway,
  meets table_1's corner 1.05 m in; nudged 0.14 m east first, it passes).

When SC's connect through an obstacle finds no plan, :func:`clear_then_connect` moves
first each of up to :data:`CLEAR_BODIES` such bodies (the most often met first): a
manipulation search of the body whose release is that clearing condition (under the
planner's rules: the white-list, the observation detour, no release in a taboo zone, the
placement cost), up to :data:`CLEAR_TRANSFERS` transfers of it, and from each release the
connect through the obstacle again, towards the same target, keeping the most transfers
(``TRANSFERS_PER_OBSTACLE``'s last: its cheapest releases were tried already), and SC from
each of those as always. The cleared body is not grasped again, but a chain push of the
obstacle may push it ahead (box_2 south in the corridor, then pushed along by box_3): a
full SC node there would not do, as the RCH may not cross a moved body. Once per body and
direction per node; the work counts in the call's budget (the manipulation searches'
configurations and release tests). The plan is the clearing move, then the connect's.
Switch: :data:`CLEARING`.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from snamo.geometry import CONTACT_TOL
from snamo.planners.context import OBST, WALL, ExactIndex
from snamo.planners.stilman import chain as chn
from snamo.planners.transit import attach, attach_offset
from snamo.world.chain import BOUNDS, CHAIN_GAP, ChainPush, moved_polygon

if TYPE_CHECKING:
    from snamo.geometry import Pose
    from snamo.planners.plan import Component, Plan
    from snamo.planners.stilman import StilmanPlanner
    from snamo.planners.stilman.chain import ChainState, ChainWorld
    from snamo.planners.stilman.manip import Transfer
    from snamo.planners.stilman.moves import Identify, Move
    from snamo.planners.stilman.rch import RCHResult
    from snamo.planners.stilman.search import _Search
    from snamo.world.knowledge import Knowledge, KnownObstacle

#: SC moves first what stopped a transfer of the obstacle it failed to connect through.
CLEARING = True
#: Bodies cleared per failed connect at most, and transfers of each searched.
CLEAR_BODIES = 2
CLEAR_TRANSFERS = 2
#: The held obstacle itself may be moved first, out of the way of a fixed obstacle (not a
#: wall) that stopped its push (a corner that clips it), then its connect tried again.
CLEAR_HELD = True
#: How far along the push a cleared body must leave what stopped it (metres).
CLEAR_LENGTH = 2.0

#: One way to clear: (the body, the push direction in whole degrees, what stopped it).
Key = tuple[str, int, str]


@dataclass(frozen=True)
class Stop:
    """What stopped a push along ``heading`` (unit vector): ``stopper`` (a wall's or a
    fixed obstacle's footprint) that ``body`` must no longer meet when swept
    :data:`CLEAR_LENGTH` along it; or (``stopper`` None) the region ``corridor`` that the
    chain's bodies sweep further, which ``body`` must leave."""

    body: str
    heading: tuple[float, float]
    stopper: BaseGeometry | None = None
    corridor: BaseGeometry | None = None

    def cleared(self, verts: np.ndarray) -> bool:
        """Is ``body`` at ``verts`` (open ring) out of the way?"""
        p = shapely.polygons(verts).buffer(-CONTACT_TOL, join_style="mitre")
        if self.corridor is not None:
            return not bool(shapely.intersects(p, self.corridor))
        assert self.stopper is not None
        return not bool(shapely.intersects(_swept(p, self.heading, CLEAR_LENGTH), self.stopper))


def _swept(p: BaseGeometry, u: tuple[float, float], length: float) -> BaseGeometry:
    """``p`` swept ``length`` along ``u`` (a convex hull: the footprints are convex)."""
    far = shapely.transform(p, lambda c: c + (length * u[0], length * u[1]))
    return shapely.convex_hull(shapely.union(p, far))


class Stops:
    """The stops met during the manipulation searches of one SC connect (module doc)."""

    def __init__(self, index: ExactIndex, may_clear: Callable[[str], bool]) -> None:
        self.index = index
        self.may_clear = may_clear
        self.count: Counter[Key] = Counter()
        self.stops: dict[Key, Stop] = {}
        self._seen: dict[tuple[object, ...], tuple[Key, ...]] = {}

    def _geom(self, name: str) -> BaseGeometry:
        i = self.index.index_of[name if name.startswith(WALL) else OBST + name]
        return self.index.geoms[i]

    def record(
        self, chain: ChainWorld, held: Polygon, res: ChainPush, state: ChainState,
        c: float, s: float,
    ) -> None:  # fmt: skip
        """A push step of ``held`` (before it) along (c, s) that the chain rule cut short
        (``res``; ``state``: the chain's bodies after it)."""
        what = res.blockers[0] if res.blockers else ""
        if what in ("", BOUNDS, "(robot)"):
            return
        pre = (what, round(math.degrees(math.atan2(s, c))), tuple(o for o, _ in state))
        keys = self._seen.get(pre)
        if keys is None:
            keys = self._stops_of(chain, held, res, state, c, s, pre)
            self._seen[pre] = keys
        for key in keys:
            self.count[key] += 1

    def _stops_of(
        self, chain: ChainWorld, held: Polygon, res: ChainPush, state: ChainState,
        c: float, s: float, pre: tuple[object, ...],
    ) -> tuple[Key, ...]:  # fmt: skip
        what, deg = str(pre[0]), int(pre[1])  # type: ignore[call-overload]
        u = (c, s)
        bodies = {chain.held: moved_polygon(held, res.length, c, s)} if res.length > 0 else {
            chain.held: held}  # fmt: skip
        bodies.update(chain.polygons(state, c, s))
        out: list[Key] = []
        name = what.removeprefix(WALL)
        if not what.startswith(WALL) and name != chain.held and self.may_clear(name):
            corridor = shapely.union_all([_swept(p, u, CLEAR_LENGTH) for p in bodies.values()])
            key = (name, deg, what)
            self.stops.setdefault(key, Stop(name, u, corridor=corridor))
            out.append(key)
        stopper = self._geom(what)
        held_too = CLEAR_HELD and not what.startswith(WALL) and not self.may_clear(name)
        for oid, p in bodies.items():
            if not self.may_clear(oid) or (oid == chain.held and not held_too):
                continue
            if shapely.intersects(_swept(p, u, 4 * CHAIN_GAP), stopper):  # it met it
                key = (oid, deg, what)
                self.stops.setdefault(key, Stop(oid, u, stopper=stopper))
                out.append(key)
        return tuple(out)

    def best(self) -> list[Stop]:
        """The stops, the most often met first, one per body."""
        out: list[Stop] = []
        for key, _ in sorted(self.count.items(), key=lambda kv: (-kv[1], kv[0])):
            if all(st.body != key[0] for st in out):
                out.append(self.stops[key])
        return out


def stops_for(
    stops: dict[tuple[int, str], Stops], index: ExactIndex, oid: str,
    may_clear: Callable[[str], bool],
) -> Stops:  # fmt: skip
    """The :class:`Stops` of obstacle ``oid``'s searches at the node of ``index`` (made at
    its first search; each holds its index, so no id of a live key is reused)."""
    key = (id(index), oid)
    st = stops.get(key)
    if st is None:
        st = stops[key] = Stops(index, may_clear)
    return st


def clear_then_connect(
    p: StilmanPlanner,
    s: _Search,
    k: Knowledge,
    index: ExactIndex,
    q: Pose,
    o: KnownObstacle,
    field: np.ndarray,
    offset: float,
    hit: RCHResult,
    moved: frozenset[str],
    depth: int,
    ident: Identify,
    stops: Stops | None,
    tried: set[tuple[str, int]],
) -> tuple[list[Move], Component | Plan] | None:
    """After a connect through the RCH's obstacle found no plan: move first what stopped
    its transfers (``stops``), then SC from there (module doc); ``tried``: the node's
    (body, direction) pairs cleared already."""
    if stops is None or not CLEARING:
        return None
    bodies = 0
    for st in stops.best():
        b = k.obstacles.get(st.body)
        pair = (st.body, round(math.degrees(math.atan2(st.heading[1], st.heading[0]))))
        if b is None or st.body in moved or pair in tried or not p.is_candidate(k, b):
            continue
        if bodies >= CLEAR_BODIES:
            break
        bodies += 1
        tried.add(pair)
        s.stats.obstacles_evaluated += 1

        def cleared(verts: np.ndarray, st: Stop = st) -> bool:
            return st.cleared(verts)

        ts = p._manip(s, k, index, q, b, field, offset, hit.target, hit.crossed, ident,
                      cleared, CLEAR_TRANSFERS)  # fmt: skip
        for t in ts:
            found = _from(p, s, k, index, q, o, b, t, field, hit, moved, depth)
            if found is not None or s.out_of_time():
                return found
    return None


def _from(
    p: StilmanPlanner, s: _Search, k: Knowledge, index: ExactIndex, q: Pose, o: KnownObstacle,
    b: KnownObstacle, t: Transfer, field: np.ndarray, hit: RCHResult, moved: frozenset[str],
    depth: int,
) -> tuple[list[Move], Component | Plan] | None:  # fmt: skip
    """The connect through ``o`` again (towards the same target), from the release of the
    clearing transfer ``t`` of ``b``, keeping the most transfers (its cheapest releases
    were tried already); the plan with the clearing move first. ``b`` may be pushed again
    by a chain push of ``o`` (it stands where ``o`` goes), never grasped again."""
    from snamo.planners.stilman import TRANSFERS_PER_OBSTACLE
    from snamo.planners.stilman.moves import Identify

    gw = p.gw
    k2 = k.copy()
    k2.obstacles[b.id] = replace(b, polygon=t.released)
    done = moved | ({b.id} - {o.id}) | chn.move_known(k2, t.chained)
    q2 = t.poses[-1]
    gw.sync(k2)
    index2 = ExactIndex(k2, p.robot.radius)
    start = attach(gw.grid, q2.x, q2.y, index2.segment_clear)
    rest = None
    if start is not None and o.id not in done:
        s.nodes += 1
        field2 = gw.search.cost_field(gw.grid.occ, start)
        offset2 = attach_offset(gw.grid, start, q2.x, q2.y)
        ident2 = Identify(gw, p.robot.semantic, q2, field2)
        wanted, p._wanted = p._wanted, max(TRANSFERS_PER_OBSTACLE)
        try:
            rest = p._connect(s, k2, index2, q2, k2.obstacles[o.id], field2, offset2, hit,
                              done, depth + 1, ident2)  # fmt: skip
        finally:
            p._wanted = wanted
            p._stops.pop((id(index2), o.id), None)
    gw.sync(k)
    if rest is None:
        return None
    move = p._move(index, k, q, b, t, field, depth == 0)
    if move is None:
        return None
    return [move, *rest[0]], rest[1]
