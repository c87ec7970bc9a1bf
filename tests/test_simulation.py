"""End-to-end runs: sensing, execution, re-planning; the paper's experiments on metrics."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from snamo.geometry import Pose
from snamo.importers import load_scenario
from snamo.scenario.model import SensorSpec
from snamo.sim import run_scenario
from snamo.sim.report import GOAL_KEYS
from snamo.world.world import Obstacle, Wall
from worlds import corridor_world, make_scenario, rect, three_crates_in_a_corridor

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
TIMING = {"planning_time_s", "first_plan_time_s", "wall_time_s", "timings_s"}


def untimed(d: object) -> object:
    if isinstance(d, dict):
        return {k: untimed(v) for k, v in d.items() if k not in TIMING}
    if isinstance(d, list):
        return [untimed(v) for v in d]
    return d


@pytest.fixture(scope="module")
def two_rooms_runs():
    s = load_scenario(EXAMPLES / "two_rooms.yaml")
    return {p: run_scenario(s, p) for p in ("namo", "snamo")}


def test_two_rooms_namo_blocks_the_second_doorway(two_rooms_runs) -> None:
    rep = two_rooms_runs["namo"].report
    g1, g2 = rep.goals
    assert g1.reached and not g2.reached
    assert g1.pushes >= 1 and g1.obstacles_moved >= 1
    assert g1.taboo_intrusions >= 1  # a box was left in a doorway / taboo zone
    assert rep.totals()["taboo_intrusions"] >= 1


def test_two_rooms_snamo_reaches_both_goals_socially(two_rooms_runs) -> None:
    rep = two_rooms_runs["snamo"].report
    assert [g.reached for g in rep.goals] == [True, True]
    assert all(g.taboo_intrusions == 0 for g in rep.goals)
    moved = {m.id for g in rep.goals for m in g.moved}
    assert moved == {"movable_box", "second_movable_box"}


def test_report_schema_keys(two_rooms_runs) -> None:
    d = two_rooms_runs["snamo"].report.to_dict()
    for key in ("planner", "scenario", "goals", "totals"):
        assert key in d
    for g in d["goals"]:
        for key in GOAL_KEYS:
            assert key in g
        assert isinstance(g["reached"], bool)
    assert d["totals"]["reached"] == 2
    steps = [st for st in two_rooms_runs["snamo"].trace.steps if st.action != "idle"]
    assert d["totals"]["steps"] == len(steps)  # one trace record per execution step
    assert d["planner"]["name"] == "snamo"


def test_runs_are_deterministic() -> None:
    s = load_scenario(EXAMPLES / "two_rooms.yaml")
    a = run_scenario(s, "snamo", seed=3).report.to_dict()
    b = run_scenario(s, "snamo", seed=3).report.to_dict()
    assert untimed(a) == untimed(b)


def test_observation_case() -> None:
    s = load_scenario(EXAMPLES / "observation.yaml")
    res = run_scenario(s, "snamo")
    g = res.report.goals[0]
    assert g.observations >= 1  # went through an observation configuration first
    assert g.reached
    moved = {m.id for m in g.moved}
    assert "unmovable_box" not in moved
    assert res.knowledge.obstacles["movable_box"].cls == "cardboard_box"
    # Pushed only because it is on the white-list: without it, never pushed.
    from dataclasses import replace

    s2 = replace(s, robots=(replace(s.robot, movable_classes=frozenset()),))
    g2 = run_scenario(s2, "snamo").report.goals[0]
    assert g2.pushes == 0 and g2.obstacles_moved == 0


def test_discovery_invalidates_the_first_plan() -> None:
    sensors = SensorSpec(0.0, 2.0, math.radians(120))
    s = corridor_world(knows="walls", geometric=sensors, semantic=sensors)
    res = run_scenario(s, "snamo")
    g = res.report.goals[0]
    assert g.reached
    first = res.trace.plans[0].plan
    assert first.is_transit_only  # the box was out of range
    assert g.replans >= 1 and g.replan_reasons.get("new obstacle", 0) >= 1
    assert g.pushes >= 1 and {m.id for m in g.moved} == {"box_1"}


def test_failed_push_blacklists_and_takes_the_other_route() -> None:
    walls = [
        Wall("b0", rect(5.0, 0.0, 7.0, 2.3)),
        Wall("b1", rect(5.0, 3.7, 7.0, 7.3)),
        Wall("b2", rect(5.0, 8.7, 7.0, 10.0)),
    ]
    obstacles = [Obstacle("heavy", "box", rect(5.5, 2.5, 6.5, 3.5), movable=False)]
    s = make_scenario(
        (12.0, 10.0),
        walls,
        obstacles,
        start=Pose(2.0, 3.0, 0.0),
        goals=(Pose(10.0, 3.0, 0.0),),
        knows="walls",
    )
    res = run_scenario(s, "namo")
    g = res.report.goals[0]
    assert g.failed_pushes == 1
    assert g.replan_reasons.get("failed push", 0) == 1
    assert res.knowledge.obstacles["heavy"].blacklisted
    assert g.reached and g.obstacles_moved == 0


def test_goals_in_sequence_keep_the_world() -> None:
    s = corridor_world(goal=Pose(10.0, 1.5, 0.0))
    from dataclasses import replace

    s = replace(s, robots=(replace(s.robot, goals=(Pose(10.0, 1.5, 0.0), Pose(2.0, 1.0, 0.0))),))
    res = run_scenario(s, "snamo")
    g1, g2 = res.report.goals
    assert g1.reached and g2.reached
    assert g1.pushes == 1 and g2.pushes == 0  # the way stays open: the box stays moved


def test_unreachable_goal_is_recorded_and_the_run_goes_on() -> None:
    walls = [Wall("split", rect(5.0, 0.0, 5.2, 6.0))]
    s = make_scenario(
        (12.0, 6.0),
        walls,
        start=Pose(2.0, 3.0, 0.0),
        goals=(Pose(9.0, 3.0, 0.0), Pose(3.0, 4.0, 0.0)),
    )
    res = run_scenario(s, "snamo")
    g1, g2 = res.report.goals
    assert not g1.reached and g1.failure
    assert g2.reached


def test_select_connect_clears_the_corridor_with_a_chain_push() -> None:
    """Many-move S-NAMO's default search of as many moves as needed (select-connect):
    crate_1 pulled out west, then crate_2 pushed east with crate_3 ahead of it (a chain
    push) to the world's east bound, where both stop. That push is planned to the
    exact contact of the executor's chain rule: a push planned 0.1 mm farther (the
    chain joined at a step's end instead of just before the contact) was stopped at
    its first step ("push blocked") and the goal lost."""
    res = run_scenario(three_crates_in_a_corridor(), "snamo:max_moves=0")
    g = res.report.goals[0]
    assert g.reached and g.failed_pushes == 0 and "push blocked" not in g.replan_reasons
    assert g.pushes == 2 and {m.id for m in g.moved} == {"crate_1", "crate_2", "crate_3"}
    assert res.report.totals()["taboo_intrusions"] == 0


@pytest.mark.parametrize("spec", ["snamo:max_moves=3", "snamo:max_moves=0:select_connect=false"])
def test_many_move_plans_clear_a_corridor_blocked_three_times(spec: str) -> None:
    """Three crates in a row: two moves are not enough (the first crate must go far
    enough to leave the second room), three are, and 0 (as many as needed) finds them
    (the nested search; select-connect, above, needs two)."""
    s = three_crates_in_a_corridor()
    two = run_scenario(s, "snamo:max_moves=2").report.goals[0]
    assert not two.reached and two.failure_class == "needs_more_moves"
    res = run_scenario(s, spec)
    g = res.report.goals[0]
    assert g.reached and g.pushes == 3 and g.replan_reasons == {"next move": 2}
    assert {m.id for m in g.moved} == {"crate_1", "crate_2", "crate_3"}
    first = res.trace.plans[0].plan
    assert first.follow_up is not None and first.follow_up.follow_up is not None
    assert first.follow_up.follow_up.follow_up is None  # exactly three moves
    assert res.report.totals()["taboo_intrusions"] == 0


def test_two_move_plans_clear_a_corridor_blocked_twice() -> None:
    walls = [Wall("block_s", rect(5.0, 0.0, 9.0, 2.3)), Wall("block_n", rect(5.0, 3.7, 9.0, 6.0))]
    obstacles = [
        Obstacle("crate_1", "crate", rect(5.3, 2.5, 6.3, 3.5)),
        Obstacle("crate_2", "crate", rect(7.6, 2.5, 8.6, 3.5)),
    ]
    s = make_scenario(
        (14.0, 6.0),
        walls,
        obstacles,
        start=Pose(2.0, 3.0, 0.0),
        goals=(Pose(12.0, 1.5, 0.0),),
        movable=("crate",),
        push_only=(),
    )
    one = run_scenario(s, "snamo").report.goals[0]
    assert not one.reached and one.failure == "no plan found"  # the paper's class L1
    res = run_scenario(s, "snamo", max_moves=2)
    g = res.report.goals[0]
    assert g.reached and g.pushes == 2
    assert {m.id for m in g.moved} == {"crate_1", "crate_2"}
    first = res.trace.plans[0].plan
    assert first.follow_up is not None and first.follow_up.obstacle_id == "crate_2"
    second = res.trace.plans[1]
    assert second.reason == "next move" and second.plan.obstacle_id == "crate_2"
    # executed: the first push, then the re-planned second one, to the millimetre
    assert g.push_length == pytest.approx(first.push_distance + second.plan.push_distance, abs=1e-3)


def test_report_header_records_every_behaviour_changing_option(tmp_path: Path) -> None:
    import json
    from dataclasses import replace

    from snamo.sim.simulator import SimOptions

    s = corridor_world(knows="walls")
    opts = SimOptions(
        step_length=0.05,
        rotation_step=math.radians(10),
        speed=0.25,
        occlusion=True,
        max_steps_per_goal=999,
        max_plans_per_goal=9,
    )
    res = run_scenario(s, "snamo:max_moves=2", seed=7, options=opts, push_step=0.1)
    d = json.loads(json.dumps(res.report.to_dict()))  # JSON-ready
    o = d["options"]
    assert o["occlusion"] is True and o["knows"] == "walls"
    assert o["step_length"] == 0.05 and o["rotation_step_deg"] == pytest.approx(10.0)
    assert o["speed"] == 0.25 and o["max_steps_per_goal"] == 999 and o["max_plans_per_goal"] == 9
    assert o["planner_spec"] == "snamo:max_moves=2" and o["planner_overrides"] == {"push_step": 0.1}
    assert d["seed"] == 7 and d["planner"]["max_moves"] == 2 and d["planner"]["push_step"] == 0.1
    assert "max_push" in d["planner"]  # None-valued settings are recorded too
    off = run_scenario(s, "snamo", options=replace(opts, occlusion=False)).report.to_dict()
    assert off["options"]["occlusion"] is False
    header = json.loads(res.trace.write_jsonl(tmp_path / "t.jsonl").read_text().splitlines()[0])
    assert header["options"] == o
