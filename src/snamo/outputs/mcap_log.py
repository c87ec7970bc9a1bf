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
- ``/snamo/social_costmap`` (nav_msgs/OccupancyGrid, latched): the social
  occupation cost of the true static map, 0..100, at step 0 (as Nav2 costmaps);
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

A scenario with people adds ``/people`` (MarkerArray: each person's body, motion, id
and personal space) and ``/humans`` (``people_msgs/msg/People``, the ROS people stack's
message, its definition registered on the typestore: :data:`~snamo.outputs.mcap_topics.
PEOPLE_MSGS`), every step.

Several robots (a multi-robot result): the world's topics stay global
(``/map`` becomes the true occupancy grid; ``/snamo/coordination``, std_msgs/String,
carries the coordination events), each robot's topics move under its namespace
(``/robot_0/map`` its knowledge, ``/robot_0/snamo/robot``, ``/robot_0/snamo/plan``,
...; :func:`~snamo.outputs.mcap_topics.multi_topics`), and ``/tf`` carries
``map`` -> ``robot_0/base_link`` for every robot at every tick. A robot's
messages are written at the ticks it was active; its markers are in its colours
(:meth:`~snamo.outputs.style.Palette.for_robot`), its disc labelled with its id.

Marker arrays start with a DELETEALL marker, then ADD markers with ids stable
within their namespace.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely

from snamo.geometry import Pose
from snamo.grid.frame import GridFrame
from snamo.outputs.mcap_msgs import (
    _ARROW,
    _CYLINDER,
    _LINE_STRIP,
    _TEXT,
    _TRIANGLES,
    _Msgs,
    _ns,
    _polygons,
    _rgba,
    _sector,
    _Shapes,
)
from snamo.outputs.mcap_topics import (
    FRAME_MAP,
    FRAME_ROBOT,
    HUMANS_TOPIC,
    PEOPLE_TOPIC,
    TOPICS,
    Topic,
    bag_typestore,
    multi_topics,
    robot_frame,
    robot_namespaces,
    robot_topic,
    write_bag,
)
from snamo.outputs.replay import MultiReplay, MultiResult, Replay, drawn_state, is_multi
from snamo.outputs.style import PALETTE, Palette
from snamo.planners.plan import Kind
from snamo.social.metrics import PlacementMetrics

if TYPE_CHECKING:
    from shapely.geometry import Polygon

    from snamo.scenario.model import Scenario
    from snamo.sim.simulator import RunResult
    from snamo.sim.trace import PlanRecord, Step

_Put = Callable[[str, int, Any], None]

__all__ = [
    "FRAME_MAP",
    "FRAME_ROBOT",
    "TOPICS",
    "McapStats",
    "Topic",
    "run_messages",
    "write_mcap",
]

_KIND_STYLE = {
    Kind.OBSERVATION: "observation",
    Kind.TRANSIT: "transit",
    Kind.PUSH: "push",
    Kind.TRANSIT_AFTER: "transit_after",
}


@dataclass
class McapStats:
    """What was written: message count per topic, and the time it took."""

    path: Path
    messages: dict[str, int] = field(default_factory=dict)
    write_s: float = 0.0

    def summary(self) -> str:
        n = sum(self.messages.values())
        return f"{n} messages on {len(self.messages)} topics in {self.write_s:.2f} s"


# ---------------------------------------------------------------------------
# The writer


class _BagBuilder:
    """Makes every message of a run; :func:`write_mcap` writes them."""

    def __init__(
        self,
        scenario: Scenario,
        result: RunResult,
        typestore: Any,
        palette: Palette,
        *,
        frame_robot: str = FRAME_ROBOT,
        label: str | None = None,
    ):
        self.s = scenario
        self.frame_robot = frame_robot
        self.label = label  # drawn over the robot disc (several robots)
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
        return self.m.occupancy_grid(ns, self.frame, occ)

    def knowledge_msg(self, ns: int, st: Step) -> Any:
        walls = [self.walls[w] for w in st.known_walls if w in self.walls]
        markers = [self.m.delete_all(ns), *self._walls(ns, walls)]
        colours = self.pal.knowledge.as_dict()
        for i, o in enumerate(st.known.values()):
            state = self.replay.state(o)
            c = colours[drawn_state(state).value]
            markers.append(self._fill(ns, "obstacles", i, o.polygon, _rgba(c, 0.85), 0.02))
            markers += self._outline(ns, "outlines", i, o.polygon, _rgba(c), 0.03)
            cls = f" ({o.cls})" if o.cls else ""
            markers.append(self._label(ns, "labels", i, o.polygon, f"{o.id}: {state.value}{cls}"))
        return self.m.marker_array(markers)

    def truth_map_msg(self, ns: int, truth: Mapping[str, Polygon]) -> Any:
        """The true occupancy: every wall and the obstacles where they truly are."""
        occ = self.shapes.occupancy([*self.walls.values(), *truth.values()])
        return self.m.occupancy_grid(ns, self.frame, occ)

    def world_msg(self, ns: int, truth: Mapping[str, Polygon]) -> Any:
        w = self.s.world
        markers = [self.m.delete_all(ns), *self._walls(ns, [x.polygon for x in w.walls])]
        taboo = self.pal.taboo
        for i, z in enumerate(w.taboo_zones):
            markers.append(self._fill(ns, "taboo", i, z.polygon, _rgba(taboo, 0.25), 0.005))
            markers += self._outline(ns, "taboo_outlines", i, z.polygon, _rgba(taboo, 0.9), 0.006)
        for i, (oid, poly) in enumerate(truth.items()):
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
        if self.label is not None:
            markers.append(
                m.marker(
                    ns,
                    "robot_label",
                    0,
                    _TEXT,
                    rgba=_rgba(pal.text),
                    pose=m.pose(pose.x, pose.y, 0.0, z=0.55),
                    scale=(0.0, 0.0, 0.22),
                    text=self.label,
                )
            )
        return m.marker_array(markers)

    def people_msg(self, ns: int, humans: Sequence[Any]) -> Any:
        """The people (``/people``): disc, motion arrow, id, personal space outline."""
        from snamo.people.proxemics import personal_space_polygon

        m, pal, ps = self.m, self.pal, self.s.people
        markers = [m.delete_all(ns)]
        for i, h in enumerate(humans):
            markers.append(
                m.marker(
                    ns, "person", i, _CYLINDER, rgba=_rgba(pal.person, 0.95),
                    pose=m.pose(h.x, h.y, h.heading, z=0.85),
                    scale=(2 * h.radius, 2 * h.radius, 1.7),
                )
            )  # fmt: skip
            if h.speed > 0.05:
                markers.append(
                    m.marker(
                        ns, "person_motion", i, _ARROW, rgba=_rgba(pal.person_edge),
                        pose=m.pose(h.x, h.y, math.atan2(h.velocity[1], h.velocity[0]), z=1.75),
                        scale=(max(h.speed, 0.1), 0.06, 0.06),
                    )
                )  # fmt: skip
            markers.append(
                m.marker(
                    ns, "person_id", i, _TEXT, rgba=_rgba(pal.text),
                    pose=m.pose(h.x, h.y, 0.0, z=1.95), scale=(0.0, 0.0, 0.22), text=h.id,
                )
            )  # fmt: skip
            space = personal_space_polygon(h, ps.personal_space_m, ps.front_time_s)
            xy = np.asarray(space.exterior.coords)[:, :2]
            markers.append(
                m.marker(
                    ns, "personal_space", i, _LINE_STRIP, rgba=_rgba(pal.person_space, 0.9),
                    points=self._pts(xy, 0.03), scale=(0.02, 0.0, 0.0),
                )
            )  # fmt: skip
        return m.marker_array(markers)

    def humans_msg(self, ns: int, humans: Sequence[Any]) -> Any:
        """The people (``/humans``) as ``people_msgs/People`` (the ROS people stack)."""
        m = self.m
        people = [
            m.new(
                "people_msgs/msg/Person",
                name=h.id,
                position=m.point(h.x, h.y),
                velocity=m.point(float(h.velocity[0]), float(h.velocity[1])),
                reliability=1.0,
                tagnames=["radius", "activity", "heading"],
                tags=[f"{h.radius:g}", str(h.activity), f"{h.heading:.4f}"],
            )
            for h in humans
        ]
        return m.new("people_msgs/msg/People", header=m.header(ns), people=people)

    def transform(self, ns: int, pose: Pose) -> Any:
        """``map`` -> this robot's frame at ``pose``."""
        m = self.m
        return m.new(
            "geometry_msgs/msg/TransformStamped",
            header=m.header(ns),
            child_frame_id=self.frame_robot,
            transform=m.new(
                "geometry_msgs/msg/Transform",
                translation=m.vector(pose.x, pose.y, 0.0),
                rotation=m.quaternion(pose.yaw),
            ),
        )

    def pose_msgs(self, ns: int, pose: Pose) -> tuple[Any, Any]:
        m = self.m
        ps = m.new(
            "geometry_msgs/msg/PoseStamped",
            header=m.header(ns),
            pose=m.pose(pose.x, pose.y, pose.yaw),
        )
        return ps, m.new("tf2_msgs/msg/TFMessage", transforms=[self.transform(ns, pose)])


class _RobotEmitter:
    """Writes one robot's messages step by step (its topics under ``namespace``, if any);
    remembers the plan and goals last written: latched topics are written when they change."""

    def __init__(self, builder: _BagBuilder, namespace: str | None = None) -> None:
        self.b = builder
        self.rp = builder.replay
        self.namespace = namespace
        self._last_plan: object = ()
        self._last_reached: object = None

    def topic(self, name: str) -> str:
        """The name of topic ``name`` (one of ``ROBOT_TOPICS``) for this robot."""
        return name if self.namespace is None else robot_topic(self.namespace, name)

    def emit(self, k: int, put: _Put, *, world: bool, tf: bool) -> None:
        """Every message of trace step ``k``; ``world``: also the true world (one robot),
        ``tf``: also its transform (one robot; several share one /tf per tick)."""
        b, rp = self.b, self.rp
        st = rp.steps[k]
        ns = _ns(st.t)
        if rp.knowledge_changed(k):
            put(self.topic("/map"), ns, b.map_msg(ns, st))
            put(self.topic("/snamo/knowledge"), ns, b.knowledge_msg(ns, st))
        if world and rp.truth_changed(k):
            put("/snamo/world", ns, b.world_msg(ns, st.truth))
        reached = rp.reached(k)
        if reached != self._last_reached:
            put(self.topic("/snamo/goals"), ns, b.goals_msg(ns, reached))
            self._last_reached = reached
        record = rp.plan_record(k)
        if record is not self._last_plan:
            markers, plan_path = b.plan_msgs(ns, record)
            put(self.topic("/snamo/plan"), ns, markers)
            put(self.topic("/snamo/plan_path"), ns, plan_path)
            self._last_plan = record
        put(self.topic("/snamo/sensors"), ns, b.sensors_msg(ns, st.pose))
        pose, tf_msg = b.pose_msgs(ns, st.pose)
        put(self.topic("/snamo/robot"), ns, pose)
        if tf:
            put("/tf", ns, tf_msg)
        for e in st.events:
            put(self.topic("/snamo/events"), ns, b.m.new("std_msgs/msg/String", data=e))


def _social_costmap(scenario: Scenario, b: _BagBuilder, ns: int) -> Any:
    layer = PlacementMetrics(scenario).layer  # the layer the report's placement costs use
    return b.m.occupancy_grid(ns, layer.frame, layer.occupancy_values())


def run_messages(
    scenario: Scenario, result: RunResult | MultiResult, typestore: Any, palette: Palette = PALETTE
) -> tuple[tuple[Topic, ...], Callable[[_Put], None]]:
    """Every message of a run, one definition for the bag and the live view: the topics,
    and ``emit(put)`` that calls ``put(topic, ns, msg)`` for each message in time order
    (``ns``: simulation time in nanoseconds)."""
    if is_multi(result):
        return _multi_messages(scenario, result, typestore, palette)
    b = _BagBuilder(scenario, result, typestore, palette)  # type: ignore[arg-type]

    people = bool(scenario.humans)

    def emit(put: _Put) -> None:
        robot = _RobotEmitter(b)
        for k, st in enumerate(b.replay.steps):
            if k == 0:
                put("/snamo/social_costmap", _ns(st.t), _social_costmap(scenario, b, _ns(st.t)))
            robot.emit(k, put, world=True, tf=True)
            if people:
                put("/people", _ns(st.t), b.people_msg(_ns(st.t), st.humans))
                put("/humans", _ns(st.t), b.humans_msg(_ns(st.t), st.humans))

    return (*TOPICS, PEOPLE_TOPIC, HUMANS_TOPIC) if people else TOPICS, emit


def write_mcap(
    scenario: Scenario,
    result: RunResult | MultiResult,
    path: str | Path,
    *,
    palette: Palette = PALETTE,
) -> McapStats:
    """Write the run as one ``.mcap`` file (rosbag2 format, ROS 2 Humble types).

    The file is complete (its rosbag2 metadata is inside), so Foxglove and
    ``ros2 bag play run.mcap`` open it without a ``metadata.yaml``. An existing
    file is replaced. A multi-robot result gets per-robot namespaces (module doc).
    """
    t0 = time.perf_counter()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    ts = bag_typestore()
    topics, emit = run_messages(scenario, result, ts, palette)
    counts = write_bag(out, topics, ts, emit)
    return McapStats(out, counts, time.perf_counter() - t0)


def _multi_messages(
    scenario: Scenario, result: MultiResult, ts: Any, palette: Palette
) -> tuple[tuple[Topic, ...], Callable[[_Put], None]]:
    """The messages of a multi-robot run, tick by tick: the world's topics, then each
    active robot's steps of that tick in priority order, one /tf of every robot, the
    events."""
    mr = MultiReplay(scenario, result)
    names = robot_namespaces(mr.ids)
    builders = [
        _BagBuilder(
            scenario.for_robot(i),
            result.runs[rid],
            ts,
            palette.for_robot(i),
            frame_robot=robot_frame(names[rid]),
            label=rid,
        )
        for i, rid in enumerate(mr.ids)
    ]
    emitters = [_RobotEmitter(b, names[rid]) for b, rid in zip(builders, mr.ids, strict=True)]
    world = builders[0]

    def emit(put: _Put) -> None:
        done = [-1] * len(emitters)  # each robot's last trace step written
        last_truth: object = None
        for k, tick in enumerate(mr.ticks):
            ns = _ns(tick * mr.dt)
            if k == 0:
                put("/snamo/social_costmap", ns, _social_costmap(scenario, world, ns))
            truth = mr.truth(k)
            if truth is not last_truth:
                put("/map", ns, world.truth_map_msg(ns, truth))
                put("/snamo/world", ns, world.world_msg(ns, truth))
                last_truth = truth
            positions = mr.positions(k)
            for i, em in enumerate(emitters):
                for p in range(done[i] + 1, positions[i] + 1):
                    em.emit(p, put, world=False, tf=False)
                done[i] = max(done[i], positions[i])
            transforms = [
                b.transform(ns, b.replay.steps[p].pose)
                for b, p in zip(builders, positions, strict=True)
            ]
            put("/tf", ns, world.m.new("tf2_msgs/msg/TFMessage", transforms=transforms))
            for e in mr.events.get(tick, []):
                text = f"{e.kind} [{', '.join(e.robots)}]: {e.detail}"
                put("/snamo/coordination", ns, world.m.new("std_msgs/msg/String", data=text))
            if scenario.humans:  # the one crowd, as the robot furthest along recorded it
                steps = [b.replay.steps[p] for b, p in zip(builders, positions, strict=True)]
                humans = max(steps, key=lambda s: s.index).humans
                put("/people", ns, world.people_msg(ns, humans))
                put("/humans", ns, world.humans_msg(ns, humans))

    topics = multi_topics([names[r] for r in mr.ids])
    return ((*topics, PEOPLE_TOPIC, HUMANS_TOPIC) if scenario.humans else topics), emit
