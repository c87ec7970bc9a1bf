"""People-aware planning (issue 22, part B), planner side: outcomes on small worlds.

The robot plans around seen people (``Knowledge.humans``): their bodies are hard, their
personal space (snamo.people.proxemics, the one definition) a transit cost and a
temporary taboo zone; a person closing the only way is named in ``Plan.blocked_by``.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import shapely
import shapely.affinity
from shapely.geometry import Point

from snamo.geometry import Pose
from snamo.people.predict import moved_beyond, predict, shifted
from snamo.people.proxemics import personal_space_intrusion, personal_space_polygon
from snamo.people.state import HumanSpec, SeenHuman
from snamo.planners import make_planner
from snamo.planners.people import PeopleAware, PeopleLayer, Space
from snamo.world.world import Obstacle, Wall
from worlds import knowledge_of, make_scenario, rect


def _with_people(s, *people: HumanSpec):
    return dataclasses.replace(s, humans=tuple(people))


def _seen(h: HumanSpec, v=(0.0, 0.0)) -> SeenHuman:
    return SeenHuman(h.id, h.start, v, h.radius, 0.0)


def _intrusions(plan, people, radius, step=0.02) -> list[str]:
    out = []
    for c in plan.components:
        line = shapely.LineString(c.points) if len(c.points) > 1 else Point(c.points[0])
        n = max(2, int(line.length / step) + 1)
        for t in np.linspace(0.0, line.length, n):
            p = line.interpolate(t)
            for h in people:
                if personal_space_intrusion((p.x, p.y), radius, h) and h.id not in out:
                    out.append(h.id)
    return out


def open_room():
    """A 6 x 4 m room, robot west, goal east, a person standing near the straight line."""
    return make_scenario((6.0, 4.0), start=Pose(0.6, 2.0, 0.0), goals=(Pose(5.4, 2.0, 0.0),))


def doorway():
    """Two rooms joined by a 1.1 m doorway (x = 3): the only way east."""
    walls = [Wall("mid_s", rect(2.9, 0.0, 3.1, 1.45)), Wall("mid_n", rect(2.9, 2.55, 3.1, 4.0))]
    return make_scenario(
        (6.0, 4.0), walls, start=Pose(0.8, 2.0, 0.0), goals=(Pose(5.2, 2.0, 0.0),), radius=0.3
    )


def test_the_path_goes_around_a_standing_person_instead_of_through_their_space() -> None:
    h = HumanSpec("h1", 0.25, (3.0, 2.2))
    s = _with_people(open_room(), h)
    k = knowledge_of(s)
    k.humans = {"h1": _seen(h)}
    aware = make_planner("snamo", s)
    assert isinstance(aware, PeopleAware)
    plan = aware.make_plan(k, s.robot.start, s.robot.goals[0])
    assert plan.found and plan.blocked_by == ()
    assert _intrusions(plan, [_seen(h)], s.robot.radius) == []
    blind = make_planner("snamo:humans=false", s)
    plain = blind.make_plan(k, s.robot.start, s.robot.goals[0])
    assert plain.found
    assert _intrusions(plain, [_seen(h)], s.robot.radius) == ["h1"]  # the plain plan cuts through
    assert plan.cost > plain.cost


def test_humans_false_plans_exactly_as_without_people() -> None:
    h = HumanSpec("h1", 0.25, (3.0, 2.2))
    s = _with_people(open_room(), h)
    k = knowledge_of(s)
    k.humans = {"h1": _seen(h)}
    a = make_planner("snamo:humans=false", s).make_plan(k, s.robot.start, s.robot.goals[0])
    b = make_planner("snamo", open_room()).make_plan(
        knowledge_of(open_room()), s.robot.start, s.robot.goals[0]
    )
    assert a.cost == pytest.approx(b.cost)
    assert [c.points.tolist() for c in a.components] == [c.points.tolist() for c in b.components]


def test_a_person_in_the_doorway_blocks_the_only_way_and_is_named() -> None:
    h = HumanSpec("h1", 0.25, (3.0, 2.0))
    s = _with_people(doorway(), h)
    k = knowledge_of(s)
    k.humans = {"h1": _seen(h)}
    plan = make_planner("snamo", s).make_plan(k, s.robot.start, s.robot.goals[0])
    assert plan.found and plan.blocked_by == ("h1",)
    # nobody there: the same world, no one named
    k.humans = {}
    free = make_planner("snamo", s).make_plan(k, s.robot.start, s.robot.goals[0])
    assert free.found and free.blocked_by == ()


def _end_of_push(plan, polygon):
    ux, uy = plan.action.direction
    return shapely.affinity.translate(polygon, ux * plan.push_distance, uy * plan.push_distance)


def test_no_push_leaves_the_obstacle_in_a_persons_space() -> None:
    """A box in the doorway, pushed east out of the way; a person stands by the place
    where the cheapest push would leave it: the placement rule (a temporary taboo zone)
    leaves it elsewhere, out of their space."""
    box = Obstacle("b", "box", rect(2.75, 1.45, 3.25, 2.55))
    walls = [Wall("mid_s", rect(2.9, 0.0, 3.1, 1.45)), Wall("mid_n", rect(2.9, 2.55, 3.1, 4.0))]
    base = make_scenario(
        (6.0, 4.0), walls, [box], start=Pose(0.8, 2.0, 0.0), goals=(Pose(5.3, 0.6, 0.0),),
        radius=0.3,
    )  # fmt: skip
    k = knowledge_of(base)
    plain = make_planner("snamo", base).make_plan(k, base.robot.start, base.robot.goals[0])
    assert plain.found and plain.obstacle_id == "b" and plain.action.direction[0] > 0.99
    end = _end_of_push(plain, box.polygon)
    aside = HumanSpec("h1", 0.25, (end.centroid.x, 3.2))
    assert end.intersects(personal_space_polygon(_seen(aside)))
    s = _with_people(base, aside)
    k.humans = {"h1": _seen(aside)}
    plan = make_planner("snamo", s).make_plan(k, s.robot.start, s.robot.goals[0])
    assert plan.found and plan.obstacle_id == "b" and plan.blocked_by == ()
    moved = _end_of_push(plan, box.polygon)
    assert not moved.buffer(-1e-3).intersects(personal_space_polygon(_seen(aside)))
    assert plan.push_distance != pytest.approx(plain.push_distance)


def test_a_walking_persons_predicted_path_is_no_place_for_a_box() -> None:
    h = SeenHuman("h1", (1.0, 1.0), (1.0, 0.0), 0.25, 0.0)
    p = predict(h, horizon_s=3.0)
    assert p.points[0] == pytest.approx((1.0, 1.0)) and p.points[-1] == pytest.approx((4.0, 1.0))
    # a wall at x = 3 stops the prediction before the body meets it
    wall = rect(3.0, 0.0, 3.2, 2.0)
    q = predict(h, horizon_s=3.0, walls=wall)
    assert q.points[:, 0].max() + 0.25 <= 3.0 + 1e-9
    assert q.points[:, 0].max() > 2.0
    # the same person seen 1 s later where predicted: no change; turned: changed
    later = predict(SeenHuman("h1", (2.0, 1.0), (1.0, 0.0), 0.25, 1.0), horizon_s=3.0)
    assert not moved_beyond(shifted(p, 1.0), later, 0.3)
    turned = predict(SeenHuman("h1", (2.0, 1.0), (0.0, 1.0), 0.25, 1.0), horizon_s=3.0)
    assert moved_beyond(shifted(p, 1.0), turned, 0.3)


def test_the_people_layer_is_repainted_only_where_people_were_and_are() -> None:
    s = open_room()
    planner = make_planner("snamo", s)
    frame = planner.gw.frame
    space = Space()
    a = SeenHuman("h1", (1.5, 2.0), (0.0, 0.0), 0.25, 0.0)
    b = SeenHuman("h1", (4.5, 1.0), (0.8, 0.0), 0.25, 0.0)
    layer = PeopleLayer(frame)
    layer.paint(space.rows([a], 0.3), np.empty((0, 7)), 4.0)
    layer.paint(space.rows([b], 0.3), np.empty((0, 7)), 4.0)
    fresh = PeopleLayer(frame)
    fresh.paint(space.rows([b], 0.3), np.empty((0, 7)), 4.0)
    assert np.array_equal(layer.cost, fresh.cost) and np.array_equal(layer.inside, fresh.inside)
    assert layer.cost.max() == pytest.approx(4.0)


def test_people_settings_are_planner_settings_with_ranges() -> None:
    from snamo.planners import parse_planner_spec

    assert parse_planner_spec("snamo:humans=false:push_pause_m=1.5") == (
        "snamo",
        {"humans": False, "push_pause_m": 1.5},
    )
    for bad in ("push_pause_m=-1", "human_replan_m=0", "human_horizon_s=100", "human_weight=-2"):
        with pytest.raises(ValueError, match=bad.split("=")[0]):
            parse_planner_spec(f"snamo:{bad}")


def test_ask_to_pass_is_a_robot_key_of_the_file_and_round_trips() -> None:
    from snamo.scenario.load import scenario_from_dict
    from snamo.scenario.write import scenario_to_dict

    doc = scenario_to_dict(open_room())
    assert "ask_to_pass" not in doc["robot"]  # off by default, not written
    doc["robot"]["ask_to_pass"] = True
    s = scenario_from_dict(doc, "hand.yaml")
    assert s.robot.ask_to_pass is True
    assert scenario_to_dict(s)["robot"]["ask_to_pass"] is True


@pytest.mark.parametrize("variant", ["stilman transfer", "many moves"])
def test_plans_of_transfers_and_of_several_moves_are_rerouted_around_people(variant) -> None:
    """The comfort pass re-routes the transit legs of every plan, a ``stilman`` transfer
    (a push component with headings) and a plan of several moves (``follow_up``) like a
    one-move plan: a leg after the push laid straight through a standing person's space
    comes back around it, between the same end points, the box where the push left it."""
    from snamo.planners.people import predictions_of
    from snamo.planners.plan import Component, Kind, Plan

    s0 = doorway()
    box = Obstacle("b", "box", rect(2.8, 1.5, 3.2, 2.5))
    s0 = dataclasses.replace(s0, world=dataclasses.replace(s0.world, obstacles={"b": box}))
    h = HumanSpec("h1", 0.25, (4.4, 2.75))
    s = _with_people(s0, h)
    k = knowledge_of(s)
    k.humans = {"h1": _seen(h)}
    aware = make_planner("stilman", s)
    assert isinstance(aware, PeopleAware)
    plan = aware.make_plan(k, s.robot.start, s.robot.goals[0])
    assert plan.found and plan.components[-1].kind == Kind.TRANSIT_AFTER
    push = next(c for c in plan.components if c.kind == Kind.PUSH)
    if push.yaws is None:  # stilman plans a straight transfer as a push: give it headings
        push = dataclasses.replace(push, yaws=np.full(len(push.points), push.end_yaw or 0.0))
    if variant == "many moves":  # the same legs as the first move of a longer plan
        push = dataclasses.replace(push, yaws=None)
        plan = dataclasses.replace(plan, follow_up=Plan(reason="the next move"))
    # the leg after the push: straight through the person's space to the goal
    a, b = push.end, (s.robot.goals[0].x, s.robot.goals[0].y)
    mid = (4.4, 2.1)
    pts = np.array([a, mid, b])
    length = float(np.hypot(*np.diff(pts, axis=0).T).sum())
    straight = Component(Kind.TRANSIT_AFTER, pts, length, length)
    comps = [push if c.kind == Kind.PUSH else c for c in plan.components[:-1]] + [straight]
    plan = dataclasses.replace(plan, components=comps)
    assert _intrusions(plan, [_seen(h)], s.robot.radius) == ["h1"]
    preds = predictions_of(k, aware.config.human_horizon_s)
    kp = aware.planning_knowledge(k, preds, s.robot.start, bodies=True)
    rows = aware.space.rows(list(preds), s.robot.radius)
    out = aware._comfortable(plan, kp, preds, rows, s.robot.start)
    leg = out.components[-1]
    assert leg.kind == Kind.TRANSIT_AFTER
    assert np.allclose(leg.points[0], a, atol=0.08) and np.allclose(leg.points[-1], b, atol=1e-9)
    assert _intrusions(out, [_seen(h)], s.robot.radius) == [] and out.blocked_by == ()
    # the pushed box is where the push left it: the new leg keeps the robot off it
    moved = shapely.affinity.translate(box.polygon, push.end[0] - push.start[0], 0.0)
    line = shapely.LineString(leg.points)
    assert line.distance(moved) >= s.robot.radius - 1e-6


def test_the_choice_of_obstacle_pays_people_no_push_sweeps_a_persons_space() -> None:
    """Two doors, a box in each; a person stands east of door a, where pushing box a
    through would sweep it across their personal space. The action evaluation sees
    people (``human_actions``, the default): the plan moves box b instead (or a push
    of a that keeps out of their space); with ``human_actions=false`` only the transit
    legs are re-routed and the cheaper push of a crosses their space."""
    walls = [
        Wall("w1", rect(2.9, 0.0, 3.1, 0.9)),
        Wall("w2", rect(2.9, 1.9, 3.1, 3.1)),
        Wall("w3", rect(2.9, 4.1, 3.1, 5.0)),
    ]
    boxes = {
        "a": Obstacle("a", "box", rect(2.8, 0.95, 3.2, 1.85)),
        "b": Obstacle("b", "box", rect(2.8, 3.15, 3.2, 4.05)),
    }
    s0 = make_scenario(
        (7.0, 5.0), walls, boxes.values(), start=Pose(0.8, 1.4, 0.0),
        goals=(Pose(6.2, 1.4, 0.0),), radius=0.3,
    )  # fmt: skip
    h = HumanSpec("h1", 0.25, (4.0, 0.4))
    s = _with_people(s0, h)
    space = personal_space_polygon(_seen(h))

    def sweep_crosses(spec: str) -> bool:
        k = knowledge_of(s)
        k.humans = {"h1": _seen(h)}
        plan = make_planner(spec, s).make_plan(k, s.robot.start, s.robot.goals[0])
        assert plan.found and plan.action is not None
        poly = boxes[plan.obstacle_id].polygon
        ux, uy = plan.action.direction
        d = plan.push_distance
        end = shapely.affinity.translate(poly, ux * d, uy * d)
        return bool(shapely.convex_hull(shapely.union(poly, end)).intersects(space))

    assert not sweep_crosses("snamo")
    assert sweep_crosses("snamo:human_actions=false")


def test_the_planner_keeps_its_way_off_where_it_last_saw_people_the_guard_places_them_now() -> None:
    """The planner's predictions (``predictions_of``: its people layer and the guard's
    re-plan check) start at each sighting as it is, however old (the robot keeps its way
    off where it last saw people walk); the guard's (``sighting_age``, ``stale``) walk a
    sighting on to now, at most the 3 s horizon, and leave out a walker unseen longer
    than that, not someone standing. Two rules on purpose, each in one place: the
    guard's for the planner as well was measured no better (docs/design.md, "People-aware
    planning and acting")."""
    from types import SimpleNamespace

    from snamo.people.predict import sighting_age, stale
    from snamo.planners.people import predictions_of

    seen = {
        "w1": SeenHuman("w1", (2.0, 1.0), (1.0, 0.0), 0.25, 10.0),  # 1.5 s ago
        "w2": SeenHuman("w2", (5.0, 5.0), (0.0, -0.8), 0.25, 2.0),  # 9.5 s ago
        "s": SeenHuman("s", (8.0, 2.0), (0.0, 0.0), 0.3, 0.0),  # standing, 11.5 s ago
    }
    k = SimpleNamespace(humans=seen, walls={})
    got = {p.id: p for p in predictions_of(k, 3.0)}
    assert {i: p.now for i, p in got.items()} == {
        "s": (8.0, 2.0),
        "w1": (2.0, 1.0),
        "w2": (5.0, 5.0),
    }
    assert got["w1"].points[-1] == pytest.approx((5.0, 1.0))  # 3 s on from the sighting
    assert [i for i, h in seen.items() if stale(h, 11.5, 3.0)] == ["w2"]
    assert sighting_age(seen["w1"], 11.5, 3.0) == pytest.approx(1.5)
    assert sighting_age(seen["s"], 11.5, 3.0) == pytest.approx(3.0)
