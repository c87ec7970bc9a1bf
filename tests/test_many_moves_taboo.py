"""Many-move S-NAMO misses goals ``stilman`` reaches because of S-NAMO's taboo rule, not
its budget (issue 21; docs/design.md, "Beyond the paper: plans of several moves").

``gen-r3-o10-8x8-s0-2.yaml#0`` (the study's worlds), from the goal's start in the true
world: box_2 fills door_2's doorway, inside the door's taboo zone. Pushed straight
north it meets table_1 (fixed) 1.055 m in, where it has to go 1.191 m to leave the
zone; every plan (``stilman``'s, and many-move S-NAMO's under NAMO's rules) first nudges
box_2 east, a move whose release is still in the zone, then pushes it north. S-NAMO
releases nothing in a taboo zone, on any move: its select-connect ends without a plan,
well within the budget (decided, not cut short).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from shapely.affinity import translate

from snamo.importers import load_any
from snamo.planners import make_planner
from snamo.planners.plan import Kind, Plan
from worlds import truth_of

WORLD = Path(__file__).parent / "data" / "study" / "gen-r3-o10-8x8-s0-2.yaml"
BUDGET = 2_000_000  # the study's bound: no outcome depends on the machine
MANY = "snamo:max_moves=0"  # many-move S-NAMO (select-connect after the one-move search)


def _plan(spec: str) -> Plan:
    s = load_any(WORLD)
    p = make_planner(spec, s, expansion_budget=BUDGET)
    return p.make_plan(truth_of(s), s.robot.start, s.robot.goals[0])


def _moves(plan: Plan) -> list[tuple[str, np.ndarray]]:
    """Each move of ``plan``: its obstacle and the displacement of its transfer."""
    out: list[tuple[str, np.ndarray]] = []
    p: Plan | None = plan
    while p is not None and p.obstacle_id is not None:
        push = next(c for c in p.components if c.kind == Kind.PUSH)
        out.append((p.obstacle_id, push.points[-1] - push.points[0]))
        p = p.follow_up
    return out


def test_many_move_snamo_has_no_plan_within_its_budget() -> None:
    plan = _plan(MANY)
    assert not plan.found, plan.reason
    assert not plan.timed_out, plan.reason  # decided: more budget would not help
    assert plan.stats.expansions < BUDGET // 4


def test_the_plan_under_namo_rules_releases_box_2_in_its_doorways_zone() -> None:
    plan = _plan(f"{MANY}:social_placement=false")
    assert plan.found and not plan.timed_out, plan.reason
    moves = _moves(plan)
    assert [m[0] for m in moves] == ["box_1", "box_2", "box_2"], plan.reason
    s = load_any(WORLD)
    zone = next(z for z in s.world.taboo_zones if z.id == "door_2").polygon
    nudged = translate(s.world.obstacles["box_2"].polygon, *moves[1][1])
    assert np.hypot(*moves[1][1]) < 0.3  # a nudge, which opens nothing itself
    assert nudged.intersection(zone).area > 0.1  # still in door_2's zone
