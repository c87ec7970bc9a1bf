"""Simulated perfect sensors: a geometric and a semantic annular sector (notes §6; paper §3).

Both sensors sit on the robot's centre and look along its heading; each is an
annular sector ``min_range <= d <= max_range``, ``|bearing - yaw| <= fov / 2``
(:class:`~snamo.scenario.model.SensorSpec`).

* Geometric sensor ("perfect segmentation"): every true entity whose overlap
  with the cone has area > ``AREA_TOL`` enters the knowledge ``w``. An obstacle
  is stored with the part seen; later views merge by convex hull (obstacles are
  convex, so the hull stays inside the truth). It becomes ``complete`` (and is
  stored with its exact true polygon) once its whole footprint was in the cone
  in one view, or once the merged hull equals the truth. A wall (learned only
  when ``robot.knows`` is ``nothing``) is the union of the parts seen and may be
  a MultiPolygon until complete.
* Semantic sensor: identifies an obstacle (sets its true class) only when its
  whole true footprint lies inside the semantic cone at the pose's heading. An
  obstacle identified this way is also geometrically complete (the camera saw
  all of it), and is added if it was not known yet.

Occlusion (``occlusion=True``; off by default, as in the paper): a point of an
entity is hidden when the segment from the sensor to it crosses another entity
(walls and *other* obstacles occlude; an entity never hides itself: perfect
segmentation). Instead of sampling points, the hidden region is computed as
polygons: the *shadow* of a convex occluder is bounded by its two tangent
vertices, the rays through them and a far arc beyond the sensor reach (it is
convex); a non-convex occluder casts the union of its edges' shadows. The part
seen is ``entity ∩ cone − ∪ shadows(others)``; identification (and completion in
one view) also needs ``area(entity ∩ ∪ shadows(others)) <= AREA_TOL``. This is
exact up to the polygonal far arc (whose chords stay beyond the reach).
Conventions: a shadow touching an entity only along a line (a box flush with a
wall, a ray grazing a corner) hides nothing; an occluder containing the sensor
is ignored. Perceived obstacle polygons are convex hulls of what was seen, so
with occlusion they may cover hidden parts *between* seen parts (still inside
the convex truth).

Arcs of the cone polygon are approximated by chords with vertices on the outer
arc and the inner chords outside the inner circle, so the polygon lies inside
the true sector (sagitta below ``resolution / 50``); the whole-in-cone test is
exact (:func:`snamo.grid.kernels.polygon.polygon_in_sector_many`).

People (issue 22): a person is seen by the geometric sensor when a part of their
disc (area > ``AREA_TOL``) lies in the geometric cone and, with occlusion, outside
the shadows of the walls and obstacles (the same shadows as for obstacles; people
hide nothing). The robot then knows their centre, velocity and radius as of that
step (:meth:`Sensors.see_humans` -> ``Knowledge.humans``, a
:class:`~snamo.people.state.SeenHuman`). People are not identified and not
obstacles: they move.

Speed: the truth is cached as bounding circles and vertex arrays (refreshed
when an obstacle's polygon object changes); each call pre-filters entities by
bounding circle against the cone and skips what ``w`` already knows completely
(and identified) before any shapely operation, so the common "nothing new in
view" call costs a few numpy operations.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from snamo.geometry import Pose, diameter
from snamo.grid.kernels.polygon import polygon_in_sector_many
from snamo.grid.occupancy import polygon_vertices
from snamo.people.state import HumanState, SeenHuman
from snamo.scenario.model import SensorSpec
from snamo.sim.identify import Identifiability, sector_diameter
from snamo.sim.visibility import AREA_TOL, TWO_PI, View, hull, is_full, near_mask, polygonal
from snamo.world.knowledge import Knowledge, KnownObstacle
from snamo.world.world import Wall, World

__all__ = ["AREA_TOL", "SensingResult", "Sensors", "sector_diameter", "sector_polygon"]


def sector_polygon(
    x: float,
    y: float,
    yaw: float,
    min_range: float,
    max_range: float,
    fov: float,
    segments_per_rad: float = 16,
) -> Polygon:
    """The annular sector as a polygon (a disc or annulus when ``fov >= 2 pi``).

    Outer-arc vertices lie on the ``max_range`` circle; inner-arc vertices are
    pushed out so that the inner chords stay outside the ``min_range`` circle:
    the polygon is inside the true sector.
    """
    full = is_full(fov)
    span = TWO_PI if full else max(float(fov), 0.0)
    n_seg = max(4 if full else 1, math.ceil(span * segments_per_rad))
    half_step = 0.5 * span / n_seg
    if full:
        t = np.linspace(0.0, TWO_PI, n_seg, endpoint=False)
    else:
        t = yaw + np.linspace(-0.5 * span, 0.5 * span, n_seg + 1)
    c, s = np.cos(t), np.sin(t)
    outer = np.column_stack((x + max_range * c, y + max_range * s))
    r_in = min_range / math.cos(half_step) if min_range > 0.0 else 0.0
    if full:
        if r_in <= 0.0:
            return Polygon(outer)
        inner = np.column_stack((x + r_in * c, y + r_in * s))[::-1]
        return Polygon(outer, [inner])
    if r_in <= 0.0:
        ring = np.vstack(([[x, y]], outer))
    else:
        ring = np.vstack((outer, np.column_stack((x + r_in * c, y + r_in * s))[::-1]))
    return Polygon(ring)


@dataclass
class SensingResult:
    """What one :meth:`Sensors.sense` call changed in the knowledge (ids, truth order).

    ``refined``: known obstacles whose perceived polygon grew or became complete.
    ``unidentifiable``: unidentified obstacles newly marked unidentifiable (their
    known outline fits the semantic cone at no pose:
    :class:`~snamo.sim.identify.Identifiability`).
    """

    new: list[str] = field(default_factory=list)
    refined: list[str] = field(default_factory=list)
    identified: list[str] = field(default_factory=list)
    walls: list[str] = field(default_factory=list)
    unidentifiable: list[str] = field(default_factory=list)

    @property
    def changed(self) -> bool:
        """Did the knowledge change (and so its ``version``)?"""
        return bool(
            self.new or self.refined or self.identified or self.walls or self.unidentifiable
        )


@dataclass(frozen=True, slots=True)
class _Entity:
    """A true wall or obstacle, with what the pre-filters and kernels need."""

    id: str
    polygon: Polygon
    verts: np.ndarray
    circle: tuple[float, float, float]  # bounding circle (cx, cy, r)
    diameter: float
    convex: bool
    cls: str | None = None  # obstacles only


def _entity(eid: str, polygon: Polygon, cls: str | None = None) -> _Entity:
    v = polygon_vertices(polygon)
    x0, y0, x1, y1 = polygon.bounds
    cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    r = float(np.sqrt(((v - (cx, cy)) ** 2).sum(axis=1)).max()) + 1e-9
    convex = abs(polygon.convex_hull.area - polygon.area) <= AREA_TOL
    return _Entity(eid, polygon, v, (cx, cy, r), diameter(v), convex, cls)


class Sensors:
    """The robot's two simulated sensors; :meth:`sense` updates a :class:`Knowledge`.

    ``truth`` is the world being sensed (it may change between calls: obstacle
    entries replaced by pushes; the cache follows polygon object identities, and
    the walls tuple's identity). ``resolution`` sets the accuracy of the cone
    polygon's arcs.
    """

    def __init__(
        self,
        geometric: SensorSpec,
        semantic: SensorSpec,
        truth: World,
        occlusion: bool = False,
        resolution: float = 0.05,
        mark_unidentifiable: bool = True,
    ) -> None:
        self.geometric = geometric
        self.semantic = semantic
        self.occlusion = bool(occlusion)
        self.resolution = float(resolution)
        self.reach = max(geometric.max_range, semantic.max_range)
        #: Diameter of the semantic sector: a wider obstacle can never be identified.
        self.semantic_diameter = sector_diameter(semantic)
        self.identifiability = Identifiability(semantic, truth.bounds, resolution)
        #: Mark unidentifiable obstacles (only S-NAMO's policy reads it: NAMO may skip it).
        self.mark_unidentifiable = bool(mark_unidentifiable)
        self._walls_src: tuple[Wall, ...] | None = None
        self._walls: list[_Entity] = []
        self._obs: list[_Entity] = []
        # Entity table (walls, then obstacles): bounding circles, convexity, vertex
        # means, and all vertices stacked with their owner's index.
        self._circ = np.zeros((0, 3))
        self._convex = np.zeros(0, dtype=bool)
        self._vmean = np.zeros((0, 2))
        self._verts = np.zeros((0, 2))
        self._owner = np.zeros(0, dtype=np.int64)
        # wall id -> (known Wall object last checked, is it the complete truth?)
        self._wall_state: dict[str, tuple[Wall, bool]] = {}
        self._sync(truth)

    # -- public ---------------------------------------------------------------------------
    def cone(self, spec: SensorSpec, pose: Pose) -> Polygon:
        """The sector of ``spec`` at ``pose`` as a polygon (see :func:`sector_polygon`)."""
        sagitta = self.resolution / 50.0
        spr = max(16.0, math.sqrt(max(spec.max_range, 1e-9) / (8.0 * sagitta)))
        return sector_polygon(
            pose.x, pose.y, pose.yaw, spec.min_range, spec.max_range, spec.fov, spr
        )

    def sense(self, truth: World, knowledge: Knowledge, pose: Pose) -> SensingResult:
        """Sense ``truth`` from ``pose``; add, refine and identify in ``knowledge`` in place.

        Changes go through the knowledge's ``set_*`` methods (each bumps its
        ``version``); a call that learns nothing leaves ``version`` unchanged.
        """
        self._sync(truth)
        res = SensingResult()
        nw = len(self._walls)
        fits = self.semantic_diameter + 1e-9
        # 1. Entities with something left to learn (cheap dict look-ups, no geometry).
        pending = [j for j, e in enumerate(self._walls) if not self._wall_complete(e, knowledge)]
        for i, e in enumerate(self._obs):
            k = knowledge.obstacles.get(e.id)
            if k is None or not k.complete or (not k.identified and e.diameter <= fits):
                pending.append(nw + i)
        # 2. Of those, the ones whose bounding circle may overlap a cone.
        work_w: list[int] = []
        work_o: list[tuple[int, bool, bool]] = []
        if pending:
            g, s = self.geometric, self.semantic
            near_g, near_s = near_mask(
                self._circ[pending],
                pose,
                ((g.min_range, g.max_range, g.fov), (s.min_range, s.max_range, s.fov)),
            )
            for idx, ng, ns in zip(pending, near_g.tolist(), near_s.tolist(), strict=True):
                if idx < nw:
                    if ng:
                        work_w.append(idx)
                    continue
                e = self._obs[idx - nw]
                k = knowledge.obstacles.get(e.id)
                if ns or (ng and (k is None or not k.complete)):
                    work_o.append((idx, ng, ns))
        # 3. Exact geometry for those only.
        if work_o or work_w:
            view = View(self, pose)
            for idx, ng, ns in work_o:
                self._sense_obstacle(idx, ng, ns, knowledge, pose, view, res)
            for idx in work_w:
                self._sense_wall(idx, knowledge, pose, view, res)
        if self.mark_unidentifiable:
            res.unidentifiable = self.identifiability.update(knowledge)
        return res

    def see_humans(
        self,
        humans: Sequence[HumanState],
        knowledge: Knowledge,
        pose: Pose,
        t_s: float,
    ) -> list[str]:
        """People seen from ``pose`` at simulated time ``t_s`` go into
        ``knowledge.humans`` (see the module doc). Returns the ids of people seen for the
        first time (truth order)."""
        if not humans:
            return []
        g = self.geometric
        xy = np.array([h.position for h in humans], dtype=np.float64)
        r = np.array([h.radius for h in humans], dtype=np.float64)
        circ = np.column_stack((xy, r))
        near = near_mask(circ, pose, ((g.min_range, g.max_range, g.fov),))[0]
        if not near.any():
            return []
        view = View(self, pose)
        first: list[str] = []
        for i in np.flatnonzero(near).tolist():
            h = humans[i]
            disc = shapely.Point(h.position).buffer(h.radius, quad_segs=8)
            seen = view.seen_part(-1, disc)
            if seen is None or seen.area <= AREA_TOL:
                continue
            if h.id not in knowledge.humans:
                first.append(h.id)
            knowledge.see_human(
                SeenHuman(h.id, h.position, h.velocity, h.radius, t_s, facing=h.heading)
            )
        return first

    # -- truth cache ----------------------------------------------------------------------
    def _sync(self, truth: World) -> None:
        changed = False
        if truth.walls is not self._walls_src:
            self._walls_src = truth.walls
            self._walls = [_entity(w.id, w.polygon) for w in truth.walls]
            self._wall_state = {}
            changed = True
        obs = truth.obstacles
        if len(obs) != len(self._obs) or any(
            e.polygon is not o.polygon or e.id != o.id or e.cls != o.cls
            for e, o in zip(self._obs, obs.values(), strict=False)
        ):
            old = {e.id: e for e in self._obs}
            ents = []
            for o in obs.values():
                e = old.get(o.id)
                if e is None or e.polygon is not o.polygon or e.cls != o.cls:
                    e = _entity(o.id, o.polygon, o.cls)
                ents.append(e)
            self._obs = ents
            changed = True
        if changed:
            ents = self._walls + self._obs
            self._circ = np.array([e.circle for e in ents], dtype=np.float64).reshape(-1, 3)
            self._convex = np.array([e.convex for e in ents], dtype=bool)
            self._vmean = np.array([e.verts.mean(axis=0) for e in ents]).reshape(-1, 2)
            self._verts = np.concatenate([e.verts for e in ents]) if ents else np.zeros((0, 2))
            self._owner = np.repeat(np.arange(len(ents)), [len(e.verts) for e in ents])

    def _entity_at(self, idx: int) -> _Entity:
        nw = len(self._walls)
        return self._walls[idx] if idx < nw else self._obs[idx - nw]

    # -- per entity -----------------------------------------------------------------------
    @staticmethod
    def _in_sector(e: _Entity, spec: SensorSpec, pose: Pose) -> bool:
        """Is the whole true footprint inside the sector (exact kernel)?"""
        return bool(
            polygon_in_sector_many(
                np.array([pose.x]),
                np.array([pose.y]),
                pose.yaw,
                e.verts,
                spec.min_range,
                spec.max_range,
                spec.fov,
            )[0]
        )

    def _sense_obstacle(
        self,
        idx: int,
        in_g: bool,
        in_s: bool,
        knowledge: Knowledge,
        pose: Pose,
        view: View,
        res: SensingResult,
    ) -> None:
        e = self._entity_at(idx)
        k = knowledge.obstacles.get(e.id)
        incomplete = k is None or not k.complete
        whole_g = in_g and incomplete and self._in_sector(e, self.geometric, pose)
        whole_s = (
            in_s
            and (k is None or not k.identified)
            and e.diameter <= self.semantic_diameter + 1e-9
            and self._in_sector(e, self.semantic, pose)
        )
        if (whole_g or whole_s) and view.hides_any(idx, e.polygon):
            whole_g = whole_s = False
        cls = e.cls if whole_s else None
        full = whole_g or whole_s  # the whole footprint seen in this view

        if k is None:
            if full:
                knowledge.set_obstacle(KnownObstacle(e.id, e.polygon, cls, complete=True))
            elif in_g and (seen := view.seen_part(idx, e.polygon)) is not None:
                knowledge.set_obstacle(KnownObstacle(e.id, hull(seen), None, complete=False))
            else:
                return
            res.new.append(e.id)
            if cls is not None:
                res.identified.append(e.id)
            return

        new_k = k
        if not k.complete:
            if full:
                new_k = replace(k, polygon=e.polygon, complete=True)
            elif in_g and (seen := view.seen_part(idx, e.polygon)) is not None:
                merged = hull(k.polygon, seen)
                if merged.area > k.polygon.area + AREA_TOL:
                    if (
                        merged.area >= e.polygon.area - AREA_TOL
                        and shapely.symmetric_difference(merged, e.polygon).area <= AREA_TOL
                    ):
                        new_k = replace(k, polygon=e.polygon, complete=True)
                    else:
                        new_k = replace(k, polygon=merged)
            if new_k is not k:
                res.refined.append(e.id)
        if cls is not None and not k.identified:
            new_k = replace(new_k, cls=cls)
            res.identified.append(e.id)
        if new_k is not k:
            knowledge.set_obstacle(new_k)

    def _wall_complete(self, e: _Entity, knowledge: Knowledge) -> bool:
        """Does ``w`` hold this wall exactly? (Identity first; a geometric check once.)"""
        kw = knowledge.walls.get(e.id)
        if kw is None:
            return False
        if kw.polygon is e.polygon:
            return True
        state = self._wall_state.get(e.id)
        if state is None or state[0] is not kw:
            done = (
                kw.polygon.area >= e.polygon.area - AREA_TOL
                and shapely.symmetric_difference(kw.polygon, e.polygon).area <= AREA_TOL
            )
            state = (kw, bool(done))
            self._wall_state[e.id] = state
        return state[1]

    def _sense_wall(
        self, idx: int, knowledge: Knowledge, pose: Pose, view: View, res: SensingResult
    ) -> None:
        e = self._walls[idx]
        kw = knowledge.walls.get(e.id)
        merged: BaseGeometry
        if self._in_sector(e, self.geometric, pose) and not view.hides_any(idx, e.polygon):
            merged = e.polygon
        else:
            seen = view.seen_part(idx, e.polygon)
            if seen is None:
                return
            if kw is None:
                merged = seen
            else:
                merged = polygonal(shapely.union(kw.polygon, seen))
                if merged.area <= kw.polygon.area + AREA_TOL:
                    return
            # area(A xor B) >= |area(A) - area(B)|: a part smaller by more than the
            # tolerance cannot be the whole wall (the same test, without the GEOS call).
            if (
                merged.area >= e.polygon.area - AREA_TOL
                and shapely.symmetric_difference(merged, e.polygon).area <= AREA_TOL
            ):
                merged = e.polygon
        knowledge.set_wall(Wall(e.id, merged))  # type: ignore[arg-type]  # may be multi
        res.walls.append(e.id)
