"""Giving up a pass that does not get past (issue 22): back out of their space, wait.

The rule for someone standing in the way for good (:mod:`snamo.sim.people_guard`, 3)
may end in passing them as the plain planner would: a plan that gets past their body
with the executor's contact gap. Such a plan can still fail to get past: the plan's
grid path comes a few millimetres nearer their body than the executor's stop allows
(seed 3 of the people benchmark with 2 people: 0.592 m between centres against 0.593),
the person shuffles, or someone else comes. The executor's stop then holds the robot
where it is, inside their personal space, at contact, for good (541 s of that row's
548 s in personal space). So:

- a robot that has not moved (nor turned) for :data:`HELD_S` while inside the personal
  space of someone standing, the executor's stop keeping it from the next step of its
  plan (:meth:`BackOut.held`; not during a push), gives up: it backs
  out to a spot outside everyone's space (:func:`back_out`: the give-way refuge,
  :func:`snamo.sim.give_way.refuge`, with everyone it sees, standing or walking, the
  people it was passing included) and waits there as for anyone standing in its way;
- the people it was passing are not passed again while they stand where they stood
  (:attr:`BackOut.unpassable`; cleared when they walk or move :data:`STOOD_M` away):
  after as long a wait again the rule tries another way round them, and otherwise
  waits on (with ``ask_to_pass``, asking), as when nothing gets past them.

It never pushes through people nor touches them (the executor's stop holds on the way
out too).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from shapely.geometry import LineString, Point

from snamo.people.proxemics import STANDING_SPEED
from snamo.sim import give_way
from snamo.sim.people_step import people_in_the_way
from snamo.sim.people_watch import STOOD_M, STOOD_SPEED
from snamo.sim.people_watch import speed as _speed

#: A way to a refuge keeps this much (m) more than the exact limit from what it knows.
ROUNDING_M = 1e-6
#: A robot held this long (simulated s) inside a standing person's space backs out.
HELD_S = 3.0
#: ... held: it moved less than this (m) and turned less than :data:`STILL_RAD`.
STILL_M = 0.02
STILL_RAD = 0.02


class BackOut:
    """Per robot and run: how long the robot has been held where it is inside someone's
    space, and whom a pass did not get past (module doc)."""

    def __init__(self) -> None:
        self._at: tuple[float, float, float] | None = None
        self._since = 0.0
        #: people a pass did not get past, and where they stood then
        self.unpassable: dict[str, tuple[float, float]] = {}
        #: the moves out of their space (the guard lets them leave it)
        self.moves: list[Any] = []

    def forget(self, seen: list[Any]) -> None:
        """A person who walks, or moved from where a pass failed, may be passed again."""
        for h in seen:
            at = self.unpassable.get(h.id)
            if at is not None and (_speed(h) >= STOOD_SPEED or math.dist(at, h.position) > STOOD_M):
                del self.unpassable[h.id]

    def held(self, sim: Any, ex: Any, seen: list[Any], space: Any, t: float) -> list[Any]:
        """The standing people in whose space the robot has been held for :data:`HELD_S`
        (then counted again from now), else []: held, the executor's stop
        (:func:`~snamo.sim.people_step.people_in_the_way`) keeps it from the next step of
        its plan and it does not move (a wait of the guard's for a walker is not held)."""
        p = sim.pose
        inside = [
            h for h in seen if _speed(h) < STOOD_SPEED and space.intrudes((p.x, p.y), sim.radius, h)
        ]
        at = self._at
        if (
            not inside
            or ex.done
            or not people_in_the_way(sim, ex)
            or at is None
            or math.hypot(p.x - at[0], p.y - at[1]) > STILL_M
            or abs(math.remainder(p.yaw - at[2], 2.0 * math.pi)) > STILL_RAD
        ):
            self._at, self._since = (p.x, p.y, p.yaw), t
            return []
        if t - self._since < HELD_S - 1e-9:
            return []
        self._since = t
        return inside


def _clear(sim: Any, leaving: bool) -> Any:
    """The exact test of a straight piece of the robot's way: clear of the known
    obstacles and walls and of every person's body (``leaving``: or, from a robot at
    contact, coming no nearer them than where it starts, as the executor's stop allows)."""
    from snamo.planners.context import ExactIndex

    # a straight piece of a way cut along the exact limit grazes it in the executor's
    # shorter steps by a rounding (seed 9 of bench_people, 5 people, asking: 0.29899999
    # from a wall against 0.299, a SafetyViolation): the way keeps ROUNDING_M more
    index = ExactIndex(sim.knowledge, sim.radius + ROUNDING_M)
    people = [(h.position, h.radius) for h in sim.knowledge.humans.values()]

    def clear(ax: float, ay: float, bx: float, by: float) -> bool:
        if not index.segment_clear(ax, ay, bx, by):
            return False
        seg = LineString([(ax, ay), (bx, by)]) if (ax, ay) != (bx, by) else Point(ax, ay)
        for c, rad in people:
            d = seg.distance(Point(*c))
            if d <= rad + sim.radius and not (leaving and d >= math.dist((ax, ay), c) - 1e-9):
                return False
        return True

    return clear


def refuge(sim: Any, smp: give_way.Samples, space: Any, stay: float) -> Any:
    """A spot off the people's predicted spaces ``smp`` (:func:`snamo.sim.give_way.refuge`)
    on the planner's grid, the pieces of its way checked exactly (:func:`_clear`); None
    without a grid or a better spot than staying (margin ``stay``)."""
    gw = getattr(sim.planner, "gw", None)
    if gw is None:
        return None
    return give_way.refuge(
        gw.grid.occ, gw.frame, (sim.pose.x, sim.pose.y), sim.radius, smp,
        space.personal_space_m, space.front_time_s, sim.step_length / sim.dt,
        _clear(sim, False), stay,
    )  # fmt: skip


def way_out(sim: Any, smp: give_way.Samples, space: Any) -> np.ndarray | None:
    """The way (``(p, 2)``, from the robot) to the nearest spot, within
    :data:`~snamo.sim.give_way.REFUGE_M` of grid path on the planner's grid, where the
    robot standing is :data:`~snamo.sim.give_way.SAFE_M` out of every predicted space
    ``smp`` over the horizon (the spot, not the way: the way starts inside), its
    straight pieces checked exactly (:func:`_clear`, leaving); None if there is none."""
    gw = getattr(sim.planner, "gw", None)
    if gw is None or not smp.ids:
        return None
    frame, res = gw.frame, float(gw.frame.resolution)
    x, y = sim.pose.x, sim.pose.y
    lim = give_way.REFUGE_M / res
    ix, iy = frame.world_to_cell(x, y)
    w = math.ceil(lim) + 1
    ix0, iy0 = max(0, ix - w), max(0, iy - w)
    ix1, iy1 = min(frame.nx, ix + w + 1), min(frame.ny, iy + w + 1)
    free = gw.grid.occ[iy0:iy1, ix0:ix1] == 0
    start = (iy - iy0, ix - ix0)
    free[start] = True
    dist = give_way.geodesic(free, start, lim)
    rows, cols = np.nonzero(np.isfinite(dist))
    stride = max(1, round(0.1 / res))  # candidates every 10 cm
    keep = ((rows - start[0]) % stride == 0) & ((cols - start[1]) % stride == 0)
    rows, cols = rows[keep], cols[keep]
    if len(rows) == 0:
        return None
    gx = frame.xmin + (cols + ix0 + 0.5) * res
    gy = frame.ymin + (rows + iy0 + 0.5) * res
    spots = np.repeat(np.stack([gx, gy], axis=-1)[:, None, :], len(smp.times), axis=1)
    m = give_way.margins(spots, sim.radius, smp, space.personal_space_m, space.front_time_s)
    ok = np.nonzero(m.min(axis=(0, 2)) >= give_way.SAFE_M)[0]
    clear = _clear(sim, True)
    for j in ok[np.argsort(dist[rows[ok], cols[ok]], kind="stable")][:8]:
        cells = give_way.descend(dist, (int(rows[j]), int(cols[j])))
        pts = np.asarray(
            [(frame.xmin + (c + ix0 + 0.5) * res, frame.ymin + (r + iy0 + 0.5) * res)
             for r, c in cells]
        )  # fmt: skip
        pts[0] = (x, y)
        path = give_way._pulled(pts, clear)
        if path is not None:
            return path
    return None


def back_out(guard: Any, sim: Any, ex: Any, t: float, held: list[Any]) -> list[str] | None:
    """Give up passing ``held`` (module doc): they are no longer passed, and the moves to
    the nearest spot outside everyone's predicted space, and back, are inserted into the
    plan (the guard then waits there, at the border of their space, for them). None: go
    on with the first of those moves; else the events of a wait (no spot found)."""
    ids = {h.id for h in held}
    who = ", ".join(sorted(ids))
    for h in held:
        if h.id in guard.passing:
            guard.back.unpassable[h.id] = h.position
        guard.held_s[h.id] = 0.0  # waited for again from now, outside their space
    guard._pass(sim, guard.passing - ids)
    x, y, r = sim.pose.x, sim.pose.y, sim.radius
    preds = [
        p
        for p in guard._predictions(sim, t)
        if p.speed >= STANDING_SPEED
        or math.dist(p.now, (x, y)) <= give_way.REFUGE_M + p.radius + r + guard._reach(p)
    ]
    path = way_out(sim, give_way.samples(preds, guard.horizon_s), guard.space)
    if path is None:
        events = [f"held in the personal space of {who}: no way out, wait"]
        return guard._waited(sim, None, events, sorted(ids))
    from snamo.sim import refuge_way

    guard.back.moves = refuge_way.insert(guard, ex, sim, path)
    sim.people_events.append(f"held in the personal space of {who}: back out and wait")
    return None
