"""Footprint aggregation kernels (notes §6; :mod:`snamo.social.layer`): the sum, the
maximum and the number of the cells of a cost grid whose centres lie inside each of
many polygons, given translated (the placement cost of an obstacle's footprint at each
simulated push step, in one loop over the candidates).

Its own family, apart from :mod:`snamo.grid.kernels.social` (which builds the cost grid
this reads): it calls no other kernel. Self-contained (see :mod:`snamo.grid.kernels`):
the kernel reads only ``numpy`` and ``math``; :data:`SIGNATURES` gives its one type
signature.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def social_footprints(cost, xmin, ymin, res, coords, starts, dx, dy):
    """Sum, max and count of ``cost`` over the cells whose centre is inside each polygon.

    Polygon ``i`` is ``coords[starts[i]:starts[i+1]]`` (a ring, closed or not)
    translated by ``(dx[i], dy[i])``; even-odd rule by scanlines through the cell
    centres, cells off the grid ignored. A polygon containing no cell centre is given
    the cell holding its vertex mean (clamped onto the grid): count 1.
    """
    ny, nx = cost.shape
    m = starts.shape[0] - 1
    total = np.zeros(m, np.float64)
    peak = np.zeros(m, np.float64)
    count = np.zeros(m, np.int64)
    xs = np.empty(max(1, coords.shape[0]), np.float64)
    for i in range(m):
        a = starts[i]
        b = starts[i + 1]
        nv = b - a
        if nv >= 2 and coords[a, 0] == coords[b - 1, 0] and coords[a, 1] == coords[b - 1, 1]:
            nv -= 1
        if nv < 1:
            continue
        ox = dx[i]
        oy = dy[i]
        lo = np.inf
        hi = -np.inf
        for k in range(a, a + nv):
            lo = min(lo, coords[k, 1] + oy)
            hi = max(hi, coords[k, 1] + oy)
        r0 = max(0, math.ceil((lo - ymin) / res - 0.5) - 1)
        r1 = min(ny - 1, math.floor((hi - ymin) / res - 0.5) + 1)
        s = 0.0
        pk = 0.0
        cnt = 0
        for r in range(r0, r1 + 1):
            y = ymin + (r + 0.5) * res
            nc = 0
            j = a + nv - 1
            for k in range(a, a + nv):
                yk = coords[k, 1] + oy
                yj = coords[j, 1] + oy
                if (yk > y) != (yj > y):
                    xk = coords[k, 0] + ox
                    xj = coords[j, 0] + ox
                    xs[nc] = xk + (y - yk) * (xj - xk) / (yj - yk)
                    nc += 1
                j = k
            # insertion sort of the crossings
            for u in range(1, nc):
                t = xs[u]
                w = u - 1
                while w >= 0 and xs[w] > t:
                    xs[w + 1] = xs[w]
                    w -= 1
                xs[w + 1] = t
            for u in range(0, nc - 1, 2):
                c0 = max(0, math.ceil((xs[u] - xmin) / res - 0.5))
                c1 = min(nx - 1, math.ceil((xs[u + 1] - xmin) / res - 0.5) - 1)
                for c in range(c0, c1 + 1):
                    v = cost[r, c]
                    s += v
                    if cnt == 0 or v > pk:
                        pk = v
                    cnt += 1
        if cnt == 0:
            mx = 0.0
            my = 0.0
            for k in range(a, a + nv):
                mx += coords[k, 0] + ox
                my += coords[k, 1] + oy
            fx = min(max((mx / nv - xmin) / res, 0.0), nx - 1.0)
            fy = min(max((my / nv - ymin) / res, 0.0), ny - 1.0)
            v = cost[math.floor(fy), math.floor(fx)]
            s = v
            pk = v
            cnt = 1
        total[i] = s
        peak[i] = pk
        count[i] = cnt
    return total, peak, count


_F2 = "float64[:, ::1]"

#: Every kernel of this module and its argument types.
SIGNATURES: dict[str, str] = {
    "social_footprints": f"({_F2}, float64, float64, float64, {_F2}, int64[::1], float64[::1],"
    " float64[::1])",
}
