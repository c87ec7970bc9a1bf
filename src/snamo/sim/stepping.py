"""Executing one step of a plan in the true world: a rotation in place, a transit
(blocked by what the robot did not know: it learns it by contact), an exact push or
pull (the executor moves the obstacle with the robot), a turn holding the obstacle;
a push that is not exact (a push model's noise, physics) goes to the closed loop of
:mod:`snamo.sim.noisy_push`. Each step is at most one step long (notes, section 3)
and keeps the promises (:func:`snamo.sim.promises.check_push_step` before a held
obstacle moves)."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import shapely

from snamo.geometry import Pose, wrap_angle
from snamo.sim import promises
from snamo.sim.chain_step import chain_push_step
from snamo.sim.held_steps import advance, held_step_done, held_step_failed, push_ended
from snamo.sim.motion import step_towards
from snamo.sim.noisy_push import closed_loop_push_step
from snamo.sim.people_step import push_paused, touches_people
from snamo.sim.safety import learn_by_contact
from snamo.sim.validity import Exec, entering_unobserved

#: The robot's simulation (:class:`snamo.sim.simulator.Simulation`, which imports this
#: module: sim/ imports downward only) and its goal state.
Simulation = Any
GoalState = Any


def execute_step(sim: Simulation, ex: Exec, g: GoalState) -> tuple[str, str | None, list[str]]:
    """Advance the current motion by at most one step. Returns (action, pushed, events)."""
    m = ex.current
    x, y, yaw = sim.pose.x, sim.pose.y, sim.pose.yaw
    if m.op == "rotate":
        diff = wrap_angle(m.yaw - yaw)
        if abs(diff) <= sim.options.rotation_step + 1e-12:
            sim.pose = Pose(x, y, m.yaw)
            advance(ex, g)
        else:
            sim.pose = Pose(x, y, wrap_angle(yaw + math.copysign(sim.options.rotation_step, diff)))
        return "rotate", None, []
    if m.op == "turn":
        return turn_step(sim, ex, g)
    if m.op == "push" and (sim.push_sampler is not None or not sim.executor.exact):
        return closed_loop_push_step(sim, ex, g)  # the closed loop: noise or physics
    nx, ny, finished = step_towards(x, y, m.x, m.y, sim.step_length)
    seg = shapely.linestrings([(x, y), (nx, ny)])
    if m.op == "move":
        hits = sim.truth_index.hits_disc(seg, None)
        if hits:
            return "blocked", None, contact(sim, hits, nx, ny)
        sim.pose = Pose(nx, ny, yaw)
        g.report.transit_length += math.hypot(nx - x, ny - y)
        if finished:
            advance(ex, g)
        return "transit", None, []
    # push (or pull), exact: the obstacle moves with the robot
    oid = m.obstacle
    assert oid is not None
    promises.check_push_step(sim, oid)
    mode = ex.plan.action.mode if ex.plan.action is not None else "push"
    release = finished and m.end_of_component
    if mode == "push" and ex.plan.action is not None and ex.plan.action.chained:
        return chain_push_step(sim, ex, g, oid, (nx, ny), release, finished)
    res = sim.executor.push_step(
        sim.truth, sim.truth_index, oid, x, y, nx, ny, mode == "pull", release
    )
    if res.failed:
        return held_step_failed(sim, ex, g, oid, list(res.blockers))
    true_o = sim.truth.obstacles[oid]
    moved = replace(true_o, polygon=res.apply(true_o.polygon))
    new_known = res.apply(sim.knowledge.obstacles[oid].polygon)
    held_step_done(sim, ex, g, oid, moved, new_known)
    sim.pose = Pose(nx, ny, yaw)
    g.report.push_length += math.hypot(nx - x, ny - y)
    events = list(res.events)
    if release:  # a transfer's pushes end at its last motion
        events += push_ended(sim, ex, promises.END)
    if finished:
        advance(ex, g)
    return mode, oid, events


def entering_unobserved_step(sim: Simulation, ex: Exec) -> str | None:
    """Would the next push step carry its obstacle into a new taboo zone before the
    push's end placement was observed (:func:`~snamo.sim.validity.entering_unobserved`)?"""
    m = ex.current
    x, y = sim.pose.x, sim.pose.y
    dist = math.hypot(m.x - x, m.y - y)
    f = 1.0 if dist <= sim.step_length + 1e-12 else sim.step_length / dist
    return entering_unobserved(sim, ex, x + (m.x - x) * f, y + (m.y - y) * f)


def turn_step(sim: Simulation, ex: Exec, g: GoalState) -> tuple[str, str | None, list[str]]:
    """Turn in place holding the obstacle (a rotation, ``stilman``'s transfers): at most
    one rotation step; the obstacle rotates rigidly about the robot's centre, its
    sweep checked by the planner's rule (:func:`~snamo.world.sweep.swept_rotation`)."""
    m = ex.current
    x, y, yaw = sim.pose.x, sim.pose.y, sim.pose.yaw
    oid = m.obstacle
    assert oid is not None
    promises.check_push_step(sim, oid)
    diff = wrap_angle(m.yaw - yaw)
    finished = abs(diff) <= sim.options.rotation_step + 1e-12
    d = diff if finished else math.copysign(sim.options.rotation_step, diff)
    release = finished and m.end_of_component
    res = sim.executor.turn_step(sim.truth, sim.truth_index, oid, x, y, d, release)
    if res.failed:
        return held_step_failed(sim, ex, g, oid, list(res.blockers))
    true_o = sim.truth.obstacles[oid]
    moved = replace(true_o, polygon=res.apply(true_o.polygon))
    if not sim.executor.exact and (touched := touches_people(sim, x, y, moved.polygon)):
        # physics turned the obstacle off its planned sweep, into a person
        return push_paused(sim, g, touched)
    new_known = res.apply(sim.knowledge.obstacles[oid].polygon)
    held_step_done(sim, ex, g, oid, moved, new_known)
    sim.pose = Pose(x, y, m.yaw if finished else wrap_angle(yaw + d))
    g.report.push_rotation_deg += abs(math.degrees(d))
    events = list(res.events)
    if release:
        events += push_ended(sim, ex, promises.END)
    if finished:
        advance(ex, g)
    return "turn", oid, events


def contact(sim: Simulation, hits: list[str], x: float, y: float) -> list[str]:
    """The robot touched something it did not know: learn its part within reach."""
    where = f"step {sim.step_index}: the plan drives into known"
    return learn_by_contact(sim.knowledge, sim.truth, hits, x, y, sim.radius, where)
