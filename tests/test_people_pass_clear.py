"""A pass of someone standing in the way for good keeps out of their personal space
where the exact geometry leaves room (issue 22; snamo/planners/pass_clear.py), and
benchmarks/people_entries.py says of each entry who made it and how much room the
passage left."""

from __future__ import annotations

import copy
import itertools
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from snamo.planners.pass_clear import pulled_out
from snamo.scenario.load import scenario_from_dict
from snamo.sim.simulator import SimOptions, Simulation
from worlds import hall_document

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
import people_entries

SPACE = 0.45  # people.personal_space_m's default

# A 10 m x 4 m hall split by a wall with a door at x = 4.8-5.2 (tests/test_people_acting.py)
HALL: dict[str, Any] = hall_document()


def door(person_y: float, top: float = 2.7) -> Any:
    """The hall with its door's top at ``top`` and someone standing for good in it."""
    d = copy.deepcopy(HALL)
    d["world"]["walls"][1]["polygon"] = [[4.8, top], [5.2, top], [5.2, 4], [4.8, 4]]
    d["humans"] = [{"id": "d", "radius": 0.25, "start": [5.0, person_y], "route": []}]
    return scenario_from_dict(d)


def run(s: Any, planner: str = "snamo") -> tuple[Simulation, Any]:
    sim = Simulation(s, planner, 0, SimOptions(max_steps_per_goal=1500))
    return sim, sim.run()


@pytest.mark.parametrize("planner", ["snamo", "snamo:human_pass=false"])
def test_a_pass_keeps_out_of_the_space_where_the_passage_leaves_room(planner: str) -> None:
    """The door's top at 2.8 m, someone standing in it at y 1.58 (3 cm above the lower
    wall: nothing passes below them): the robot's centre may be up to 2.55 m, 0.47 m
    beyond their body, 2 cm more than their personal space, but no way avoids the space
    grown by the planner's 5 cm margin, so after 10 s of waiting the robot passes them.
    The grid's path through the door came 0.445 m from their body (one entry, 0.2 s
    inside, before pass_clear); the pass keeps out now, and never touches anyone. With
    ``human_pass=false`` that pass is taken too: it keeps out of their space."""
    _, r = run(door(1.58, top=2.8), planner)
    g = r.report.goals[0]
    assert g.reached, g.failure
    assert any(e.endswith("passing") for stp in r.trace.steps for e in stp.events)
    assert g.personal_space_intrusions == 0
    assert g.min_human_distance is not None and g.min_human_distance > SPACE - 1e-3


def test_pulled_out_keeps_out_where_there_is_room_else_leaves_the_leg() -> None:
    """A straight leg past a person 0.9 m below it (their reach 1.0 m), a wall above it
    (the exact check): 0.2 m above, the points inside move up out of their reach and
    the ends stay; 0.05 m above, no leg keeps out, and the leg is left as found."""
    pts = np.array([[0.0, 0.0], [2.0, 0.0]])
    people = [(1.0, -0.9, 1.0)]

    def wall_at(top: float) -> Any:
        def clear(ax: float, ay: float, bx: float, by: float) -> bool:
            return max(ay, by) <= top + 1e-12

        return clear

    def least(p: np.ndarray) -> float:
        dense = np.concatenate(
            [a + (b - a) * np.linspace(0, 1, 200)[:, None] for a, b in itertools.pairwise(p)]
        )
        return float(np.min(np.hypot(dense[:, 0] - 1.0, dense[:, 1] + 0.9)))

    out = pulled_out(pts, people, wall_at(0.2))
    assert out is not None
    assert np.allclose(out[0], pts[0]) and np.allclose(out[-1], pts[-1])
    assert np.all(out[:, 1] <= 0.2 + 1e-9)
    assert least(out) >= 1.0 - 3e-3  # out of their reach (its 3 mm beyond the outline)
    assert len(out) < 12  # a few straight pieces, not one per 5 cm
    assert pulled_out(pts, people, wall_at(0.05)) is None  # no room out: as found
    assert pulled_out(np.array([[0.0, 1.0], [2.0, 1.0]]), people, wall_at(2.0)) is None


def test_people_entries_names_the_pass_and_the_room_the_door_left() -> None:
    """Someone in the 1.4 m door at y 1.7: the robot's centre may be up to 2.45 m, 0.25
    m beyond their body, less than their personal space. The one entry of the run is the
    robot's, a pass, and the passage left 0.25 m (bisection on the free space); the
    entries match the report's counts (people_entries checks them). The robot had faced
    them the whole 10 s it waited (the sightings its sensors made, recorded as it ran):
    the ideal robot, with foresight or at constant velocity (they stand), could have
    kept out (by staying where it waited)."""
    sim = Simulation(door(1.7), "snamo", 0, SimOptions(max_steps_per_goal=1500))
    seen = people_entries.sightings(sim)
    r = sim.run()
    got = people_entries.entries(sim, r.trace, seen)
    g = r.report.goals[0]
    assert g.reached and g.personal_space_intrusions == len(got) == 1
    (e,) = got
    assert (e.person, e.by_person, e.kind) == ("d", False, "pass")
    assert e.max_clearance_m is not None and math.isclose(e.max_clearance_m, 0.25, abs_tol=2e-3)
    assert e.least_m <= e.max_clearance_m + 1e-3 and e.inside_s > 0.0
    assert seen["d"] == sorted(seen["d"]) and seen["d"][-1] == sim.knowledge.humans["d"].time_s
    assert (e.foresight, e.constant) == ("avoidable", "avoidable")
    assert e.foresight_s is not None and e.constant_s is not None
    assert 9.8 <= e.foresight_s <= 10.0 and e.constant_s == e.foresight_s


@settings(max_examples=60, deadline=None)
@given(
    pts=st.lists(st.tuples(st.floats(-2, 2), st.floats(-2, 2)), min_size=1, max_size=5),
    people=st.lists(
        st.tuples(st.floats(-2, 2), st.floats(-2, 2), st.floats(0.1, 1.5)), min_size=0, max_size=3
    ),
)
def test_enters_says_whether_a_polyline_comes_into_a_passed_persons_space(
    pts: list[tuple[float, float]], people: list[tuple[float, float, float]]
) -> None:
    """``pass_clear.enters`` (the guard's test of a pass under ``human_pass=false``)
    against a plain reference: the polyline sampled every 0.5 mm, its least distance to
    each person's centre against their reach less OUT_M (3 mm: their outline). Cases
    within 1 mm of the outline are left out (the sampling's own error)."""
    from snamo.planners.pass_clear import enters
    from snamo.planners.plan import Component, Kind

    xy = np.array(pts, dtype=np.float64)
    dense = [xy[0]]
    for a, b in itertools.pairwise(xy):
        n = max(1, math.ceil(math.dist(a, b) / 0.0005))
        dense += [a + (b - a) * (i / n) for i in range(1, n + 1)]
    d = np.array(dense)
    near = [float(np.min(np.hypot(d[:, 0] - x, d[:, 1] - y))) for x, y, _ in people]
    margins = [n - (r - 0.003) for n, (_, _, r) in zip(near, people, strict=True)]
    if any(abs(m) < 1e-3 for m in margins):
        return
    comp = Component(Kind.TRANSIT, xy, 0.0, 0.0)
    assert enters([comp], people) == any(m < 0 for m in margins)
