"""``stilman`` keeps the plans of several moves it makes (issue 21).

Stilman's select-connect commits to the moves it chose (LP1: an obstacle moved is not
moved again within a plan). The simulator used to plan again from scratch after the
first move of every plan of several: on ``nudge_loop.yaml`` (the generated world
gen-r6-o30-12x12-s0-35, unchanged) select-connect then named box_3 again, whose first
release is a 0.05 m nudge, and the robot nudged it again and again (58 pushes, 77
plans for one goal with 30 million expansions a plan). Now the robot goes on with the
plan's next move while the simulator's validity check passes
(:func:`snamo.sim.planning.go_on`), and a re-plan does not move again what the goal's
earlier plans moved and went on from (``Knowledge.committed``) while a plan without
it exists. The other planners re-plan after each move as before.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import snamo.planners.stilman.chain as chain
from snamo.importers import load_any
from snamo.planners import make_planner
from snamo.sim import run_scenario
from snamo.sim.simulator import SimOptions, Simulation
from snamo.sim.trace import Trace
from test_stilman import multi_shape_world
from worlds import knowledge_of

DATA = Path(__file__).parent / "data" / "stilman"


def pushes_of(trace: Trace, goal: int) -> list[str]:
    """The obstacle of each push of ``goal``, in order (a push: consecutive steps of one
    plan moving the same obstacle)."""
    out: list[str] = []
    prev = None
    for st in trace.steps:
        if st.goal != goal:
            continue
        if st.pushed is not None and (
            prev is None or prev.pushed != st.pushed or prev.plan != st.plan
        ):
            out.append(st.pushed)
        prev = st
    return out


def longest_run(ids: list[str]) -> int:
    best = run = 0
    for i, x in enumerate(ids):
        run = run + 1 if i > 0 and ids[i - 1] == x else 1
        best = max(best, run)
    return best


@pytest.mark.parametrize("chain_push", [False, True])
def test_a_deep_search_does_not_nudge_the_same_box_again_and_again(
    chain_push: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Also with chain pushes (issue 21): the same three pushes, but select-connect's
    first plan is then one through box_2, which the robot knows only in part, and
    re-plans as more of it is seen (32 plans against 19 without chain pushes)."""
    monkeypatch.setattr(chain, "CHAIN_PUSH", chain_push)
    s = load_any(DATA / "nudge_loop.yaml")
    opts = SimOptions(diagnose=False)
    res = Simulation(s, "stilman:expansion_budget=30000000", options=opts).run()
    g = res.report.goals[0]
    pushes = pushes_of(res.trace, 0)
    assert g.reached and g.pushes == len(pushes)
    assert longest_run(pushes) <= 2, pushes  # was box_3 56 times in a row
    plans = 35 if chain_push else 25
    assert g.pushes <= 4 and g.plans <= plans, (g.pushes, g.plans)  # were 58 and 77


def test_the_other_planners_plan_again_after_each_move() -> None:
    """The nested search of several moves re-plans after each move; select-connect
    (``stilman``, and many-move S-NAMO's default, ``max_moves`` 0) goes on with its plan."""
    for spec in ("snamo:max_moves=2", "snamo:max_moves=0:select_connect=false"):
        g = run_scenario(multi_shape_world(), spec).report.goals[0]
        assert g.reached and g.pushes == 2, spec
        assert g.replan_reasons.get("next move", 0) >= 1, spec
    for spec in ("stilman", "snamo:max_moves=0"):
        g = run_scenario(multi_shape_world(), spec).report.goals[0]
        assert g.reached and g.pushes == 2 and g.plans == 1, spec


def test_a_committed_obstacle_is_moved_again_when_no_plan_is_left_without() -> None:
    s = multi_shape_world()  # both the table and the chair must move
    k = knowledge_of(s)
    k.committed = ("table", "chair")
    plan = make_planner("stilman", s).make_plan(k, s.robot.start, s.robot.goals[0])
    assert plan.found and not plan.timed_out
    moved, p = [], plan
    while p is not None:
        moved.append(p.obstacle_id)
        p = p.follow_up
    assert {"table", "chair"} <= set(moved)
