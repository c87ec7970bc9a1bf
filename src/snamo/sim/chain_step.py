"""Executing a chain push (issue 21): one exact push step of a plan whose action names
obstacles the push may push ahead of it (``Action.chained``, ``stilman``'s chain
pushes), by the world's one chain rule (:func:`snamo.world.chain.chain_push`, the
planner's): the held obstacle moves with the robot, the bodies it meets among those
named (true obstacles, movable) move ahead of it; anything else it meets stops the
step (the push fails, as any push that meets something).

Every promise holds on every moved body: before a chained body moves, the movability
promise (:func:`~snamo.sim.promises.check_push_step`: under the social rules,
identified and white-listed); after the step, the safety invariant (its footprint,
shrunk by the contact tolerance, meets no other true entity) and the people promise;
when the push ends, the placement promise (:func:`~snamo.sim.held_steps.push_ended`
checks every body the push moved).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import shapely
from shapely.geometry.base import BaseGeometry

from snamo.geometry import CONTACT_TOL, Pose
from snamo.sim import promises
from snamo.sim.held_steps import advance, held_step_done, held_step_failed, push_ended
from snamo.sim.safety import SafetyViolation
from snamo.sim.validity import Exec
from snamo.world.chain import chain_push, moved_polygon

Simulation = Any
GoalState = Any


def chain_push_step(
    sim: Simulation,
    ex: Exec,
    g: GoalState,
    oid: str,
    to: tuple[float, float],
    release: bool,
    finished: bool,
) -> tuple[str, str | None, list[str]]:
    """One push step of ``oid``, the robot from where it is to ``to``, under the chain
    rule (module doc). Returns (action, pushed, events) as an exact push step."""
    x, y, yaw = sim.pose.x, sim.pose.y, sim.pose.yaw
    nx, ny = to
    dx, dy = nx - x, ny - y
    truth, idx = sim.truth, sim.truth_index
    assert ex.plan.action is not None
    allowed = set(ex.plan.action.chained)
    walls = {"wall:" + w.id: w.polygon for w in truth.walls}

    def polygon_of(name: str) -> BaseGeometry:
        return walls[name] if name in walls else truth.obstacles[name].polygon

    def may_push(name: str) -> bool:
        o = truth.obstacles.get(name)
        return name in allowed and o is not None and o.movable and name in sim.knowledge.obstacles

    res = chain_push(oid, dx, dy, polygon_of, lambda geom: idx.hits_poly(geom, oid), may_push,
                     truth.bounds)  # fmt: skip
    want = math.hypot(dx, dy)
    blockers = list(res.blockers) if res.short_of(want) else []
    blockers += idx.hits_disc(shapely.linestrings([(x, y), (nx, ny)]), oid)
    stuck = [b for b in res.blockers if b in allowed and not may_push(b)]
    if blockers and stuck and len(blockers) == len(res.blockers):
        return _chained_stuck(sim, ex, g, oid, stuck)
    if blockers:
        return held_step_failed(sim, ex, g, oid, blockers)
    for b, _ in res.pushed:
        promises.check_push_step(sim, b)  # never push an unidentified body, even by another
    true_o = truth.obstacles[oid]
    moved = replace(true_o, polygon=shapely.transform(true_o.polygon, lambda c: c + (dx, dy)))
    new_known = shapely.transform(sim.knowledge.obstacles[oid].polygon, lambda c: c + (dx, dy))
    held_step_done(sim, ex, g, oid, moved, new_known)
    events = []
    for b, d in res.pushed:
        true_b = truth.obstacles[b]
        truth.obstacles[b] = replace(true_b, polygon=moved_polygon(true_b.polygon, d, dx, dy))
        sim.knowledge.move_obstacle(b, moved_polygon(sim.knowledge.obstacles[b].polygon, d, dx, dy))
        sim.moved_ever.add(b)
        if b not in g.moved_ids:
            g.moved_ids.append(b)
        if b not in ex.chain_moved:
            ex.chain_moved.append(b)
        events.append(f"{oid} pushes {b} {d:.3f} m")
    idx.rebuild()
    for b, _ in res.pushed:
        check_body(sim, b)
    sim.pose = Pose(nx, ny, yaw)
    g.report.push_length += want
    if release:
        events += push_ended(sim, ex, promises.END)
    if finished:
        advance(ex, g)
    mode = ex.plan.action.mode
    return mode, oid, events


def check_body(sim: Simulation, b: str) -> None:
    """The safety invariant and the people promise on body ``b`` a chain push moved."""
    shrunk = sim.truth.obstacles[b].polygon.buffer(-CONTACT_TOL, join_style="mitre")
    hits = sim.truth_index.hits_poly(shrunk, b)
    if hits:
        raise SafetyViolation(
            f"step {sim.step_index}: obstacle {b}, pushed by a chain push, overlaps "
            f"{', '.join(hits)} (planner {sim.planner_name}, {sim.scenario.name})"
        )
    if sim.crowd is not None:
        humans = sim.crowd.snapshot()
        poly = sim.truth.obstacles[b].polygon
        touched = promises.people_touched(sim.pose.x, sim.pose.y, 0.0, poly, humans)
        touched = [t for t in touched if t.startswith("moved obstacle")]
        if touched:
            raise promises.PromiseViolation(
                f"step {sim.step_index}: {sim.planner_name}: {b} (chain push): "
                f"{'; '.join(touched)} (scenario {sim.scenario.name})"
            )


def _chained_stuck(
    sim: Simulation, ex: Exec, g: GoalState, oid: str, stuck: list[str]
) -> tuple[str, str | None, list[str]]:
    """The held obstacle ``oid`` was pushed against an obstacle the plan meant to push
    ahead of it, and that one does not move: the robot learns it does not (it is
    blacklisted, not ``oid``, which moved freely up to it), and the push fails."""
    for b in stuck:
        sim.knowledge.blacklist(b)
    g.report.failed_pushes += 1
    events = [f"push of {oid} failed: {', '.join(stuck)} does not move"]
    if ex.pushing:
        events += push_ended(sim, ex, promises.FAILED)
    return "failed-push", None, events
