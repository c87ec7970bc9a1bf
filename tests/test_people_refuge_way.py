"""The way to a refuge (issue 22, sim/refuge_way.py): checked at every step, and never
cut so close to a wall that the executor's steps touch it.

Whole runs on small halls (tests/test_people_acting.py's), and the exact check of a
refuge's straight pieces (sim/back_out.py's ``_clear``) on the geometry of the seed
that showed the bug.
"""

from __future__ import annotations

import contextlib
import copy
import math
from typing import Any

import shapely
from hypothesis import example, given, settings
from hypothesis import strategies as st

from snamo.scenario.load import scenario_from_dict
from snamo.sim import back_out
from snamo.sim.motion import step_towards
from snamo.sim.simulator import SimOptions, Simulation
from test_people_acting import HALL

# Seed 9 of bench_people with 5 people, asking (at d76a889's parent): a wall's corner at
# (5.0, 4.14), a robot of radius 0.3 and the refuge's straight piece the robot drove.
CORNER: dict[str, Any] = copy.deepcopy(HALL)
CORNER["world"] = {
    "bounds": [0, 0, 10, 6],
    "walls": [{"id": "w", "polygon": [[0.2, 4.14], [5.0, 4.14], [5.0, 4.28], [0.2, 4.28]]}],
    "obstacles": [],
}
CORNER["robot"] = {**HALL["robot"], "radius": 0.3, "start": [5.325, 4.075, 0]}


def _sim() -> Simulation:
    return Simulation(scenario_from_dict(CORNER), "snamo", 0, SimOptions(max_steps_per_goal=10))


def _steps_touch(sim: Simulation, ax: float, ay: float, bx: float, by: float) -> bool:
    """Does the executor, driving from a to b in its steps, touch the true world?"""
    x, y, done = ax, ay, False
    while not done:
        nx, ny, done = step_towards(x, y, bx, by, sim.step_length)
        if sim.truth_index.hits_disc(shapely.linestrings([(x, y), (nx, ny)]), None):
            return True
        x, y = nx, ny
    return False


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.floats(5.2, 5.5), st.floats(3.9, 4.1), st.floats(4.9, 5.4), st.floats(3.7, 4.0))
@example(5.325, 4.075, 5.175, 3.875)  # the seed's piece (its points rounded)
@example(5.3820892016152095, 4.072864252617611, 5.138101873964103, 3.8648164913120726)
def test_a_refuge_piece_the_exact_check_accepts_is_driven_without_touching(
    ax: float, ay: float, bx: float, by: float
) -> None:
    """Every straight piece of a refuge's way that the exact check accepts is driven, in
    the executor's steps, without touching a wall. The check accepted the seed's piece,
    0.299000 from the corner (radius less the contact tolerance), and a step along it
    came 0.29899999 from it: the safety check stopped the run (SafetyViolation, "the
    plan drives into known wall"). The second example is such a piece (a piece 0.299
    from the corner, found by search)."""
    sim = _sim()
    if back_out._clear(sim, False)(ax, ay, bx, by):
        assert not _steps_touch(sim, ax, ay, bx, by)


def _head_on() -> Any:
    """The hall with test_people_acting.py's head-on walker (0.7 m/s along y = 2)."""
    d = copy.deepcopy(HALL)
    d["humans"] = [
        {"id": "w", "radius": 0.25, "start": [9.0, 2.0], "route": [[1.0, 2.0]], "speed": 0.7}
    ]
    return scenario_from_dict(d)


class _Seen(Exception):
    """The guard's decision of interest was made: the run stops there."""


def _on_the_way_when_a_walker_turns_to_the_refuge(monkeypatch: Any) -> dict[str, Any]:
    """The hall's head-on walker (test_people_acting.py: the robot gives way down, from
    (3.12, 1.97) to (3.12, 0.93)); at the first step on the way there the robot sees
    them turn, heading for (3.12, 0.6) at 1.1 m/s: going on to the refuge walks it
    into their new way, staying keeps it out of it. What the guard then does, and the
    plan's rest."""
    from snamo.people.state import SeenHuman
    from snamo.sim import people_guard

    sim = Simulation(_head_on(), "snamo", 0, SimOptions(max_steps_per_goal=300))
    seen: dict[str, Any] = {}
    decide = people_guard.PeopleGuard.decide

    def spy(self: Any, sim: Any, gi: int, goal: Any, ex: Any, g: Any) -> Any:
        there = list(self._there)
        if seen or not there or ex.current is not there[-1] or sim.pose.y > 1.95:
            return decide(self, sim, gi, goal, ex, g)
        ref = there[-1]
        w = sim.knowledge.humans["w"]
        dx, dy = ref.x - w.position[0], 0.6 - w.position[1]
        n = math.hypot(dx, dy)
        t = sim.step_index * sim.dt
        sim.knowledge.see_human(SeenHuman("w", w.position, (1.1 * dx / n, 1.1 * dy / n), 0.25, t))
        out = decide(self, sim, gi, goal, ex, g)
        seen.update(out=out, refuge=(ref.x, ref.y), left=list(ex.motions[ex.i :]), there=there)
        seen["events"] = list(sim.people_events)
        raise _Seen

    monkeypatch.setattr(people_guard.PeopleGuard, "decide", spy)
    with contextlib.suppress(_Seen):
        sim.run()
    assert seen, "the robot never gave way"
    return seen


def test_a_refuge_that_leads_into_a_walker_s_new_way_is_given_up(monkeypatch: Any) -> None:
    """On the way to a refuge, the predictions change: going on to it now walks the
    robot into a walker's space, staying does not. It stops (the rest of the way there
    leaves the plan; an event says so) instead of driving on there ("it gets there":
    the rule before, seed 2 of bench_people with 5 people drove on into a walker that
    way, where staying was outside their space)."""
    seen = _on_the_way_when_a_walker_turns_to_the_refuge(monkeypatch)
    assert not any(m is seen["there"][-1] for m in seen["left"])  # no longer going there
    assert any(e.startswith("refuge given up for") for e in seen["events"])


def test_a_move_to_a_refuge_is_held_by_personal_space_not_the_wait_margins(
    monkeypatch: Any,
) -> None:
    """On the way to a refuge (the hall's head-on walker), someone is seen standing 1 m
    beside the way, just seen (they may walk on at once: the wait rule's may-walk disc,
    1.6 m round them). The next move to the refuge keeps out of their personal space
    (0.12 m outside it): it is not held. Before, the may-walk disc held it where it
    stood, in the walker's way (seed 2 of bench_people with 5 people: 2 s held 0.43-0.75
    m inside where a walker would be, who walked into it). A move into their space
    itself is still held."""
    from snamo.people.state import SeenHuman
    from snamo.sim import people_guard

    sim = Simulation(_head_on(), "snamo", 0, SimOptions(max_steps_per_goal=300))
    seen: dict[str, Any] = {}
    decide = people_guard.PeopleGuard.decide

    def spy(self: Any, sim: Any, gi: int, goal: Any, ex: Any, g: Any) -> Any:
        there = list(self._there)
        if seen or not there or ex.current is not there[-1] or sim.pose.y > 1.95:
            return decide(self, sim, gi, goal, ex, g)
        t = sim.step_index * sim.dt
        x = sim.pose.x
        for hid, at in (("b", (x + 1.0, 1.5)), ("c", (x + 0.65, 1.5))):
            sim.knowledge.see_human(SeenHuman(hid, at, (0.0, 0.0), 0.25, t))
            self.watch.update(sim.knowledge.humans)
            seen[hid] = self._blocking(sim, ex, self._seen(sim, t), t)
            del sim.knowledge.humans[hid]
        raise _Seen

    monkeypatch.setattr(people_guard.PeopleGuard, "decide", spy)
    with contextlib.suppress(_Seen):
        sim.run()
    assert seen, "the robot never gave way"
    assert "b" not in seen["b"]  # outside their space: the refuge's move goes on
    assert "c" in seen["c"]  # into it (0.2 m inside): held
