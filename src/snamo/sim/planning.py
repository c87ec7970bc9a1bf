"""The robot's plan calls: a plan from its current pose (in its knowledge or a copy of
it, by its planner or another one), the planner prepared outside the plan's clock, a
goal's "no plan" answer remembered until something new is known
(:class:`~snamo.sim.validity.FailedGoals`); every plan made for the goal counted in its
report, recorded in the trace and made executable (its motions, at most one step long,
up to the first move of a plan of several)."""

from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import Any

from snamo.geometry import Pose
from snamo.planners import Planner
from snamo.planners.plan import Kind, Plan, PlanStats
from snamo.sim.motion import plan_motions
from snamo.sim.trace import PlanRecord
from snamo.sim.validity import TABOO_PLACEMENT, Exec, end_in_taboo, held_rest, invalid_reason
from snamo.world.knowledge import Knowledge

#: Why the robot plans again at the end of a move of a plan of several.
NEXT_MOVE = "next move"
#: How far from the follow-up's start the robot may stand to go on with it (m).
FOLLOW_UP_TOL = 1e-6

#: The robot's simulation (:class:`snamo.sim.simulator.Simulation`, which imports this
#: module: sim/ imports downward only) and its goal state.
Simulation = Any
GoalState = Any


def prepared(planner: Planner, k: Knowledge) -> Planner:
    """``planner``, with what its calls in ``k`` need built outside their clock (the
    social cost layer: ``prepare``, for planners that have it)."""
    prepare = getattr(planner, "prepare", None)
    if prepare is not None:
        prepare(k)
    return planner


def plan_with(sim: Simulation, planner: Planner, k: Knowledge, goal: Pose) -> Plan:
    """A plan of ``planner`` from here in ``k``, timed as planning (not recorded)."""
    t0 = time.perf_counter()
    plan = prepared(planner, k).make_plan(k, sim.pose, goal)
    sim.timings["planning"] += time.perf_counter() - t0
    return plan


def plan_once(
    sim: Simulation,
    goal_index: int,
    goal: Pose,
    why: str,
    g: GoalState,
    knowledge: Knowledge | None = None,
    planner: Planner | None = None,
) -> Exec:
    """Plan from the current pose; ``knowledge``: plan in this copy of the robot's
    knowledge (e.g. with other robots as obstacles); ``planner``: another planner."""
    t0 = time.perf_counter()
    k = sim.knowledge if knowledge is None else knowledge
    failed = sim.failed_goals.known(goal, sim.pose, k) if planner is None else None
    if failed is not None:  # nothing new since this goal's last "no plan": the same answer
        plan = replace(failed, stats=PlanStats())
    else:
        plan = prepared(planner or sim.planner, k).make_plan(k, sim.pose, goal)
        if planner is None:
            sim.failed_goals.record(goal, sim.pose, k, plan)
    sim.timings["planning"] += time.perf_counter() - t0
    return exec_of(sim, plan, goal_index, why, g, k)


def exec_of(
    sim: Simulation, plan: Plan, goal_index: int, why: str, g: GoalState, k: Knowledge
) -> Exec:
    """Record ``plan`` (made from the current pose in ``k``) and make it executable."""
    rep = g.report
    if rep.plans == 0:
        rep.first_plan_time_s = plan.stats.planning_time_s
    else:
        rep.replans += 1
        rep.replan_reasons[why] = rep.replan_reasons.get(why, 0) + 1
    rep.plans += 1
    rep.planning_time_s += plan.stats.planning_time_s
    rep.plans_timed_out += int(plan.timed_out)
    rep.expansions += plan.stats.expansions
    idx = len(sim.trace.plans)
    sim.trace.plans.append(PlanRecord(idx, goal_index, sim.step_index, why, plan))
    return executable(sim, plan, idx, k)


def executable(sim: Simulation, plan: Plan, idx: int, k: Knowledge) -> Exec:
    """``plan`` (trace record ``idx``, from the current pose in ``k``) made executable:
    its motions, up to the end of its first move when it has a follow-up."""
    expected = None
    if plan.obstacle_id is not None:
        expected = k.obstacles[plan.obstacle_id].polygon
    motions = plan_motions(plan, sim.pose.x, sim.pose.y, sim.pose.yaw) if plan.found else []
    if plan.follow_up is not None:  # a plan of several moves: re-plan after the first
        first_end = next(
            i for i, m in enumerate(motions) if m.component == Kind.PUSH and m.end_of_component
        )
        motions = motions[: first_end + 1]
    ex = Exec(idx, plan, motions, expected=expected)
    if expected is not None:
        held = held_rest(sim, ex, expected)  # the plan's end placement, exact pushes
        ex.planned_end = held.end if held is not None else None
    return ex


def go_on(sim: Simulation, ex: Exec) -> tuple[Exec, str | None]:
    """At the end of ``ex``'s motions, short of the goal: the plan's next move, or why
    the robot plans again (``ex`` then returned as it is).

    A plan of several moves is executed one move at a time. A planner that keeps its
    plans (``keeps_follow_up``: ``stilman``, whose select-connect commits to the moves
    it chose, Stilman's LP1) goes on with the follow-up while it is still valid in
    what the robot knows now: the robot stands where the plan's first move ended it
    and the simulator's validity check (:func:`~snamo.sim.validity.invalid_reason`,
    on the next move, checked again move by move) passes; the trace's steps keep the
    plan's record, and no new plan is counted. The obstacle just moved is committed
    (``Knowledge.committed``, for the rest of the goal): the planner does not move it
    again in a later plan while it finds one without (Stilman's LP1 across re-plans).
    Otherwise (the other planners, the paper's notes: a new plan after each push) it
    plans again: ``next move``."""
    rest = ex.plan.follow_up
    if rest is None:
        return ex, "plan ended short of the goal"
    if not getattr(sim.planner, "keeps_follow_up", False) or not rest.found:
        return ex, NEXT_MOVE
    k, oid = sim.knowledge, ex.plan.obstacle_id
    if oid is not None and oid not in k.committed:  # moved as the plan's first move
        k.committed = (*k.committed, oid)
    sx, sy = rest.components[0].start
    if math.hypot(sim.pose.x - sx, sim.pose.y - sy) > FOLLOW_UP_TOL:
        return ex, NEXT_MOVE  # the first move did not end where the plan goes on from
    nxt = executable(sim, rest, ex.record, k)
    why = invalid_reason(sim, nxt, set())
    if why is None and nxt.plan.obstacle_id is not None:
        o = sim.knowledge.obstacles.get(nxt.plan.obstacle_id)
        why = TABOO_PLACEMENT if o is not None and end_in_taboo(sim, nxt, o) else None
    return (ex, why) if why is not None else (nxt, None)
