"""A release test that ends early does not move the proof's closed set (issue 21).

:class:`snamo.grid.reach.Releases` proves a no from the closed set ``K`` of an
earlier no, closed with that test's mask (``prev``). A test whose point attaches
nowhere (or with no goal left) is a no without a proof: the kernel returned the code
of a proof, the caller made the new mask ``prev``, and ``K`` was then taken as closed
with a mask it had never been closed with. A later test of the robot's side, the held
obstacle moved out of the way since that first no, was answered no while the plain
flood reaches the goal. Found by random walks of a held box on a world of the tests
(16 of 20 walks of 300 tests gave a wrong no); this is the smallest such series.
"""

from __future__ import annotations

import numpy as np

from snamo.grid.frame import GridFrame
from snamo.grid.occupancy import EntityMask
from snamo.grid.reach import Reach, Releases


def _occ(base: np.ndarray, m: EntityMask) -> np.ndarray:
    occ = base.copy()
    h, w = m.mask.shape
    occ[m.iy0 : m.iy0 + h, m.ix0 : m.ix0 + w] += m.mask
    return occ


def test_a_point_that_attaches_nowhere_leaves_the_closed_set_as_it_was() -> None:
    nx = ny = 12
    base = np.zeros((ny, nx), dtype=np.int16)
    base[:, 6] = 1  # a wall down the middle ...
    base[5:7, 6] = 0  # ... but for a gap of two cells
    base[7:12, 0:5] = 1  # a block on the robot's side, where a point attaches nowhere
    block = np.ones((2, 1), dtype=np.bool_)
    in_gap = EntityMask(6, 5, block)  # the held obstacle fills the gap
    away = EntityMask(9, 0, block.copy())  # moved off it, far on the goal's side
    reach = Reach(GridFrame(0.0, 0.0, 1.0, nx, ny))
    goal, target = (10.5, 5.5), (10, 5)
    region = reach.component(_occ(base, in_gap), target)
    releases = Releases(reach, base, goal, target, region)
    robot_side, walled_in = (2.5, 5.5), (2.5, 9.5)

    assert releases.test(in_gap, robot_side) is False  # the gap shut: the first no, K
    assert releases.test(away, walled_in) is False  # attaches nowhere: a no, no proof
    again = EntityMask(9, 0, block.copy())
    want = reach.reachable(base, again, robot_side, goal, target, region)
    assert want is True  # the gap is open
    assert releases.test(again, robot_side) is want
