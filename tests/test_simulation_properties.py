"""Property tests of whole runs on random worlds: the safety invariant holds, S-NAMO
never leaves a moved obstacle in a taboo zone, runs are deterministic."""

from __future__ import annotations

from dataclasses import replace

import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from random_worlds import random_scenario
from snamo.sim.simulator import SimOptions, run_scenario

OPTS = SimOptions(max_steps_per_goal=3000, max_plans_per_goal=40)


def ended_where_planned(res, oid: str) -> bool:
    """Does obstacle ``oid`` end exactly at the placement of a plan that moved it?"""
    final = res.truth.obstacles[oid].polygon
    at_step = {st.index: st for st in res.trace.steps}  # the state when each plan was made
    for rec in res.trace.plans:
        p = rec.plan
        if p.obstacle_id != oid or p.action is None:
            continue
        start = at_step[rec.step].truth[oid]
        ux, uy = p.action.direction
        d = p.push_distance
        planned = shapely.transform(start, lambda c, ux=ux, uy=uy, d=d: c + (ux * d, uy * d))
        if planned.symmetric_difference(final).area < 1e-6:
            return True
    return False


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 10**6),
    knows=st.sampled_from(["walls", "nothing"]),
    occlusion=st.booleans(),
)
def test_runs_are_safe_and_social(seed: int, knows: str, occlusion: bool) -> None:
    s = random_scenario(seed)
    s = replace(s, robot=replace(s.robot, knows=knows))
    opts = replace(OPTS, occlusion=occlusion)
    for name in ("namo", "snamo", "snamo:max_moves=2"):
        # A SafetyViolation (robot or pushed obstacle overlapping anything) fails the test.
        res = run_scenario(s, name, options=opts)
        g = res.report.goals[0]
        assert g.steps <= OPTS.max_steps_per_goal
        if name.startswith("snamo"):
            # No moved obstacle ends in a taboo zone where a plan put it. With partial
            # knowledge a push can still be stopped halfway (a wall or obstacle not yet
            # seen on its path): the box then stays where it was stopped.
            for oid in g.taboo_intruders:
                assert not ended_where_planned(res, oid), (seed, name, knows, occlusion, oid)
            for m in g.moved:
                assert res.knowledge.obstacles[m.id].cls in s.robot.movable_classes
        if g.reached:
            assert res.trace.steps[-1].pose.distance(s.robot.goals[0]) < 1e-6


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 10**6))
def test_runs_are_deterministic(seed: int) -> None:
    s = random_scenario(seed)
    a = run_scenario(s, "snamo", options=OPTS)
    b = run_scenario(s, "snamo", options=OPTS)
    assert [st.pose for st in a.trace.steps] == [st.pose for st in b.trace.steps]
    assert a.report.totals()["steps"] == b.report.totals()["steps"]


# Generated worlds in which earlier versions failed: a plan grazing a known obstacle
# by a few millimetres (the segment joining an end point to the grid), and S-NAMO
# leaving a box in a taboo zone when a plan was invalidated in the middle of a push.
REGRESSIONS = [(3, 10, 8.0, 25), (4, 20, 10.0, 19), (4, 20, 10.0, 43), (6, 30, 12.0, 6)]


@pytest.mark.parametrize(("rooms", "n", "size", "index"), REGRESSIONS)
def test_generated_worlds_are_safe_and_social(rooms: int, n: int, size: float, index: int) -> None:
    from snamo.worldgen import generate_world

    s = generate_world(rooms, n, (size, size), 0, index=index)
    snamo = run_scenario(s, "snamo").report  # a SafetyViolation fails the test
    assert all(g.taboo_intrusions == 0 for g in snamo.goals)
    namo = run_scenario(s, "namo").report
    assert len(namo.goals) == len(snamo.goals)
