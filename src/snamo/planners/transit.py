"""Transit paths: grid A* between exact configurations (notes, section 8).

An exact configuration rarely sits on a free cell centre (a robot touching an
obstacle is on a blocked cell of the inflated grid). :func:`attach` picks the
nearest free cell within two cells of the point; the short segment to it is
part of the path and of its cost. The goal must be free in the exact
geometry (checked by the caller): a plan never ends inside an obstacle.

Searches can be guided by a cost field (:meth:`GridSearch.cost_field`): the
field from the goal in a grid with fewer blocked cells is an exact lower bound
and makes A* expand little more than the path itself; the field from the start
in the same grid gives every path cost from the start without a search.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from snamo.grid.frame import GridFrame
from snamo.grid.occupancy import OccupancyGrid
from snamo.grid.search import GridPath, GridSearch
from snamo.planners.plan import Component, Kind

# Neighbour offsets within two cells, nearest first (deterministic order).
_OFFSETS = sorted(
    ((dx, dy) for dx in range(-2, 3) for dy in range(-2, 3)),
    key=lambda d: (d[0] * d[0] + d[1] * d[1], d[1], d[0]),
)

Cell = tuple[int, int]
#: ``clear(ax, ay, bx, by)``: is the robot disc swept from a to b clear (exact polygons)?
Clear = Callable[[float, float, float, float], bool]


def attach(grid: OccupancyGrid, x: float, y: float, clear: Clear | None = None) -> Cell | None:
    """The free cell nearest to (x, y) among the cell holding it and its 2-ring.

    With ``clear``, only a cell whose joining segment is clear for the exact robot
    disc: a short segment from a point close to an obstacle can dip towards one of
    its vertices by several millimetres, which the grid cannot see.
    """
    f: GridFrame = grid.frame
    ix, iy = f.world_to_cell(x, y)
    occ = grid.occ
    if occ[iy, ix] == 0:  # the point's own cell centre is never farther than another's
        px, py = f.cell_to_world(ix, iy)
        if clear is None or clear(x, y, px, py):
            return (ix, iy)
    found: list[tuple[float, Cell]] = []
    for dx, dy in _OFFSETS:
        cx, cy = ix + dx, iy + dy
        if (dx or dy) and 0 <= cx < f.nx and 0 <= cy < f.ny and occ[cy, cx] == 0:
            px, py = f.cell_to_world(cx, cy)
            found.append((math.hypot(px - x, py - y), (cx, cy)))
    found.sort()
    for _, cell in found:
        if clear is None:
            return cell
        px, py = f.cell_to_world(*cell)
        if clear(x, y, px, py):
            return cell
    return None


def attach_offset(grid: OccupancyGrid, cell: Cell, x: float, y: float) -> float:
    """Length of the segment joining (x, y) to its attached cell's centre."""
    px, py = grid.frame.cell_to_world(*cell)
    return math.hypot(px - x, py - y)


def _component(
    search: GridSearch,
    cells: np.ndarray,
    grid_cost: float,
    start: tuple[float, float],
    goal: tuple[float, float],
    kind: Kind,
    end_yaw: float | None,
) -> Component:
    pts = search.frame.cells_to_world(cells)
    head = math.hypot(pts[0, 0] - start[0], pts[0, 1] - start[1])
    tail = math.hypot(pts[-1, 0] - goal[0], pts[-1, 1] - goal[1])
    rows = [pts]
    if head > 1e-9:
        rows.insert(0, np.array([start], dtype=np.float64))
    if tail > 1e-9:
        rows.append(np.array([goal], dtype=np.float64))
    points = np.concatenate(rows) if len(rows) > 1 else pts
    length = grid_cost + head + tail
    return Component(kind, points, length, length, end_yaw)


def transit(
    grid: OccupancyGrid,
    search: GridSearch,
    start: tuple[float, float],
    goal: tuple[float, float],
    kind: Kind = Kind.TRANSIT,
    end_yaw: float | None = None,
    goal_cell: Cell | None = None,
    heuristic: np.ndarray | None = None,
    clear: Clear | None = None,
    astar: Callable[[Cell, Cell, float], GridPath] | None = None,
    max_cost: float = math.inf,
) -> Component | None:
    """Shortest grid path from ``start`` to ``goal`` in the current grid, or None.

    ``heuristic``: a consistent lower-bound field of the cost to ``goal_cell``
    (metres), e.g. the cost field from it in a grid with fewer blocked cells.
    ``clear``: exact check of the segments joining the end points to the grid.
    ``astar(a, b, max_cost)``: the grid search between the attached cells, if not
    ``search.astar`` with ``heuristic`` (e.g. one answered from a cache).
    ``max_cost``: None as well when the grid path alone would cost more (metres).
    """
    a = attach(grid, *start, clear)
    b = goal_cell if goal_cell is not None else attach(grid, *goal, clear)
    if a is None or b is None or grid.occ[b[1], b[0]] != 0:
        return None
    if astar is not None:
        path = astar(a, b, max_cost)
    else:
        path = search.astar(grid.occ, a, b, heuristic, max_cost=max_cost)
    if not path.found:
        return None
    return _component(search, path.cells, path.cost, start, goal, kind, end_yaw)


def transit_from_field(
    grid: OccupancyGrid,
    search: GridSearch,
    field: np.ndarray,
    start: tuple[float, float],
    start_cell: Cell,
    goal: tuple[float, float],
    kind: Kind = Kind.TRANSIT,
    end_yaw: float | None = None,
    clear: Clear | None = None,
    goal_cell: Cell | None = None,
) -> Component | None:
    """The path from ``start`` to ``goal`` given ``field``, the cost field from
    ``start_cell`` in the current grid: one A* from the goal back to the start,
    guided by the exact field, then reversed."""
    b = goal_cell if goal_cell is not None else attach(grid, *goal, clear)
    if b is None or not math.isfinite(field[b[1], b[0]]):
        return None
    path = search.astar(grid.occ, b, start_cell, field)
    if not path.found:
        return None
    return _component(search, path.cells[::-1], path.cost, start, goal, kind, end_yaw)


def straight(
    kind: Kind, a: tuple[float, float], b: tuple[float, float], weight: float, end_yaw: float
) -> Component:
    """A straight component (the push c2), cost = ``weight`` * length."""
    length = math.hypot(b[0] - a[0], b[1] - a[1])
    return Component(kind, np.array([a, b], dtype=np.float64), length, weight * length, end_yaw)


def transit_paying(
    grid: OccupancyGrid,
    search: GridSearch,
    occ: np.ndarray,
    cost: np.ndarray,
    start: tuple[float, float],
    goal: tuple[float, float],
    kind: Kind = Kind.TRANSIT,
    end_yaw: float | None = None,
    clear: Clear | None = None,
) -> tuple[Component, float] | None:
    """The cheapest path from ``start`` to ``goal`` in ``occ`` (the grid's occupancy, or
    more blocked) when each move also pays the per-cell ``cost`` layer (people's
    personal space: :meth:`GridSearch.astar_cost`), with its extra cost beyond the
    length (metres), or None. End points attach in ``grid`` as :func:`transit`'s."""
    a = attach(grid, *start, clear)
    b = attach(grid, *goal, clear)
    if a is None or b is None or occ[a[1], a[0]] != 0 or occ[b[1], b[0]] != 0:
        return None
    path = search.astar_cost(occ, cost, a, b)
    if not path.found:
        return None
    pts = search.frame.cells_to_world(path.cells)
    seg = np.hypot(np.diff(pts[:, 0]), np.diff(pts[:, 1]))
    grid_len = float(seg.sum())
    comp = _component(search, path.cells, grid_len, start, goal, kind, end_yaw)
    return comp, max(0.0, path.cost - grid_len)
