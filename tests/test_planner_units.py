"""Unit tests of the planner's parts on hand-made geometry with known answers:
check-new-opening, get-last-look-q, get-qL, compute-c0-c1 and the taboo layer."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon, box

from plan_checks import sees_whole
from reference_planner import RefGrid, RefSensor
from reference_planner import sees_whole as ref_sees_whole
from snamo.geometry import CONTACT_TOL, PieceTree
from snamo.grid.frame import GridFrame
from snamo.grid.occupancy import OccupancyGrid, grid_inflation, polygon_vertices
from snamo.grid.search import GridSearch
from snamo.planners.opening import OpeningCheck
from snamo.planners.plan import Component, Kind
from snamo.planners.social import TabooLayer, compute_c0_c1, get_last_look_q, get_qL
from snamo.planners.transit import attach
from snamo.scenario.model import SensorSpec
from snamo.world.world import TabooZone

R = 0.3  # robot radius of the opening tests


# -- check-new-opening ----------------------------------------------------------------------
def opening(old: Polygon, walls: list[Polygon], goal: tuple[float, float]) -> OpeningCheck:
    return OpeningCheck(old, PieceTree([old, *walls]), 0, R, goal)


def moved(p: Polygon, dx: float, dy: float) -> Polygon:
    return shapely.transform(p, lambda c: c + (dx, dy))


# A 1 m corridor (walls y < 1 and y > 2) with a 0.6 m box in it, touching neither wall
# but within 2r of both; the goal is far east.
SOUTH, NORTH = box(0.0, 0.0, 10.0, 1.0), box(0.0, 2.0, 10.0, 3.0)
BOX = box(4.7, 1.2, 5.3, 1.8)
FAR = (9.5, 1.5)


def test_opening_box_pushed_out_of_the_corridor_opens_it() -> None:
    check = opening(BOX, [box(0.0, 0.0, 6.0, 1.0), box(0.0, 2.0, 6.0, 3.0)], FAR)
    assert not check.always and not check.open_space
    assert check(moved(BOX, 2.0, 0.0), 2.0, 0.0)  # beyond the walls' end: both areas gone


def test_opening_sliding_along_both_walls_opens_nothing() -> None:
    check = opening(BOX, [SOUTH, NORTH], FAR)
    assert not check(moved(BOX, 0.1, 0.0), 0.1, 0.0)
    assert not check(moved(BOX, -0.5, 0.0), -0.5, 0.0)


def test_opening_leaving_one_wall_opens_a_gap() -> None:
    # Within 2r of the south wall only; 0.6 m north it is near the north wall only: the
    # blocking area before meets no blocking area after.
    wide_north = box(0.0, 2.6, 10.0, 3.6)
    check = opening(BOX, [SOUTH, wide_north], FAR)
    assert not check.open_space
    assert check(moved(BOX, 0.0, 0.6), 0.0, 0.6)


def test_opening_open_space_is_always_worth_a_look() -> None:
    check = opening(BOX, [box(0.0, 5.0, 1.0, 6.0)], FAR)
    assert check.open_space
    assert check(moved(BOX, 0.1, 0.0), 0.1, 0.0)


def test_opening_goal_beside_the_old_place_always_and_on_the_new_place_never() -> None:
    near_goal = (5.0, 1.0)  # 0.2 m below the box: within 2r of it
    check = opening(BOX, [SOUTH, NORTH], near_goal)
    assert check.always
    assert check(moved(BOX, 0.1, 0.0), 0.1, 0.0)
    # Goal far from where the box was, but the box would now sit on it (rule 2).
    on_goal = (7.0, 1.5)
    check = opening(BOX, [box(0.0, 5.0, 1.0, 6.0)], on_goal)
    assert not check.always
    assert not check(moved(BOX, 2.0, 0.0), 2.0, 0.0)
    assert check(moved(BOX, 0.5, 0.0), 0.5, 0.0)


# -- get-last-look-q ------------------------------------------------------------------------
TARGET = box(5.0, -0.2, 5.4, 0.2)
TARGET_V = polygon_vertices(TARGET)
SEM = SensorSpec(0.5, 2.0, math.radians(90))


def straight_c1(xs: list[float]) -> Component:
    pts = np.array([[x, 0.0] for x in xs])
    length = float(xs[-1] - xs[0])
    return Component(Kind.TRANSIT, pts, length, length, 0.0)


def test_last_look_is_the_last_vertex_that_sees_the_obstacle_whole() -> None:
    # Vertices at x = 0, 0.5, ..., 4.5 and q_manip at 4.6. The box fits the cone from
    # 3.41 <= x (farthest vertex within 2 m) to x <= 4.5 (nearest point beyond 0.5 m).
    xs = [0.5 * i for i in range(10)] + [4.6]
    obs = get_last_look_q(straight_c1(xs), TARGET_V, SEM)
    assert obs is not None
    assert obs.c0.kind == Kind.OBSERVATION and obs.c1.kind == Kind.TRANSIT
    assert obs.c0.end == (4.5, 0.0)
    assert obs.c0.length == pytest.approx(4.5) and obs.c1.length == pytest.approx(0.1)
    assert obs.c1.end == (4.6, 0.0)
    assert obs.yaw == pytest.approx(0.0, abs=1e-9)  # facing the box, east
    assert sees_whole(TARGET, *obs.c0.end, obs.yaw, SEM)


def test_last_look_none_when_no_vertex_sees_it_whole() -> None:
    xs = [0.5 * i for i in range(10)] + [4.6]
    # Within 0.8 m of the far corners means x >= 4.63, closer than 0.5 m to the box.
    short = SensorSpec(0.5, 0.8, math.radians(90))
    assert get_last_look_q(straight_c1(xs), TARGET_V, short) is None
    assert get_last_look_q(straight_c1(xs[:6]), TARGET_V, SEM) is None  # stops at 2.5 m
    narrow = SensorSpec(0.0, 2.0, math.radians(5))  # 0.4 m wide needs >= 11.4 deg at 2 m
    assert get_last_look_q(straight_c1(xs), TARGET_V, narrow) is None


def test_last_look_splits_c1_without_a_detour() -> None:
    # Both 4.0 (the start) and 4.5 see it whole; 4.6 is within min_range.
    obs = get_last_look_q(straight_c1([4.0, 4.5, 4.6]), TARGET_V, SensorSpec(0.45, 2.0, 3.0))
    assert obs is not None
    assert obs.c0.start == (4.0, 0.0) and obs.c0.end == (4.5, 0.0)  # the last one
    assert obs.c0.length + obs.c1.length == pytest.approx(0.6)
    at_start = get_last_look_q(straight_c1([4.5, 4.6]), TARGET_V, SensorSpec(0.45, 2.0, 3.0))
    assert at_start is not None and at_start.c0.length == 0.0
    assert at_start.c1.length == pytest.approx(0.1)


# -- get-qL and compute-c0-c1 ----------------------------------------------------------------
def open_grid(walls: list[Polygon], radius: float = 0.2) -> OccupancyGrid:
    frame = GridFrame.from_bounds((0.0, 0.0, 4.0, 4.0), 0.1)
    grid = OccupancyGrid(frame, grid_inflation(radius, 0.1))
    for i, w in enumerate(walls):
        grid.set(f"w{i}", polygon_vertices(w))
    return grid


CENTRE = box(1.8, 1.8, 2.2, 2.2)


def qL_by_hand(grid: OccupancyGrid, poly: Polygon, s: SensorSpec) -> set[tuple[int, int]]:
    """Free cells whose centre sees ``poly`` whole (the reference planner's own test)."""
    f = grid.frame
    iy, ix = np.nonzero(grid.occ == 0)
    pts = f.cells_to_world(np.stack([ix, iy], axis=1))
    ok = ref_sees_whole(pts[:, 0], pts[:, 1], poly, RefSensor(s.min_range, s.max_range, s.fov))
    return {(int(a), int(b)) for a, b in zip(ix[ok], iy[ok], strict=True)}


def test_qL_is_the_ring_of_free_cells_that_see_the_obstacle_whole() -> None:
    s = SensorSpec(0.5, 1.0, math.radians(300))
    grid = open_grid([box(0.0, 0.0, 4.0, 1.4), CENTRE])  # a wall covering the south of the ring
    cells, yaws = get_qL(grid, polygon_vertices(CENTRE), s)
    got = {(int(a), int(b)) for a, b in cells}
    assert got == qL_by_hand(grid, CENTRE, s)
    assert (27, 19) in got  # 0.55 m east of the box, 0.93 m from its far corners
    assert (19, 19) not in got  # inside the box
    assert (25, 19) not in got  # 0.35 m: closer than min_range
    assert not any(grid.occ[b, a] for a, b in got)
    east = next(i for i, c in enumerate(cells) if tuple(c) == (27, 19))
    assert abs(abs(yaws[east]) - math.pi) < 0.1  # turned west, towards the box


def test_qL_with_a_narrow_cone_keeps_only_far_cells() -> None:
    s = SensorSpec(0.0, 2.0, math.radians(20))  # 0.4 m fits 20 deg from >= ~1.13 m
    grid = open_grid([CENTRE])
    cells, _ = get_qL(grid, polygon_vertices(CENTRE), s)
    assert len(cells) > 0
    got = {(int(a), int(b)) for a, b in cells}
    assert got == qL_by_hand(grid, CENTRE, s)
    pts = grid.frame.cells_to_world(cells)
    d = shapely.distance(shapely.points(pts), CENTRE)
    assert d.min() > 0.9


def test_compute_c0_c1_minimises_the_observation_detour() -> None:
    """Robot too close to the box on its east side, q_manip on its west side."""
    s = SensorSpec(0.7, 1.6, math.radians(90))
    grid = open_grid([box(0.0, 0.0, 4.0, 0.3), CENTRE])
    search = GridSearch(grid.frame)
    verts = polygon_vertices(CENTRE)
    q_r, q_manip = (2.45, 2.0), (1.59, 2.0)
    start = attach(grid, *q_r)
    assert start is not None
    field = search.cost_field(grid.occ, start)
    obs = compute_c0_c1(grid, search, verts, s, q_r, q_manip, 0.0, field, math.inf)
    assert obs is not None
    assert obs.c0.start == q_r and obs.c1.end == q_manip and obs.c0.end == obs.c1.start
    assert sees_whole(CENTRE, *obs.c0.end, obs.yaw, s)
    # The optimum, by an independent Dijkstra over every observation cell.
    ref = RefGrid((0.0, 0.0, 4.0, 4.0), 0.1, 0.2)
    blocked = (grid.occ != 0).ravel()
    f = grid.frame
    m = attach(grid, *q_manip)
    assert m is not None
    from_r = ref.dijkstra(blocked, start[1] * f.nx + start[0])
    from_m = ref.dijkstra(blocked, m[1] * f.nx + m[0])
    cells, _ = get_qL(grid, verts, s)
    assert {(int(a), int(b)) for a, b in cells} == qL_by_hand(grid, CENTRE, s)
    idx = cells[:, 1] * f.nx + cells[:, 0]
    offsets = math.dist(q_r, f.cell_to_world(*start)) + math.dist(q_manip, f.cell_to_world(*m))
    best = float((from_r[idx] + from_m[idx]).min()) + offsets
    assert obs.c0.cost + obs.c1.cost == pytest.approx(best, abs=1e-4)
    assert obs.c0.cost + obs.c1.cost > math.dist(q_r, q_manip) + 0.5  # a real detour
    # Bounded: nothing under a cost below the optimum.
    assert compute_c0_c1(grid, search, verts, s, q_r, q_manip, 0.0, field, best - 0.2) is None


def test_compute_c0_c1_none_when_no_cell_can_see_it() -> None:
    s = SensorSpec(0.7, 0.75, math.radians(10))  # its far side is >= 1.1 m away
    grid = open_grid([CENTRE])
    search = GridSearch(grid.frame)
    start = attach(grid, 2.45, 2.0)
    assert start is not None
    field = search.cost_field(grid.occ, start)
    verts = polygon_vertices(CENTRE)
    assert get_qL(grid, verts, s)[0].shape[0] == 0
    assert compute_c0_c1(grid, search, verts, s, (2.45, 2.0), (1.59, 2.0), 0.0, field, 99) is None


# -- taboo layer -----------------------------------------------------------------------------
ZONE = TabooZone("door", box(0.0, 0.0, 1.0, 1.0))


def shrunk(p: Polygon) -> Polygon:
    return p.buffer(-CONTACT_TOL, join_style="mitre")


def test_taboo_layer_overlap_touch_and_tolerance() -> None:
    layer = TabooLayer((ZONE, TabooZone("carpet", box(3.0, 0.0, 4.0, 1.0))))
    inside = box(0.2, 0.2, 0.6, 0.6)
    overlap = box(0.9, 0.2, 1.4, 0.6)  # 0.1 m into the door zone
    touching = box(1.0, 0.2, 1.4, 0.6)
    grazing = box(1.0 - CONTACT_TOL / 2, 0.2, 1.4, 0.6)  # within the contact tolerance
    clear = box(1.5, 0.2, 2.5, 0.6)
    feet = np.array([shrunk(p) for p in (inside, overlap, touching, grazing, clear)], object)
    assert layer.not_in_taboo(feet).tolist() == [False, False, True, True, True]
    assert layer.intrusion_area(inside) == pytest.approx(0.16)
    assert layer.intrusion_area(overlap) == pytest.approx(0.04)
    assert layer.intrusion_area(touching) == 0.0
    assert layer.intrusion_area(grazing) == 0.0
    assert layer.intrusion_area(box(0.9, 0.0, 3.1, 0.5)) == pytest.approx(0.05 + 0.05)


def test_taboo_layer_without_zones_allows_everything() -> None:
    layer = TabooLayer(())
    feet = np.array([box(0.0, 0.0, 1.0, 1.0)], dtype=object)
    assert layer.not_in_taboo(feet).tolist() == [True]
    assert layer.intrusion_area(box(0.0, 0.0, 1.0, 1.0)) == 0.0
    assert layer.not_in_taboo(np.array([], dtype=object)).shape == (0,)
