"""Input checks where Python hands data to the numba kernels (memory safety).

A numba kernel does no bounds checking (unless ``NUMBA_BOUNDSCHECK=1``, which CI
turns on for the kernel and simulation tests): a NaN coordinate, a radius of
``1e297`` or a window larger than the grid turns into an out-of-range integer index
inside the kernel, and then into a write outside an array. So every value a kernel
turns into an index is checked here first, in Python, and refused with a
``ValueError`` (a bug of the caller, not of the input file: the scenario loader
refuses such files long before, e.g. a robot radius below the grid resolution).

Kept apart from the kernels themselves so that the checks never run inside a loop
and the kernel modules stay free of Python-side policy. Where each kernel's inputs
are checked:

- rasterisation (``inflated_polygon_mask``): :func:`polygon_mask` here, the only way
  the occupancy grid, the social layer and the MCAP map reach it (finite vertices and
  origin, positive resolution, a window inside the grid budget, a radius clamped to
  the window's reach, coordinates that fit an index);
- searches (A*, Dijkstra): :class:`snamo.grid.search.GridSearch` checks the occupancy
  shape and dtype, start and goal cells against the grid, heuristic fields' shape;
- ``window_min``: clips its window to the grid (any integer cell is safe);
- sensor sectors, point-polygon distances, bearing spans: their wrappers check that
  every point array has the same length and that vertices are ``(n, 2)``; they only
  index by loop counters, never by a coordinate;
- the push bounds and the field repair: called by the planner on fields of its own
  grid (same frame by construction), with cell indices clamped (bounds) or made by
  ``np.flatnonzero`` over the grid (repair);
- the social layer's kernels: grids the layer builds itself, indexed by their shape.

``NUMBA_BOUNDSCHECK=1`` (CI's second pass, ``.ci/run``) makes any access this misses
an ``IndexError``.
"""

from __future__ import annotations

import math

import numpy as np

from snamo.grid.frame import MAX_CELLS
from snamo.grid.kernels.polygon import inflated_polygon_mask

#: Largest absolute value of a coordinate divided by the resolution (cells): far below
#: 2**63, so every float -> int conversion of a kernel stays exact and in range.
MAX_CELL_COORD = 2.0**40


def _finite(name: str, v: float) -> float:
    f = float(v)
    if not math.isfinite(f):
        raise ValueError(f"{name} must be finite, got {v!r}")
    return f


def _index(name: str, v: int, lo: int, hi: int) -> int:
    i = int(v)
    if i != v or not lo <= i <= hi:
        raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {v!r}")
    return i


def polygon_vertices_checked(verts: np.ndarray) -> np.ndarray:
    """``verts`` as a contiguous float64 ``(n, 2)`` array of finite values."""
    v = np.ascontiguousarray(verts, dtype=np.float64)
    if v.ndim != 2 or v.shape[1] != 2:
        raise ValueError(f"polygon vertices must be an (n, 2) array, got shape {v.shape}")
    if not np.isfinite(v).all():
        raise ValueError("polygon vertices must be finite numbers")
    return v


def polygon_mask(
    verts: np.ndarray,
    xmin: float,
    ymin: float,
    res: float,
    ix0: int,
    iy0: int,
    nxw: int,
    nyw: int,
    radius: float,
) -> np.ndarray:
    """:func:`~snamo.grid.kernels.polygon.inflated_polygon_mask` with its inputs checked.

    Refuses (``ValueError``) non-finite values, a non-positive resolution, a negative
    or oversized window and coordinates too far from the grid to index; a radius
    beyond the farthest distance between the window and the polygon is clamped to it,
    which does not change the mask (every window cell is within reach either way).
    """
    v = polygon_vertices_checked(verts)
    xmin, ymin, res = _finite("xmin", xmin), _finite("ymin", ymin), _finite("res", res)
    if res <= 0.0:
        raise ValueError(f"the resolution must be positive, got {res!r}")
    nxw = _index("the window width", nxw, 0, MAX_CELLS)
    nyw = _index("the window height", nyw, 0, MAX_CELLS)
    if nxw * nyw > MAX_CELLS:
        raise ValueError(f"a {nxw} x {nyw} window is larger than {MAX_CELLS:,} cells")
    ix0 = _index("ix0", ix0, 0, int(MAX_CELL_COORD))
    iy0 = _index("iy0", iy0, 0, int(MAX_CELL_COORD))
    radius = float(radius)
    if math.isnan(radius):
        raise ValueError("the inflation radius must not be NaN")
    if len(v):
        lo = np.minimum(v.min(axis=0), (xmin + ix0 * res, ymin + iy0 * res))
        hi = np.maximum(v.max(axis=0), (xmin + (ix0 + nxw) * res, ymin + (iy0 + nyw) * res))
        reach = float(np.hypot(*(hi - lo))) + res
        if radius > reach:
            radius = reach  # same mask: every cell of the window is already within reach
        far = max(float(np.abs(v[:, 0] - xmin).max()), float(np.abs(v[:, 1] - ymin).max()))
        if (far + max(radius, 0.0)) / res > MAX_CELL_COORD:
            raise ValueError(
                f"polygon coordinates {far:g} m from the grid origin are too far to index "
                f"at resolution {res:g}"
            )
    return inflated_polygon_mask(v, xmin, ymin, res, ix0, iy0, nxw, nyw, radius)
