"""Push step checks and ``c3`` searches kept across planning calls
(``PlannerConfig.incremental``).

Whether a unit step of an action succeeds (``is-step-success``: the obstacle's
swept hull and the robot's swept disc miss every other known entity, inside the
bounds), passes over the goal, and ends out of taboo zones depends only on the
obstacle's known polygon, the action, the goal, the taboo zones and the known
entities near the sweep, not on where the robot is. Between two re-plans the
robot learns a few entities: the checks of an action are kept while no entity
whose polygon changed (added, grown, moved or removed) has a bounding box
meeting the bounding box of the steps checked so far (grown by the robot
radius); they are then exactly what a fresh check returns.

A ``c3`` search (:class:`PathCache`) is kept while the planner's grid freed no
cell: a grid path that was shortest stays shortest in a grid that blocks more
cells but none of its own (it is still a path, and no path got shorter), and
"no path" (within a cost bound) stays so (within that bound or a lower one).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from shapely.geometry.base import BaseGeometry

from snamo.grid.search import GridPath
from snamo.planners.context import OBST, WALL
from snamo.world.knowledge import Knowledge


@dataclass
class StepChecks:
    """The checks of steps 1..k of one action (arrays of length k)."""

    polygon: BaseGeometry  # the obstacle's known polygon they were made for
    q_manip: tuple[float, float]
    direction: tuple[float, float]
    ok: np.ndarray
    over_goal: np.ndarray
    not_taboo: np.ndarray
    box: tuple[float, float, float, float]  # bounding box of what they looked at

    @property
    def k(self) -> int:
        return int(self.ok.shape[0])


def _union_box(
    a: tuple[float, float, float, float], b: tuple[float, float, float, float]
) -> tuple[float, float, float, float]:
    return (min(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), max(a[3], b[3]))


class StepCache:
    """Step checks per (obstacle, action), invalidated by nearby knowledge changes."""

    def __init__(self) -> None:
        self._entries: dict[tuple[str, str, int], StepChecks] = {}
        self._last: dict[tuple[str, str, int], tuple[object, ...]] = {}
        self._geoms: dict[str, BaseGeometry] = {}
        self._context: tuple[object, ...] | None = None
        #: Batches of steps answered from the cache, and checked afresh.
        self.reused = 0
        self.checked = 0

    def __len__(self) -> int:
        return len(self._entries)

    def last_step(
        self,
        key: tuple[str, str, int],
        reach: object,
        q_manip: tuple[float, float],
        direction: tuple[float, float],
        step: float,
    ) -> int | None:
        """The last useful step of an action computed with the same ``reach`` object
        (the shared goal field's lower bound, reused as is by the field cache) for the
        same q_manip, direction and step; None if not known."""
        e = self._last.get(key)
        if e is None or e[0] is not reach or e[1:4] != (q_manip, direction, step):
            return None
        return e[4]

    def set_last_step(
        self,
        key: tuple[str, str, int],
        reach: object,
        q_manip: tuple[float, float],
        direction: tuple[float, float],
        step: float,
        k_max: int,
    ) -> None:
        if self._last and next(iter(self._last.values()))[0] is not reach:
            self._last.clear()  # another shared field: keep a reference to one only
        self._last[key] = (reach, q_manip, direction, step, k_max)

    def sync(
        self, knowledge: Knowledge, goal: tuple[float, float], zones: tuple[object, ...]
    ) -> None:
        """Start a call: drop every entry that a change of ``knowledge`` since the last
        call may affect (all of them when the goal or the taboo zones changed)."""
        geoms: dict[str, BaseGeometry] = {WALL + i: w.polygon for i, w in knowledge.walls.items()}
        geoms.update({OBST + i: o.polygon for i, o in knowledge.obstacles.items()})
        context = (goal, zones)
        if context != self._context:
            self._entries.clear()
            self._last.clear()
            self._context = context
        else:
            boxes = [
                g.bounds
                for key in geoms.keys() | self._geoms.keys()
                if geoms.get(key) is not self._geoms.get(key)
                for g in (geoms.get(key), self._geoms.get(key))
                if g is not None and not g.is_empty
            ]
            if boxes and self._entries:
                b = np.asarray(boxes, dtype=np.float64)
                keys = list(self._entries)
                e = np.asarray([self._entries[k].box for k in keys], dtype=np.float64)
                meets = (
                    (b[None, :, 0] <= e[:, None, 2])
                    & (b[None, :, 2] >= e[:, None, 0])
                    & (b[None, :, 1] <= e[:, None, 3])
                    & (b[None, :, 3] >= e[:, None, 1])
                ).any(axis=1)
                for k, hit in zip(keys, meets, strict=True):
                    if hit:
                        del self._entries[k]
        self._geoms = geoms

    def get(
        self,
        key: tuple[str, str, int],
        polygon: BaseGeometry,
        q_manip: tuple[float, float],
        direction: tuple[float, float],
    ) -> StepChecks | None:
        e = self._entries.get(key)
        if (
            e is None
            or e.polygon is not polygon
            or e.q_manip != q_manip
            or e.direction != direction
        ):
            return None
        return e

    def store(
        self,
        key: tuple[str, str, int],
        polygon: BaseGeometry,
        q_manip: tuple[float, float],
        direction: tuple[float, float],
        first: int,
        ok: np.ndarray,
        over_goal: np.ndarray,
        not_taboo: np.ndarray,
        box: tuple[float, float, float, float],
    ) -> None:
        """Record the checks of steps ``first``, ``first + 1``, ... (1-based) after those
        kept for steps ``1 .. first - 1`` (a gap, or no entry, starts a new one at 1)."""
        e = self.get(key, polygon, q_manip, direction)
        if first == 1 or e is None or e.k < first - 1:
            if first != 1:
                return
            self._entries[key] = StepChecks(
                polygon, q_manip, direction, ok, over_goal, not_taboo, box
            )
            return
        n = first - 1
        e.ok = np.concatenate([e.ok[:n], ok])
        e.over_goal = np.concatenate([e.over_goal[:n], over_goal])
        e.not_taboo = np.concatenate([e.not_taboo[:n], not_taboo])
        e.box = _union_box(e.box, box)


class PathCache:
    """``c3`` grid searches per (obstacle, displacement, start cell, goal cell).

    A path found in a grid stays a shortest path in a later grid while none of its
    cells is blocked and no cell freed since can shorten it: a path through a freed
    cell (or a diagonal move it allows: the box of freed cells grown by one) costs at
    least the octile distances from both ends to that box. "No path" is kept while
    no cell was freed at all. Syncs are counted by ``GridWorld.epoch``.
    """

    def __init__(self) -> None:
        self._entries: dict[tuple[object, ...], tuple[BaseGeometry, GridPath, int, float]] = {}
        self._freed: list[tuple[int, int, int, int, int]] = []
        self._freed_epoch = 0
        self._epoch = 0
        #: Searches answered from the cache, and run.
        self.reused = 0
        self.searched = 0

    def __len__(self) -> int:
        return len(self._entries)

    def start(
        self, epoch: int, freed_epoch: int, freed: list[tuple[int, int, int, int, int]]
    ) -> None:
        """Start a call in the grid of sync ``epoch``; ``freed``: the freed-cell boxes."""
        self._epoch, self._freed_epoch, self._freed = epoch, freed_epoch, freed

    def get(
        self,
        key: tuple[object, ...],
        polygon: BaseGeometry,
        occ: np.ndarray,
        resolution: float,
        max_cost: float = math.inf,
    ) -> GridPath | None:
        """The kept search of ``key`` (for the obstacle's ``polygon``), if still shortest
        in ``occ`` (the grid it would run in now); a kept "none within ``m``" answers a
        search within ``max_cost <= m`` only."""
        e = self._entries.get(key)
        if e is None or e[0] is not polygon:
            return None
        path, made, bound = e[1], e[2], e[3]
        if not path.found:
            if self._freed_epoch > made or max_cost > bound:
                return None
        else:
            if _blocked(path.cells, occ):
                return None
            (ax, ay), (bx, by) = path.cells[0], path.cells[-1]
            cost = path.cost / resolution - 1e-6
            for epoch, x0, y0, x1, y1 in reversed(self._freed):
                if epoch <= made:
                    break
                if (
                    _octile_to_box(ax, ay, x0, y0, x1, y1) + _octile_to_box(bx, by, x0, y0, x1, y1)
                    < cost
                ):
                    return None
        self.reused += 1
        return path

    #: Entries kept at most (then all are dropped: a bound on memory in long runs).
    MAX_ENTRIES = 20000

    def put(
        self,
        key: tuple[object, ...],
        polygon: BaseGeometry,
        path: GridPath,
        max_cost: float = math.inf,
    ) -> None:
        """Keep a search made within ``max_cost`` (a path found is the shortest)."""
        self.searched += 1
        if path.timed_out:
            return
        if len(self._entries) >= self.MAX_ENTRIES:
            self._entries.clear()
        self._entries[key] = (polygon, path, self._epoch, max_cost)


def _blocked(cells: np.ndarray, occ: np.ndarray) -> bool:
    """Does ``occ`` block a cell of the path, or a corner a diagonal move needs free?"""
    x, y = cells[:, 0], cells[:, 1]
    if bool(np.any(occ[y, x])):
        return True
    # a diagonal move from (x0, y0) to (x1, y1) needs (x1, y0) and (x0, y1) free
    return bool(np.any(occ[y[:-1], x[1:]]) or np.any(occ[y[1:], x[:-1]]))


def _octile_to_box(x: int, y: int, x0: int, y0: int, x1: int, y1: int) -> float:
    """Octile distance (cells) from cell (x, y) to the box [x0, x1] x [y0, y1] grown by one."""
    dx = max(x0 - 1 - x, 0, x - x1 - 1)
    dy = max(y0 - 1 - y, 0, y - y1 - 1)
    return max(dx, dy) + (math.sqrt(2.0) - 1.0) * min(dx, dy)
