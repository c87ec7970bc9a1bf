"""The bag's topics: names, message types, latching, what each carries; their QoS; the
rosbag2 writer (:func:`write_bag`).

One robot: :data:`TOPICS`. Several robots (:func:`multi_topics`): the world's
topics stay global (``/map`` is then the true occupancy, ``/snamo/world``,
``/snamo/social_costmap``, ``/tf``, and ``/snamo/coordination`` for the
coordination events); every per-robot topic of :data:`TOPICS` moves under the
robot's namespace (``/robot_0/snamo/robot``, ``/robot_0/map`` for its knowledge,
...), and its frame is ``robot_0/base_link``.
"""

from __future__ import annotations

import re
import shutil
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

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
        "/snamo/social_costmap",
        "nav_msgs/msg/OccupancyGrid",
        True,
        "the social occupation cost (snamo.social) of the true static map on the scenario "
        "grid: round(100 x cost), 0 along walls to 100 in the narrowest passages; walls 100",
        "step 0",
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


#: People (issue 22), in a bag of a scenario with people only (after :data:`TOPICS`; global
#: with several robots: one crowd).
PEOPLE_TOPIC = Topic(
    "/people",
    "visualization_msgs/msg/MarkerArray",
    False,
    "the true people: a CYLINDER per person, an ARROW along their motion, their id, and "
    "their personal space as a LINE_STRIP (snamo.people.proxemics)",
    "every step",
)


#: People as the ROS people stack publishes them (issue 22): ``people_msgs/msg/People``,
#: the message of ROS's ``people`` packages (people_velocity_tracker, social_navigation_layers
#: read it), beside :data:`PEOPLE_TOPIC`'s markers; its definition is registered from
#: :data:`PEOPLE_MSGS` (:func:`bag_typestore`). Named ``/humans`` as the scenario's section
#: (``/people`` is the MarkerArray): remap it to ``/people`` for the ROS people stack.
HUMANS_TOPIC = Topic(
    "/humans",
    "people_msgs/msg/People",
    False,
    "the true people as `people_msgs/People`: per person `name` (their id), `position` and "
    "`velocity` (m, m/s, frame `map`), `reliability` 1 (the simulator's truth), and tags "
    "`radius` (m), `activity` (walking, waiting, standing, ...) and `heading` (rad)",
    "every step",
)

#: The ``.msg`` definitions of the ROS people stack's messages (``people_msgs``: Person,
#: People; the same fields in its ROS 1 and ROS 2 versions), not part of ROS 2's standard
#: message set: registered on the bag's typestore, and written into the bag's schemas.
PEOPLE_MSGS: dict[str, str] = {
    "people_msgs/msg/Person": (
        "string name\n"
        "geometry_msgs/Point position\n"
        "geometry_msgs/Point velocity\n"
        "float64 reliability\n"
        "string[] tagnames\n"
        "string[] tags\n"
    ),
    "people_msgs/msg/People": ("std_msgs/Header header\npeople_msgs/Person[] people\n"),
}


def bag_typestore() -> Any:
    """The ROS 2 Humble typestore with :data:`PEOPLE_MSGS` registered (the bag's and the
    live view's message types)."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    types: dict[str, Any] = {}
    for name, text in PEOPLE_MSGS.items():
        types.update(get_types_from_msg(text, name))
    ts.register(types)
    return ts


#: The topics of :data:`TOPICS` that carry one robot's view, pose or plan.
ROBOT_TOPICS: frozenset[str] = frozenset(
    {
        "/map",
        "/snamo/knowledge",
        "/snamo/goals",
        "/snamo/plan",
        "/snamo/plan_path",
        "/snamo/sensors",
        "/snamo/robot",
        "/snamo/events",
    }
)

_TRUTH_MAP = Topic(
    "/map",
    "nav_msgs/msg/OccupancyGrid",
    True,
    "the true world on the scenario grid: walls and obstacles 100, else 0",
    "step 0 and each step that moved an obstacle",
)
_COORDINATION = Topic(
    "/snamo/coordination",
    "std_msgs/msg/String",
    False,
    "one coordination event: `kind [robots]: detail` (conflict, wait, replan, deadlock...)",
    "each event",
)


def robot_namespaces(robot_ids: Sequence[str]) -> dict[str, str]:
    """A valid ROS 2 namespace per robot id: the id with every run of characters outside
    ``[A-Za-z0-9]`` replaced by one ``_`` (``robot`` if nothing is left, ``r`` prefixed
    if it starts with a digit), made unique by a numeric suffix."""
    out: dict[str, str] = {}
    used: set[str] = set()
    for rid in robot_ids:
        name = re.sub(r"[^A-Za-z0-9]+", "_", rid)
        if not re.search(r"[A-Za-z0-9]", name):
            name = "robot"
        if name[0].isdigit():
            name = "r" + name
        base, n = name.rstrip("_"), 1
        while name in used:
            name, n = f"{base}_{n}", n + 1
        used.add(name)
        out[rid] = name
    return out


def robot_frame(namespace: str) -> str:
    """The frame of the robot of ``namespace``: ``<namespace>/base_link``."""
    return f"{namespace}/{FRAME_ROBOT}"


def robot_topic(namespace: str, topic: str) -> str:
    """``topic`` (one of :data:`ROBOT_TOPICS`) under the robot's namespace."""
    return f"/{namespace}{topic}"


def multi_topics(namespaces: Sequence[str]) -> tuple[Topic, ...]:
    """Every topic of a multi-robot bag, in connection order: the global ones, then
    each robot's (:data:`ROBOT_TOPICS` under its namespace), robots in priority order."""
    world: list[Topic] = [_TRUTH_MAP]
    for t in TOPICS:
        if t.name == "/tf":
            world.append(replace(t, content="`map` -> `<robot>/base_link`, every robot"))
        elif t.name not in ROBOT_TOPICS:
            world.append(t)
    world.append(_COORDINATION)
    robots = [
        replace(t, name=robot_topic(ns, t.name))
        for ns in namespaces
        for t in TOPICS
        if t.name in ROBOT_TOPICS
    ]
    return (*world, *robots)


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


def write_bag(
    out: Path,
    topics: Sequence[Topic],
    typestore: Any,
    emit: Callable[[Callable[[str, int, Any], None]], None],
) -> dict[str, int]:
    """Open a rosbag2 writer (MCAP storage) with ``topics``, let ``emit`` write every
    message through ``put(topic, ns, msg)``, and move the one ``.mcap`` file to ``out``."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    counts = {t.name: 0 for t in topics}
    tmp = Path(tempfile.mkdtemp(prefix=".snamo-bag-", dir=out.parent))
    try:
        bag = tmp / "bag"
        with Writer(bag, version=Writer.VERSION_LATEST, storage_plugin=StoragePlugin.MCAP) as w:
            conns = {
                t.name: w.add_connection(
                    t.name, t.msgtype, typestore=typestore, offered_qos_profiles=[_qos(t.latched)]
                )
                for t in topics
            }
            types = {t.name: t.msgtype for t in topics}

            def put(topic: str, ns: int, msg: Any) -> None:
                w.write(conns[topic], ns, typestore.serialize_cdr(msg, types[topic]))
                counts[topic] += 1

            emit(put)
        files = sorted(bag.glob("*.mcap"))
        if len(files) != 1:
            raise RuntimeError(f"rosbags wrote {len(files)} .mcap files in {bag}, expected 1")
        files[0].replace(out)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return counts
