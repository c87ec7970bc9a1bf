"""The bag's topics: names, message types, latching, what each carries; their QoS."""

from __future__ import annotations

from dataclasses import dataclass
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
