"""What a planner sees of ``w`` during one call: the grid and the exact polygons.

The occupancy grid persists across calls and is synchronised with the
knowledge incrementally (only entities whose polygon changed are
re-rasterised). The exact index (an STRtree over the known polygons, split into pieces) is
rebuilt per call, since it is cheap and the knowledge may have changed.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import cached_property

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from snamo.geometry import CONTACT_TOL, PieceTree
from snamo.grid.frame import GridFrame
from snamo.grid.kernels.sweep import CLEAR, UNDECIDED, segment_screen, sweep_screen
from snamo.grid.occupancy import OccupancyGrid, grid_inflation
from snamo.grid.search import GridSearch
from snamo.world.knowledge import Knowledge

WALL = "wall:"
OBST = "obstacle:"


class GridWorld:
    """The persistent grid side: occupancy counts and the search buffers."""

    def __init__(self, bounds: tuple[float, float, float, float], resolution: float, radius: float):
        self.frame = GridFrame.from_bounds(bounds, resolution)
        self.radius = radius
        self.grid = OccupancyGrid(self.frame, grid_inflation(radius, resolution))
        self.search = GridSearch(self.frame)
        self._rasterised: dict[str, BaseGeometry] = {}
        #: Number of syncs so far, the last one that freed a blocked cell, and the
        #: bounding boxes of the cells each such sync freed: ``(epoch, ix0, iy0, ix1, iy1)``.
        self.epoch = 0
        self.freed_epoch = 0
        self.freed: list[tuple[int, int, int, int, int]] = []

    def sync(self, knowledge: Knowledge, stop: Callable[[], bool] | None = None) -> bool:
        """Make the grid match the knowledge: add, move or remove changed entities only.

        ``stop`` (the call's budget) is asked before each entity: when it says stop,
        the grid holds the entities done so far (it is not to be planned in) and the
        next sync goes on from there. True when the grid matches ``knowledge``. The
        cells freed are found in the old masks' windows only (not the whole grid)."""
        self.epoch += 1
        wanted: dict[str, BaseGeometry] = {WALL + w.id: w.polygon for w in knowledge.walls.values()}
        wanted.update({OBST + o.id: o.polygon for o in knowledge.obstacles.values()})
        gone = [k for k in self._rasterised if k not in wanted]
        changed = [k for k, poly in wanted.items() if self._rasterised.get(k) is not poly]
        if not gone and not changed:
            return True
        grid = self.grid
        # Only cells of an old mask can be freed: their state before, window by window.
        windows = []
        for key in (*gone, *changed):
            if key in grid:
                m = grid.mask(key)
                h, w = m.mask.shape
                if h and w:
                    win = (slice(m.iy0, m.iy0 + h), slice(m.ix0, m.ix0 + w))
                    windows.append((m.ix0, m.iy0, win, grid.occ[win] != 0))
        done = True
        for key in gone:
            grid.remove(key)
            del self._rasterised[key]
        for key in changed:
            if stop is not None and stop():
                done = False
                break
            poly = wanted[key]
            grid.set_mask(key, grid.geometry_mask(poly))
            self._rasterised[key] = poly
        box: list[int] | None = None
        for ix0, iy0, win, before in windows:
            iy, ix = np.nonzero(before & (grid.occ[win] == 0))
            if ix.size:
                b = [
                    ix0 + int(ix.min()),
                    iy0 + int(iy.min()),
                    ix0 + int(ix.max()),
                    iy0 + int(iy.max()),
                ]
                box = b if box is None else [min(box[0], b[0]), min(box[1], b[1]),
                                             max(box[2], b[2]), max(box[3], b[3])]  # fmt: skip
        if box is not None:
            self.freed_epoch = self.epoch
            self.freed.append((self.epoch, box[0], box[1], box[2], box[3]))
        return done


class ExactIndex:
    """The known polygons of one planning call, for exact collision checks."""

    def __init__(self, knowledge: Knowledge, radius: float) -> None:
        self.radius = radius
        self.keys: list[str] = [WALL + w for w in knowledge.walls] + [
            OBST + o for o in knowledge.obstacles
        ]
        self.geoms = np.array(
            [w.polygon for w in knowledge.walls.values()]
            + [o.polygon for o in knowledge.obstacles.values()],
            dtype=object,
        )
        self.n_walls = len(knowledge.walls)
        self.index_of = {k: i for i, k in enumerate(self.keys)}
        xmin, ymin, xmax, ymax = knowledge.bounds
        self.bounds = (xmin, ymin, xmax, ymax)

    @cached_property
    def tree(self) -> PieceTree:
        """The index over the polygons' pieces, built on first use (a call out of time
        before it plans never builds it)."""
        return PieceTree(self.geoms)

    def obstacle_index(self, obstacle_id: str) -> int:
        return self.index_of[OBST + obstacle_id]

    def disc_free(self, x: float, y: float, exclude: int = -1) -> bool:
        """Is the robot disc at (x, y) clear of every known entity but ``exclude``?"""
        tree = self.tree  # pieces: their owners, repeated or not, decide the same
        at = shapely.points((x, y))  # as Point(x, y), without the class's Python overhead
        hits = tree.tree.query(at, predicate="dwithin", distance=self.radius - CONTACT_TOL)
        return bool(np.all(tree.owner[hits] == exclude))

    def segment_clear(
        self,
        ax: float,
        ay: float,
        bx: float,
        by: float,
        exclude: int = -1,
        extra: shapely.Geometry | None = None,
    ) -> bool:
        """Is the robot disc swept from a to b clear of every known entity but
        ``exclude`` (and of ``extra``, e.g. an obstacle at a simulated place)?"""
        # Point / LineString, made by the functions their classes call
        if ax == bx and ay == by:
            g = shapely.points((ax, ay))
        else:
            g = shapely.linestrings([(ax, ay), (bx, by)])
        d = self.radius - CONTACT_TOL
        tree = self.tree
        hits = tree.tree.query(g, predicate="dwithin", distance=d)
        if bool(np.any(tree.owner[hits] != exclude)):
            return False
        return extra is None or extra.distance(g) >= d

    @cached_property
    def screen(self) -> Screen:
        """The sweep rule's screen over this index's pieces (:class:`Screen`)."""
        return Screen(self)

    def in_bounds(self, x: float, y: float, margin: float) -> bool:
        xmin, ymin, xmax, ymax = self.bounds
        return xmin + margin <= x <= xmax - margin and ymin + margin <= y <= ymax - margin


def _convex_ring(g: shapely.Geometry) -> np.ndarray | None:
    """The open exterior ring of a convex polygon without holes (None: not one)."""
    if not isinstance(g, shapely.Polygon) or g.is_empty or len(g.interiors):
        return None
    v = np.asarray(g.exterior.coords, dtype=np.float64)[:-1]
    if len(v) < 3:
        return None
    e = np.roll(v, -1, axis=0) - v
    cross = e[:, 0] * np.roll(e[:, 1], -1) - e[:, 1] * np.roll(e[:, 0], -1)
    tol = 1e-12 * float(np.abs(v).max() + 1.0) ** 2
    if not (np.all(cross >= -tol) or np.all(cross <= tol)):
        return None
    hull = g.convex_hull
    if abs(hull.area - g.area) > 1e-9 * max(hull.area, 1e-12):
        return None  # turning the same way, yet not simple (a star)
    return np.ascontiguousarray(v)


class Screen:
    """Many sweep-rule tests against an index's pieces at once
    (:mod:`snamo.grid.kernels.sweep`): each is decided by the kernel when the answer
    holds with a margin of :data:`EPS`, else by the exact predicates (GEOS), as
    :mod:`snamo.world.sweep` decides them."""

    EPS = 1e-9

    def __init__(self, index: ExactIndex) -> None:
        tree = index.tree
        self.tree = tree
        rings, convex = [], []
        for g in tree.parts:
            v = _convex_ring(g)
            convex.append(v is not None)
            rings.append(v if v is not None else np.zeros((0, 2)))
        sizes = [len(r) for r in rings]
        self.pv = np.ascontiguousarray(np.concatenate(rings) if rings else np.zeros((0, 2)))
        self.piece_at = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        self.owner = np.ascontiguousarray(tree.owner, dtype=np.int64)
        self.convex = np.array(convex, dtype=np.bool_)
        boxes = shapely.bounds(tree.parts) if len(tree.parts) else np.zeros((0, 4))
        self.boxes = np.ascontiguousarray(boxes, dtype=np.float64)

    def sweeps_clear(self, pts: np.ndarray, ring_at: np.ndarray, exclude: int) -> np.ndarray:
        """For each convex ring ``pts[ring_at[i]:ring_at[i + 1]]`` (open rings): does it
        meet no entity but ``exclude`` (GEOS ``intersects``)?"""
        pts = np.ascontiguousarray(pts, dtype=np.float64)
        st = np.empty(len(ring_at) - 1, dtype=np.int8)
        sweep_screen(pts, ring_at, self.pv, self.piece_at, self.owner, self.convex,
                     self.boxes, int(exclude), self.EPS, st)  # fmt: skip
        ok = st == CLEAR
        if st.max() == UNDECIDED:
            todo = np.flatnonzero(st == UNDECIDED)
            rings = [pts[ring_at[i] : ring_at[i + 1]] for i in todo]
            polys = shapely.convex_hull(  # a ring's own polygon (or segment, or point)
                shapely.multipoints(
                    np.concatenate(rings),
                    indices=np.repeat(np.arange(todo.size), [len(x) for x in rings]),
                )
            )
            hits = self.tree.query(polys, predicate="intersects")
            good = np.ones(todo.size, dtype=bool)
            good[hits[0][hits[1] != exclude]] = False
            ok[todo] = good
        return ok

    def segments_clear(self, ends: np.ndarray, exclude: int, d: float) -> np.ndarray:
        """For each segment ``(ax, ay, bx, by)``: is every entity but ``exclude`` farther
        than ``d`` from it (not GEOS ``dwithin``)?"""
        st = np.empty(len(ends), dtype=np.int8)
        segment_screen(np.ascontiguousarray(ends, dtype=np.float64), self.pv, self.piece_at,
                       self.owner, self.convex, self.boxes, int(exclude), float(d), self.EPS,
                       st)  # fmt: skip
        ok = st == CLEAR
        if st.max() == UNDECIDED:
            todo = np.flatnonzero(st == UNDECIDED)
            e = ends[todo]
            lines = shapely.linestrings(e.reshape(-1, 2, 2))
            same = (e[:, 0] == e[:, 2]) & (e[:, 1] == e[:, 3])  # a point, as segment_clear
            if same.any():
                lines[same] = shapely.points(e[same, :2])
            hits = self.tree.query(lines, predicate="dwithin", distance=d)
            good = np.ones(todo.size, dtype=bool)
            good[hits[0][hits[1] != exclude]] = False
            ok[todo] = good
        return ok


def euclid(a: tuple[float, float], b: tuple[float, float]) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])
