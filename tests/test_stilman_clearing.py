"""Select-connect's clearing move (issue 21, :mod:`snamo.planners.stilman.clearing`).

``tests/data/stilman/clearing_move.yaml`` cuts down ``gen-r6-o30-12x12-s0-12.yaml``:
box_1 (push-only) fills the corridor, and pushed east it pushes box_2 ahead, which
jams on the north doorway's east wall. box_2 must first be pushed about 0.4 m south
from the north room, a move that opens nothing; then box_1 pushed east with box_2
ahead opens the way to the goal's room. Select-connect keeps only moves that open a
way, so without the clearing move there is no plan.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import snamo.planners.stilman.clearing as clearing
from snamo.importers import load_any
from snamo.planners import make_planner
from snamo.planners.plan import Plan
from snamo.sim import run_scenario
from snamo.sim.simulator import SimOptions
from worlds import truth_of

WORLD = Path(__file__).parent / "data" / "stilman" / "clearing_move.yaml"
BUDGET = 2_000_000


def _plan() -> Plan:
    s = load_any(WORLD)
    p = make_planner("stilman", s, expansion_budget=BUDGET)
    return p.make_plan(truth_of(s), s.robot.start, s.robot.goals[0])


def test_the_clearing_move_comes_first_then_the_chain_push() -> None:
    plan = _plan()
    assert plan.found, plan.reason
    assert plan.obstacle_id == "box_2"  # the clearing move: it opens nothing by itself
    assert plan.follow_up is not None and plan.follow_up.obstacle_id == "box_1"
    assert "pushing box_2 ahead" in plan.follow_up.reason
    assert 0.3 < plan.push_distance < 0.6


def test_without_the_clearing_move_there_is_no_plan(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(clearing, "CLEARING", False)
    plan = _plan()
    assert not plan.found and not plan.timed_out, plan.reason


def test_the_run_reaches_the_goal_by_the_clearing_move() -> None:
    s = load_any(WORLD)
    res = run_scenario(s, "stilman", options=SimOptions(diagnose=False), expansion_budget=BUDGET)
    g = res.report.goals[0]
    assert g.reached, g.failure
    assert [m.id for m in g.moved][:1] == ["box_2"] and "box_1" in [m.id for m in g.moved]
    assert g.failed_pushes == 0


HELD = Path(__file__).parent / "data" / "study" / "gen-r3-o10-8x8-s0-2.yaml"


def _held_plan() -> Plan:
    s = load_any(HELD)
    p = make_planner("stilman", s, expansion_budget=BUDGET)
    return p.make_plan(truth_of(s), s.robot.start, s.robot.goals[0])


def test_the_held_obstacle_is_nudged_clear_of_a_fixed_corner_first() -> None:
    """gen-r3-o10-8x8-s0-2.yaml#0 from the start, in the true world: box_2, pushed north
    out of its doorway, meets table_1's corner (fixed) 1.05 m in, where about 1.12 m is
    needed. The plan: box_1 out of the east doorway, box_2 nudged east until its push
    north misses table_1 (a move that opens nothing), then box_2 pushed north."""
    plan = _held_plan()
    assert plan.found, plan.reason
    ids, distances = [], []
    p: Plan | None = plan
    while p is not None and p.obstacle_id is not None:
        ids.append(p.obstacle_id)
        distances.append(p.push_distance)
        p = p.follow_up
    assert ids == ["box_1", "box_2", "box_2"]
    assert distances[1] < 0.3 < distances[2]


def test_without_moving_the_held_obstacle_first_there_is_no_plan(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(clearing, "CLEAR_HELD", False)
    plan = _held_plan()
    assert not plan.found and not plan.timed_out, plan.reason
