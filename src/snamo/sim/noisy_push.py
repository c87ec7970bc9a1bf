"""One push (or pull) step under the push model (issue 23; docs/design.md "Pushes that
can go wrong"), for :class:`~snamo.sim.simulator.Simulation`: contact correction,
drift and turn checked by the one sweep rule, slips, what the robot senses of the
pushed obstacle, and the closed loop's drift check. The simulator calls
:func:`noisy_push_step` for a push step when its run has a push sampler; exact pushes
never come here."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import shapely
import shapely.ops

from snamo.geometry import Pose
from snamo.sim import promises
from snamo.sim.push_noise import drifted, edge_offset
from snamo.sim.validity import Exec

#: The robot's simulation (:class:`snamo.sim.simulator.Simulation`, which imports this
#: module: sim/ imports downward only) and its goal state.
Simulation = Any
GoalState = Any

#: Contact correction (issue 23): the robot re-centres on the pushed edge when the
#: edge's midpoint is more than this off its heading line (metres).
CONTACT_CORRECTION_MIN = 0.005
#: Slips of one obstacle within one goal after which the robot gives it up.
MAX_SLIPS = 3


def noisy_push_step(sim: Simulation, ex: Exec, g: GoalState) -> tuple[str, str | None, list[str]]:
    """One push (or pull) step under the push model (issue 23, docs/design.md
    "Pushes that can go wrong"): the robot re-centres on the pushed edge as it
    senses it, the obstacle drifts and turns by the push's drawn rates (or stops
    following: a slip), every part checked by the one sweep rule; the robot learns
    the obstacle's new pose through its sensors only."""
    assert sim.push_sampler is not None
    m = ex.current
    oid = m.obstacle
    assert oid is not None
    promises.check_push_step(sim, oid)
    x, y, yaw = sim.pose.x, sim.pose.y, sim.pose.yaw
    hx, hy = math.cos(yaw), math.sin(yaw)
    lx_, ly_ = -hy, hx  # left of the heading
    true_o = sim.truth.obstacles[oid]
    ko = sim.knowledge.obstacles[oid]
    events: list[str] = []
    if ex.draw is None:  # the push starts: draw its randomness
        ex.draw = sim.push_sampler.draw(true_o.cls)
        ex.pushed = 0.0
        ex.push_start = ko.polygon
    # 1. Contact correction: re-centre on the pushed edge (as the robot knows it).
    off = edge_offset(ko.polygon, x, y, hx, hy)
    if off is not None and abs(off) > CONTACT_CORRECTION_MIN:
        c = max(-0.5 * sim.step_length, min(0.5 * sim.step_length, off))
        ex.motions[ex.i] = replace(m, x=m.x + c * lx_, y=m.y + c * ly_)
        m = ex.current
        g.report.drift_corrections += 1
    dist = math.hypot(m.x - x, m.y - y)
    if dist <= sim.step_length + 1e-12:
        nx, ny, finished = m.x, m.y, True
    else:
        f = sim.step_length / dist
        nx, ny, finished = x + (m.x - x) * f, y + (m.y - y) * f, False
    fwd = (nx - x) * hx + (ny - y) * hy  # signed: a pull moves backwards
    d = abs(fwd)
    # 2. A slip: the obstacle leaves the contact; the robot feels the load drop and stops.
    if ex.pushed + d > ex.draw.slip_at + 1e-12:
        return slipped(sim, ex, g, oid)
    # 3. The obstacle follows the robot's forward motion, drifting and turning.
    fx, fy = fwd * hx, fwd * hy
    lat, dth = ex.draw.drift_rate * d, ex.draw.turn_rate * d
    cp = shapely.ops.nearest_points(true_o.polygon, shapely.points(x, y))[0]
    pivot = (cp.x, cp.y)
    robot = ((x, y), (nx, ny))
    candidates = ((lat, dth), (lat, 0.0), (0.0, 0.0))  # blocked: drift stops, then turn
    for lat_c, dth_c in candidates:
        lx, ly = lat_c * lx_, lat_c * ly_
        after = drifted(true_o.polygon, fx, fy, lx, ly, pivot[0], pivot[1], dth_c)
        piv = (pivot[0] + fx + lx, pivot[1] + fy + ly)
        blockers = sim.truth_index.drift_blockers(oid, fx + lx, fy + ly, piv, dth_c, after, robot)
        if not blockers and (lat_c or dth_c):  # the exact step was checked before
            blockers = sim._touches_people(nx, ny, after)  # a drift into a person
        if not blockers:
            break
        if lat_c == 0.0 and dth_c == 0.0:
            return sim._held_step_failed(ex, g, oid, blockers)
    # 4. What the robot learns: its sensors register the obstacle's pose when any of
    # it is in the geometric cone (perfect segmentation of a shape it knows), else it
    # assumes the obstacle followed it rigidly.
    pose = Pose(nx, ny, yaw)
    rigid = shapely.transform(ko.polygon, lambda c: c + (fx, fy))
    seen = sim.sensors.cone(sim.scenario.robot.geometric, pose).intersects(after)
    if seen and ko.complete:
        new_known = after
    elif seen:
        new_known = drifted(ko.polygon, fx, fy, lx, ly, pivot[0], pivot[1], dth_c)
    else:
        new_known = rigid
    sim._held_step_done(ex, g, oid, replace(true_o, polygon=after), new_known)
    # what the robot expected of this step: when its sensors say otherwise, the plan's
    # validity check re-checks where the rest of the push ends (as for a grown outline)
    ex.expected = rigid
    sim.pose = pose
    ex.pushed += d
    g.report.push_length += math.hypot(nx - x, ny - y)
    # 5. Closed loop: drifted beyond the tolerance from where the plan puts it now?
    assert ex.push_start is not None
    s_fwd = math.copysign(ex.pushed, fwd)
    planned = shapely.transform(ex.push_start, lambda c: c + (s_fwd * hx, s_fwd * hy))
    dev = float(shapely.hausdorff_distance(planned, new_known))
    g.report.max_drift = max(g.report.max_drift, dev)
    if dev > sim.options.drift_tolerance and not finished:
        ex.drifted = True
        events.append(f"drift of {oid}: {dev:.3f} m from its planned pose")
    if finished and m.end_of_component:
        events += sim._push_ended(ex, promises.END)
    if finished:
        sim._advance(ex, g)
    mode = ex.plan.action.mode if ex.plan.action is not None else "push"
    return mode, oid, events


def slipped(sim: Simulation, ex: Exec, g: GoalState, oid: str) -> tuple[str, str | None, list[str]]:
    """The pushed obstacle left the contact (a slip, issue 23): the push ends where it
    is; after :data:`MAX_SLIPS` slips of one obstacle in a goal the robot gives it up
    (blacklisted, as a failed push), else it re-plans (a re-approach, typically)."""
    g.report.push_slips += 1
    n = g.slips[oid] = g.slips.get(oid, 0) + 1
    assert ex.draw is not None
    events = [f"slip: contact with {oid} lost after {ex.pushed:.3f} m"]
    if n >= MAX_SLIPS:
        sim.knowledge.blacklist(oid)
        events.append(f"gave up {oid} after {n} slips")
    if ex.pushing:
        events += sim._push_ended(ex, promises.SLIP)
    else:
        ex.draw = None
    return "slip", None, events
