"""Planning that knows pushes can go wrong (``robust=true``, issue 23; Levihn,
Scholz and Stilman 2013 in spirit): what a push model (:mod:`snamo.world.push_model`,
scaled by ``--push-noise``) costs and demands of a push of ``d`` metres.

* **Expected cost.** A push succeeds with probability ``1 - P(fail)``, where
  ``P(fail) = 1 - (1 - slip) ** d`` (the model's slip per metre pushed); when it
  slips, the robot must walk back into contact: the plan pays
  ``P(fail) x recovery`` on top of its cost, where ``recovery`` is a bound of that
  re-approach: half the perimeter of the obstacle's convex hull grown by the robot's
  radius and the manipulation clearance (the walk around the obstacle to the far
  side of it, the longest way to any face), plus the ``push_cost``-weighted
  manipulation clearance it must close again. It is >= 0 and non-decreasing in
  ``d``, so the planner's lower bounds stay lower bounds; and since the slip differs
  per class, the most reliable classes are preferred wherever the rest is equal
  (the paper: "favoring the most reliable manipulation classes when possible").
* **A margin from taboo zones.** After ``d`` metres the obstacle's lateral offset
  has standard deviation ``drift x d`` and its rotation ``turn x d``; a vertex at
  most ``rho`` from the point it turns about (the obstacle's diameter: it turns about
  its contact with the robot) moves by ``rho x turn x d`` for the rotation. The
  expected drift of the footprint is ``sigma(d) = d x sqrt(drift² + (rho turn)²)``
  (independent parts) and the placement check (``not-in-taboo``, the one taboo rule,
  :class:`~snamo.planners.social.TabooLayer`) uses the footprint grown by
  ``k x sigma(d)`` (``robust_k``, 2 by default: about 95 % of the lateral drift).
* An obstacle whose class the robot does not know yet is planned for with the most
  uncertain class of the model (every listed class and ``default``): identifying it
  can only make the plan's margin and cost smaller.

With no push model (``--push-noise 0``, or a scenario without one and no flag) every
term is 0 and ``robust=true`` plans exactly as ``robust=false``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import shapely
from shapely.geometry import Polygon

from snamo.geometry import diameter
from snamo.world.sweep import swept_hulls


class ClassNoise(Protocol):
    """A class's push model as robust planning reads it (``PushNoise``)."""

    drift: float
    turn_deg: float
    slip: float


class NoiseModel(Protocol):
    """A push model per class (``PushModel``)."""

    classes: tuple[tuple[str, ClassNoise], ...]

    def for_class(self, cls: str | None) -> ClassNoise: ...


@dataclass(frozen=True)
class PushRisk:
    """The push model of one obstacle, as the planner uses it (see the module doc)."""

    slip: float  # probability per metre pushed
    drift: float  # lateral drift, m per m pushed (standard deviation)
    turn: float  # rotation, radians per m pushed (standard deviation)
    rho: float  # farthest a vertex can be from the point the obstacle turns about (m)
    recovery: float  # cost of recovering after a slip (metres, weighted)
    k: float  # margin in standard deviations

    @property
    def none(self) -> bool:
        return self.slip <= 0.0 and self.drift <= 0.0 and self.turn <= 0.0

    def p_fail(self, d: np.ndarray | float) -> np.ndarray:
        """Probability that a push of ``d`` metres slips before its end."""
        d = np.maximum(np.asarray(d, dtype=np.float64), 0.0)
        if self.slip <= 0.0:
            return np.zeros_like(d)
        if self.slip >= 1.0:
            return np.where(d > 0.0, 1.0, 0.0)
        return 1.0 - (1.0 - self.slip) ** d

    def expected_extra(self, d: np.ndarray | float) -> np.ndarray:
        """``P(fail) x recovery``: what a push of ``d`` metres costs beyond success."""
        return self.p_fail(d) * self.recovery

    def sigma(self, d: np.ndarray | float) -> np.ndarray:
        """Standard deviation of the footprint's drift after ``d`` metres (m)."""
        d = np.maximum(np.asarray(d, dtype=np.float64), 0.0)
        return d * math.hypot(self.drift, self.rho * self.turn)

    def margin(self, d: np.ndarray | float) -> np.ndarray:
        """How far the footprint after ``d`` metres keeps from taboo zones (m)."""
        return self.k * self.sigma(d)


def worst_class(model: NoiseModel) -> tuple[float, float, float]:
    """(slip, drift, turn_deg), each the largest of the model's classes and default."""
    entries = [n for _, n in model.classes] + [model.for_class(None)]
    return (
        max(e.slip for e in entries),
        max(e.drift for e in entries),
        max(e.turn_deg for e in entries),
    )


def push_risk(
    model: NoiseModel | None,
    cls: str | None,
    polygon: Polygon,
    radius: float,
    clearance: float,
    push_cost: float,
    k: float,
) -> PushRisk | None:
    """The risk of pushing ``polygon`` (class ``cls``, None: not known yet) under
    ``model`` (already scaled; None: exact pushes, no risk)."""
    if model is None:
        return None
    if cls is None:
        slip, drift, turn_deg = worst_class(model)
    else:
        n = model.for_class(cls)
        slip, drift, turn_deg = n.slip, n.drift, n.turn_deg
    hull = polygon.convex_hull
    grown = hull.length + 2.0 * math.pi * (radius + clearance)
    recovery = 0.5 * grown + push_cost * clearance
    rho = diameter(np.asarray(hull.exterior.coords))
    risk = PushRisk(slip, drift, math.radians(turn_deg), rho, recovery, k)
    return None if risk.none else risk


#: The fractions of ``robust_k`` a placement may keep, best first (the margin ladder):
#: a plan keeping a smaller one ranks after every plan keeping a larger one.
RUNGS = (1.0, 0.5, 0.25)

#: What a plan pays per unit of margin it does not keep (``Plan.margin_cost``:
#: ``MARGIN_PENALTY x (1 - kept)``): larger than any plan's cost difference in the
#: worlds snamo plans in, so that the ladder is one search ranked by the margin kept
#: first and by cost then (a cost bound stays a lower bound: the penalty is >= 0).
MARGIN_PENALTY = 1000.0


def margin_kept(
    tree: shapely.STRtree | None,
    shrunk_v: np.ndarray,
    offsets: np.ndarray,
    margins: np.ndarray,
) -> np.ndarray:
    """For pushes of the footprint ``shrunk_v`` (vertices shrunk by the contact
    tolerance) to each of ``offsets`` (``(n, 2)``), whose end placements drift by
    ``margins`` (``(n,)``: ``k x sigma(d)``, metres): the largest of :data:`RUNGS` the
    push keeps, 0.0 when it keeps none (the plain placement rule still decides).

    A push keeps the fraction ``f`` when (1) its end footprint grown by ``f x margin``
    meets no taboo zone, and (2) its *sweep* keeps the drift accumulated along the path
    from every zone the sweep passes by: the convex hull of the footprint where it
    stands and the grown end (the drift grows linearly along the push: the hull holds
    the footprint after ``s`` of the ``d`` metres grown by ``s / d`` of the margin)
    meets no zone that the push's exact sweep does not cross and its start footprint
    does not meet. A zone the exact sweep crosses (a doorway pushed through) is the
    look-ahead's to guard (:func:`~snamo.planners.lookahead.needs_look` with
    ``sweep=True``: the rest of the sweep observed before the obstacle enters it)."""
    n = offsets.shape[0]
    out = np.ones(n, dtype=np.float64)
    if tree is None or n == 0:
        return out
    # Only pushes whose grown sweep's bounding box meets a zone need the exact test.
    ends_v = shrunk_v[None, :, :] + offsets[:, None, :]
    m_full = np.maximum(np.asarray(margins, dtype=np.float64), 0.0) * RUNGS[0]
    lo = np.minimum(shrunk_v.min(axis=0)[None, :], ends_v.min(axis=1) - m_full[:, None])
    hi = np.maximum(shrunk_v.max(axis=0)[None, :], ends_v.max(axis=1) + m_full[:, None])
    bi, _ = tree.query(shapely.box(lo[:, 0], lo[:, 1], hi[:, 0], hi[:, 1]), predicate="intersects")
    near = np.unique(bi)
    if near.size == 0:
        return out
    out[near] = _kept_near(tree, shrunk_v, ends_v[near], offsets[near], margins[near])
    return out


def _kept_near(
    tree: shapely.STRtree,
    shrunk_v: np.ndarray,
    ends_v: np.ndarray,
    offsets: np.ndarray,
    margins: np.ndarray,
) -> np.ndarray:
    """:func:`margin_kept`'s exact test, for pushes with a zone near their sweep."""
    n = offsets.shape[0]
    out = np.zeros(n, dtype=np.float64)
    start = shapely.polygons(shrunk_v)
    at_start = set(tree.query(start, predicate="intersects").tolist())
    ends = shapely.polygons(ends_v)
    sweeps = swept_hulls(shrunk_v, np.zeros_like(offsets), offsets)
    si, sz = tree.query(sweeps, predicate="intersects")
    crossed = set(zip(si.tolist(), sz.tolist(), strict=True))
    todo = np.ones(n, dtype=bool)
    for f in RUNGS:
        m = f * margins
        grown = np.array(ends, dtype=object)
        pos = m > 0.0
        if pos.any():
            grown[pos] = shapely.buffer(ends[pos], m[pos], join_style="mitre", mitre_limit=10.0)
        ok = np.ones(n, dtype=bool)
        ei, _ = tree.query(grown, predicate="intersects")
        ok[ei] = False
        tapered = shapely.convex_hull(shapely.union(np.full(n, start, dtype=object), grown))
        ti, tz = tree.query(tapered, predicate="intersects")
        for i, z in zip(ti.tolist(), tz.tolist(), strict=True):
            if z not in at_start and (i, z) not in crossed:
                ok[i] = False
        hit = ok & todo
        out[hit] = f
        todo &= ~ok
        if not todo.any():
            break
    return out
