"""A run as a ROS 2 bag in MCAP storage, for Foxglove, RViz and ``ros2 bag play``.

Written with ``rosbags`` (rosbag2 writer, storage ``mcap``, CDR serialisation,
message definitions of ROS 2 Humble, which Iron, Jazzy and Kilted share for
these types). Everything is in the frame ``map`` (REP-103: metres, x east,
y north); the robot's frame is ``base_link``. Timestamps (bag and header) are
the simulation time of each trace step, in nanoseconds from 0.

Topics (:data:`TOPICS`; latched ones have ``durability: transient_local`` in
their offered QoS profiles, and are written only when their content changes):

- ``/map`` (nav_msgs/OccupancyGrid, latched): the robot's knowledge rasterised
  on the scenario's grid: known walls and known obstacles 100, the rest 0, not
  inflated; at step 0 and whenever the knowledge changed;
- ``/snamo/knowledge`` (visualization_msgs/MarkerArray, latched): the same
  knowledge as polygons, coloured by state (unknown, movable, unmovable,
  blacklisted) with a text label each;
- ``/snamo/world`` (MarkerArray, latched): the true world: walls, obstacles
  coloured by class with labels, taboo zones; at step 0 and after each push step;
- ``/snamo/goals`` (MarkerArray, latched): numbered goals, filled once reached;
- ``/snamo/plan`` (MarkerArray, latched): the plan being executed, one
  LINE_STRIP per component (c0..c3) in the picture colours, and the pushed
  obstacle's target outline; ``/snamo/plan_path`` (nav_msgs/Path, latched):
  the same plan as one path;
- ``/snamo/sensors`` (MarkerArray, every step): the robot disc, its heading and
  its geometric and semantic cones;
- ``/snamo/robot`` (geometry_msgs/PoseStamped) and ``/tf``
  (tf2_msgs/TFMessage, ``map`` -> ``base_link``), every step;
- ``/snamo/events`` (std_msgs/String): the trace's events (seen, identified,
  contact, failed push, ...), one message each.

Marker arrays start with a DELETEALL marker, then ADD markers with ids stable
within their namespace.
"""

from __future__ import annotations

import math
import shutil
import tempfile
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely

from snamo.geometry import Pose
from snamo.grid.frame import GridFrame
from snamo.outputs.replay import Replay
from snamo.outputs.style import PALETTE, Palette, hex_to_rgb
from snamo.planners.plan import Kind

if TYPE_CHECKING:
    from shapely.geometry import Polygon

    from snamo.scenario.model import Scenario, SensorSpec
    from snamo.sim.simulator import RunResult
    from snamo.sim.trace import PlanRecord, Step

FRAME_MAP = "map"
FRAME_ROBOT = "base_link"


@dataclass(frozen=True)
class Topic:
    name: str
    msgtype: str
    latched: bool
    content: str
    published: str


#: Every topic written, in connection order (the docs' table is made from this).
TOPICS: tuple[Topic, ...] = (
    Topic(
        "/map",
        "nav_msgs/msg/OccupancyGrid",
        True,
        "the robot's knowledge on the scenario grid: known walls and obstacles 100, else 0",
        "step 0 and each knowledge change",
    ),
    Topic(
        "/snamo/knowledge",
        "visualization_msgs/msg/MarkerArray",
        True,
        "known walls and obstacles, coloured by state, labelled `id: state (class)`",
        "step 0 and each knowledge change",
    ),
    Topic(
        "/snamo/world",
        "visualization_msgs/msg/MarkerArray",
        True,
        "the true world: walls, obstacles by class (labelled), taboo zones",
        "step 0 and each step that moved an obstacle",
    ),
    Topic(
        "/snamo/goals",
        "visualization_msgs/msg/MarkerArray",
        True,
        "numbered goals with their heading, filled once reached",
        "step 0 and each goal reached",
    ),
    Topic(
        "/snamo/plan",
        "visualization_msgs/msg/MarkerArray",
        True,
        "the plan executed: a LINE_STRIP per component c0..c3, the push target outline",
        "step 0 and each plan change",
    ),
    Topic(
        "/snamo/plan_path",
        "nav_msgs/msg/Path",
        True,
        "the same plan as one path (components in order)",
        "step 0 and each plan change",
    ),
    Topic(
        "/snamo/sensors",
        "visualization_msgs/msg/MarkerArray",
        False,
        "robot disc and heading, geometric and semantic sensor cones",
        "every step",
    ),
    Topic(
        "/snamo/robot",
        "geometry_msgs/msg/PoseStamped",
        False,
        "the robot's pose",
        "every step",
    ),
    Topic(
        "/tf",
        "tf2_msgs/msg/TFMessage",
        False,
        "`map` -> `base_link`",
        "every step",
    ),
    Topic(
        "/snamo/events",
        "std_msgs/msg/String",
        False,
        "one trace event (seen, identified, contact, push failed, goal n)",
        "each event",
    ),
)

_KIND_STYLE = {
    Kind.OBSERVATION: "observation",
    Kind.TRANSIT: "transit",
    Kind.PUSH: "push",
    Kind.TRANSIT_AFTER: "transit_after",
}

# Marker types and actions (visualization_msgs/Marker constants).
_ARROW, _CYLINDER, _LINE_STRIP, _TEXT, _TRIANGLES = 0, 3, 4, 9, 11
_ADD, _DELETEALL = 0, 3


@dataclass
class McapStats:
    """What was written: message count per topic, and the time it took."""

    path: Path
    messages: dict[str, int] = field(default_factory=dict)
    write_s: float = 0.0

    def summary(self) -> str:
        n = sum(self.messages.values())
        return f"{n} messages on {len(self.messages)} topics in {self.write_s:.2f} s"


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
        from snamo.grid.kernels import inflated_polygon_mask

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
                return inflated_polygon_mask(
                    verts, f.xmin, f.ymin, f.resolution, ix0, iy0, nxw, nyw, 0.0
                )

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


# ---------------------------------------------------------------------------
# The writer


class _BagBuilder:
    """Makes every message of a run; :func:`write_mcap` writes them."""

    def __init__(self, scenario: Scenario, result: RunResult, typestore: Any, palette: Palette):
        self.s = scenario
        self.replay = Replay(scenario, result)
        self.m = _Msgs(typestore)
        self.pal = palette
        self.frame = GridFrame.from_bounds(scenario.world.bounds, scenario.resolution)
        self.shapes = _Shapes(self.frame)
        self.walls = {w.id: w.polygon for w in scenario.world.walls}
        self.class_hues = palette.class_colours(o.cls for o in scenario.world.obstacles.values())

    # -- helpers ----------------------------------------------------------------------------
    def _pts(self, xy: np.ndarray, z: float) -> list[Any]:
        return [self.m.point(x, y, z) for x, y in xy]

    def _fill(
        self, ns: int, namespace: str, mid: int, geom: shapely.Geometry, rgba: Any, z: float
    ) -> Any:
        return self.m.marker(
            ns,
            namespace,
            mid,
            _TRIANGLES,
            rgba=rgba,
            points=self._pts(self.shapes.triangles(geom), z),
        )

    def _outline(
        self,
        ns: int,
        namespace: str,
        mid: int,
        geom: shapely.Geometry,
        rgba: Any,
        z: float,
        width: float = 0.02,
    ) -> list[Any]:
        out = []
        for j, poly in enumerate(_polygons(geom)):
            xy = np.asarray(poly.exterior.coords)[:, :2]
            out.append(
                self.m.marker(
                    ns,
                    namespace,
                    mid * 16 + j,
                    _LINE_STRIP,
                    rgba=rgba,
                    points=self._pts(xy, z),
                    scale=(width, 0.0, 0.0),
                )
            )
        return out

    def _label(self, ns: int, namespace: str, mid: int, geom: shapely.Geometry, text: str) -> Any:
        c = geom.centroid
        if not geom.contains(c):
            c = geom.representative_point()
        return self.m.marker(
            ns,
            namespace,
            mid,
            _TEXT,
            rgba=_rgba(self.pal.text),
            pose=self.m.pose(c.x, c.y, 0.0, z=0.3),
            scale=(0.0, 0.0, 0.18),
            text=text,
        )

    def _walls(self, ns: int, geoms: Sequence[shapely.Geometry]) -> list[Any]:
        return [
            self._fill(ns, "walls", i, g, _rgba(self.pal.wall), 0.0) for i, g in enumerate(geoms)
        ]

    # -- messages -----------------------------------------------------------------------------
    def map_msg(self, ns: int, st: Step) -> Any:
        walls = [self.walls[w] for w in st.known_walls if w in self.walls]
        occ = self.shapes.occupancy([*walls, *(o.polygon for o in st.known.values())])
        f, m = self.frame, self.m
        info = m.new(
            "nav_msgs/msg/MapMetaData",
            map_load_time=m.stamp(ns),
            resolution=float(f.resolution),
            width=f.nx,
            height=f.ny,
            origin=m.pose(f.xmin, f.ymin),
        )
        return m.new(
            "nav_msgs/msg/OccupancyGrid", header=m.header(ns), info=info, data=occ.reshape(-1)
        )

    def knowledge_msg(self, ns: int, st: Step) -> Any:
        walls = [self.walls[w] for w in st.known_walls if w in self.walls]
        markers = [self.m.delete_all(ns), *self._walls(ns, walls)]
        colours = self.pal.knowledge.as_dict()
        for i, o in enumerate(st.known.values()):
            state = self.replay.state(o)
            c = colours[state.value]
            markers.append(self._fill(ns, "obstacles", i, o.polygon, _rgba(c, 0.85), 0.02))
            markers += self._outline(ns, "outlines", i, o.polygon, _rgba(c), 0.03)
            cls = f" ({o.cls})" if o.cls else ""
            markers.append(self._label(ns, "labels", i, o.polygon, f"{o.id}: {state.value}{cls}"))
        return self.m.marker_array(markers)

    def world_msg(self, ns: int, st: Step) -> Any:
        w = self.s.world
        markers = [self.m.delete_all(ns), *self._walls(ns, [x.polygon for x in w.walls])]
        taboo = self.pal.taboo
        for i, z in enumerate(w.taboo_zones):
            markers.append(self._fill(ns, "taboo", i, z.polygon, _rgba(taboo, 0.25), 0.005))
            markers += self._outline(ns, "taboo_outlines", i, z.polygon, _rgba(taboo, 0.9), 0.006)
        for i, (oid, poly) in enumerate(st.truth.items()):
            o = w.obstacles.get(oid)
            cls = o.cls if o is not None else "?"
            hue = self.class_hues.get(cls, self.pal.class_hues[0])
            markers.append(self._fill(ns, "obstacles", i, poly, _rgba(hue, 0.9), 0.01))
            markers += self._outline(ns, "outlines", i, poly, _rgba(self.pal.wall_edge), 0.011)
            fixed = "" if o is None or o.movable else ", fixed"
            markers.append(self._label(ns, "labels", i, poly, f"{oid} ({cls}{fixed})"))
        return self.m.marker_array(markers)

    def goals_msg(self, ns: int, reached: Sequence[int]) -> Any:
        r = self.s.robot
        markers = [self.m.delete_all(ns)]
        done = set(reached)
        for i, g in enumerate(r.goals):
            a = 0.6 if i in done else 0.2
            markers.append(
                self.m.marker(
                    ns,
                    "goals",
                    i,
                    _CYLINDER,
                    rgba=_rgba(self.pal.goal, a),
                    pose=self.m.pose(g.x, g.y, 0.0, z=0.01),
                    scale=(2 * r.radius, 2 * r.radius, 0.02),
                )
            )
            markers.append(
                self.m.marker(
                    ns,
                    "goal_headings",
                    i,
                    _ARROW,
                    rgba=_rgba(self.pal.goal),
                    pose=self.m.pose(g.x, g.y, g.yaw, z=0.03),
                    scale=(1.2 * r.radius, 0.05, 0.05),
                )
            )
            text = f"{i + 1}" + (" reached" if i in done else "")
            markers.append(
                self.m.marker(
                    ns,
                    "goal_labels",
                    i,
                    _TEXT,
                    rgba=_rgba(self.pal.text),
                    pose=self.m.pose(g.x, g.y, 0.0, z=0.4),
                    scale=(0.0, 0.0, 0.25),
                    text=text,
                )
            )
        return self.m.marker_array(markers)

    def plan_msgs(self, ns: int, record: PlanRecord | None) -> tuple[Any, Any]:
        m = self.m
        markers = [m.delete_all(ns)]
        poses = []
        if record is not None and record.plan.found:
            styles = self.pal.plan.as_dict()
            for i, kind in enumerate(_KIND_STYLE):
                comp = record.plan.component(kind)
                if comp is None or len(comp.points) == 0:
                    continue
                st = styles[_KIND_STYLE[kind]]
                width = 0.08 if kind == Kind.PUSH else 0.05
                pts = np.asarray(comp.points, dtype=float)
                if len(pts) == 1:
                    pts = np.concatenate([pts, pts])
                markers.append(
                    m.marker(
                        ns,
                        kind.value,
                        i,
                        _LINE_STRIP,
                        rgba=_rgba(st.colour),
                        points=self._pts(pts, 0.05),
                        scale=(width, 0.0, 0.0),
                    )
                )
                for j, (x, y) in enumerate(pts):
                    if poses and j == 0:
                        continue  # components share their end points
                    poses.append((x, y))
            target = self.replay.target_polygon(record)
            if target is not None:
                markers += self._outline(
                    ns, "target", 0, target, _rgba(self.pal.plan.push.colour), 0.04, 0.04
                )
        stamped = []
        yaw = 0.0
        for j, (x, y) in enumerate(poses):
            if j + 1 < len(poses):  # heading along the next segment; the last keeps its own
                nx, ny = poses[j + 1]
                if (nx, ny) != (x, y):
                    yaw = math.atan2(ny - y, nx - x)
            stamped.append(
                m.new("geometry_msgs/msg/PoseStamped", header=m.header(ns), pose=m.pose(x, y, yaw))
            )
        path = m.new("nav_msgs/msg/Path", header=m.header(ns), poses=stamped)
        return m.marker_array(markers), path

    def sensors_msg(self, ns: int, pose: Pose) -> Any:
        m, r, pal = self.m, self.s.robot, self.pal
        markers = [m.delete_all(ns)]
        for i, (name, spec, colour, alpha) in enumerate(
            (
                ("geometric", r.geometric, pal.geometric, 0.25),
                ("semantic", r.semantic, pal.semantic, 0.15),
            )
        ):
            tris, outline = _sector(pose, spec)
            z = 0.06 + 0.005 * i
            markers.append(
                m.marker(
                    ns, name, 0, _TRIANGLES, rgba=_rgba(colour, alpha), points=self._pts(tris, z)
                )
            )
            markers.append(
                m.marker(
                    ns,
                    f"{name}_outline",
                    0,
                    _LINE_STRIP,
                    rgba=_rgba(colour, 0.9),
                    points=self._pts(outline, z),
                    scale=(0.02, 0.0, 0.0),
                )
            )
        markers.append(
            m.marker(
                ns,
                "robot",
                0,
                _CYLINDER,
                rgba=_rgba(pal.robot, 0.95),
                pose=m.pose(pose.x, pose.y, pose.yaw, z=0.15),
                scale=(2 * r.radius, 2 * r.radius, 0.3),
            )
        )
        markers.append(
            m.marker(
                ns,
                "heading",
                0,
                _ARROW,
                rgba=_rgba(pal.heading),
                pose=m.pose(pose.x, pose.y, pose.yaw, z=0.32),
                scale=(r.radius, 0.06, 0.06),
            )
        )
        return m.marker_array(markers)

    def pose_msgs(self, ns: int, pose: Pose) -> tuple[Any, Any]:
        m = self.m
        ps = m.new(
            "geometry_msgs/msg/PoseStamped",
            header=m.header(ns),
            pose=m.pose(pose.x, pose.y, pose.yaw),
        )
        tf = m.new(
            "geometry_msgs/msg/TransformStamped",
            header=m.header(ns),
            child_frame_id=FRAME_ROBOT,
            transform=m.new(
                "geometry_msgs/msg/Transform",
                translation=m.vector(pose.x, pose.y, 0.0),
                rotation=m.quaternion(pose.yaw),
            ),
        )
        return ps, m.new("tf2_msgs/msg/TFMessage", transforms=[tf])


def _qos(latched: bool) -> Any:
    from rosbags.interfaces import (
        Qos,
        QosDurability,
        QosHistory,
        QosLiveliness,
        QosReliability,
        QosTime,
    )

    zero = QosTime(0, 0)
    return Qos(
        QosHistory.KEEP_LAST,
        1 if latched else 10,
        QosReliability.RELIABLE,
        QosDurability.TRANSIENT_LOCAL if latched else QosDurability.VOLATILE,
        zero,
        zero,
        QosLiveliness.AUTOMATIC,
        zero,
        False,
    )


def write_mcap(
    scenario: Scenario,
    result: RunResult,
    path: str | Path,
    *,
    palette: Palette = PALETTE,
) -> McapStats:
    """Write the run as one ``.mcap`` file (rosbag2 format, ROS 2 Humble types).

    The file is complete (its rosbag2 metadata is inside), so Foxglove and
    ``ros2 bag play run.mcap`` open it without a ``metadata.yaml``. An existing
    file is replaced.
    """
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    t0 = time.perf_counter()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    ts = get_typestore(Stores.ROS2_HUMBLE)
    b = _BagBuilder(scenario, result, ts, palette)
    rp = b.replay
    counts = {t.name: 0 for t in TOPICS}
    tmp = Path(tempfile.mkdtemp(prefix=".snamo-bag-", dir=out.parent))
    try:
        bag = tmp / "bag"
        with Writer(bag, version=Writer.VERSION_LATEST, storage_plugin=StoragePlugin.MCAP) as w:
            conns = {
                t.name: w.add_connection(
                    t.name, t.msgtype, typestore=ts, offered_qos_profiles=[_qos(t.latched)]
                )
                for t in TOPICS
            }
            types = {t.name: t.msgtype for t in TOPICS}

            def put(topic: str, ns: int, msg: Any) -> None:
                w.write(conns[topic], ns, ts.serialize_cdr(msg, types[topic]))
                counts[topic] += 1

            last_plan: object = ()
            last_reached: object = None
            for k, st in enumerate(rp.steps):
                ns = _ns(st.t)
                if rp.knowledge_changed(k):
                    put("/map", ns, b.map_msg(ns, st))
                    put("/snamo/knowledge", ns, b.knowledge_msg(ns, st))
                if rp.truth_changed(k):
                    put("/snamo/world", ns, b.world_msg(ns, st))
                reached = rp.reached(k)
                if reached != last_reached:
                    put("/snamo/goals", ns, b.goals_msg(ns, reached))
                    last_reached = reached
                record = rp.plan_record(k)
                if record is not last_plan:
                    markers, plan_path = b.plan_msgs(ns, record)
                    put("/snamo/plan", ns, markers)
                    put("/snamo/plan_path", ns, plan_path)
                    last_plan = record
                put("/snamo/sensors", ns, b.sensors_msg(ns, st.pose))
                pose, tf = b.pose_msgs(ns, st.pose)
                put("/snamo/robot", ns, pose)
                put("/tf", ns, tf)
                for e in st.events:
                    put("/snamo/events", ns, b.m.new("std_msgs/msg/String", data=e))
        files = sorted(bag.glob("*.mcap"))
        if len(files) != 1:
            raise RuntimeError(f"rosbags wrote {len(files)} .mcap files in {bag}, expected 1")
        files[0].replace(out)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return McapStats(out, counts, time.perf_counter() - t0)
