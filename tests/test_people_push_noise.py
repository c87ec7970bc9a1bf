"""People and noisy pushes together: a drift never takes a pushed obstacle into a person.

The executor checks a push step's planned sweep against people before it takes it
(a person in the way: the robot waits); a drifting push moves the obstacle off that
sweep, so the drift itself is checked with the people promise's rule and dropped when
it would touch someone (the box is pushed straight instead). Here every push is made
to drift hard to the right, towards h1 standing beside the box's path.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from snamo.importers import load_scenario
from snamo.sim.options import SimOptions
from snamo.sim.push_noise import PushDraw
from snamo.sim.simulator import Simulation

SCENARIO = """\
format: snamo/1
name: drift-towards-a-person
resolution: 0.05
world:
  bounds: [0, 0, 10.5, 4]
  walls:
    - {id: low, polygon: [[2, 0], [9, 0], [9, 1.4], [2, 1.4]]}
    - {id: high, polygon: [[2, 2.6], [9, 2.6], [9, 4], [2, 4]]}
  obstacles:
    - {id: box_1, class: box, polygon: [[4.6, 1.7], [5.2, 1.7], [5.2, 2.3], [4.6, 2.3]]}
robot:
  radius: 0.25
  start: [1, 2, 0]
  goals: [[9.8, 2, 0]]
  movable_classes: [box]
  knows: everything
humans:
  - {id: h1, radius: 0.14, start: [4.9, 1.55]}
push_model:
  box: {drift: 0.5, turn_deg: 0, slip: 0}
"""


@pytest.mark.parametrize("rate", [-1.0, -0.3])
def test_a_drift_into_a_person_is_not_taken(tmp_path: Path, rate: float) -> None:
    path = tmp_path / "drift.yaml"
    path.write_text(SCENARIO)
    # people-unaware planning (humans=false): the plan pushes the box past h1, and only
    # the executor stands between a drift and the person
    sim = Simulation(load_scenario(path), "snamo:humans=false", 0, SimOptions(push_noise=1.0))
    assert sim.push_sampler is not None
    sim.push_sampler.draw = lambda cls: PushDraw(rate, 0.0, float("inf"))  # type: ignore[method-assign]
    res = sim.run()  # a person touched would be a PromiseViolation
    g = res.report.goals[0]
    assert g.pushes >= 1 and g.push_length > 0.5
    assert g.min_human_distance is not None and g.min_human_distance > 0.0
