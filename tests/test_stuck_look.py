"""Look when stuck (issue 19; :mod:`snamo.planners.stuck_look`): with no plan, the robot
goes and looks at an obstacle known only in part whose unseen part could open a way,
then plans again."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import pytest
import shapely

import snamo.planners.stilman.manip as stilman_manip
from snamo import load_scenario
from snamo.planners import make_planner
from snamo.planners.plan import Kind
from snamo.planners.stuck_look import MAX_LOOKS_PER_GOAL
from snamo.sim import run_scenario
from snamo.sim.look_when_stuck import LOOK_DONE, LOOK_WHEN_STUCK
from snamo.sim.simulator import SimOptions

STUDY = Path(__file__).parent / "data" / "study"
#: ``generate_world(2, 6, (10, 8), seed=0)`` (``snamo generate 2 6 10x8``, world 0): box_1
#: (0.41 x 0.63 m) fills the doorway between the robot's room and the goals' room.
DOORWAY = STUDY / "gen-r2-o6-10x8-s0-0.yaml"
NO_DIAG = SimOptions(diagnose=False)


def one_grasp_per_edge(planner: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """``stilman`` grasps an edge at points along it too (issue 21,
    ``manip.GRASPS_PER_EDGE``): it pushes box_1 known in part from a point off the
    partial edge's middle, clear of the wall, without a look
    (:func:`test_stilman_grasping_along_the_edge_needs_no_look`); these tests give it the
    middle grasp only, the situation the look is for."""
    if planner == "stilman":
        monkeypatch.setattr(stilman_manip, "GRASPS_PER_EDGE", 1)


@pytest.mark.parametrize("planner", ["snamo", "namo", "stilman"])
def test_a_robot_stuck_on_a_doorway_box_seen_in_part_goes_and_looks(
    planner: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """From 3.4 m the robot knows only the top 0.25 m of box_1: pushed from that partial
    edge's midpoint, the robot would scrape the doorway's wall, so no plan moves it, and
    the robot used to give up on both goals (class ``knowledge``). It now looks at the box
    from a pose that sees its unseen part, plans again with the whole box, pushes it
    west out of the doorway and reaches both goals, with no box left in a zone."""
    one_grasp_per_edge(planner, monkeypatch)
    s = load_scenario(DOORWAY)
    res = run_scenario(s, planner, options=NO_DIAG)
    g1, g2 = res.report.goals
    assert g1.reached and g2.reached
    assert g1.replan_reasons.get(LOOK_WHEN_STUCK, 0) >= 1
    assert g1.replan_reasons.get(LOOK_DONE, 0) >= 1
    assert g1.replan_reasons[LOOK_WHEN_STUCK] <= MAX_LOOKS_PER_GOAL
    assert g1.observations >= 1  # the look counts as an observation
    looks = [p.plan for p in res.trace.plans if p.plan.looks_at is not None]
    assert looks and looks[0].looks_at == "box_1"
    assert all([c.kind for c in p.components] == [Kind.OBSERVATION] for p in looks)
    if planner == "snamo":
        assert all(g.taboo_intrusions == 0 for g in res.report.goals)
    assert "box_1" in [m.id for m in g1.moved] and g1.pushes >= 1
    assert res.knowledge.obstacles["box_1"].complete


@pytest.mark.parametrize("planner", ["snamo", "namo", "stilman"])
def test_without_the_look_the_robot_gives_up_on_the_doorway_box(
    planner: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The setting off (``look_when_stuck=false``): the old behaviour, both goals lost,
    the first with ``no plan found`` and box_1 still known in part (the diagnosis calls
    it ``knowledge``: a plan exists in the true world)."""
    one_grasp_per_edge(planner, monkeypatch)
    s = load_scenario(DOORWAY)
    res = run_scenario(s, planner, look_when_stuck=False)
    g1, g2 = res.report.goals
    assert not g1.reached and not g2.reached
    assert g1.failure.startswith("no plan found") and g1.failure_class == "knowledge"
    assert LOOK_WHEN_STUCK not in g1.replan_reasons
    assert not res.knowledge.obstacles["box_1"].complete


def test_stilman_grasping_along_the_edge_needs_no_look() -> None:
    """With its grasps along each edge (the default), ``stilman`` pushes box_1 known in
    part from a point of the partial edge clear of the wall, and reaches both goals
    without a look, even with the setting off."""
    s = load_scenario(DOORWAY)
    res = run_scenario(s, "stilman", options=NO_DIAG, look_when_stuck=False)
    g1, g2 = res.report.goals
    assert g1.reached and g2.reached
    assert LOOK_WHEN_STUCK not in g1.replan_reasons
    assert "box_1" in [m.id for m in g1.moved] and g1.failed_pushes == 0


def _in_cone(x: float, y: float, yaw: float, px: float, py: float, rng: float, fov: float) -> bool:
    """An independent cone test: distance within range, bearing within half the field."""
    d = math.hypot(px - x, py - y)
    bearing = math.atan2(py - y, px - x) - yaw
    rel = abs(math.atan2(math.sin(bearing), math.cos(bearing)))
    return d <= rng + 1e-9 and rel <= fov / 2 + 1e-9


def test_the_look_is_a_reachable_pose_that_sees_the_unseen_part_once() -> None:
    """Where the robot gave up (the setting off), the planner's ``stuck_look``: a plan
    that is only ``c0``, to a pose whose geometric cone holds the true box's far corners
    (the part the robot has not seen), not found again for the same obstacle (``tried``),
    nor once the box is known whole, nor with the setting off."""
    s = load_scenario(DOORWAY)
    stuck = run_scenario(s, "snamo", options=NO_DIAG, look_when_stuck=False)
    k = stuck.knowledge
    pose = stuck.trace.steps[-1].pose
    goal = s.robot.goals[0]
    planner = make_planner("snamo", s)
    assert not planner.make_plan(k, pose, goal).found
    look = planner.stuck_look(k, pose, goal)
    assert look.found and look.looks_at == "box_1" and not look.timed_out
    assert [c.kind for c in look.components] == [Kind.OBSERVATION]
    c0 = look.components[0]
    assert c0.start == pytest.approx(pose.xy)
    (x, y), yaw = c0.end, c0.end_yaw
    assert yaw is not None
    geo = s.robot.geometric
    for cx, cy in [(5.113, 0.65), (5.527, 0.65)]:  # box_1's corners the robot never saw
        assert s.world.obstacles["box_1"].polygon.exterior.distance(shapely.Point(cx, cy)) < 1e-6
        assert not k.obstacles["box_1"].polygon.buffer(0.05).contains(shapely.Point(cx, cy))
        assert _in_cone(x, y, yaw, cx, cy, geo.max_range, geo.fov)
    # once per obstacle
    assert planner.stuck_look(k, pose, goal, ["box_1"]).looks_at != "box_1"
    # nothing to look at once the box is known whole
    whole = k.copy()
    true_box = s.world.obstacles["box_1"].polygon
    whole.obstacles["box_1"] = replace(k.obstacles["box_1"], polygon=true_box, complete=True)
    assert planner.stuck_look(whole, pose, goal).looks_at != "box_1"
    off = make_planner("snamo:look_when_stuck=false", s)
    assert not off.stuck_look(k, pose, goal).found
