"""Steering a pushed obstacle (issue 23, item 2; docs/design.md "Pushes that can go
wrong", :mod:`snamo.sim.steering`): a push off the obstacle's centre turns it, and the
robot picks the contact offset that keeps a drifting box square to its planned push.

The limit surface's ``c`` is checked against the closed form of a square's mean
distance from its centre; the outcomes on the trace, with plain shapely."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
import shapely
from hypothesis import example, given, settings
from hypothesis import strategies as st
from shapely.geometry import box

from snamo.geometry import CONTACT_TOL
from snamo.sim.simulator import SimOptions, Simulation
from snamo.sim.steering import limit_surface_c2, offset_for_turn, offset_turn
from snamo.world.push_model import PushModel, PushNoise
from worlds import corridor_world

#: The mean distance of a unit square's points from its centre, in closed form.
SQUARE_MEAN = (math.sqrt(2.0) + math.log(1.0 + math.sqrt(2.0))) / 6.0


@pytest.mark.parametrize("side", [0.4, 0.7, 1.2])
def test_limit_surface_c_of_a_square_against_its_closed_form(side: float) -> None:
    c = math.sqrt(limit_surface_c2(box(0.0, 0.0, side, side)))
    assert c == pytest.approx(SQUARE_MEAN * side, rel=2e-3)


def test_a_push_left_of_the_centre_turns_clockwise() -> None:
    c2 = limit_surface_c2(box(0.0, 0.0, 0.7, 0.7))
    assert offset_turn(0.02, c2) < 0.0 < offset_turn(-0.02, c2)
    assert offset_turn(0.0, c2) == 0.0


@given(rate=st.floats(-3.0, 3.0), side=st.floats(0.3, 1.5))
@example(rate=1e-8, side=1.0)  # found by exploring: the root's cancellation (3.8e-8)
def test_the_offset_for_a_turn_gives_that_turn_or_the_most_within_reach(
    rate: float, side: float
) -> None:
    c2 = limit_surface_c2(box(0.0, 0.0, side, side))
    e_max = 0.25 * side
    e = offset_for_turn(rate, c2, e_max)
    assert abs(e) <= min(e_max, math.sqrt(c2)) + 1e-12
    best = abs(offset_turn(min(e_max, math.sqrt(c2)), c2))
    if abs(rate) <= best:
        assert offset_turn(e, c2) == pytest.approx(rate, abs=1e-9)
    else:
        assert abs(offset_turn(e, c2)) == pytest.approx(best) and e * rate <= 0.0


def _yaw(p: shapely.Polygon) -> float:
    """The box's yaw (degrees, its first edge's direction: the corridor's boxes start at 0)."""
    (x0, y0), (x1, y1) = list(p.exterior.coords)[:2]
    a = math.degrees(math.atan2(y1 - y0, x1 - x0))
    return (a + 45.0) % 90.0 - 45.0


def _turning_corridor(turn_deg: float) -> object:
    s = corridor_world()
    return replace(s, push_model=PushModel((("box", PushNoise(0.0, turn_deg, 0.0)),)))


def test_steering_keeps_a_turning_box_square() -> None:
    """A box whose push turns it 10 degrees per metre (sigma): re-centring only, it ends
    its push turned by degrees; steering, it ends square to within a fraction of one."""
    s = _turning_corridor(10.0)
    turned = []
    for steering in (False, True):
        opts = SimOptions(diagnose=False, steering=steering, max_steps_per_goal=400)
        res = Simulation(s, "snamo", 3, opts).run()
        assert res.report.goals[0].pushes >= 1
        turned.append(abs(_yaw(res.truth.obstacles["box_1"].polygon)))
    plain, steered = turned
    assert plain > 2.0
    assert steered < 0.3


@settings(max_examples=5)
@given(turn=st.floats(0.0, 60.0), seed=st.integers(0, 10_000), box_y=st.floats(2.35, 2.65))
@example(turn=60.0, seed=0, box_y=2.35)
def test_steering_never_breaks_the_collision_promise(turn: float, seed: int, box_y: float) -> None:
    """Steering slides the robot along the face and turns the box: in the corridor, the
    box never overlaps a wall, the bounds or the robot (plain shapely, every step)."""
    s = corridor_world()
    o = s.world.obstacles["box_1"]
    moved = replace(o, polygon=shapely.affinity.translate(o.polygon, 0.0, box_y - 2.5))
    s = replace(
        s,
        world=replace(s.world, obstacles={"box_1": moved}),
        push_model=PushModel((("box", PushNoise(0.3, turn, 0.0)),)),
    )
    opts = SimOptions(max_steps_per_goal=300, diagnose=False, steering=True)
    res = Simulation(s, "snamo", seed, opts).run()
    walls = [w.polygon for w in s.world.walls]
    x0, y0, x1, y1 = s.world.bounds
    inside = box(x0, y0, x1, y1).buffer(CONTACT_TOL)
    for step in res.trace.steps:
        p = step.truth["box_1"].buffer(-CONTACT_TOL, join_style="mitre")
        assert not any(p.intersects(w) for w in walls), step.index
        assert inside.contains(step.truth["box_1"]), step.index
        centre = shapely.points(step.pose.x, step.pose.y)
        assert p.distance(centre) >= s.robot.radius - 2 * CONTACT_TOL, step.index


def test_the_doorway_box_ends_out_of_its_zone_when_steered(tmp_path) -> None:
    """The known case (docs/benchmarks.md, "Pushes that can go wrong"): noise 3,
    ``gen-r4-o20-10x10-s0-0``, ``box_2`` pushed out of ``door_4`` to end 4.9 cm outside
    the zone and 4 mm short of a wall. Re-centring only, the drawn turn made the rest of
    the push hit the wall and the box stayed 0.76 m deep in the zone; steering keeps it
    square: robust S-NAMO ends its first goal with no box in a taboo zone."""
    from snamo.importers import load_scenario
    from snamo.worldgen import generate_files
    from snamo.worldgen.generator import parse_size

    (path,) = generate_files(4, 20, parse_size("10x10"), 0, tmp_path, count=1)
    s = load_scenario(path)
    s = replace(s, robots=(replace(s.robot, goals=s.robot.goals[:1]),))
    opts = SimOptions(diagnose=False, push_noise=3.0)
    res = Simulation(s, "snamo:robust=true:expansion_budget=2000000", 0, opts).run()
    g = res.report.goals[0]
    assert g.taboo_ends == []
    zone = next(z.polygon for z in s.world.taboo_zones if z.id == "door_4")
    assert res.truth.obstacles["box_2"].polygon.intersection(zone).area < 1e-9
    assert g.reached
