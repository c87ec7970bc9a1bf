"""World <-> grid conversions, in one place.

Grid arrays are indexed ``[iy, ix]`` (row = y, column = x), row 0 at the
world's southern bound. Cell ``(ix, iy)`` covers
``[xmin + ix*res, xmin + (ix+1)*res) x [ymin + iy*res, ymin + (iy+1)*res)``
and its centre is at ``xmin + (ix + 0.5) * res``. Points on the northern or
eastern bound belong to the last cell.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Largest grid accepted (cells). Larger worlds must use a coarser resolution.
MAX_CELLS = 25_000_000


@dataclass(frozen=True, slots=True)
class GridFrame:
    xmin: float
    ymin: float
    resolution: float
    nx: int
    ny: int

    @classmethod
    def from_bounds(cls, bounds: tuple[float, float, float, float], resolution: float) -> GridFrame:
        xmin, ymin, xmax, ymax = bounds
        nx = max(1, math.ceil((xmax - xmin) / resolution - 1e-9))
        ny = max(1, math.ceil((ymax - ymin) / resolution - 1e-9))
        return cls(float(xmin), float(ymin), float(resolution), nx, ny)

    @staticmethod
    def cells_for(bounds: tuple[float, float, float, float], resolution: float) -> int:
        """Number of cells a grid over ``bounds`` would have (without building it)."""
        xmin, ymin, xmax, ymax = bounds
        nx = max(1, math.ceil((xmax - xmin) / resolution - 1e-9))
        ny = max(1, math.ceil((ymax - ymin) / resolution - 1e-9))
        return nx * ny

    @property
    def shape(self) -> tuple[int, int]:
        return (self.ny, self.nx)

    @property
    def size(self) -> int:
        return self.nx * self.ny

    def contains_cell(self, ix: int, iy: int) -> bool:
        return 0 <= ix < self.nx and 0 <= iy < self.ny

    def world_to_cell(self, x: float, y: float) -> tuple[int, int]:
        """Cell ``(ix, iy)`` containing the point, clamped onto the grid's border cells."""
        # clamp before flooring, so that infinite coordinates clamp too (as vectorised)
        fx = min(max((x - self.xmin) / self.resolution, 0.0), self.nx - 1.0)
        fy = min(max((y - self.ymin) / self.resolution, 0.0), self.ny - 1.0)
        return (math.floor(fx), math.floor(fy))

    def cell_to_world(self, ix: int, iy: int) -> tuple[float, float]:
        """Centre of cell ``(ix, iy)``."""
        return (
            self.xmin + (ix + 0.5) * self.resolution,
            self.ymin + (iy + 0.5) * self.resolution,
        )

    def cells_to_world(self, cells: np.ndarray) -> np.ndarray:
        """Vectorised :meth:`cell_to_world` for an ``(n, 2)`` array of ``(ix, iy)``."""
        c = np.asarray(cells, dtype=np.float64)
        out = np.empty_like(c)
        out[:, 0] = self.xmin + (c[:, 0] + 0.5) * self.resolution
        out[:, 1] = self.ymin + (c[:, 1] + 0.5) * self.resolution
        return out

    def worlds_to_cells(self, points: np.ndarray) -> np.ndarray:
        """Vectorised, clamped :meth:`world_to_cell` for an ``(n, 2)`` array of points."""
        p = np.asarray(points, dtype=np.float64)
        ix = np.clip(np.floor((p[:, 0] - self.xmin) / self.resolution), 0, self.nx - 1)
        iy = np.clip(np.floor((p[:, 1] - self.ymin) / self.resolution), 0, self.ny - 1)
        return np.stack([ix, iy], axis=1).astype(np.int64)

    def cell_window(
        self, xmin: float, ymin: float, xmax: float, ymax: float
    ) -> tuple[int, int, int, int]:
        """Clamped index window ``(ix0, iy0, ix1, iy1)`` (exclusive ends) covering a box.

        All four indices lie in ``[0, n]``; a box off the grid gives an empty window.
        """
        r = self.resolution
        ix0 = math.floor(min(max((xmin - self.xmin) / r, 0.0), float(self.nx)))
        iy0 = math.floor(min(max((ymin - self.ymin) / r, 0.0), float(self.ny)))
        ix1 = min(self.nx, math.floor(min(max((xmax - self.xmin) / r, -1.0), float(self.nx))) + 1)
        iy1 = min(self.ny, math.floor(min(max((ymax - self.ymin) / r, -1.0), float(self.ny))) + 1)
        return (ix0, iy0, max(ix0, ix1), max(iy0, iy1))
