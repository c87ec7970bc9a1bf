"""Which refuge the robot takes when none keeps out of a walker's way (issue 22,
``sim/give_way.py``'s :func:`~snamo.sim.give_way.refuge`).

A walker comes straight at a robot on an open floor, faster than it drives: no spot
within reach keeps the robot out of their predicted space for the whole horizon. The
largest least margin alone (the rule before) took a spot ahead of the walker and aside,
whose course stays inside their space at every sample time (they overtake it slowly);
a course across their way is inside only until they have passed. A standing person's
space does not pass: beside them the rule is the largest margin, as before.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from snamo.grid.frame import GridFrame
from snamo.people.predict import predict
from snamo.sim import give_way
from snamo.sim.people_watch import Person

SPACE, FRONT = 0.45, 1.0  # the defaults of people: personal_space_m, front_time_s
RADIUS, SPEED, HORIZON = 0.3, 0.5, 3.0  # the robot's radius, speed (m/s), look-ahead (s)
FRAME = GridFrame(0.0, 0.0, 0.05, 200, 120)  # 10 m x 6 m, free
ROBOT = (5.0, 3.0)


def _refuge(person: Person) -> tuple[Any, give_way.Samples, float]:
    smp = give_way.samples([predict(person, HORIZON)], HORIZON)
    here = np.repeat([ROBOT], len(smp.times), axis=0)
    stay = give_way.least(give_way.margins(here, RADIUS, smp, SPACE, FRONT))
    occ = np.zeros(FRAME.shape, np.int16)
    got = give_way.refuge(
        occ, FRAME, ROBOT, RADIUS, smp, SPACE, FRONT, SPEED, lambda *a: True, stay
    )  # fmt: skip
    return got, smp, stay


def _inside(path: np.ndarray, smp: give_way.Samples) -> np.ndarray:
    """Per sample time after now: is the course to the end of ``path`` inside their space?"""
    m = give_way.margins(give_way.course(path, smp.times, SPEED), RADIUS, smp, SPACE, FRONT)
    return (m[:, 0, 1:] < 0.0).any(axis=0)  # type: ignore[no-any-return]


def test_a_walker_coming_straight_at_the_robot_is_given_way_across_their_way() -> None:
    """Walker at 1 m/s from 2 m away (their space already touches the robot): the
    refuge's course leaves their space before the horizon ends (out for its last 0.6 s)
    and steps across their way. Before: the spot (5.62, 3.72), ahead of them and aside,
    whose course is inside their space at all 15 sample times."""
    got, smp, stay = _refuge(Person("w", (3.0, 3.0), (1.0, 0.0), 0.25))
    assert got is not None and got.margin > stay  # better than staying put
    inside = _inside(got.path, smp)
    assert not inside[-3:].any()  # out of their space for the last 0.6 s
    assert inside.sum() <= len(inside) - 3 and got.inside == inside.sum()
    # across their way: off their track by their space's reach beside them
    assert abs(got.path[-1][1] - 3.0) >= 0.25 + SPACE + RADIUS - 1e-9


@pytest.mark.parametrize("start", [(4.6, 3.2), (5.4, 2.6), (4.7, 2.7)])
def test_beside_a_standing_person_the_refuge_is_the_largest_margin(
    start: tuple[float, float], monkeypatch: Any
) -> None:
    """A standing person (their space does not pass), the robot inside their space so
    that no spot keeps out over the whole horizon: the refuge is the one of the largest
    margin alone (the sample-time count switched off), not the one inside at the fewest
    sample times (another spot at each of these starts)."""
    got, _, _ = _refuge(Person("s", start, (0.0, 0.0), 0.25))
    monkeypatch.setattr(give_way, "inside_samples", lambda m: np.zeros(m.shape[1], int))
    old, _, _ = _refuge(Person("s", start, (0.0, 0.0), 0.25))
    assert (got is None) == (old is None)
    if got is not None:
        assert np.array_equal(got.path, old.path) and got.margin == old.margin
        assert got.inside == 0
