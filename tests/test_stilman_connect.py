"""``stilman``'s connect step holds Wu & Levihn's one-move search (issue 21).

Stilman's select-connect follows the RCH: it moves the first obstacle on the
cheapest path that may cross obstacles, and its manipulation search looks for a
release near that path. Where a single move of another obstacle, or another
move of that one, opens the way, it could miss what ``namo`` finds; on the
generated study worlds it lost seven goals ``namo`` reached. The connect step now
tries the paper's one-move search first (``snamo.planners.stilman._one_move``):

- a planner-level property on random small worlds: whenever ``namo`` has a plan
  from a state of knowledge, ``stilman`` has one too (of at most its cost when it
  is that one move: it is the same search at the root);
- the seven goals of the study's worlds (benchmarks/bench_many_moves.py) that
  ``stilman`` lost are reached, each run up to that goal.
"""

from __future__ import annotations

from dataclasses import replace

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from random_worlds import small_world
from snamo.planners import make_planner
from snamo.sim import run_scenario
from snamo.sim.simulator import SimOptions
from snamo.worldgen.generator import build_world
from test_reference_oracle import knowledge_for

#: (rooms, obstacles, size, world index, goal index): goals ``namo`` reached and
#: ``stilman`` lost on the study's worlds (docs/benchmarks.md, "Plans of many moves").
LOST = [
    (8, 50, (15.0, 15.0), 12, 1),
    (4, 20, (10.0, 10.0), 14, 0),
    (4, 20, (10.0, 10.0), 19, 0),
    (8, 50, (15.0, 15.0), 21, 1),  # goal 0 too: the run passes it first
    (3, 10, (8.0, 8.0), 23, 0),
    (8, 50, (15.0, 15.0), 23, 0),
]


@settings(max_examples=max(1, settings.default.max_examples // 2), deadline=None)
@given(
    seed=st.integers(0, 2**20),
    n=st.integers(1, 6),
    knows=st.sampled_from(("everything", "unidentified", "mixed")),
)
@example(seed=4111, n=3, knows="everything")  # a transit exists: SC takes it, dearer
def test_stilman_finds_a_plan_wherever_namo_does(seed: int, n: int, knows: str) -> None:
    s = small_world(seed, n)
    k = knowledge_for(s, knows, seed)
    q, goal = s.robot.start, s.robot.goals[0]
    namo = make_planner("namo", s).make_plan(k.copy(), q, goal)
    stil = make_planner("stilman", s).make_plan(k.copy(), q, goal)
    why = (seed, n, knows, str(namo), str(stil))
    if namo.found and not namo.timed_out:
        assert stil.found, why
        if stil.obstacle_id is not None and namo.obstacle_id is not None:
            # no transit (SC's first answer, whatever its cost): the connect step's
            # first candidate is NAMO's own search, so no dearer plan
            assert stil.cost <= namo.cost + 1e-6, why


@pytest.mark.parametrize(("rooms", "n", "size", "index", "goal"), LOST)
def test_stilman_reaches_the_goals_it_lost(
    rooms: int, n: int, size: tuple[float, float], index: int, goal: int
) -> None:
    s = build_world(rooms, n, size, 0, index).scenario
    s = replace(s, robots=(replace(s.robot, goals=s.robot.goals[: goal + 1]),))
    g = run_scenario(s, "stilman", options=SimOptions(diagnose=False)).report.goals[goal]
    assert g.reached, (s.name, g.failure, g.failure_class)
