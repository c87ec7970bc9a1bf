"""``stilman``'s widened action model (issue 21, plans of many moves): trimmed copies of
goals of the generated worlds that had no plan in the earlier action model, in
``tests/data/stilman/``:

- ``push_to_contact.yaml``: the push-only box filling the doorway lets the robot pass
  once pushed 0.934 m, and a chair stops it at 0.945 m, between two push steps. A
  blocked step is now replaced by the longest clear part of it
  (``manip.PUSH_TO_CONTACT``).
- ``grasp_along_edge.yaml``: the push-only box filling the doorway can be pushed only
  from one edge, and a table stands in front of that edge's middle; a grasp near the
  edge's end is free (``manip.GRASPS_PER_EDGE``).

Each is checked at the planner (in the true world, from the robot's start), with the
widening switched off (the earlier action model: no plan), and by a run that reaches
the goal; and the push until contact against a plain reference (a fine scan of the
step with GEOS's swept footprints).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely import affinity, ops
from shapely.geometry import Polygon

import snamo.planners.stilman.chain as chain
import snamo.planners.stilman.manip as manip
from snamo.geometry import CONTACT_TOL, Pose
from snamo.importers import load_any
from snamo.planners import make_planner
from snamo.planners.context import ExactIndex
from snamo.planners.plan import Plan
from snamo.scenario.model import Scenario
from snamo.sim import run_scenario
from snamo.sim.simulator import SimOptions
from snamo.world.sweep import swept_footprint
from snamo.world.world import Obstacle
from worlds import knowledge_of, make_scenario, rect, truth_of

DATA = Path(__file__).parent / "data" / "stilman"
BUDGET = 2_000_000  # expansions: no outcome depends on the machine
#: The earlier action model's search ends without a plan within this (it runs out of
#: the budget above on push_to_contact.yaml: the release tests' floods count).
OFF_BUDGET = 10_000_000

#: (file, the switch of ``manip``, its value for the earlier action model, what moves)
CASES = [
    ("push_to_contact.yaml", "PUSH_TO_CONTACT", False, "box_2"),
    ("grasp_along_edge.yaml", "GRASPS_PER_EDGE", 1, "box_1"),
]


def plan_of(s: Scenario, budget: int = BUDGET) -> Plan:
    p = make_planner("stilman", s, expansion_budget=budget)
    return p.make_plan(truth_of(s), s.robot.start, s.robot.goals[0])


@pytest.mark.parametrize(("name", "switch", "off", "mover"), CASES)
def test_the_widened_actions_find_the_plan(name: str, switch: str, off: object, mover: str) -> None:
    plan = plan_of(load_any(DATA / name))
    assert plan.found and not plan.timed_out, plan.reason
    assert plan.obstacle_id == mover, plan.reason


@pytest.mark.parametrize(("name", "switch", "off", "mover"), CASES)
def test_the_earlier_action_model_has_no_plan(
    name: str, switch: str, off: object, mover: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(manip, switch, off)
    plan = plan_of(load_any(DATA / name), OFF_BUDGET)
    assert not plan.found and not plan.timed_out, plan.reason


@pytest.mark.parametrize(("name", "switch", "off", "mover"), CASES)
def test_stilman_runs_the_widened_plan_to_the_goal(
    name: str, switch: str, off: object, mover: str
) -> None:
    s = load_any(DATA / name)
    res = run_scenario(s, "stilman", options=SimOptions(diagnose=False), expansion_budget=BUDGET)
    g = res.report.goals[0]
    assert g.reached, (g.failure, g.failure_class)
    assert g.failed_pushes == 0 and g.pushes >= 1
    assert mover in {m.id for m in g.moved}


def test_a_push_until_contact_ends_between_two_steps(monkeypatch: pytest.MonkeyPatch) -> None:
    """The plan's transfer of box_2 is not a whole number of push steps: it ends
    against chair_3, and the simulator executed that length (the run above). Without
    chain pushes: with them, box_2 pushes chair_3 (which the robot may move) ahead of
    it instead (``tests/test_stilman_chain.py``)."""
    monkeypatch.setattr(chain, "CHAIN_PUSH", False)
    s = load_any(DATA / "push_to_contact.yaml")
    plan = plan_of(s)
    steps = plan.push_distance / make_planner("stilman", s).config.push_step
    assert abs(steps - round(steps)) > 1e-3, plan.push_distance


# -- push until contact against a plain reference ----------------------------------------


def _search(held: Polygon, others: list[Polygon], yaw: float) -> tuple[manip.ManipSearch, Pose]:
    """A manipulation search of ``held`` among ``others``, its grasp on the edge whose
    outward normal points away from ``yaw`` (the robot faces along ``yaw``)."""
    obs = [Obstacle("held", "box", held)] + [
        Obstacle(f"o{i}", "box", p) for i, p in enumerate(others)
    ]
    k = knowledge_of(make_scenario((10.0, 10.0), (), obs))
    index = ExactIndex(k, 0.3)
    ms = manip.ManipSearch(index, index.obstacle_index("held"), 0.3, 0.05,
                           math.radians(15.0), 2.0, 1.0, True, True, lambda: False)  # fmt: skip
    g = min(
        manip.grasps(held, 0.3, 0.01, 1),
        key=lambda g: abs(math.remainder(g.pose.yaw - yaw, 2 * math.pi)),
    )
    sv = manip.shrunk_vertices(held)
    v = np.asarray(held.exterior.coords, dtype=np.float64)[:-1]
    ms._helds = [ms._held(g, v, sv)]
    return ms, g.pose


def _clear_reference(
    held: Polygon, others: list[Polygon], pose: Pose, sign: float, t: float
) -> bool:
    """Is a translation of ``t`` (forwards, or backwards for ``sign`` -1) of the robot
    at ``pose`` holding ``held`` clear: GEOS's swept footprint of the held obstacle
    (shrunk by the contact tolerance) meets none of ``others``, the robot's swept disc
    none either, as the executor checks a push step."""
    dx, dy = sign * t * math.cos(pose.yaw), sign * t * math.sin(pose.yaw)
    sweep = swept_footprint(held, dx, dy)
    path = shapely.linestrings([pose.xy, (pose.x + dx, pose.y + dy)])
    return not any(sweep.intersects(o) or path.distance(o) < 0.3 - CONTACT_TOL for o in others)


@settings(derandomize=True, max_examples=40, deadline=None)
@given(
    gap=st.floats(0.0, 0.05),
    side=st.floats(-0.4, 0.4),
    tilt=st.floats(-0.6, 0.6),
    yaw_i=st.integers(0, 3),
    pull=st.booleans(),
)
def test_push_until_contact_matches_a_fine_scan(
    gap: float, side: float, tilt: float, yaw_i: int, pull: bool
) -> None:
    """The contact length is clear by the executor's rule, and the reference finds a
    blocked length within the search's resolution past it."""
    held = rect(4.6, 4.6, 5.4, 5.4)
    yaw = yaw_i * math.pi / 2.0
    sign = -1.0 if pull else 1.0
    # a block ``gap`` past the held obstacle (pushing) or past the robot (pulling),
    # tilted, shifted sideways
    ux, uy = math.cos(yaw) * sign, math.sin(yaw) * sign
    lead = 0.4 + 1e-3 if not pull else 0.4 + 0.31 + 0.3
    cx, cy = 5.0 + ux * (lead + gap + 0.2), 5.0 + uy * (lead + gap + 0.2)
    cx, cy = cx - uy * side, cy + ux * side
    block = affinity.rotate(rect(cx - 0.2, cy - 0.2, cx + 0.2, cy + 0.2), tilt,
                                    use_radians=True)  # fmt: skip
    ms, pose = _search(held, [block], yaw)
    step = 0.05
    if _clear_reference(held, [block], pose, sign, step):
        return  # the whole step is clear: no contact to find
    n = manip._Node(0.0, 0, pose.x, pose.y, pose.yaw, 0)
    t = ms._to_contact(n, sign)
    res = step / manip.CONTACT_SPLITS**manip.CONTACT_PASSES
    if t > 0.0:
        assert _clear_reference(held, [block], pose, sign, t)
    scan = np.linspace(t, min(step, t + res), 9)[1:]
    assert not all(_clear_reference(held, [block], pose, sign, float(x)) for x in scan)


@settings(derandomize=True, max_examples=40, deadline=None)
@given(
    w=st.floats(0.1, 1.5),
    h=st.floats(0.1, 1.5),
    angle=st.floats(-math.pi, math.pi),
    per_edge=st.integers(1, 7),
)
def test_grasps_along_an_edge_face_it_from_outside(
    w: float, h: float, angle: float, per_edge: int
) -> None:
    """Every grasp's disc is ``clearance`` from the obstacle, its nearest point on the
    grasp's edge at least ``GRASP_END_MARGIN`` from the edge's ends (the middle when
    the edge is too short), the robot facing the edge (heading along the push
    direction, the edge's inward normal); per edge the middle first, at most
    ``per_edge`` grasps, all distinct."""
    poly = affinity.rotate(rect(0.0, 0.0, w, h), angle, use_radians=True)
    r, clearance = 0.3, 0.01
    gs = manip.grasps(poly, r, clearance, per_edge)
    ring = shapely.get_coordinates(poly.exterior)
    edges = sorted({g.edge for g in gs})
    assert edges == [0, 1, 2, 3]
    v = manip.ccw_vertices(poly)
    for e in edges:
        mine = [g for g in gs if g.edge == e]
        assert mine[0].slot == 0 and mine[0].offset == 0.0
        assert len(mine) <= per_edge and len({g.offset for g in mine}) == len(mine)
        a, b = v[e], v[(e + 1) % len(v)]
        length = float(np.hypot(*(b - a)))
        for g in mine:
            p = shapely.Point(g.pose.x, g.pose.y)
            assert abs(poly.distance(p) - (r + clearance)) < 1e-9
            near = ops.nearest_points(poly.exterior, p)[0]
            t = float(np.dot([near.x - a[0], near.y - a[1]], (b - a) / length))
            assert min(t, length - t) >= min(manip.GRASP_END_MARGIN, length / 2) - 1e-9
            nx, ny = g.normal
            assert abs(math.cos(g.pose.yaw) - nx) < 1e-9 and abs(math.sin(g.pose.yaw) - ny) < 1e-9
            # the push direction points into the obstacle, across the edge
            assert poly.contains(shapely.Point(near.x + 1e-3 * nx, near.y + 1e-3 * ny))
    assert len(ring) == 5
