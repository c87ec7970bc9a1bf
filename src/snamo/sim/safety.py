"""The true world as the simulator checks it: what a robot disc or an obstacle
footprint would overlap (contact allowed), and the safety invariant."""

from __future__ import annotations

from dataclasses import replace

import shapely
from shapely import STRtree
from shapely.geometry import Point, Polygon

from snamo.geometry import CONTACT_TOL, PieceTree
from snamo.world.knowledge import Knowledge, KnownObstacle
from snamo.world.sweep import swept_footprint, swept_rotation
from snamo.world.world import Wall, World


class SafetyViolation(RuntimeError):
    """The true world was violated (robot or pushed obstacle overlapping something)."""


class TruthIndex:
    """Spatial index of the true walls and obstacles (rebuilt after a push moved one)."""

    def __init__(self, truth: World, radius: float) -> None:
        self.truth = truth
        self.radius = radius
        walls = [w.polygon for w in truth.walls]
        self._wall_tree: PieceTree | None = PieceTree(walls) if walls else None
        self._obst_ids: list[str] = []
        self._obst_tree: STRtree | None = None
        self.snapshot: dict[str, shapely.Geometry] = {}
        self.rebuild()

    def rebuild(self) -> None:
        """Index the true obstacles again; also the trace's snapshot of them."""
        self.snapshot = {i: o.polygon for i, o in self.truth.obstacles.items()}
        self._obst_ids = list(self.truth.obstacles)
        polys = [self.truth.obstacles[i].polygon for i in self._obst_ids]
        self._obst_tree = STRtree(polys) if polys else None

    def hits_disc(self, geom: shapely.Geometry, exclude: str | None) -> list[str]:
        """True entities the robot disc swept along ``geom`` overlaps (contact allowed)."""
        d = self.radius - CONTACT_TOL
        out: list[str] = []
        if self._wall_tree is not None:
            for i in self._wall_tree.query(geom, predicate="dwithin", distance=d):
                out.append("wall:" + self.truth.walls[int(i)].id)
        if self._obst_tree is not None:
            for i in self._obst_tree.query(geom, predicate="dwithin", distance=d):
                oid = self._obst_ids[int(i)]
                if oid != exclude:
                    out.append(oid)
        return out

    def hits_poly(self, poly: shapely.Geometry, exclude: str) -> list[str]:
        """True entities a (shrunk) obstacle footprint or sweep intersects."""
        out: list[str] = []
        if self._wall_tree is not None:
            for i in self._wall_tree.query(poly, predicate="intersects"):
                out.append("wall:" + self.truth.walls[int(i)].id)
        if self._obst_tree is not None:
            for i in self._obst_tree.query(poly, predicate="intersects"):
                oid = self._obst_ids[int(i)]
                if oid != exclude:
                    out.append(oid)
        xmin, ymin, xmax, ymax = self.truth.bounds
        bx0, by0, bx1, by1 = poly.bounds
        if bx0 < xmin - 1e-9 or by0 < ymin - 1e-9 or bx1 > xmax + 1e-9 or by1 > ymax + 1e-9:
            out.append("bounds")
        return out

    def push_blockers(self, oid: str, x: float, y: float, nx: float, ny: float) -> list[str]:
        """What stops one push step of true obstacle ``oid``, the robot moving from
        (x, y) to (nx, ny) with it (empty: the step is free). The obstacle's swept
        footprint (:func:`~snamo.world.sweep.swept_footprint`, the planner's rule) and
        the robot's swept disc against every other true entity and the bounds."""
        o = self.truth.obstacles[oid]
        if not o.movable:
            return ["(does not move)"]
        out = self.hits_poly(swept_footprint(o.polygon, nx - x, ny - y), oid)
        return out + self.hits_disc(shapely.linestrings([(x, y), (nx, ny)]), oid)

    def turn_blockers(self, oid: str, x: float, y: float, dtheta: float) -> list[str]:
        """What stops one turn in place of the robot at (x, y) holding true obstacle
        ``oid`` (empty: the turn is free): the obstacle's swept footprint under the
        rotation (:func:`~snamo.world.sweep.swept_rotation`, the planner's rule)."""
        o = self.truth.obstacles[oid]
        if not o.movable:
            return ["(does not move)"]
        return self.hits_poly(swept_rotation(o.polygon, x, y, dtheta), oid)

    def drift_blockers(
        self,
        oid: str,
        tx: float,
        ty: float,
        pivot: tuple[float, float],
        dtheta: float,
        after: Polygon,
        robot: tuple[tuple[float, float], tuple[float, float]],
    ) -> list[str]:
        """What stops one noisy push step of true obstacle ``oid`` (issue 23): translated
        by (tx, ty), then rotated by ``dtheta`` about ``pivot`` (already translated), to
        ``after``, the robot moving along ``robot`` (from, to). The planner's one sweep
        rule for each part (:func:`~snamo.world.sweep.swept_footprint`, then
        :func:`~snamo.world.sweep.swept_rotation`) against every other true entity and
        the bounds; the robot's swept disc; and the robot's disc at the end against the
        obstacle itself (``"(robot)"``: a rotation may not swing it into the robot)."""
        o = self.truth.obstacles[oid]
        if not o.movable:
            return ["(does not move)"]
        out = self.hits_poly(swept_footprint(o.polygon, tx, ty), oid)
        if dtheta != 0.0:
            moved = shapely.transform(o.polygon, lambda c: c + (tx, ty))
            out += self.hits_poly(swept_rotation(moved, pivot[0], pivot[1], dtheta), oid)
        out += self.hits_disc(shapely.linestrings(list(robot)), oid)
        (ex, ey) = robot[1]
        if after.distance(Point(ex, ey)) < self.radius - CONTACT_TOL:
            out.append("(robot)")
        return out

    def check(self, x: float, y: float, pushed: str | None, where: str) -> None:
        """The safety invariant: the robot at (x, y) and the pushed obstacle overlap nothing."""
        hits = self.hits_disc(shapely.points(x, y), pushed)
        if hits:
            msg = f"{where}: robot at ({x:.3f}, {y:.3f}) overlaps {', '.join(hits)}"
            raise SafetyViolation(msg)
        if pushed is not None:
            shrunk = self.truth.obstacles[pushed].polygon.buffer(-CONTACT_TOL, join_style="mitre")
            hits = self.hits_poly(shrunk, pushed)
            if hits:
                msg = f"{where}: pushed obstacle {pushed} overlaps {', '.join(hits)}"
                raise SafetyViolation(msg)


def learn_by_contact(
    k: Knowledge, truth: World, hits: list[str], x: float, y: float, radius: float, where: str
) -> list[str]:
    """The robot at (x, y) touched entities it did not know: learn their parts within reach.

    Touching what it already knows there is a bug (:class:`SafetyViolation`, ``where`` first).
    """
    reach = Point(x, y).buffer(radius + 0.05)
    events = []
    for h in hits:
        if h.startswith("wall:"):
            wid = h[5:]
            wall = next(w for w in truth.walls if w.id == wid)
            known = k.walls.get(wid)
            part = wall.polygon.intersection(reach)
            geom = part if known is None else shapely.union(known.polygon, part)
            if known is not None and geom.equals(known.polygon):
                raise SafetyViolation(f"{where} wall {wid} at ({x:.3f}, {y:.3f})")
            k.set_wall(Wall(wid, geom))
        else:
            part = truth.obstacles[h].polygon.intersection(reach)
            known_o = k.obstacles.get(h)
            if known_o is None:
                k.set_obstacle(KnownObstacle(h, part.convex_hull))
            else:
                hull = shapely.union(known_o.polygon, part).convex_hull
                if hull.equals(known_o.polygon):
                    raise SafetyViolation(f"{where} obstacle {h} at ({x:.3f}, {y:.3f})")
                k.set_obstacle(replace(known_o, polygon=hull))
        events.append(f"contact with {h}")
    return events
