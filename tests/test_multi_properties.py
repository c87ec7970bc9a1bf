"""Property tests of multi-robot runs on random worlds (tests/multi_worlds.py): the run
ends without a safety or promise violation, the traces show no two robot discs ever
overlapping and no robot in a wall or an obstacle (checked here with our own geometry),
every run ends within its step limit, and the same seed gives the same run."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
import pytest
import shapely
from hypothesis import example, given, settings
from hypothesis import strategies as st

from multi_worlds import corridor_swap, random_multi_scenario
from snamo.geometry import CONTACT_TOL
from snamo.scenario.model import CoordinationSettings, Scenario
from snamo.sim import run_scenario
from snamo.sim.multi import MultiRunResult
from snamo.sim.simulator import SimOptions

LIMIT = 400
OPTS = SimOptions(max_steps_per_goal=LIMIT, max_plans_per_goal=30, diagnose=False)
#: Report keys that measure the machine, not the run.
CLOCK_KEYS = {"wall_time_s", "timings_s", "planning_time_s", "first_plan_time_s"}


def poses_by_tick(res: MultiRunResult, s: Scenario) -> tuple[np.ndarray, list[str]]:
    """``(T + 1, robots, 2)``: each robot's position after every tick (its last step
    with index <= t; a robot that finished stays where it ended)."""
    ids = [r.id for r in s.robots]
    last = max(st.index for rid in ids for st in res.runs[rid].trace.steps)
    out = np.full((last + 1, len(ids), 2), np.nan)
    for k, rid in enumerate(ids):
        out[0, k] = (s.robots[k].start.x, s.robots[k].start.y)
        for st_ in res.runs[rid].trace.steps:  # in order: a later record of a tick wins
            out[st_.index, k] = (st_.pose.x, st_.pose.y)
        for t in range(1, last + 1):
            if np.isnan(out[t, k, 0]):
                out[t, k] = out[t - 1, k]
    return out, ids


def segment_point_distance(a: np.ndarray, b: np.ndarray, p: np.ndarray) -> float:
    """Least distance from point ``p`` to the segment ``a``-``b``."""
    ab, ap = b - a, p - a
    den = float(ab @ ab)
    u = 0.0 if den < 1e-18 else min(1.0, max(0.0, float(ap @ ab) / den))
    return float(np.hypot(*(ap - u * ab)))


def assert_no_robot_overlap(res: MultiRunResult, s: Scenario) -> None:
    """No two discs overlap after any tick, nor while one moves: robots move in priority
    order, so robot i's step from tick t-1 to t sweeps past robot j (j > i) still at
    its pose of t-1, and robot j's step past robot i already at its pose of t."""
    pos, ids = poses_by_tick(res, s)
    radii = [r.radius for r in s.robots]
    n = len(ids)
    for t in range(pos.shape[0]):
        for i in range(n):
            for j in range(i + 1, n):
                need = radii[i] + radii[j] - CONTACT_TOL
                d = float(np.hypot(*(pos[t, i] - pos[t, j])))
                assert d >= need, (s.name, t, ids[i], ids[j], d)
                if t == 0:
                    continue
                d_i = segment_point_distance(pos[t - 1, i], pos[t, i], pos[t - 1, j])
                d_j = segment_point_distance(pos[t - 1, j], pos[t, j], pos[t, i])
                assert min(d_i, d_j) >= need, (s.name, t, ids[i], ids[j], d_i, d_j)


def assert_no_robot_in_walls_or_obstacles(res: MultiRunResult, s: Scenario) -> None:
    """Every robot disc after every tick is clear of the walls and of every obstacle at
    its place after that tick (obstacles move only in the steps that push them)."""
    pos, ids = poses_by_tick(res, s)
    walls = shapely.union_all([w.polygon for w in s.world.walls])
    polys = {i: o.polygon for i, o in s.world.obstacles.items()}
    moves: dict[int, list[tuple[str, shapely.Geometry]]] = {}
    for rid in ids:
        for st_ in res.runs[rid].trace.steps:
            if st_.pushed is not None:
                moves.setdefault(st_.index, []).append((st_.pushed, st_.truth[st_.pushed]))
    for t in range(pos.shape[0]):
        for oid, poly in moves.get(t, []):
            polys[oid] = poly
        pts = shapely.points(pos[t])
        for k, rid in enumerate(ids):
            need = s.robots[k].radius - CONTACT_TOL
            assert shapely.distance(walls, pts[k]) >= need, (s.name, t, rid, "wall")
            for oid, poly in polys.items():
                assert shapely.distance(poly, pts[k]) >= need, (s.name, t, rid, oid)
    for oid, poly in polys.items():  # the replay ends where the run ended
        assert poly.equals(res.truth.obstacles[oid].polygon), oid


def assert_bounded(res: MultiRunResult, s: Scenario) -> None:
    """Every goal ended by itself: reached, or given up for a reason that is not a limit
    (no plan, no way past a parked robot, a deadlock the static map cannot break), never
    on its step or plan limit (``LIMIT`` steps cross these rooms many times over: a goal
    that reaches it waited or re-planned without end, a livelock); the run before the
    simulator's own cap; the steps reported are the steps traced, the waits reported the
    waits traced."""
    cap = sum(LIMIT * len(r.goals) for r in s.robots)
    assert res.report.ticks < cap, (s.name, res.report.ticks)
    for r in s.robots:
        goals = res.runs[r.id].report.goals
        assert len(goals) == len(r.goals)
        assert all(g.reached or g.failure for g in goals), (s.name, r.id)
        limited = [g.failure for g in goals if g.failure and "limit" in g.failure]
        assert not limited, (s.name, r.id, limited)
        assert all(g.reached == (g.failure is None) for g in goals), (s.name, r.id)
        steps = res.runs[r.id].trace.steps
        assert sum(g.steps for g in goals) == sum(1 for x in steps if x.action != "idle")
        assert sum(g.wait_steps for g in goals) == sum(1 for x in steps if x.action == "wait")
        assert steps[-1].index <= res.report.ticks


def stable(d: Any) -> Any:
    if isinstance(d, dict):
        return {k: stable(v) for k, v in d.items() if k not in CLOCK_KEYS}
    if isinstance(d, list):
        return [stable(v) for v in d]
    return d


def fingerprint(res: MultiRunResult) -> tuple[Any, ...]:
    traces = {
        rid: [(s.index, s.pose, s.action, s.component, s.pushed, s.events) for s in r.trace.steps]
        for rid, r in res.runs.items()
    }
    return stable(res.report.to_dict()), res.events, traces


@settings(max_examples=max(4, settings.default.max_examples // 25))
@given(seed=st.integers(0, 10_000), n_robots=st.integers(2, 3), n_boxes=st.integers(0, 2))
@example(seed=1000, n_robots=3, n_boxes=2)  # a parked robot woken to step aside
@example(seed=1267, n_robots=2, n_boxes=1)  # a resumed plan vs an obstacle moved meanwhile
def test_random_runs_are_safe_and_end(seed: int, n_robots: int, n_boxes: int) -> None:
    s = random_multi_scenario(seed, n_robots, n_boxes)
    # SafetyViolation / PromiseViolation would raise here and fail the example.
    res = run_scenario(s, seed=seed, options=OPTS)
    assert isinstance(res, MultiRunResult)
    assert set(res.runs) == {r.id for r in s.robots}
    assert_bounded(res, s)
    assert_no_robot_overlap(res, s)
    assert_no_robot_in_walls_or_obstacles(res, s)


@pytest.mark.parametrize("seed", [7, 123])
def test_same_seed_same_run(seed: int) -> None:
    s = random_multi_scenario(seed, 3, 2)
    a = run_scenario(s, seed=seed, options=OPTS)
    b = run_scenario(random_multi_scenario(seed, 3, 2), seed=seed, options=OPTS)
    assert fingerprint(a) == fingerprint(b)


def test_the_trace_checks_catch_an_overlap() -> None:
    """The geometry checks above fail on a trace where a robot is moved onto another."""
    s = random_multi_scenario(7, 2, 1)
    res = run_scenario(s, seed=7, options=OPTS)
    steps = res.runs["robot_1"].trace.steps
    k = next(i for i, st_ in enumerate(steps) if st_.index > 0)
    x, y = poses_by_tick(res, s)[0][steps[k].index, 0]  # robot_0 at that tick
    steps[k] = replace(steps[k], pose=replace(steps[k].pose, x=float(x) + 0.3, y=float(y)))
    with pytest.raises(AssertionError):
        assert_no_robot_overlap(res, s)
    wall = s.world.walls[0].polygon.centroid
    steps[k] = replace(steps[k], pose=replace(steps[k].pose, x=wall.x, y=wall.y))
    with pytest.raises(AssertionError):
        assert_no_robot_in_walls_or_obstacles(res, s)


def test_the_bound_check_catches_robots_that_stay_stuck() -> None:
    """Without evasion the corridor swap's robots wait until their step limit: the check
    above fails on that run (it is not satisfied by goals that merely end)."""
    s = corridor_swap(CoordinationSettings(evade=False))
    res = run_scenario(s, seed=0, options=OPTS)
    assert isinstance(res, MultiRunResult)
    assert not any(g.reached for r in res.runs.values() for g in r.report.goals)
    with pytest.raises(AssertionError):
        assert_bounded(res, s)
