"""The social occupation cost layer: known answers, the oracle, the fast paths."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import shapely
from shapely.affinity import translate
from shapely.geometry import Polygon, box

import reference_social as ref
from snamo.grid.frame import GridFrame
from snamo.planners.social import TabooLayer
from snamo.social import SocialCostLayer, SocialCostParams, static_polygons
from snamo.world.knowledge import Knowledge, KnownObstacle
from snamo.world.world import Wall


def layer_for(bounds, walls, res=0.1, **params) -> SocialCostLayer:
    frame = GridFrame.from_bounds(bounds, res)
    return SocialCostLayer.from_polygons(frame, walls, SocialCostParams(**params))


def corridor_and_hall() -> SocialCostLayer:
    """A 6 x 6 m hall (x < 6) opening east into a 0.8 m wide, 4 m long corridor."""
    walls = [box(6.0, 0.0, 10.0, 2.6), box(6.0, 3.4, 10.0, 6.0)]
    return layer_for((0.0, 0.0, 10.0, 6.0), walls)


def two_rooms_and_door() -> SocialCostLayer:
    """Two 4 x 4 m rooms side by side, a 0.2 m wall between them with a 1 m doorway."""
    walls = [box(3.9, 0.0, 4.1, 1.5), box(3.9, 2.5, 4.1, 4.0)]
    return layer_for((0.0, 0.0, 8.0, 4.0), walls)


# -- known answers ---------------------------------------------------------------------
def test_narrow_corridor_skeleton_costs_more_than_the_middle_of_a_wide_hall() -> None:
    L = corridor_and_hall()
    corridor = L.cost_at(8.0, 3.0)
    hall = L.cost_at(2.5, 3.0)
    assert L.skeleton[L.frame.world_to_cell(8.0, 3.0)[::-1]]
    # 0.4 m half-width: table value ~0.92; the hall's middle: ~3 m half-width, 0.5
    assert corridor > 0.9
    assert hall < 0.6
    assert corridor > hall + 0.3


def test_cost_is_low_along_walls_and_highest_on_the_skeleton() -> None:
    L = corridor_and_hall()
    along_wall = L.cost_at(2.5, 0.05)
    middle = L.cost_at(2.5, 3.0)
    assert along_wall < 0.5 * middle
    # across the hall, the cost grows from the wall towards the medial line
    col = L.frame.world_to_cell(2.5, 0.0)[0]
    ys = [L.cost[iy, col] for iy in range(0, 30)]
    assert all(b >= a for a, b in itertools.pairwise(ys))


def test_a_doorway_scores_higher_than_the_rooms() -> None:
    L = two_rooms_and_door()
    door = L.cost_at(4.0, 2.0)
    assert door > 0.85  # half-width 0.5 m: table value ~0.87
    for x, y in [(2.0, 2.0), (6.0, 2.0), (0.3, 0.3), (7.7, 3.7)]:
        assert L.cost_at(x, y) < door - 0.1
    # a box in the doorway costs more than the same box in a room corner or on its wall
    b = box(-0.3, -0.3, 0.3, 0.3)
    costs = L.placement_cost(
        [translate(b, 4.0, 2.0), translate(b, 0.4, 0.4), translate(b, 2.0, 3.6)]
    )
    assert costs[0] > 1.5 * costs[1] and costs[0] > 1.5 * costs[2]


def test_room_corner_spurs_are_pruned_and_passages_kept() -> None:
    # A hall with a 0.2 m notch in its south wall: the notch grows a short spur.
    walls = [box(0.0, 0.0, 2.95, 0.5), box(3.25, 0.0, 6.0, 0.5)]
    L = layer_for((0.0, 0.0, 6.0, 4.0), walls, res=0.05)
    spurs = L.skeleton_raw & ~L.skeleton
    assert spurs.any()
    iy, ix = np.nonzero(spurs)
    pts = L.frame.cells_to_world(np.stack([ix, iy], axis=1))
    assert np.all(np.abs(pts[:, 0] - 3.1) < 1.6)  # only near the notch
    # the notch's cells are along a wall: cheap once the spur is gone
    assert L.cost_at(3.1, 0.3) < 0.5
    # and a long side corridor keeps its branch
    L2 = corridor_and_hall()
    ix0 = L2.frame.world_to_cell(7.0, 0.0)[0]
    assert L2.skeleton[:, ix0:].any()


def test_no_spur_pruning_keeps_the_raw_skeleton() -> None:
    walls = [box(0.0, 0.0, 2.95, 0.5), box(3.25, 0.0, 6.0, 0.5)]
    L = layer_for((0.0, 0.0, 6.0, 4.0), walls, res=0.05, spur_ratio=0.0, spur_length=0.0)
    assert np.array_equal(L.skeleton, L.skeleton_raw)


def test_the_cost_does_not_depend_on_the_resolution() -> None:
    walls = [box(3.9, 0.0, 4.1, 1.5), box(3.9, 2.5, 4.1, 4.0)]
    coarse = layer_for((0.0, 0.0, 8.0, 4.0), walls, res=0.1)
    fine = layer_for((0.0, 0.0, 8.0, 4.0), walls, res=0.05)
    b = box(-0.25, -0.25, 0.25, 0.25)
    polys = [translate(b, x, y) for x, y in [(4.0, 2.0), (2.0, 2.0), (1.0, 0.5), (6.5, 3.0)]]
    assert np.allclose(coarse.placement_cost(polys), fine.placement_cost(polys), rtol=0.1)


def test_costs_are_absolute_not_normalised() -> None:
    """The cost of the same doorway does not change when a far room is added."""
    small = two_rooms_and_door()
    walls = [box(3.9, 0.0, 4.1, 1.5), box(3.9, 2.5, 4.1, 4.0), box(8.0, 0.0, 8.2, 4.0)]
    big = layer_for((0.0, 0.0, 16.0, 4.0), walls)
    b = translate(box(-0.3, -0.3, 0.3, 0.3), 4.0, 2.0)
    assert big.placement_cost([b])[0] == pytest.approx(small.placement_cost([b])[0], rel=1e-3)


# -- the oracle ------------------------------------------------------------------------
def random_map(seed: int) -> tuple[list[Polygon], int, int]:
    rng = np.random.default_rng(seed)
    nx, ny = int(rng.integers(8, 26)), int(rng.integers(8, 26))
    walls = []
    for _ in range(int(rng.integers(0, 7))):
        x0, y0 = int(rng.integers(0, nx)), int(rng.integers(0, ny))
        w, h = int(rng.integers(1, 8)), int(rng.integers(1, 8))
        walls.append(box(x0 * 0.1, y0 * 0.1, min(nx, x0 + w) * 0.1, min(ny, y0 + h) * 0.1))
    return walls, nx, ny


@pytest.mark.parametrize("seed", range(30))
def test_layer_equals_the_plain_python_reference(seed: int) -> None:
    walls, nx, ny = random_map(seed)
    res = 0.1
    L = layer_for((0.0, 0.0, nx * res, ny * res), walls, res=res)
    free, clear, raw, skel, cost = ref.layer(walls, 0.0, 0.0, res, nx, ny)
    assert np.array_equal(L.free, free)
    assert np.allclose(L.clearance, clear, atol=1e-12)
    assert np.array_equal(L.skeleton_raw, raw)
    assert np.array_equal(L.skeleton, skel)
    assert np.allclose(L.cost, cost, rtol=1e-9, atol=1e-12)
    rng = np.random.default_rng(1000 + seed)
    polys = []
    for _ in range(8):
        x, y = rng.uniform(0, nx * res), rng.uniform(0, ny * res)
        w, h, a = rng.uniform(0.02, 0.6), rng.uniform(0.02, 0.6), rng.uniform(0, 90)
        polys.append(shapely.affinity.rotate(box(x, y, x + w, y + h), a))
    want = [ref.placement(cost, 0.0, 0.0, res, p) for p in polys]
    assert np.allclose(L.placement_cost(polys), want, rtol=1e-9, atol=1e-12)


def test_a_sparser_map_with_many_spurs_matches_too() -> None:
    """A room with a ragged wall of small teeth (many spurs to prune), at 5 cm."""
    res = 0.05
    teeth = [box(0.2 * k, 0.0, 0.2 * k + 0.1, 0.1 + 0.05 * (k % 3)) for k in range(10)]
    L = layer_for((0.0, 0.0, 2.0, 1.2), teeth, res=res)
    _free, _clear, raw, skel, cost = ref.layer(teeth, 0.0, 0.0, res, 40, 24)
    assert (raw & ~skel).sum() > 0
    assert np.array_equal(L.skeleton, skel)
    assert np.allclose(L.cost, cost, rtol=1e-9, atol=1e-12)


# -- placement cost, clearance, taboo ----------------------------------------------------
def test_translated_fast_path_equals_the_generic_path() -> None:
    L = two_rooms_and_door()
    rng = np.random.default_rng(3)
    base = Polygon([(0.0, 0.0), (0.7, 0.1), (0.6, 0.5), (0.1, 0.4)])
    off = rng.uniform(-0.5, 7.5, size=(300, 2))
    moved = [translate(base, dx, dy) for dx, dy in off]
    fast, generic = L.placement_cost_translated(base, off), L.placement_cost(moved)
    assert np.allclose(fast, generic, rtol=1e-9, atol=0.0)  # (rounding of x + dx only)


@pytest.mark.parametrize("aggregate", ["sum", "mean", "max"])
def test_aggregates(aggregate: str) -> None:
    walls = [box(3.9, 0.0, 4.1, 1.5), box(3.9, 2.5, 4.1, 4.0)]
    L = layer_for((0.0, 0.0, 8.0, 4.0), walls, aggregate=aggregate)
    p = box(1.0, 1.0, 1.5, 1.3)  # 5 x 3 cells
    cells = L.cost[10:13, 10:15]
    want = {"sum": cells.mean() * p.area, "mean": cells.mean(), "max": cells.max()}[aggregate]
    assert L.placement_cost([p])[0] == pytest.approx(want, rel=1e-12)


def test_a_footprint_smaller_than_a_cell_takes_its_cell() -> None:
    L = two_rooms_and_door()
    tiny = box(4.01, 2.01, 4.03, 2.03)  # contains no cell centre
    assert L.placement_cost([tiny])[0] == pytest.approx(L.cost_at(4.02, 2.02) * tiny.area)


def test_wall_clearance_is_the_exact_distance_to_walls_and_bounds() -> None:
    L = two_rooms_and_door()
    assert L.wall_clearance(box(3.0, 1.0, 3.5, 1.4)) == pytest.approx(0.4)  # wall at x = 3.9
    assert L.wall_clearance(box(0.3, 1.8, 0.8, 2.2)) == pytest.approx(0.3)  # bound x = 0
    assert L.wall_clearance(box(3.5, 1.0, 4.0, 1.4)) == 0.0  # overlaps
    many = L.wall_clearance([box(3.0, 1.0, 3.5, 1.4), box(1.0, 1.0, 1.5, 1.5)])
    assert np.allclose(many, [0.4, 1.0])


def test_auto_taboo_zones_cover_exactly_the_costly_cells() -> None:
    L = two_rooms_and_door()
    zones = L.taboo_zones(0.85)
    mask = L.taboo_mask(0.85)
    assert mask.any() and zones
    union = shapely.union_all([z.polygon for z in zones])
    assert union.area == pytest.approx(mask.sum() * 0.01)
    assert union.contains(shapely.Point(4.0, 2.0))
    taboo = TabooLayer(zones)
    b = box(-0.3, -0.3, 0.3, 0.3)
    ok = taboo.not_in_taboo(np.array([translate(b, 4.0, 2.0), translate(b, 1.0, 1.0)]))
    assert ok.tolist() == [False, True]
    assert L.taboo_zones(2.0) == ()


def test_occupancy_values_follow_the_nav2_convention() -> None:
    L = two_rooms_and_door()
    v = L.occupancy_values()
    assert v.dtype == np.int8 and v.min() >= 0 and v.max() == 100
    assert (v[~L.free] == 100).all()
    ix, iy = L.frame.world_to_cell(2.0, 2.0)
    assert v[iy, ix] == round(100 * L.cost[iy, ix])


# -- updates and the static map ---------------------------------------------------------
def test_update_recomputes_only_when_the_static_map_changed() -> None:
    frame = GridFrame.from_bounds((0.0, 0.0, 8.0, 4.0), 0.1)
    wall = box(3.9, 0.0, 4.1, 1.5)
    L = SocialCostLayer(frame, None, {"wall:a": wall})
    n = L.computations
    before = L.cost.copy()
    assert not L.update({"wall:a": wall})
    assert L.computations == n
    assert L.update({"wall:a": wall, "wall:b": box(3.9, 2.5, 4.1, 4.0)})
    assert not np.array_equal(before, L.cost)
    assert np.array_equal(L.cost, two_rooms_and_door().cost)
    assert L.update([wall])  # a plain sequence always recomputes
    assert L.placement_cost([]).shape == (0,)


def test_static_polygons_are_walls_and_unmovable_obstacles() -> None:
    k = Knowledge((0.0, 0.0, 8.0, 4.0), frozenset({"box"}), frozenset())
    k.set_wall(Wall("w", box(3.9, 0.0, 4.1, 1.5)))
    k.set_obstacle(KnownObstacle("crate", box(1, 1, 2, 2), "box"))
    k.set_obstacle(KnownObstacle("piano", box(5, 1, 6, 2), "piano"))
    k.set_obstacle(KnownObstacle("unseen", box(5, 3, 5.5, 3.5)))
    assert sorted(static_polygons(k)) == ["obstacle:piano", "wall:w"]
    assert sorted(static_polygons(k, k.namo_movability)) == ["wall:w"]


def test_bad_settings_are_rejected() -> None:
    with pytest.raises(ValueError, match="decay"):
        SocialCostParams(decay=1.5)
    with pytest.raises(ValueError, match="increasing"):
        SocialCostParams(table=((0.5, 1.0), (0.2, 0.5)))
    with pytest.raises(ValueError, match="aggregate"):
        SocialCostParams(aggregate="median")  # type: ignore[arg-type]


# -- run metrics and pictures -----------------------------------------------------------
def test_placement_metrics_on_the_two_room_world() -> None:
    from snamo import load_scenario
    from snamo.social.metrics import PlacementMetrics

    s = load_scenario()
    pm = PlacementMetrics(s)
    box_ = s.world.obstacles["movable_box"].polygon  # 1 x 1 m, behind the bottom doorway
    in_door, _ = pm.measure(translate(box_, 0.0, 1.6))  # centred in the doorway (y = -0.8)
    aside, clearance = pm.measure(translate(box_, 2.0, 0.0))  # x in [1.5, 2.5], y in [-2.1, -1.1]
    assert in_door > 1.5 * aside
    assert clearance == pytest.approx(0.2)  # to the mid wall at y = -0.9
    assert pm.layer.computations == 1  # built once, lazily


def test_the_heat_map_is_drawn_under_the_walls() -> None:
    from snamo import load_scenario
    from snamo.outputs.render import draw_scenario, new_figure
    from snamo.outputs.social_draw import draw_social_cost
    from snamo.social.metrics import PlacementMetrics

    s = load_scenario()
    _fig, ax = new_figure(s, 4, 50)
    layers = draw_scenario(ax, s)
    limits = (ax.get_xlim(), ax.get_ylim())
    drawn = draw_social_cost(ax, PlacementMetrics(s).layer)
    im = drawn.artists[0]
    assert im.get_zorder() < min(a.get_zorder() for a in layers["walls"])
    assert im.get_array().mask.sum() == (~PlacementMetrics(s).layer.free).sum()
    assert (ax.get_xlim(), ax.get_ylim()) == limits


@pytest.mark.parametrize("seed", range(6))
def test_the_references_fast_variant_equals_it(seed: int) -> None:
    """reference_social.layer_fast (numpy brute force, one Dijkstra from every skeleton
    cell at once), used on larger maps, gives the per-skeleton-cell reference's cost."""
    walls, nx, ny = random_map(seed)
    slow = ref.layer(walls, 0.0, 0.0, 0.1, nx, ny)[4]
    assert np.allclose(ref.layer_fast(walls, 0.0, 0.0, 0.1, nx, ny), slow, rtol=1e-12, atol=1e-15)
