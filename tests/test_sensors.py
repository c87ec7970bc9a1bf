"""Simulated sensors (notes §6): geometric views, hull merging, identification, occlusion."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, Polygon, box

from snamo.geometry import Pose
from snamo.scenario.model import SensorSpec
from snamo.sim.identify import Identifiability
from snamo.sim.sensors import SensingResult, Sensors, sector_diameter, sector_polygon
from snamo.world.knowledge import Knowledge, KnownObstacle, Movability
from snamo.world.world import Obstacle, Wall, World

DEG = math.pi / 180.0
CLASSES = frozenset({"box"})


def world(obstacles=(), walls=()) -> World:
    return World((-10.0, -10.0, 10.0, 10.0), tuple(walls), {o.id: o for o in obstacles})


def know(w: World, knows: str = "walls") -> Knowledge:
    return Knowledge.seeded(w, knows, CLASSES, CLASSES)


def sensors(
    w: World,
    geo: SensorSpec = SensorSpec(0.0, 3.0, 90 * DEG),
    sem: SensorSpec | None = None,
    occlusion: bool = False,
) -> Sensors:
    return Sensors(geo, sem or geo, w, occlusion=occlusion, resolution=0.05)


def area(g) -> float:
    return float(shapely.area(g))


def same(a, b) -> bool:
    return area(shapely.symmetric_difference(a, b)) <= 1e-9


# -- the cone polygon -------------------------------------------------------------------


@pytest.mark.parametrize(
    ("rmin", "fov"), [(0.0, 90 * DEG), (0.5, 90 * DEG), (0.0, 2 * math.pi), (0.5, 2 * math.pi)]
)
def test_sector_polygon_lies_inside_the_true_sector(rmin: float, fov: float) -> None:
    rmax, yaw = 2.0, 30 * DEG
    p = sector_polygon(1.0, -1.0, yaw, rmin, rmax, fov, segments_per_rad=64)
    assert p.is_valid
    true_area = 0.5 * fov * (rmax**2 - rmin**2)
    assert area(p) == pytest.approx(true_area, rel=2e-3)
    assert area(p) <= true_area + 1e-12
    # densified boundary points are all within the annulus (and the wedge)
    pts = shapely.get_coordinates(shapely.segmentize(p.boundary, 0.01))
    d = np.hypot(pts[:, 0] - 1.0, pts[:, 1] + 1.0)
    assert d.max() <= rmax + 1e-9
    assert d.min() >= rmin - 1e-9
    if fov < 2 * math.pi:
        far = d > 1e-6
        b = np.arctan2(pts[far, 1] + 1.0, pts[far, 0] - 1.0)
        dev = np.abs((b - yaw + math.pi) % (2 * math.pi) - math.pi)
        assert dev.max() <= 0.5 * fov + 1e-9


def test_cone_method_is_a_sector_of_the_spec() -> None:
    s = sensors(world(), SensorSpec(0.3, 2.0, 60 * DEG))
    c = s.cone(s.geometric, Pose(0.0, 0.0, 0.0))
    assert c.contains(Point(1.0, 0.0))
    assert not c.contains(Point(0.1, 0.0))  # inside min_range
    assert not c.contains(Point(1.0, 0.8))  # outside the 60 degree wedge
    assert not c.contains(Point(2.1, 0.0))


def test_sector_diameter() -> None:
    assert sector_diameter(SensorSpec(0.0, 2.0, 60 * DEG)) == pytest.approx(2.0)
    assert sector_diameter(SensorSpec(0.0, 2.0, 120 * DEG)) == pytest.approx(
        2 * 2 * math.sin(60 * DEG)
    )
    assert sector_diameter(SensorSpec(0.0, 2.0, 2 * math.pi)) == pytest.approx(4.0)
    assert sector_diameter(SensorSpec(1.0, 2.0, 1e-6)) == pytest.approx(1.0, abs=1e-5)


# -- geometric sensor ---------------------------------------------------------------------


def test_partly_seen_obstacle_is_added_with_exactly_the_seen_part() -> None:
    truth_poly = box(1.0, 0.5, 2.0, 1.5)  # straddles the +45 degree ray
    w = world([Obstacle("b", "box", truth_poly)])
    k = know(w)
    s = sensors(w)
    pose = Pose(0.0, 0.0, 0.0)
    v0 = k.version
    res = s.sense(w, k, pose)
    assert res.new == ["b"] and res.identified == [] and res.changed
    ko = k.obstacles["b"]
    expected = truth_poly.intersection(s.cone(s.geometric, pose))
    assert 0.1 < area(expected) < area(truth_poly) - 0.1
    assert area(ko.polygon) == pytest.approx(area(expected), abs=1e-9)
    assert same(ko.polygon, expected)
    assert not ko.complete and ko.cls is None
    assert k.version == v0 + 1


def test_obstacle_centred_outside_the_cone_but_reaching_into_it_is_seen() -> None:
    truth_poly = box(1.0, 1.5, 3.0, 3.0)  # centre at bearing 48 degrees, corner at 27
    w = world([Obstacle("b", "box", truth_poly)])
    k = know(w)
    s = sensors(w)
    pose = Pose(0.0, 0.0, 0.0)
    assert s.sense(w, k, pose).new == ["b"]
    assert same(k.obstacles["b"].polygon, truth_poly.intersection(s.cone(s.geometric, pose)))


def test_second_view_merges_by_hull_then_completes_when_wholly_seen() -> None:
    truth_poly = box(1.0, 0.5, 2.0, 1.5)
    w = world([Obstacle("b", "box", truth_poly)])
    k = know(w)
    # semantic cone too narrow to identify: only the geometric behaviour is tested here
    s = sensors(w, sem=SensorSpec(0.0, 3.0, 1 * DEG))
    # both views miss the corner (1, 1.5); the second one less of it
    p1, p2 = Pose(0.0, 0.0, 0.0), Pose(0.0, 0.3, 0.0)
    s.sense(w, k, p1)
    first = k.obstacles["b"].polygon
    res = s.sense(w, k, p2)
    assert res.refined == ["b"] and res.new == []
    seen2 = truth_poly.intersection(s.cone(s.geometric, p2))
    merged = k.obstacles["b"].polygon
    assert same(merged, first.union(seen2).convex_hull)
    assert not k.obstacles["b"].complete
    res = s.sense(w, k, Pose(-1.0, 1.0, 0.0))  # wholly inside the cone
    assert res.refined == ["b"]
    assert k.obstacles["b"].complete and k.obstacles["b"].polygon is truth_poly
    assert k.obstacles["b"].cls is None


def test_two_partial_views_that_together_cover_the_box_complete_it() -> None:
    truth_poly = box(-1.0, 2.0, 1.0, 3.0)
    w = world([Obstacle("b", "box", truth_poly)])
    k = know(w)
    s = sensors(w, SensorSpec(0.0, 10.0, 90 * DEG), sem=SensorSpec(0.0, 10.0, 1 * DEG))
    # Each view's cone holds one half: apex below the box, heading up-left / up-right.
    s.sense(w, k, Pose(0.0, 0.0, 135 * DEG))
    assert not k.obstacles["b"].complete
    res = s.sense(w, k, Pose(0.0, 0.0, 45 * DEG))
    assert res.refined == ["b"]
    assert k.obstacles["b"].complete and k.obstacles["b"].polygon is truth_poly


@pytest.mark.parametrize(
    "pose",
    [
        Pose(-5.0, 0.0, 0.0),  # beyond max_range (3 m)
        Pose(3.0, 0.0, 0.0),  # behind the robot
        Pose(0.0, 0.0, 90 * DEG),  # beside it, outside the 90 degree wedge
    ],
)
def test_out_of_the_cone_is_not_seen(pose: Pose) -> None:
    w = world([Obstacle("b", "box", box(1.0, -0.3, 1.6, 0.3))])
    k = know(w)
    v0 = k.version
    res = sensors(w).sense(w, k, pose)
    assert not res.changed and k.obstacles == {} and k.version == v0


def test_inside_min_range_is_not_seen() -> None:
    w = world([Obstacle("b", "box", box(0.5, -0.2, 0.9, 0.2))])
    k = know(w)
    s = sensors(w, SensorSpec(1.0, 3.0, 90 * DEG))
    assert not s.sense(w, k, Pose(0.0, 0.0, 0.0)).changed
    assert k.obstacles == {}
    # straddling the inner circle: only the part beyond min_range
    w2 = world([Obstacle("b", "box", box(0.5, -0.2, 1.5, 0.2))])
    k2 = know(w2)
    s2 = sensors(w2, SensorSpec(1.0, 3.0, 90 * DEG))
    s2.sense(w2, k2, Pose(0.0, 0.0, 0.0))
    p = k2.obstacles["b"].polygon
    seen = w2.obstacles["b"].polygon.intersection(s2.cone(s2.geometric, Pose(0, 0, 0)))
    assert same(p, seen.convex_hull)  # box minus a disc: stored as its hull
    assert shapely.get_coordinates(p)[:, 0].min() >= 0.97  # sqrt(1 - 0.2**2) = 0.98


# -- semantic sensor ----------------------------------------------------------------------


def test_identified_only_when_wholly_in_the_semantic_cone() -> None:
    w = world([Obstacle("b", "box", box(1.0, -0.3, 1.6, 0.3))])
    s = sensors(w, SensorSpec(0.0, 3.0, 120 * DEG), sem=SensorSpec(0.0, 2.0, 40 * DEG))
    k = know(w)
    res = s.sense(w, k, Pose(0.0, 0.0, 0.0))
    assert res.new == ["b"] and res.identified == ["b"]
    ko = k.obstacles["b"]
    assert ko.cls == "box" and ko.complete and ko.polygon is w.obstacles["b"].polygon
    # turned so that one corner sticks out of the 40 degree semantic cone (still in geo)
    k = know(w)
    res = s.sense(w, k, Pose(0.0, 0.0, 12 * DEG))
    assert res.new == ["b"] and res.identified == []
    assert k.obstacles["b"].complete and k.obstacles["b"].cls is None
    # far corner beyond the semantic range
    k = know(w)
    assert (
        sensors(w, sem=SensorSpec(0.0, 1.6, 40 * DEG)).sense(w, k, Pose(0, 0, 0)).identified == []
    )
    assert k.obstacles["b"].cls is None


def test_not_identified_inside_semantic_min_range() -> None:
    w = world([Obstacle("b", "box", box(0.4, -0.2, 0.8, 0.2))])
    s = sensors(w, SensorSpec(0.0, 3.0, 90 * DEG), sem=SensorSpec(0.5, 3.0, 90 * DEG))
    k = know(w)
    res = s.sense(w, k, Pose(0.0, 0.0, 0.0))
    assert res.new == ["b"] and res.identified == []
    assert k.obstacles["b"].complete and k.obstacles["b"].cls is None
    # backing off: now wholly beyond min_range
    res = s.sense(w, k, Pose(-0.5, 0.0, 0.0))
    assert res.identified == ["b"] and res.new == [] and k.obstacles["b"].cls == "box"


def test_semantic_sensor_adds_an_unknown_obstacle_it_identifies() -> None:
    w = world([Obstacle("b", "chair", box(1.0, 1.0, 1.4, 1.4))])
    # geometric cone points elsewhere (narrow), semantic wide
    s = sensors(w, SensorSpec(0.0, 3.0, 10 * DEG), sem=SensorSpec(0.0, 3.0, 180 * DEG))
    k = know(w)
    res = s.sense(w, k, Pose(0.0, 0.0, 0.0))
    assert res.new == ["b"] and res.identified == ["b"]
    assert k.obstacles["b"].cls == "chair" and k.obstacles["b"].complete


def test_identification_keeps_the_polygon_object_and_the_blacklist() -> None:
    poly = box(1.0, -0.3, 1.6, 0.3)
    w = world([Obstacle("b", "box", poly)])
    k = know(w)
    k.set_obstacle(KnownObstacle("b", poly, None, complete=True, blacklisted=True))
    v0 = k.version
    res = sensors(w).sense(w, k, Pose(0.0, 0.0, 0.0))
    assert res.identified == ["b"] and res.refined == [] and res.new == []
    assert k.obstacles["b"].polygon is poly and k.obstacles["b"].blacklisted
    assert k.version == v0 + 1


def test_too_large_to_fit_the_semantic_cone_is_marked_unidentifiable() -> None:
    big = box(1.0, -2.0, 2.0, 2.0)  # 4.1 m across; semantic diameter 2 m
    small = box(-2.0, -0.2, -1.6, 0.2)
    w = world([Obstacle("big", "box", big), Obstacle("small", "box", small)])
    s = sensors(w, SensorSpec(0.0, 5.0, 2 * math.pi), sem=SensorSpec(0.0, 2.0, 60 * DEG))
    k = know(w)
    res = s.sense(w, k, Pose(-0.5, 0.0, 0.0))
    assert set(res.new) == {"big", "small"}
    assert k.obstacles["big"].complete and k.obstacles["big"].cls is None
    assert res.unidentifiable == ["big"]  # small is complete but could still fit
    assert k.obstacles["big"].unidentifiable and not k.obstacles["small"].unidentifiable
    assert k.social_movability(k.obstacles["big"]) == Movability.UNIDENTIFIABLE
    v = k.version
    assert s.sense(w, k, Pose(-0.5, 0.0, 0.0)).unidentifiable == []  # marked once
    assert k.version == v


def test_an_outline_narrower_than_the_sector_may_still_never_fit() -> None:
    # 2.4 x 1.1 m: 2.64 m across, under the 3.54 m diameter of a 90 deg, 2.5 m sector,
    # yet no pose sees it whole (too long from its end, too wide from its side).
    sem = SensorSpec(0.0, 2.5, 90 * DEG)
    idf = Identifiability(sem, (-10.0, -10.0, 10.0, 10.0), 0.05)
    assert not idf.can_fit("long", box(0.0, 0.0, 2.4, 1.1))
    p = idf.fit_point(box(0.0, 0.0, 1.2, 1.1))
    assert p is not None  # a shorter part of it fits, from a pose the kernel confirms
    v = np.array([[0.0, 0.0], [1.2, 0.0], [1.2, 1.1], [0.0, 1.1]])
    assert idf.fits_at(v, np.array([p[0]]), np.array([p[1]]))[0]


def test_a_partial_outline_that_can_never_fit_is_marked_at_once() -> None:
    # Seen partly (the cone's far arc cuts it), already too long for the semantic cone.
    long_ = box(1.0, -0.5, 9.0, 0.5)
    w = world([Obstacle("long", "box", long_)])
    s = sensors(w, SensorSpec(0.0, 6.0, 90 * DEG), sem=SensorSpec(0.0, 2.0, 90 * DEG))
    k = know(w)
    res = s.sense(w, k, Pose(0.0, 0.0, 0.0))
    assert res.new == ["long"] and not k.obstacles["long"].complete
    assert res.unidentifiable == ["long"] and k.obstacles["long"].unidentifiable


def test_full_circle_fov_sees_and_identifies_behind() -> None:
    w = world([Obstacle("b", "box", box(-1.6, -0.3, -1.0, 0.3))])
    full = SensorSpec(0.0, 3.0, 2 * math.pi)
    k = know(w)
    res = sensors(w, full).sense(w, k, Pose(0.0, 0.0, 0.0))
    assert res.new == ["b"] and res.identified == ["b"]
    # annulus: the part within min_range is not seen
    w2 = world([Obstacle("b", "box", box(-1.6, -0.3, -0.5, 0.3))])
    k2 = know(w2)
    res = sensors(w2, SensorSpec(1.0, 3.0, 2 * math.pi)).sense(w2, k2, Pose(0.0, 0.0, 0.0))
    assert res.new == ["b"] and res.identified == []
    assert area(k2.obstacles["b"].polygon) < area(w2.obstacles["b"].polygon) - 0.1


# -- walls --------------------------------------------------------------------------------


def test_walls_learned_as_union_of_seen_parts_when_knowing_nothing() -> None:
    wall = Wall("long", box(-5.0, 2.0, 5.0, 2.2))
    w = world(walls=[wall])
    k = know(w, "nothing")
    s = sensors(w, SensorSpec(0.0, 3.0, 60 * DEG))
    up = 90 * DEG
    p1, p2 = Pose(-3.0, 0.0, up), Pose(3.0, 0.0, up)
    assert s.sense(w, k, p1).walls == ["long"]
    part1 = wall.polygon.intersection(s.cone(s.geometric, p1))
    assert same(k.walls["long"].polygon, part1)
    assert s.sense(w, k, p2).walls == ["long"]
    part2 = wall.polygon.intersection(s.cone(s.geometric, p2))
    known = k.walls["long"].polygon
    assert known.geom_type == "MultiPolygon"  # two disjoint pieces: a union, not a hull
    assert same(known, part1.union(part2))
    v = k.version
    assert not s.sense(w, k, p2).changed and k.version == v  # nothing new
    # stepping back until the whole wall fits: complete, the true polygon itself
    far = Pose(0.0, -20.0, up)
    s_far = sensors(w, SensorSpec(0.0, 30.0, 60 * DEG))
    assert s_far.sense(w, k, far).walls == ["long"]
    assert k.walls["long"].polygon is wall.polygon


def test_known_walls_are_left_alone() -> None:
    wall = Wall("long", box(-5.0, 2.0, 5.0, 2.2))
    w = world(walls=[wall])
    k = know(w, "walls")
    v = k.version
    res = sensors(w).sense(w, k, Pose(0.0, 0.0, 90 * DEG))
    assert not res.changed and k.version == v and k.walls["long"] is wall
    # an equal (not identical) complete wall is recognised too
    k2 = know(w, "nothing")
    k2.set_wall(Wall("long", box(-5.0, 2.0, 5.0, 2.2)))
    v = k2.version
    assert not sensors(w).sense(w, k2, Pose(0.0, 0.0, 90 * DEG)).changed and k2.version == v


# -- occlusion ----------------------------------------------------------------------------


def test_box_behind_a_wall_is_hidden_only_with_occlusion() -> None:
    w = world(
        [Obstacle("b", "box", box(2.0, -0.3, 2.6, 0.3))],
        [Wall("screen", box(1.0, -1.0, 1.2, 1.0))],
    )
    pose = Pose(0.0, 0.0, 0.0)
    k = know(w)
    assert sensors(w, occlusion=True).sense(w, k, pose).new == []
    assert k.obstacles == {}
    k = know(w)
    res = sensors(w, occlusion=False).sense(w, k, pose)
    assert res.new == ["b"] and res.identified == ["b"]


def test_box_half_hidden_by_another_box_is_partly_seen_and_not_identified() -> None:
    front = box(1.0, 0.0, 1.2, 0.5)  # hides the upper half (y > 0) of `back`, roughly
    back = box(2.0, -0.4, 2.4, 0.4)
    w = world([Obstacle("front", "box", front), Obstacle("back", "box", back)])
    s = sensors(w, SensorSpec(0.0, 4.0, 90 * DEG), occlusion=True)
    k = know(w)
    pose = Pose(0.0, 0.0, 0.0)
    res = s.sense(w, k, pose)
    assert res.new == ["front", "back"] and res.identified == ["front"]
    kb = k.obstacles["back"]
    assert not kb.complete and kb.cls is None
    # visible = back minus the shadow of `front` (points whose bearing is below the
    # ray through front's lower-left corner (1, 0) are visible: y <= 0)
    assert same(kb.polygon, box(2.0, -0.4, 2.4, 0.0))
    # without occlusion: complete and identified
    k2 = know(w)
    res = sensors(w, SensorSpec(0.0, 4.0, 90 * DEG)).sense(w, k2, pose)
    assert res.identified == ["front", "back"]


def test_a_box_does_not_hide_itself_and_flush_contact_hides_nothing() -> None:
    w = world(
        [Obstacle("b", "box", box(1.0, -0.3, 1.6, 0.3))],
        [Wall("back", box(1.6, -1.0, 1.8, 1.0))],  # flush behind the box
    )
    k = know(w, "everything")
    k.obstacles.clear()
    res = sensors(w, occlusion=True).sense(w, k, Pose(0.0, 0.0, 0.0))
    assert res.identified == ["b"] and k.obstacles["b"].complete


def _visible(p: tuple[float, float], q: np.ndarray, occluders: list[Polygon]) -> np.ndarray:
    """Brute force: does the segment p->q avoid every occluder's interior (eroded)?"""
    lines = shapely.linestrings(
        np.stack((np.broadcast_to(p, q.shape), q), axis=1).reshape(-1, 2, 2)
    )
    hid = np.zeros(len(q), dtype=bool)
    for o in occluders:
        hid |= shapely.intersects(lines, o.buffer(-1e-6))
    return ~hid


def _check_against_brute_force(
    w: World,
    k: Knowledge,
    s: Sensors,
    pose: Pose,
    targets: dict[str, Polygon],
    occlusion: bool = True,
) -> int:
    """Every visible in-cone point of each target is in its perceived polygon; that
    polygon stays inside the truth; complete => wholly visible. Returns #partly seen."""
    cone = s.cone(s.geometric, pose)
    everything = [wl.polygon for wl in w.walls] + [o.polygon for o in w.obstacles.values()]
    rng = np.random.default_rng(0)
    partial = 0
    for oid, b in targets.items():
        others = [o for o in everything if o is not b] if occlusion else []
        x0, y0, x1, y1 = b.bounds
        pts = np.column_stack((rng.uniform(x0, x1, 400), rng.uniform(y0, y1, 400)))
        pts = pts[shapely.contains_xy(b, pts[:, 0], pts[:, 1])]
        in_cone = shapely.contains_xy(cone.buffer(-1e-4), pts[:, 0], pts[:, 1])
        vis = _visible(pose.xy, pts, others) & in_cone
        known = k.obstacles.get(oid)
        if known is None:
            assert vis.mean() < 0.01  # not seen: (almost) no visible in-cone point
            continue
        inside = shapely.contains_xy(known.polygon.buffer(1e-6), pts[:, 0], pts[:, 1])
        assert inside[vis].all()  # every visible point is in the perceived polygon
        assert known.polygon.difference(b).area <= 1e-9  # the hull stays in the truth
        if known.complete:
            assert known.polygon is b
            assert (vis == in_cone).all()  # every in-cone point was visible
        else:
            partial += 1
    return partial


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(
            # metres: subnormal coordinates (7.5e-308 once) only test GEOS's rounding
            st.floats(0.6, 3.0),
            st.floats(-1.5, 1.5, allow_subnormal=False),
            st.floats(0.1, 0.6),
            st.floats(0.1, 0.6),
        ),
        min_size=2,
        max_size=4,
    ),
    st.floats(-0.6, 0.6, allow_subnormal=False),
    st.sampled_from([60.0, 100.0, 200.0, 360.0]),
    st.sampled_from([0.0, 0.7]),
    st.booleans(),
)
def test_seen_part_matches_brute_force_visibility(boxes, yaw, fov, rmin, occlusion) -> None:
    polys: list[Polygon] = []
    for x, y, wdt, hgt in boxes:
        b = box(x, y, x + wdt, y + hgt)
        if all(not b.intersects(o) for o in polys):
            polys.append(b)
    w = world([Obstacle(f"o{i}", "box", b) for i, b in enumerate(polys)])
    geo = SensorSpec(rmin, 3.5, fov * DEG)
    s = sensors(w, geo, sem=SensorSpec(0.0, 0.1, 1 * DEG), occlusion=occlusion)
    k = know(w)
    pose = Pose(0.0, 0.0, yaw)
    s.sense(w, k, pose)
    _check_against_brute_force(
        w, k, s, pose, {f"o{i}": b for i, b in enumerate(polys)}, occlusion=occlusion
    )


def test_non_convex_wall_occludes_exactly() -> None:
    ell = Polygon([(1.0, -1.0), (1.2, -1.0), (1.2, 0.6), (2.0, 0.6), (2.0, 0.8), (1.0, 0.8)])
    boxes = {
        "a": box(2.5, -0.5, 2.9, 0.0),  # behind the L's stem: hidden
        "b": box(1.5, 0.0, 1.9, 0.4),  # inside the L's corner: visible through the opening?
        "c": box(2.2, 0.9, 2.6, 1.3),  # beyond the L's arm, partly hidden
        "d": box(0.3, 1.2, 0.7, 1.6),  # in the open
    }
    w = world([Obstacle(i, "box", b) for i, b in boxes.items()], [Wall("ell", ell)])
    s = sensors(w, SensorSpec(0.0, 4.0, 160 * DEG), occlusion=True)
    partial = 0
    for pose in (Pose(0.0, 0.0, 0.0), Pose(0.0, 1.0, -10 * DEG), Pose(0.5, -1.5, 45 * DEG)):
        k = know(w)
        s.sense(w, k, pose)
        partial += _check_against_brute_force(w, k, s, pose, boxes)
    assert partial >= 1  # the configuration does exercise partial occlusion
    k = know(w)
    s.sense(w, k, Pose(0.0, 0.0, 0.0))
    assert "a" not in k.obstacles and k.obstacles["d"].cls == "box"


# -- bookkeeping ----------------------------------------------------------------------------


def test_nothing_new_means_no_version_bump() -> None:
    w = world(
        [
            Obstacle("a", "box", box(1.0, -0.3, 1.6, 0.3)),
            Obstacle("b", "box", box(1.0, 1.0, 2.0, 2.0)),
        ],
        [Wall("wall", box(-1.0, 2.5, 3.0, 2.7))],
    )
    for occlusion in (False, True):
        for knows in ("nothing", "walls"):
            k = know(w, knows)
            s = sensors(w, occlusion=occlusion)
            pose = Pose(0.0, 0.0, 20 * DEG)
            assert s.sense(w, k, pose).changed
            v = k.version
            snapshot = dict(k.obstacles), dict(k.walls)
            res = s.sense(w, k, pose)
            assert res == SensingResult() and k.version == v
            assert (dict(k.obstacles), dict(k.walls)) == snapshot


def test_moved_truth_obstacle_is_not_re_added() -> None:
    poly = box(1.0, -0.3, 1.6, 0.3)
    w = world([Obstacle("b", "box", poly)])
    k = know(w)
    s = sensors(w)
    pose = Pose(0.0, 0.0, 0.0)
    s.sense(w, k, pose)
    assert k.obstacles["b"].cls == "box"
    # the executor pushes it: truth entry replaced, knowledge moved to the same polygon
    truth = w.copy()
    moved = truth.move_obstacle("b", 0.5, 0.0)
    k.move_obstacle("b", moved.polygon)
    v = k.version
    res = s.sense(truth, k, pose)
    assert not res.changed and k.version == v
    assert k.obstacles["b"].polygon is moved.polygon
    # an unidentified (complete) one: moved into the semantic cone, identified in place
    w2 = world([Obstacle("c", "box", box(1.0, 2.0, 1.6, 2.6))])
    k2 = know(w2)
    k2.set_obstacle(KnownObstacle("c", w2.obstacles["c"].polygon, None, complete=True))
    s2 = sensors(w2)
    assert not s2.sense(w2, k2, pose).changed  # out of the cone
    t2 = w2.copy()
    mc = t2.move_obstacle("c", 0.0, -2.3)
    k2.move_obstacle("c", mc.polygon)
    res = s2.sense(t2, k2, pose)
    assert res.identified == ["c"] and res.new == [] and res.refined == []
    assert k2.obstacles["c"].polygon is mc.polygon


def test_partially_known_obstacle_pushed_keeps_merging() -> None:
    poly = box(1.0, 0.5, 2.0, 1.5)
    w = world([Obstacle("b", "box", poly)])
    k = know(w)
    s = sensors(w, sem=SensorSpec(0.0, 3.0, 1 * DEG))
    s.sense(w, k, Pose(0.0, 0.0, 0.0))
    part = k.obstacles["b"].polygon
    truth = w.copy()
    moved = truth.move_obstacle("b", 1.0, 0.0)
    k.move_obstacle("b", shapely.transform(part, lambda c: c + (1.0, 0.0)))
    res = s.sense(truth, k, Pose(0.0, 1.0, 0.0))  # now wholly in view
    assert res.refined == ["b"] and res.new == []
    assert k.obstacles["b"].complete and k.obstacles["b"].polygon is moved.polygon


def test_result_changed_property() -> None:
    assert not SensingResult().changed
    assert SensingResult(unidentifiable=["x"]).changed
    assert SensingResult(walls=["w"]).changed
    assert SensingResult(refined=["o"]).changed


def test_line_of_sight_helper_sanity() -> None:
    # guards the brute-force oracle used above
    occ = [box(1.0, -1.0, 1.2, 1.0)]
    q = np.array([[2.0, 0.0], [2.0, 3.0]])
    assert _visible((0.0, 0.0), q, occ).tolist() == [False, True]
    assert LineString([(0, 0), (2, 0)]).intersects(occ[0])
