"""Social placement metrics of a run: where the moved obstacles were left.

Measured on the *true* static map (:func:`~snamo.social.static.world_static_polygons`:
walls, and obstacles not movable in truth) with the default
layer settings, on the scenario's grid, whatever the planner: so that NAMO and
S-NAMO runs (with or without the planner's cost term) compare.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from shapely.geometry.base import BaseGeometry

from snamo.grid.frame import GridFrame
from snamo.social.layer import SocialCostLayer, SocialCostParams
from snamo.social.static import world_static_polygons

if TYPE_CHECKING:
    from snamo.scenario.model import Scenario


class PlacementMetrics:
    """``placement_cost`` and ``wall_clearance`` of footprints; the layer is built lazily."""

    def __init__(self, scenario: Scenario, params: SocialCostParams | None = None) -> None:
        self.scenario = scenario
        self.params = params
        self._layer: SocialCostLayer | None = None

    @property
    def layer(self) -> SocialCostLayer:
        if self._layer is None:
            s = self.scenario
            frame = GridFrame.from_bounds(s.world.bounds, s.resolution)
            static = world_static_polygons(s.world)
            self._layer = SocialCostLayer(frame, self.params, static)
        return self._layer

    def measure(self, footprint: BaseGeometry) -> tuple[float, float]:
        """``(placement_cost, wall_clearance)`` of one footprint (m^2-weighted cost, m)."""
        cost = float(self.layer.placement_cost([footprint])[0])
        return cost, float(self.layer.wall_clearance(footprint))
