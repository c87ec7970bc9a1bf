"""GridFrame conversions, with the borders in mind."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from snamo.grid.frame import GridFrame


def test_from_bounds_cell_counts() -> None:
    assert GridFrame.from_bounds((0, 0, 10, 5), 1.0).shape == (5, 10)
    f = GridFrame.from_bounds((0, 0, 10, 5), 0.1)  # 10 / 0.1 = 100.00000000000001
    assert (f.nx, f.ny) == (100, 50)
    f = GridFrame.from_bounds((0, 0, 0.3, 0.7), 0.1)  # 2.9999999999999996, 6.999999999999999
    assert (f.nx, f.ny) == (3, 7)
    f = GridFrame.from_bounds((0, 0, 10.05, 5.01), 0.1)  # non-integer extents round up
    assert (f.nx, f.ny) == (101, 51)
    f = GridFrame.from_bounds((-3.5, -2.25, 1.5, 2.75), 0.25)  # negative origin
    assert (f.xmin, f.ymin, f.nx, f.ny) == (-3.5, -2.25, 20, 20)
    assert GridFrame.from_bounds((1, 1, 1, 1), 0.5).shape == (1, 1)  # degenerate: one cell
    for b, r in [((0, 0, 10.05, 5.01), 0.1), ((-3.5, -2.25, 1.5, 2.75), 0.25), ((0, 0, 1, 1), 3)]:
        f = GridFrame.from_bounds(b, r)
        assert GridFrame.cells_for(b, r) == f.size == f.nx * f.ny
        # the grid covers the bounds, and not by a whole cell more
        assert f.xmin + f.nx * r >= b[2] - 1e-9 and f.xmin + (f.nx - 1) * r < b[2]
        assert f.ymin + f.ny * r >= b[3] - 1e-9 and f.ymin + (f.ny - 1) * r < b[3]


@pytest.mark.parametrize(
    "bounds,res",
    [
        ((0.0, 0.0, 10.0, 5.0), 0.1),
        ((-3.5, -2.25, 1.5, 2.75), 0.25),
        ((-7.3, 1.1, -2.05, 4.0), 0.35),  # negative, non-integer extents
    ],
)
def test_world_to_cell_at_the_borders(bounds, res) -> None:
    f = GridFrame.from_bounds(bounds, res)
    xmin, ymin, xmax, ymax = bounds
    last = (f.nx - 1, f.ny - 1)
    assert f.world_to_cell(xmin, ymin) == (0, 0)
    assert f.world_to_cell(xmax, ymax) == last  # the north-east bound: last cell
    assert f.world_to_cell(math.nextafter(xmax, -math.inf), ymin) == (f.nx - 1, 0)
    assert f.world_to_cell(xmin, ymax) == (0, f.ny - 1)
    # clamping of points off the grid
    assert f.world_to_cell(xmin - 100, ymin - 1e-12) == (0, 0)
    assert f.world_to_cell(xmax + 100, ymax + 5 * res) == last
    assert f.world_to_cell(math.nextafter(xmin, -math.inf), ymin) == (0, 0)
    # every cell centre maps back to its cell; the corners of a cell, too (lower-left
    # belongs to it, upper-right to the next cell or is clamped)
    for ix in range(f.nx):
        for iy in (0, f.ny // 2, f.ny - 1):
            cx, cy = f.cell_to_world(ix, iy)
            assert f.world_to_cell(cx, cy) == (ix, iy)
            assert f.world_to_cell(cx - 0.49 * res, cy - 0.49 * res) == (ix, iy)
            assert f.world_to_cell(cx + 0.49 * res, cy + 0.49 * res) == (ix, iy)
            assert f.world_to_cell(cx + 0.51 * res, cy) == (min(ix + 1, f.nx - 1), iy)
    assert f.cell_to_world(0, 0) == pytest.approx((xmin + res / 2, ymin + res / 2))


def test_boundary_points_follow_the_cell_definition() -> None:
    """Cell ix covers [xmin + ix*res, xmin + (ix+1)*res), as computed in floating point."""
    f = GridFrame(-1.0, 2.0, 0.1, 30, 20)
    for ix in range(1, f.nx):
        edge = f.xmin + ix * f.resolution
        got = f.world_to_cell(edge, 2.05)[0]
        # floating point may put the computed edge a hair on either side; never further
        assert got in (ix - 1, ix)
        assert f.world_to_cell(edge + 1e-9, 2.05)[0] == ix
        assert f.world_to_cell(edge - 1e-9, 2.05)[0] == ix - 1


@settings(max_examples=100, deadline=None)
@given(
    st.floats(-50, 50),
    st.floats(-50, 50),
    st.floats(0.01, 2.0),
    st.integers(1, 60),
    st.integers(1, 60),
    st.integers(0, 2**32 - 1),
)
def test_vectorised_equals_scalar(xmin, ymin, res, nx, ny, seed) -> None:
    f = GridFrame(xmin, ymin, res, nx, ny)
    rng = np.random.default_rng(seed)
    w, h = nx * res, ny * res
    pts = np.column_stack(
        [rng.uniform(xmin - w, xmin + 2 * w, 60), rng.uniform(ymin - h, ymin + 2 * h, 60)]
    )
    # and the exact borders and cell edges
    edges = np.array(
        [
            [xmin, ymin],
            [xmin + w, ymin + h],
            [xmin + res, ymin + res],
            [xmin + (nx - 1) * res, ymin + (ny - 1) * res],
        ]
    )
    pts = np.vstack([pts, edges])
    cells = f.worlds_to_cells(pts)
    assert cells.dtype == np.int64 and cells.shape == (len(pts), 2)
    assert cells.tolist() == [list(f.world_to_cell(x, y)) for x, y in pts.tolist()]
    assert np.all((cells >= 0) & (cells < [nx, ny]))
    ic = np.column_stack([rng.integers(0, nx, 30), rng.integers(0, ny, 30)])
    wc = f.cells_to_world(ic)
    assert wc.dtype == np.float64
    assert wc.tolist() == [list(f.cell_to_world(int(a), int(b))) for a, b in ic]
    assert np.array_equal(f.worlds_to_cells(wc), ic)
    assert f.worlds_to_cells(np.empty((0, 2))).shape == (0, 2)
    assert f.cells_to_world(np.empty((0, 2), np.int32)).shape == (0, 2)


def test_infinite_coordinates_are_clamped_like_the_vectorised_version() -> None:
    f = GridFrame(0.0, 0.0, 0.5, 8, 6)
    pts = np.array([[np.inf, -np.inf], [-np.inf, 1.0], [1e300, -1e300]])
    got = f.worlds_to_cells(pts).tolist()
    assert got == [[7, 0], [0, 2], [7, 0]]
    assert [list(f.world_to_cell(x, y)) for x, y in pts.tolist()] == got


def test_contains_cell() -> None:
    f = GridFrame(0.0, 0.0, 1.0, 4, 3)
    assert f.contains_cell(0, 0) and f.contains_cell(3, 2)
    assert not f.contains_cell(4, 0) and not f.contains_cell(0, 3)
    assert not f.contains_cell(-1, 0) and not f.contains_cell(0, -1)


def test_cell_window() -> None:
    f = GridFrame(-2.0, -1.0, 0.5, 10, 8)  # x in [-2, 3), y in [-1, 3)
    assert f.cell_window(-1.9, -0.9, -1.6, -0.6) == (0, 0, 1, 1)
    assert f.cell_window(-1.5, -0.5, -0.6, 0.4) == (1, 1, 3, 3)
    # a box that touches a cell edge includes the cell beyond it (closed box)
    assert f.cell_window(-1.5, -0.5, -1.0, 0.0) == (1, 1, 3, 3)
    # the whole grid, and beyond it: clamped
    assert f.cell_window(-2.0, -1.0, 3.0, 3.0) == (0, 0, 10, 8)
    assert f.cell_window(-50, -50, 50, 50) == (0, 0, 10, 8)
    # partly outside
    assert f.cell_window(2.2, 2.6, 9.0, 9.0) == (8, 7, 10, 8)
    assert f.cell_window(-9.0, -9.0, -1.9, -0.9) == (0, 0, 1, 1)
    # wholly outside: an empty window whose indices still lie in [0, n]
    for box in [(5, 5, 6, 6), (-9, -9, -8, -8), (5, -9, 6, -8), (-9, 5, -8, 6)]:
        ix0, iy0, ix1, iy1 = f.cell_window(*box)
        assert (ix1 - ix0) * (iy1 - iy0) == 0
        assert 0 <= ix0 <= ix1 <= f.nx and 0 <= iy0 <= iy1 <= f.ny
        occ = np.zeros(f.shape)
        assert occ[iy0:iy1, ix0:ix1].size == 0
    # every point of a box lies in a cell of its window
    rng = np.random.default_rng(0)
    for _ in range(200):
        x0, x1 = np.sort(rng.uniform(-3, 4, 2))
        y0, y1 = np.sort(rng.uniform(-2, 4, 2))
        ix0, iy0, ix1, iy1 = f.cell_window(x0, y0, x1, y1)
        for x, y in rng.uniform([x0, y0], [x1, y1], size=(10, 2)):
            if f.xmin <= x < f.xmin + f.nx * f.resolution and f.ymin <= y < 3.0:
                ix, iy = f.world_to_cell(x, y)
                assert ix0 <= ix < ix1 and iy0 <= iy < iy1
