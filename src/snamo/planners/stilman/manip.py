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
from snamo.planners.actions import ccw_vertices
from snamo.planners.context import ExactIndex
from snamo.world.sweep import rotate_points, rotation_points, shrunk_vertices

#: Transfer configurations expanded per manipulation search at most.
MAX_EXPANSIONS = 4000


@dataclass(frozen=True)
class Grasp:
    """Where the robot grabs: facing the middle of ``edge``, from outside."""

    edge: int
    pose: Pose
    normal: tuple[float, float]  # inward normal of the edge (the push direction)


@dataclass(order=True)
class _Node:
    cost: float
    seq: int
    x: float = field(compare=False)
    y: float = field(compare=False)
    yaw: float = field(compare=False)
    verts: np.ndarray = field(compare=False)  # the held obstacle's vertices
    sv: np.ndarray = field(compare=False)  # and those of its shrunk footprint (sweeps)
    grasp: int = field(compare=False)
    parent: _Node | None = field(compare=False, default=None)
    op: str = field(compare=False, default="grab")  # grab | push | pull | turn
    rotation: float = field(compare=False, default=0.0)  # radians turned so far
    turn: float = field(compare=False, default=0.0)  # the signed turn that made it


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

    @property
    def transfer_cost(self) -> float:
        return self.cost - self.c1_cost


def grasps(polygon: Polygon, radius: float, clearance: float) -> list[Grasp]:
    """One grasp per edge, at its midpoint (the ``q_manip`` of :mod:`snamo.planners.actions`)."""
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
        out.append(Grasp(i, Pose(mx + nx * d, my + ny * d, math.atan2(-ny, -nx)), (-nx, -ny)))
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
    ) -> None:
        self.index, self.io, self.r = index, io, radius
        self.step, self.unit = step, rotation_unit
        self.rot_cost = rotation_cost * step * push_cost
        self.push_cost = push_cost
        self.allow_pull, self.allow_turn = allow_pull, allow_turn
        self.out_of_time = out_of_time
        self.expansions = 0

    # -- transitions ---------------------------------------------------------------------
    def successors(
        self, n: _Node
    ) -> list[tuple[str, float, float, float, np.ndarray, np.ndarray, float]]:
        """``(op, x, y, yaw, vertices, shrunk vertices, cost)`` of the valid transitions
        from ``n``, all checked in one vectorised pass by the executor's sweep rule
        (:mod:`snamo.world.sweep`: the shrunk footprint swept)."""
        c, s = math.cos(n.yaw), math.sin(n.yaw)
        cand: list[tuple[str, float, float, float, np.ndarray, np.ndarray, float, np.ndarray]]
        cand = []
        moves = [("push", 1.0)] + ([("pull", -1.0)] if self.allow_pull else [])
        for op, sign in moves:
            dx, dy = sign * self.step * c, sign * self.step * s
            sv = n.sv + (dx, dy)
            cost = self.push_cost * self.step
            cand.append((op, n.x + dx, n.y + dy, n.yaw, n.verts + (dx, dy), sv, cost,
                         np.concatenate([n.sv, sv])))  # fmt: skip
        if self.allow_turn:
            for d in (self.unit, -self.unit):
                if n.op == "turn" and n.turn * d < 0:
                    continue  # never undo the turn just made
                pts = rotation_points(n.sv, n.x, n.y, d)
                turned = rotate_points(n.verts, n.x, n.y, d)
                sv = rotate_points(n.sv, n.x, n.y, d)
                yaw = wrap_angle(n.yaw + d)
                cand.append(("turn", n.x, n.y, yaw, turned, sv, self.rot_cost, pts))
        xmin, ymin, xmax, ymax = self.index.bounds
        r = self.r
        live = []
        for cd in cand:
            x, y, v = cd[1], cd[2], cd[4]
            if (
                v[:, 0].min() >= xmin and v[:, 1].min() >= ymin
                and v[:, 0].max() <= xmax and v[:, 1].max() <= ymax
                and xmin + r <= x <= xmax - r and ymin + r <= y <= ymax - r
            ):  # fmt: skip
                live.append(cd)
        if not live:
            return []
        sizes = [len(cd[7]) for cd in live]
        sweeps = shapely.convex_hull(
            shapely.multipoints(
                np.concatenate([cd[7] for cd in live]),
                indices=np.repeat(np.arange(len(live)), sizes),
            )
        )
        ok = np.ones(len(live), dtype=bool)
        hits = self.index.tree.query(sweeps, predicate="intersects")
        ok[hits[0][hits[1] != self.io]] = False
        segs = [(i, cd) for i, cd in enumerate(live) if cd[0] != "turn"]
        if segs:
            lines = shapely.linestrings([[(n.x, n.y), (cd[1], cd[2])] for _, cd in segs])
            d = self.r - CONTACT_TOL
            hits = self.index.tree.query(lines, predicate="dwithin", distance=d)
            bad = hits[0][hits[1] != self.io]
            ok[[segs[int(b)][0] for b in bad]] = False
        return [cd[:7] for cd, good in zip(live, ok, strict=True) if good]

    # -- the search ----------------------------------------------------------------------
    def run(
        self,
        polygon: Polygon,
        starts: list[tuple[Grasp, float]],
        is_release: Callable[[Polygon, float, float], bool],
        wanted: int = 1,
        spread: float = 0.0,
    ) -> list[Transfer]:
        """Up to ``wanted`` releases in order of cost, from the grasps ``starts`` (each with
        the cost of its ``c1``); a later one's footprint at least ``spread`` from the
        earlier ones' (centroids), so that backtracking has real alternatives."""
        heap: list[_Node] = []
        seq = 0
        v0 = np.asarray(polygon.exterior.coords, dtype=np.float64)[:-1]
        sv0 = shrunk_vertices(polygon)
        for gi, (g, c1) in enumerate(starts):
            heapq.heappush(heap, _Node(c1, seq, g.pose.x, g.pose.y, g.pose.yaw, v0, sv0, gi))
            seq += 1
        seen: set[tuple[int, int, int]] = set()
        found: list[Transfer] = []
        q = self.step
        n_rot = max(1, round(2.0 * math.pi / self.unit))
        while heap and self.expansions < MAX_EXPANSIONS and not self.out_of_time():
            n = heapq.heappop(heap)
            key = (round(n.x / q), round(n.y / q), round(n.yaw / self.unit) % n_rot)
            if key in seen:
                continue
            seen.add(key)
            self.expansions += 1
            if n.parent is not None and is_release(shapely.polygons(n.verts), n.x, n.y):
                t = self._transfer(n, starts)
                far = all(
                    t.released.centroid.distance(o.released.centroid) >= spread for o in found
                )
                if far:
                    found.append(t)
                    if len(found) >= wanted:
                        break
            for op, x, y, yaw, v, sv, cost in self.successors(n):
                k2 = (round(x / q), round(y / q), round(yaw / self.unit) % n_rot)
                if k2 in seen:
                    continue
                turn = wrap_angle(yaw - n.yaw) if op == "turn" else 0.0
                rot = n.rotation + abs(turn)
                child = _Node(n.cost + cost, seq, x, y, yaw, v, sv, n.grasp, n, op, rot, turn)
                heapq.heappush(heap, child)
                seq += 1
        return found

    def _transfer(self, n: _Node, starts: list[tuple[Grasp, float]]) -> Transfer:
        poses: list[Pose] = []
        trans = 0.0
        m: _Node | None = n
        while m is not None:
            poses.append(Pose(m.x, m.y, m.yaw))
            if m.op in ("push", "pull"):
                trans += self.step
            m = m.parent
        poses.reverse()
        g, c1 = starts[n.grasp]
        return Transfer(g, poses, shapely.polygons(n.verts), trans, n.rotation, n.cost, c1)


def covers(polygon: BaseGeometry, x: float, y: float, inflation: float) -> bool:
    """Does the obstacle at ``polygon`` keep the robot's disc (the grid's inflation)
    off the point (x, y)?"""
    return bool(polygon.distance(Point(x, y)) < inflation - CONTACT_TOL)
