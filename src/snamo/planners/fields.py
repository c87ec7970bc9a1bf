"""Cost fields the planner keeps per call, and the approach legs costed from them.

- :class:`GoalField`: Dijkstra from the goal's cell in a grid without some
  obstacles: an exact lower bound of every ``c3`` (moving an obstacle elsewhere
  only blocks more cells than removing it), and a consistent A* heuristic.
- :class:`LazyGoalField`: one evaluated obstacle's goal field, made on first
  need, behind the call's shared field (without every candidate).
- :class:`Leg`: ``c1`` (and ``c0``) to one action's ``q_manip``, costed from the
  call's field from ``q_r`` and materialised only when a plan needs its path.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np

from snamo.geometry import Pose
from snamo.grid.kernels import repair
from snamo.grid.search import WindowMin
from snamo.planners.context import GridWorld
from snamo.planners.plan import Action, Component, Kind
from snamo.planners.transit import Clear, attach, attach_offset, transit_from_field

if TYPE_CHECKING:
    from snamo.planners.call import Call

#: Two attachments of the goal point (in different grids) are at most 2*sqrt(2) cells apart.
SHARED_SLACK_CELLS = 2.0 * math.sqrt(2.0) + 1e-9


@dataclass
class GoalField:
    """Cost field from the goal cell with one obstacle removed, and its 5x5 minimum
    (computed per lookup: no second grid-sized array)."""

    cell: tuple[int, int]
    field: np.ndarray
    lower: WindowMin


@dataclass
class _Cached:
    goal: GoalField
    blocked: np.ndarray  # np.packbits of the blocked cells of the grid it was made in


class FieldCache:
    """Goal fields kept across calls (``PlannerConfig.incremental``), repaired, not
    recomputed, when the grid changed.

    A kept field is looked up by what it was made for (the goal, and which
    obstacles were removed: all candidates, or one) and the cell the goal attaches
    to in the current grid. The grid it was made in is kept as bits: when the
    current grid is the same, the field is reused as is (``exact``); when a few
    cells changed (new obstacles seen, outlines grown, an obstacle pushed), the
    field is repaired on a copy by :func:`~snamo.grid.kernels.repair.repair_field_kernel`
    (``repaired``: only the cells whose cost changed are touched; the values equal
    a fresh field's within 1e-4 m, above it by at most ``2**-19`` of the cost, so
    pruning loses nothing measurable and the plans' costs are those of a
    from-scratch call, see ``tests/test_incremental.py``); else the kept field of
    the same goal and cell whose grid is nearest to the current one (another
    obstacle's: the grids differ by that obstacle and this one) is repaired instead
    (``derived``); else, or when the repair would cost more than a fresh Dijkstra,
    it is recomputed (``misses``). Least recently used fields are dropped beyond ``max_bytes``.
    """

    #: Changed cells beyond this fraction of the grid: recompute rather than repair.
    MAX_CHANGED = 0.25
    #: A repair gives up after (grid cells / WORK_DIV) heap pops (a pop costs about
    #: three expansions of a fresh Dijkstra): then the field is recomputed.
    WORK_DIV = 8
    #: Kept fields tried, nearest first, before a missing field is recomputed.
    DONORS = 2

    def __init__(self, max_bytes: int = 64 << 20) -> None:
        self.max_bytes = max_bytes
        self._entries: OrderedDict[tuple[object, ...], _Cached] = OrderedDict()
        self._bytes = 0
        self.exact = 0
        self.repaired = 0
        #: Misses served by repairing another key's field (see :meth:`_nearest`).
        self.derived = 0
        #: Kept fields served as they are, as lower bounds (see :meth:`lower`).
        self.lowered = 0
        self.misses = 0

    def __len__(self) -> int:
        return len(self._entries)

    @property
    def nbytes(self) -> int:
        return self._bytes

    def get(
        self,
        key: tuple[object, ...],
        cell: tuple[int, int],
        blocked: np.ndarray,
        occ: np.ndarray,
        resolution: float,
        derive: bool = True,
    ) -> GoalField | None:
        """The kept field of ``key`` from ``cell``, brought to the current grid ``occ``
        (``blocked``: its packed blocked bits), or None (then compute and :meth:`put`).
        ``derive=False``: only ``key``'s own kept field, never another's."""
        e = self._entries.get(key)
        if e is not None and e.goal.cell == cell and np.array_equal(e.blocked, blocked):
            self._entries.move_to_end(key)
            self.exact += 1
            return e.goal
        own = e if e is not None and e.goal.cell == cell else None
        donors = self._nearest(key, cell, blocked, own) if derive else [own] if own else []
        for donor in donors:
            g = self._repair(donor, cell, blocked, occ, resolution)
            if g is not None:
                if donor is own:
                    self.repaired += 1
                else:
                    self.derived += 1
                self.put(key, g, blocked)
                return g
        self.misses += 1
        return None

    def knows_goal(self, goal: tuple[float, float]) -> bool:
        """Is a field from this goal kept (an earlier call planned to it)?"""
        return any(k[1:] == goal for k in self._entries)

    def lower(
        self, key: tuple[object, ...], cell: tuple[int, int], blocked: np.ndarray
    ) -> GoalField | None:
        """The kept field of ``key`` from ``cell`` as it is, if the grid it was made in
        blocked no cell that ``blocked`` leaves free (fewer blocked cells, no longer
        paths: a lower bound of the current costs), else None."""
        e = self._entries.get(key)
        if e is None or e.goal.cell != cell or np.any(e.blocked & ~blocked):
            return None
        self.lowered += 1
        return e.goal

    def _repair(
        self, e: _Cached, cell: tuple[int, int], blocked: np.ndarray, occ: np.ndarray, res: float
    ) -> GoalField | None:
        """``e``'s field brought to the grid ``occ`` on a copy, or None (too much changed)."""
        n = occ.size
        changed = np.flatnonzero(np.unpackbits(e.blocked ^ blocked, count=n)).astype(np.int64)
        if changed.size > self.MAX_CHANGED * n:
            return None
        f = np.array(e.goal.field, dtype=np.float32, order="C")  # a copy: others may hold it
        if repair.repair_field_kernel(occ, f.reshape(-1), changed, res, n // self.WORK_DIV) < 0:
            return None
        return GoalField(cell, f, WindowMin(f))

    def _nearest(
        self,
        key: tuple[object, ...],
        cell: tuple[int, int],
        blocked: np.ndarray,
        own: _Cached | None,
    ) -> list[_Cached]:
        """Of ``key``'s own kept field (``own``) and those of the same goal and cell
        (other obstacles', the call's with nothing removed), the :data:`DONORS` whose
        grids differ least from ``blocked``, nearest first: a field made in the
        current grid but with another obstacle removed is repaired at the cost of the
        cells the two obstacles shadow, often far less than ``key``'s own from an
        older grid (and the fewest changed cells is not always the cheapest repair:
        one new obstacle in a doorway changes most of a field, so a second donor is
        tried when the first repair gives up)."""
        found: list[tuple[int, int, _Cached]] = []
        if own is not None:
            found.append((int(np.bitwise_count(own.blocked ^ blocked).sum()), 0, own))
        for i, (k, e) in enumerate(self._entries.items()):
            if k == key or k[1:] != key[1:] or e.goal.cell != cell:
                continue
            found.append((int(np.bitwise_count(e.blocked ^ blocked).sum()), i + 1, e))
        found.sort(key=lambda t: (t[0], t[1]))
        return [e for _, _, e in found[: self.DONORS]]

    def put(self, key: tuple[object, ...], goal: GoalField, blocked: np.ndarray) -> None:
        """Keep ``goal`` (made in the grid ``blocked``); a field above a quarter of the
        budget is not kept (huge grids plan from scratch: their memory stays bounded)."""
        old = self._entries.pop(key, None)
        if old is not None:
            self._bytes -= old.goal.field.nbytes + old.blocked.nbytes
        size = goal.field.nbytes + blocked.nbytes
        if 4 * size > self.max_bytes:
            return
        self._entries[key] = _Cached(goal, blocked)
        self._bytes += size
        while self._bytes > self.max_bytes:
            _, e = self._entries.popitem(last=False)
            self._bytes -= e.goal.field.nbytes + e.blocked.nbytes

    def clear(self) -> None:
        self._entries.clear()
        self._bytes = 0


def goal_field(
    gw: GridWorld,
    call: Call,
    without: tuple[str, ...],
    clear: Clear | None = None,
    cache_key: str | None = None,
    mode: Literal["compute", "cached"] = "compute",
    prunes: Callable[[GoalField], bool] | None = None,
) -> GoalField | None:
    """Cost field from the goal's cell in the grid without the obstacles ``without``.

    An exact lower bound of every ``c3`` of a plan moving one of them (moving
    it elsewhere only blocks more cells than removing it), used to skip
    hopeless placements and as A*'s heuristic. Two are used: one per call
    without every candidate (a cheap first filter shared by all), and one per
    evaluated obstacle without just that obstacle (tighter), made on first need.
    With ``cache_key`` and a call cache, a field kept from an earlier call is
    reused while it is still a lower bound (:class:`FieldCache`). ``mode``
    ``"cached"``: only the kept field of ``cache_key``, reused or repaired (None rather
    than a new Dijkstra or a field derived from another's). ``prunes``: first that
    field as kept, not repaired, if its grid blocked no cell that is free now (a
    lower bound of the current field) and ``prunes`` says it suffices; such a field is
    good for pruning only, never a heuristic, never kept.
    """
    saved = {key: gw.grid.remove(key) for key in without}
    try:
        cell = attach(gw.grid, *call.q_goal.xy, clear)
        if cell is None:
            return None
        cache = call.cache if cache_key is not None else None
        key = (cache_key, call.q_goal.x, call.q_goal.y)
        blocked = np.empty(0, np.uint8)
        if cache is not None:
            blocked = np.packbits(gw.grid.occ != 0)
            if prunes is not None:
                low = cache.lower(key, cell, blocked)
                if low is not None and prunes(low):
                    return low
            kept = cache.get(
                key, cell, blocked, gw.grid.occ, gw.frame.resolution, derive=mode == "compute"
            )
            if kept is not None:
                call.stats.fields_reused += 1
                return kept
        if mode != "compute":
            return None
        f = gw.search.cost_field(gw.grid.occ, cell)
        call.stats.fields_computed += 1
        # Placements attach to a cell within two of q_sim's: the 5x5 minimum bounds c3.
        g = GoalField(cell, f, WindowMin(f))
        if cache is not None and f.flags.writeable:  # never keep a timed-out (inf) field
            cache.put(key, g, blocked)
        return g
    finally:
        for key_, mask in saved.items():
            gw.grid.restore(key_, mask)


def shared_goal_field(gw: GridWorld, call: Call) -> GoalField | None:
    """The call's goal field without every candidate, made on first need."""
    if call.goal_field is None and not call.goal_field_failed:
        call.goal_field = goal_field(gw, call, call.candidate_keys, cache_key="*")
        call.goal_field_failed = call.goal_field is None
    return call.goal_field


def own_goal_field(
    gw: GridWorld,
    call: Call,
    key: str,
    mode: Literal["compute", "cached"] = "compute",
    prunes: Callable[[GoalField], bool] | None = None,
) -> GoalField | None:
    """The goal field without the obstacle ``key`` (its own field), see :func:`goal_field`.

    Removes the obstacle wherever the simulation put it, and puts it back; the
    goal's segment to its cell is checked against every other entity here, and
    against the obstacle at its new place by the caller. With ``call.donor_wanted``
    (a goal's first call: nothing kept yet), the goal field with nothing removed is
    made first, once: each obstacle's field is then derived from it by repairing
    that obstacle's cells only (:meth:`FieldCache.get`), where another obstacle's
    field would also differ by that other obstacle's shadow. Later calls keep it
    up to date anyway (``WuLevihnPlanner._robot_field_limit``).
    """
    if mode == "compute" and call.donor_wanted:
        call.donor_wanted = False
        goal_field(gw, call, (), call.index.segment_clear, cache_key="")
    io = call.index.index_of[key]

    def clear(ax: float, ay: float, bx: float, by: float) -> bool:
        return call.index.segment_clear(ax, ay, bx, by, exclude=io)

    return goal_field(gw, call, (key,), clear, cache_key=key, mode=mode, prunes=prunes)


class LazyGoalField:
    """The goal field of one obstacle, made on first need, behind the shared one."""

    def __init__(self, gw: GridWorld, call: Call, key: str, shared: GoalField):
        self.gw, self.call, self.key, self.shared = gw, call, key, shared
        self.shared_slack = SHARED_SLACK_CELLS * gw.frame.resolution
        self._own: GoalField | None = None
        self._failed = False

    def own(self) -> GoalField | None:
        if self._own is None and not self._failed:
            self._own = own_goal_field(self.gw, self.call, self.key)
            self._failed = self._own is None
        return self._own

    def may_improve(self, cx: int, cy: int, cost_so_far: float, bound: bool) -> bool:
        """Can a c3 from cell (cx, cy) exist, and (with ``bound``) beat p_opt?

        The shared field may have attached the goal to another cell (at most two
        cells away) than this obstacle's search does: its bound gets that slack.
        """
        slack = self.shared_slack
        for f, s in ((self.shared, slack), (self._own, 0.0)):
            if f is None:
                continue
            lb = f.lower[cy, cx]
            if not math.isfinite(lb) or (bound and cost_so_far + lb - s > self.call.p_opt.cost):
                return False
        return True


@dataclass
class Leg:
    """The approach to one action's q_manip: ``c1`` (and ``c0``), costed first,
    its path materialised only when a plan needs it."""

    q_manip: Pose
    cell: tuple[int, int]
    cost: float
    c0: Component | None = None
    c1: Component | None = None

    @classmethod
    def of(cls, gw: GridWorld, call: Call, act: Action) -> Leg | None:
        grid = gw.grid
        q = act.q_manip
        cell = attach(grid, q.x, q.y, call.index.segment_clear)
        if cell is None or call.robot_field is None:
            return None
        d = float(call.robot_field[cell[1], cell[0]])
        if not math.isfinite(d):
            return None
        return cls(q, cell, call.start_offset + d + attach_offset(grid, cell, q.x, q.y))

    def materialise(self, gw: GridWorld, call: Call) -> Component | None:
        """The path of ``c1``, guided by the field from ``q_r``. The grid must hold
        the obstacle where it is (not where a simulated push put it): the caller
        restores its mask first, or ``c1`` could cut through its real place."""
        if self.c1 is None:
            assert call.robot_field is not None and call.start_cell is not None
            q = self.q_manip
            self.c1 = transit_from_field(
                gw.grid, gw.search, call.robot_field, call.q_r.xy, call.start_cell,
                q.xy, Kind.TRANSIT, q.yaw, goal_cell=self.cell,
            )  # fmt: skip
        return self.c1
