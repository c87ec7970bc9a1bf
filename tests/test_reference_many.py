"""Many-move S-NAMO against an independent reference (tests/reference_many.py).

On small random worlds (:func:`random_worlds.small_world`, everything identified)
where no plan moving one obstacle exists, ``snamo:max_moves=2`` must agree with
the exhaustive two-move reference, with each obstacle moved at most once
(``move_again=false``) and with a later move allowed to push an obstacle again
(``move_again``, the default; the reference's ``again``):

- it never claims a plan the reference says is impossible;
- its plan costs no less than the least-cost plan of at most two moves (its
  cost accounting: every cost it reports is that of a real plan of that space);
- where the reference finds one, it finds one, costing at most
  :data:`REL_TOL` more (+ :data:`ABS_TOL`): its first moves are a selection
  (keyholes, a few placements per action, :mod:`snamo.planners.many_moves`), so
  it may pay more than the optimum, never fail to find a plan here.

The reference is exponential (pure Python, every move of every obstacle tried as
a first move), so the worlds are fixed examples found by a scan of seeds where
it answers within seconds: three with a two-move plan either way, one with a
two-move plan only when the second move pushes the first move's obstacle again,
six without.
"""

from __future__ import annotations

import pytest

from random_worlds import small_world
from reference_many import ManyPlan, reference_many
from reference_planner import RefWorld, ref_world_of, reference_plan
from snamo.planners import make_planner
from snamo.planners.plan import Plan
from snamo.scenario.model import Scenario
from snamo.world.knowledge import Knowledge
from test_reference_oracle import knowledge_for

COST_TOL = 1e-4
REL_TOL = 0.25
ABS_TOL = 0.1

#: (seed, obstacles, a two-move plan exists with each obstacle moved once, one exists
#: when a move may push an obstacle an earlier one moved)
WORLDS = [
    (11, 4, True, True),
    (111, 2, True, True),
    (149, 4, True, True),
    (2, 2, False, True),
    (2, 3, False, False),
    (3, 4, False, False),
    (7, 4, False, False),
    (21, 2, False, False),
    (34, 3, False, False),
    (58, 3, False, False),
]
CASES = [
    pytest.param(seed, n, again, (twice if again else once), id=f"{seed}-{n}-again={again}")
    for seed, n, once, twice in WORLDS
    for again in (False, True)
]


def small_case(seed: int, n: int) -> tuple[Scenario, Knowledge, RefWorld]:
    """``small_world(seed, n)``, the robot knowing everything, and the reference's world
    of it (S-NAMO's rules)."""
    s = small_world(seed, n)
    k = knowledge_for(s, "everything", seed)
    return s, k, ref_world_of(s, k, social=True)


@pytest.mark.parametrize(("seed", "n", "again", "possible"), CASES)
def test_two_move_plans_against_the_reference(
    seed: int, n: int, again: bool, possible: bool
) -> None:
    s, k, w = small_case(seed, n)
    start, goal = s.robot.start.xy, s.robot.goals[0].xy
    assert not reference_plan(w, start, goal).found  # no one-move plan: two are needed
    ref = reference_many(w, start, goal, 2, again=again)
    assert ref.found == possible and (not ref.found or ref.moves == 2)
    spec = f"snamo:max_moves=2:move_again={str(again).lower()}"
    plan = make_planner(spec, s).make_plan(k, s.robot.start, s.robot.goals[0])
    msg = f"small_world({seed}, {n}): planner {plan} vs reference {ref}"
    if plan.found:
        assert plan.follow_up is not None and plan.follow_up.follow_up is None, msg
    agrees_with(plan, ref, msg)


def agrees_with(plan: Plan, ref: ManyPlan, msg: str) -> None:
    """The planner's answer against the reference's (this module's doc; also the
    three-move test's): no plan where the reference has none, a cost no less than the
    reference's least, and a plan wherever it has one, within the tolerance."""
    assert ref.found or not plan.found, msg
    if plan.found:
        assert plan.cost >= ref.least - COST_TOL, msg
    if ref.found:
        assert plan.found, msg
        assert plan.cost <= ref.cost * (1.0 + REL_TOL) + ABS_TOL, msg


@pytest.mark.parametrize(
    "opening_filter",
    [
        pytest.param(
            True,
            marks=pytest.mark.xfail(
                strict=True,
                reason="the last move is the one-move planner's, whose check-new-opening "
                "filter (on by default; the reference has none) drops pull o0 0.8 m",
            ),
        ),
        False,
    ],
)
def test_a_two_move_plan_the_opening_filter_drops(opening_filter: bool) -> None:
    """small_world(661, 5), a finding of the three-move scan: the reference's cheapest
    two-move plan (pull o4 0.3 m, then pull o0 0.8 m, cost 11.822) has a second move
    after which check-new-opening sees no new opening, so ``snamo:max_moves=2`` finds
    no plan with the filter on; with it off it finds exactly this plan. (At
    ``max_moves=3`` the deeper search finds it as o4, o0, then a transit leg.)"""
    seed, n = 661, 5
    s, k, w = small_case(seed, n)
    ref = reference_many(w, s.robot.start.xy, s.robot.goals[0].xy, 2, again=False)
    assert ref.moves == 2, ref
    spec = f"snamo:max_moves=2:move_again=false:opening_filter={str(opening_filter).lower()}"
    plan = make_planner(spec, s).make_plan(k, s.robot.start, s.robot.goals[0])
    msg = f"small_world({seed}, {n}), {spec}: planner {plan} vs reference {ref}"
    assert plan.found, msg
    assert ref.least - COST_TOL <= plan.cost <= ref.cost * (1.0 + REL_TOL) + ABS_TOL, msg
