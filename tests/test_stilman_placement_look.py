"""Select-connect looks before a push into a taboo zone over unobserved space (issue 21).

On ``gen-r4-o20-10x10-s0-47.yaml`` (goal 0) many-move S-NAMO's select-connect planned
a transfer of box_3 3.35 m east into a taboo zone, its end placement never observed.
The executor stops such a push before the box enters the zone (``unobserved
placement``, the rule of :mod:`snamo.planners.lookahead`), and select-connect, knowing
no more there, planned the same transfer again from where the robot stood: 166
re-plans, the goal lost on the 200-plan limit. The plan's first move now looks first
where a look sees the end placement, as the one-move planner's push does, and is no
move when no look does and the executor would refuse its first step
(:func:`snamo.planners.stilman.moves.unobserved_ends`,
:data:`~snamo.planners.stilman.PLACEMENT_LOOK`): reached in 35 plans.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from shapely.geometry import Polygon

import snamo.planners.stilman as stilman
from snamo.geometry import Pose
from snamo.importers import load_any
from snamo.planners.stilman.manip import Transfer
from snamo.planners.stilman.moves import push_segments
from snamo.sim.simulator import SimOptions, Simulation

WORLD = Path(__file__).parent / "data" / "study" / "gen-r4-o20-10x10-s0-47.yaml"
PLANS = 60  # the fixed run takes 35 plans; the loop would take them all


def _goal_0(monkeypatch: pytest.MonkeyPatch, look: bool) -> dict[str, object]:
    monkeypatch.setattr(stilman, "PLACEMENT_LOOK", look)
    s = load_any(WORLD)
    r = s.robots[0]
    s = dataclasses.replace(s, robots=(dataclasses.replace(r, goals=r.goals[:1]),))
    opts = SimOptions(max_plans_per_goal=PLANS, diagnose=False)
    g = Simulation(s, "snamo:max_moves=0", 0, opts).run().report.goals[0]
    return {"reached": g.reached, "reasons": dict(g.replan_reasons), "plans": g.plans}


def test_select_connect_looks_before_a_push_into_a_zone(monkeypatch: pytest.MonkeyPatch) -> None:
    got = _goal_0(monkeypatch, True)
    assert got["reached"], got
    assert got["reasons"].get("unobserved placement", 0) <= 1, got  # type: ignore[union-attr]


def test_the_push_segments_carry_the_obstacle_to_its_release() -> None:
    """The executor's translations of a transfer, with a turn between them: each starts
    where the held obstacle was carried (rigidly, turned about the robot's centre)."""
    box = Polygon([(1.0, -0.2), (1.4, -0.2), (1.4, 0.2), (1.0, 0.2)])
    poses = [Pose(0.0, 0.0, 0.0), Pose(0.5, 0.0, 0.0), Pose(1.0, 0.0, 0.0),
             Pose(1.0, 0.0, 1.5707963267948966), Pose(1.0, 0.7, 1.5707963267948966)]  # fmt: skip
    t = Transfer(None, poses, box, 1.7, 1.57, 0.0, 0.0)  # type: ignore[arg-type]
    segs = push_segments(t, box)
    assert [(round(dx, 9), round(dy, 9)) for _, dx, dy, _ in segs] == [(1.0, 0.0), (0.0, 0.7)]
    first, second = segs[0][0], segs[1][0]
    assert first.equals(box)
    # after 1 m east and a quarter turn about (1, 0): the box lies north of the robot
    want = Polygon([(0.8, 1.0), (1.2, 1.0), (1.2, 1.4), (0.8, 1.4)])
    assert second.symmetric_difference(want).area < 1e-9
