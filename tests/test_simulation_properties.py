"""Property tests of whole runs on random worlds: the safety invariant holds, S-NAMO
keeps its two promises exactly as stated in docs/design.md ("The promises"), runs
are deterministic."""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from random_worlds import random_scenario
from snamo.geometry import CONTACT_TOL
from snamo.scenario.model import Scenario
from snamo.sim import run_scenario
from snamo.sim.report import FAILURE_CLASSES
from snamo.sim.simulator import RunResult, SimOptions

OPTS = SimOptions(max_steps_per_goal=3000, max_plans_per_goal=40)


def intrudes(poly: shapely.Geometry, zones: list[shapely.Geometry]) -> bool:
    """Is ``poly`` in a taboo zone (shrunk by the contact tolerance, does it meet one)?"""
    shrunk = poly.buffer(-CONTACT_TOL, join_style="mitre")
    return any(shrunk.intersects(z) for z in zones)


def push_episodes(res: RunResult) -> list[tuple[int, int]]:
    """(first, last) trace-step positions of each push: consecutive steps moving the same
    obstacle under the same plan."""
    out: list[tuple[int, int]] = []
    steps = res.trace.steps
    for i, s in enumerate(steps):
        if s.pushed is None:
            continue
        prev = steps[i - 1]
        if out and out[-1][1] == i - 1 and prev.pushed == s.pushed and prev.plan == s.plan:
            out[-1] = (out[-1][0], i)
        else:
            out.append((i, i))
    return out


def assert_promises(res: RunResult, white: frozenset[str], zones: list, why: object) -> None:
    """The movability and placement promises, checked on the trace and the truth."""
    steps, plans = res.trace.steps, res.trace.plans
    for first, last in push_episodes(res):
        oid = steps[first].pushed
        assert oid is not None
        # Movability: identified as white-listed before every push step, and truly so.
        for i in range(first, last + 1):
            known = steps[i - 1].known.get(oid)
            assert known is not None and known.cls in white, (why, oid, i)
        start, end = steps[first - 1].truth[oid], steps[last].truth[oid]
        if not intrudes(end, zones):
            continue
        # Placement: a push that ends in a zone was stopped before its planned end...
        plan = plans[steps[last].plan].plan
        assert plan.action is not None
        ux, uy = plan.action.direction
        d = plan.push_distance
        planned = shapely.transform(start, lambda c, ux=ux, uy=uy, d=d: c + (ux * d, uy * d))
        assert planned.symmetric_difference(end).area > 1e-6, (why, oid, "ended in a zone")
        # ... by a failed step, or by an entity learned meanwhile on the rest of the push.
        nxt = steps[last + 1] if last + 1 < len(steps) else None
        if nxt is not None and nxt.action == "failed-push":
            continue
        # the plan made right after the last push step says why the push stopped
        replan = next(p for p in plans if p.index > steps[last].plan)
        assert replan.step == steps[last].index, (why, oid, "push stopped without a re-plan")
        assert replan.reason == "push blocked", (why, oid, replan.reason)
        before, after = steps[first - 1], steps[last]
        learned = set(after.known_walls) != set(before.known_walls) or any(
            before.known.get(i) is not o for i, o in after.known.items() if i != oid
        )
        assert learned, (why, oid, "push blocked by nothing new")


def assert_trace_safe(res: RunResult, s: Scenario, why: object) -> None:
    """The safety invariant recomputed from the trace alone, not by the simulator's own
    check: at every step the robot's disc overlaps no wall and no true obstacle, and no
    obstacle's true footprint overlaps a wall or another obstacle, by more than the
    contact tolerance; the robot moves at most one step length per step; an obstacle
    moves only when the robot pushes it that step, by the robot's displacement."""
    r, eps = s.robot.radius, 1e-9
    walls = shapely.union_all([w.polygon for w in s.world.walls])
    steps = res.trace.steps
    xy = np.array([st.pose.xy for st in steps])
    d = shapely.distance(shapely.points(xy), walls)
    assert (d >= r - CONTACT_TOL - eps).all(), (why, "robot in a wall", int(np.argmin(d)))
    hop = np.hypot(*np.diff(xy, axis=0).T)
    assert (hop <= s.resolution + eps).all(), (why, "a step longer than the step length")
    groups: dict[int, list[int]] = {}
    for i, step in enumerate(steps):
        groups.setdefault(id(step.truth), []).append(i)
    for idx in groups.values():
        truth = steps[idx[0]].truth
        ids = sorted(truth)
        polys = np.array([truth[i] for i in ids], dtype=object)
        if not len(polys):
            continue
        dist = shapely.distance(shapely.points(xy[idx])[:, None], polys[None, :])
        assert (dist >= r - CONTACT_TOL - eps).all(), (why, "robot in an obstacle", idx[0])
        for a, pa in zip(ids, polys, strict=True):
            small = pa.buffer(-CONTACT_TOL, join_style="mitre")
            assert not small.intersects(walls), (why, a, "in a wall", idx[0])
            for b, pb in zip(ids, polys, strict=True):
                assert b == a or not small.intersects(pb), (why, a, b, "overlap", idx[0])
    for prev, step in itertools.pairwise(steps):
        for oid, poly in step.truth.items():
            before = prev.truth[oid]
            if poly is before or poly.equals_exact(before, 0.0):
                continue
            assert step.pushed == oid, (why, oid, "moved without a push", step.index)
            dx, dy = step.pose.x - prev.pose.x, step.pose.y - prev.pose.y
            shifted = shapely.transform(before, lambda c, dx=dx, dy=dy: c + (dx, dy))
            assert shifted.equals_exact(poly, 1e-9), (why, oid, "not moved with the robot")


# One test per planner, so that the suite's processes share them out: 80 worlds each
# (derandomized, hypothesis draws other worlds for each planner: 240 worlds in all).
@pytest.mark.parametrize("name", ["namo", "snamo", "snamo:max_moves=2"])
@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 10**6),
    knows=st.sampled_from(["walls", "nothing"]),
    occlusion=st.booleans(),
)
# A box whose outline grew when identified, after its push was planned: the end placement
# was checked on the partial outline and the true one ended 0.038 m² inside zone t0.
@example(seed=14765, knows="walls", occlusion=False)
def test_runs_are_safe_and_social(name: str, seed: int, knows: str, occlusion: bool) -> None:
    s = random_scenario(seed)
    s = replace(s, robots=(replace(s.robot, knows=knows),))
    zones = [z.polygon for z in s.world.taboo_zones]
    # A SafetyViolation or a PromiseViolation (checked at every step) fails the test.
    # The after-run diagnosis (about three quarters of a failed run's time) is checked
    # on the paper's planner; its classes are tested for every planner elsewhere
    # (tests/test_failure_class.py).
    diagnose = name == "snamo"
    res = run_scenario(s, name, options=replace(OPTS, occlusion=occlusion, diagnose=diagnose))
    g = res.report.goals[0]
    why = (seed, name, knows, occlusion)
    assert_trace_safe(res, s, why)
    if g.steps > OPTS.max_steps_per_goal:  # only to finish a push under way
        over = g.steps - OPTS.max_steps_per_goal
        assert all(st.pushed is not None for st in res.trace.steps[-over:]), why
    if name.startswith("snamo"):
        assert_promises(res, s.robot.movable_classes, zones, why)
        for m in g.moved:
            assert res.knowledge.obstacles[m.id].cls in s.robot.movable_classes
    if not g.reached:
        assert g.failure, why
        assert not diagnose or g.failure_class in FAILURE_CLASSES, why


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
    snamo = run_scenario(s, "snamo")  # a SafetyViolation or PromiseViolation fails the test
    assert all(g.taboo_intrusions == 0 for g in snamo.report.goals)
    white = s.robot.movable_classes
    assert all(
        snamo.knowledge.obstacles[m.id].cls in white for g in snamo.report.goals for m in g.moved
    )
