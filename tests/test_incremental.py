"""Incremental re-planning (``PlannerConfig.incremental``) plans what a from-scratch
planner plans: same found / not found, same cost within one grid step, call by call,
on the knowledge sequences of real runs; and the cost field repair kernel gives the
costs of a fresh Dijkstra."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from random_worlds import random_scenario
from snamo.geometry import Pose
from snamo.grid.frame import GridFrame
from snamo.grid.kernels import repair as kernels
from snamo.grid.search import GridSearch
from snamo.planners import make_planner
from snamo.scenario.model import Scenario
from snamo.sim.simulator import SimOptions, Simulation
from snamo.world.knowledge import Knowledge
from snamo.worldgen import generate_world
from worlds import knowledge_of

FEW = settings(
    max_examples=max(2, settings.default.max_examples // 25),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)


def _recorded_run(s: Scenario, planner: str) -> tuple[Any, list[tuple[Knowledge, Pose, Pose, Any]]]:
    """A whole run with the incremental planner, every call's inputs and plan kept."""
    sim = Simulation(s, planner, 0, SimOptions(max_plans_per_goal=12), incremental=True)
    calls: list[tuple[Knowledge, Pose, Pose, Any]] = []
    make_plan = sim.planner.make_plan

    def rec(k: Knowledge, q: Pose, g: Pose) -> Any:
        plan = make_plan(k, q, g)
        calls.append((k.copy(), q, g, plan))
        return plan

    sim.planner.make_plan = rec  # type: ignore[method-assign]
    sim.run()
    return sim.planner, calls


def _same(a: Any, b: Any, res: float) -> bool:
    return a.found == b.found and (not a.found or abs(a.cost - b.cost) <= res)


def _check_against_scratch(s: Scenario, planner: str) -> Any:
    inc, calls = _recorded_run(s, planner)
    scratch = make_planner(planner, s, incremental=False)
    assert scratch.field_cache is None and scratch.step_cache is None
    for i, (k, q, g, plan) in enumerate(calls):
        ref = scratch.make_plan(k, q, g)
        assert _same(plan, ref, s.resolution), (planner, i, str(plan), str(ref))
    return inc


@FEW
@given(
    seed=st.integers(0, 10**6),
    n=st.integers(3, 8),
    planner=st.sampled_from(["namo", "snamo"]),
)
def test_incremental_plans_equal_scratch_on_generated_runs(seed: int, n: int, planner: str) -> None:
    s = generate_world(3, n, (9.0, 7.0), seed)  # the robot knows the walls only
    inc = _check_against_scratch(s, planner)
    fc = inc.field_cache
    assert fc.exact + fc.repaired + fc.misses > 0  # the cache was consulted


def test_incremental_reuses_and_repairs_on_a_discovery_run() -> None:
    """A run that discovers obstacles: fields are repaired and step checks reused,
    and every plan still equals the from-scratch planner's."""
    s = generate_world(4, 20, (12.0, 10.0), 3)
    inc = _check_against_scratch(s, "namo")
    assert inc.field_cache.repaired > 0
    assert inc.step_cache.reused > 0


def _subset(k: Knowledge, ids: list[str]) -> Knowledge:
    out = k.copy()
    out.obstacles = {i: o for i, o in k.obstacles.items() if i in ids}
    return out


@FEW
@given(seed=st.integers(0, 10**6), planner=st.sampled_from(["namo", "snamo"]))
def test_obstacles_appearing_and_vanishing(seed: int, planner: str) -> None:
    """Knowledge that grows, then loses an obstacle (freed cells: the repair lowers
    costs; a step check near it must be redone): same plans as from scratch."""
    s = random_scenario(seed, n_boxes=4)
    full = knowledge_of(s, identified=planner == "namo")
    ids = sorted(full.obstacles)
    seq = [ids[:1], ids[:2], ids, ids[1:], ids[:1] + ids[2:], ids]
    inc = make_planner(planner, s)
    scratch = make_planner(planner, s, incremental=False)
    q, g = s.robot.start, s.robot.goals[0]
    for step, sub in enumerate(seq):
        k = _subset(full, sub)
        a, b = inc.make_plan(k, q, g), scratch.make_plan(k, q, g)
        assert _same(a, b, s.resolution), (seed, step, str(a), str(b))


@settings(max_examples=max(10, settings.default.max_examples // 4), deadline=None)
@given(seed=st.integers(0, 2**32 - 1), generations=st.integers(1, 4))
def test_repair_kernel_gives_fresh_costs(seed: int, generations: int) -> None:
    """Repaired fields equal fresh ones (same reachable cells, costs within 1e-4 m),
    and exceed them by at most 2**-19 of the cost (a cell that kept its cost is not
    lowered for less: see ``kernels._REPAIR_REAL``)."""
    rng = np.random.default_rng(seed)
    nx, ny = (int(v) for v in rng.integers(4, 50, 2))
    res = 0.05
    frame = GridFrame.from_bounds((0.0, 0.0, nx * res, ny * res), res)
    search = GridSearch(frame)
    occ = (rng.random(frame.shape) < rng.uniform(0.0, 0.35)).astype(np.int16)
    gx, gy = int(rng.integers(0, frame.nx)), int(rng.integers(0, frame.ny))
    occ[gy, gx] = 0
    field = np.array(search.cost_field(occ, (gx, gy)), dtype=np.float32).reshape(-1)
    for _ in range(generations):
        new = occ.copy()
        for _ in range(int(rng.integers(1, 12))):
            x, y = int(rng.integers(0, frame.nx)), int(rng.integers(0, frame.ny))
            w, h = (int(v) for v in rng.integers(1, 5, 2))
            new[y : y + h, x : x + w] = 0 if rng.random() < 0.35 else 1
        new[gy, gx] = 0
        changed = np.flatnonzero((occ != 0).ravel() != (new != 0).ravel()).astype(np.int64)
        assert kernels.repair_field_kernel(new, field, changed, res, 10**9) >= 0
        occ = new
        fresh = search.cost_field(occ, (gx, gy)).reshape(-1)
        finite = np.isfinite(fresh)
        assert np.array_equal(finite, np.isfinite(field))
        assert np.all(field[finite] <= fresh[finite] * (1.0 + 2.0**-18))
        assert np.all(np.abs(fresh[finite] - field[finite]) <= 1e-4)


def test_repair_touches_only_the_cells_whose_cost_changed() -> None:
    """Unblocking one cell in an open room lowers the costs of a thin wedge behind
    it: the repair pops about that many cells, not every cell behind it (equal-cost
    paths are everywhere on a grid; a rounding-sized "improvement" must not ripple:
    before the fix this repair popped 10208 cells for 298 changed)."""
    res = 0.05
    frame = GridFrame.from_bounds((0.0, 0.0, 10.0, 10.0), res)
    search = GridSearch(frame)
    occ = np.zeros(frame.shape, np.int16)
    occ[100, 100] = 1
    field = np.array(search.cost_field(occ, (5, 5)), dtype=np.float32).reshape(-1)
    old = field.copy()
    occ[100, 100] = 0
    changed = np.array([100 * frame.nx + 100], dtype=np.int64)
    pops = kernels.repair_field_kernel(occ, field, changed, res, 10**9)
    fresh = search.cost_field(occ, (5, 5)).reshape(-1)
    assert np.all(np.abs(fresh - field) <= 1e-4)
    lowered = int(np.sum(old - fresh > 1e-6))
    assert lowered > 50  # the wedge is there
    assert pops <= 2 * lowered + 16


def test_repair_kernel_gives_up_beyond_its_work_cap() -> None:
    res = 0.1
    frame = GridFrame.from_bounds((0.0, 0.0, 3.0, 3.0), res)
    search = GridSearch(frame)
    occ = np.zeros(frame.shape, np.int16)
    field = np.array(search.cost_field(occ, (0, 0)), dtype=np.float32).reshape(-1)
    occ[1, :] = 1  # a wall cutting off almost everything: the whole field changes
    occ[1, -1] = 0
    changed = np.flatnonzero(occ.ravel()).astype(np.int64)
    assert kernels.repair_field_kernel(occ, field, changed, res, 10) == -1
    assert math.isfinite(float(field[0]))


def test_failed_goal_is_answered_while_nothing_new_is_known() -> None:
    from snamo.planners.plan import Plan
    from snamo.sim.validity import FailedGoals

    s = random_scenario(3)
    k = knowledge_of(s)
    q, g = s.robot.start, s.robot.goals[0]
    failed = Plan(reason="no plan found")
    memo = FailedGoals()
    assert memo.known(g, q, k) is None
    memo.record(g, q, k, failed)
    assert memo.known(g, q, k.copy()) is failed  # a copy knows the same
    assert memo.known(g, Pose(q.x + 0.1, q.y, q.yaw), k) is None  # moved since
    grown = k.copy()
    oid = next(iter(grown.obstacles))
    o = grown.obstacles[oid]
    grown.obstacles[oid] = type(o)(o.id, o.polygon.buffer(0.01), o.cls)  # learned more
    assert memo.known(g, q, grown) is None
    nav = make_planner("navigation", s).make_plan(k, q, g)
    memo.record(g, q, k, nav)  # a plan found replaces the failure; a new failure is kept
    assert (memo.known(g, q, k) is None) == nav.found


def test_kept_path_is_dropped_when_a_corner_of_a_diagonal_move_is_blocked() -> None:
    from shapely.geometry import Polygon

    from snamo.grid.search import GridPath
    from snamo.planners.step_cache import PathCache

    cache, poly = PathCache(), Polygon([(0, 0), (1, 0), (1, 1)])
    cells = np.array([[0, 0], [1, 1], [2, 1]], np.int32)
    cache.start(1, 0, [])
    cache.put(("o", 0.0, 0.0), poly, GridPath((math.sqrt(2.0) + 1.0) * 0.1, cells))
    occ = np.zeros((3, 3), np.int16)
    assert cache.get(("o", 0.0, 0.0), poly, occ, 0.1) is not None
    occ[0, 1] = 1  # the corner (1, 0) of the move (0, 0) -> (1, 1): no corner cutting
    assert cache.get(("o", 0.0, 0.0), poly, occ, 0.1) is None
    occ[0, 1] = 0
    cache.start(2, 2, [(2, 2, 2, 2, 2)])  # a cell freed next to the path could shorten it
    assert cache.get(("o", 0.0, 0.0), poly, occ, 0.1) is None
    cache.start(3, 2, [(2, 60, 60, 61, 61)])  # freed far away: the path stays shortest
    assert cache.get(("o", 0.0, 0.0), poly, occ, 0.1) is not None


def test_nested_calls_keep_step_checks_and_plan_as_from_scratch() -> None:
    """Many-move S-NAMO's nested calls (the world after a first move) keep their push
    step checks from one to the next (the nested step cache, synchronised to each
    nested world): the same plans as from scratch, call after call, on worlds of
    tests/test_reference_many.py that need two moves or have no plan at all."""
    from random_worlds import small_world
    from test_reference_oracle import knowledge_for

    reused = 0
    for seed, n in ((11, 4), (111, 2), (3, 4), (21, 2)):
        s = small_world(seed, n)
        k = knowledge_for(s, "everything", seed)
        q, g = s.robot.start, s.robot.goals[0]
        inc = make_planner("snamo:max_moves=2", s, incremental=True)
        scratch = make_planner("snamo:max_moves=2", s, incremental=False)
        assert scratch.nested_step_cache is None
        for _ in range(2):  # the second call starts from the nested checks kept
            a, b = inc.make_plan(k.copy(), q, g), scratch.make_plan(k.copy(), q, g)
            assert _same(a, b, s.resolution), (seed, n, str(a), str(b))
        reused += inc.nested_step_cache.reused
    assert reused > 0  # nested calls were answered from the cache
