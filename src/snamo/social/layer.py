"""The social occupation cost layer: where leaving an obstacle disturbs people.

From the static map the robot knows (walls, and obstacles it believes
unmovable), on the planner's :class:`~snamo.grid.frame.GridFrame`:

1. **Free cells**: cells whose centre is inside no static polygon. Outside the
   world bounds counts as blocked (the layer pads its grids with one blocked cell).
2. **Clearance** (metres): ``res * (sqrt(EDT) - 0.5)``, the exact Euclidean
   distance from the cell centre to the nearest blocked cell centre, minus half a
   cell (the wall's edge lies between the two centres: half a cell is its expected
   place). Computed in O(cells) (Felzenszwalb-Huttenlocher).
3. **Skeleton**: Zhang-Suen thinning of the free cells (topology preserving: one
   line per corridor, doorway and room, loops around islands).
4. **Spur pruning**: a skeleton branch from an end point to a junction is removed
   when it lies wholly within ``spur_ratio * clearance(junction) + spur_length``
   of the junction (defaults 1.5 and 0.1 m): it never leaves the free disc around
   its junction, so it marks no passage, only a room corner (a 90 degree corner's
   branch is ``sqrt(2) * clearance`` long) or a bump of the wall.
   Branches that reach further (doorways, corridors, rooms) stay.
5. **Skeleton values**: the authors' piecewise-linear table from clearance
   (0 -> 1.0, 0.275 -> 1.0, 0.45 -> 0.90, 0.70 -> 0.78, 0.90 -> 0.70,
   1.20 -> 0.60, >= 1.50 -> 0.50): narrow passages cost most.
6. **Spreading**: ``cost(c) = max over skeleton cells s of value(s) *
   decay ** (d(c, s) / decay_length)``, with ``d`` the free-space path length
   (8-connected, octile steps, no corner cutting), computed exactly by one
   multi-source Dijkstra on ``-log(cost)``. Defaults: 0.95 per 0.1 m (the
   authors' 0.95 per cell at their 0.1 m resolution), so the layer does not depend
   on the grid's resolution. 8-connected rather than the authors' 4-connected:
   a 4-connected distance overestimates diagonal distances by up to 41 %, which
   makes the cost decay faster along diagonals (diamond-shaped contours); the
   octile distance is within 8 % of the Euclidean one. The maximum (not the
   authors' "cheapest neighbour") makes the value well defined: a cell close to a
   narrow passage stays costly even if a wide hall's line is as close.

Costs are absolute, in ``[0, 1]`` per cell, never normalised per call, so they
compare across plans, worlds and runs.

**Placement cost** of a footprint: ``area * mean cost over the cells whose centre
it covers`` (the area-weighted sum, in m^2; ``aggregate="sum"``, the default).
A larger obstacle takes more of a passage, so it should cost more (a mean would
not see size); a max sees a lane touched by one cell as badly as a lane fully
blocked, and jumps as a footprint crosses a line. Multiplying the mean by the
exact polygon area (not by the number of covered cells times ``res^2``) keeps the
cost from jittering by one row of cells as the footprint moves by sub-cell
amounts. ``"mean"`` and ``"max"`` are available for experiments.

**Updates**: :meth:`SocialCostLayer.update` recomputes the whole layer when the
static map changed (and nothing otherwise). A local update is not sound for a
skeleton (a new wall anywhere can change the medial lines far from it), and the
full computation is fast: see ``benchmarks/bench_social.py`` (about 20 ms for a
400 x 400 grid, in docs/benchmarks.md).

**Divisible**: the computation runs in stages (each static polygon's
rasterisation, the distance transform, the thinning, the spur pruning, the
spreading), the largest ones in chunks of about :data:`STAGE_CHUNK` cells of work
(the distance transform by rows and then columns; the thinning and the spreading
resumable at any point, their state kept between chunks; the pruning works on
the skeleton's cells only), and ``update(polygons, stop, work)`` asks ``stop()``
before each stage or chunk and reports its work (cells) to ``work``: when ``stop`` says
stop, the layer keeps its previous values, :attr:`SocialCostLayer.ready` is
False, and the next ``update`` with the same static map goes on from the stage
reached (a different map starts again). The planner hands it its call's budget;
the simulator builds it before each plan call, outside the call's clock
(:meth:`~snamo.planners.wu_levihn.WuLevihnPlanner.prepare`), as the kernels are
compiled before any plan.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Generator, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import shapely
from shapely.geometry import Polygon, box
from shapely.geometry.base import BaseGeometry

from snamo.grid.frame import GridFrame
from snamo.grid.guards import polygon_mask
from snamo.grid.kernels import footprint as FP
from snamo.grid.kernels import social as K
from snamo.world.world import TabooZone

#: The authors' table (IROS 2020, namosim defaults): clearance (m) -> skeleton value.
AUTHORS_TABLE: tuple[tuple[float, float], ...] = (
    (0.0, 1.0),
    (0.275, 1.0),
    (0.45, 0.90),
    (0.70, 0.78),
    (0.90, 0.70),
    (1.20, 0.60),
    (1.50, 0.50),
)

Aggregate = Literal["sum", "mean", "max"]

#: Cells of work between two budget checks of a divided computation (module doc,
#: "Divisible"): a call goes over its budget by at most about this much.
STAGE_CHUNK = 1 << 16


@dataclass(frozen=True, slots=True)
class SocialCostParams:
    """Settings of the layer (see the module doc). All lengths in metres."""

    table: tuple[tuple[float, float], ...] = AUTHORS_TABLE
    decay: float = 0.95
    decay_length: float = 0.1
    spur_ratio: float = 1.5
    spur_length: float = 0.1
    aggregate: Aggregate = "sum"

    def __post_init__(self) -> None:
        xs = [float(x) for x, _ in self.table]
        if len(xs) < 1 or any(b <= a for a, b in itertools.pairwise(xs)):
            raise ValueError("social cost table: clearances must be strictly increasing")
        if any(not (0.0 < float(v) <= 1.0) for _, v in self.table):
            raise ValueError("social cost table: values must be in (0, 1]")
        if not (0.0 < self.decay <= 1.0):
            raise ValueError(f"social cost decay must be in (0, 1], got {self.decay}")
        if self.decay_length <= 0.0:
            raise ValueError(f"social cost decay_length must be > 0, got {self.decay_length}")
        if self.spur_ratio < 0.0 or self.spur_length < 0.0:
            raise ValueError("social cost spur_ratio and spur_length must be >= 0")
        if self.aggregate not in ("sum", "mean", "max"):
            raise ValueError(f"social cost aggregate must be sum, mean or max: {self.aggregate}")

    def skeleton_value(self, clearance: np.ndarray) -> np.ndarray:
        """The table, piecewise-linear in between, constant beyond its ends."""
        xs = np.array([x for x, _ in self.table], dtype=np.float64)
        ys = np.array([v for _, v in self.table], dtype=np.float64)
        return np.interp(clearance, xs, ys)


def _static_key(polygons: Mapping[str, BaseGeometry]) -> tuple[tuple[str, int], ...]:
    return tuple(sorted((k, id(p)) for k, p in polygons.items()))


def _exterior_rings(polygons: Sequence[BaseGeometry]) -> tuple[np.ndarray, np.ndarray]:
    """Concatenated exterior-ring coordinates and ring start offsets (``m + 1``)."""
    geoms = np.asarray(polygons, dtype=object).reshape(-1)
    if geoms.size == 0:
        return np.empty((0, 2)), np.zeros(1, np.int64)
    rings = shapely.get_exterior_ring(geoms)
    coords, idx = shapely.get_coordinates(rings, return_index=True)
    counts = np.bincount(idx, minlength=geoms.size)
    starts = np.zeros(geoms.size + 1, np.int64)
    np.cumsum(counts, out=starts[1:])
    return np.ascontiguousarray(coords, dtype=np.float64), starts


class SocialCostLayer:
    """The layer over one grid frame. Arrays are ``[iy, ix]`` like every snamo grid.

    Attributes (recomputed by :meth:`update`): ``free`` (bool), ``clearance``
    (metres, 0 on blocked cells), ``skeleton_raw`` and ``skeleton`` (bool, before
    and after spur pruning), ``cost`` (float64 in ``[0, 1]``, 0 on blocked cells).
    """

    def __init__(
        self,
        frame: GridFrame,
        params: SocialCostParams | None = None,
        polygons: Iterable[BaseGeometry] | Mapping[str, BaseGeometry] = (),
        *,
        build: bool = True,
    ) -> None:
        """The layer of the static map ``polygons`` (see :meth:`update`); empty by default.
        ``build=False``: nothing computed yet (:attr:`ready` False, every cost 0) until
        the first :meth:`update`, which may then be divided."""
        self.frame = frame
        self.params = params or SocialCostParams()
        self._key: tuple[tuple[str, int], ...] | None = None
        self._static: list[BaseGeometry] = []
        self._boundary: BaseGeometry = box(*self.bounds).boundary
        self.computations = 0
        #: False while a divided computation is under way (the values are the previous
        #: static map's; see the module doc).
        self.ready = True
        self._pending: Generator[int, None, None] | None = None
        self._pending_key: tuple[tuple[str, int], ...] | None = None
        if build:
            self.update(polygons)
        else:
            self.ready = False
            self._static = []
            self.free = np.ones(frame.shape, dtype=bool)
            self.clearance = np.zeros(frame.shape)
            self.skeleton_raw = np.zeros(frame.shape, dtype=bool)
            self.skeleton = np.zeros(frame.shape, dtype=bool)
            self.cost = np.zeros(frame.shape)
            self._walls_geom = None

    @classmethod
    def from_polygons(
        cls,
        frame: GridFrame,
        polygons: Iterable[BaseGeometry] | Mapping[str, BaseGeometry],
        params: SocialCostParams | None = None,
    ) -> SocialCostLayer:
        return cls(frame, params, polygons)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        f = self.frame
        return (f.xmin, f.ymin, f.xmin + f.nx * f.resolution, f.ymin + f.ny * f.resolution)

    # -- computing ----------------------------------------------------------------------
    def update(
        self,
        polygons: Iterable[BaseGeometry] | Mapping[str, BaseGeometry],
        stop: Callable[[], bool] | None = None,
        work: Callable[[int], None] | None = None,
    ) -> bool:
        """Set the static map; recompute (fully) only if it changed. True if recomputed.

        A mapping ``id -> polygon`` is compared by ids and polygon identity (as the
        planner's grid sync does); any other iterable always recomputes. ``stop`` is
        asked before each stage of the computation, ``work`` told each stage's cells
        (module doc, "Divisible"): stopped, it returns False with :attr:`ready`
        False, and the next call with the same map goes on.
        """
        if isinstance(polygons, Mapping):
            key: tuple[tuple[str, int], ...] | None = _static_key(polygons)
            if key == self._key and self._pending is None:
                return False
            geoms = list(polygons.values())
        else:
            key = None
            geoms = list(polygons)
        if self._pending is None or key is None or key != self._pending_key:
            self._pending = self._stages(geoms)
            self._pending_key = key
        self.ready = False
        for cells in self._pending:
            if work is not None:
                work(cells)
            if stop is not None and stop():
                return False
        self._pending = None
        self._key = key
        self.ready = True
        return True

    def _rasterise(self, p: Polygon, blocked: np.ndarray) -> int:
        """Mark the cells whose centre ``p`` covers (its holes are free space again);
        the cells of its window (the work done)."""
        f = self.frame
        v = np.asarray(p.exterior.coords, dtype=np.float64)
        x0, y0, x1, y1 = p.bounds
        ix0, iy0, ix1, iy1 = f.cell_window(x0, y0, x1, y1)
        if ix1 <= ix0 or iy1 <= iy0:
            return 0
        m = polygon_mask(v, f.xmin, f.ymin, f.resolution, ix0, iy0, ix1 - ix0, iy1 - iy0, -1.0)
        for hole in p.interiors:
            hv = np.asarray(hole.coords, dtype=np.float64)
            m &= ~polygon_mask(
                hv, f.xmin, f.ymin, f.resolution, ix0, iy0, ix1 - ix0, iy1 - iy0, -1.0
            )
        blocked[iy0:iy1, ix0:ix1] |= m
        return (ix1 - ix0) * (iy1 - iy0)

    def rasterise_all(
        self, geoms: Sequence[BaseGeometry], blocked: np.ndarray
    ) -> Generator[int, None, None]:
        """Mark in ``blocked`` the cells of every polygon of ``geoms`` (multi-polygons by
        their parts), yielding the work of each (the first stage of :meth:`_stages`)."""
        for g in geoms:
            parts = [g] if isinstance(g, Polygon) else list(getattr(g, "geoms", []))
            for part in parts:
                if not part.is_empty:
                    yield self._rasterise(part, blocked)

    def _stages(self, geoms: Sequence[BaseGeometry]) -> Generator[int, None, None]:
        """The computation (module doc), yielding the cells of each stage once done;
        the layer's attributes change only at the end."""
        p, res = self.params, self.frame.resolution
        static = [g for g in geoms if not g.is_empty]
        blocked = np.zeros(self.frame.shape, dtype=bool)
        yield from self.rasterise_all(static, blocked)
        free = np.pad(~blocked, 1, constant_values=False)
        ny, nx = free.shape
        chunk = STAGE_CHUNK
        # the distance transform: rows, then columns, in chunks of about `chunk` cells
        sq = np.empty(free.shape, dtype=np.float64)
        rows = max(1, chunk // nx)
        for r0 in range(0, ny, rows):
            K.social_edt_rows(free, sq, r0, min(ny, r0 + rows))
            yield (min(ny, r0 + rows) - r0) * nx
        cols = max(1, chunk // ny)
        for c0 in range(0, nx, cols):
            K.social_edt_cols(sq, c0, min(nx, c0 + cols))
            yield (min(nx, c0 + cols) - c0) * ny
        clear = np.where(free, np.maximum(np.sqrt(sq) - 0.5, 0.0) * res, 0.0)
        # the thinning, resumable at any point of its sub-iterations
        img, cand, nxt, dels, fails, seen, changed, ctr = K.social_thin_state(free)
        while ctr[K.THIN_PHASE] != K.THIN_DONE:
            yield K.social_thin_run(nx, img, cand, nxt, dels, fails, seen, changed, ctr, chunk)
        raw = img.reshape(free.shape)
        skel = K.social_prune(raw, clear, float(res), float(p.spur_ratio), float(p.spur_length))
        yield int(raw.sum())
        seed = np.full(free.shape, np.inf)
        seed[skel] = -np.log(p.skeleton_value(clear[skel]))
        step = -math.log(p.decay) * res / p.decay_length
        # the spreading, resumable between any two cells it settles
        src = K.spread_sources(free, seed)
        key, done, oc, ok, dc, dk, sc = K.social_spread_state(free, seed, src)
        while not K.spread_finished(sc, src):
            yield K.social_spread_run(free, seed, step, src, key, done, oc, ok, dc, dk, sc, chunk)
        key = key.reshape(free.shape)
        cost = np.zeros(free.shape)
        for r0 in range(0, ny, rows):
            k_ = key[r0 : r0 + rows]
            cost[r0 : r0 + rows] = np.where(np.isfinite(k_), np.exp(-k_), 0.0)
            yield k_.size
        inner = (slice(1, -1), slice(1, -1))
        self._static = static
        self.free = free[inner]
        self.clearance = clear[inner]
        self.skeleton_raw = raw[inner]
        self.skeleton = skel[inner]
        self.cost = np.ascontiguousarray(cost[inner])
        self._walls_geom: BaseGeometry | None = None
        self.computations += 1
        yield 0

    @property
    def _walls(self) -> BaseGeometry:
        """The static polygons and the world's boundary, as one prepared geometry (lazy)."""
        if self._walls_geom is None:
            g = shapely.union_all([*self._static, self._boundary])
            shapely.prepare(g)
            self._walls_geom = g
        return self._walls_geom

    # -- queries ------------------------------------------------------------------------
    def cost_at(self, x: float, y: float) -> float:
        """Cost of the cell holding the point (clamped onto the grid)."""
        ix, iy = self.frame.world_to_cell(x, y)
        return float(self.cost[iy, ix])

    def _aggregate(
        self, total: np.ndarray, peak: np.ndarray, count: np.ndarray, area: np.ndarray
    ) -> np.ndarray:
        agg = self.params.aggregate
        if agg == "max":
            return peak
        mean = total / np.maximum(count, 1)
        return mean if agg == "mean" else mean * area

    def placement_cost(self, polygons: Sequence[BaseGeometry] | np.ndarray) -> np.ndarray:
        """Placement cost of each footprint (exterior rings; see the module doc).

        ``polygons``: an array or sequence of shapely polygons. Returns ``(m,)`` float64.
        """
        geoms = np.asarray(polygons, dtype=object).reshape(-1)
        coords, starts = _exterior_rings(geoms)
        m = geoms.size
        zeros = np.zeros(m)
        f = self.frame
        total, peak, count = FP.social_footprints(
            self.cost, float(f.xmin), float(f.ymin), float(f.resolution), coords, starts,
            zeros, zeros,
        )  # fmt: skip
        area = shapely.area(geoms) if m else zeros
        return self._aggregate(total, peak, count, np.asarray(area, dtype=np.float64))

    def placement_cost_translated(self, polygon: BaseGeometry, offsets: np.ndarray) -> np.ndarray:
        """Fast path: cost of ``polygon`` translated by each row ``(dx, dy)`` of ``offsets``.

        Same values as :meth:`placement_cost` of the translated polygons, without
        building them (one numba loop over the candidates).
        """
        off = np.ascontiguousarray(np.asarray(offsets, dtype=np.float64).reshape(-1, 2))
        m = off.shape[0]
        coords, one = _exterior_rings([polygon])
        n = int(one[1])
        coords_t = np.ascontiguousarray(np.tile(coords, (m, 1)))  # one ring per candidate
        starts = np.arange(m + 1, dtype=np.int64) * n
        f = self.frame
        total, peak, count = FP.social_footprints(
            self.cost, float(f.xmin), float(f.ymin), float(f.resolution), coords_t, starts,
            np.ascontiguousarray(off[:, 0]), np.ascontiguousarray(off[:, 1]),
        )  # fmt: skip
        area = np.full(m, float(polygon.area))
        return self._aggregate(total, peak, count, area)

    def wall_clearance(self, polygons: BaseGeometry | Sequence[BaseGeometry] | np.ndarray):
        """Exact distance (m) from each footprint to the nearest static polygon or the
        world's boundary (0 when touching or overlapping). A float for one polygon."""
        if isinstance(polygons, BaseGeometry):
            return float(shapely.distance(polygons, self._walls))
        geoms = np.asarray(polygons, dtype=object).reshape(-1)
        return np.asarray(shapely.distance(geoms, self._walls), dtype=np.float64)

    # -- auto taboo and exports -----------------------------------------------------------
    def taboo_mask(self, threshold: float) -> np.ndarray:
        """Cells whose cost is at least ``threshold`` (bool ``[iy, ix]``)."""
        return self.cost >= float(threshold)

    def taboo_zones(self, threshold: float, prefix: str = "auto_taboo") -> tuple[TabooZone, ...]:
        """:meth:`taboo_mask` as taboo polygons (unions of cell squares), for the
        planner's not-in-taboo test (:class:`~snamo.planners.social.TabooLayer`)."""
        mask = self.taboo_mask(threshold)
        if not mask.any():
            return ()
        f = self.frame
        res = f.resolution
        padded = np.zeros((mask.shape[0], mask.shape[1] + 2), dtype=np.int8)
        padded[:, 1:-1] = mask
        d = np.diff(padded, axis=1)
        rs, cs = np.nonzero(d == 1)
        _re, ce = np.nonzero(d == -1)  # same row order, so runs pair up
        x0 = f.xmin + cs * res
        x1 = f.xmin + ce * res
        y0 = f.ymin + rs * res
        rects = shapely.box(x0, y0, x1, y0 + res)
        union = shapely.union_all(rects)
        parts = [union] if isinstance(union, Polygon) else list(union.geoms)
        parts.sort(key=lambda g: (g.bounds[1], g.bounds[0]))
        return tuple(TabooZone(f"{prefix}_{i}", g) for i, g in enumerate(parts))

    def occupancy_values(self) -> np.ndarray:
        """``int8 [iy, ix]`` in 0..100 (``round(100 * cost)``; blocked cells 100), the
        nav_msgs/OccupancyGrid convention of Nav2's costmaps (row 0 at the south)."""
        v = np.rint(self.cost * 100.0).astype(np.int8)
        v[~self.free] = 100
        return v
