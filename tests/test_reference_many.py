"""Many-move S-NAMO against an independent reference (tests/reference_many.py).

On small random worlds (:func:`random_worlds.small_world`, everything identified)
where no plan moving one obstacle exists, ``snamo:max_moves=2`` must agree with
the exhaustive two-move reference:

- it never claims a plan the reference says is impossible;
- its plan costs no less than the least-cost plan of at most two moves (its
  cost accounting: every cost it reports is that of a real plan of that space);
- where the reference finds one, it finds one, costing at most
  :data:`REL_TOL` more (+ :data:`ABS_TOL`): its first moves are a selection
  (keyholes, a few placements per action, :mod:`snamo.planners.many_moves`), so
  it may pay more than the optimum, never fail to find a plan here.

The reference is exponential (pure Python, every move of every obstacle tried as
a first move), so the worlds are fixed examples found by a scan of seeds where
it answers within seconds: three with a two-move plan, six without.
"""

from __future__ import annotations

import pytest

from random_worlds import small_world
from reference_many import reference_many
from reference_planner import ref_world_of, reference_plan
from snamo.planners import make_planner
from test_reference_oracle import knowledge_for

COST_TOL = 1e-4
REL_TOL = 0.25
ABS_TOL = 0.1

#: (seed, obstacles, a two-move plan exists)
WORLDS = [
    (11, 4, True),
    (111, 2, True),
    (149, 4, True),
    (2, 3, False),
    (3, 4, False),
    (7, 4, False),
    (21, 2, False),
    (34, 3, False),
    (58, 3, False),
]


@pytest.mark.parametrize(("seed", "n", "possible"), WORLDS)
def test_two_move_plans_against_the_reference(seed: int, n: int, possible: bool) -> None:
    s = small_world(seed, n)
    k = knowledge_for(s, "everything", seed)
    w = ref_world_of(s, k, social=True)
    start, goal = s.robot.start.xy, s.robot.goals[0].xy
    assert not reference_plan(w, start, goal).found  # no one-move plan: two are needed
    ref = reference_many(w, start, goal, 2)
    assert ref.found == possible and (not ref.found or ref.moves == 2)
    plan = make_planner("snamo:max_moves=2", s).make_plan(k, s.robot.start, s.robot.goals[0])
    msg = f"small_world({seed}, {n}): planner {plan} vs reference {ref}"
    assert ref.found or not plan.found, msg
    if plan.found:
        assert plan.follow_up is not None and plan.follow_up.follow_up is None, msg
        assert plan.cost >= ref.least - COST_TOL, msg
    if ref.found:
        assert plan.found, msg
        assert plan.cost <= ref.cost * (1.0 + REL_TOL) + ABS_TOL, msg
