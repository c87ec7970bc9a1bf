"""Many-move plans that push an obstacle again (issue 21, ``move_again``).

``snamo generate 3 10 8x8`` world 13 (the many-moves study, docs/benchmarks.md): the
robot starts in the north room, whose two doors into the south-west room are each
closed by a push-only box, and goal 1 lies just south of the west door. box_1,
pushed south through that door from the north (the only side the robot can reach),
ends on the goal or leaves no way past it; pushed far enough to free the door, it
covers the goal, and only a second push, east from its west side (which the robot
reaches once the door is free), clears it. Every one-move planner misses the goal
(``needs_more_moves``), and so does a many-move planner that moves each obstacle at
most once (Stilman's class LP1: the first obstacle is no longer a candidate, and
box_2's door gives no way past it either). Select-connect (``max_moves`` 0) reaches it:
its nodes' last step, the one-move search, may take an obstacle moved already.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from snamo import load_scenario
from snamo.sim import run_scenario
from snamo.sim.simulator import RunResult, SimOptions

WORLD = Path(__file__).parent / "data" / "study" / "gen-r3-o10-8x8-s0-13.yaml"
#: The study's bound (``SNAMO_EXPANSION_BUDGET=2000000`` in the issue's runs).
STUDY_BUDGET = 2_000_000


def _goal_1(planner: str) -> RunResult:
    res = run_scenario(
        load_scenario(WORLD), planner, options=SimOptions(diagnose=False),
        expansion_budget=STUDY_BUDGET,
    )  # fmt: skip
    assert isinstance(res, RunResult)
    return res


@pytest.mark.parametrize(
    "planner", ["snamo:max_moves=2", "snamo:max_moves=0:select_connect=false", "snamo:max_moves=0"]
)
def test_a_box_pushed_through_a_door_is_pushed_again_off_the_goal(planner: str) -> None:
    res = _goal_1(planner)
    g = res.report.goals[0]
    assert g.reached
    assert [m.id for m in g.moved] == ["box_1"]  # one obstacle ...
    assert g.pushes == 2  # ... moved twice
    assert g.taboo_intrusions == 0  # S-NAMO's rules on both moves
    first = next(p.plan for p in res.trace.plans if p.goal == 0 and p.plan.follow_up)
    then = first.follow_up
    assert then is not None and first.obstacle_id == then.obstacle_id == "box_1"
    assert first.action is not None and then.action is not None
    assert first.action.direction != then.action.direction  # pushed again, another way


def test_each_obstacle_moved_once_misses_that_goal() -> None:
    """The nested search of several moves (``select_connect=false``) with ``move_again``
    off: LP1 within the plan, which misses the goal. (Select-connect, the default of
    ``max_moves`` 0, reaches it: its last step, the one-move search, may push again an
    obstacle SC moved, the parametrised test above.)"""
    g = _goal_1("snamo:max_moves=0:select_connect=false:move_again=false").report.goals[0]
    assert not g.reached and g.pushes == 0


def test_pushing_again_is_deterministic_within_a_process() -> None:
    """The default search (``move_again``) run twice in one process: the same plans,
    from the same search work (tests/test_many_moves_determinism.py has the id() caches'
    own test)."""
    runs = [_goal_1("snamo:max_moves=0") for _ in range(2)]
    work = [[(p.plan.stats.expansions, p.plan.reason) for p in r.trace.plans] for r in runs]
    assert work[0] == work[1]
    assert any(p.plan.follow_up is not None for p in runs[0].trace.plans)  # it planned 2 moves
