"""Sampling the push model (:mod:`snamo.world.push_model`): what one executed push does.

A :class:`PushSampler` belongs to one robot of one run and draws, at the start of
every push (or pull) the simulator executes, a :class:`PushDraw`: the lateral
drift rate (m per m pushed, normal to the motion, positive to its left), the
rotation rate (radians per m pushed, counter-clockwise) and the distance after
which the obstacle leaves the contact (``inf``: it does not). The draws come from
one numpy generator seeded by the run's seed and the robot's id, in the order the
pushes are executed, so a run repeats exactly; with the model at scale 0 the
sampler is never made and pushes are exact (today's behaviour).

Rates drawn once per push make the offset after L metres ``drift * L`` in standard
deviation whatever the step length, and a slip distance drawn once makes the
probability of a slip within L metres ``1 - (1 - slip) ** L`` (an exponential
distance of hazard ``-ln(1 - slip)`` per metre).
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon

from snamo.world.push_model import PushModel, PushNoise

__all__ = ["EXACT", "PushDraw", "PushSampler", "edge_offset", "facing_index", "lateral"]


@dataclass(frozen=True, slots=True)
class PushDraw:
    """One push's randomness: drift and rotation rates, and where it slips."""

    drift_rate: float  # m lateral per m pushed, to the left of the motion
    turn_rate: float  # radians per m pushed, counter-clockwise
    slip_at: float  # metres pushed after which the contact is lost (inf: never)

    @property
    def exact(self) -> bool:
        return self.drift_rate == 0.0 and self.turn_rate == 0.0 and math.isinf(self.slip_at)


EXACT = PushDraw(0.0, 0.0, math.inf)


class PushSampler:
    """The seeded source of every push's :class:`PushDraw` in one robot's run."""

    def __init__(self, model: PushModel, scale: float, seed: int, robot_id: str) -> None:
        self.model = model
        self.scale = float(scale)
        ident = zlib.crc32(robot_id.encode("utf-8"))
        self._rng = np.random.default_rng(np.random.SeedSequence([int(seed), ident, 23]))
        #: Pushes drawn so far (for the report and tests).
        self.draws = 0

    def noise_of(self, cls: str | None) -> PushNoise:
        """The (scaled) model of true class ``cls``."""
        return self.model.for_class(cls)

    def draw(self, cls: str | None) -> PushDraw:
        """The randomness of the next push of an obstacle of (true) class ``cls``.

        Always three numbers from the generator, whatever the class's model, so that
        the draws of later pushes do not depend on which classes came before."""
        n = self.noise_of(cls)
        z_drift, z_turn = self._rng.standard_normal(2)
        u = self._rng.random()
        self.draws += 1
        if n.slip >= 1.0:
            slip_at = 0.0
        elif n.slip <= 0.0:
            slip_at = math.inf
        else:  # P(slip_at > L) = (1 - slip) ** L
            slip_at = math.log1p(-u) / math.log1p(-n.slip) if u > 0.0 else 0.0
        return PushDraw(
            float(n.drift * z_drift), float(math.radians(n.turn_deg) * z_turn), float(slip_at)
        )


# --------------------------------------------------------------------------- geometry


def lateral(px: float, py: float, x: float, y: float, hx: float, hy: float) -> float:
    """How far (metres) the point (px, py) lies to the left of the line through (x, y)
    along the heading (hx, hy): the one measure of offsets across a push."""
    return (px - x) * (-hy) + (py - y) * hx


def facing_index(
    polygon: Polygon, hx: float, hy: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int] | None:
    """``(a, b, nx, ny, j)``: the edges ``a[i]``-``b[i]`` of ``polygon``'s ring, their
    outward normals (not unit) and the index of the edge whose outward normal is most
    opposite to the heading (hx, hy). None: no edge within 60 degrees of facing it (a
    degenerate outline). The one rule of which face a push meets (the push model's
    offset here, the steering's face in sim/steering.py)."""
    v = np.asarray(polygon.exterior.coords, dtype=np.float64)
    if len(v) < 4:
        return None
    a, b = v[:-1], v[1:]
    d = b - a
    length = np.hypot(d[:, 0], d[:, 1])
    ok = length > 1e-9
    if not ok.any():
        return None
    # outward normal of each edge (counter-clockwise ring: (dy, -dx))
    ccw = shapely.is_ccw(polygon.exterior)
    nx_, ny_ = (d[:, 1], -d[:, 0]) if ccw else (-d[:, 1], d[:, 0])
    facing = np.where(ok, -(nx_ * hx + ny_ * hy) / np.maximum(length, 1e-12), -np.inf)
    j = int(np.argmax(facing))
    if facing[j] <= 0.5:  # no edge within 60 degrees of facing the robot
        return None
    return a, b, nx_, ny_, j


def edge_offset(polygon: Polygon, x: float, y: float, hx: float, hy: float) -> float | None:
    """Lateral offset (metres, along the left normal of heading (hx, hy)) of the midpoint
    of ``polygon``'s edge that faces the robot at (x, y) (:func:`facing_index`). None: no
    edge faces it (a degenerate outline)."""
    found = facing_index(polygon, hx, hy)
    if found is None:
        return None
    a, b, _, _, j = found
    mx, my = 0.5 * (a[j] + b[j])
    return float(lateral(mx, my, x, y, hx, hy))
