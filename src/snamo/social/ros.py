"""The layer as a ROS 2 nav_msgs/OccupancyGrid (``/snamo/social_costmap``)."""

from __future__ import annotations

from typing import Any

from snamo.social.layer import SocialCostLayer

TOPIC = "/snamo/social_costmap"


def costmap_msg(m: Any, ns: int, layer: SocialCostLayer) -> Any:
    """``m`` is the bag's message factory (``new``, ``stamp``, ``header``, ``pose``)."""
    f = layer.frame
    info = m.new(
        "nav_msgs/msg/MapMetaData",
        map_load_time=m.stamp(ns),
        resolution=float(f.resolution),
        width=f.nx,
        height=f.ny,
        origin=m.pose(f.xmin, f.ymin),
    )
    data = layer.occupancy_values().reshape(-1)
    return m.new("nav_msgs/msg/OccupancyGrid", header=m.header(ns), info=info, data=data)
