"""Taboo ends under uncertainty (issue 23): how far a moved obstacle ended in a taboo
zone, and what the planner could have known of it.

Measured on the true world at the end of every goal, for each obstacle a push moved
that intrudes a zone (the report's ``taboo_intruders``; the same rule: shrunk by the
contact tolerance, the footprint meets a zone). Each becomes a
:class:`~snamo.sim.report.TabooEnd` (docs/report.md, "Pushes that can go wrong"):

* ``area``: m² of the true footprint inside zones (``taboo_intrusion_area``'s share);
* ``depth``: metres the footprint would have to be translated, in the best direction,
  to leave the zone it is deepest in: the distance from the origin to the boundary of
  the Minkowski difference ``Z ⊖ F`` of the zone and the footprint (convex hulls:
  exact for convex zones and obstacles, an upper bound otherwise);
* ``planned_clearance``: distance (m) from the end placement of the obstacle's last
  planned push (exact execution of the plan, as planned) to the nearest zone, 0 when
  that placement intrudes itself;
* ``expected_drift``: standard deviation of the lateral drift the push model expects
  over that push's planned length (0 for exact pushes);
* ``foreseeable``: ``planned_clearance <= expected_drift``: the plan put the obstacle
  within one expected drift of a zone, so a planner knowing the model could have
  kept clear; False: the drift (or a slip) went beyond what the model expects;
* ``cause``: ``planned`` when the planned placement itself intrudes (NAMO, which
  ignores zones, or a push stopped halfway), else ``execution``.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Point, Polygon

from snamo.geometry import CONTACT_TOL
from snamo.sim.report import TabooEnd
from snamo.world.push_model import PushModel
from snamo.world.world import World

__all__ = ["penetration_depth", "taboo_ends"]


def _hull_vertices(g: shapely.Geometry) -> np.ndarray:
    h = g.convex_hull
    if not isinstance(h, Polygon):
        return np.asarray(shapely.get_coordinates(h), dtype=np.float64)
    return np.asarray(h.exterior.coords, dtype=np.float64)[:-1]


def penetration_depth(footprint: Polygon, zone: Polygon) -> float:
    """The shortest translation (m) after which ``footprint`` no longer overlaps
    ``zone`` (0.0 when they do not overlap): on convex hulls (module doc)."""
    f, z = _hull_vertices(footprint), _hull_vertices(zone)
    diff = (z[:, None, :] - f[None, :, :]).reshape(-1, 2)  # translations t: F + t meets Z
    m = shapely.convex_hull(shapely.multipoints(diff))
    origin = Point(0.0, 0.0)
    if not isinstance(m, Polygon) or not m.contains(origin):
        return 0.0
    return float(m.exterior.distance(origin))


def _intrudes(footprint: Polygon, zones: shapely.Geometry) -> bool:
    """The intrusion rule (:meth:`snamo.planners.social.TabooLayer.intrusion_area`):
    shrunk by the contact tolerance, the footprint meets a zone."""
    return bool(footprint.buffer(-CONTACT_TOL, join_style="mitre").intersects(zones))


def taboo_ends(
    intruders: list[str],
    truth: World,
    last_push: dict[str, tuple[Polygon | None, float]],
    model: PushModel | None,
) -> list[TabooEnd]:
    """A :class:`TabooEnd` per intruding moved obstacle (module doc)."""
    out: list[TabooEnd] = []
    zones = [z for z in truth.taboo_zones]
    if not intruders or not zones:
        return out
    union = shapely.union_all([z.polygon for z in zones])
    for oid in intruders:
        o = truth.obstacles[oid]
        fp = o.polygon
        met = [z for z in zones if fp.intersection(z.polygon).area > 0.0]
        depth = max((penetration_depth(fp, z.polygon) for z in met), default=0.0)
        area = float(fp.intersection(union).area)
        planned, length = last_push.get(oid, (None, 0.0))
        planned_in = planned is None or _intrudes(planned, union)
        clearance = 0.0 if planned is None or planned_in else float(planned.distance(union))
        expected = 0.0 if model is None else model.for_class(o.cls).lateral_std(length)
        cause = "planned" if planned_in else "execution"
        out.append(
            TabooEnd(
                id=oid,
                zones=[z.id for z in met],
                area=area,
                depth=depth,
                planned_clearance=clearance,
                expected_drift=expected,
                foreseeable=clearance <= expected,
                cause=cause,
            )
        )
    return out
