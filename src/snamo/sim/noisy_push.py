"""One push (or pull) step of the closed loop (issue 23; docs/design.md "Pushes that
can go wrong"), for :class:`~snamo.sim.simulator.Simulation`, whatever moves the
obstacle: the push model (``--push-noise``, the kinematic executor) or the physics
engine (``--executor physics``). One code path: contact correction, the world's
response (the model's drift and turn checked by the one sweep rule, or the engine's
step), slips, what the robot senses of the pushed obstacle, and the drift check.
The simulator calls :func:`closed_loop_push_step` for a push step when it is not exact
(a push sampler, or an executor that is not exact); exact pushes never come here."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import shapely
import shapely.ops

from snamo.geometry import CONTACT_TOL, Pose
from snamo.sim import promises
from snamo.sim.held import HeldMove
from snamo.sim.held_steps import advance, held_step_done, held_step_failed, push_ended
from snamo.sim.people_step import push_paused, touches_people
from snamo.sim.push_noise import edge_offset, lateral
from snamo.sim.steering import Steering, limit_surface_c2, offset_turn
from snamo.sim.validity import Exec

#: The robot's simulation (:class:`snamo.sim.simulator.Simulation`, which imports this
#: module: sim/ imports downward only) and its goal state.
Simulation = Any
GoalState = Any

#: Contact correction (issue 23): the robot re-centres on the pushed edge when the
#: edge's midpoint is more than this off its heading line (metres).
CONTACT_CORRECTION_MIN = 0.005
#: Steering (sim/steering.py) moves the contact when it is more than this off the
#: offset it wants (metres): a millimetre turns a box by about a degree per metre.
STEER_MIN = 0.0005
#: Slips of one obstacle within one goal after which the robot gives it up.
MAX_SLIPS = 3
#: Under physics, a push has lost its contact (a slip) when the obstacle is not within
#: this distance ahead of the robot's disc after a step (metres): more than the slide
#: of a pushed box that runs ahead of the robot (about 2.5 cm at 0.5 m/s).
SLIP_GAP = 0.05


def closed_loop_push_step(
    sim: Simulation, ex: Exec, g: GoalState
) -> tuple[str, str | None, list[str]]:
    """One push (or pull) step of the closed loop (docs/design.md "Pushes that can go
    wrong"): the robot re-centres on the pushed edge as it senses it; the obstacle
    moves as the push model draws it (drift and turn checked by the one sweep rule,
    or it stops following: a slip) or as the physics engine says (a slip: it left the
    contact); the robot learns its new pose through its sensors only, and re-plans
    when it drifted beyond the tolerance."""
    m = ex.current
    oid = m.obstacle
    assert oid is not None
    promises.check_push_step(sim, oid)
    x, y, yaw = sim.pose.x, sim.pose.y, sim.pose.yaw
    hx, hy = math.cos(yaw), math.sin(yaw)
    lx_, ly_ = -hy, hx  # left of the heading
    true_o = sim.truth.obstacles[oid]
    ko = sim.knowledge.obstacles[oid]
    mode = ex.plan.action.mode if ex.plan.action is not None else "push"
    events: list[str] = []
    if ex.push_start is None:  # the push starts: draw its randomness (the push model)
        ex.draw = sim.push_sampler.draw(true_o.cls) if sim.push_sampler is not None else None
        ex.pushed = 0.0
        ex.push_start = ko.polygon
        ex.steer = Steering.start(ko.polygon, x, y, hx, hy) if sim.options.steering else None
        ex.push_c2 = limit_surface_c2(true_o.polygon)  # how the true obstacle turns
    # 1. Contact correction: re-centre on the pushed edge (as the robot knows it), or,
    # steering, move to the offset that turns it back square (sim/steering.py).
    if ex.steer is not None:
        sign = -1.0 if mode == "pull" else 1.0
        off = ex.steer.target_shift(ko.polygon, x, y, hx, hy, sign)
    else:
        off = edge_offset(ko.polygon, x, y, hx, hy)
    least = STEER_MIN if ex.steer is not None else CONTACT_CORRECTION_MIN
    bx, by = x, y  # where this step starts from: steering slides there first
    if off is not None and abs(off) > least:
        c = max(-0.5 * sim.step_length, min(0.5 * sim.step_length, off))
        ex.motions[ex.i] = replace(m, x=m.x + c * lx_, y=m.y + c * ly_)
        m = ex.current
        g.report.drift_corrections += 1
        if ex.steer is not None and mode != "pull":  # the contact moves now, not over the push
            bx, by = x + c * lx_, y + c * ly_
    dist = math.hypot(m.x - bx, m.y - by)
    if dist <= sim.step_length + 1e-12:
        nx, ny, finished = m.x, m.y, True
    else:
        f = sim.step_length / dist
        nx, ny, finished = bx + (m.x - bx) * f, by + (m.y - by) * f, False
    release = finished and m.end_of_component
    fwd = (nx - x) * hx + (ny - y) * hy  # signed: a pull moves backwards
    d = abs(fwd)
    fx, fy = fwd * hx, fwd * hy
    # 2. The world's response: the push model's, or the engine's.
    if ex.draw is not None:
        # a slip: the obstacle leaves the contact; the robot feels the load drop, stops
        if ex.pushed + d > ex.draw.slip_at + 1e-12:
            return slipped(sim, ex, g, oid)
        # a push off the obstacle's centre turns it (sim/steering.py); a pull holds it
        tc = true_o.polygon.centroid
        e = -lateral(tc.x, tc.y, nx, ny, hx, hy)  # contact left of the centroid's line
        turn = offset_turn(e, ex.push_c2) if mode != "pull" else 0.0
        move = _modelled_step(sim, ex, oid, x, y, nx, ny, fx, fy, d, (lx_, ly_), turn)
    else:
        move = sim.executor.push_step(
            sim.truth, sim.truth_index, oid, x, y, nx, ny, mode == "pull", release
        )
        if not move.failed and (touched := touches_people(sim, nx, ny, move.apply(true_o.polygon))):
            # the engine moved the obstacle off its planned sweep, into a person: not taken
            return push_paused(sim, g, touched)
    if move.failed:
        return held_step_failed(sim, ex, g, oid, list(move.blockers))
    after = move.apply(true_o.polygon)
    events += move.events
    # 3. What the robot learns: its sensors register the obstacle's pose when any of
    # it is in the geometric cone (perfect segmentation of a shape it knows), else it
    # assumes the obstacle followed it rigidly.
    pose = Pose(nx, ny, yaw)
    rigid = shapely.transform(ko.polygon, lambda c: c + (fx, fy))
    seen = sim.sensors.cone(sim.scenario.robot.geometric, pose).intersects(after)
    if seen and ko.complete:
        new_known = after
    elif seen:
        new_known = move.apply(ko.polygon)
    else:
        new_known = rigid
    held_step_done(sim, ex, g, oid, replace(true_o, polygon=after), new_known)
    # what the robot expected of this step: when its sensors say otherwise, the plan's
    # validity check re-checks where the rest of the push ends (as for a grown outline)
    ex.expected = rigid
    if ex.steer is not None:
        kc = ko.polygon.centroid  # the contact during the step (the obstacle before it)
        ex.steer.stepped(-lateral(kc.x, kc.y, nx, ny, hx, hy), d)
    sim.pose = pose
    ex.pushed += d
    g.report.push_length += math.hypot(nx - x, ny - y)
    # 4. Under physics, a push (not a held pull) whose obstacle is no longer ahead of
    # the robot lost its contact: a slip, felt as the load dropping.
    if ex.draw is None and mode != "pull" and not release and _contact_lost(sim, after, hx, hy):
        return "slip", None, events + slipped(sim, ex, g, oid)[2]
    # 5. Closed loop: drifted beyond the tolerance from where the plan puts it now?
    assert ex.push_start is not None
    s_fwd = math.copysign(ex.pushed, fwd)
    planned = shapely.transform(ex.push_start, lambda c: c + (s_fwd * hx, s_fwd * hy))
    dev = float(shapely.hausdorff_distance(planned, new_known))
    g.report.max_drift = max(g.report.max_drift, dev)
    if dev > sim.options.drift_tolerance and not finished:
        ex.drifted = True
        events.append(f"drift of {oid}: {dev:.3f} m from its planned pose")
    if release:
        events += push_ended(sim, ex, promises.END)
    if finished:
        advance(ex, g)
    return mode, oid, events


def _modelled_step(
    sim: Simulation,
    ex: Exec,
    oid: str,
    x: float,
    y: float,
    nx: float,
    ny: float,
    fx: float,
    fy: float,
    d: float,
    left: tuple[float, float],
    offset_rate: float,
) -> HeldMove:
    """The push model's response to a step of ``d`` metres (forward (fx, fy)): the
    obstacle follows, drifting sideways and turning about its contact with the robot by
    the push's drawn rates plus the turn of pushing off its centre (``offset_rate``,
    radians per metre, :func:`~snamo.sim.steering.offset_turn`); a drift the one sweep
    rule (or a person) blocks is dropped, first the turn, then the drift, and only a
    blocked exact step fails."""
    true_o = sim.truth.obstacles[oid]
    assert ex.draw is not None
    lat, dth = ex.draw.drift_rate * d, (ex.draw.turn_rate + offset_rate) * d
    cp = shapely.ops.nearest_points(true_o.polygon, shapely.points(x, y))[0]
    pivot = (cp.x, cp.y)
    robot = ((x, y), (nx, ny))
    blockers: list[str] = []
    for lat_c, dth_c in ((lat, dth), (lat, 0.0), (0.0, 0.0)):
        tx, ty = fx + lat_c * left[0], fy + lat_c * left[1]
        move = HeldMove(dtheta=dth_c, cx=pivot[0], cy=pivot[1], dx=tx, dy=ty)
        after = move.apply(true_o.polygon)
        piv = (pivot[0] + tx, pivot[1] + ty)
        blockers = sim.truth_index.drift_blockers(oid, tx, ty, piv, dth_c, after, robot)
        if not blockers and (lat_c or dth_c):  # the exact step was checked before
            blockers = touches_people(sim, nx, ny, after)  # a drift into a person
        if not blockers:
            return move
    return HeldMove(tuple(blockers))


def _contact_lost(sim: Simulation, after: shapely.Polygon, hx: float, hy: float) -> bool:
    """Is the pushed obstacle farther than :data:`SLIP_GAP` ahead of the robot's disc?"""
    x, y, r = sim.pose.x, sim.pose.y, sim.radius
    ahead = shapely.linestrings([(x, y), (x + SLIP_GAP * hx, y + SLIP_GAP * hy)])
    return float(shapely.distance(ahead, after)) > r + CONTACT_TOL


def slipped(sim: Simulation, ex: Exec, g: GoalState, oid: str) -> tuple[str, str | None, list[str]]:
    """The pushed obstacle left the contact (a slip, issue 23): the push ends where it
    is; after :data:`MAX_SLIPS` slips of one obstacle in a goal the robot gives it up
    (blacklisted, as a failed push), else it re-plans (a re-approach, typically)."""
    g.report.push_slips += 1
    n = g.slips[oid] = g.slips.get(oid, 0) + 1
    events = [f"slip: contact with {oid} lost after {ex.pushed:.3f} m"]
    if n >= MAX_SLIPS:
        sim.knowledge.blacklist(oid)
        events.append(f"gave up {oid} after {n} slips")
    if ex.pushing:
        events += push_ended(sim, ex, promises.SLIP)
    else:
        ex.draw, ex.push_start, ex.steer = None, None, None
    return "slip", None, events
