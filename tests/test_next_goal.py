"""Keep the next goal (issue 19; :mod:`snamo.sim.next_goal`): before a push starts, a
placement that would strand the robot's next goal, in what it knows, is refused and the
robot plans again; never at the cost of the current goal."""

from __future__ import annotations

from pathlib import Path

import pytest
import shapely
import shapely.affinity
from shapely.geometry import Point, box

from snamo import load_scenario
from snamo.planners import make_planner
from snamo.planners.social import keeps_clear
from snamo.sim import next_goal as ng
from snamo.sim import run_scenario
from snamo.sim.simulator import RunResult, SimOptions
from snamo.world.knowledge import Knowledge

STUDY = Path(__file__).parent / "data" / "study"
#: The study's world gen-r3-o10-8x8-s0-3: box_2 fills the doorway between the start room
#: and the first goal's room, box_1 the doorway from there to the second goal's room;
#: box_1 is push-only and can only be pushed north, from where box_2 stands once
#: pushed the shortest way out of its doorway's zone (1.15 m east).
TWO_DOORS = STUDY / "gen-r3-o10-8x8-s0-3.yaml"
NO_DIAG = SimOptions(diagnose=False)
#: The doorway box_1 blocks: where the robot stands to push it north.
BOX_1_PUSH_POSE = Point(6.05, 4.69)


def _box_2_end(res: RunResult) -> shapely.Geometry:
    return res.truth.obstacles["box_2"].polygon


def test_the_robot_does_not_push_the_first_box_where_it_blocks_the_second() -> None:
    """The check before the push, with box_1 seen on the way: box_2's 1.15 m push is
    refused (it would stand where the robot must stand to push box_1), the robot plans
    again and pushes box_2 further, and both goals are reached with no box in a zone."""
    res = run_scenario(load_scenario(TWO_DOORS), "snamo", options=NO_DIAG)
    g1, g2 = res.report.goals
    assert g1.reached and g2.reached
    assert g1.replan_reasons.get(ng.KEEPS_NEXT_GOAL, 0) >= 1
    assert ng.NEXT_GOAL_NOT_KEPT not in g1.replan_reasons
    assert all(g.taboo_intrusions == 0 for g in res.report.goals)
    assert [m.id for m in g1.moved] == ["box_2"] and g1.moved[0].displacement > 1.5
    assert "box_1" in [m.id for m in g2.moved]


def test_with_the_setting_off_the_first_push_strands_the_second_goal() -> None:
    """``keep_next_goal=false`` (and NAMO's default): the shortest push out of the
    zone, 1.15 m, after which box_2 stands within a robot radius of box_1's push pose
    and the second goal has no plan."""
    res = run_scenario(load_scenario(TWO_DOORS), "snamo:keep_next_goal=false", options=NO_DIAG)
    g1, g2 = res.report.goals
    assert g1.reached and not g2.reached and g2.failure == "no plan found"
    assert ng.KEEPS_NEXT_GOAL not in g1.replan_reasons
    assert g1.moved[0].displacement == pytest.approx(1.15, abs=0.01)
    assert _box_2_end(res).distance(BOX_1_PUSH_POSE) < 0.3


def test_refusals_that_leave_no_plan_are_dropped(monkeypatch: pytest.MonkeyPatch) -> None:
    """Never lose the current goal for the next: with every placement judged stranding,
    the refusals leave no plan, they are dropped (``next goal not kept``) and the first
    goal is still reached by the plan first refused; at most MAX_REFUSALS_PER_GOAL."""
    monkeypatch.setattr(ng, "strands_next_goal", lambda *a: True)
    res = run_scenario(load_scenario(TWO_DOORS), "snamo", options=NO_DIAG)
    g1 = res.report.goals[0]
    assert g1.reached
    assert 1 <= g1.replan_reasons.get(ng.KEEPS_NEXT_GOAL, 0) <= ng.MAX_REFUSALS_PER_GOAL
    assert g1.replan_reasons.get(ng.NEXT_GOAL_NOT_KEPT, 0) == 1
    assert res.knowledge.keep_clear == ()


def test_a_refused_placement_is_kept_clear_by_the_planner() -> None:
    """The planner's side: with a placement refused, no plan ends an obstacle on it
    (touching it is allowed); the rule itself, against plain polygon overlap."""
    k = Knowledge((0.0, 0.0, 10.0, 10.0), frozenset(), frozenset())
    k.keep_clear = (box(1.0, 1.0, 2.0, 2.0),)
    assert keeps_clear(k, box(2.0, 1.0, 3.0, 2.0))  # touching
    assert not keeps_clear(k, box(1.9, 1.0, 2.9, 2.0))
    assert keeps_clear(Knowledge((0.0, 0.0, 10.0, 10.0), frozenset(), frozenset()), box(1, 1, 2, 2))
    s = load_scenario(TWO_DOORS)
    planner = make_planner("snamo", s)
    truth = s.world
    k = Knowledge.seeded(truth, "everything", s.robot.movable_classes, s.robot.push_only_classes)
    start, goal = s.robot.start, s.robot.goals[0]
    first = planner.make_plan(k, start, goal)
    assert first.found and first.obstacle_id == "box_2"
    o = truth.obstacles["box_2"].polygon
    dx, dy = first.action.direction
    end = shapely.affinity.translate(o, dx * first.push_distance, dy * first.push_distance)
    k.keep_clear = (end,)
    second = make_planner("snamo", s).make_plan(k, start, goal)
    assert second.found and second.cost > first.cost
    if second.obstacle_id == "box_2":
        dx, dy = second.action.direction
        end2 = shapely.affinity.translate(o, dx * second.push_distance, dy * second.push_distance)
        assert end2.intersection(end).area < 1e-9
