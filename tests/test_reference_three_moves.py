"""Three-move S-NAMO against the independent reference (tests/reference_many.py).

As tests/test_reference_many.py at two moves, on small random worlds
(:func:`random_worlds.small_world`, everything identified) where no plan of at
most two moves exists (the reference says so, with each obstacle moved once and
with a move allowed to push an obstacle again), ``snamo:max_moves=3`` must agree
with the exhaustive reference of at most three moves:

- it never claims a plan the reference says is impossible;
- its plan costs no less than the reference's least cost of at most three moves;
- where the reference finds one, it finds one, of three moves (the fewest: none
  of fewer exists), costing at most the tolerance of tests/test_reference_many.py more:
  its first moves are a selection (fewer placements per action in deeper
  searches, :mod:`snamo.planners.many_moves`), so it may pay more than the
  optimum, never fail to find a plan here.

The reference is exponential in the moves (pure Python), so the worlds are fixed
examples found by a scan of seeds 0-400 (obstacle counts 2-5; the reference
given 3 s per call) and of the worlds where ``snamo:max_moves=3`` plans three
moves (seeds 400-1130, the reference given 40 s or more): a three-move plan
with each obstacle moved once (974), one that needs ``move_again`` (841: push o0
off its taboo zone onto the goal, push o2, push o0 again off the goal), and
worlds with candidates and first moves where three moves are not enough either
way; the planner's cost is the optimum's on both. Left out for the reference's
time: small_world(432, 4) without ``move_again`` (4-7 s; the planner pays 14.046
for the optimum's 13.446, within the tolerance), and under ``move_again`` 974 (3
s), 432, 463 and 545 (minutes).
"""

from __future__ import annotations

import pytest

from reference_many import reference_many
from snamo.planners import make_planner
from snamo.planners.plan import Plan
from test_reference_many import agrees_with, small_case

#: (seed, obstacles, move_again, a plan of at most three moves exists)
CASES = [
    (974, 3, False, True),
    (841, 4, False, False),
    (841, 4, True, True),
    (23, 5, False, False),
    (23, 5, True, False),
    (47, 4, False, False),
    (47, 4, True, False),
    (244, 4, False, False),
    (244, 4, True, False),
]


def moves_of(plan: Plan) -> int:
    """The moves of a plan: the plans of its ``follow_up`` chain that move an obstacle
    (a deeper search may end the chain with a transit-only plan)."""
    n, p = 0, plan
    while p is not None:
        n, p = n + (p.obstacle_id is not None), p.follow_up
    return n


@pytest.mark.parametrize(
    ("seed", "n", "again", "possible"),
    [pytest.param(*c, id=f"{c[0]}-{c[1]}-again={c[2]}") for c in CASES],
)
def test_three_move_plans_against_the_reference(
    seed: int, n: int, again: bool, possible: bool
) -> None:
    s, k, w = small_case(seed, n)
    start, goal = s.robot.start.xy, s.robot.goals[0].xy
    ref = reference_many(w, start, goal, 3, again=again)
    # No plan of at most two moves (the fewest-moves answer is three moves or none).
    assert ref.moves in (-1, 3), ref
    assert ref.found == possible, ref
    spec = f"snamo:max_moves=3:move_again={str(again).lower()}"
    plan = make_planner(spec, s).make_plan(k, s.robot.start, s.robot.goals[0])
    msg = f"small_world({seed}, {n}), {spec}: planner {plan} vs reference {ref}"
    if plan.found:
        assert moves_of(plan) == 3, msg
    agrees_with(plan, ref, msg)
