"""Deadlines and work caps of the grid searches, proved with counts and fake clocks."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.ndimage import minimum_filter

from snamo.grid import search as search_mod
from snamo.grid.frame import GridFrame
from snamo.grid.kernels import search as kernels
from snamo.grid.search import (
    ExpansionRate,
    GridSearch,
    WindowMin,
    as_field32,
    inf_field,
    window_min,
)


class TickClock:
    """A clock that advances by ``tick`` at every read (and counts the reads)."""

    def __init__(self, tick: float = 1.0) -> None:
        self.t = 0.0
        self.tick = tick
        self.reads = 0

    def __call__(self) -> float:
        self.t += self.tick
        self.reads += 1
        return self.t


def work_clock(gs: GridSearch, s_per_expansion: float):
    """A clock whose time is the work done: ``expansions * s_per_expansion``."""
    return lambda: gs.expansions * s_per_expansion


def open_grid(n: int) -> tuple[GridSearch, np.ndarray]:
    return GridSearch(GridFrame(0.0, 0.0, 1.0, n, n)), np.zeros((n, n), np.int16)


# -- the kernels: a work cap pauses, resuming finishes exactly ---------------------------------


def test_kernel_stops_after_its_work_cap_and_resumes() -> None:
    gs, occ = open_grid(20)
    n = 400
    out = np.full(n, np.inf, np.float32)
    none, nocost = np.empty(0, np.int64), np.empty(0)
    args = (gs._state, gs._pos, gs._parent, gs._heap, gs._hf, gs._hg, 1)

    def run(size: int, cap: int) -> tuple[int, int, int, int]:
        return kernels.dijkstra_kernel(
            occ, 0, 0, np.inf, 1.0, out, none, nocost, 0, *args, size, cap
        )

    status, size, exp, _ = run(0, 7)
    assert (status, exp) == (kernels.PAUSED, 7) and size > 0
    assert np.isfinite(out).sum() == 7  # exactly the expanded cells have their cost
    total = exp
    while status != kernels.DONE:
        status, size, exp, _ = run(size, 50)
        assert exp <= 50
        total += exp
    assert total == n and np.isfinite(out).all()
    full = GridSearch(gs.frame).cost_field(occ, (0, 0))
    assert np.array_equal(out.reshape(20, 20), full)


@st.composite
def sliced_queries(draw: st.DrawFn):
    nx, ny = draw(st.integers(1, 30)), draw(st.integers(1, 30))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    occ = (rng.random((ny, nx)) < draw(st.floats(0.0, 0.5))).astype(np.int16)
    s = (draw(st.integers(0, nx - 1)), draw(st.integers(0, ny - 1)))
    g = (draw(st.integers(0, nx - 1)), draw(st.integers(0, ny - 1)))
    occ[s[1], s[0]] = occ[g[1], g[0]] = 0
    return occ, s, g, draw(st.integers(1, 40))


@settings(max_examples=120, deadline=None)
@given(sliced_queries())
def test_searches_in_slices_equal_searches_in_one_go(q) -> None:
    """Slices of ``cap`` expansions (and heap slots that must grow from 9) give the same
    fields, paths and expansion counts as one uncapped kernel call."""
    occ, s, g, cap = q
    ny, nx = occ.shape
    frame = GridFrame(0.0, 0.0, 0.5, nx, ny)
    whole = GridSearch(frame)
    old = search_mod.HEAP_MIN
    search_mod.HEAP_MIN = 1
    try:
        sliced = GridSearch(frame)
    finally:
        search_mod.HEAP_MIN = old
    sliced.expansions_per_s, sliced.slice_s = float(cap), 1.0
    sliced.deadline = math.inf  # slices of `cap` expansions, never out of time
    for dtype in (np.float32, np.float64):
        a = whole.cost_field(occ, s, dtype=dtype)
        b = sliced.cost_field(occ, s, dtype=dtype)
        assert a.dtype == b.dtype == dtype and np.array_equal(a, b)
    field = GridSearch(frame).cost_field(occ, g)
    targets = np.array([g, s, g, (nx - 1, ny - 1)], np.int64)
    ca, cb = whole.costs_to(occ, s, targets), sliced.costs_to(occ, s, targets)
    assert np.array_equal(ca, cb)
    goals = np.array([g, s, (nx - 1 - g[0], g[1])], np.int64)
    for run in (
        lambda gs: gs.astar(occ, s, g),
        lambda gs: gs.astar(occ, s, g, heuristic=field),
        lambda gs: gs.astar_multi(occ, s, goals),
    ):
        pa, pb = run(whole), run(sliced)
        assert pa.cost == pb.cost and pa.goal_index == pb.goal_index
        assert np.array_equal(pa.cells, pb.cells) and not pb.timed_out
    assert whole.expansions == sliced.expansions
    assert sliced.slices >= sliced.expansions // cap
    assert not sliced.timed_out and sliced.timeouts == 0


# -- GridSearch: a deadline stops a search after the promised work -------------------------------


def test_deadline_caps_each_slice_by_the_time_left() -> None:
    """Slices of ``rate * min(slice_s, time left)`` expansions, the clock read between."""
    gs, occ = open_grid(30)  # a field needs 900 expansions
    clock = TickClock(1.0)
    gs.clock = clock
    gs.expansions_per_s, gs.slice_s = 10.0, 1.0
    field = gs.cost_field(occ, (0, 0), deadline=4.5)
    # reads: the output's fill (t = 1), slices at t = 2 (2.5 s left: 10 expansions),
    # 3 (1.5 s left: 10), 4 (0.5 s left: 5), then 5: past the deadline
    assert gs.expansions == 10 + 10 + 5 and clock.reads == 5
    assert gs.timed_out and gs.timeouts == 1 and gs.calls == 1
    assert field.shape == (30, 30) and np.isinf(field).all() and not field.flags.writeable


def test_overshoot_is_bounded_by_one_slice_whatever_the_grid() -> None:
    """Time = work. A search stops within one slice past its deadline, on any grid size,
    even when the expansion rate is overestimated (slices are then too long)."""
    true_rate = 2.0**20  # binary fractions: the clock's arithmetic is exact
    for n, est in ((120, 1.0), (200, 1.0), (400, 1.0), (400, 3.0)):
        gs, occ = open_grid(n)
        gs.clock = work_clock(gs, 1.0 / true_rate)
        gs.expansions_per_s, gs.slice_s = est * true_rate, 2.0**-10  # 1024 * est
        deadline = 10752 / true_rate  # 10.5 slices of work
        field = gs.cost_field(occ, (0, 0), deadline=deadline)
        assert gs.timed_out and np.isinf(field).all()
        overshoot = gs.clock() - deadline
        assert 0.0 <= overshoot <= est * gs.slice_s
        if est == 1.0:  # a right estimate: the last slice is cut to the time left
            assert gs.expansions == 10752 and overshoot == 0.0
        else:  # 3 slices of 3072, then one more (1536 left > 0)
            assert gs.expansions == 4 * 3072


def test_timed_out_path_is_not_no_path() -> None:
    gs, occ = open_grid(40)
    occ[:, 20] = 1  # a wall: no path from left to right
    clock = TickClock(0.0)
    gs.clock = clock
    none = gs.astar(occ, (0, 0), (39, 39), deadline=1.0)  # time never runs out
    assert not none.found and not none.timed_out and not gs.timed_out
    occ[0, 20] = 0  # a gap
    clock.t = 5.0  # past the deadline
    late = gs.astar(occ, (0, 0), (39, 39), deadline=1.0)
    assert not late.found and late.timed_out and gs.timed_out
    multi = gs.astar_multi(occ, (0, 0), np.array([[39, 39], [38, 0]]), deadline=1.0)
    assert multi.timed_out and multi.goal_index == -1
    e = gs.expansions
    assert np.isinf(gs.cost_field(occ, (0, 0), deadline=1.0)).all()
    assert np.isinf(gs.costs_to(occ, (0, 0), np.array([[1, 1]]), deadline=1.0)).all()
    assert gs.expansions == e and gs.timeouts == 4
    # without a deadline it is found
    assert gs.astar(occ, (0, 0), (39, 39)).found


def test_deadline_attribute_applies_to_every_search() -> None:
    gs, occ = open_grid(30)
    clock = TickClock(0.0)
    gs.clock = clock
    gs.deadline = 10.0
    assert gs.astar(occ, (0, 0), (29, 29)).found
    clock.t = 11.0
    assert gs.astar(occ, (0, 0), (29, 29)).timed_out and gs.timed_out
    # an explicit deadline overrides it; setting the attribute clears the flag
    assert gs.astar(occ, (0, 0), (29, 29), deadline=20.0).found
    gs.deadline = None
    assert not gs.timed_out
    assert not gs.astar(occ, (0, 0), (29, 29)).timed_out
    assert gs.timeouts == 1


def test_guided_astar_stops_at_its_deadline() -> None:
    gs, occ = open_grid(120)
    occ[10:110, 60] = 1
    field = gs.cost_field(occ, (119, 60))  # exact: the guided search expands ~ the path
    gs.clock = work_clock(gs, 2.0**-20)
    gs.expansions_per_s, gs.slice_s = 2.0**20, 2.0**-13  # slices of 128
    e0 = gs.expansions
    full = gs.astar(occ, (0, 60), (119, 60), heuristic=field, deadline=math.inf)
    need = gs.expansions - e0
    assert full.found and need > 256
    deadline = gs.clock() + (need // 2) * 2.0**-20
    half = gs.astar(occ, (0, 60), (119, 60), heuristic=field, deadline=deadline)
    assert half.timed_out and not half.found
    assert gs.expansions - e0 - need == need // 2


# -- helpers ---------------------------------------------------------------------------------


def test_rate_estimate_drops_at_once_and_rises_slowly() -> None:
    r = ExpansionRate(1e6)
    r.update(100, 1.0)  # too small a sample: ignored
    assert r.value == 1e6 and r.samples == 0
    r.update(10_000, 0.02)  # 5e5 / s: slower, taken at once
    assert r.value == 5e5
    r.update(10_000, 0.005)  # 2e6 / s: faster, 30 % of the way
    assert r.value == pytest.approx(0.7 * 5e5 + 0.3 * 2e6)


def test_field_helpers() -> None:
    rng = np.random.default_rng(2)
    f = rng.random((9, 13)) * 50.0
    f[rng.random(f.shape) < 0.2] = np.inf
    low = minimum_filter(f, size=5, mode="nearest")
    for cy in range(9):
        for cx in range(13):
            assert window_min(f, cx, cy) == low[cy, cx]
    iy, ix = np.indices(f.shape)
    assert np.array_equal(window_min(f, ix.ravel(), iy.ravel()), low.ravel())
    assert np.array_equal(window_min(f, ix, iy, radius=1), minimum_filter(f, 3, mode="nearest"))
    lazy = WindowMin(f)
    assert lazy.shape == f.shape and lazy[4, 7] == low[4, 7]
    assert np.array_equal(lazy[iy[:, 3], ix[:, 3]], low[:, 3])
    g = as_field32(f)
    assert g.dtype == np.float32 and np.all(g.astype(np.float64) <= f)
    assert np.array_equal(np.isinf(g), np.isinf(f))
    z = inf_field((3, 4))
    assert z.shape == (3, 4) and np.isinf(z).all() and not z.flags.writeable


def test_search_buffers_cost_9_bytes_per_cell() -> None:
    """Per-cell state, heap slot and parent direction; heap slots grow only as needed."""
    n = 300 * 200
    gs = GridSearch(GridFrame(0.0, 0.0, 0.1, 300, 200))
    slots = search_mod.HEAP_MIN + kernels.HEAP_MARGIN
    assert gs.nbytes == 9 * n + 20 * slots
    f = gs.cost_field(np.zeros((200, 300), np.int16), (150, 100))
    assert f.dtype == np.float32 and f.nbytes == 4 * n
    assert gs.nbytes == 9 * n + 20 * slots  # an open grid's frontier fits the first slots
