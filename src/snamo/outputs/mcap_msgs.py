"""ROS 2 messages of the bag: construction on a rosbags typestore, and the shapes
(triangles, grid masks, sensor sectors) the markers are made of."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely

from snamo.geometry import Pose
from snamo.grid.frame import GridFrame
from snamo.outputs.mcap_topics import FRAME_MAP
from snamo.outputs.style import hex_to_rgb

if TYPE_CHECKING:
    from shapely.geometry import Polygon

    from snamo.scenario.model import SensorSpec

# Marker types and actions (visualization_msgs/Marker constants).
_ARROW, _CYLINDER, _LINE_STRIP, _TEXT, _TRIANGLES = 0, 3, 4, 9, 11
_ADD, _DELETEALL = 0, 3


def _ns(t: float) -> int:
    return round(t * 1e9)


def _rgba(colour: str, alpha: float = 1.0) -> tuple[float, float, float, float]:
    r, g, b = hex_to_rgb(colour)
    return (r / 255.0, g / 255.0, b / 255.0, alpha)


class _Msgs:
    """Message construction on a rosbags typestore (fields not given are zero)."""

    def __init__(self, typestore: Any) -> None:
        from rosbags.interfaces import Nodetype

        self.ts = typestore
        self._nodetype = Nodetype
        self._dtypes = {
            "bool": np.bool_,
            "byte": np.uint8,
            "char": np.uint8,
            "int8": np.int8,
            "uint8": np.uint8,
            "int16": np.int16,
            "uint16": np.uint16,
            "int32": np.int32,
            "uint32": np.uint32,
            "int64": np.int64,
            "uint64": np.uint64,
            "float32": np.float32,
            "float64": np.float64,
        }

    def new(self, msgtype: str, **kw: Any) -> Any:
        cls = self.ts.types[msgtype]
        _, fields = self.ts.fielddefs[msgtype]
        for name, (nodetype, desc) in fields:
            if name not in kw:
                kw[name] = self._zero(nodetype, desc)
        return cls(**kw)

    def _zero(self, nodetype: Any, desc: Any) -> Any:
        nt = self._nodetype
        if nodetype == nt.BASE:
            typ = desc[0]
            if typ == "string":
                return ""
            if typ == "bool":
                return False
            return 0.0 if typ.startswith("float") else 0
        if nodetype == nt.NAME:
            return self.new(desc)
        sub, n = desc
        if nodetype == nt.ARRAY:
            if sub[0] == nt.BASE and sub[1][0] in self._dtypes:
                return np.zeros(n, dtype=self._dtypes[sub[1][0]])
            return [self._zero(*sub) for _ in range(n)]
        # SEQUENCE
        if sub[0] == nt.BASE and sub[1][0] in self._dtypes:
            return np.zeros(0, dtype=self._dtypes[sub[1][0]])
        return []

    # -- small messages ---------------------------------------------------------------------
    def stamp(self, ns: int) -> Any:
        return self.new("builtin_interfaces/msg/Time", sec=ns // 10**9, nanosec=ns % 10**9)

    def header(self, ns: int, frame: str = FRAME_MAP) -> Any:
        return self.new("std_msgs/msg/Header", stamp=self.stamp(ns), frame_id=frame)

    def point(self, x: float, y: float, z: float = 0.0) -> Any:
        return self.new("geometry_msgs/msg/Point", x=float(x), y=float(y), z=float(z))

    def quaternion(self, yaw: float) -> Any:
        return self.new(
            "geometry_msgs/msg/Quaternion",
            x=0.0,
            y=0.0,
            z=math.sin(yaw / 2.0),
            w=math.cos(yaw / 2.0),
        )

    def pose(self, x: float, y: float, yaw: float = 0.0, z: float = 0.0) -> Any:
        return self.new(
            "geometry_msgs/msg/Pose", position=self.point(x, y, z), orientation=self.quaternion(yaw)
        )

    def colour(self, rgba: tuple[float, float, float, float]) -> Any:
        r, g, b, a = rgba
        return self.new("std_msgs/msg/ColorRGBA", r=r, g=g, b=b, a=a)

    def vector(self, x: float, y: float, z: float) -> Any:
        return self.new("geometry_msgs/msg/Vector3", x=float(x), y=float(y), z=float(z))

    def marker(
        self,
        ns: int,
        namespace: str,
        mid: int,
        mtype: int,
        *,
        rgba: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0),
        points: Sequence[Any] = (),
        pose: Any = None,
        scale: tuple[float, float, float] = (1.0, 1.0, 1.0),
        text: str = "",
    ) -> Any:
        return self.new(
            "visualization_msgs/msg/Marker",
            header=self.header(ns),
            ns=namespace,
            id=mid,
            type=mtype,
            action=_ADD,
            pose=pose if pose is not None else self.pose(0.0, 0.0),
            scale=self.vector(*scale),
            color=self.colour(rgba),
            points=list(points),
            text=text,
        )

    def delete_all(self, ns: int) -> Any:
        return self.new(
            "visualization_msgs/msg/Marker", header=self.header(ns), action=_DELETEALL, id=0
        )

    def marker_array(self, markers: Iterable[Any]) -> Any:
        return self.new("visualization_msgs/msg/MarkerArray", markers=list(markers))

    def occupancy_grid(self, ns: int, frame: GridFrame, values: np.ndarray) -> Any:
        """A nav_msgs/OccupancyGrid of ``values`` (int8 ``[iy, ix]``) on ``frame``."""
        info = self.new(
            "nav_msgs/msg/MapMetaData",
            map_load_time=self.stamp(ns),
            resolution=float(frame.resolution),
            width=frame.nx,
            height=frame.ny,
            origin=self.pose(frame.xmin, frame.ymin),
        )
        return self.new(
            "nav_msgs/msg/OccupancyGrid", header=self.header(ns), info=info, data=values.reshape(-1)
        )


# ---------------------------------------------------------------------------
# Geometry to markers and grids


def _polygons(geom: shapely.Geometry) -> list[Polygon]:
    """The polygonal parts of a geometry (degenerate ones dropped)."""
    if geom.is_empty:
        return []
    if geom.geom_type == "Polygon":
        return [geom] if geom.area > 0 else []  # type: ignore[list-item]
    if hasattr(geom, "geoms"):
        return [p for g in geom.geoms for p in _polygons(g)]
    return []


class _Shapes:
    """Triangles, outlines and raster masks of polygons, cached per polygon object
    (the trace shares unchanged polygons between steps)."""

    def __init__(self, frame: GridFrame) -> None:
        self.frame = frame
        self._tri: dict[int, tuple[Any, np.ndarray]] = {}
        self._masks: dict[int, tuple[Any, list[tuple[int, int, np.ndarray]]]] = {}

    def triangles(self, geom: shapely.Geometry) -> np.ndarray:
        """``(3k, 2)`` triangle corners (constrained Delaunay, holes respected)."""
        hit = self._tri.get(id(geom))
        if hit is not None and hit[0] is geom:
            return hit[1]
        parts = []
        for poly in _polygons(geom):
            tris = shapely.constrained_delaunay_triangles(poly)
            for t in getattr(tris, "geoms", []):
                c = np.asarray(t.exterior.coords)[:3, :2]
                parts.append(c)
        out = np.concatenate(parts) if parts else np.zeros((0, 2))
        self._tri[id(geom)] = (geom, out)
        return out

    def mask_windows(self, geom: shapely.Geometry) -> list[tuple[int, int, np.ndarray]]:
        """``(ix0, iy0, mask)`` windows of the cells whose centre is inside ``geom``."""
        hit = self._masks.get(id(geom))
        if hit is not None and hit[0] is geom:
            return hit[1]
        from snamo.grid.guards import polygon_mask

        f = self.frame
        out = []
        for poly in _polygons(geom):
            ix0, iy0, ix1, iy1 = f.cell_window(*poly.bounds)
            nxw, nyw = ix1 - ix0, iy1 - iy0
            if nxw <= 0 or nyw <= 0:
                continue

            def ring_mask(
                ring: Any, ix0: int = ix0, iy0: int = iy0, nxw: int = nxw, nyw: int = nyw
            ):
                verts = np.ascontiguousarray(np.asarray(ring.coords)[:, :2], dtype=np.float64)
                return polygon_mask(verts, f.xmin, f.ymin, f.resolution, ix0, iy0, nxw, nyw, 0.0)

            m = ring_mask(poly.exterior)
            for hole in poly.interiors:
                m &= ~ring_mask(hole)
            out.append((ix0, iy0, m))
        self._masks[id(geom)] = (geom, out)
        return out

    def occupancy(self, geoms: Iterable[shapely.Geometry]) -> np.ndarray:
        """int8 ``(ny, nx)`` grid: 100 where a cell centre is in any geometry, else 0."""
        f = self.frame
        occ = np.zeros((f.ny, f.nx), dtype=bool)
        for g in geoms:
            for ix0, iy0, m in self.mask_windows(g):
                occ[iy0 : iy0 + m.shape[0], ix0 : ix0 + m.shape[1]] |= m
        return np.where(occ, np.int8(100), np.int8(0)).astype(np.int8)


def _sector(pose: Pose, spec: SensorSpec, n: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """Triangles ``(3k, 2)`` and closed outline ``(m, 2)`` of an annular sensor sector."""
    fov = min(spec.fov, 2.0 * math.pi)
    a = pose.yaw + np.linspace(-fov / 2.0, fov / 2.0, n + 1)
    cx, cy = pose.x, pose.y
    outer = np.column_stack([cx + spec.max_range * np.cos(a), cy + spec.max_range * np.sin(a)])
    if spec.min_range > 0:
        inner = np.column_stack([cx + spec.min_range * np.cos(a), cy + spec.min_range * np.sin(a)])
    else:
        inner = np.repeat([[cx, cy]], n + 1, axis=0)
    tris = []
    for i in range(n):
        tris += [inner[i], outer[i], outer[i + 1]]
        if spec.min_range > 0:
            tris += [inner[i], outer[i + 1], inner[i + 1]]
    outline = np.concatenate([outer, inner[::-1][: (n + 1) if spec.min_range > 0 else 1]])
    outline = np.concatenate([outline, outline[:1]])
    return np.asarray(tris), outline
