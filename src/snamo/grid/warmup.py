"""Compile (or load from numba's on-disk cache) every grid kernel once, up front.

The first call of a numba kernel in a process compiles it (about 7 s for all of
them on a fresh install) or loads it from the cache (about 0.5 s). Doing it here,
with the argument types the planner and the sensors use, keeps that one-off cost
out of the planning times a run reports.
"""

from __future__ import annotations

import numpy as np

_done = False


def warm_up() -> None:
    """Run every kernel once on tiny inputs (no-op after the first call)."""
    global _done
    if _done:
        return
    from snamo.grid import kernels
    from snamo.grid.frame import GridFrame
    from snamo.grid.search import GridSearch

    frame = GridFrame(0.0, 0.0, 1.0, 4, 4)
    gs = GridSearch(frame)
    occ = np.zeros(frame.shape, dtype=np.int16)
    field = gs.cost_field(occ, (0, 0))
    gs.astar(occ, (0, 0), (3, 3))
    gs.astar(occ, (3, 3), (0, 0), heuristic=field)
    gs.astar_multi(occ, (0, 0), np.array([[3, 3], [2, 3]]))
    square = np.array([[1.0, 1.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0]])
    kernels.inflated_polygon_mask(square, 0.0, 0.0, 1.0, 0, 0, 4, 4, 0.5)
    px, py = np.array([0.0, 3.0]), np.array([0.0, 3.0])
    kernels.points_polygon_distance(px, py, square)
    yaw = kernels.centring_yaw_many(px, py, square)
    kernels.polygon_in_sector_many(px, py, yaw, square, 0.0, 3.0, 2.0)
    _done = True
