"""The robot's occupancy grid: one inflated cell mask per entity, summed.

Each entity (wall or obstacle) keeps its own mask of the cells its polygon,
inflated by the robot radius with a round (Euclidean) kernel, covers. The grid
``occ`` counts, per cell, how many entity masks cover it; a cell is blocked iff
its count is non-zero. Removing, adding or moving one entity touches only its
own window of cells: the rest of the world is never re-rasterised (the planner
moves an obstacle hundreds of times per plan).

Inflation radius. A robot whose centre stays on free cell centres and moves
along straight segments between 8-adjacent centres may dip towards a polygon
vertex between two centres by at most the sagitta ``res**2 / (4 r)``; the grid
therefore inflates by ``r + res**2 / (4 r)``, so every grid path is also free
for the exact disc (see notes, section 8: one inflation radius for grid and
polygon checks).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from snamo.grid.frame import GridFrame
from snamo.grid.guards import polygon_mask
from snamo.grid.kernels.polygon import inflated_polygon_mask


def grid_inflation(radius: float, resolution: float) -> float:
    """The grid inflation radius for a robot of ``radius`` (see module doc)."""
    return radius + resolution * resolution / (4.0 * radius) + 1e-9


def polygon_vertices(polygon: Polygon) -> np.ndarray:
    """Exterior ring as an open ``(n, 2)`` float64 array (no repeated closing vertex)."""
    return np.ascontiguousarray(np.asarray(polygon.exterior.coords, dtype=np.float64)[:-1])


@dataclass(slots=True)
class EntityMask:
    """An entity's inflated cells: a boolean window whose corner is cell ``(ix0, iy0)``."""

    ix0: int
    iy0: int
    mask: np.ndarray  # bool (nyw, nxw)


class OccupancyGrid:
    """Counts of inflated entity masks over a :class:`GridFrame`."""

    def __init__(self, frame: GridFrame, inflation: float) -> None:
        if not (math.isfinite(inflation) and inflation >= 0.0):
            raise ValueError(f"the inflation radius must be finite and >= 0, got {inflation!r}")
        self.frame = frame
        self.inflation = float(inflation)
        self.occ = np.zeros(frame.shape, dtype=np.int16)
        self._masks: dict[str, EntityMask] = {}

    # -- building masks -----------------------------------------------------------------
    def mask_for(self, vertices: np.ndarray, checked: bool = True) -> EntityMask:
        """Rasterise one polygon (open ``(n, 2)`` vertex array) inflated by the grid radius.

        ``checked=False`` skips the input guards (:func:`~snamo.grid.guards.polygon_mask`),
        for vertices the caller made from checked ones (a held obstacle moved rigidly):
        the same mask, without their cost."""
        f, r = self.frame, self.inflation
        ix0, iy0, ix1, iy1 = f.cell_window(
            float(vertices[:, 0].min()) - r,
            float(vertices[:, 1].min()) - r,
            float(vertices[:, 0].max()) + r,
            float(vertices[:, 1].max()) + r,
        )
        raster = polygon_mask if checked else inflated_polygon_mask
        mask = raster(vertices, f.xmin, f.ymin, f.resolution, ix0, iy0, ix1 - ix0, iy1 - iy0, r)
        return EntityMask(ix0, iy0, mask)

    def geometry_mask(self, geom: BaseGeometry) -> EntityMask:
        """:meth:`mask_for` of a Polygon or of every part of a MultiPolygon, merged."""
        parts = [geom] if isinstance(geom, Polygon) else list(getattr(geom, "geoms", []))
        masks = [self.mask_for(polygon_vertices(p)) for p in parts if not p.is_empty]
        if len(masks) == 1:
            return masks[0]
        if not masks:
            return EntityMask(0, 0, np.zeros((0, 0), dtype=bool))
        ix0 = min(m.ix0 for m in masks)
        iy0 = min(m.iy0 for m in masks)
        ix1 = max(m.ix0 + m.mask.shape[1] for m in masks)
        iy1 = max(m.iy0 + m.mask.shape[0] for m in masks)
        out = np.zeros((iy1 - iy0, ix1 - ix0), dtype=bool)
        for m in masks:
            h, w = m.mask.shape
            out[m.iy0 - iy0 : m.iy0 - iy0 + h, m.ix0 - ix0 : m.ix0 - ix0 + w] |= m.mask
        return EntityMask(ix0, iy0, out)

    # -- editing ------------------------------------------------------------------------
    def _apply(self, m: EntityMask, sign: int) -> None:
        h, w = m.mask.shape
        if h and w:
            window = self.occ[m.iy0 : m.iy0 + h, m.ix0 : m.ix0 + w]
            if sign > 0:
                window += m.mask
            else:
                window -= m.mask

    def set(self, entity_id: str, vertices: np.ndarray) -> EntityMask | None:
        """Add the entity, or replace its mask. Returns the mask it had before (if any)."""
        return self.set_mask(entity_id, self.mask_for(vertices))

    def set_mask(self, entity_id: str, mask: EntityMask) -> EntityMask | None:
        old = self._masks.get(entity_id)
        if old is not None:
            self._apply(old, -1)
        self._apply(mask, +1)
        self._masks[entity_id] = mask
        return old

    def remove(self, entity_id: str) -> EntityMask | None:
        old = self._masks.pop(entity_id, None)
        if old is not None:
            self._apply(old, -1)
        return old

    def restore(self, entity_id: str, previous: EntityMask | None) -> None:
        """Undo a :meth:`set` / :meth:`remove`: put back ``previous`` (None = absent)."""
        if previous is None:
            self.remove(entity_id)
        else:
            self.set_mask(entity_id, previous)

    # -- queries ------------------------------------------------------------------------
    def __contains__(self, entity_id: object) -> bool:
        return entity_id in self._masks

    def ids(self) -> list[str]:
        return list(self._masks)

    def mask(self, entity_id: str) -> EntityMask:
        return self._masks[entity_id]

    def blocked(self) -> np.ndarray:
        """Boolean copy of the blocked cells (for pictures and tests, not hot paths)."""
        return self.occ != 0
