"""The two S-NAMO extensions (paper, section 3; notes, sections 6 and 7).

Social movability evaluation: an obstacle not yet identified is planned for
only with an observation component ``c0`` ending at a configuration from which
the semantic sensor sees it whole (``get_last_look_q``, ``compute_c0_c1``).

Social placement choice: ``not_in_taboo`` rejects any simulated placement whose
footprint intersects a taboo zone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely import STRtree

from snamo.geometry import CONTACT_TOL
from snamo.grid.kernels.polygon import (
    centring_yaw_many,
    points_polygon_distance,
    polygon_in_sector_many,
)
from snamo.grid.occupancy import OccupancyGrid
from snamo.grid.search import GridSearch
from snamo.planners.plan import Component, Kind
from snamo.planners.transit import Clear, attach, transit
from snamo.scenario.model import SensorSpec
from snamo.world.knowledge import Knowledge
from snamo.world.world import TabooZone


@dataclass(frozen=True)
class Observation:
    """``c0`` (to the observation configuration) and the ``c1`` that follows it."""

    c0: Component
    c1: Component
    yaw: float  # heading at the observation configuration


def sees_whole(points: np.ndarray, verts: np.ndarray, sensor: SensorSpec) -> np.ndarray:
    """For each position, does the sensor see the polygon whole when turned towards it?"""
    px = np.ascontiguousarray(points[:, 0])
    py = np.ascontiguousarray(points[:, 1])
    yaw = centring_yaw_many(px, py, verts)
    ok = polygon_in_sector_many(px, py, yaw, verts, sensor.min_range, sensor.max_range, sensor.fov)
    return ok, yaw


def get_last_look_q(c1: Component, verts: np.ndarray, sensor: SensorSpec) -> Observation | None:
    """Scan ``c1`` from its end backwards for the last configuration that sees ``o`` whole.

    The robot may turn in place, so a position of ``c1`` qualifies when the
    obstacle fits the semantic cone with the heading that centres it. Bounded:
    one vectorised test over the path's vertices (the authors' loop never moved
    its index). Splits ``c1`` there into ``c0`` and the rest of ``c1``.
    """
    ok, yaw = sees_whole(c1.points, verts, sensor)
    hits = np.flatnonzero(ok)
    if hits.size == 0:
        return None
    i = int(hits[-1])
    pts = c1.points
    seg = np.hypot(np.diff(pts[:, 0]), np.diff(pts[:, 1]))
    l0 = float(seg[:i].sum())
    c0 = Component(Kind.OBSERVATION, pts[: i + 1], l0, l0, float(yaw[i]))
    rest = pts[i:] if i < len(pts) - 1 else pts[i:].repeat(2, axis=0)
    l1 = float(seg[i:].sum())
    return Observation(c0, Component(Kind.TRANSIT, rest, l1, l1, c1.end_yaw), float(yaw[i]))


def get_qL(
    grid: OccupancyGrid, verts: np.ndarray, sensor: SensorSpec
) -> tuple[np.ndarray, np.ndarray]:
    """Free cells from which ``o`` fits wholly in the semantic cone, with their headings.

    Candidates are the free cells between ``o`` inflated by ``min_range`` and by
    ``max_range``; each takes the heading that centres ``o`` and is kept if
    ``o`` then lies wholly inside the cone. Returns ``(cells (k,2), yaws (k,))``.
    """
    f = grid.frame
    ix0, iy0, ix1, iy1 = f.cell_window(
        float(verts[:, 0].min()) - sensor.max_range,
        float(verts[:, 1].min()) - sensor.max_range,
        float(verts[:, 0].max()) + sensor.max_range,
        float(verts[:, 1].max()) + sensor.max_range,
    )
    free = grid.occ[iy0:iy1, ix0:ix1] == 0
    iy, ix = np.nonzero(free)
    if ix.size == 0:
        return np.empty((0, 2), np.int64), np.empty(0)
    ix = ix + ix0
    iy = iy + iy0
    px = f.xmin + (ix + 0.5) * f.resolution
    py = f.ymin + (iy + 0.5) * f.resolution
    d = points_polygon_distance(px, py, verts)
    ring = (d >= sensor.min_range) & (d <= sensor.max_range)
    px, py, ix, iy = px[ring], py[ring], ix[ring], iy[ring]
    if ix.size == 0:
        return np.empty((0, 2), np.int64), np.empty(0)
    yaw = centring_yaw_many(px, py, verts)
    ok = polygon_in_sector_many(px, py, yaw, verts, sensor.min_range, sensor.max_range, sensor.fov)
    return np.stack([ix[ok], iy[ok]], axis=1), yaw[ok]


def compute_c0_c1(
    grid: OccupancyGrid,
    search: GridSearch,
    verts: np.ndarray,
    sensor: SensorSpec,
    q_r: tuple[float, float],
    q_manip: tuple[float, float],
    manip_yaw: float,
    field_from_robot: np.ndarray,
    max_cost: float,
    clear: Clear | None = None,
) -> Observation | None:
    """The observation configuration minimising ``|c0| + |c1|`` (paper, Algorithm 1, l.1-4).

    ``paths-q_r-qL`` and ``paths-qL-q_manip`` are the costs from ``q_r`` and from
    ``q_manip`` to *every* configuration of ``qL`` (two multi-goal searches run
    to all goals: cost fields, the one from ``q_r`` shared by every action of a
    planning call); the best pair is then materialised by two A* searches.
    """
    cells, yaws = get_qL(grid, verts, sensor)
    if cells.shape[0] == 0:
        return None
    start = attach(grid, *q_manip, clear)
    if start is None:
        return None
    from_manip = search.costs_to(grid.occ, start, cells, max_cost=max_cost)
    total = field_from_robot[cells[:, 1], cells[:, 0]] + from_manip
    k = int(np.argmin(total))
    if not math.isfinite(total[k]) or total[k] > max_cost:
        return None
    cx, cy = int(cells[k, 0]), int(cells[k, 1])
    look = grid.frame.cell_to_world(cx, cy)
    # Materialise both legs on the grid (costs equal the fields' values).
    c0 = transit(
        grid, search, q_r, look, Kind.OBSERVATION, float(yaws[k]), goal_cell=(cx, cy), clear=clear
    )
    c1 = transit(grid, search, look, q_manip, Kind.TRANSIT, manip_yaw, goal_cell=start)
    if c0 is None or c1 is None:
        return None
    return Observation(c0, c1, float(yaws[k]))


def keeps_clear(k: Knowledge, footprint: shapely.Geometry) -> bool:
    """Does ``footprint`` (an end placement) keep clear of ``k.keep_clear``, the
    placements refused for the current goal because they would strand the next one
    (:mod:`snamo.sim.next_goal`)? Touching one is allowed: the footprint is first
    shrunk by :data:`~snamo.geometry.CONTACT_TOL`, as for ``not-in-taboo``."""
    if not k.keep_clear:
        return True
    shrunk = shapely.buffer(footprint, -CONTACT_TOL, join_style="mitre")
    return not bool(shapely.intersects(shrunk, np.array(k.keep_clear, dtype=object)).any())


class TabooLayer:
    """The social placement layer: taboo polygons, queried in batches."""

    def __init__(self, zones: tuple[TabooZone, ...]) -> None:
        self.geoms = np.array([z.polygon for z in zones], dtype=object)
        self.tree = STRtree(self.geoms) if len(zones) else None

    def not_in_taboo(self, footprints: np.ndarray, margins: np.ndarray | None = None) -> np.ndarray:
        """``not-in-taboo`` for an array of footprints (touching a zone's border is allowed).

        Callers pass footprints already shrunk by :data:`~snamo.geometry.CONTACT_TOL`.
        ``margins`` (metres, one per footprint; robust planning,
        :mod:`snamo.planners.robust`): each footprint is first grown by its margin (a
        mitred buffer: it holds the round one, every point within the margin).
        """
        out = np.ones(len(footprints), dtype=bool)
        if margins is not None and self.tree is not None and len(footprints):
            grow = np.asarray(margins, dtype=np.float64) > 0.0
            if grow.any():
                footprints = np.array(footprints, dtype=object)
                footprints[grow] = shapely.buffer(
                    footprints[grow], margins[grow], join_style="mitre", mitre_limit=10.0
                )
        if self.tree is not None and len(footprints):
            hits = self.tree.query(footprints, predicate="intersects")
            out[hits[0]] = False
        return out

    def intrusion_area(self, footprint: shapely.Geometry) -> float:
        """Area of ``footprint`` inside taboo zones, 0.0 unless it intrudes (for metrics).

        Same rule as :meth:`not_in_taboo`: a footprint intrudes when, shrunk by
        :data:`~snamo.geometry.CONTACT_TOL`, it still intersects a zone.
        """
        if self.tree is None:
            return 0.0
        shrunk = footprint.buffer(-CONTACT_TOL, join_style="mitre")
        idx = self.tree.query(shrunk, predicate="intersects")
        if idx.size == 0:
            return 0.0
        return float(shapely.intersection(footprint, shapely.union_all(self.geoms[idx])).area)


class TabooCache:
    """One :class:`TabooLayer` per set of zones: :meth:`layer` builds it again only when
    a zone tuple it is given is another object (a planner's many searches of one call
    share the call's zones)."""

    def __init__(self) -> None:
        self._key: tuple[tuple[TabooZone, ...], ...] = ()
        self._layer: TabooLayer | None = None

    def layer(self, *zones: tuple[TabooZone, ...]) -> TabooLayer:
        """The layer of the zones of every tuple of ``zones``, together."""
        same = len(zones) == len(self._key) and all(
            a is b for a, b in zip(zones, self._key, strict=True)
        )
        if self._layer is None or not same:
            self._key, self._layer = zones, TabooLayer(tuple(z for zs in zones for z in zs))
        return self._layer
