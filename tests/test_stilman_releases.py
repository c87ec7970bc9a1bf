"""``stilman``'s release tests of one manipulation search (issue 21: the budget went to
their floods): :class:`snamo.grid.reach.Releases` proves a no from the one before
(the closed set that flood marked, and what the held obstacle's move opened) and
gives the answers of the plain flood, :meth:`snamo.grid.reach.Reach.reachable`.

- a property test: random grids, a region (the target's component with the obstacle
  where it was), the obstacle's footprint moved step by step and by jumps, the robot's
  point moved; every answer as the plain flood's;
- a corridor the held obstacle keeps shut while it slides: the proofs answer, at a
  small part of the plain floods' cells;
- the planner: the same plans with :data:`~snamo.planners.stilman.CLOSED_RELEASE` off
  and on, and fewer expansions on.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import snamo.planners.stilman as stilman
from snamo.grid.frame import GridFrame
from snamo.grid.occupancy import EntityMask
from snamo.grid.reach import Reach, Releases
from snamo.importers import load_any
from snamo.planners import make_planner
from snamo.planners.plan import Plan
from snamo.scenario.model import Scenario
from worlds import truth_of

DATA = Path(__file__).parent / "data" / "stilman"


def _mask(pattern: np.ndarray, ix0: int, iy0: int, nx: int, ny: int) -> EntityMask:
    """``pattern`` with its corner at ``(ix0, iy0)``, clipped to the grid."""
    ix0, iy0 = min(max(ix0, 0), nx - 1), min(max(iy0, 0), ny - 1)
    h, w = min(pattern.shape[0], ny - iy0), min(pattern.shape[1], nx - ix0)
    return EntityMask(ix0, iy0, np.ascontiguousarray(pattern[:h, :w]))


def _add(base: np.ndarray, m: EntityMask) -> np.ndarray:
    occ = base.copy()
    h, w = m.mask.shape
    occ[m.iy0 : m.iy0 + h, m.ix0 : m.ix0 + w] += m.mask
    return occ


@st.composite
def _series(draw):
    """A grid, the obstacle's footprint, where it was (the region's grid), the target,
    the goal, the robot's first point, and the steps: (dx, dy) of the footprint (a
    jump when large) and of the robot's point."""
    nx = draw(st.integers(3, 22))
    ny = draw(st.integers(3, 22))
    density = draw(st.sampled_from([0.0, 0.15, 0.3, 0.45]))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    base = (rng.random((ny, nx)) < density).astype(np.int16) * draw(st.integers(1, 2))
    pw, ph = draw(st.integers(1, 6)), draw(st.integers(1, 6))
    pattern = rng.random((ph, pw)) < draw(st.sampled_from([0.6, 0.85, 1.0]))
    x0, y0 = draw(st.integers(0, nx - 1)), draw(st.integers(0, ny - 1))
    target = (draw(st.integers(0, nx - 1)), draw(st.integers(0, ny - 1)))
    with_region = draw(st.sampled_from([True, True, True, False]))
    pt = st.tuples(st.floats(-0.5, nx + 0.5), st.floats(-0.5, ny + 0.5))
    near = st.tuples(st.floats(x0 - 1.5, x0 + pw + 1.5), st.floats(y0 - 1.5, y0 + ph + 1.5))
    goal, point = draw(st.one_of(pt, near)), draw(st.one_of(pt, near))  # near: the
    # goal's attached cell moves with the footprint
    step = st.tuples(st.integers(-1, 1), st.integers(-1, 1))
    jump = st.tuples(st.integers(-nx, nx), st.integers(-ny, ny))
    moves = draw(st.lists(st.one_of(step, step, step, jump), min_size=1, max_size=25))
    walk = st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0))
    leap = st.tuples(st.floats(-nx, nx), st.floats(-ny, ny))  # into another component
    walks = draw(st.lists(st.one_of(walk, walk, walk, leap), min_size=25, max_size=25))
    return base, pattern, (x0, y0), target, with_region, goal, point, moves, walks


@settings(max_examples=max(400, settings.default.max_examples))
@given(_series())
def test_releases_answer_as_the_plain_flood(case) -> None:
    base, pattern, (x, y), target, with_region, goal, point, moves, walks = case
    ny, nx = base.shape
    reach = Reach(GridFrame(0.0, 0.0, 1.0, nx, ny))
    region = reach.component(_add(base, _mask(pattern, x, y, nx, ny)), target)
    releases = Releases(reach, base, goal, target, region if with_region else None)
    px, py = point
    for (dx, dy), (wx, wy) in zip(moves, walks, strict=False):
        x, y = min(max(x + dx, 0), nx - 1), min(max(y + dy, 0), ny - 1)
        px, py = px + wx, py + wy
        m = _mask(pattern, x, y, nx, ny)
        want = reach.reachable(base, m, (px, py), goal, target, releases.region)
        assert releases.test(m, (px, py)) == want


def _corridor() -> tuple[np.ndarray, np.ndarray, tuple[int, int]]:
    """A 40 x 30 grid cut by a wall at x = 20 but for a gap of 6 cells (y 12 to 17), a
    block of 2 x 10 that fills it, and the target past it."""
    base = np.zeros((30, 40), dtype=np.int16)
    base[:, 20] = 1
    base[12:18, 20] = 0
    return base, np.ones((10, 2), dtype=np.bool_), (35, 15)


def test_a_cut_kept_while_the_obstacle_slides_is_proved_at_a_few_cells() -> None:
    base, block, target = _corridor()
    ny, nx = base.shape
    reach = Reach(GridFrame(0.0, 0.0, 1.0, nx, ny))
    region = reach.component(_add(base, _mask(block, 19, 10, nx, ny)), target)
    releases = Releases(reach, base, (38.5, 15.5), target, region)
    plain = Reach(reach.frame)
    answers, new_cells = [], 0
    for y0 in (10, 9, 8, 9, 10, 11, 12, 11, 10, 12):  # slides along the wall, the gap shut
        m = _mask(block, 19, y0, nx, ny)
        v = reach.visited
        answers.append(releases.test(m, (18.5, 15.5)))
        new_cells += reach.visited - v
        assert plain.reachable(base, m, (18.5, 15.5), (38.5, 15.5), target, region) is False
    assert answers == [False] * 10
    assert (releases.flooded, releases.proved) == (1, 9)
    # the first flood fills the robot's side (19 x 30 cells but the block's); the proofs
    # scan the block's window grown by one cell and flood the few cells it freed
    assert plain.visited > 9 * 500 and new_cells < plain.visited / 4
    # slid out of the gap: the way opens, and the answer is the flood's
    m = _mask(block, 19, 20, nx, ny)
    assert releases.test(m, (18.5, 15.5)) is True
    assert plain.reachable(base, m, (18.5, 15.5), (38.5, 15.5), target, region) is True


def test_a_goal_attached_into_the_closed_set_is_not_proved_unreachable() -> None:
    """The goal's attached cell moves with the footprint: its own cell (5, 5), free but
    walled in, then covered; the next free cell of its 2-ring, (7, 5), is on the
    robot's side, in the closed set of the first no. The proof must not answer."""
    base = np.zeros((12, 12), dtype=np.int16)
    base[3:8, 3:8] = 1
    base[5, 5] = base[5, 7] = 0
    reach = Reach(GridFrame(0.0, 0.0, 1.0, 12, 12))
    releases = Releases(reach, base, (5.5, 5.5), (5, 5))
    one = np.ones((1, 1), dtype=np.bool_)
    far, on_goal = EntityMask(0, 0, one), EntityMask(5, 5, one)
    assert releases.test(far, (10.5, 5.5)) is False
    assert reach.reachable(base, on_goal, (10.5, 5.5), (5.5, 5.5), (5, 5)) is True
    assert releases.test(on_goal, (10.5, 5.5)) is True


def _plan(s: Scenario) -> Plan:
    p = make_planner("stilman", s, expansion_budget=10_000_000)
    return p.make_plan(truth_of(s), s.robot.start, s.robot.goals[0])


@pytest.mark.parametrize("name", ["push_to_contact.yaml", "grasp_along_edge.yaml"])
def test_the_planner_finds_the_same_plan_for_fewer_expansions(
    name: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    s = load_any(DATA / name)
    monkeypatch.setattr(stilman, "CLOSED_RELEASE", False)
    off = _plan(s)
    monkeypatch.setattr(stilman, "CLOSED_RELEASE", True)
    on = _plan(s)
    assert off.found and on.found and not on.timed_out, (off.reason, on.reason)
    assert on.reason == off.reason and on.obstacle_id == off.obstacle_id
    assert on.push_distance == off.push_distance and on.cost == off.cost
    for a, b in zip(on.components, off.components, strict=True):
        assert a.kind == b.kind and np.array_equal(a.points, b.points)
    assert on.stats.steps_simulated == off.stats.steps_simulated  # the same tests asked
    assert on.stats.expansions < off.stats.expansions
