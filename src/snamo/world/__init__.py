"""World geometry (walls, obstacles, taboo zones) and the robot's knowledge of it."""

from snamo.world.world import Obstacle, TabooZone, Wall, World

__all__ = ["Obstacle", "TabooZone", "Wall", "World"]
