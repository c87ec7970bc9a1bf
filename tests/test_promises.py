"""S-NAMO keeps its promises at run time (issue 9): it never pushes an obstacle it has
not identified as white-listed, and a push never ends with the box in a taboo zone
(docs/design.md, "The promises")."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
import shapely

from random_worlds import random_scenario
from snamo.geometry import Pose
from snamo.planners.plan import Action, Component, Kind, Plan
from snamo.scenario.model import SensorSpec
from snamo.sim import promises, run_scenario
from snamo.sim.promises import PromiseViolation
from snamo.sim.simulator import SimOptions, Simulation
from snamo.world.knowledge import KnownObstacle, Movability
from snamo.world.world import Obstacle, TabooZone, Wall
from worlds import corridor_world, make_scenario, rect

CONE = SensorSpec(0.0, 2.5, math.radians(90))


def long_chair_world(cls: str = "chair", goal: Pose = Pose(10.5, 1.0, 0.0)):
    """The only corridor (x 4..7) blocked by a 2.4 x 1.1 m obstacle the robot sees only
    partly at first; no pose fits it whole in the 90 deg, 2.5 m semantic cone."""
    walls = [Wall("block_s", rect(4.0, 0.0, 7.0, 2.3)), Wall("block_n", rect(4.0, 3.7, 7.0, 6.0))]
    obstacles = [Obstacle("chair", cls, rect(4.3, 2.45, 6.7, 3.55))]
    return make_scenario(
        (12.0, 6.0),
        walls,
        obstacles,
        start=Pose(2.5, 3.0, 0.0),
        goals=(goal,),
        knows="walls",
        movable=("box",),
        push_only=("box",),
        geometric=CONE,
        semantic=CONE,
    )


def test_snamo_never_pushes_a_long_chair_it_could_not_identify() -> None:
    # Issue 9, defect 1: the observation c0 was planned on the partly seen outline; at
    # its end the chair did not fit the cone, and it was pushed 3.8 m unidentified.
    s = long_chair_world()
    res = run_scenario(s, "snamo")
    g = res.report.goals[0]
    assert not [st for st in res.trace.steps if st.pushed is not None]
    assert g.pushes == 0 and g.moved == [] and not g.reached
    assert g.replan_reasons.get("not identified", 0) >= 1  # c0 ended, not identified
    chair = res.knowledge.obstacles["chair"]
    assert chair.cls is None and chair.unidentifiable
    assert res.knowledge.social_movability(chair) == Movability.UNIDENTIFIABLE
    assert g.unidentifiable == ["chair"]
    assert res.report.to_dict()["goals"][0]["unidentifiable"] == ["chair"]
    assert any("unidentifiable chair" in e for st in res.trace.steps for e in st.events)
    # NAMO (no white-list) pushes it and gets through: S-NAMO's rules forbade it.
    assert g.failure_class == "social"
    assert run_scenario(s, "namo").report.goals[0].reached


def test_a_white_listed_box_that_cannot_be_identified_is_a_knowledge_failure() -> None:
    # The same obstacle of a white-listed class: in the truth (identified) it may be pushed.
    res = run_scenario(long_chair_world(cls="box"), "snamo")
    g = res.report.goals[0]
    assert not g.reached and g.pushes == 0
    assert g.failure_class == "knowledge"
    assert g.diagnosis is not None and g.diagnosis["planner_in_truth"] is True


def unknown_push_plan(sim: Simulation, oid: str) -> Plan:
    """A plan pushing ``oid`` east from where the robot stands, with no observation."""
    x, y = sim.pose.xy
    act = Action(oid, 0, "push", (1.0, 0.0), Pose(x, y, 0.0), 0.1)
    pts = [[x, y], [x + 1.0, y]]
    import numpy as np

    c2 = Component(Kind.PUSH, np.array(pts), 1.0, 1.0, 0.0)
    return Plan([c2], obstacle_id=oid, action=act, push_distance=1.0, reason="test push")


def test_a_plan_pushing_an_unidentified_obstacle_is_replanned_not_executed() -> None:
    blind = SensorSpec(1.5, 3.0, math.pi)  # cannot identify the box from 1.4 m
    s = corridor_world(start=Pose(4.1, 3.0, 0.0), knows="everything", semantic=blind)
    sim = Simulation(s, "snamo")
    k = sim.knowledge
    k.set_obstacle(replace(k.obstacles["box_1"], cls=None))  # seen, not identified
    calls = []
    real = sim.planner.make_plan

    def planner(knowledge, q, goal):  # first a plan that skips the observation
        calls.append(q)
        return unknown_push_plan(sim, "box_1") if len(calls) == 1 else real(knowledge, q, goal)

    sim.planner.make_plan = planner  # type: ignore[method-assign]
    res = sim.run()
    g = res.report.goals[0]
    assert g.replan_reasons.get("not identified") == 1
    assert res.trace.plans[1].reason == "not identified"
    assert res.trace.plans[1].step == 0  # before any step of the push
    steps = res.trace.steps
    pushes = [i for i, st in enumerate(steps) if st.pushed is not None]
    assert pushes and g.reached  # pushed only after an observation identified it
    assert all(steps[i - 1].known["box_1"].cls == "box" for i in pushes)
    assert g.observations >= 1


def test_pushing_an_unidentified_obstacle_is_a_promise_violation() -> None:
    s = corridor_world(knows="everything")
    sim = Simulation(s, "snamo")
    promises.check_push_step(sim, "box_1")  # identified, white-listed: fine
    k = sim.knowledge
    k.set_obstacle(replace(k.obstacles["box_1"], cls=None))
    with pytest.raises(PromiseViolation, match="box_1"):
        promises.check_push_step(sim, "box_1")
    k.set_obstacle(replace(k.obstacles["box_1"], cls="chair"))  # identified, not listed
    with pytest.raises(PromiseViolation):
        promises.check_push_step(sim, "box_1")
    namo = Simulation(s, "namo")
    namo.knowledge.set_obstacle(replace(namo.knowledge.obstacles["box_1"], cls=None))
    promises.check_push_step(namo, "box_1")  # plain NAMO makes no such promise


def test_a_push_ending_in_a_taboo_zone_is_a_promise_violation_unless_stopped() -> None:
    zone = TabooZone("door", rect(5.0, 2.3, 7.0, 3.7))  # the box is in it
    s = corridor_world(taboo=[zone], knows="everything")
    sim = Simulation(s, "snamo")
    with pytest.raises(PromiseViolation, match="taboo"):
        promises.check_push_end(sim, "box_1", promises.END)
    for how in (promises.FAILED, "push blocked"):
        promises.check_push_end(sim, "box_1", how)
    with pytest.raises(PromiseViolation):  # a complete outline: the true footprint counts
        promises.check_push_end(sim, "box_1", "taboo placement")
    partial = KnownObstacle("box_1", rect(5.5, 2.5, 5.8, 3.5))
    sim.knowledge.set_obstacle(partial)
    promises.check_push_end(sim, "box_1", "taboo placement")  # learned mid-push: allowed
    promises.check_push_end(Simulation(s, "namo"), "box_1", promises.END)  # no promise


def test_outline_grown_by_identification_is_rechecked_against_taboo_zones() -> None:
    # Issue 9, defect 2 (hypothesis seed 14765 of test_runs_are_safe_and_social): the push
    # was planned on the partly seen box; identified at the end of c0, its true outline
    # would have ended 0.038 m² inside zone t0. The plan is now re-planned instead.
    s = random_scenario(14765)
    s = replace(s, robots=(replace(s.robot, knows="walls"),))
    res = run_scenario(s, "snamo", options=SimOptions(max_steps_per_goal=3000))
    g = res.report.goals[0]
    assert g.taboo_intrusions == 0 and g.taboo_intruders == []
    assert g.replan_reasons.get("taboo placement", 0) >= 1
    zones = shapely.union_all([z.polygon for z in s.world.taboo_zones])
    final = res.truth.obstacles["o0"].polygon
    assert shapely.intersection(final.buffer(-1e-3), zones).area == 0.0


def test_push_end_events_are_recorded() -> None:
    res = run_scenario(corridor_world(knows="everything"), "snamo")
    events = [e for st in res.trace.steps for e in st.events]
    assert "push of box_1 ended" in events


def test_an_outline_growing_mid_push_stops_the_push_before_a_zone() -> None:
    # Social placement without social movability: the pushed box may be partly known.
    # Its outline grows mid-push so that the rest of the push would end in the zone.
    from snamo.sim.motion import Motion
    from snamo.sim.validity import TABOO_PLACEMENT, Exec, invalid_reason

    zone = TabooZone("t", rect(8.0, 2.3, 9.0, 3.7))
    s = corridor_world(taboo=[zone], knows="everything")
    sim = Simulation(s, "snamo:social_movability=false")
    k = sim.knowledge
    part = rect(5.5, 2.5, 6.0, 3.5)  # the west half of box_1 (x 5.5..6.5)
    k.set_obstacle(KnownObstacle("box_1", part))
    sim.pose = Pose(5.09, 3.0, 0.0)
    push = Motion("push", 6.59, 3.0, 0.0, Kind.PUSH, "box_1", True)  # 1.5 m east
    plan = Plan(obstacle_id="box_1", reason="test")
    ex = Exec(0, plan, [push], pushing=True, expected=part)
    assert invalid_reason(sim, ex, set()) is None  # x 7.0..7.5 at the end: clear
    k.set_obstacle(KnownObstacle("box_1", rect(5.5, 2.5, 6.6, 3.5)))
    assert invalid_reason(sim, ex, set()) == TABOO_PLACEMENT  # would end at x 7.0..8.1
