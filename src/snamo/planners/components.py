"""Free-space components of the robot's configuration space (Stilman & Kuffner 2005).

With every obstacle in place, the free cells of the inflated occupancy grid split
into connected components ``C_1 .. C_n``. A move of one obstacle is worth planning
further from when it *joins* the robot's component to another one: the region
the robot reaches from where the move ends holds cells of a component it could
not reach before (the "keyhole" opened). Used by the ``stilman`` planner
(select-connect) and by the many-move S-NAMO extension (which first moves are
worth a nested plan).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from snamo.grid.frame import GridFrame

#: 8-connected components (the grid searches' moves; corner cutting is not modelled:
#: a component may join two regions a search cannot, so a test on it never loses one).
EIGHT = np.ones((3, 3), dtype=bool)


def label_free(occ: np.ndarray) -> np.ndarray:
    """Component label of every free cell (0: blocked), int32."""
    labels, _ = ndimage.label(occ == 0, structure=EIGHT)
    return np.asarray(labels, dtype=np.int32)


def label_near(labels: np.ndarray, frame: GridFrame, x: float, y: float, reach: int = 2) -> int:
    """The label of the free cell nearest to (x, y) within ``reach`` cells, or 0 (a robot
    touching an obstacle may stand on an inflated cell; it attaches to the nearest free one)."""
    cx, cy = frame.world_to_cell(x, y)
    ny, nx = labels.shape
    best, best_d = 0, np.inf
    for dy in range(-reach, reach + 1):
        for dx in range(-reach, reach + 1):
            ix, iy = cx + dx, cy + dy
            if 0 <= ix < nx and 0 <= iy < ny and labels[iy, ix] != 0:
                d = dx * dx + dy * dy
                if d < best_d:
                    best, best_d = int(labels[iy, ix]), d
    return best


def joined(
    before: np.ndarray,
    occ_after: np.ndarray,
    frame: GridFrame,
    x: float,
    y: float,
    own: int,
    goal: tuple[float, float] | None = None,
    targets: np.ndarray | None = None,
) -> frozenset[int]:
    """The components of ``before`` (other than ``own``, the robot's) that the robot at
    (x, y) reaches in the grid ``occ_after`` (an obstacle moved); -1 among them when it
    reaches ``goal`` and ``goal`` was in no component before (an obstacle on it), -2
    when it reaches one of the cells ``targets`` (``(n, 2)``, ``(ix, iy)``: e.g. where
    the robot must stand to move another obstacle, unreachable before). Empty when
    the move opened nothing."""
    after = label_free(occ_after)
    return joined_in(before, after, label_near(after, frame, x, y), frame, own, goal, targets)


def joined_in(
    before: np.ndarray,
    after: np.ndarray,
    lab: int,
    frame: GridFrame,
    own: int,
    goal: tuple[float, float] | None = None,
    targets: np.ndarray | None = None,
) -> frozenset[int]:
    """:func:`joined` from the labels ``after`` of the grid after the move and ``lab``,
    the robot's label there (0: none)."""
    if lab == 0:
        return frozenset()
    region = before[after == lab]
    out = set(np.unique(region).tolist())
    out.discard(0)
    out.discard(own)
    if goal is not None:
        gx, gy = frame.world_to_cell(*goal)
        if before[gy, gx] == 0 and label_near(after, frame, *goal, reach=0) == lab:
            out.add(-1)
    if targets is not None and len(targets) and np.any(after[targets[:, 1], targets[:, 0]] == lab):
        out.add(-2)
    return frozenset(out)
