"""A plain-Python reference of the social occupation cost layer (the oracle's side).

Imports nothing from snamo: it implements the definition of snamo.social.layer's
module doc step by step, the slow and obvious way (brute-force distance transform,
the published full-sweep Zhang-Suen, one Dijkstra per skeleton cell).
"""

from __future__ import annotations

import heapq
import itertools
import math

import numpy as np
import shapely

TABLE = ((0.0, 1.0), (0.275, 1.0), (0.45, 0.90), (0.70, 0.78), (0.90, 0.70), (1.20, 0.60),
         (1.50, 0.50))  # fmt: skip


def free_cells(polygons, xmin, ymin, res, nx, ny) -> list[list[bool]]:
    """free[iy][ix]: the cell centre is inside no polygon (shapely's test)."""
    free = [[True] * nx for _ in range(ny)]
    for iy in range(ny):
        for ix in range(nx):
            x, y = xmin + (ix + 0.5) * res, ymin + (iy + 0.5) * res
            if any(shapely.contains_xy(p, x, y) for p in polygons):
                free[iy][ix] = False
    return free


def clearance(free, res) -> list[list[float]]:
    """Distance to the nearest blocked centre (outside the grid counts), minus half a cell."""
    ny, nx = len(free), len(free[0])
    blocked = [(ix, iy) for iy in range(-1, ny + 1) for ix in range(-1, nx + 1)
               if not (0 <= ix < nx and 0 <= iy < ny) or not free[iy][ix]]  # fmt: skip
    out = [[0.0] * nx for _ in range(ny)]
    for iy in range(ny):
        for ix in range(nx):
            if free[iy][ix]:
                d = min(math.hypot(ix - bx, iy - by) for bx, by in blocked)
                out[iy][ix] = max(d - 0.5, 0.0) * res
    return out


def _nbrs(img, iy, ix):
    """P2..P9: N, NE, E, SE, S, SW, W, NW with north = +y; outside the grid is 0."""
    ny, nx = len(img), len(img[0])

    def at(y, x):
        return 1 if 0 <= y < ny and 0 <= x < nx and img[y][x] else 0

    return [at(iy + 1, ix), at(iy + 1, ix + 1), at(iy, ix + 1), at(iy - 1, ix + 1),
            at(iy - 1, ix), at(iy - 1, ix - 1), at(iy, ix - 1), at(iy + 1, ix - 1)]  # fmt: skip


def _a(p):
    return sum(1 for i in range(8) if p[i] == 0 and p[(i + 1) % 8] == 1)


def zhang_suen(free):
    """Zhang & Suen (1984), full parallel sweeps, until an iteration deletes nothing."""
    img = [row[:] for row in free]
    ny, nx = len(img), len(img[0])
    while True:
        changed = False
        for sub in (0, 1):
            dels = []
            for iy in range(ny):
                for ix in range(nx):
                    if not img[iy][ix]:
                        continue
                    p = _nbrs(img, iy, ix)
                    p2, p4, p6, p8 = p[0], p[2], p[4], p[6]
                    if not (2 <= sum(p) <= 6 and _a(p) == 1):
                        continue
                    if sub == 0 and p2 * p4 * p6 == 0 and p4 * p6 * p8 == 0:
                        dels.append((iy, ix))
                    if sub == 1 and p2 * p4 * p8 == 0 and p2 * p6 * p8 == 0:
                        dels.append((iy, ix))
            for iy, ix in dels:
                img[iy][ix] = False
            changed = changed or bool(dels)
        if not changed:
            return img


def prune(skel, clear, res, ratio, length):
    """Remove spurs: components of non-junction cells with an end point that touch a
    junction and lie within ratio * clearance(J) + length of J (J: the touching
    junction of largest clearance, lowest flat index on ties)."""
    ny, nx = len(skel), len(skel[0])
    kind = {}
    for iy in range(ny):
        for ix in range(nx):
            if skel[iy][ix]:
                a = _a(_nbrs(skel, iy, ix))
                kind[(iy, ix)] = "junction" if a >= 3 else ("end" if a == 1 else "path")
    out = [row[:] for row in skel]
    seen = set()
    for start, k in sorted(kind.items()):
        if k == "junction" or start in seen:
            continue
        comp, todo, junctions = [], [start], set()
        seen.add(start)
        while todo:
            c = todo.pop()
            comp.append(c)
            for dy in (-1, 0, 1):
                for dx in (-1, 0, 1):
                    q = (c[0] + dy, c[1] + dx)
                    if q == c or q not in kind:
                        continue
                    if kind[q] == "junction":
                        junctions.add(q)
                    elif q not in seen:
                        seen.add(q)
                        todo.append(q)
        if not junctions or not any(kind[c] == "end" for c in comp):
            continue
        j = min(junctions, key=lambda q: (-clear[q[0]][q[1]], q[0] * nx + q[1]))
        r = ratio * clear[j[0]][j[1]] + length
        if all(math.hypot((c[1] - j[1]) * res, (c[0] - j[0]) * res) <= r for c in comp):
            for c in comp:
                out[c[0]][c[1]] = False
    return out


def table_value(c: float) -> float:
    xs = [x for x, _ in TABLE]
    ys = [v for _, v in TABLE]
    if c <= xs[0]:
        return ys[0]
    for (x0, y0), (x1, y1) in itertools.pairwise(TABLE):
        if c <= x1:
            return y0 + (y1 - y0) * (c - x0) / (x1 - x0)
    return ys[-1]


def geodesic(free, src):
    """Path lengths (cells) from src over free cells: 8-connected, no corner cutting."""
    ny, nx = len(free), len(free[0])
    dist = {src: 0.0}
    heap = [(0.0, src)]
    while heap:
        d, (iy, ix) = heapq.heappop(heap)
        if d > dist[(iy, ix)]:
            continue
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                qy, qx = iy + dy, ix + dx
                if (dy, dx) == (0, 0) or not (0 <= qy < ny and 0 <= qx < nx):
                    continue
                if not free[qy][qx]:
                    continue
                if dx and dy and not (free[iy][qx] and free[qy][ix]):
                    continue
                nd = d + (math.sqrt(2.0) if dx and dy else 1.0)
                if nd < dist.get((qy, qx), math.inf):
                    dist[(qy, qx)] = nd
                    heapq.heappush(heap, (nd, (qy, qx)))
    return dist


def layer(polygons, xmin, ymin, res, nx, ny, decay=0.95, decay_length=0.1, ratio=1.5,
          length=0.1):  # fmt: skip
    """(free, clearance, raw skeleton, skeleton, cost) as numpy arrays [iy, ix]."""
    free = free_cells(polygons, xmin, ymin, res, nx, ny)
    clear = clearance(free, res)
    raw = zhang_suen(free)
    skel = prune(raw, clear, res, ratio, length)
    cost = [[0.0] * nx for _ in range(ny)]
    for iy in range(ny):
        for ix in range(nx):
            if not skel[iy][ix]:
                continue
            v = table_value(clear[iy][ix])
            for (qy, qx), d in geodesic(free, (iy, ix)).items():
                cost[qy][qx] = max(cost[qy][qx], v * decay ** (d * res / decay_length))
    return tuple(np.array(a) for a in (free, clear, raw, skel, cost))


def placement(cost, xmin, ymin, res, polygon) -> float:
    """area * mean cost of the cells whose centre the polygon contains (the default)."""
    ny, nx = cost.shape
    vals = [
        cost[iy, ix]
        for iy in range(ny)
        for ix in range(nx)
        if shapely.contains_xy(polygon, xmin + (ix + 0.5) * res, ymin + (iy + 0.5) * res)
    ]
    if not vals:
        c = np.asarray(polygon.exterior.coords)[:-1].mean(axis=0)
        ix = min(max(int((c[0] - xmin) // res), 0), nx - 1)
        iy = min(max(int((c[1] - ymin) // res), 0), ny - 1)
        vals = [cost[iy, ix]]
    return float(np.mean(vals)) * polygon.area


def clearance_fast(free, res) -> list[list[float]]:
    """:func:`clearance`, the same brute force over every blocked centre, vectorised
    with numpy (for maps of thousands of cells)."""
    ny, nx = len(free), len(free[0])
    blocked = np.array([(ix, iy) for iy in range(-1, ny + 1) for ix in range(-1, nx + 1)
                        if not (0 <= ix < nx and 0 <= iy < ny) or not free[iy][ix]],
                       dtype=float)  # fmt: skip
    out = [[0.0] * nx for _ in range(ny)]
    cells = [(ix, iy) for iy in range(ny) for ix in range(nx) if free[iy][ix]]
    for k in range(0, len(cells), 512):
        chunk = np.array(cells[k : k + 512], dtype=float)
        dx = chunk[:, None, 0] - blocked[None, :, 0]
        d = np.hypot(dx, chunk[:, None, 1] - blocked[None, :, 1])
        for (ix, iy), dm in zip(cells[k : k + 512], d.min(axis=1), strict=True):
            out[int(iy)][int(ix)] = max(float(dm) - 0.5, 0.0) * res
    return out


def cost_one_sweep(free, clear, skel, res, decay=0.95, decay_length=0.1):
    """The cost of :func:`layer` (max over skeleton cells of value x decay ** distance),
    by one Dijkstra from every skeleton cell at once: ``value * decay ** (d / L)`` is
    largest where ``d - ln(value) / k`` is least (``k = -ln(decay) / L``), so each
    source starts at that offset."""
    ny, nx = len(free), len(free[0])
    k = -math.log(decay) * res / decay_length  # per cell of path length
    dist = {}
    heap = []
    for iy in range(ny):
        for ix in range(nx):
            if skel[iy][ix]:
                v = table_value(clear[iy][ix])
                if v > 0.0:
                    d0 = -math.log(v) / k
                    if d0 < dist.get((iy, ix), math.inf):
                        dist[(iy, ix)] = d0
                        heapq.heappush(heap, (d0, (iy, ix)))
    while heap:
        d, (iy, ix) = heapq.heappop(heap)
        if d > dist[(iy, ix)]:
            continue
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                qy, qx = iy + dy, ix + dx
                if (dy, dx) == (0, 0) or not (0 <= qy < ny and 0 <= qx < nx):
                    continue
                if not free[qy][qx] or (dx and dy and not (free[iy][qx] and free[qy][ix])):
                    continue
                nd = d + (math.sqrt(2.0) if dx and dy else 1.0)
                if nd < dist.get((qy, qx), math.inf):
                    dist[(qy, qx)] = nd
                    heapq.heappush(heap, (nd, (qy, qx)))
    cost = np.zeros((ny, nx))
    for (iy, ix), d in dist.items():
        cost[iy, ix] = math.exp(-k * d)
    return cost


def layer_fast(polygons, xmin, ymin, res, nx, ny, decay=0.95, decay_length=0.1, ratio=1.5,
               length=0.1):  # fmt: skip
    """:func:`layer`'s cost with :func:`clearance_fast` and :func:`cost_one_sweep`."""
    free = free_cells(polygons, xmin, ymin, res, nx, ny)
    clear = clearance_fast(free, res)
    skel = prune(zhang_suen(free), clear, res, ratio, length)
    return cost_one_sweep(free, clear, skel, res, decay, decay_length)
