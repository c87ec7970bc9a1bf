"""Property tests of the planner on random small worlds (hypothesis; profiles in conftest)."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from plan_checks import collisions, final_footprint, sees_whole, straight_line
from random_worlds import random_scenario
from snamo.geometry import CONTACT_TOL
from snamo.planners import Kind, make_planner
from worlds import knowledge_of

#: 120 examples under the ``ci`` profile (scaled from it: ``explore`` runs more).
SETTINGS = settings(max_examples=settings.default.max_examples * 6 // 5)
EXHAUSTIVE = {"opening_filter": False, "cost_bound": False, "obstacle_ordering": False}


def _plan(s, name, identified=True, **kw):
    k = knowledge_of(s, identified)
    return make_planner(name, s, **kw).make_plan(k, s.robot.start, s.robot.goals[0]), k


@SETTINGS
@given(seed=st.integers(0, 10**6), identified=st.booleans())
def test_plans_are_collision_free_and_social(seed: int, identified: bool) -> None:
    s = random_scenario(seed)
    nav, _ = _plan(s, "navigation", identified)
    for name in ("namo", "snamo"):
        plan, k = _plan(s, name, identified)
        if not plan.found:
            assert not nav.found
            continue
        assert collisions(k, plan, s.robot.radius) == [], (seed, name, str(plan))
        d = straight_line(s.robot.start.xy, s.robot.goals[0].xy)
        assert plan.cost >= d - 1e-9
        if nav.found:
            assert plan.cost <= nav.cost + 1e-9
        if name == "snamo" and plan.obstacle_id is not None:
            # Touching within the contact tolerance is allowed, nothing more.
            fp = final_footprint(k, plan).buffer(-CONTACT_TOL, join_style="mitre")
            for z in s.world.taboo_zones:
                assert not fp.intersects(z.polygon), (seed, z.id)
            o = k.obstacles[plan.obstacle_id]
            assert o.cls is None or o.cls in s.robot.movable_classes
            if o.cls is None:  # never touched before it is seen whole (promise 1)
                c0 = plan.component(Kind.OBSERVATION)
                assert c0 is not None and plan.components[0] is c0, (seed, str(plan))
                assert sees_whole(o.polygon, *c0.end, c0.end_yaw, s.robot.semantic), seed
        if plan.action is not None and plan.action.mode == "pull":
            o = k.obstacles[plan.obstacle_id]
            assert o.cls is not None and o.cls not in s.robot.push_only_classes, seed


@settings(max_examples=max(1, settings.default.max_examples // 3))
@given(seed=st.integers(0, 10**6))
def test_without_opening_filter_cost_equals_exhaustive(seed: int) -> None:
    """The bounds and the ordering prune exactly (the independent optimum is checked by
    test_reference_oracle; this one checks the pruning against the planner without it)."""
    s = random_scenario(seed)
    for name in ("namo", "snamo"):
        fast, _ = _plan(s, name, opening_filter=False)
        ref, _ = _plan(s, name, **EXHAUSTIVE)
        assert fast.found == ref.found
        if ref.found:
            assert abs(fast.cost - ref.cost) < 1e-6, (seed, name, str(fast), str(ref))
            assert fast.stats.c3_searches <= ref.stats.c3_searches


@settings(max_examples=max(1, settings.default.max_examples // 5))
@given(seed=st.integers(0, 10**6))
def test_a_spent_time_budget_stops_the_search_and_says_so(seed: int) -> None:
    """A budget is honoured: with 1 ns nothing is evaluated (even the grid searches stop
    at the deadline), the best plan so far (none, or a transit plan if one was found in
    time) is returned, flagged and explained. Counts, not durations."""
    s = random_scenario(seed, n_boxes=3)
    nav, _ = _plan(s, "navigation")
    plan, _ = _plan(s, "namo", time_budget_s=1e-9, **EXHAUSTIVE)
    assert plan.stats.obstacles_evaluated == 0 and plan.stats.actions_evaluated == 0
    assert plan.stats.c3_searches == 0
    assert nav.found or not plan.found
    if plan.found:
        assert plan.is_transit_only
    assert plan.timed_out and "time budget" in plan.reason, str(plan)
