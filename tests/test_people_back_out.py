"""A pass of someone standing in the way for good that does not get past (issue 22):
the robot is not left held at contact inside their personal space.

Seed 3 of bench_people with 2 people, reduced: the robot waits for h1 standing beyond
a door, takes another way round them, finds that it ends nowhere and passed them with a
plan made as if they had stepped aside (through their body): the executor's stop then
held it at contact, inside their space, for the rest of both goals (541 s of the row's
548 s in personal space). Whole runs on small halls (tests/test_people_acting.py's).
"""

from __future__ import annotations

import copy
from types import SimpleNamespace
from typing import Any

from snamo.scenario.load import scenario_from_dict
from test_people_acting import HALL, TOL, TWO_DOORS, events, intruded_steps, person, run

# Two doors at x = 5 in a 10 m x 10 m hall: door A (y 1.1-2.5, 1.4 m) on the line from
# start to goal, door B (y 8.0-9.4) far from it, closed by a crate the robot can only
# identify (unmovable) once there (it knows the walls only).
SHUFFLE: dict[str, Any] = copy.deepcopy(TWO_DOORS)
SHUFFLE["world"] = {
    "bounds": [0, 0, 10, 10],
    "walls": [
        {"id": "w_low", "polygon": [[4.8, 0], [5.2, 0], [5.2, 1.1], [4.8, 1.1]]},
        {"id": "w_mid", "polygon": [[4.8, 2.5], [5.2, 2.5], [5.2, 8.0], [4.8, 8.0]]},
        {"id": "w_high", "polygon": [[4.8, 9.4], [5.2, 9.4], [5.2, 10], [4.8, 10]]},
    ],
    "obstacles": [
        {
            "id": "box",
            "class": "crate",
            "polygon": [[4.75, 8.1], [5.25, 8.1], [5.25, 9.3], [4.75, 9.3]],
        }
    ],
}
SHUFFLE["robot"] = {**TWO_DOORS["robot"], "knows": "walls"}


def test_a_person_who_shuffles_into_the_door_is_not_passed_through() -> None:
    """d stands in door A leaving room for the robot's body (0.65 m above them) but not
    for their personal space; after human_wait_max_s the robot takes the other way round
    (door B), which ends at an unmovable crate. Meanwhile d has shuffled 0.2 m into the
    middle of the door (still standing there: 0.2 m/s, within 0.3 m of where they stood),
    so that nothing gets past their body any more. The old rule passed them anyway ("no
    way round d: passing", a plan through their body): the executor's stop held the
    robot at contact inside their space to the step limit (94 s of 150 s inside, 923
    steps stopped). Now it waits outside their space (nothing gets past), and never
    touches them."""
    d = copy.deepcopy(SHUFFLE)
    d["humans"] = [person("d", (5.0, 1.6), [(5.0, 1.6), (5.0, 1.8)], speed=0.2, waits=[22.0, 0.0])]
    r = run(scenario_from_dict(d), steps=1500)
    g = r.report.goals[0]
    ev = events(r)
    assert g.personal_space_intrusions == 0 and intruded_steps(r, 0.25) == 0
    assert sum(e.startswith("waiting for") for e in ev) == 0  # never held by the stop
    assert g.min_human_distance is not None and g.min_human_distance > 0.3
    assert not g.reached and "step limit" in (g.failure or "")
    assert any(e == "d stand(s) in the way: another way round" for e in ev)
    assert any(e == "no way round d and nothing gets past: wait" for e in ev)
    assert not any(e == "no way round d: passing" for e in ev)


def test_a_robot_held_at_contact_in_someone_s_space_backs_out_and_waits_outside() -> None:
    """The state seed 3's second goal began in: the robot at contact with d, who stands
    for good in the door (nothing gets past them), inside their personal space, its plan
    through them. The executor's stop holds it (the next step would touch d), and the
    guard lets a robot inside someone's space only move away, which its plan never does:
    before, it stayed there, inside their space, for the whole run (40 s of 40 s). Held
    for back_out.HELD_S, it backs out to a spot outside their space and waits there, and
    waits on outside (nothing gets past them); it never touches them."""
    d = copy.deepcopy(HALL)
    d["robot"]["start"] = [4.5, 2.0, 0]  # touching d (0.25 + 0.25 m)
    d["humans"] = [person("d", (5.0, 2.0))]
    r = run(scenario_from_dict(d), steps=400)
    g = r.report.goals[0]
    ev = events(r)
    assert g.personal_space_time_s < 10.0  # the start inside, the hold, the way out
    assert any(e == "held in the personal space of d: back out and wait" for e in ev)
    assert any(e == "d stand(s) in the way and nothing gets past: wait" for e in ev)
    assert not g.reached
    last = SimpleNamespace(trace=SimpleNamespace(steps=r.trace.steps[-301:]))
    assert intruded_steps(last, 0.25) == 0  # the last 30 s: waiting outside
    assert g.min_human_distance is not None and g.min_human_distance >= -TOL  # never touched
