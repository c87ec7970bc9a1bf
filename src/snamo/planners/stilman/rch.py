"""The reachable-configuration heuristic (RCH) of Stilman & Kuffner 2005.

An A* over the grid from the robot to the goal that may cross movable obstacles
(entering one of their cells costs ``weight`` times more) but never a wall or an
obstacle that may not move: its path says which obstacle stands first between
the robot and the goal, and where the robot would be once past it. The kernel is
in its own kernel family (:mod:`snamo.grid.kernels.rch`), compiled or loaded by the
warm-up before any plan's clock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from snamo.grid.kernels.rch import rch_kernel
from snamo.planners.context import OBST

if TYPE_CHECKING:
    from snamo.grid.occupancy import OccupancyGrid
    from snamo.world.knowledge import KnownObstacle

SQRT2 = math.sqrt(2.0)


@dataclass(frozen=True)
class RCHResult:
    """The first obstacle on the RCH path (index into the candidates), the cell the
    robot must reach once it is moved, and the path's cells inside the obstacle."""

    obstacle: int
    target: tuple[int, int]
    crossed: np.ndarray  # (m, 2) cells (ix, iy)


def rch_grids(
    grid: OccupancyGrid, candidates: list[KnownObstacle], inside: float
) -> tuple[np.ndarray, np.ndarray]:
    """The RCH's weights (inf: a wall or an obstacle that stays; ``inside`` in a candidate's
    cells, ``1 + push_cost`` for select-connect: moving it costs ``push_cost`` per metre, and
    more than going round; 1 free) and each cell's candidate (-1: none), on ``grid``."""
    shape = grid.occ.shape
    cand = np.zeros(shape, dtype=np.int16)
    owner = np.full(shape, -1, dtype=np.int64)
    for i, o in enumerate(candidates):
        m = grid.mask(OBST + o.id)
        h, w = m.mask.shape
        if not (h and w):
            continue
        window = (slice(m.iy0, m.iy0 + h), slice(m.ix0, m.ix0 + w))
        cand[window] += m.mask
        owner[window][m.mask] = i
    fixed = grid.occ - cand
    weight = np.where(cand > 0, inside, 1.0)
    weight[fixed > 0] = np.inf
    return weight, owner


def rch(
    weight: np.ndarray,
    owner: np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    res: float,
    reached: np.ndarray | None = None,
) -> RCHResult | None:
    """The RCH path from ``start`` to ``goal`` (cells): None when there is none or it
    crosses no obstacle. ``owner``: the candidate covering each cell (-1: none).

    The target is the first cell after the obstacle's stretch of the path when that
    cell is free, else (another obstacle right behind) the stretch's last cell. With
    ``reached`` (a bool grid: the cells the robot reaches now), a stretch after which
    the path comes back to a cell the robot already reaches separates nothing (the path
    cut a corner of the obstacle): the first stretch that does is named (Stilman's
    obstacle between the robot's component and the next one; None if none does)."""
    ny, nx = weight.shape
    parent = np.empty(nx * ny, dtype=np.int64)
    w = np.ascontiguousarray(weight, dtype=np.float64)
    cost = rch_kernel(
        w, int(start[0]), int(start[1]), int(goal[0]), int(goal[1]), float(res), parent
    )
    if not math.isfinite(cost):
        return None
    cells = []
    c = goal[1] * nx + goal[0]
    while c != -1:
        cells.append(c)
        c = int(parent[c])
    path = np.array(cells[::-1], dtype=np.int64)
    own = owner.ravel()[path]
    hit = np.flatnonzero(own >= 0)
    if hit.size == 0:
        return None
    back = None if reached is None else reached.ravel()
    k = 0
    while k < hit.size:
        i0 = int(hit[k])
        o = int(own[i0])
        j = i0
        while j + 1 < len(path) and own[j + 1] == o:
            j += 1
        crossed = path[i0 : j + 1]
        after = j + 1
        t = int(path[after]) if after < len(path) and own[after] < 0 else int(path[j])
        if back is None or t == int(path[j]) or not back[t]:
            iy, ix = np.divmod(crossed, nx)
            return RCHResult(o, (t % nx, t // nx), np.stack([ix, iy], axis=1))
        k = int(np.searchsorted(hit, j + 1))  # a corner cut: the next stretch
    return None


def access_hits(
    weight: np.ndarray,
    owner: np.ndarray,
    start: tuple[int, int],
    obstacle: int,
    cells: list[tuple[int, int]],
    res: float,
) -> list[RCHResult]:
    """What keeps the robot from the grasps of candidate ``obstacle`` (their ``cells``,
    which it cannot reach now): for each cell, the RCH path from ``start`` to it that
    may not cross ``obstacle`` itself, and its first obstacle (one result per obstacle,
    in the order of ``cells``; the target is the cell past it, or the grasp's own cell
    when the grasp lies inside it)."""
    w = weight.copy()
    w[owner == obstacle] = np.inf
    out: list[RCHResult] = []
    named: set[int] = set()
    for c in cells:
        if not math.isfinite(w[c[1], c[0]]):
            continue
        hit = rch(w, owner, start, c, res)
        if hit is not None and hit.obstacle not in named:
            named.add(hit.obstacle)
            out.append(hit)
    return out
