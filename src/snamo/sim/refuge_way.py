"""The way to a refuge (issue 22): the moves the people guard inserts into a plan to give
way (:mod:`snamo.sim.give_way`, :mod:`snamo.sim.back_out`), and that way checked again
at every step against the latest predictions.

A refuge is chosen against the people's predicted spaces of the step it is chosen at.
People then do something else (a walker seen standing walks off, one seen walking stops
or turns), and the way there can lead the robot into where they now go, or be held by
the wait rules (a person's space on the way), the robot then waiting where it stands,
in a walker's way (seed 2 of the people benchmark with 5 people, at 571a11f: held 2 s
on the way to a refuge 0.43-0.75 m inside where a walker would be, who walked into it;
or driving on towards a refuge chosen while that walker stood, into their new way, where
staying was outside it). So, one rule in one place:

- :func:`insert`: the moves to the refuge and back (the same straight pieces reversed)
  go into the plan before its current move; the guard remembers them (``_there``: the
  way there; ``_refuge_moves``: there and back);
- :func:`worth_going_on`: on the way there, going on (to the refuge, then standing
  there) keeps the robot out of every predicted space, or at least as far out as
  staying where it is, and the way is not held;
- :func:`drop`: else the rest of the way there, and as much of the way back, leave the
  plan (the robot goes back from where it is, by the pieces it came); the guard's rules
  then run again from where it stands (wait, or a better refuge).

While on its way there, a move towards the refuge is held only by the people's personal
spaces themselves (:func:`holds_by_space`): the refuge was chosen out of their predicted
spaces, exactly, and the wider margins of the wait rules (``WAIT_MARGIN_M``, the
may-walk disc of someone pausing) would hold it where it is, in the walker's way. The
executor's stop (never touch anyone) holds in any case.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from snamo.sim import give_way


def insert(guard: Any, ex: Any, sim: Any, path: np.ndarray) -> list[Any]:
    """Insert the moves along ``path`` (``(p, 2)``, from the robot) and back into the plan
    of ``ex`` before its current move; returns the moves there."""
    from snamo.sim.motion import Motion

    comp, yaw = ex.current.component, sim.pose.yaw
    there = [Motion("move", float(px), float(py), yaw, comp) for px, py in path[1:]]
    back = [Motion("move", float(px), float(py), yaw, comp) for px, py in path[-2::-1]]
    ex.motions[ex.i : ex.i] = there + back
    guard._there, guard._refuge_moves = there, there + back
    return there


def on_the_way(guard: Any, ex: Any) -> int | None:
    """The index in the way there (``guard._there``) of the current move, or None."""
    for j, m in enumerate(guard._there):
        if ex.current is m:
            return j
    return None


def course(sim: Any, ex: Any, guard: Any, j: int, times: np.ndarray) -> np.ndarray:
    """``(k, 2)``: where the robot is at ``times`` going on from move ``j`` of the way
    there to the refuge, and standing there."""
    rest: Sequence[Any] = guard._there[j:]
    speed = sim.step_length / sim.dt
    rate = float(sim.options.rotation_step) / sim.dt
    p = sim.pose
    return give_way.planned_positions(p.x, p.y, p.yaw, rest, times, speed, rate)


def worth_going_on(
    sim: Any, ex: Any, guard: Any, j: int, smp: give_way.Samples, stay: float, held: bool
) -> bool:
    """Going on to the refuge (from move ``j`` of the way there) keeps the robot
    :data:`~snamo.sim.give_way.SAFE_M` out of the predicted spaces ``smp``, or at least
    as far out as staying (margin ``stay``); never when the way is ``held`` (a wait
    rule keeps the robot from its next move)."""
    if held:
        return False
    ps, ft = guard.space.personal_space_m, guard.space.front_time_s
    way = course(sim, ex, guard, j, smp.times)
    via = give_way.least(give_way.margins(way, sim.radius, smp, ps, ft))
    return via >= give_way.SAFE_M or via >= stay - 1e-9


def drop(guard: Any, ex: Any, j: int, xy: tuple[float, float]) -> None:
    """Leave the refuge (module doc): the current move is move ``j`` of the way there,
    the robot at ``xy``; the rest of the way there, and the moves back to the points not
    reached, go (and a move back to where the robot stands)."""
    n = len(guard._there)
    del ex.motions[ex.i : ex.i + (n - j) + (n - 1 - j)]
    m = ex.motions[ex.i]
    if m.op == "move" and (m.x, m.y) == tuple(xy) and ex.i + 1 < len(ex.motions):
        del ex.motions[ex.i]
    guard._there = []
    left = ex.motions[ex.i :]
    guard._refuge_moves = [m for m in guard._refuge_moves if any(m is x for x in left)]


def holds_by_space(guard: Any, m: Any) -> bool:
    """Is ``m`` a move towards a refuge (held only by personal space itself)?"""
    return any(m is x for x in guard._there)
