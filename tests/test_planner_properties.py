"""Property tests of the planner on random small worlds (hypothesis)."""

from __future__ import annotations

import time

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from plan_checks import collisions, final_footprint, straight_line
from random_worlds import random_scenario
from snamo.geometry import CONTACT_TOL
from snamo.planners import make_planner
from worlds import knowledge_of

SETTINGS = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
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


@SETTINGS
@given(seed=st.integers(0, 10**6))
def test_without_opening_filter_cost_equals_exhaustive(seed: int) -> None:
    s = random_scenario(seed)
    for name in ("namo", "snamo"):
        fast, _ = _plan(s, name, opening_filter=False)
        ref, _ = _plan(s, name, **EXHAUSTIVE)
        assert fast.found == ref.found
        if ref.found:
            assert abs(fast.cost - ref.cost) < 1e-6, (seed, name, str(fast), str(ref))
            assert fast.stats.c3_searches <= ref.stats.c3_searches


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 10**6))
def test_plan_returns_within_its_time_budget(seed: int) -> None:
    s = random_scenario(seed, n_boxes=3)
    budget = 0.02
    t0 = time.perf_counter()
    plan, _ = _plan(s, "namo", time_budget_s=budget, **EXHAUSTIVE)
    elapsed = time.perf_counter() - t0
    assert elapsed < budget + 0.25
    assert plan.stats.planning_time_s < budget + 0.25
