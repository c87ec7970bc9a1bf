"""The keys of list E are lower bounds (issue 13: "bound the iteration by the same
field bounds that already prune c3"), so pruning with them loses no plan.

- The kernel against a plain reference of what it computes (no snamo import in it).
- On the knowledge of whole generated runs, for both planners: every key of every
  candidate (from the shared field, and the tighter one from its own kept field) is
  at most the cost of the best plan moving that obstacle, as found by an
  exhaustive planner (no pruning at all) on the same inputs.
- The cost field cache derives a missing field from the nearest kept one.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from snamo.geometry import Pose
from snamo.grid.frame import GridFrame
from snamo.grid.kernels import bounds as kernels
from snamo.grid.search import GridSearch, WindowMin
from snamo.planners import make_planner
from snamo.planners.fields import FieldCache, GoalField
from snamo.sim.simulator import SimOptions, Simulation
from snamo.world.knowledge import Knowledge
from snamo.worldgen import generate_world

FEW = settings(
    max_examples=max(2, settings.default.max_examples // 25),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)


# -- the kernel against a plain reference ---------------------------------------------------
def _window_min(field: list[list[float]], x: int, y: int) -> float:
    ny, nx = len(field), len(field[0])
    return min(
        field[yy][xx]
        for yy in range(max(y - 2, 0), min(y + 2, ny - 1) + 1)
        for xx in range(max(x - 2, 0), min(x + 2, nx - 1) + 1)
    )


def _cell(v: float, origin: float, res: float, n: int) -> int:
    return math.floor(min(max((v - origin) / res, 0.0), n - 1.0))


def _reference_bound(
    rf: list[list[float]], gf: list[list[float]], q: tuple[float, float], u: tuple[float, float],
    step: float, kmax: int, res: float, goal: tuple[float, float], push_cost: float,
    start_offset: float, slack: float,
) -> float:  # fmt: skip
    """min over k of c1 + push_cost * k * step + max(|q_k - goal|, goal window - slack)."""
    ny, nx = len(rf), len(rf[0])
    c1 = start_offset + _window_min(rf, _cell(q[0], 0.0, res, nx), _cell(q[1], 0.0, res, ny))
    best = math.inf
    for k in range(1, kmax + 1):
        sx, sy = q[0] + u[0] * k * step, q[1] + u[1] * k * step
        lb = _window_min(gf, _cell(sx, 0.0, res, nx), _cell(sy, 0.0, res, ny))
        if lb == math.inf:
            continue
        c3 = max(math.hypot(sx - goal[0], sy - goal[1]), lb - slack)
        best = min(best, c1 + push_cost * k * step + c3)
    return best if math.isfinite(c1) else math.inf


@given(seed=st.integers(0, 10**6), cap=st.sampled_from([math.inf, 3.0, 8.0]))
@example(seed=0, cap=math.inf)
def test_action_bounds_kernel_matches_a_plain_reference(seed: int, cap: float) -> None:
    rng = np.random.default_rng(seed)
    nx, ny = (int(v) for v in rng.integers(3, 30, 2))
    res = 0.1
    fields = []
    for _ in range(2):
        f = (rng.random((ny, nx)) * 10.0).astype(np.float32)
        f[rng.random((ny, nx)) < rng.uniform(0.0, 0.6)] = np.inf
        fields.append(f)
    rf, gf = fields
    m = int(rng.integers(1, 12))
    qx = rng.uniform(-0.5, nx * res + 0.5, m)
    qy = rng.uniform(-0.5, ny * res + 0.5, m)
    ang = rng.uniform(0.0, 2 * math.pi, m)
    ux, uy = np.cos(ang), np.sin(ang)
    step = rng.uniform(0.05, 0.3, m)
    kmax = rng.integers(1, 40, m).astype(np.int64)
    goal = (float(rng.uniform(0, nx * res)), float(rng.uniform(0, ny * res)))
    push_cost, start_offset, slack = float(rng.uniform(1.0, 2.0)), float(rng.uniform(0, 0.1)), 0.2
    out = np.empty(m)
    kernels.action_bounds_kernel(
        rf, gf, qx, qy, ux, uy, step, kmax, 0.0, 0.0, res, goal[0], goal[1], push_cost,
        start_offset, slack, cap, out,
    )  # fmt: skip
    rfl, gfl = rf.astype(float).tolist(), gf.astype(float).tolist()
    for i in range(m):
        ref = _reference_bound(
            rfl, gfl, (qx[i], qy[i]), (ux[i], uy[i]), step[i], int(kmax[i]), res, goal,
            push_cost, start_offset, slack,
        )  # fmt: skip
        if ref < cap:
            assert math.isclose(out[i], ref, rel_tol=1e-9, abs_tol=1e-9), (i, out[i], ref)
        else:  # at or above the cap: the kernel only says so
            assert out[i] >= cap or math.isclose(out[i], ref, rel_tol=1e-9), (i, out[i], ref)


# -- keys against an exhaustive planner, on real runs ------------------------------------------
EXHAUSTIVE = {"cost_bound": False, "obstacle_ordering": False, "opening_filter": False}


def _keys_and_costs(seed: int, n: int, planner: str) -> list[tuple[str, float, float, float]]:
    """(obstacle, key, the p_opt it was made against, best cost moving it). A key at or
    above its p_opt only says so (the kernel stops there): it matters, and must be a
    lower bound, when a plan moving the obstacle costs less than that p_opt."""
    s = generate_world(3, n, (9.0, 7.0), seed)
    sim = Simulation(s, planner, 0, SimOptions(max_plans_per_goal=6), incremental=True)
    pl: Any = sim.planner
    keys: list[tuple[str, float, float]] = []  # (id, key, cap)
    field_bounds, own_bound = pl._field_bounds, pl._own_bound

    def fb(call: Any, cands: list[Any]) -> list[float]:
        out = field_bounds(call, cands)
        keys.extend((o.id, k, call.p_opt.cost) for o, k in zip(cands, out, strict=True))
        return out

    def ob(call: Any, o: Any) -> float | None:
        out = own_bound(call, o)
        if out is not None:
            keys.append((o.id, out, call.p_opt.cost))
        return out

    pl._field_bounds, pl._own_bound = fb, ob
    exhaustive = make_planner(planner, s, incremental=False, max_moves=1, **EXHAUSTIVE)
    rows: list[tuple[str, float, float, float]] = []
    make_plan = pl.make_plan

    def rec(k: Knowledge, q: Pose, g: Pose) -> Any:
        keys.clear()
        plan = make_plan(k, q, g)
        best: dict[str, float] = {}
        evaluate = exhaustive.make_plan_for_obstacle

        def each(call: Any, o: Any) -> Any:
            p = evaluate(call, o)
            best[o.id] = min(best.get(o.id, math.inf), p.cost)
            return p

        exhaustive.make_plan_for_obstacle = each
        exhaustive.make_plan(k.copy(), q, g)
        rows.extend((oid, key, cap, best[oid]) for oid, key, cap in keys if oid in best)
        return plan

    pl.make_plan = rec
    sim.run()
    return rows


@FEW
@given(
    seed=st.integers(0, 10**6),
    n=st.integers(6, 10),
    planner=st.sampled_from(["namo", "snamo"]),
)
@example(seed=4, n=12, planner="snamo")
def test_keys_of_list_E_never_exceed_the_best_plan_moving_the_obstacle(
    seed: int, n: int, planner: str
) -> None:
    rows = _keys_and_costs(seed, n, planner)
    for oid, key, cap, cost in rows:
        assert cost >= cap or key <= cost + 1e-9, (oid, key, cap, cost)


def test_keys_bound_plans_that_beat_p_opt_and_prune_others() -> None:
    """Not vacuous: keys bound plans that beat their p_opt, some within 2.5 m of
    their cost (tight), and other keys prune."""
    rows = _keys_and_costs(4, 12, "namo")
    better = [(key, cost) for _, key, cap, cost in rows if cost < cap]
    assert len(better) >= 5 and all(key <= cost + 1e-9 for key, cost in better)
    assert min(cost - key for key, cost in better) < 2.5
    assert any(key >= cap for _, key, cap, _ in rows)


# -- fields derived from the nearest kept one --------------------------------------------------
def test_a_missing_field_is_derived_from_the_nearest_kept_one() -> None:
    res = 0.1
    frame = GridFrame.from_bounds((0.0, 0.0, 6.0, 4.0), res)
    search = GridSearch(frame)
    base = np.zeros(frame.shape, np.int16)
    base[10:30, 20] = 1  # a wall with a gap below
    boxes = {"a": (slice(2, 8), slice(30, 34)), "b": (slice(30, 36), slice(40, 44))}
    goal = (55, 20)

    def grid_without(name: str | None) -> np.ndarray:
        occ = base.copy()
        for k, (ys, xs) in boxes.items():
            if k != name:
                occ[ys, xs] = 1
        return occ

    cache = FieldCache()
    for name in ("a", None):  # kept: without a, and with nothing removed
        occ = grid_without(name)
        f = search.cost_field(occ, goal)
        cache.put((name, 0.0, 0.0), GoalField(goal, f, WindowMin(f)), np.packbits(occ != 0))
    occ = grid_without("b")
    got = cache.get(("b", 0.0, 0.0), goal, np.packbits(occ != 0), occ, res)
    assert got is not None and cache.derived == 1 and cache.misses == 0
    fresh = search.cost_field(occ, goal)
    finite = np.isfinite(fresh)
    assert np.array_equal(finite, np.isfinite(got.field))
    assert np.all(np.abs(got.field[finite] - fresh[finite]) <= 1e-4)


def test_a_kept_field_serves_as_a_lower_bound_only_while_nothing_was_freed() -> None:
    res = 0.1
    frame = GridFrame.from_bounds((0.0, 0.0, 4.0, 3.0), res)
    search = GridSearch(frame)
    occ = np.zeros(frame.shape, np.int16)
    occ[5:25, 12] = 1
    goal = (35, 15)
    f = search.cost_field(occ, goal)
    cache = FieldCache()
    cache.put(("o", 0.0, 0.0), GoalField(goal, f, WindowMin(f)), np.packbits(occ != 0))
    more = occ.copy()
    more[0:5, 20] = 1  # a new obstacle: blocks more, frees nothing
    kept = cache.lower(("o", 0.0, 0.0), goal, np.packbits(more != 0))
    assert kept is not None and cache.lowered == 1
    fresh = search.cost_field(more, goal)
    assert np.all(kept.field[np.isfinite(fresh)] <= fresh[np.isfinite(fresh)])
    assert np.any(kept.field < fresh - 1e-3)  # a bound, not the field
    freed = more.copy()
    freed[10, 12] = 0  # a cell the kept grid blocked is free now: no bound
    assert cache.lower(("o", 0.0, 0.0), goal, np.packbits(freed != 0)) is None
    assert cache.lower(("o", 0.0, 0.0), (34, 15), np.packbits(more != 0)) is None
