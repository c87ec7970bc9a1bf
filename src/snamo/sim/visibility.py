"""Visibility helpers of the simulated sensors: cone pre-filters and occlusion shadows.

See :mod:`snamo.sim.sensors` for the model (perfect segmentation, shadows of
convex and non-convex occluders as polygons).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from snamo.geometry import Pose

if TYPE_CHECKING:
    from snamo.scenario.model import SensorSpec


class Sensors(Protocol):
    """What a :class:`View` reads of :class:`snamo.sim.sensors.Sensors` (its cones and its
    table of entities), so that this module does not import the sensors back."""

    geometric: SensorSpec
    semantic: SensorSpec
    occlusion: bool
    reach: float
    _circ: np.ndarray
    _convex: np.ndarray
    _owner: np.ndarray
    _verts: np.ndarray
    _vmean: np.ndarray
    _entity_at: Callable[..., Any]

    def cone(self, spec: SensorSpec, pose: Pose) -> Polygon: ...


#: Areas (m²) at or below this count as empty (an overlap, a growth, a difference).
AREA_TOL = 1e-9

TWO_PI = 2.0 * math.pi
_ANGLE_TOL = 1e-9
#: Vertices on the far arc of a shadow polygon (bearing spans are < pi, so the step
#: is < pi / 13 and the chords stay beyond the sensor reach; see ``View._build``).
_SHADOW_ARC = 14


def is_full(fov: float) -> bool:
    return fov >= TWO_PI - _ANGLE_TOL


def near_mask(
    circ: np.ndarray, pose: Pose, specs: tuple[tuple[float, float, float], ...]
) -> list[np.ndarray]:
    """For each ``(rmin, rmax, fov)``: which bounding circles may overlap the sector.

    Conservative: a circle at distance ``d`` with radius ``r`` spans bearings within
    ``asin(r / d)`` of its centre's bearing.
    """
    dx = circ[:, 0] - pose.x
    dy = circ[:, 1] - pose.y
    r = circ[:, 2]
    d = np.hypot(dx, dy)
    inside = d <= r
    dev = np.abs((np.arctan2(dy, dx) - pose.yaw + math.pi) % TWO_PI - math.pi)
    spread = np.arcsin(np.minimum(r / np.maximum(d, 1e-300), 1.0))
    out = []
    for rmin, rmax, fov in specs:
        ok = (d - r <= rmax) & (d + r >= rmin)
        if not is_full(fov):
            ok &= inside | (dev <= 0.5 * fov + spread + _ANGLE_TOL)
        out.append(ok)
    return out


def polygonal(g: BaseGeometry) -> BaseGeometry:
    """The polygonal part of an overlay result (drops stray lines and points)."""
    if isinstance(g, Polygon | MultiPolygon):
        return g
    parts = [p for p in shapely.get_parts(g) if isinstance(p, Polygon | MultiPolygon)]
    return shapely.union_all(parts) if parts else Polygon()


def hull(*geoms: BaseGeometry) -> Polygon:
    return shapely.convex_hull(shapely.GeometryCollection(list(geoms)))


class View:
    """Per-call lazy geometry: the geometric cone polygon and the occlusion shadows.

    Shadow polygons (module doc) all have ``_SHADOW_ARC + 2`` vertices, so they
    are built with one vectorised ``shapely.polygons`` call. For a convex
    occluder the ring is: tangent vertex, far arc, other tangent vertex; it
    covers the shadow minus the occluder itself (which no other entity overlaps).
    A non-convex one contributes one ring per edge: its two ends and a far arc.
    Entities are keyed by their index in the sensors' table (walls, then obstacles).
    """

    def __init__(self, sensors: Sensors, pose: Pose) -> None:
        self.s = sensors
        self.pose = pose
        self._cone: Polygon | None = None
        self._keys: np.ndarray | None = None
        self._shadows: np.ndarray | None = None

    @property
    def cone(self) -> Polygon:
        if self._cone is None:
            self._cone = self.s.cone(self.s.geometric, self.pose)
        return self._cone

    def hidden(self, key: int, geom: BaseGeometry) -> BaseGeometry | None:
        """What the occluders other than ``key`` hide of ``geom`` (None: nothing).

        The union of their shadows that touch ``geom``, clipped to its bounding box.
        """
        if not self.s.occlusion or geom.is_empty:
            return None
        if self._shadows is None or self._keys is None:
            self._keys, self._shadows = self._build()
        if not len(self._shadows):
            return None
        sel = self._shadows[(self._keys != key) & shapely.intersects(self._shadows, geom)]
        if not len(sel):
            return None
        x0, y0, x1, y1 = geom.bounds
        m = 1e-6
        sel = shapely.clip_by_rect(sel, x0 - m, y0 - m, x1 + m, y1 + m)  # convex: valid
        return sel[0] if len(sel) == 1 else shapely.union_all(sel)

    def hides_any(self, key: int, polygon: Polygon) -> bool:
        """Do the other occluders hide a part (area > ``AREA_TOL``) of ``polygon``?"""
        hidden = self.hidden(key, polygon)
        return hidden is not None and shapely.intersection(polygon, hidden).area > AREA_TOL

    def seen_part(self, key: int, polygon: Polygon) -> BaseGeometry | None:
        """``polygon ∩ cone − hidden``, or None when its area is negligible."""
        seen = polygonal(shapely.intersection(polygon, self.cone))
        if seen.area <= AREA_TOL:
            return None
        hidden = self.hidden(key, seen)
        if hidden is not None:
            seen = polygonal(shapely.difference(seen, hidden))
        return seen if seen.area > AREA_TOL else None

    def _build(self) -> tuple[np.ndarray, np.ndarray]:
        s, x, y = self.s, self.pose.x, self.pose.y
        fov = max(s.geometric.fov, s.semantic.fov)
        (near,) = near_mask(s._circ, self.pose, ((0.0, s.reach, fov),))
        occ = np.flatnonzero(near & s._convex)
        keys: list[np.ndarray] = []
        rings: list[np.ndarray] = []
        n_far = _SHADOW_ARC
        rel_all = s._verts - (x, y)
        reach = s.reach
        if len(rel_all):
            reach = max(reach, float(np.hypot(rel_all[:, 0], rel_all[:, 1]).max()))
        reach = reach / math.cos(0.5 * math.pi / (n_far - 1)) * 1.001
        u = np.linspace(0.0, 1.0, n_far)
        if len(occ):
            # Convex occluders, all at once: bearings relative to the vertex mean.
            vmask = near[s._owner] & s._convex[s._owner]
            owner = s._owner[vmask]
            verts = s._verts[vmask]
            rel = verts - (x, y)
            mean = s._vmean[owner] - (x, y)
            ref = np.arctan2(mean[:, 1], mean[:, 0])
            a = (np.arctan2(rel[:, 1], rel[:, 0]) - ref + math.pi) % TWO_PI - math.pi
            order = np.lexsort((a, owner))  # by owner, then relative bearing
            owner_sorted = owner[order]
            first = np.flatnonzero(np.r_[True, owner_sorted[1:] != owner_sorted[:-1]])
            last = np.r_[first[1:] - 1, len(order) - 1]
            lo, hi = order[first], order[last]
            ok = (a[hi] - a[lo] > _ANGLE_TOL) & (a[hi] - a[lo] < math.pi - _ANGLE_TOL)
            lo, hi = lo[ok], hi[ok]  # span >= pi: the sensor is inside or on it (ignored)
            t = ref[lo][:, None] + a[lo][:, None] + (a[hi] - a[lo])[:, None] * u[None, :]
            far = np.stack((x + reach * np.cos(t), y + reach * np.sin(t)), axis=-1)
            rings.append(np.concatenate((verts[lo][:, None], far, verts[hi][:, None]), axis=1))
            keys.append(owner[lo])
        for idx in np.flatnonzero(near & ~s._convex).tolist():
            e = s._entity_at(idx)
            if shapely.intersects(e.polygon, shapely.Point(x, y)):
                continue  # the sensor is inside (or on) it: ignored
            rel = e.verts - (x, y)
            ang = np.arctan2(rel[:, 1], rel[:, 0])
            da = (np.roll(ang, -1) - ang + math.pi) % TWO_PI - math.pi
            edges = np.flatnonzero(np.abs(da) > _ANGLE_TOL)
            if not len(edges):
                continue
            t = (ang[edges] + da[edges])[:, None] - da[edges][:, None] * u[None, :]
            far = np.stack((x + reach * np.cos(t), y + reach * np.sin(t)), axis=-1)
            ends = np.stack((e.verts[edges], np.roll(e.verts, -1, axis=0)[edges]), axis=1)
            rings.append(np.concatenate((ends, far), axis=1))
            keys.append(np.full(len(edges), idx))
        if not rings:
            return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=object)
        return np.concatenate(keys), shapely.polygons(np.concatenate(rings))
