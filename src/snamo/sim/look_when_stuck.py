"""The simulator's side of the look when stuck (:mod:`snamo.planners.stuck_look`):
after a plan call that found no plan, a plan that goes and looks at what could open a
way, and the end of an observation component (the look of a plan, or a look when
stuck, which ends its plan: the robot plans again)."""

from __future__ import annotations

import math
import time
from typing import Any

from snamo.geometry import Pose, wrap_angle
from snamo.planners.plan import Plan
from snamo.sim.motion import motion_starts, plan_motions
from snamo.sim.planning import exec_of, prepared
from snamo.sim.validity import Exec, unobserved_placement, unpushable_body

#: The robot's simulation (:class:`snamo.sim.simulator.Simulation`, which imports this
#: module: sim/ imports downward only) and its goal state.
Simulation = Any
GoalState = Any

#: Why a look when stuck is made (:mod:`snamo.planners.stuck_look`), and why the robot
#: plans again at its end (``replan_reasons``).
LOOK_WHEN_STUCK = "look when stuck"
LOOK_DONE = "look done"


def look_failed(sim: Simulation, ex: Exec) -> str | None:
    """At the end of ``c0``: the obstacle must now be identified, else the plan is
    invalid. A look when stuck ends its plan: plan again (:data:`LOOK_DONE`)."""
    ex.looked = False
    if ex.plan.looks_at is not None:
        return LOOK_DONE
    hit = unpushable_body(sim, ex)  # the obstacle, or a body a chain push pushes ahead
    if hit is not None and hit[1] == "not identified":
        oid = hit[0]
        sim.failed_looks.record(oid, sim.pose.x, sim.pose.y, sim.knowledge.obstacles[oid].polygon)
    return (hit[1] if hit is not None else None) or unobserved_placement(sim, ex)


def undecided_may_look(planner: object) -> bool:
    """May a call that ran out of budget without a plan be followed by a look when
    stuck? Only for a planner of several moves per plan (``max_moves`` other than 1:
    many-move S-NAMO, ``stilman``; issue 21): its search grows with every move it
    adds (a three-move search costs about as many two-move searches as there are
    first moves), so on its budget it is undecided rather than beaten, and what it
    has not seen may be the blocker (an obstacle known in part has only its known
    outline's actions). The one-move planners (``namo``, ``snamo``) keep the rule of
    issue 19: no look after a call cut short."""
    cfg = getattr(planner, "config", None)
    return getattr(cfg, "max_moves", 1) != 1 and hasattr(planner, "stuck_look")


def look_when_stuck(
    sim: Simulation, gi: int, goal: Pose, g: GoalState, failed: Plan
) -> Exec | None:
    """After a plan call that found no plan (and did not run out of budget, unless the
    planner plans many moves: :func:`undecided_may_look`): a plan that goes and looks
    at what could open a way (the planner's ``stuck_look``,
    :mod:`snamo.planners.stuck_look`), or None (then the robot gives up). At most
    ``MAX_LOOKS_PER_GOAL`` per goal, once per obstacle, and only a look whose steps
    fit in what is left of the goal's step limit."""
    from snamo.planners.stuck_look import MAX_LOOKS_PER_GOAL

    look = getattr(sim.planner, "stuck_look", None)
    rep = g.report
    if (
        look is None
        or (failed.timed_out and not undecided_may_look(sim.planner))
        or len(g.looked) >= MAX_LOOKS_PER_GOAL
        or rep.plans >= sim.options.max_plans_per_goal
    ):
        return None
    t0 = time.perf_counter()
    prepared(sim.planner, sim.knowledge)
    plan = look(sim.knowledge, sim.pose, goal, g.looked)
    sim.timings["planning"] += time.perf_counter() - t0
    if not plan.found or plan.looks_at is None:
        rep.planning_time_s += plan.stats.planning_time_s
        rep.expansions += plan.stats.expansions
        return None
    g.looked.append(plan.looks_at)
    motions = plan_motions(plan, sim.pose.x, sim.pose.y, sim.pose.yaw)
    starts = motion_starts(motions, sim.pose.x, sim.pose.y, sim.pose.yaw)
    steps = sum(
        math.ceil(math.hypot(m.x - x, m.y - y) / sim.step_length - 1e-9) if m.op == "move"
        else math.ceil(abs(wrap_angle(m.yaw - yaw)) / sim.options.rotation_step - 1e-9)
        for m, (x, y, yaw) in zip(motions, starts, strict=True)
    )  # fmt: skip
    if rep.steps + steps >= sim.options.max_steps_per_goal:
        rep.planning_time_s += plan.stats.planning_time_s
        rep.expansions += plan.stats.expansions
        return None  # the look would not end before the goal's step limit
    return exec_of(sim, plan, gi, LOOK_WHEN_STUCK, g, sim.knowledge)
