"""People-aware acting (issue 22, part B), whole runs on a small hall: outcomes on the
report's people metrics and the trace, compared with the same runs planned as if nobody
were there (``snamo:humans=false``).

The oracle of personal space is the documented outline (docs/design.md, "People"):
``r_h + personal_space_m + front_time_s * v * max(0, cos)^2``, written out here; the
runs' own metrics come from the simulator (part A), checked there against it.
"""

from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from shapely.geometry import Point, Polygon

from snamo.errors import ScenarioError
from snamo.scenario.load import scenario_from_dict
from snamo.sim.simulator import SimOptions, Simulation
from worlds import hall_document

TOL = 1e-3
SPACE, FRONT = 0.45, 1.0  # the defaults of people: personal_space_m, front_time_s

# A 10 m x 4 m hall split by a wall with a 1.4 m door at x = 5 (as tests/test_people.py).
HALL: dict[str, Any] = hall_document()


def hall(humans: list[dict[str, Any]], obstacles=(), ask: bool = False) -> Any:
    d = copy.deepcopy(HALL)
    d["humans"] = humans
    d["world"]["obstacles"] = list(obstacles)
    d["robot"]["ask_to_pass"] = ask
    return scenario_from_dict(d)


def person(hid: str, start, route=(), speed: float = 1.0, **kw: Any) -> dict[str, Any]:
    return {"id": hid, "radius": 0.25, "start": list(start), "route": [list(p) for p in route],
            "speed": speed, **kw}  # fmt: skip


def run(s: Any, planner: str = "snamo", steps: int = 1500) -> Any:
    return Simulation(s, planner, 0, SimOptions(max_steps_per_goal=steps)).run()


def space_outline(h: Any) -> Polygon:
    """The documented personal-space outline of person state ``h``."""
    vx, vy = h.velocity
    v = math.hypot(vx, vy)
    head = math.atan2(vy, vx) if v >= 0.05 else 0.0
    phi = np.linspace(0, 2 * math.pi, 256, endpoint=False)
    c = np.maximum(0.0, np.cos(phi - head))
    r = h.radius + SPACE + (FRONT * v * c * c if v >= 0.05 else 0.0)
    return Polygon(np.column_stack((h.x + r * np.cos(phi), h.y + r * np.sin(phi))))


def intruded_steps(r: Any, radius: float) -> int:
    """Steps at which the robot's disc (shrunk by the tolerance) meets someone's space."""
    n = 0
    for stp in r.trace.steps[1:]:
        disc = Point(stp.pose.x, stp.pose.y).buffer(radius - 0.01, quad_segs=64)
        n += any(disc.intersects(space_outline(h)) for h in stp.humans)
    return n


def avoided_by_aware_only(s: Any) -> Any:
    """Run ``s`` people-aware and blind: the aware robot reaches the goal with no
    intrusion (by the report and by the trace's geometry), the blind one reaches it
    but intrudes. Returns the aware run."""
    aware = run(s)
    g = aware.report.goals[0]
    assert g.reached and g.personal_space_intrusions == 0 and intruded_steps(aware, 0.25) == 0
    blind = run(s, "snamo:humans=false").report.goals[0]
    assert blind.reached and blind.personal_space_intrusions >= 1
    return aware


def events(r: Any) -> list[str]:
    return [e for stp in r.trace.steps for e in stp.events]


DOOR = person("d", (5.0, 2.0))  # stands in the door for good


def test_a_person_standing_in_the_door_the_robot_waits_outside_their_space() -> None:
    s = hall([DOOR])
    aware = run(s, steps=400)
    g = aware.report.goals[0]
    assert not g.reached and "step limit" in (g.failure or "")
    assert g.personal_space_intrusions == 0 and intruded_steps(aware, 0.25) == 0
    assert g.human_wait_s > 10.0
    # bounded waits, then re-plans (nothing gets past them: it waits on)
    assert g.replan_reasons.get("person standing in the way", 0) >= 1
    assert any("d stand(s) in the way and nothing gets past: wait" in e for e in events(aware))
    assert any("wait for d (personal space)" in e for e in events(aware))
    blind = run(s, "snamo:humans=false", steps=400)
    b = blind.report.goals[0]
    assert b.personal_space_intrusions >= 1 and intruded_steps(blind, 0.25) > 100
    assert b.min_human_distance is not None and b.min_human_distance >= -TOL  # never touched


def test_asked_to_pass_the_person_steps_aside_and_the_robot_goes_through() -> None:
    r = run(hall([DOOR], ask=True), steps=1500)
    g = r.report.goals[0]
    assert g.reached
    assert g.pass_requests >= 1
    # the person steps out of its way, not through its space, far enough that it
    # passes at once (before the aside spot's rule: 1 entry, asked twice)
    assert g.personal_space_intrusions == 0 and g.pass_requests == 1
    assert any(e.startswith("asked d to let robot_0 pass") for e in events(r))
    off = run(hall([DOOR], ask=False), steps=1500).report.goals[0]
    assert not off.reached and off.pass_requests == 0  # off by default: it never asks


def test_a_person_walking_across_is_let_by_without_intrusion() -> None:
    s = hall([person("c", (3.0, 0.4), [(3.0, 3.6)], speed=0.6)])
    avoided_by_aware_only(s)


def test_a_push_pauses_while_a_person_is_near_and_resumes() -> None:
    box = {"id": "box", "class": "box",
           "polygon": [[4.7, 1.7], [5.3, 1.7], [5.3, 2.3], [4.7, 2.3]]}  # fmt: skip
    s = hall([person("w", (6.6, 3.6), [(6.6, 0.4)], speed=0.3)], [box])
    r = run(s)
    g = r.report.goals[0]
    ev = events(r)
    assert g.reached and g.pushes >= 1
    paused = [
        i for i, stp in enumerate(r.trace.steps) if any("push paused for" in e for e in stp.events)
    ]
    assert paused, "the push never paused"
    # the push went on after the pause, and the box never entered the person's space
    assert any(stp.pushed == "box" for stp in r.trace.steps[paused[-1] :])
    for stp in r.trace.steps:
        for h in stp.humans:
            assert not stp.truth["box"].buffer(-TOL).intersects(space_outline(h))
    assert "push of box ended" in ev
    blind = run(s, "snamo:humans=false")
    assert not any("push paused for" in e for e in events(blind))


def test_runs_with_people_are_deterministic() -> None:
    s = hall([person("c", (3.0, 0.4), [(3.0, 3.6)], speed=0.6), DOOR], ask=True)
    a, b = run(s, steps=500), run(s, steps=500)
    assert [(t.pose, t.events) for t in a.trace.steps] == [
        (t.pose, t.events) for t in b.trace.steps
    ]
    assert a.report.goals[0].human_wait_s == b.report.goals[0].human_wait_s


@settings(max_examples=max(3, settings.default.max_examples // 25))
@given(
    st.floats(1.5, 8.5),
    st.floats(0.5, 3.5),
    st.floats(1.5, 8.5),
    st.floats(0.5, 3.5),
    st.sampled_from([0.0, 0.4, 1.0]),
    st.booleans(),
)
def test_people_aware_runs_never_touch_a_person(x0, y0, x1, y1, speed, ask) -> None:
    """Wherever a person stands or walks in the hall, a people-aware run never touches
    them (the people promise is checked at every step: a touch aborts the run)."""
    route = [] if speed == 0.0 else [(x1, y1)]
    h = person("p", (x0, y0), route, speed=max(speed, 0.1))
    try:
        s = hall([h], ask=ask)
    except ScenarioError:  # a start in a wall or on the robot: not a world to run
        return
    r = run(s, steps=300)
    g = r.report.goals[0]
    assert g.min_human_distance is None or g.min_human_distance >= -TOL
    assert intruded_steps(r, 0.25) <= g.personal_space_time_s / r.trace.dt + 1


def test_snamo_run_ask_to_pass_flag(tmp_path) -> None:
    import json

    from typer.testing import CliRunner

    from snamo.cli.main import app
    from snamo.scenario.write import save_scenario

    f = tmp_path / "door.yaml"
    save_scenario(hall([DOOR]), f)
    out = tmp_path / "out"
    r = CliRunner().invoke(app, ["run", str(f), "--ask-to-pass", "-q", "-o", str(out)])
    assert r.exit_code == 0, r.output
    rep = json.loads((out / "report.json").read_text())
    assert rep["options"]["ask_to_pass"] is True
    assert rep["goals"][0]["pass_requests"] >= 1 and rep["goals"][0]["reached"]


def test_a_person_who_never_moves_is_not_waited_for_until_the_step_limit() -> None:
    """Someone stands for good in the only door, leaving room for the robot's body but
    not for their personal space. The robot waits, re-plans, and after
    human_wait_max_s (10 s) of waiting for this standing person finds that no way avoids
    their personal space, and passes them (an event says so) and reaches the goal, still
    never touching anyone (the people promise runs at every step). Without the rule it
    waited to the step limit (examples/people.yaml's goal 2 once waited 2000 s; that
    example's timing no longer puts h1 in the robot's way: this is its reduction)."""
    r = run(hall([person("d", (5.0, 1.7))]), steps=1500)
    g = r.report.goals[0]
    assert g.reached, g.failure
    assert g.human_wait_s >= 10.0 - 0.1 - 1e-6  # it did wait first (the last step re-plans)
    assert g.steps < 1000
    assert g.min_human_distance is not None and g.min_human_distance > 0.0
    assert any(e.startswith("d stand(s) in the way") and e.endswith("passing") for e in events(r))


@pytest.mark.parametrize("ask", [False, True])
def test_with_human_pass_false_the_robot_never_enters_the_space_of_someone_standing_for_good(
    ask: bool,
) -> None:
    """The same door and person as above, with ``human_pass=false``: the robot never
    passes them (no pass there keeps out of their space). It waits on, looks for
    another way every human_wait_max_s (an event says it waits), and the goal ends on
    its step limit with class ``people`` and no intrusion (by the report and by the
    trace's geometry). Asking a person who yields, it is reached, the robot making no
    entry."""
    kw = {"yields": True, "yield_delay_s": 1.0} if ask else {}
    r = run(hall([person("d", (5.0, 1.7), **kw)], ask=ask), "snamo:human_pass=false", steps=600)
    g = r.report.goals[0]
    assert not any(e.endswith("passing") for e in events(r))
    if ask:  # the robot enters nobody's space (d, stepping aside, may come near it)
        assert g.reached and g.pass_requests >= 1
        assert g.personal_space_intrusions == g.personal_space_intrusions_by_person
        return
    assert g.personal_space_intrusions == 0 and intruded_steps(r, 0.25) == 0
    assert not g.reached and g.failure_class == "people"
    assert g.human_wait_s > 0.8 * g.sim_time_s  # all but the drive to the door
    waits = [e for e in events(r) if e.endswith(": wait (human_pass=false)")]
    assert waits and waits[0] == (
        "d stand(s) in the way and no pass keeps out of their personal space: "
        "wait (human_pass=false)"
    )
    assert len(waits) >= 3  # every 10 s of waiting for them, another look for a way round


def test_a_walker_coming_head_on_is_given_way_before_their_space_reaches_the_robot() -> None:
    """A walker comes through the door towards the robot, on its line, faster than it
    drives (0.7 against 0.5 m/s; their space reaches 1.15 m ahead of them). Stopping
    at the edge of their space is not enough: they walk into it. The robot looks ahead
    (sim/give_way.py) and gives way, out of their predicted track, then goes on: no
    intrusion at all, goal reached. Planned as if nobody were there, it is walked into."""
    s = hall([person("w", (9.0, 2.0), [(1.0, 2.0)], speed=0.7)])
    aware = avoided_by_aware_only(s)
    assert any(e == "give way to w" for e in events(aware))


@pytest.mark.parametrize(
    ("start", "end", "speed"),
    [((9.0, 3.6), (1.0, 0.4), 1.2), ((9.0, 3.0), (1.0, 1.0), 1.0), ((9.0, 1.0), (1.0, 3.0), 1.0)],
)
def test_a_walker_coming_through_the_door_at_a_slant_is_given_way_outside_their_space(
    start, end, speed
) -> None:
    """A fast walker crosses the hall on a slant, through the door, towards the robot:
    the robot's disc beside their front lobe is nearer the lobe than along the line of
    centres. The look-ahead measures it as the metric does (the outline polygon's
    distance): it gives way to a spot really outside their predicted space. With the
    gap along the line of centres (up to 0.25 m more there) it stopped at spots it
    thought 5 cm outside and was walked into (1 or 2 entries in each of these runs)."""
    avoided_by_aware_only(hall([person("w", start, [end], speed=speed)]))


@settings(max_examples=40, deadline=None)
@given(
    st.floats(-3, 3), st.floats(-3, 3), st.floats(-1.5, 1.5), st.floats(-1.5, 1.5),
    st.floats(0.1, 0.4),
)  # fmt: skip
@example(-0.70, -0.98, -0.73, 0.10, 0.3)  # beside a walker's front lobe (seed 2, 2 people)
@example(0.5, 1.0, 1.2, 0.0, 0.25)
def test_look_ahead_margins_are_the_documented_outline(rx, ry, vx, vy, rr) -> None:
    """give_way.margins: negative exactly when the robot disc (radius rr) at (rx, ry)
    overlaps the documented outline of a person at the origin walking at (vx, vy)
    (oracle: the outline written out, its distance to the robot's centre), and, for a
    disc outside it, its value that distance less the radius (the gap the intrusion
    metric measures): never the gap along the line to the person's centre, which beside
    a walker's front lobe is up to 0.25 m more (the look-ahead then thought the robot
    outside someone's space it was in)."""
    from snamo.people.predict import Prediction
    from snamo.sim import give_way

    p = Prediction("p", 0.25, np.array([0.0, 1.0]), np.zeros((2, 2)), (vx, vy))
    smp = give_way.samples([p], 1.0, 1.0)
    m = give_way.margins(np.array([[rx, ry], [rx, ry]]), rr, smp, SPACE, FRONT)[0, 0, 0]

    class At:
        x = y = 0.0
        radius = 0.25
        velocity = (vx, vy)

    outline = space_outline(At)
    d = Point(rx, ry).distance(outline.exterior)
    inside = outline.contains(Point(rx, ry))
    gap = (-d if inside else d) - rr  # < 0: the disc overlaps the space
    if abs(gap) > 0.02:  # off the outline by more than the oracle's polygon error
        assert (m < 0) == (gap < 0)
    if not inside and gap > -rr + 0.02 and gap < 0.9:
        # the metric's 48-vertex outline is within 1.5 cm of the oracle's
        assert m == pytest.approx(gap, abs=0.015)
    # along the ray from the person, the outline is at least this far: an upper bound
    r = math.hypot(rx, ry)
    if r > 1e-6:
        v = math.hypot(vx, vy)
        c = max(0.0, (rx * vx + ry * vy) / (r * v)) if v >= 0.05 else 0.0
        edge = 0.25 + SPACE + (FRONT * v * c * c if v >= 0.05 else 0.0)
        assert m <= r - edge - rr + 1e-9


# Two doors at x = 5 in a 10 m x 6 m hall: door A (y 0.8-2.6) on the straight line from
# start to goal, door B (y 3.8-5.2) closed by a box the robot can push out of it.
BOX_B = [[4.75, 3.9], [5.25, 3.9], [5.25, 5.1], [4.75, 5.1]]
TWO_DOORS: dict[str, Any] = {
    **HALL,
    "world": {
        "bounds": [0, 0, 10, 6],
        "walls": [
            {"id": "w_low", "polygon": [[4.8, 0], [5.2, 0], [5.2, 0.8], [4.8, 0.8]]},
            {"id": "w_mid", "polygon": [[4.8, 2.6], [5.2, 2.6], [5.2, 3.8], [4.8, 3.8]]},
            {"id": "w_high", "polygon": [[4.8, 5.2], [5.2, 5.2], [5.2, 6], [4.8, 6]]},
        ],
        "obstacles": [{"id": "box", "class": "box", "polygon": BOX_B}],
    },
    "robot": {**HALL["robot"], "start": [1, 1.7, 0], "goals": [[9, 1.7, 0]]},
}


def test_a_person_standing_in_a_door_for_good_the_robot_takes_the_other_door() -> None:
    """Issue 22's 5-people failure, reduced: someone stands for good in the door on the
    robot's way, leaving room to pass their body but not their personal space; the
    other door is closed by a box. The people-aware robot waits human_wait_max_s at the
    border of their space, then plans with it closed and pushes the box out of the
    other door: goal reached with no intrusion at all. (The rule of 3 re-plans it
    replaces passed through their personal space; planned as if nobody were there,
    the robot walks through it.)"""
    d = copy.deepcopy(TWO_DOORS)
    d["humans"] = [person("d", (5.0, 1.7))]
    s = scenario_from_dict(d)
    aware = run(s, steps=2500)
    g = aware.report.goals[0]
    ev = events(aware)
    assert g.reached, g.failure
    assert g.pushes >= 1 and g.human_wait_s >= 9.9 - 1e-6  # it waited first, then pushed
    assert any(e == "d stand(s) in the way: another way round" for e in ev)
    assert g.personal_space_intrusions == 0 and intruded_steps(aware, 0.25) == 0
    blind = run(s, "snamo:humans=false", steps=2500).report.goals[0]
    assert blind.reached and blind.personal_space_intrusions >= 1


def test_a_walker_seen_long_ago_is_not_waited_for_where_their_prediction_ends() -> None:
    """A walker the robot saw more than the prediction horizon ago is somewhere else by
    now: the guard does not wait for (or give way to) where their constant-velocity
    guess ends (seed 5 of bench_people with 5 people waited 200 s for such a ghost). A
    person seen standing, as long ago, is still taken to stand there."""
    from snamo.people.state import SeenHuman
    from snamo.sim.people_guard import PeopleGuard

    sim = Simulation(hall([]), "snamo", 0, SimOptions())
    guard = PeopleGuard(sim)
    t = 20.0
    k = sim.knowledge
    k.see_human(SeenHuman("old_walker", (3.0, 2.0), (-0.6, 0.0), 0.25, t - guard.horizon_s - 0.5))
    k.see_human(SeenHuman("new_walker", (6.0, 2.0), (-0.6, 0.0), 0.25, t - 1.0))
    k.see_human(SeenHuman("stander", (7.0, 3.0), (0.0, 0.0), 0.25, t - 60.0))
    assert [h.id for h in guard._seen(sim, t)] == ["new_walker", "stander"]
    assert [p.id for p in guard._predictions(sim, t)] == ["new_walker", "stander"]


def test_a_prediction_stops_at_a_known_wall_as_it_is_now() -> None:
    """The guard's predictions stop at the known walls; its wall union is cached. A wall
    whose known outline is replaced (the same number of walls) must replace it: the
    cache was keyed by the walls' dict and their count, and a walker's prediction went
    on stopping at the wall's old outline."""
    from shapely.geometry import Polygon

    from snamo.people.state import SeenHuman
    from snamo.sim.people_guard import PeopleGuard
    from snamo.world.world import Wall

    sim = Simulation(hall([]), "snamo", 0, SimOptions())
    guard = PeopleGuard(sim)
    t, k = 5.0, sim.knowledge
    k.see_human(SeenHuman("w", (2.0, 0.65), (1.0, 0.0), 0.25, t))  # walking east at w_low
    first = guard._predictions(sim, t)[0]
    assert float(first.points[-1, 0]) < 4.8 - 0.25 + 1e-9  # stopped before x = 4.8
    k.set_wall(Wall("w_low", Polygon([(3.8, 0), (4.2, 0), (4.2, 1.3), (3.8, 1.3)])))
    moved = guard._predictions(sim, t)[0]
    assert float(moved.points[-1, 0]) < 3.8 - 0.25 + 1e-9  # before the wall as it is now


@pytest.mark.parametrize(
    "route",
    [
        [(5.0, 2.0), (1.0, 0.6)],  # on, past the robot's side of the hall
        [(5.0, 2.0), (1.0, 2.0)],  # on, the way they came: down the robot's line
    ],
)
def test_a_person_pausing_in_the_door_is_not_waited_for_where_they_walk_on(route) -> None:
    """Issue 22's entries walkers make, reduced: a person comes through the door towards
    the robot, pauses 3 s in it, and walks on. A robot that waits at the border of a
    standing person's space is inside a walker's space the moment they start (their
    front lobe, 1 s of their walk, appears at once). The people-aware robot keeps out
    of the space a person who paused may have at once (sim/people_watch.py) and off
    the way they face: no intrusion at all, goal reached (the guard before this waited
    at the border and was walked into, once per run); planned as if nobody were
    there, it is walked into too."""
    s = hall([person("p", (7.5, 2.0), route, waits=[3.0, 0.0])])
    avoided_by_aware_only(s)


def test_the_watch_knows_who_may_walk_on_and_where() -> None:
    """sim/people_watch.py: a person seen standing (or held back below HELD of their
    pace) for under PAUSE_S since they last walked (or were first seen) may walk on;
    their space then is their body grown by (front_time_s + START_S) x their pace (the
    fastest walk seen, DEFAULT_PACE before any), and their walk on goes where they
    face, else the way they last walked."""
    from snamo.people.state import SeenHuman
    from snamo.sim import people_watch as pw

    w = pw.Watch(FRONT)
    w.update({"a": SeenHuman("a", (0.0, 0.0), (0.0, 0.0), 0.25, 0.0)})
    a0 = w.may_walk(SeenHuman("a", (0.0, 0.0), (0.0, 0.0), 0.25, 0.0))
    assert a0.radius == pytest.approx(0.25 + (FRONT + pw.START_S) * pw.DEFAULT_PACE)
    assert a0.velocity == (0.0, 0.0) and w.walk_on(a0) is None  # no facing, never walked
    w.update({"a": SeenHuman("a", (1.0, 0.0), (0.0, 0.8), 0.25, 1.0)})  # walks north
    stop = SeenHuman("a", (1.0, 0.5), (0.0, 0.0), 0.25, 2.0)
    w.update({"a": stop})
    assert w.pace("a") == pytest.approx(0.8)
    assert w.pausing(stop, 1.0 + pw.PAUSE_S - 0.1)  # since they last walked
    assert not w.pausing(stop, 1.0 + pw.PAUSE_S + 0.1)
    on = w.walk_on(stop)
    assert on is not None and on.velocity == pytest.approx((0.0, 0.8))
    faced = SeenHuman("a", (1.0, 0.5), (0.0, 0.0), 0.25, 2.5, facing=math.pi)
    w.update({"a": faced})
    on = w.walk_on(faced)
    assert on is not None and on.velocity == pytest.approx((-0.8, 0.0), abs=1e-12)
    walks = SeenHuman("a", (1.0, 0.5), (0.0, 0.8 * pw.HELD + 0.01), 0.25, 2.5)
    held = SeenHuman("a", (1.0, 0.5), (0.0, 0.8 * pw.HELD - 0.01), 0.25, 2.5)
    assert not w.pausing(walks, 2.5) and w.pausing(held, 2.5)  # held back: may speed up
    assert w.at_pace("a", (0.4, 0.0)) == pytest.approx((0.8, 0.0))  # slowed: at pace
