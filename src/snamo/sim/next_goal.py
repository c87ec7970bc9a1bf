"""Keep the next goal (issue 19; planner setting ``keep_next_goal``, beyond the paper).

The paper plans one goal at a time, and a push that reaches this goal may leave its
obstacle where the robot's next goal can no longer be reached under the social rules
(gen-r3-o10-8x8-s0-3: the box pushed out of the first doorway would stand where the
robot must stand to push the box of the next doorway). The robot knows its goals in
order, so a careful robot checks before it starts a push (after its first step the
obstacle is moved), with what it knows then: with the obstacle at the plan's end
placement and the robot at this goal, does the next goal still have a plan? If it has
none, while it has one with the obstacle where it is now, the push would strand the
next goal: the placement is refused (``Knowledge.keep_clear``: no obstacle moved by a
plan of this goal may end on it, :func:`snamo.planners.social.keeps_clear`) and the
robot plans again from there (re-plan reason :data:`KEEPS_NEXT_GOAL`), which gives the
next best plan, ending elsewhere. The check is made at the push's start, not when the
plan is made, because the walk there (its identification look) often shows what the
next goal needs (in that world, the second doorway's box).

It never loses the current goal for the next: when the refusals leave no plan, they
are dropped for the rest of the goal and the robot plans again without them
(:data:`NEXT_GOAL_NOT_KEPT`), which gives back the plan first refused. Bounded: at
most :data:`MAX_CHECKS_PER_GOAL` checks and :data:`MAX_REFUSALS_PER_GOAL` refusals
per goal, each check at most two plan calls by a planner of the same settings (its
own caches, so the robot's are untouched) within the same budget each (one that runs
out decides nothing); their time and expansions count as the goal's planning. The
last goal has nothing to keep, and a plan that moves nothing is never checked: the
paper's plans of a run's last goal, or that move nothing, are unchanged. Plans of
several moves (``max_moves`` >= 2) are not checked.
"""

from __future__ import annotations

import time
from typing import Any

from shapely.geometry import Point, Polygon

from snamo.geometry import Pose
from snamo.planners import Planner, make_planner
from snamo.sim.planning import plan_once, prepared
from snamo.sim.validity import Exec, held_rest
from snamo.world.knowledge import Knowledge

#: The robot's simulation (:class:`snamo.sim.simulator.Simulation`, which imports this
#: module: sim/ imports downward only) and its goal state.
Simulation = Any
GoalState = Any

#: Why the robot plans again (``replan_reasons``): a plan's placement was refused, as
#: it would strand the next goal; the refusals left no plan and were dropped.
KEEPS_NEXT_GOAL = "keeps next goal"
NEXT_GOAL_NOT_KEPT = "next goal not kept"
MAX_CHECKS_PER_GOAL = 6
MAX_REFUSALS_PER_GOAL = 3


def _checker(sim: Simulation) -> Planner:
    """The planner the checks plan with: the robot's settings, its own caches."""
    p = getattr(sim, "_next_goal_planner", None)
    if p is None:
        p = make_planner(sim.planner_name, sim.scenario, **sim.planner_overrides)
        sim._next_goal_planner = p
    return p


def _finds(sim: Simulation, g: GoalState, k: Knowledge, start: Pose, goal: Pose) -> bool | None:
    """Does the checker find a plan from ``start`` to ``goal`` in ``k``? None: it ran
    out of budget (undecided). Its time and expansions count as the goal's planning."""
    t0 = time.perf_counter()
    planner = prepared(_checker(sim), k)
    plan = planner.make_plan(k, start, goal)
    sim.timings["planning"] += time.perf_counter() - t0
    g.report.planning_time_s += plan.stats.planning_time_s
    g.report.expansions += plan.stats.expansions
    if plan.found:
        return True
    return None if plan.timed_out else False


def strands_next_goal(
    sim: Simulation, g: GoalState, oid: str, end: Polygon, goal: Pose, nxt: Pose
) -> bool:
    """In what the robot knows, with obstacle ``oid`` at ``end`` and the robot at
    ``goal``: no plan to ``nxt``, while there is one with the obstacle where it is now
    (so the placement, not the world, would take the next goal away)."""
    base = sim.knowledge.copy()
    base.keep_clear = ()
    moved = base.copy()
    moved.move_obstacle(oid, end)
    if _finds(sim, g, moved, goal, nxt) is not False:
        return False
    if base.obstacles[oid].polygon.distance(Point(goal.x, goal.y)) < sim.radius:
        return False  # the robot cannot stand at this goal with the obstacle where it is
    return _finds(sim, g, base, goal, nxt) is True


def _key(oid: str, end: Any) -> tuple[str, int, int, int, int]:
    """A placement, to the centimetre (re-plans of one push give the same key)."""
    x0, y0, x1, y1 = end.bounds
    return (oid, round(x0 * 100), round(y0 * 100), round(x1 * 100), round(y1 * 100))


def _next_goal(sim: Simulation, gi: int, g: GoalState, ex: Exec) -> Pose | None:
    """The next goal, when the check applies to ``ex`` (see the module doc), else None."""
    cfg = getattr(sim.planner, "config", None)
    goals = sim.scenario.robot.goals
    if (
        cfg is None
        or not getattr(cfg, "keep_next_goal", False)
        or g.next_goal_given_up
        or gi + 1 >= len(goals)
        or not ex.plan.found
        or ex.plan.obstacle_id is None
        or ex.plan.follow_up is not None
    ):
        return None
    return goals[gi + 1]


def _strands(sim: Simulation, gi: int, g: GoalState, oid: str, end: Polygon, nxt: Pose) -> bool:
    """:func:`strands_next_goal`, once per placement and state of the knowledge."""
    key, v = _key(oid, end), sim.knowledge.version
    seen = g.next_goal_checked.get(key)
    if seen is not None and seen[0] == v:
        return seen[1]
    if g.next_goal_checks >= MAX_CHECKS_PER_GOAL:
        return False
    g.next_goal_checks += 1
    stranding = strands_next_goal(sim, g, oid, end, sim.scenario.robot.goals[gi], nxt)
    g.next_goal_checked[key] = (v, stranding)
    return stranding


def _refuse(sim: Simulation, g: GoalState, end: Polygon) -> bool:
    """Refuse the placement ``end`` for this goal (False: no refusal left)."""
    if g.next_goal_refused >= MAX_REFUSALS_PER_GOAL:
        return False
    g.next_goal_refused += 1
    sim.knowledge.keep_clear = (*sim.knowledge.keep_clear, end)
    return True


def keep_next_goal(sim: Simulation, gi: int, goal: Pose, g: GoalState, ex: Exec) -> Exec:
    """``ex`` (a plan just made for goal ``gi``), or, when it found no plan only because
    of the placements refused for this goal, the plan made without them: the
    refusals are dropped for the rest of the goal (never lose this goal for the next)."""
    k = sim.knowledge
    if ex.plan.found or not k.keep_clear or ex.plan.timed_out:
        return ex
    k.keep_clear = ()
    g.next_goal_given_up = True
    return plan_once(sim, gi, goal, NEXT_GOAL_NOT_KEPT, g)


def strands_at_push(sim: Simulation, gi: int, g: GoalState, ex: Exec) -> str | None:
    """Before the first step of a plan's push (after it the obstacle is moved): the
    check, with what the robot knows now (the walk there may have shown what the next
    goal needs, gen-r3-o10-8x8-s0-3) and the end placement of the obstacle's outline
    as known now (the plan may have been made with less of it). :data:`KEEPS_NEXT_GOAL`
    (the placement refused: plan again), or None (push)."""
    nxt = _next_goal(sim, gi, g, ex)
    if nxt is None:
        return None
    oid = ex.plan.obstacle_id
    assert oid is not None
    rest = held_rest(sim, ex, sim.knowledge.obstacles[oid].polygon)
    if rest is None:
        return None
    if not _strands(sim, gi, g, oid, rest.end, nxt) or not _refuse(sim, g, rest.end):
        return None
    return KEEPS_NEXT_GOAL
