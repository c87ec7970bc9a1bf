"""Two-move plans: an extension beyond the paper (``PlannerConfig.max_moves = 2``).

The paper's planner moves one obstacle per plan (class L1, as Wu & Levihn). When
no such plan exists, :func:`two_moves` tries first moves of each candidate and,
from each, a nested one-move make-plan in ``w`` with the first obstacle moved.
The simulator executes the first push, then re-plans (the notes: a new plan
after each push), which finds the second move.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np
import shapely

from snamo.geometry import Pose
from snamo.planners.actions import affordable_actions, ccw_vertices
from snamo.planners.call import Call
from snamo.planners.fields import SHARED_SLACK_CELLS, Leg, shared_goal_field
from snamo.planners.opening import OpeningCheck
from snamo.planners.plan import Kind, Plan
from snamo.planners.transit import straight
from snamo.world.knowledge import KnownObstacle
from snamo.world.sweep import shrunk_vertices

if TYPE_CHECKING:  # the planner core never imports this module: it is plugged in
    from snamo.planners.wu_levihn import WuLevihnPlanner

#: First moves tried per action.
PLACEMENTS = 4


def two_moves(planner: WuLevihnPlanner, call: Call) -> None:
    """Plans moving two obstacles in sequence, when no one-move plan exists.

    Beyond the paper (which moves one obstacle per plan, as Wu & Levihn): for
    each candidate ``o1`` (in list E's order) and action, the placements that
    pass ``not-in-taboo`` and ``check-new-opening`` (here a mandatory
    placement selector, at most :data:`PLACEMENTS` per action) are tried as a
    first move; from each, a nested one-move ``make-plan`` in ``w`` with ``o1``
    moved (``o1`` no longer a candidate) gives the rest. Bounded by the best
    plan so far (``C_est`` with the Euclidean or the field bound) and by the
    call's time budget.
    """
    cfg, r = planner.config, planner.robot.radius
    k, index = call.knowledge, call.index
    shared = shared_goal_field(planner.gw, call)
    if shared is None or call.robot_field is None or call.start_cell is None:
        return
    candidates = [
        o
        for o in k.obstacles.values()
        if planner.is_candidate(k, o) and not (cfg.social_movability and o.cls is None)
    ]
    candidates.sort(key=lambda o: planner._lower_bound(call, o))
    best = Plan(reason="no plan found moving one or two obstacles")
    gx, gy = call.q_goal.x, call.q_goal.y
    frame = planner.gw.frame
    for o1 in candidates:
        io = index.obstacle_index(o1.id)
        verts = ccw_vertices(o1.polygon)
        shrunk_v = shrunk_vertices(o1.polygon)
        opening = OpeningCheck(o1.polygon, index.tree, io, r, call.q_goal.xy)
        allow_pull = not k.push_only(o1)
        for act in affordable_actions(o1, r, cfg.manip_clearance, cfg.push_step, allow_pull):
            if call.out_of_time():
                break
            q_m = act.q_manip
            if not index.in_bounds(q_m.x, q_m.y, 0.0) or not index.disc_free(q_m.x, q_m.y, io):
                continue
            leg = Leg.of(planner.gw, call, act)
            if leg is None:
                continue
            ux, uy = act.direction
            tried = 0
            for st in planner.push_steps(call, io, shrunk_v, act, shared.lower, o1.polygon):
                dist = st.dist
                sx, sy = q_m.x + ux * dist, q_m.y + uy * dist
                so_far = leg.cost + cfg.push_cost * dist
                if not st.ok or so_far + math.hypot(sx - gx, sy - gy) >= best.cost:
                    break
                if cfg.social_placement and not st.not_taboo:
                    continue
                so_far += st.social
                cx, cy = frame.world_to_cell(sx, sy)
                lb = shared.lower[cy, cx] - SHARED_SLACK_CELLS * frame.resolution
                if not math.isfinite(lb) or so_far + lb >= best.cost:
                    continue
                moved = verts + (ux * dist, uy * dist)
                if not opening(shapely.polygons(moved), ux * dist, uy * dist):
                    continue
                tried += 1
                rest = after_first_move(planner, call, o1, moved, Pose(sx, sy, q_m.yaw))
                c1 = None
                if rest is not None and so_far + rest.cost < best.cost:
                    c1 = leg.materialise(planner.gw, call)
                if rest is not None and c1 is not None:
                    c2 = straight(Kind.PUSH, q_m.xy, (sx, sy), cfg.push_cost, q_m.yaw)
                    best = Plan(
                        [c1, c2, *rest.components],
                        obstacle_id=o1.id,
                        action=act,
                        push_distance=dist,
                        reason=f"{act.mode} {o1.id} {dist:.2f} m, then {rest.reason}",
                        follow_up=rest,
                        social_cost=st.social + rest.social_cost,
                    )
                if tried >= PLACEMENTS or call.out_of_time():
                    break
    if best.found:
        call.p_opt = best


def after_first_move(
    planner: WuLevihnPlanner, call: Call, o1: KnownObstacle, moved: np.ndarray, q_sim: Pose
) -> Plan | None:
    """A nested one-move make-plan from ``q_sim`` with ``o1`` at ``moved``."""
    k2 = call.knowledge.copy()
    k2.obstacles[o1.id] = replace(o1, polygon=shapely.polygons(moved))
    nested = planner._new_call(
        k2, q_sim, call.q_goal, call.deadline, call.exclude | {o1.id}, call.stats
    )
    try:
        planner._plan_in(nested)
    finally:
        planner.gw.sync(call.knowledge)  # o1 back where it is in w
        call.timed_out = call.timed_out or nested.timed_out
    return nested.p_opt if nested.p_opt.found else None
