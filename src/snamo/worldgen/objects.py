"""Obstacle classes, their shapes, and collision-free placement by bounded rejection sampling.

Classes (see :data:`CLASSES`): ``box`` and ``bin`` are white-listed (the robot may move
them; boxes are push-only), ``chair`` is physically movable but not white-listed,
``table`` and ``cabinet`` are physically unmovable. All footprints are convex: rotated
rectangles, trapezoidal chairs and polygonal bins, 0.3-1.2 m across.

The :class:`Placer` keeps the placed polygons and rejects a candidate that comes closer
than a small gap to a wall, another obstacle, a keep-out area (robot discs at the start
and goals, doorways for ordinary furniture) or, for obstacles the robot may not move,
that would cut the start off from a goal on a conservative occupancy grid (walls and
non-white-listed obstacles inflated by the robot radius plus a margin).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from scipy import ndimage
from shapely.geometry import Polygon

#: Relative frequency of each class among the ordinary (non-blocking) obstacles.
CLASS_WEIGHTS: dict[str, float] = {
    "table": 0.2,
    "cabinet": 0.15,
    "box": 0.3,
    "chair": 0.2,
    "bin": 0.15,
}
#: Placement order (largest first packs best) and output order of the classes.
CLASSES: tuple[str, ...] = tuple(CLASS_WEIGHTS)
MOVABLE_CLASSES: tuple[str, ...] = ("bin", "box")  # the robot's white-list
PUSH_ONLY_CLASSES: tuple[str, ...] = ("box",)
FIXED_CLASSES: frozenset[str] = frozenset({"table", "cabinet"})  # movable: false

WALL_GAP = 0.02  #: least distance from an obstacle to a wall or keep-out area (m)
OBSTACLE_GAP = 0.04  #: least distance between two obstacles (m)


def class_quota(n: int) -> dict[str, int]:
    """How many obstacles of each class among ``n`` ordinary ones (largest remainder)."""
    raw = {c: n * w for c, w in CLASS_WEIGHTS.items()}
    out = {c: math.floor(v) for c, v in raw.items()}
    rest = n - sum(out.values())
    for c in sorted(CLASSES, key=lambda c: (-(raw[c] - out[c]), CLASSES.index(c)))[:rest]:
        out[c] += 1
    return out


# --------------------------------------------------------------------------- shapes


def rect_points(w: float, h: float) -> np.ndarray:
    """A ``w x h`` rectangle centred at the origin, counter-clockwise."""
    return np.array([[-w / 2, -h / 2], [w / 2, -h / 2], [w / 2, h / 2], [-w / 2, h / 2]])


def _regular(n: int, diameter: float, phase: float) -> np.ndarray:
    a = phase + 2 * math.pi * np.arange(n) / n
    return np.stack([np.cos(a), np.sin(a)], axis=1) * (diameter / 2)


def shape(cls: str, rng: np.random.Generator) -> tuple[np.ndarray, float]:
    """An unrotated footprint of class ``cls`` centred at the origin, and a yaw (radians)."""
    u = rng.uniform
    if cls == "box":
        pts = rect_points(u(0.4, 1.0), u(0.4, 1.0))
        yaw = 0.0 if rng.random() < 0.5 else u(0.0, math.pi / 2)
    elif cls == "chair":  # seat and back: a trapezoid, wider at the back
        front, back, depth = u(0.40, 0.48), u(0.50, 0.60), u(0.45, 0.60)
        pts = np.array(
            [
                [-front / 2, -depth / 2],
                [front / 2, -depth / 2],
                [back / 2, depth / 2],
                [-back / 2, depth / 2],
            ]
        )
        yaw = u(-math.pi, math.pi)
    elif cls == "bin":
        n = int(rng.choice([6, 8]))
        pts = _regular(n, u(0.35, 0.6), 0.0)
        yaw = u(0.0, 2 * math.pi / n)
    elif cls == "table":
        pts = rect_points(u(0.8, 1.2), u(0.6, 1.0))
        yaw = float(rng.choice([0.0, math.pi / 2])) if rng.random() < 0.7 else u(0, math.pi)
    elif cls == "cabinet":
        pts = rect_points(u(0.8, 1.2), u(0.4, 0.6))
        yaw = 0.0
    else:
        raise ValueError(f"unknown obstacle class {cls!r}")
    return pts, yaw


def rotate(pts: np.ndarray, yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return pts @ np.array([[c, s], [-s, c]])


def finish(pts: np.ndarray) -> np.ndarray:
    """Round to the millimetre and orient counter-clockwise."""
    pts = np.round(pts, 3) + 0.0
    x, y = pts[:, 0], pts[:, 1]
    if float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)) < 0:
        pts = pts[::-1]
    return pts


# --------------------------------------------------------------------------- placement


@dataclass(frozen=True)
class ReachGrid:
    """Where the robot centre may not be (True), on a grid of cell centres: within
    ``inflate`` (the robot radius plus a margin) of a wall or of an obstacle it may not move."""

    x0: float
    y0: float
    res: float
    blocked: np.ndarray  # [iy, ix]
    inflate: float

    @classmethod
    def build(
        cls,
        bounds: tuple[float, float, float, float],
        walls: Sequence[Polygon],
        res: float,
        inflate: float,
    ) -> ReachGrid:
        """``walls`` inflated by ``inflate`` on a grid of cell size ``res`` over ``bounds``."""
        x0, y0, x1, y1 = bounds
        nx, ny = math.ceil((x1 - x0) / res - 1e-9), math.ceil((y1 - y0) / res - 1e-9)
        grid = cls(x0, y0, res, np.zeros((ny, nx), dtype=bool), inflate)
        for wall in walls:
            win, mask = grid.footprint(wall)
            grid.blocked[win] |= mask
        return grid

    def cell(self, xy: tuple[float, float]) -> tuple[int, int]:
        ny, nx = self.blocked.shape
        ix = min(max(int((xy[0] - self.x0) / self.res), 0), nx - 1)
        iy = min(max(int((xy[1] - self.y0) / self.res), 0), ny - 1)
        return iy, ix

    def footprint(self, poly: Polygon) -> tuple[tuple[slice, slice], np.ndarray]:
        """Window and mask of the cells within ``inflate`` of ``poly``."""
        grown = shapely.buffer(poly, self.inflate, quad_segs=4)
        bx0, by0, bx1, by1 = grown.bounds
        ny, nx = self.blocked.shape
        ix0 = max(0, int((bx0 - self.x0) / self.res))
        iy0 = max(0, int((by0 - self.y0) / self.res))
        ix1 = min(nx, int((bx1 - self.x0) / self.res) + 2)
        iy1 = min(ny, int((by1 - self.y0) / self.res) + 2)
        cx = self.x0 + (np.arange(ix0, ix1) + 0.5) * self.res
        cy = self.y0 + (np.arange(iy0, iy1) + 0.5) * self.res
        gx, gy = np.meshgrid(cx, cy)
        mask = shapely.contains_xy(grown, gx, gy)
        return (slice(iy0, iy1), slice(ix0, ix1)), mask

    def connected(self, blocked: np.ndarray, points: Sequence[tuple[float, float]]) -> bool:
        """All ``points`` in one 4-connected free component of ``blocked``."""
        labels, _ = ndimage.label(~blocked)
        ids = {int(labels[self.cell(p)]) for p in points}
        return len(ids) == 1 and 0 not in ids


class Placer:
    """Placed obstacles plus the static geometry they must keep clear of."""

    def __init__(
        self,
        walls: Sequence[Polygon],
        discs: Sequence[Polygon],
        doors: Sequence[Polygon],
        corridor: Polygon | None,
        grid: ReachGrid,
        anchors: Sequence[tuple[float, float]],
    ) -> None:
        self._hard = shapely.STRtree([*walls, *discs])
        self._doors = shapely.STRtree(list(doors))
        self._corridor = corridor
        self._grid = grid
        self._blocked = grid.blocked.copy()
        self._anchors = list(anchors)
        self.polygons: list[Polygon] = []
        self._bounds = np.empty((0, 4))

    def try_place(self, poly: Polygon, *, doors: bool, corridor: bool, fixed: bool) -> bool:
        """Place ``poly`` if it fits; ``doors``/``corridor``: keep out of doorways/corridor;
        ``fixed``: the robot may not move it, so it must keep every goal reachable."""
        if not self._fits(poly, doors=doors, corridor=corridor):
            return False
        if fixed:
            win, mask = self._grid.footprint(poly)
            trial = self._blocked.copy()
            trial[win] |= mask
            if not self._grid.connected(trial, self._anchors):
                return False
            self._blocked = trial
        self.polygons.append(poly)
        self._bounds = np.vstack([self._bounds, np.array(poly.bounds)[None, :]])
        return True

    def components(self) -> np.ndarray:
        """Labels of the 4-connected free components of the grid as placed so far
        (walls and obstacles the robot may not move; 0 = blocked)."""
        labels, _ = ndimage.label(~self._blocked)
        return labels

    def clear_of_obstacles(self, xy: tuple[float, float], distance: float) -> bool:
        """No placed obstacle within ``distance`` of the point ``xy``."""
        if not self.polygons:
            return True
        pt = shapely.Point(xy)
        return not bool(np.any(shapely.dwithin(self.polygons, pt, distance)))

    @property
    def grid(self) -> ReachGrid:
        return self._grid

    def _fits(self, poly: Polygon, *, doors: bool, corridor: bool) -> bool:
        if self._hard.query(poly, predicate="dwithin", distance=WALL_GAP).size:
            return False
        if doors and self._doors.query(poly, predicate="dwithin", distance=WALL_GAP).size:
            return False
        if corridor and self._corridor is not None and shapely.intersects(poly, self._corridor):
            return False
        if self.polygons:
            x0, y0, x1, y1 = poly.bounds
            b, g = self._bounds, OBSTACLE_GAP
            near = np.nonzero(
                (b[:, 0] <= x1 + g)
                & (b[:, 2] >= x0 - g)
                & (b[:, 1] <= y1 + g)
                & (b[:, 3] >= y0 - g)
            )[0]
            if near.size and np.any(shapely.dwithin([self.polygons[i] for i in near], poly, g)):
                return False
        return True
