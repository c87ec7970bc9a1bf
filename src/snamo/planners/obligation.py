"""A box left in a taboo zone is the next plan's first obligation (issue 19, item 5;
beyond the paper).

A push may stop before its end with its obstacle in a taboo zone: an unknown
obstacle met on the rest of the sweep (``push blocked``), a failed step. The
placement promise allows the stop; people do not want the box left there. So,
under social placement, while an obstacle the robot moved (``Knowledge.moved``)
intrudes a zone, every plan first takes it out:

1. the best one-move plan to the goal that moves it (its placement out of every
   zone, as for every plan of the planner), even if a plan leaving it is cheaper;
2. else the cheapest push of it to the first placement out of every zone, ending
   there (the robot re-plans after it, reason ``next move``);
3. else (no push takes it out now: blocked, or not movable any more) the usual
   plan; the obligation stands and is tried again at every later plan.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import shapely

from snamo.grid.search import WindowMin
from snamo.planners.call import Call
from snamo.planners.context import OBST
from snamo.planners.fields import Leg, shared_goal_field
from snamo.planners.plan import Kind, Plan
from snamo.planners.social import TabooLayer
from snamo.planners.transit import attach, attach_offset, straight
from snamo.world.knowledge import PERSONAL_ZONE_PREFIX, KnownObstacle
from snamo.world.sweep import shrunk_vertices

if TYPE_CHECKING:
    from snamo.planners.wu_levihn import WuLevihnPlanner


def stranded(planner: WuLevihnPlanner, call: Call) -> list[KnownObstacle]:
    """Obstacles the robot moved that intrude a taboo zone now and that it may move."""
    if not planner.config.social_placement or not planner.config.allow_moves:
        return []
    k = call.knowledge
    taboo = call.taboo
    if any(z.id.startswith(PERSONAL_ZONE_PREFIX) for z in k.taboo_zones):
        # people's space is no zone a box is left in: they move on
        kept = tuple(z for z in k.taboo_zones if not z.id.startswith(PERSONAL_ZONE_PREFIX))
        taboo = TabooLayer(kept + planner._auto_taboo)
    out = []
    for oid in sorted(k.moved):
        o = k.obstacles.get(oid)
        if o is None or oid in call.exclude or not planner.is_candidate(k, o) or o.cls is None:
            continue
        footprint = shapely.polygons(shrunk_vertices(o.polygon))
        if not bool(taboo.not_in_taboo(np.array([footprint]))[0]):
            out.append(o)
    return out


def first_obligation(planner: WuLevihnPlanner, call: Call) -> Plan | None:
    """The plan taking the first stranded obstacle out of its zone (module doc, cases 1
    and 2), planned in calls of its own; None when there is none or no push takes one
    out now."""
    if not stranded(planner, call):
        return None
    gw = planner.gw
    for o in stranded(planner, call):
        sub = planner._new_call(
            call.knowledge, call.q_r, call.q_goal, call.deadline, stats=call.stats
        )
        sub.start_cell = attach(gw.grid, *sub.q_r.xy, sub.index.segment_clear)
        if sub.start_cell is None:
            return None
        sub.robot_field = gw.search.cost_field(gw.grid.occ, sub.start_cell)
        sub.start_offset = attach_offset(gw.grid, sub.start_cell, *sub.q_r.xy)
        sub.candidate_keys = (OBST + o.id,)  # the shared goal field: without o
        p = planner.make_plan_for_obstacle(sub, o)
        call.timed_out = call.timed_out or sub.timed_out
        if p.found:
            p.reason += f" (first taking {o.id} out of a taboo zone)"
            return p
        removal = _removal(planner, sub, o)
        if removal is not None:
            return removal
    return None


def _removal(planner: WuLevihnPlanner, call: Call, o: KnownObstacle) -> Plan | None:
    """The cheapest push of ``o`` to its first placement out of every taboo zone,
    ending there (``follow_up`` set: the robot re-plans after the push)."""
    cfg, gw = planner.config, planner.gw
    index = call.index
    io = index.obstacle_index(o.id)
    shared = shared_goal_field(gw, call)
    reach = shared.lower if shared is not None else WindowMin(np.zeros(gw.frame.shape))
    shrunk_v = shrunk_vertices(o.polygon)
    best: Plan | None = None
    for act in planner._actions(o, not call.knowledge.push_only(o)):
        q_m = act.q_manip
        if not index.in_bounds(q_m.x, q_m.y, 0.0) or not index.disc_free(q_m.x, q_m.y, io):
            continue
        leg = Leg.of(gw, call, act)
        if leg is None or (best is not None and leg.cost >= best.cost):
            continue
        ux, uy = act.direction
        for st in planner.push_steps(call, io, shrunk_v, act, reach, o.polygon):
            cost = leg.cost + cfg.push_cost * st.dist
            if not st.ok or (best is not None and cost >= best.cost):
                break
            if not st.not_taboo:
                continue
            c1 = leg.materialise(gw, call)
            if c1 is None:
                break
            sx, sy = q_m.x + ux * st.dist, q_m.y + uy * st.dist
            c2 = straight(Kind.PUSH, q_m.xy, (sx, sy), cfg.push_cost, q_m.yaw)
            best = Plan(
                [c1, c2],
                obstacle_id=o.id,
                action=act,
                push_distance=st.dist,
                reason=f"{act.mode} {o.id} {st.dist:.2f} m out of a taboo zone, then re-plan",
                follow_up=Plan(reason="re-plan after taking the obstacle out of a taboo zone"),
            )
            break
    return best if best is not None and math.isfinite(best.cost) else None
