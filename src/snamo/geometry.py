"""Small geometric vocabulary shared by every layer: poses and tolerances.

Conventions (REP-103): metres, right-handed map frame, x east, y north, yaw in
radians counter-clockwise from +x. Scenario files hold yaw in degrees; the
conversion happens once, in :mod:`snamo.scenario`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: Contact tolerance (metres). Two shapes "collide" only when they overlap by
#: more than this: a robot touching a wall, or a box pushed flush along a wall,
#: is not a collision. Used by every exact polygon check (validation, planner,
#: simulator) so that the layers never disagree.
CONTACT_TOL = 1e-3


@dataclass(frozen=True, slots=True)
class Pose:
    """Robot configuration ``q = (x, y, yaw)``; yaw in radians."""

    x: float
    y: float
    yaw: float = 0.0

    @property
    def xy(self) -> tuple[float, float]:
        return (self.x, self.y)

    def distance(self, other: Pose) -> float:
        return math.hypot(self.x - other.x, self.y - other.y)

    def __str__(self) -> str:
        return f"({self.x:.3f}, {self.y:.3f}, {math.degrees(self.yaw):.1f}°)"


def wrap_angle(a: float) -> float:
    """Wrap an angle to (-pi, pi]."""
    a = math.fmod(a + math.pi, 2.0 * math.pi)
    if a <= 0.0:
        a += 2.0 * math.pi
    return a - math.pi
