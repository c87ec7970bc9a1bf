"""Raster and polygon-geometry kernels against shapely and hand-made cases."""

from __future__ import annotations

import math

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Point, Polygon

from snamo.grid.kernels.polygon import (
    centring_yaw_many,
    inflated_polygon_mask,
    points_polygon_distance,
    polygon_bearing_span_many,
    polygon_in_sector_many,
)

TAU = 2.0 * math.pi


def convex_polygon(rng: np.random.Generator) -> np.ndarray:
    """Convex hull of random points (open ring, CCW)."""
    while True:
        c = rng.uniform(-5, 5, 2)
        pts = c + rng.normal(0, rng.uniform(0.2, 2.0), size=(int(rng.integers(3, 12)), 2))
        hull = shapely.MultiPoint(pts).convex_hull
        if hull.geom_type == "Polygon" and hull.area > 1e-2:
            return np.asarray(hull.exterior.coords)[:-1]


def star_polygon(rng: np.random.Generator) -> np.ndarray:
    """Random star-shaped (usually non-convex) simple polygon, random orientation."""
    n = int(rng.integers(3, 14))
    while True:  # angular gaps < pi (so the centre sees every edge from inside)
        gaps = rng.uniform(0.2, 1.0, n)
        gaps *= TAU / gaps.sum()
        if gaps.max() < 0.9 * math.pi:
            break
    ang = rng.uniform(0, TAU) + np.cumsum(gaps)
    r = rng.uniform(0.3, 1.0, len(ang)) * rng.uniform(0.5, 3.0)
    c = rng.uniform(-5, 5, 2)
    v = c + np.stack([r * np.cos(ang), r * np.sin(ang)], axis=1)
    return v[::-1].copy() if rng.random() < 0.5 else v


def random_polygon(rng: np.random.Generator) -> np.ndarray:
    return convex_polygon(rng) if rng.random() < 0.5 else star_polygon(rng)


def signed_distance(poly: Polygon, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """shapely reference: distance outside, minus the boundary distance inside."""
    pts = shapely.points(x, y)
    d = shapely.distance(poly, pts)
    db = shapely.distance(poly.exterior, pts)
    return np.where(d > 0, d, -db)


# -- inflated_polygon_mask --------------------------------------------------------------------


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([0.0, 0.0, 0.05, 0.3, 1.0]))
def test_inflated_mask_matches_shapely(seed: int, radius_scale: float) -> None:
    rng = np.random.default_rng(seed)
    verts = random_polygon(rng)
    poly = Polygon(verts)
    assert poly.is_valid
    radius = radius_scale * rng.uniform(0.5, 1.5)
    res = rng.uniform(0.03, 0.4)
    xmin, ymin = rng.uniform(-12, -6, 2)
    lo = verts.min(axis=0) - radius
    hi = verts.max(axis=0) + radius
    # a window around the inflated box, sometimes cut short on some sides
    ix0 = math.floor((lo[0] - xmin) / res) + int(rng.integers(-3, 4))
    iy0 = math.floor((lo[1] - ymin) / res) + int(rng.integers(-3, 4))
    nxw = max(0, math.floor((hi[0] - xmin) / res) + 1 - ix0 + int(rng.integers(-3, 4)))
    nyw = max(0, math.floor((hi[1] - ymin) / res) + 1 - iy0 + int(rng.integers(-3, 4)))
    ix0, iy0 = max(ix0, 0), max(iy0, 0)
    mask = inflated_polygon_mask(verts, xmin, ymin, res, ix0, iy0, nxw, nyw, radius)
    assert mask.shape == (nyw, nxw) and mask.dtype == np.bool_
    if nxw == 0 or nyw == 0:
        return
    cx = xmin + (ix0 + np.arange(nxw) + 0.5) * res
    cy = ymin + (iy0 + np.arange(nyw) + 0.5) * res
    gx, gy = np.meshgrid(cx, cy)
    sd = signed_distance(poly, gx.ravel(), gy.ravel()).reshape(gx.shape)
    sure = np.abs(sd - radius) > 1e-9
    expected = sd <= radius
    assert np.array_equal(mask[sure], expected[sure])
    # a closed ring gives the same mask
    closed = np.vstack([verts, verts[:1]])
    assert np.array_equal(
        mask, inflated_polygon_mask(closed, xmin, ymin, res, ix0, iy0, nxw, nyw, radius)
    )


def test_inflated_mask_hand_cases() -> None:
    square = np.array([[1.0, 1.0], [3.0, 1.0], [3.0, 3.0], [1.0, 3.0]])
    # res 1, cell centres at k + .5: centres inside the square are (1.5..2.5)^2
    m = inflated_polygon_mask(square, 0.0, 0.0, 1.0, 0, 0, 5, 5, 0.0)
    exp = np.zeros((5, 5), bool)
    exp[1:3, 1:3] = True
    assert np.array_equal(m, exp)
    # radius 0.6 adds the orthogonal neighbours (distance .5) but not the corners (.707)
    m = inflated_polygon_mask(square, 0.0, 0.0, 1.0, 0, 0, 5, 5, 0.6)
    exp[0, 1:3] = exp[3, 1:3] = exp[1:3, 0] = exp[1:3, 3] = True
    assert np.array_equal(m, exp)
    # a window offset into the grid, and integer-typed vertices
    m2 = inflated_polygon_mask(square.astype(int), 0.0, 0.0, 1.0, 1, 2, 3, 2, 0.6)
    assert np.array_equal(m2, exp[2:4, 1:4])
    # empty windows
    assert inflated_polygon_mask(square, 0.0, 0.0, 1.0, 0, 0, 0, 4, 1.0).shape == (4, 0)
    # an L-shape (non-convex): the notch stays free
    ell = np.array([[0, 0], [4, 0], [4, 1], [1, 1], [1, 4], [0, 4]], float)
    m = inflated_polygon_mask(ell, 0.0, 0.0, 0.5, 0, 0, 8, 8, 0.0)
    assert m[0, :].all() and m[:, 0].all() and not m[4:, 4:].any()


# -- points_polygon_distance ------------------------------------------------------------------


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_points_polygon_distance_matches_shapely(seed: int) -> None:
    rng = np.random.default_rng(seed)
    verts = random_polygon(rng)
    poly = Polygon(verts)
    lo = verts.min(axis=0) - 2
    hi = verts.max(axis=0) + 2
    px = rng.uniform(lo[0], hi[0], 200)
    py = rng.uniform(lo[1], hi[1], 200)
    px[:3], py[:3] = verts[:3, 0], verts[:3, 1]  # on vertices
    d = points_polygon_distance(px, py, verts)
    ref = shapely.distance(poly, shapely.points(px, py))
    np.testing.assert_allclose(d, ref, rtol=0, atol=1e-9)
    sd = signed_distance(poly, px, py)
    sure = np.abs(sd) > 1e-9
    assert np.array_equal(d[sure] == 0.0, sd[sure] < 0)  # the even-odd inside test


# -- polygon_in_sector_many -------------------------------------------------------------------


def sector_shape(x, y, yaw, rmin, rmax, fov) -> Polygon:
    """The annular sector as a shapely polygon with fine arcs (chord error < 2e-6 r)."""
    if fov >= TAU:
        t = np.linspace(0, TAU, 3000, endpoint=False)
        outer = np.stack([x + rmax * np.cos(t), y + rmax * np.sin(t)], 1)
        if rmin <= 0:
            return Polygon(outer)
        inner = np.stack([x + rmin * np.cos(t), y + rmin * np.sin(t)], 1)
        return Polygon(outer, [inner[::-1]])
    t = np.linspace(yaw - fov / 2, yaw + fov / 2, max(16, int(fov / 0.002)))
    outer = np.stack([x + rmax * np.cos(t), y + rmax * np.sin(t)], 1)
    if rmin <= 0:
        ring = np.vstack([[[x, y]], outer])
    else:
        inner = np.stack([x + rmin * np.cos(t), y + rmin * np.sin(t)], 1)
        ring = np.vstack([outer, inner[::-1]])
    return Polygon(ring)


def reference_in_sector(poly, x, y, yaw, rmin, rmax, fov, dm=1e-3, da=1e-3) -> bool | None:
    """True / False when the answer is clear by margins ``dm`` (m) and ``da`` (rad); else None."""
    p = Point(x, y)
    if poly.distance(p) == 0.0:
        return False if poly.exterior.distance(p) > 1e-9 else None
    if (
        rmax - dm > rmin + dm
        and fov - 2 * da > 0
        and sector_shape(x, y, yaw, rmin + dm, rmax - dm, fov - 2 * da).covers(poly)
    ):
        return True
    grown = sector_shape(x, y, yaw, max(rmin - dm, 0.0), rmax + dm, min(fov + 2 * da, TAU))
    if not grown.covers(poly):
        return False
    return None


def vertices_in_wedge(verts, x, y, yaw, fov) -> bool:
    """The tempting but wrong angular test for fov > pi: every vertex in the cone."""
    b = np.arctan2(verts[:, 1] - y, verts[:, 0] - x)
    return bool(np.all(angle_diff(b, yaw) <= fov / 2))


def test_polygon_in_sector_matches_shapely() -> None:
    rng = np.random.default_rng(2024)
    counts = {True: 0, False: 0, None: 0}
    wide_true = 0
    trap = 0  # wide cone, every vertex inside it, polygon not (an edge crosses the gap)
    for it in range(200):
        verts = random_polygon(rng)
        poly = Polygon(verts)
        c = np.asarray(poly.centroid.coords[0])
        size = float(np.max(np.linalg.norm(verts - c, axis=1)))
        m = 16
        th = rng.uniform(0, TAU, m)
        if it % 4 == 3:
            # wide cone turned away from a nearby polygon: its gap behind the sensor
            # is narrower than the polygon, which may straddle it
            fov = rng.uniform(1.5 * math.pi, TAU - 0.05)
            rmin = 0.0 if rng.random() < 0.5 else rng.uniform(0.0, 0.3)
            rmax = 3 * size + 1.0
            dist = rng.uniform(0.3, 1.5, m) * size
            away = math.pi
        else:
            u = rng.random()
            fov = (
                TAU
                if u < 0.2
                else (rng.uniform(math.pi, TAU) if u < 0.6 else rng.uniform(0.2, 3.2))
            )
            rmin = 0.0 if rng.random() < 0.4 else rng.uniform(0.0, 2.0)
            rmax = rmin + rng.uniform(0.5, 3.0) + 2 * size
            dist = rng.uniform(0.0, rmax + size, m)
            away = 0.0
        px = c[0] + dist * np.cos(th)
        py = c[1] + dist * np.sin(th)
        towards = np.arctan2(c[1] - py, c[0] - px) + away
        yaw = np.where(rng.random(m) < 0.7, towards + rng.normal(0, 0.3, m), rng.uniform(-4, 4, m))
        got = polygon_in_sector_many(px, py, yaw, verts, rmin, rmax, fov)
        assert got.shape == (m,) and got.dtype == np.bool_
        for i in range(m):
            ref = reference_in_sector(poly, px[i], py[i], yaw[i], rmin, rmax, fov)
            counts[ref] += 1
            if ref is not None:
                assert got[i] == ref, (verts.tolist(), px[i], py[i], yaw[i], rmin, rmax, fov)
                wide_true += bool(ref and fov > math.pi)
                trap += bool(
                    not ref
                    and fov > math.pi
                    and poly.distance(Point(px[i], py[i])) >= rmin + 1e-3
                    and vertices_in_wedge(verts, px[i], py[i], yaw[i], fov)
                    and np.all(np.hypot(verts[:, 0] - px[i], verts[:, 1] - py[i]) < rmax)
                )
    # the generator must exercise both answers, wide cones that see the polygon, and the
    # trap of wide cones (every vertex in the cone, an edge through the gap)
    assert counts[True] > 150 and counts[False] > 500 and wide_true > 50, counts
    assert trap > 20, trap


def test_polygon_in_sector_hand_cases() -> None:
    sq = np.array([[4.0, -0.5], [5.0, -0.5], [5.0, 0.5], [4.0, 0.5]])  # ahead on +x
    o = np.zeros(1)

    def see(verts, yaw, rmin, rmax, fov, x=0.0, y=0.0) -> bool:
        return bool(polygon_in_sector_many(o + x, o + y, o + yaw, verts, rmin, rmax, fov)[0])

    assert see(sq, 0.0, 0.0, 6.0, math.radians(30))
    assert not see(sq, math.pi, 0.0, 6.0, math.radians(30))  # looking away
    assert not see(sq, 0.0, 0.0, 6.0, math.radians(10))  # too narrow
    assert not see(sq, 0.0, 0.0, 5.0, math.radians(30))  # far corners at 5.02 > rmax
    assert not see(sq, 0.0, 4.1, 6.0, math.radians(30))  # near edge at 4 < rmin
    assert see(sq, 0.0, 3.9, 6.0, math.radians(30))
    # scalar yaw is accepted and broadcast
    assert polygon_in_sector_many(np.zeros(3), np.zeros(3), 0.0, sq, 0, 6, 1.0).all()
    # a closed ring is the same polygon
    assert see(np.vstack([sq, sq[:1]]), 0.0, 0.0, 6.0, math.radians(30))

    # fov > 180°: an edge crossing the excluded wedge (behind) with both ends outside it
    bar = np.array([[-2.2, -3.0], [-2.0, -3.0], [-2.0, 3.0], [-2.2, 3.0]])
    fov300 = math.radians(300)
    bearings = np.degrees(np.arctan2(bar[:, 1], bar[:, 0]))
    assert np.all(np.abs(bearings) <= 150.0)  # every vertex is inside the cone...
    assert not see(bar, 0.0, 0.5, 5.0, fov300)  # ...but the polygon is not
    assert see(bar, 0.0, 0.5, 5.0, TAU)  # full circle: it is
    assert see(bar, math.pi, 0.5, 5.0, math.radians(120))  # turned round, narrower cone
    # fov = 360° with rmin > 0: an edge dips into the inner disc, no vertex does
    strip = np.array([[-3.0, 0.5], [3.0, 0.5], [3.0, 0.7], [-3.0, 0.7]])
    assert np.all(np.hypot(strip[:, 0], strip[:, 1]) > 3.0)
    assert not see(strip, 0.0, 1.0, 10.0, TAU)
    assert see(strip, 0.0, 0.4, 10.0, TAU)
    assert see(strip, math.pi / 2, 0.4, 10.0, math.radians(161.5))  # span is 161.08°
    assert not see(strip, math.pi / 2, 0.4, 10.0, math.radians(160.5))
    # a sensor inside (or on) the polygon never sees it whole
    assert not see(sq, 0.0, 0.0, 100.0, TAU, x=4.5, y=0.0)
    assert not see(sq, 0.0, 0.0, 100.0, TAU, x=4.0, y=0.0)
    # fov exactly 180°, an edge lying on a boundary ray: the boundary counts as inside
    half = np.array([[0.5, 0.0], [2.0, 0.0], [2.0, 1.0], [0.5, 1.0]])
    assert see(half, math.pi / 2, 0.0, 3.0, math.pi)
    assert not see(half, math.pi / 2 + 0.01, 0.0, 3.0, math.pi)


# -- centring_yaw_many ------------------------------------------------------------------------


def gap_centre(verts: np.ndarray, x: float, y: float) -> tuple[float, float]:
    """Reference for convex polygons: complement of the largest gap of vertex bearings."""
    b = np.sort(np.arctan2(verts[:, 1] - y, verts[:, 0] - x))
    gaps = np.diff(np.concatenate([b, [b[0] + TAU]]))
    k = int(np.argmax(gaps))
    start = b[(k + 1) % len(b)]
    span = TAU - gaps[k]
    return start + span / 2, span


def angle_diff(a, b):
    return np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b)))))


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_centring_yaw_convex(seed: int) -> None:
    rng = np.random.default_rng(seed)
    verts = convex_polygon(rng)
    poly = Polygon(verts)
    c = np.asarray(poly.centroid.coords[0])
    th = rng.uniform(0, TAU, 40)
    r = rng.uniform(0.0, 8.0, 40)
    px, py = c[0] + r * np.cos(th), c[1] + r * np.sin(th)
    outside = shapely.distance(poly, shapely.points(px, py)) > 1e-3
    px, py = px[outside], py[outside]
    if px.size == 0:
        return
    yaw = centring_yaw_many(px, py, verts)
    assert np.all((yaw > -math.pi - 1e-12) & (yaw <= math.pi + 1e-12))
    ref = np.array([gap_centre(verts, x, y) for x, y in zip(px, py, strict=True)])
    assert np.all(angle_diff(yaw, ref[:, 0]) < 1e-9)
    y2, span = polygon_bearing_span_many(px, py, verts)
    np.testing.assert_allclose(span, ref[:, 1], atol=1e-9)
    assert np.array_equal(y2, yaw)
    # the centring heading is the one that makes the tightest cone fit
    for x, y, s, yw in zip(px, py, span, yaw, strict=True):
        ok = polygon_in_sector_many([x], [y], [yw], verts, 0.0, 100.0, min(s + 1e-6, TAU))
        assert ok[0]
        if s > 2e-3:
            assert not polygon_in_sector_many([x], [y], [yw], verts, 0.0, 100.0, s - 1e-3)[0]


def test_centring_yaw_hand_cases() -> None:
    sq = np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]])
    for tx, ty in [(5, 0), (0, 5), (-5, 0), (0, -5), (-5, -5), (4, -4)]:  # symmetric views
        yaw = centring_yaw_many(np.array([-tx]), np.array([-ty]), sq)[0]
        assert angle_diff(yaw, math.atan2(ty, tx)) < 1e-12
    # behind the sensor, across the ±pi seam: still (-pi, pi]
    yaw = centring_yaw_many(np.array([5.0]), np.array([0.0]), sq)[0]
    assert math.isclose(abs(yaw), math.pi)
    # a non-convex "C" around the sensor seen over 300°: the largest gap between vertex
    # bearings (140°) lies inside what the polygon covers, so a vertex-only rule fails
    b = np.radians([-150.0, -10.0, 10.0, 150.0])
    outer = np.stack([3 * np.cos(b), 3 * np.sin(b)], 1)
    inner = np.stack([0.9 * np.cos(b), 0.9 * np.sin(b)], 1)[::-1]
    c_shape = np.vstack([outer, inner])
    assert Polygon(c_shape).is_valid and not Polygon(c_shape).contains(Point(0, 0))
    yaw, span = polygon_bearing_span_many(np.zeros(1), np.zeros(1), c_shape)
    assert abs(yaw[0]) < 1e-12 and math.isclose(span[0], math.radians(300))
    assert angle_diff(gap_centre(c_shape, 0.0, 0.0)[0], math.radians(100)) < 1e-9  # the trap
    see = polygon_in_sector_many(
        np.zeros(2), np.zeros(2), [0.0, math.radians(100)], c_shape, 0.0, 4.0, math.radians(301)
    )
    assert see.tolist() == [True, False]
    assert reference_in_sector(Polygon(c_shape), 0.0, 0.0, 0.0, 0.0, 4.0, math.radians(301))
