"""The way to a refuge (issue 22, sim/refuge_way.py): checked at every step, and never
cut so close to a wall that the executor's steps touch it.

Whole runs on small halls (tests/test_people_acting.py's), and the exact check of a
refuge's straight pieces (sim/back_out.py's ``_clear``) on the geometry of the seed
that showed the bug.
"""

from __future__ import annotations

import copy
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
