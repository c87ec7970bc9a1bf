"""``stilman``'s select-connect finds the plans of two moves it used to miss (issue 21).

Two worlds trimmed from the generated study worlds (tests/data/stilman/, their
descriptions say which), where ``namo`` (one move) has no plan and a plan of two
moves exists, which select-connect ended without:

- ``covered_after_first_push.yaml``: the box filling the doorway can only go into the
  goal's room, and covers the goal once pushed far enough for the robot to pass. The
  RCH's target cell (right past the box on its path) stays covered too, so no release
  of the box was accepted before it had gone so far that the bin kept it from being
  pushed off the goal. A release now lets the robot reach that cell's free-space
  component, Stilman's target (``TARGET_COMPONENT``).
- ``grasp_blocked.yaml``: the box filling the doorway cannot be grasped: another box
  stands where the robot would push it from. The RCH named the first box, its
  manipulation search found no grasp, and with that box on the avoid list no path was
  left. SC now first moves what keeps the robot from the grasps (``ACCESS_MOVES``).

Each is checked at the planner (in the true world, from the robot's start), with the
mechanism switched off (the old planner: no plan), and by a run that reaches the goal.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import snamo.planners.stilman as stilman
import snamo.planners.stilman.chain as chain
from snamo.importers import load_any
from snamo.planners import make_planner
from snamo.planners.plan import Plan
from snamo.scenario.model import Scenario
from snamo.sim import run_scenario
from snamo.sim.simulator import SimOptions
from worlds import truth_of

DATA = Path(__file__).parent / "data" / "stilman"
BUDGET = 2_000_000  # expansions: no outcome depends on the machine

#: (file, the mechanism that finds the plan, the obstacles the plan moves in order)
CASES = [
    ("covered_after_first_push.yaml", "TARGET_COMPONENT", ["box_1", "box_1"]),
    ("grasp_blocked.yaml", "ACCESS_MOVES", ["box_2", "box_1"]),
]


def plan_of(spec: str, s: Scenario) -> Plan:
    p = make_planner(spec, s, expansion_budget=BUDGET)
    return p.make_plan(truth_of(s), s.robot.start, s.robot.goals[0])


def moved(plan: Plan) -> list[str]:
    out: list[str] = []
    p: Plan | None = plan
    while p is not None and p.obstacle_id is not None:
        out.append(p.obstacle_id)
        p = p.follow_up
    return out


@pytest.mark.parametrize(("name", "switch", "moves"), CASES)
def test_select_connect_finds_the_two_move_plan(name: str, switch: str, moves: list[str]) -> None:
    s = load_any(DATA / name)
    assert not plan_of("namo", s).found  # one move is not enough
    plan = plan_of("stilman", s)
    assert plan.found and not plan.timed_out, plan.reason
    assert moved(plan) == moves, plan.reason


@pytest.mark.parametrize(("name", "switch", "moves"), CASES)
def test_without_the_mechanism_select_connect_ends_without_a_plan(
    name: str, switch: str, moves: list[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    s = load_any(DATA / name)
    monkeypatch.setattr(stilman, switch, False)
    monkeypatch.setattr(chain, "CHAIN_PUSH", False)  # another way in (issue 21's chains)
    plan = plan_of("stilman", s)
    assert not plan.found and not plan.timed_out, plan.reason


@pytest.mark.parametrize(("name", "switch", "moves"), CASES)
def test_stilman_reaches_the_goal(name: str, switch: str, moves: list[str]) -> None:
    s = load_any(DATA / name)
    res = run_scenario(s, "stilman", options=SimOptions(diagnose=False), expansion_budget=BUDGET)
    g = res.report.goals[0]
    assert g.reached, (g.failure, g.failure_class)
    assert g.failed_pushes == 0 and g.pushes >= 2
