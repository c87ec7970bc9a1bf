"""The release tests of chain pushes answer with the closed-set proof (issue 21).

``stilman``'s manipulation search asked the plain flood from the robot at each release
test of a transfer whose held obstacle pushed other bodies ahead: on
``gen-r8-o50-15x15-s0-27.yaml#1`` (from where the goal started, in the true world) that
was 17.1 of the 19.5 million cells of a 20 million expansion budget.
:class:`~snamo.planners.stilman.chain_release.ChainReleases` answers them with the
proof of :class:`~snamo.grid.reach.Releases`, the bodies in the moving mask.

- A property: along random walks of the held obstacle and of the bodies a chain
  pushed (as a search moves them), its answers are the plain flood's, and the proof
  answered some of them.
- At the planner, on the chain-push world: the same plan with and without it (there a
  small room: the proof's attempts cost a little more than the floods they spare).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import shapely.affinity as aff

import snamo.planners.stilman.chain_release as chain_release
from snamo.grid.reach import Reach
from snamo.importers import load_any
from snamo.planners import make_planner
from snamo.planners.context import OBST
from snamo.planners.stilman import chain as chn
from snamo.planners.stilman.chain_release import ChainReleases, union_mask
from worlds import truth_of

WORLD = Path(__file__).parent / "data" / "stilman" / "chain_push.yaml"
BUDGET = 2_000_000


def _verts(p: object) -> np.ndarray:
    return np.asarray(p.exterior.coords, dtype=np.float64)[:-1]  # type: ignore[attr-defined]


@pytest.mark.parametrize("seed", range(6))
def test_chain_release_answers_are_the_plain_floods(seed: int) -> None:
    s = load_any(WORLD)
    k = truth_of(s)
    p = make_planner("stilman", s, expansion_budget=BUDGET)
    gw = p.gw  # type: ignore[attr-defined]
    gw.sync(k)
    grid = gw.grid
    reach, own_reach = Reach(gw.frame), Reach(gw.frame)
    held, body = k.obstacles["box_2"], k.obstacles["box_3"]
    base = grid.occ.copy()
    own = grid.mask(OBST + held.id)
    h, w = own.mask.shape
    base[own.iy0 : own.iy0 + h, own.ix0 : own.ix0 + w] -= own.mask
    goal = s.robot.goals[0].xy
    target = gw.frame.world_to_cell(*goal)
    region = reach.component(grid.occ, target)
    tests = ChainReleases(own_reach, base, grid, goal, target, region)
    rng = np.random.default_rng(seed)
    hx = hy = bx = by = 0.0
    answers = []
    for step in range(160):
        hx += float(rng.choice([-0.05, 0.0, 0.05]))
        hy += float(rng.choice([-0.05, 0.0, 0.05]))
        pushing = step >= 5 and bool(rng.random() < 0.6)
        if pushing:
            bx += float(rng.choice([-0.05, 0.0, 0.05]))
            by += float(rng.choice([-0.05, 0.0, 0.05]))
        m = grid.mask_for(_verts(aff.translate(held.polygon, hx, hy)), checked=False)
        chained = ((body.id, aff.translate(body.polygon, bx, by)),) if pushing else ()
        c = held.polygon.centroid
        point = (c.x + hx + float(rng.uniform(-1.0, 1.0)), c.y + hy + float(rng.uniform(-1.0, 1.0)))
        if not chained:
            continue
        chn.move_in(base, grid, chained)
        want = reach.reachable(base, m, point, goal, target, region)
        chn.move_in(base, grid, chained, -1)
        got = tests.test(m, point, chained)
        assert got == want, (seed, step, point, hx, hy, bx, by)
        answers.append(got)
    assert tests.releases is not None and tests.releases.proved > 0  # the proof answered
    assert True in answers and False in answers


def test_union_mask_covers_every_cell() -> None:
    s = load_any(WORLD)
    p = make_planner("stilman", s, expansion_budget=BUDGET)
    gw = p.gw  # type: ignore[attr-defined]
    gw.sync(truth_of(s))
    grid = gw.grid
    parts = [grid.mask(OBST + i) for i in ("box_2", "box_3")]
    u = union_mask(parts)
    full = np.zeros(grid.occ.shape, dtype=bool)
    for m in parts:
        h, w = m.mask.shape
        full[m.iy0 : m.iy0 + h, m.ix0 : m.ix0 + w] |= m.mask
    got = np.zeros_like(full)
    h, w = u.mask.shape
    got[u.iy0 : u.iy0 + h, u.ix0 : u.ix0 + w] = u.mask
    assert np.array_equal(got, full)


def test_the_planner_makes_the_same_plan(monkeypatch: pytest.MonkeyPatch) -> None:
    s = load_any(WORLD)

    def plan(proof: bool) -> tuple[str, int]:
        monkeypatch.setattr(chain_release, "CHAIN_PROOF", proof)
        pl = make_planner("stilman", s, expansion_budget=BUDGET)
        out = pl.make_plan(truth_of(s), s.robot.start, s.robot.goals[0])
        assert out.found and not out.timed_out, out.reason
        return out.reason, len(out.components)

    assert plan(True) == plan(False)
