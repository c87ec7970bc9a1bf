"""Which unidentified obstacles the robot can never identify (paper, section 3).

The semantic sensor identifies an obstacle only when its whole footprint lies
in the semantic cone. "White-listed obstacles are assumed to fit into the
S-FOV, anything that doesn't is automatically classed as unmovable": an
unidentified obstacle whose *known* outline fits the cone at no pose is
*unidentifiable*. The known outline is a convex hull of parts of the true,
convex footprint, so it only grows; a larger polygon fits at fewer poses, so
the conclusion is final.

"At no pose" is decided on the planning grid (the observation configurations
the planner can choose are its cell centres, each with the heading that
centres the obstacle, as ``get_qL``), without looking at occupancy (walls and
obstacles may move or be learned later): first an exact proof (the outline is
wider than the sector's diameter), then every cell centre within reach. A
window larger than :data:`MAX_POINTS` centres is sampled with a stride (an
approximation, documented in docs/design.md).
"""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import Polygon

from snamo.geometry import diameter
from snamo.grid.frame import GridFrame
from snamo.grid.kernels.polygon import centring_yaw_many, polygon_in_sector_many
from snamo.grid.occupancy import polygon_vertices
from snamo.scenario.model import SensorSpec
from snamo.world.knowledge import Knowledge

__all__ = ["MAX_POINTS", "Identifiability", "sector_diameter"]

#: Most cell centres tested for one outline (beyond, a strided sample).
MAX_POINTS = 200_000


def sector_diameter(spec: SensorSpec) -> float:
    """Largest distance between two points of the sector: nothing wider ever fits in it."""
    th = min(2.0 * math.pi if spec.fov >= 2.0 * math.pi - 1e-9 else spec.fov, math.pi)
    r0, r1 = spec.min_range, spec.max_range
    outer_chord = 2.0 * r1 * math.sin(0.5 * th)
    outer_inner = math.sqrt(max(r1 * r1 + r0 * r0 - 2.0 * r1 * r0 * math.cos(th), 0.0))
    return max(outer_chord, outer_inner)


class Identifiability:
    """Decides, and remembers per outline, whether an outline can ever be identified."""

    def __init__(
        self, semantic: SensorSpec, bounds: tuple[float, float, float, float], resolution: float
    ) -> None:
        self.spec = semantic
        self.frame = GridFrame.from_bounds(bounds, resolution)
        self.diameter = sector_diameter(semantic)
        #: obstacle id -> (outline last decided, a cell centre where it fitted)
        self._fit: dict[str, tuple[Polygon, tuple[float, float]]] = {}

    def fits_at(self, verts: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
        """Does the outline fit the semantic cone at each point (centring heading)?"""
        s = self.spec
        yaw = centring_yaw_many(px, py, verts)
        return polygon_in_sector_many(px, py, yaw, verts, s.min_range, s.max_range, s.fov)

    def fit_point(self, polygon: Polygon) -> tuple[float, float] | None:
        """A cell centre from which ``polygon`` fits the cone whole, or None (never fits)."""
        v = polygon_vertices(polygon)
        if diameter(v) > self.diameter + 1e-9:
            return None
        f, r = self.frame, self.spec.max_range
        ix0 = max(0, math.floor((float(v[:, 0].max()) - r - f.xmin) / f.resolution))
        ix1 = min(f.nx, math.ceil((float(v[:, 0].min()) + r - f.xmin) / f.resolution))
        iy0 = max(0, math.floor((float(v[:, 1].max()) - r - f.ymin) / f.resolution))
        iy1 = min(f.ny, math.ceil((float(v[:, 1].min()) + r - f.ymin) / f.resolution))
        if ix1 <= ix0 or iy1 <= iy0:
            return None
        n = (ix1 - ix0) * (iy1 - iy0)
        stride = max(1, math.ceil(math.sqrt(n / MAX_POINTS)))
        xs = f.xmin + (np.arange(ix0, ix1, stride) + 0.5) * f.resolution
        ys = f.ymin + (np.arange(iy0, iy1, stride) + 0.5) * f.resolution
        px, py = (a.ravel() for a in np.meshgrid(xs, ys))
        # Within max_range of every vertex (cheap), then the exact kernel.
        far = np.zeros(px.shape, dtype=bool)
        for x, y in v:
            far |= (px - x) ** 2 + (py - y) ** 2 > r * r
        px, py = np.ascontiguousarray(px[~far]), np.ascontiguousarray(py[~far])
        if px.size == 0:
            return None
        ok = np.flatnonzero(self.fits_at(v, px, py))
        if ok.size == 0:
            return None
        return (float(px[ok[0]]), float(py[ok[0]]))

    def can_fit(self, oid: str, polygon: Polygon) -> bool:
        """Can ``polygon`` (obstacle ``oid``'s outline) ever fit? Cached per outline."""
        cached = self._fit.get(oid)
        if cached is not None:
            if cached[0] is polygon:
                return True
            # The outline grew: the last fitting point usually still fits.
            x, y = cached[1]
            v = polygon_vertices(polygon)
            if bool(self.fits_at(v, np.array([x]), np.array([y]))[0]):
                self._fit[oid] = (polygon, (x, y))
                return True
        p = self.fit_point(polygon)
        if p is None:
            self._fit.pop(oid, None)
            return False
        self._fit[oid] = (polygon, p)
        return True

    def update(self, knowledge: Knowledge) -> list[str]:
        """Mark every unidentified obstacle that can never be identified; the ids marked."""
        out = []
        for oid, k in list(knowledge.obstacles.items()):
            if k.identified or k.unidentifiable or k.blacklisted:
                continue
            if not self.can_fit(oid, k.polygon):
                knowledge.mark_unidentifiable(oid)
                out.append(oid)
        return out
