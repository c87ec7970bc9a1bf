"""Manip-Search of Stilman & Kuffner 2005: grab an obstacle at an edge, transfer it
with translations and rotations in (x, y, theta), release it where it no longer
separates the robot from where it must go.

The robot grabs the obstacle facing the middle of one of its edges (``q_manip``,
as for every planner here) and then moves holding it rigidly: it advances (a
push) or backs away (a pull) by one step along its heading, or turns in place
by the rotation unit angle (namosim's differential drive, its ``Advance`` and
``Rotation`` actions). Each transition is checked by the one sweep rule
(:mod:`snamo.world.sweep`): the held obstacle's footprint shrunk by the contact
tolerance, swept by the move, and the robot's swept disc must miss every other
known entity, both staying in bounds. A uniform-cost search (cost: the approach ``c1`` plus
``push_cost`` times the transfer, a rotation unit costing
``rotation_unit_cost`` steps) pops configurations in order of cost; a popped
configuration is a release when the robot, from there, reaches the target cell
with the obstacle left where it holds it (and, under social placement, the
obstacle is in no taboo zone).
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import Point, Polygon
from shapely.geometry.base import BaseGeometry

from snamo.geometry import CONTACT_TOL, Pose, wrap_angle
from snamo.grid.frame import GridFrame
from snamo.planners.actions import ccw_vertices
from snamo.planners.context import ExactIndex
from snamo.planners.stilman.chain import ChainState, ChainWorld, released_bodies, state_key
from snamo.planners.stilman.clearing import Stops
from snamo.world.chain import CHAIN_GAP
from snamo.world.sweep import rotate_points, rotation_points, shrunk_vertices

#: Transfer configurations expanded per manipulation search at most.
MAX_EXPANSIONS = 4000
#: A push or pull step whose sweep is blocked is replaced by the longest clear part of
#: it (push until contact), found to ``push_step / CONTACT_SPLITS ** CONTACT_PASSES``:
#: an obstacle may end between two steps, against what stops it (issue 21). Such a
#: configuration is tested for release, never expanded. False: whole steps only.
PUSH_TO_CONTACT = True
CONTACT_SPLITS = 16
CONTACT_PASSES = 2
#: Grasps per edge at most: its middle (1, the ``q_manip`` of every planner here), or
#: also points along it, evenly spaced on either side of the middle, the outermost
#: ``GRASP_END_MARGIN`` from its ends (the robot facing the edge there: the contact
#: point on the edge; issue 21; :func:`grasps`).
GRASPS_PER_EDGE = 5
GRASP_END_MARGIN = 0.05
#: Search from the edges' middles first, from every grasp only when that finds no
#: release (the plans of the middles kept where they exist, and their cost).
MIDDLES_FIRST = True


#: ``is_release(vertices, x, y, chained)`` of :meth:`ManipSearch.search`.
Release = Callable[[np.ndarray, float, float, tuple[tuple[str, Polygon], ...]], bool]


@dataclass(frozen=True)
class Grasp:
    """Where the robot grabs: facing ``edge`` from outside, ``offset`` metres along it
    from its middle (counter-clockwise positive); ``slot``: 0 at the middle, then the
    other points of the edge (:data:`GRASPS_PER_EDGE`)."""

    edge: int
    pose: Pose
    normal: tuple[float, float]  # inward normal of the edge (the push direction)
    offset: float = 0.0
    slot: int = 0


@dataclass(order=True)
class _Node:
    cost: float
    seq: int
    x: float = field(compare=False)
    y: float = field(compare=False)
    yaw: float = field(compare=False)
    grasp: int = field(compare=False)
    parent: _Node | None = field(compare=False, default=None)
    op: str = field(compare=False, default="grab")  # grab | push | pull | turn
    rotation: float = field(compare=False, default=0.0)  # radians turned so far
    turn: float = field(compare=False, default=0.0)  # the signed turn that made it
    #: the translation that made it (a push or pull: a step, or less against a contact)
    length: float = field(compare=False, default=0.0)
    #: pushed (pulled) until contact: tested for release, never expanded
    contact: bool = field(compare=False, default=False)
    #: the bodies a chain push moved ahead of the held one (:mod:`.chain`)
    chain: ChainState = field(compare=False, default=())


@dataclass(frozen=True)
class _Held:
    """What a grasp holds, in the robot's frame (x ahead, y to the left; rigid while
    held, so computed once per grasp): the obstacle's vertices, and the sweeps of the
    shrunk footprint (:mod:`snamo.world.sweep`) of each transition, one array
    ``pts`` with the slices of each part. A node's world coordinates are one
    rotation and translation of ``pts``."""

    pts: np.ndarray  # (m, 2)
    #: the shrunk footprint's vertices, in the robot's frame (partial steps' sweeps)
    shrunk: np.ndarray
    #: slices of ``pts``: the vertices, and the vertices turned by +unit and -unit
    verts: slice
    turned: tuple[slice, slice]
    #: the swept footprints of a push, a pull, a turn by +unit and by -unit
    sweeps: dict[str, slice]
    #: with chain pushes: the true footprint swept by a push step and ``CHAIN_GAP``
    #: beyond (where the chain rule looks for a body to join), else None
    ahead: slice | None = None
    #: the ring offsets of ``ahead``'s one ring (for the screen; made once per grasp)
    ahead_at: np.ndarray | None = None


def _hull(points: np.ndarray) -> np.ndarray:
    """The open vertex ring of the convex hull of ``points`` (of a degenerate footprint:
    the hull's segment or point)."""
    h = shapely.convex_hull(shapely.multipoints(points))
    if not isinstance(h, Polygon):
        return np.ascontiguousarray(shapely.get_coordinates(h), dtype=np.float64)
    return np.asarray(h.exterior.coords, dtype=np.float64)[:-1]


@dataclass(frozen=True)
class Transfer:
    """A found transfer: the grasp, the robot's poses from grab to release (the first
    is the grasp pose), the obstacle's footprint at release, translation length and
    rotation (radians, absolute sum), and the search cost (c1 + transfer)."""

    grasp: Grasp
    poses: list[Pose]
    released: Polygon
    translation: float
    rotation: float
    cost: float
    c1_cost: float
    #: ``social_weight`` x the placement cost of ``released`` (0 when the weight is 0).
    social: float = 0.0
    #: The obstacles a chain push moved ahead of the held one, and where it left them.
    chained: tuple[tuple[str, Polygon], ...] = ()

    @property
    def chained_ids(self) -> tuple[str, ...]:
        """The obstacles the transfer's push pushes ahead of it (a chain push)."""
        return tuple(cid for cid, _ in self.chained)

    @property
    def ahead(self) -> str:
        """What the plan's reason says of a chain push (", pushing box_3 ahead")."""
        return "".join(f", pushing {c} ahead" for c in self.chained_ids)

    @property
    def transfer_cost(self) -> float:
        return self.cost - self.c1_cost


def grasps(
    polygon: Polygon, radius: float, clearance: float, per_edge: int | None = None
) -> list[Grasp]:
    """The grasps of each edge: at its midpoint (the ``q_manip`` of
    :mod:`snamo.planners.actions`), then, with ``per_edge`` 3 or more, at
    ``(per_edge - 1) // 2`` evenly spaced points on either side of it, the outermost
    ``GRASP_END_MARGIN`` from the edge's ends (an edge too short for them: its middle
    only), the robot facing the edge, its disc ``clearance`` from it. Per edge: the
    middle first, then by distance from it. ``per_edge`` None: :data:`GRASPS_PER_EDGE`."""
    per_edge = GRASPS_PER_EDGE if per_edge is None else per_edge
    v = ccw_vertices(polygon)
    out = []
    for i in range(len(v)):
        a, b = v[i], v[(i + 1) % len(v)]
        ex, ey = float(b[0] - a[0]), float(b[1] - a[1])
        n = math.hypot(ex, ey)
        if n < 1e-9:
            continue
        nx, ny = ey / n, -ex / n
        mx, my = float(a[0] + b[0]) / 2.0, float(a[1] + b[1]) / 2.0
        d = radius + clearance
        offsets = [0.0]
        half = n / 2.0 - GRASP_END_MARGIN
        k = (per_edge - 1) // 2
        if k > 0 and half > 1e-6:
            along = [s * half * j / k for j in range(1, k + 1) for s in (-1.0, 1.0)]
            offsets += sorted(along, key=lambda t: (abs(t), t))
        yaw = math.atan2(-ny, -nx)
        for k, t in enumerate(offsets):
            x, y = mx + ex / n * t + nx * d, my + ey / n * t + ny * d
            out.append(Grasp(i, Pose(x, y, yaw), (-nx, -ny), t, k))
    return out


def access_cells(
    index: ExactIndex,
    frame: GridFrame,
    polygon: Polygon,
    radius: float,
    clearance: float,
    field: np.ndarray,
) -> list[tuple[int, int]]:
    """The cells of the grasps of the obstacle at ``polygon`` that the robot cannot reach
    (``field``: its cost field on the grid of ``frame``): in bounds, but covered or cut
    off by other entities."""
    out = []
    for g in grasps(polygon, radius, clearance, 1):
        if index.in_bounds(g.pose.x, g.pose.y, radius):
            ix, iy = frame.world_to_cell(g.pose.x, g.pose.y)
            if not math.isfinite(field[iy, ix]):
                out.append((ix, iy))
    return out


class ManipSearch:
    """One manipulation search of one obstacle (index ``io`` of ``index``)."""

    def __init__(
        self,
        index: ExactIndex,
        io: int,
        radius: float,
        step: float,
        rotation_unit: float,
        rotation_cost: float,
        push_cost: float,
        allow_pull: bool,
        allow_turn: bool,
        out_of_time: Callable[[], bool],
        chain: ChainWorld | None = None,
    ) -> None:
        self.index, self.io, self.r = index, io, radius
        #: chain pushes (:mod:`.chain`): None, a push stops at what it meets
        self.chain = chain
        self.step, self.unit = step, rotation_unit
        self.rot_cost = rotation_cost * step * push_cost
        self.push_cost = push_cost
        self.allow_pull, self.allow_turn = allow_pull, allow_turn
        self.out_of_time = out_of_time
        self.expansions = 0
        self._helds: list[_Held] = []
        self._screen = index.screen
        #: what stopped its chain pushes (:class:`.clearing.Stops`), when asked
        self.stops: Stops | None = None

    # -- what is held --------------------------------------------------------------------
    def _held(self, grasp: Grasp, v0: np.ndarray, sv0: np.ndarray) -> _Held:
        """The held obstacle of ``grasp`` in the robot's frame (:class:`_Held`)."""
        p = grasp.pose
        c, s = math.cos(p.yaw), math.sin(p.yaw)
        back = np.array([[c, -s], [s, c]])  # local = (world - p) @ back (rotation by -yaw)
        lv = (v0 - (p.x, p.y)) @ back
        ls = (sv0 - (p.x, p.y)) @ back
        parts: list[tuple[str, np.ndarray]] = [
            ("verts", lv),
            ("turn+", rotate_points(lv, 0.0, 0.0, self.unit)),
            ("turn-", rotate_points(lv, 0.0, 0.0, -self.unit)),
            ("push", _hull(np.concatenate([ls, ls + (self.step, 0.0)]))),
        ]
        if self.allow_pull:
            parts.append(("pull", _hull(np.concatenate([ls, ls - (self.step, 0.0)]))))
        if self.chain is not None:
            parts.append(("ahead", _hull(np.concatenate([lv, lv + (self.step + CHAIN_GAP, 0)]))))
        if self.allow_turn:
            parts.append(("sweep+", _hull(rotation_points(ls, 0.0, 0.0, self.unit))))
            parts.append(("sweep-", _hull(rotation_points(ls, 0.0, 0.0, -self.unit))))
        at: dict[str, slice] = {}
        k = 0
        for name, a in parts:
            at[name] = slice(k, k + len(a))
            k += len(a)
        sweeps = {op: at[name] for op, name in (("push", "push"), ("pull", "pull"),
                  ("turn+", "sweep+"), ("turn-", "sweep-")) if name in at}  # fmt: skip
        pts = np.ascontiguousarray(np.concatenate([a for _, a in parts]))
        ahead = at.get("ahead")
        ahead_at = None if ahead is None else np.array([0, ahead.stop - ahead.start], np.int64)
        return _Held(pts, ls, at["verts"], (at["turn+"], at["turn-"]), sweeps, ahead, ahead_at)

    def _world(self, n: _Node) -> np.ndarray:
        """The held part's points (:class:`_Held`) at node ``n``."""
        c, s = math.cos(n.yaw), math.sin(n.yaw)
        return self._helds[n.grasp].pts @ np.array([[c, s], [-s, c]]) + (n.x, n.y)

    # -- transitions ---------------------------------------------------------------------
    def successors(
        self, n: _Node, world: np.ndarray | None = None
    ) -> list[tuple[str, float, float, float, float, float, bool, ChainState]]:
        """``(op, x, y, yaw, cost, length, contact)`` of the valid transitions from ``n``,
        all checked in one vectorised pass by the executor's sweep rule
        (:mod:`snamo.world.sweep`: the shrunk footprint swept, the held part's sweeps of
        :class:`_Held` placed at ``n``; ``world``: those points, when the caller has
        them); with :data:`PUSH_TO_CONTACT`, a blocked push or pull is replaced by the
        longest clear part of it (``contact``; :meth:`_to_contact`), and, with a
        :attr:`chain`, by a chain push too when it meets an obstacle the robot may move
        (a node whose chain moved something only pushes on, by the chain rule)."""
        held = self._helds[n.grasp]
        w = self._world(n) if world is None else world
        if n.chain:
            return self._chain_step(n, w)
        c, s = math.cos(n.yaw), math.sin(n.yaw)
        xmin, ymin, xmax, ymax = self.index.bounds
        r = self.r
        # (op, x, y, yaw, cost, the sweep's slice of ``w``), in bounds: the robot, and
        # the obstacle's box after (a translated box is the box translated, exactly)
        live: list[tuple[str, float, float, float, float, slice]] = []
        v = w[held.verts]
        lo, hi = v.min(axis=0), v.max(axis=0)
        x0, y0, x1, y1 = float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])

        def inside(x: float, y: float, bx0: float, by0: float, bx1: float, by1: float) -> bool:
            return (
                bx0 >= xmin and by0 >= ymin and bx1 <= xmax and by1 <= ymax
                and xmin + r <= x <= xmax - r and ymin + r <= y <= ymax - r
            )  # fmt: skip

        moves = [("push", 1.0)] + ([("pull", -1.0)] if self.allow_pull else [])
        for op, sign in moves:
            dx, dy = sign * self.step * c, sign * self.step * s
            x, y = n.x + dx, n.y + dy
            if inside(x, y, x0 + dx, y0 + dy, x1 + dx, y1 + dy):
                live.append((op, x, y, n.yaw, self.push_cost * self.step, held.sweeps[op]))
        if self.allow_turn:
            for d, vs, op in ((self.unit, held.turned[0], "turn+"),
                              (-self.unit, held.turned[1], "turn-")):  # fmt: skip
                if n.op == "turn" and n.turn * d < 0:
                    continue  # never undo the turn just made
                tv = w[vs]
                lo, hi = tv.min(axis=0), tv.max(axis=0)
                if inside(n.x, n.y, float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])):
                    live.append(("turn", n.x, n.y, wrap_angle(n.yaw + d), self.rot_cost,
                                 held.sweeps[op]))  # fmt: skip
        ok = self._clear(n, live, w) if live else np.zeros(0, dtype=bool)
        out: list[tuple[str, float, float, float, float, float, bool, ChainState]] = [
            (*cd[:5], self.step if cd[0] != "turn" else 0.0, False, ())
            for cd, good in zip(live, ok, strict=True) if good
        ]  # fmt: skip
        if held.ahead is not None and out and out[0][0] == "push":
            # A clear push step that ends within CHAIN_GAP of something, by the true
            # footprint: the chain rule's answer (it may join a body there, which the
            # executor's rule does CHAIN_GAP before the contact, wherever steps are cut).
            assert held.ahead_at is not None
            if not self._screen.sweeps_clear(w[held.ahead], held.ahead_at, self.io)[0]:
                out[:1] = self._chain_step(n, w)
        if PUSH_TO_CONTACT:
            done = {cd[0] for cd, good in zip(live, ok, strict=True) if good}
            for op, sign in moves:
                if op in done:
                    continue
                if op == "push" and self.chain is not None:
                    chained = self._chain_step(n, w)
                    if chained and chained[0][7]:
                        out += chained  # the push moved another obstacle ahead of it
                t = self._to_contact(n, sign)
                if t > 0.0:
                    x, y = n.x + sign * t * c, n.y + sign * t * s
                    if inside(x, y, x0 + x - n.x, y0 + y - n.y, x1 + x - n.x, y1 + y - n.y):
                        out.append((op, x, y, n.yaw, self.push_cost * t, t, True, ()))
        return out

    def _chain_step(
        self, n: _Node, w: np.ndarray
    ) -> list[tuple[str, float, float, float, float, float, bool, ChainState]]:
        """The push step from ``n`` under the chain rule (:mod:`.chain`): none, or one
        (cut short against what stops the chain: ``contact``, tested for release only)."""
        assert self.chain is not None
        c, s = math.cos(n.yaw), math.sin(n.yaw)
        held = shapely.polygons(w[self._helds[n.grasp].verts])
        res, state = self.chain.step(held, n.chain, n.x, n.y, self.step * c, self.step * s)
        if self.stops is not None and res.short_of(self.step):
            self.stops.record(self.chain, held, res, state, c, s)
        t = res.length
        if t <= 0.0:
            return []
        x, y = n.x + t * c, n.y + t * s
        return [("push", x, y, n.yaw, self.push_cost * t, t, t < self.step - 1e-12, state)]

    def _clear(
        self, n: _Node, live: list[tuple[str, float, float, float, float, slice]], w: np.ndarray
    ) -> np.ndarray:
        """Which of the transitions ``live`` from ``n`` are clear (:meth:`successors`)."""
        ring_at = [0]
        for cd in live:
            ring_at.append(ring_at[-1] + cd[5].stop - cd[5].start)
        pts = np.concatenate([w[cd[5]] for cd in live]) if len(live) > 1 else w[live[0][5]]
        ok = self._screen.sweeps_clear(pts, np.array(ring_at, dtype=np.int64), self.io)
        segs = [(i, cd) for i, cd in enumerate(live) if cd[0] != "turn" and ok[i]]
        if segs:
            ends = np.array([(n.x, n.y, cd[1], cd[2]) for _, cd in segs], dtype=np.float64)
            good = self._screen.segments_clear(ends, self.io, self.r - CONTACT_TOL)
            for (i, _), g in zip(segs, good, strict=True):
                ok[i] = g
        return ok

    def _to_contact(self, n: _Node, sign: float) -> float:
        """The longest translation (up to ``push_step``, forwards for ``sign`` 1,
        backwards for -1) from ``n`` whose sweep (held obstacle and robot, the rule of
        :meth:`successors`) is clear, to ``push_step / CONTACT_SPLITS ** CONTACT_PASSES``
        (0: none). Clear sweeps are nested (a shorter translation's sweep lies in a
        longer one's), so each pass tries ``CONTACT_SPLITS - 1`` lengths at once and
        keeps the longest clear one below the shortest blocked one."""
        held = self._helds[n.grasp]
        c, s = math.cos(n.yaw), math.sin(n.yaw)
        rot = np.array([[c, s], [-s, c]])
        lo, hi = 0.0, self.step
        k = CONTACT_SPLITS
        for _ in range(CONTACT_PASSES):
            ts = lo + (hi - lo) * np.arange(1, k) / k
            ls = held.shrunk
            m = len(ls)
            pts = np.concatenate([ls] + [ls + (sign * t, 0.0) for t in ts]).reshape(-1, 2)
            both = np.concatenate(
                [np.concatenate([pts[:m], pts[(i + 1) * m : (i + 2) * m]]) for i in range(k - 1)]
            )
            hulls = shapely.convex_hull(
                shapely.multipoints(both, indices=np.repeat(np.arange(k - 1), 2 * m))
            )
            rings, at = shapely.get_coordinates(shapely.get_exterior_ring(hulls), return_index=True)
            keep = np.ones(len(at), dtype=bool)  # drop each closed ring's repeated end
            last = np.flatnonzero(np.diff(np.append(at, -1)) != 0)
            keep[last] = False
            rings, at = rings[keep], at[keep]
            ring_at = np.searchsorted(at, np.arange(k), side="left").astype(np.int64)
            wpts = rings @ rot + (n.x, n.y)
            ok = self._screen.sweeps_clear(wpts, ring_at, self.io)
            ends = np.array([(n.x, n.y, n.x + sign * t * c, n.y + sign * t * s) for t in ts])
            ok &= self._screen.segments_clear(ends, self.io, self.r - CONTACT_TOL)
            bad = np.flatnonzero(~ok)
            first_bad = int(bad[0]) if bad.size else k - 1
            if first_bad > 0:
                lo = float(ts[first_bad - 1])
            if first_bad < k - 1:
                hi = float(ts[first_bad])
        return lo

    # -- the search ----------------------------------------------------------------------
    def run(
        self,
        polygon: Polygon,
        starts: list[tuple[Grasp, float]],
        is_release: Release,
        wanted: int = 1,
        spread: float = 0.0,
    ) -> list[Transfer]:
        """:meth:`search` from ``starts``; with :data:`MIDDLES_FIRST`, from the edges'
        middles first, and from every grasp only when that finds no release (each pass
        up to :data:`MAX_EXPANSIONS`; ``expansions``: both)."""
        mid = [st for st in starts if st[0].slot == 0]
        if not MIDDLES_FIRST or len(mid) == len(starts):
            return self.search(polygon, starts, is_release, wanted, spread)
        found = self.search(polygon, mid, is_release, wanted, spread) if mid else []
        if found or self.out_of_time():
            return found
        first, self.expansions = self.expansions, 0
        found = self.search(polygon, starts, is_release, wanted, spread)
        self.expansions += first
        return found

    def search(
        self,
        polygon: Polygon,
        starts: list[tuple[Grasp, float]],
        is_release: Release,
        wanted: int = 1,
        spread: float = 0.0,
    ) -> list[Transfer]:
        """Up to ``wanted`` releases in order of cost, from the grasps ``starts`` (each with
        the cost of its ``c1``); a later one's footprint at least ``spread`` from the
        earlier ones' (centroids), so that backtracking has real alternatives.
        ``is_release(vertices, x, y, chained)``: is the obstacle at ``vertices`` (its
        open ring, counter-clockwise) released, the robot at (x, y), the obstacles a
        chain push moved where ``chained`` has them?"""
        heap: list[_Node] = []
        seq = 0
        v0 = np.asarray(polygon.exterior.coords, dtype=np.float64)[:-1]
        sv0 = shrunk_vertices(polygon)
        self._helds = [self._held(g, v0, sv0) for g, _ in starts]
        # a rigid motion keeps the ring's orientation: is_release's vertices are made
        # counter-clockwise as ccw_vertices makes them (reversed when clockwise)
        x0, y0 = v0[:, 0], v0[:, 1]
        flip = float(np.dot(x0, np.roll(y0, -1)) - np.dot(np.roll(x0, -1), y0)) < 0.0
        for gi, (g, c1) in enumerate(starts):
            heapq.heappush(heap, _Node(c1, seq, g.pose.x, g.pose.y, g.pose.yaw, gi))
            seq += 1
        seen: set[tuple[object, ...]] = set()
        found: list[Transfer] = []
        q = self.step
        n_rot = max(1, round(2.0 * math.pi / self.unit))

        def key_of(
            x: float, y: float, yaw: float, contact: bool, gi: int, chain: ChainState
        ) -> tuple[object, ...]:
            # a configuration pushed until contact is apart from the step lattice; the
            # robot at one pose holds the obstacle elsewhere from another point of an edge
            ix, iy, it = round(x / q), round(y / q), round(yaw / self.unit) % n_rot
            return (ix, iy, it, int(contact), starts[gi][0].slot, state_key(chain))

        while heap and self.expansions < MAX_EXPANSIONS and not self.out_of_time():
            n = heapq.heappop(heap)
            key = key_of(n.x, n.y, n.yaw, n.contact, n.grasp, n.chain)
            if key in seen:
                continue
            seen.add(key)
            self.expansions += 1
            w = self._world(n)
            if n.parent is not None:
                v = w[self._helds[n.grasp].verts]
                bodies = (
                    released_bodies(self.chain, n.chain, n.yaw)
                    if self.chain is not None and n.chain
                    else ()
                )
                v = np.ascontiguousarray(v[::-1]) if flip else v
                released = is_release(v, n.x, n.y, bodies)
            else:
                released = False
            if released:
                t = self._transfer(n, starts, w)
                far = all(
                    t.released.centroid.distance(o.released.centroid) >= spread for o in found
                )
                if far:
                    found.append(t)
                    if len(found) >= wanted:
                        break
            if n.contact:
                continue
            for op, x, y, yaw, cost, length, contact, chain in self.successors(n, w):
                if key_of(x, y, yaw, contact, n.grasp, chain) in seen:
                    continue
                turn = wrap_angle(yaw - n.yaw) if op == "turn" else 0.0
                rot = n.rotation + abs(turn)
                child = _Node(n.cost + cost, seq, x, y, yaw, n.grasp, n, op, rot, turn, length,
                              contact, chain)  # fmt: skip
                heapq.heappush(heap, child)
                seq += 1
        return found

    def _transfer(self, n: _Node, starts: list[tuple[Grasp, float]], world: np.ndarray) -> Transfer:
        poses: list[Pose] = []
        trans = 0.0
        m: _Node | None = n
        while m is not None:
            poses.append(Pose(m.x, m.y, m.yaw))
            trans += m.length
            m = m.parent
        poses.reverse()
        g, c1 = starts[n.grasp]
        released = shapely.polygons(world[self._helds[n.grasp].verts])
        chained = (
            released_bodies(self.chain, n.chain, n.yaw)
            if self.chain is not None and n.chain
            else ()
        )
        return Transfer(g, poses, released, trans, n.rotation, n.cost, c1, chained=chained)


def covers(polygon: BaseGeometry, x: float, y: float, inflation: float) -> bool:
    """Does the obstacle at ``polygon`` keep the robot's disc (the grid's inflation)
    off the point (x, y)?"""
    return bool(polygon.distance(Point(x, y)) < inflation - CONTACT_TOL)
