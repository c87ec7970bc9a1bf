"""Social occupation cost layer kernels (notes §6; :mod:`snamo.social.layer`): exact
Euclidean distance transform, Zhang-Suen thinning, spur pruning, max-product
spreading (the layer's cost over a footprint: :mod:`snamo.grid.kernels.footprint`).

Every grid is indexed ``[iy, ix]``; the layer pads its grids with one blocked cell.
Self-contained (see :mod:`snamo.grid.kernels`): the kernels here call only kernels of
this module and read only names defined here. :data:`SIGNATURES` gives each kernel its
one type signature; :func:`social_spread` is a Python wrapper (it sorts the sources
with numpy, which numba would compile a sort for).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_SOC_INF = 1e30
#: A work budget that never runs out (a kernel run in one go).
_ALL = 1 << 62


@njit(cache=True)
def _social_edt_1d(f, n, d, v, z):
    """Felzenszwalb-Huttenlocher lower envelope: d[q] = min_p (q - p)^2 + f[p]."""
    k = 0
    v[0] = 0
    z[0] = -_SOC_INF
    z[1] = _SOC_INF
    for q in range(1, n):
        if f[q] >= _SOC_INF:
            continue
        if f[v[0]] >= _SOC_INF:
            v[0] = q
            continue
        s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * q - 2.0 * v[k])
        while s <= z[k]:
            k -= 1
            s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * q - 2.0 * v[k])
        k += 1
        v[k] = q
        z[k] = s
        z[k + 1] = _SOC_INF
    if f[v[0]] >= _SOC_INF:
        for q in range(n):
            d[q] = _SOC_INF
        return
    k = 0
    for q in range(n):
        while z[k + 1] < q:
            k += 1
        d[q] = (q - v[k]) * (q - v[k]) + f[v[k]]


@njit(cache=True)
def social_edt_rows(free, out, r0, r1):
    """First pass of :func:`social_edt` over rows ``r0 .. r1 - 1``: along x, into ``out``."""
    ny, nx = free.shape
    m = max(nx, ny)
    f = np.empty(m, np.float64)
    d = np.empty(m, np.float64)
    v = np.empty(m, np.int64)
    z = np.empty(m + 1, np.float64)
    for iy in range(r0, r1):  # along x: 0 on blocked cells, inf elsewhere
        for ix in range(nx):
            f[ix] = _SOC_INF if free[iy, ix] else 0.0
        _social_edt_1d(f, nx, d, v, z)
        for ix in range(nx):
            out[iy, ix] = d[ix]


@njit(cache=True)
def social_edt_cols(out, c0, c1):
    """Second pass of :func:`social_edt` over columns ``c0 .. c1 - 1``: along y, in place
    (every row's first pass done)."""
    ny, nx = out.shape
    m = max(nx, ny)
    f = np.empty(m, np.float64)
    d = np.empty(m, np.float64)
    v = np.empty(m, np.int64)
    z = np.empty(m + 1, np.float64)
    for ix in range(c0, c1):
        for iy in range(ny):
            f[iy] = out[iy, ix]
        _social_edt_1d(f, ny, d, v, z)
        for iy in range(ny):
            out[iy, ix] = d[iy]


@njit(cache=True)
def social_edt(free):
    """Squared distance (cells) from each cell centre to the nearest blocked cell centre
    (the two passes in one go; the layer runs them in chunks of rows and columns)."""
    ny, nx = free.shape
    out = np.empty((ny, nx), np.float64)
    social_edt_rows(free, out, 0, ny)
    social_edt_cols(out, 0, nx)
    return out


@njit(cache=True)
def _social_nbrs(img, iy, ix, p):
    """p[0..7] = P2..P9 of Zhang-Suen: N, NE, E, SE, S, SW, W, NW (north = +y)."""
    p[0] = img[iy + 1, ix]
    p[1] = img[iy + 1, ix + 1]
    p[2] = img[iy, ix + 1]
    p[3] = img[iy - 1, ix + 1]
    p[4] = img[iy - 1, ix]
    p[5] = img[iy - 1, ix - 1]
    p[6] = img[iy, ix - 1]
    p[7] = img[iy + 1, ix - 1]


@njit(cache=True)
def _social_crossings(p):
    """A(P1): number of 0 -> 1 transitions in the cyclic sequence P2..P9, P2."""
    a = 0
    for i in range(8):
        if not p[i] and p[(i + 1) % 8]:
            a += 1
    return a


@njit(cache=True)
def _social_thin_luts():
    """Deletability by Zhang-Suen of a cell from its neighbour code, per sub-iteration.

    Bit ``i`` of the code is ``P(i + 2)``: N, NE, E, SE, S, SW, W, NW (north = +y).
    """
    lut = np.zeros((2, 256), np.bool_)
    p = np.zeros(8, np.bool_)
    for code in range(256):
        b = 0
        for i in range(8):
            p[i] = (code >> i) & 1
            b += p[i]
        if b < 2 or b > 6 or _social_crossings(p) != 1:
            continue
        lut[0, code] = not (p[0] and p[2] and p[4]) and not (p[2] and p[4] and p[6])
        lut[1, code] = not (p[0] and p[2] and p[6]) and not (p[0] and p[4] and p[6])
    return lut


@njit(cache=True)
def _social_code(img, c, off):
    code = 0
    for i in range(8):
        if img[c + off[i]]:
            code |= 1 << i
    return code


#: Thinning state counters (:func:`social_thin_run`): candidates, sub-iteration, idle
#: sub-iterations, iteration, phase, index within the phase, deletions, next candidates.
THIN_M, THIN_SUB, THIN_IDLE, THIN_IT, THIN_PHASE, THIN_K, THIN_ND, THIN_MM = range(8)
#: Phase of a finished thinning.
THIN_DONE = 7


@njit(cache=True)
def social_thin_state(free):
    """The state of a thinning of ``free`` not yet begun: the image (flat), the candidate,
    next, deletion, fails, seen and changed arrays, and the counters (``THIN_*``)."""
    ny, nx = free.shape
    n = nx * ny
    img = free.copy().ravel()
    ctr = np.zeros(8, np.int64)
    return (
        img,
        np.empty(n, np.int64),
        np.empty(n, np.int64),
        np.empty(n, np.int64),
        np.zeros(n, np.int8),
        np.zeros(n, np.int64),
        np.zeros(n, np.int64),
        ctr,
    )


@njit(cache=True)
def social_thin_run(nx, img, cand, nxt, dels, fails, seen, changed, ctr, budget):
    """Go on with a thinning (:func:`social_thin`) for about ``budget`` cells of work
    (a row of the first scan, a candidate examined, a deletion: each its cells), then
    stop where it is; the work done. ``ctr[THIN_PHASE] == THIN_DONE`` once finished.

    Phases: 0 the scan for the first candidates (by rows), 1 a sub-iteration's start,
    2 its deletability tests (the image unchanged: parallel, as published), 3 its
    deletions, 4 and 5 the next candidates, 6 their copy.
    """
    n = img.shape[0]
    ny = n // nx
    lut = _social_thin_luts()
    off = np.array([nx, nx + 1, 1, -nx + 1, -nx, -nx - 1, -1, nx - 1], np.int64)
    m, sub, idle, it = ctr[THIN_M], ctr[THIN_SUB], ctr[THIN_IDLE], ctr[THIN_IT]
    phase, k, nd, mm = ctr[THIN_PHASE], ctr[THIN_K], ctr[THIN_ND], ctr[THIN_MM]
    work = 0
    while work < budget and phase != THIN_DONE:
        if phase == 0:  # the first candidates, row by row (rows 1 .. ny - 2)
            if k == 0:
                k = 1
            while k < ny - 1 and work < budget:
                for ix in range(1, nx - 1):
                    c = k * nx + ix
                    if img[c] and _social_code(img, c, off) != 255:
                        cand[m] = c
                        m += 1
                k += 1
                work += nx
            if k >= ny - 1:
                phase, k = 1, 0
        elif phase == 1:
            if not (m > 0 and idle < 2):
                phase = THIN_DONE
            else:
                it += 1
                nd = 0
                phase, k = 2, 0
        elif phase == 2:  # deletability, the image unchanged
            while k < m and work < budget:
                c = cand[k]
                if lut[sub, _social_code(img, c, off)]:
                    dels[nd] = c
                    nd += 1
                k += 1
                work += 1
            if k >= m:
                phase, k = 3, 0
        elif phase == 3:  # the deletions
            while k < nd and work < budget:
                c = dels[k]
                img[c] = False
                changed[c] = it
                for i in range(8):
                    changed[c + off[i]] = it
                k += 1
                work += 1
            if k >= nd:
                phase, k, mm = 4, 0, 0
        elif phase == 4:  # examined cells: drop those examined twice with no change
            while k < m and work < budget:
                c = cand[k]
                k += 1
                work += 1
                if not img[c]:
                    continue
                if changed[c] == it:
                    fails[c] = 0
                else:
                    fails[c] += 1
                if fails[c] < 2 and seen[c] != it:
                    seen[c] = it
                    nxt[mm] = c
                    mm += 1
            if k >= m:
                phase, k = 5, 0
        elif phase == 5:  # and the live neighbours of deleted cells
            while k < nd and work < budget:
                c = dels[k]
                for i in range(8):
                    q = c + off[i]
                    if img[q] and seen[q] != it:
                        seen[q] = it
                        fails[q] = 0
                        nxt[mm] = q
                        mm += 1
                k += 1
                work += 1
            if k >= nd:
                phase, k = 6, 0
        else:  # phase 6 (copied, not swapped: numba optimises fixed arrays better)
            while k < mm and work < budget:
                cand[k] = nxt[k]
                k += 1
                work += 1
            if k >= mm:
                m = mm
                idle = idle + 1 if nd == 0 else 0
                sub = 1 - sub
                phase, k = 1, 0
    ctr[THIN_M], ctr[THIN_SUB], ctr[THIN_IDLE], ctr[THIN_IT] = m, sub, idle, it
    ctr[THIN_PHASE], ctr[THIN_K], ctr[THIN_ND], ctr[THIN_MM] = phase, k, nd, mm
    return work


@njit(cache=True)
def social_thin(free):
    """Zhang-Suen thinning (1984) of a padded boolean image (border cells must be False).

    Parallel sub-iterations as published; only cells whose 8-neighbourhood changed
    since they were last examined in both sub-iterations are re-examined, which
    gives the same fixpoint as full sweeps in O(cells) work. In one go; the layer
    runs :func:`social_thin_run` in chunks.
    """
    ny, nx = free.shape
    img, cand, nxt, dels, fails, seen, changed, ctr = social_thin_state(free)
    social_thin_run(nx, img, cand, nxt, dels, fails, seen, changed, ctr, _ALL)
    return img.reshape(ny, nx)


@njit(cache=True)
def social_prune(skel, clear, res, ratio, length):
    """Remove the spurs of a padded skeleton; ``clear`` is the clearance (metres).

    A cell is an end point when A(P1) == 1, a junction when A(P1) >= 3 (crossing
    numbers, robust to the 4-connected corners thinning leaves). A spur is an
    8-connected component of non-junction cells holding an end point and touching a
    junction; with ``J`` its touching junction of largest clearance (lowest index on
    ties), it is removed when every cell lies within ``ratio * clear[J] + length``
    metres of ``J``. One pass, all spurs judged on the unpruned skeleton.
    """
    ny, nx = skel.shape
    n = nx * ny
    kind = np.zeros(n, np.int8)  # 0 none, 1 path, 2 end, 3 junction
    p = np.zeros(8, np.bool_)
    for iy in range(1, ny - 1):
        for ix in range(1, nx - 1):
            if skel[iy, ix]:
                _social_nbrs(skel, iy, ix, p)
                a = _social_crossings(p)
                kind[iy * nx + ix] = 3 if a >= 3 else (2 if a == 1 else 1)
    out = skel.copy()
    comp = np.zeros(n, np.int64)  # component label + 1
    stack = np.empty(n, np.int64)
    members = np.empty(n, np.int64)
    label = 0
    for s in range(n):
        if kind[s] == 0 or kind[s] == 3 or comp[s] != 0:
            continue
        label += 1
        comp[s] = label
        top = 0
        stack[0] = s
        top = 1
        nm = 0
        has_end = False
        best = -1
        while top > 0:
            top -= 1
            c = stack[top]
            members[nm] = c
            nm += 1
            if kind[c] == 2:
                has_end = True
            for dy in range(-1, 2):
                for dx in range(-1, 2):
                    if dy == 0 and dx == 0:
                        continue
                    q = c + dy * nx + dx
                    if kind[q] == 3:
                        qy = q // nx
                        qx = q - qy * nx
                        by = best // nx
                        bx = best - by * nx
                        if (
                            best < 0
                            or clear[qy, qx] > clear[by, bx]
                            or (clear[qy, qx] == clear[by, bx] and q < best)
                        ):
                            best = q
                    elif kind[q] != 0 and comp[q] == 0:
                        comp[q] = label
                        stack[top] = q
                        top += 1
        if not has_end or best < 0:
            continue
        jy = best // nx
        jx = best - jy * nx
        r = ratio * clear[jy, jx] + length
        r2 = r * r
        inside = True
        for k in range(nm):
            c = members[k]
            cy = c // nx
            cx = c - cy * nx
            ddx = (cx - jx) * res
            ddy = (cy - jy) * res
            if ddx * ddx + ddy * ddy > r2:
                inside = False
                break
        if inside:
            for k in range(nm):
                c = members[k]
                cy = c // nx
                out[cy, c - cy * nx] = False
    return out


@njit(cache=True)
def social_spread_state(free, seed, src):
    """The state of a spreading (:func:`social_spread`) not yet begun, ``src`` the flat
    indices of the sources sorted by key: keys, settled cells, the orthogonal and the
    diagonal queues (cells, keys) and the counters (queue lengths and heads, next
    source)."""
    n = free.size
    seedf = seed.reshape(n)
    key = np.full(n, np.inf)
    for i in range(src.shape[0]):
        key[src[i]] = seedf[src[i]]
    # a cell enters each queue at most once: the keys a queue receives do not
    # decrease, so a second entry would not improve the first (no growth needed)
    return (
        key,
        np.zeros(n, np.bool_),
        np.empty(n, np.int32),
        np.empty(n, np.float64),
        np.empty(n, np.int32),
        np.empty(n, np.float64),
        np.zeros(5, np.int64),
    )


@njit(cache=True)
def social_spread_run(free, seed, step, src, key, done, oc, ok, dc, dk, ctr, budget):
    """Go on with a spreading for about ``budget`` queue heads taken (each a cell's
    work), then stop where it is; the work done. ``ctr`` = orthogonal and diagonal
    queue lengths and heads, next source; finished when every queue is empty."""
    ny, nx = free.shape
    n = nx * ny
    freef = free.reshape(n)
    seedf = seed.reshape(n)
    ns = src.shape[0]
    no, nd, io, idg, isrc = ctr[0], ctr[1], ctr[2], ctr[3], ctr[4]
    diag = step * math.sqrt(2.0)
    # orthogonal moves, then diagonal ones with their two orthogonal cells
    orth = np.array([-nx, -1, 1, nx], np.int64)
    dgo = np.array([-nx - 1, -nx + 1, nx - 1, nx + 1], np.int64)
    dgx = np.array([-1, 1, -1, 1], np.int64)
    dgy = np.array([-nx, -nx, nx, nx], np.int64)
    work = 0
    while work < budget:
        # the least head of the three queues (ties: sources, orthogonal, diagonal)
        best = np.inf
        which = -1
        if isrc < ns:
            best = seedf[src[isrc]]
            which = 0
        if io < no and ok[io] < best:
            best = ok[io]
            which = 1
        if idg < nd and dk[idg] < best:
            best = dk[idg]
            which = 2
        if which < 0:
            break
        work += 1
        if which == 0:
            c = src[isrc]
            isrc += 1
        elif which == 1:
            c = np.int64(oc[io])
            io += 1
        else:
            c = np.int64(dc[idg])
            idg += 1
        if done[c] or best > key[c]:
            continue
        done[c] = True
        k1 = best + step
        for t in range(4):
            q = c + orth[t]
            if freef[q] and k1 < key[q]:
                key[q] = k1
                oc[no] = q
                ok[no] = k1
                no += 1
        k2 = best + diag
        for t in range(4):
            q = c + dgo[t]
            if freef[q] and k2 < key[q] and freef[c + dgx[t]] and freef[c + dgy[t]]:
                key[q] = k2
                dc[nd] = q
                dk[nd] = k2
                nd += 1
    ctr[0], ctr[1], ctr[2], ctr[3], ctr[4] = no, nd, io, idg, isrc
    return work


def spread_sources(free: np.ndarray, seed: np.ndarray) -> np.ndarray:
    """The sources of a spreading: the flat indices of the free cells with a finite
    seed, sorted by it (a stable sort: ties in flat index order)."""
    freef = free.reshape(-1)
    seedf = seed.reshape(-1)
    src = np.flatnonzero(freef & (seedf < np.inf)).astype(np.int64)
    return np.ascontiguousarray(src[np.argsort(seedf[src], kind="stable")])


def spread_finished(ctr: np.ndarray, src: np.ndarray) -> bool:
    """Is a spreading whose counters are ``ctr`` finished (every queue empty)?"""
    return bool(ctr[2] >= ctr[0] and ctr[3] >= ctr[1] and ctr[4] >= src.shape[0])


def social_spread(free: np.ndarray, seed: np.ndarray, step: float) -> np.ndarray:
    """Multi-source shortest paths of ``key = seed + step * path length (cells)``.

    ``seed`` holds each source's key (``inf`` elsewhere); moves over free cells,
    8-connected, of length 1 or sqrt(2), a diagonal only when both orthogonal cells
    are free (no corner cutting). Exact Dijkstra with three FIFO queues instead of a
    heap (the sorted sources, the orthogonal and the diagonal relaxations): cells
    are settled in non-decreasing key order, so each queue receives non-decreasing
    keys and the least of the three heads is the next cell. O(cells) after sorting
    the sources (a stable sort: ties in flat index order). Returns the least key per
    cell (inf where no source reaches). The border cells must be blocked.
    """
    free = np.ascontiguousarray(free, dtype=np.bool_)
    seed = np.ascontiguousarray(seed, dtype=np.float64)
    src = spread_sources(free, seed)
    key, done, oc, ok, dc, dk, ctr = social_spread_state(free, seed, src)
    social_spread_run(free, seed, float(step), src, key, done, oc, ok, dc, dk, ctr, _ALL)
    return key.reshape(free.shape)


_B2 = "boolean[:, ::1]"
_F2 = "float64[:, ::1]"

#: Every kernel of this module and its argument types, callees before their callers.
SIGNATURES: dict[str, str] = {
    "_social_edt_1d": "(float64[::1], int64, float64[::1], int64[::1], float64[::1])",
    "social_edt_rows": f"({_B2}, {_F2}, int64, int64)",
    "social_edt_cols": f"({_F2}, int64, int64)",
    "social_edt": f"({_B2},)",
    "_social_nbrs": f"({_B2}, int64, int64, boolean[::1])",
    "_social_crossings": "(boolean[::1],)",
    "_social_thin_luts": "()",
    "_social_code": "(boolean[::1], int64, int64[::1])",
    "social_thin_state": f"({_B2},)",
    "social_thin_run": "(int64, boolean[::1], int64[::1], int64[::1], int64[::1], int8[::1],"
    " int64[::1], int64[::1], int64[::1], int64)",
    "social_thin": f"({_B2},)",
    "social_prune": f"({_B2}, {_F2}, float64, float64, float64)",
    "social_spread_state": f"({_B2}, {_F2}, int64[::1])",
    "social_spread_run": f"({_B2}, {_F2}, float64, int64[::1], float64[::1], boolean[::1],"
    " int32[::1], float64[::1], int32[::1], float64[::1], int64[::1], int64)",
}

#: Kernels called by kernels above and from Python too (the warm-up loads these and the
#: kernels no kernel calls: :func:`snamo.sim.warmup.entries`).
CALLED_FROM_PYTHON: tuple[str, ...] = (
    "social_edt_rows",
    "social_edt_cols",
    "social_thin_state",
    "social_thin_run",
)
