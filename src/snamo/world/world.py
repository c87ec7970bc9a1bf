"""The world as polygons: static walls, movable-or-not obstacles, taboo zones.

A :class:`World` is cheap to copy (entities are immutable; a copy shares them
and only its obstacle table is new), so the planner can simulate a push on a
copy and leave the original untouched.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import shapely
from shapely.geometry import Polygon


@dataclass(frozen=True, slots=True)
class Wall:
    """A static, never-movable polygon (any simple polygon)."""

    id: str
    polygon: Polygon


@dataclass(frozen=True, slots=True)
class Obstacle:
    """A convex obstacle with a semantic class.

    ``movable`` is the physical truth (can it move at all?). Whether the robot
    *may* move it is a matter of its white-list and knowledge, not of this flag.
    """

    id: str
    cls: str
    polygon: Polygon
    movable: bool = True

    def translated(self, dx: float, dy: float) -> Obstacle:
        return replace(self, polygon=shapely.transform(self.polygon, lambda c: c + (dx, dy)))


@dataclass(frozen=True, slots=True)
class TabooZone:
    """A polygon of the social placement layer: no moved obstacle may end in it."""

    id: str
    polygon: Polygon


@dataclass
class World:
    """Bounds plus the three entity layers. ``obstacles`` keeps file order."""

    bounds: tuple[float, float, float, float]
    walls: tuple[Wall, ...] = ()
    obstacles: dict[str, Obstacle] = field(default_factory=dict)
    taboo_zones: tuple[TabooZone, ...] = ()

    def copy(self) -> World:
        """A copy whose obstacles can be moved without touching this world."""
        return World(self.bounds, self.walls, dict(self.obstacles), self.taboo_zones)

    def move_obstacle(self, obstacle_id: str, dx: float, dy: float) -> Obstacle:
        """Translate one obstacle in place (use on a :meth:`copy`)."""
        moved = self.obstacles[obstacle_id].translated(dx, dy)
        self.obstacles[obstacle_id] = moved
        return moved

    @property
    def width(self) -> float:
        return self.bounds[2] - self.bounds[0]

    @property
    def height(self) -> float:
        return self.bounds[3] - self.bounds[1]

    def wall_union(self) -> shapely.Geometry:
        return shapely.union_all([w.polygon for w in self.walls])
