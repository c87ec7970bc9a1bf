"""The world generator: determinism, validity, contents, connectivity, and ``snamo generate``."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import shapely
import typer
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage
from shapely.geometry import Polygon, box
from typer.testing import CliRunner

from snamo.cli import generate_cmd
from snamo.geometry import Pose
from snamo.importers import load_scenario
from snamo.scenario.model import Scenario
from snamo.scenario.write import save_scenario, scenario_to_yaml
from snamo.worldgen import (
    GenerationError,
    build_world,
    generate_files,
    generate_world,
    parse_size,
    world_name,
)
from snamo.worldgen.generator import GeneratedWorld
from snamo.worldgen.layout import Rect, Sizing, max_rooms
from snamo.worldgen.objects import class_quota

# --------------------------------------------------------------------------- helpers


def centres(s: Scenario, res: float) -> tuple[np.ndarray, np.ndarray]:
    x0, y0, x1, y1 = s.world.bounds
    xs = x0 + (np.arange(math.ceil((x1 - x0) / res)) + 0.5) * res
    ys = y0 + (np.arange(math.ceil((y1 - y0) / res)) + 0.5) * res
    return np.meshgrid(xs, ys)


def blocked_grid(s: Scenario, which: str, res: float = 0.05) -> np.ndarray:
    """Cells [iy, ix] where the robot disc (exact radius) would overlap a wall, or also
    (``which``) a non-white-listed obstacle ("fixed") or any obstacle ("all")."""
    gx, gy = centres(s, res)
    r = s.robot.radius
    blocked = np.zeros(gx.shape, dtype=bool)
    for w in s.world.walls:  # the generator's walls are axis-aligned rectangles
        wx0, wy0, wx1, wy1 = w.polygon.bounds
        assert math.isclose(w.polygon.area, (wx1 - wx0) * (wy1 - wy0))
        dx = np.maximum(np.maximum(wx0 - gx, 0.0), gx - wx1)
        dy = np.maximum(np.maximum(wy0 - gy, 0.0), gy - wy1)
        blocked |= dx * dx + dy * dy < r * r
    for o in s.world.obstacles.values():
        if which == "walls" or (which == "fixed" and o.cls in s.robot.movable_classes):
            continue
        bx0, by0, bx1, by1 = o.polygon.bounds
        win = (gx > bx0 - r) & (gx < bx1 + r) & (gy > by0 - r) & (gy < by1 + r)
        pts = shapely.points(gx[win], gy[win])
        blocked[win] |= shapely.distance(o.polygon, pts) < r
    return blocked


def components(s: Scenario, which: str, res: float = 0.05) -> tuple[np.ndarray, int, list[int]]:
    """Labels of the free space, their number, and the labels of start and goals."""
    labels, n = ndimage.label(~blocked_grid(s, which, res), structure=np.ones((3, 3)))
    x0, y0 = s.world.bounds[:2]
    ids = [
        int(labels[int((p.y - y0) / res), int((p.x - x0) / res)])
        for p in (s.robot.start, *s.robot.goals)
    ]
    return labels, n, ids


def assert_sound(w: GeneratedWorld, tmp_path: Path) -> Scenario:
    """The world saves and loads back valid and identical; rooms connected; goals reachable."""
    s = w.scenario
    path = tmp_path / f"{s.name}.yaml"
    save_scenario(s, path)
    back = load_scenario(path)  # raises ScenarioError if invalid
    assert scenario_to_yaml(back) == scenario_to_yaml(s)
    assert len(s.world.obstacles) == sum(w.placed.values()) <= w.requested
    # walls only: the free space is one piece holding the start and every goal
    _, n, ids = components(s, "walls")
    assert n == 1 and set(ids) == {1}
    # with the obstacles the robot may not move, the goals stay reachable
    _, _, ids = components(s, "fixed")
    assert 0 not in ids and len(set(ids)) == 1
    # the robot disc at start and goals is clear of obstacles by a margin
    for p in (s.robot.start, *s.robot.goals):
        for o in s.world.obstacles.values():
            assert shapely.distance(o.polygon, shapely.Point(p.x, p.y)) > s.robot.radius + 0.05
    return s


# --------------------------------------------------------------------------- determinism


def test_same_arguments_give_identical_text() -> None:
    a = scenario_to_yaml(generate_world(5, 20, (12, 9), seed=7, index=1))
    b = scenario_to_yaml(generate_world(5, 20, (12, 9), seed=7, index=1))
    assert a == b
    assert a != scenario_to_yaml(generate_world(5, 20, (12, 9), seed=8, index=1))
    assert a != scenario_to_yaml(generate_world(5, 20, (12, 9), seed=7, index=2))


def test_identical_across_processes(tmp_path: Path) -> None:
    code = (
        "import sys; from snamo.worldgen import generate_world; "
        "from snamo.scenario.write import scenario_to_yaml; "
        "sys.stdout.write(scenario_to_yaml(generate_world(4, 15, (10, 8), 3, 0)))"
    )
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True
    ).stdout
    assert out == scenario_to_yaml(generate_world(4, 15, (10, 8), 3, 0))


# --------------------------------------------------------------------------- validity


@st.composite
def requests(draw: st.DrawFn) -> tuple[int, int, tuple[float, float], int, dict]:
    w = draw(st.integers(50, 140)) / 10
    h = draw(st.integers(50, 140)) / 10
    radius = draw(st.sampled_from([0.2, 0.3, 0.45]))
    most = max_rooms(round(w * 100), round(h * 100), Sizing.for_radius(radius))
    rooms = draw(st.integers(1, max(1, min(most, 8))))
    opts = {
        "goals": draw(st.integers(1, 3)),
        "robot_radius": radius,
        "blocking_fraction": draw(st.sampled_from([0.0, 0.15, 0.5, 1.0])),
        "corridor": draw(st.sampled_from([None, False])),
    }
    return rooms, draw(st.integers(0, 40)), (w, h), draw(st.integers(0, 2**31)), opts


@settings(max_examples=30, deadline=None)
@given(req=requests())
def test_random_requests_give_sound_worlds(
    req: tuple[int, int, tuple[float, float], int, dict], tmp_path_factory: pytest.TempPathFactory
) -> None:
    rooms, n, size, seed, opts = req
    w = build_world(rooms, n, size, seed, **opts)
    s = assert_sound(w, tmp_path_factory.mktemp("w"))
    assert len(w.layout.rooms) == rooms
    assert len(s.robot.goals) == opts["goals"]
    if rooms > 1:  # goals in other rooms than the start
        start_room = next(i for i, r in enumerate(w.layout.rooms) if _in(r, s.robot.start))
        assert all(not _in(w.layout.rooms[start_room], g) for g in s.robot.goals)


def _in(rect: Rect, p: Pose) -> bool:
    x0, y0, x1, y1 = rect.metres()
    return x0 <= p.x <= x1 and y0 <= p.y <= y1


@pytest.mark.parametrize(
    ("rooms", "n", "size"),
    [(1, 3, (5, 5)), (4, 3, (5, 5)), (8, 70, (20, 20)), (20, 200, (40, 40))],
)
def test_size_range(rooms: int, n: int, size: tuple[int, int], tmp_path: Path) -> None:
    w = build_world(rooms, n, size, seed=11)
    s = assert_sound(w, tmp_path)
    assert len(s.world.obstacles) == n  # everything fits at these densities
    assert s.resolution == (0.05 if max(size) <= 15 else 0.1)


def test_resolution_override_and_radius(tmp_path: Path) -> None:
    s = generate_world(3, 5, (8, 8), 2, resolution=0.1, robot_radius=0.45)
    assert s.resolution == 0.1 and s.robot.radius == 0.45
    s = generate_world(20, 10, (40, 40), 2, resolution=0.05)
    assert s.resolution == 0.05


# --------------------------------------------------------------------------- contents


def test_classes_movability_and_white_list() -> None:
    w = build_world(8, 70, (20, 20), seed=5)
    s = w.scenario
    obs = list(s.world.obstacles.values())
    counts = Counter(o.cls for o in obs)
    expected = Counter(class_quota(70 - len(w.blocking)))
    expected["box"] += len(w.blocking)  # blockers are boxes
    assert counts == +expected
    assert len(w.blocking) >= 1 and round(0.15 * 70) == len(w.blocking)
    assert all(s.world.obstacles[i].cls == "box" for i in w.blocking)
    for o in obs:
        assert o.movable == (o.cls not in ("table", "cabinet")), o.id
        rect = shapely.minimum_rotated_rectangle(o.polygon)
        sides = sorted(d for _, d in _sides(rect))
        assert sides[0] >= 0.29 and sides[-1] <= 1.21, (o.id, sides)
    assert s.robot.movable_classes == {"box", "bin"}
    assert s.robot.push_only_classes == {"box"}
    assert "chair" in counts and "chair" not in s.robot.movable_classes
    assert any(len(o.polygon.exterior.coords) - 1 > 4 for o in obs)  # some polygons
    assert s.robot.knows == "walls"
    assert (s.planner.algorithm, s.planner.push_cost, s.planner.time_budget_s) == (
        "snamo",
        2.0,
        10.0,
    )
    g, sem = s.robot.geometric, s.robot.semantic
    assert (g.min_range, g.max_range, round(math.degrees(g.fov))) == (0.0, 3.0, 180)
    assert (sem.min_range, sem.max_range, round(math.degrees(sem.fov))) == (0.0, 2.5, 100)


def _sides(rect: Polygon) -> list[tuple[int, float]]:
    c = list(rect.exterior.coords)
    return [(i, math.dist(c[i], c[i + 1])) for i in range(len(c) - 1)]


def test_walls_doorways_and_taboo_zones() -> None:
    w = build_world(6, 10, (15, 12), seed=3, carpets=3)
    s, lay = w.scenario, w.layout
    assert all(10 <= st_.t <= 20 for st_ in lay.strips)  # 0.1-0.2 m interior walls
    assert len(lay.doorways) >= len(lay.strips)  # every cut has a doorway
    zones = {t.id: t.polygon for t in s.world.taboo_zones}
    doors = [z for i, z in zones.items() if i.startswith("door_")]
    carpets = [z for i, z in zones.items() if i.startswith("carpet_")]
    assert len(doors) == len(lay.doorways) and len(carpets) == w.carpets == 3
    assert len(zones) == len(doors) + len(carpets)
    wall_union = s.world.wall_union()
    for d, zone in zip(lay.doorways, doors, strict=True):
        assert 0.9 <= d.width / 100 <= 1.5
        gap = Polygon(d.gap.points())
        assert shapely.area(shapely.intersection(gap, wall_union)) < 1e-9  # an opening
        reach = (0.5, 0) if d.axis == "x" else (0, 0.5)  # into both rooms
        x0, y0, x1, y1 = gap.bounds
        assert zone.contains(box(x0 - reach[0], y0 - reach[1], x1 + reach[0], y1 + reach[1]))
    for c in carpets:  # inside a room
        assert any(Polygon(r.points()).contains(c) for r in lay.rooms)


def test_corridor_has_a_doorway_per_room_along_it() -> None:
    w = build_world(6, 12, (18, 12), seed=4, corridor=True)
    lay = w.layout
    assert lay.corridor is not None
    corridor_strips = [i for i, st_ in enumerate(lay.strips) if st_.corridor]
    assert len(corridor_strips) == 2
    corridor = Polygon(lay.corridor.points())
    for room in lay.rooms:
        r = Polygon(room.points())
        if r.distance(corridor) < 0.21:  # the room lies along the corridor
            assert any(
                d.strip in corridor_strips and Polygon(d.gap.points()).distance(r) < 1e-9
                for d in lay.doorways
            ), room
    assert build_world(6, 12, (18, 12), seed=4, corridor=False).layout.corridor is None


@pytest.mark.parametrize("seed", range(4))
def test_blocking_obstacle_must_be_moved(seed: int) -> None:
    """Two rooms, one doorway, one obstacle: it blocks the doorway."""
    w = build_world(2, 1, (8, 5), seed, goals=1, blocking_fraction=1.0, second_doorway_p=0.0)
    s = w.scenario
    assert len(w.layout.doorways) == 1 and w.blocking == ("box_1",)
    assert len(set(components(s, "walls")[2])) == 1
    _, _, ids = components(s, "all")
    assert len(set(ids)) == 2  # with the box in place the goal is cut off


@pytest.mark.parametrize("seed", range(8))
def test_dense_world_keeps_goals_reachable(seed: int) -> None:
    """Without the reachability check, furniture cuts a goal off in about 40 % of these."""
    s = generate_world(3, 40, (8, 8), seed)
    _, _, ids = components(s, "fixed")
    assert 0 not in ids and len(set(ids)) == 1


def test_overfull_world_places_what_fits() -> None:
    w = build_world(1, 400, (5, 5), seed=1)
    n = len(w.scenario.world.obstacles)
    assert 0 < n < 400 and w.unplaced == 400 - n
    assert f"Only {n} of the 400 requested obstacles could be placed" in w.scenario.description
    assert "could be placed" not in generate_world(1, 2, (5, 5), 1).description


def test_navigation_planner_reaches_every_goal_on_walls_only() -> None:
    from snamo.planners import make_planner
    from snamo.world.knowledge import Knowledge

    s = generate_world(5, 10, (12, 9), seed=21)
    k = Knowledge.seeded(s.world, "walls", s.robot.movable_classes, s.robot.push_only_classes)
    planner = make_planner("navigation", s)
    q = s.robot.start
    for g in s.robot.goals:
        assert planner.make_plan(k, q, g).found
        q = g


# --------------------------------------------------------------------------- bad requests


@pytest.mark.parametrize(
    ("args", "opts", "fragment"),
    [
        ((30, 3, (5, 5), 0), {}, "30 rooms cannot fit in a 5x5 m world"),
        ((0, 3, (5, 5), 0), {}, "rooms must be at least 1"),
        ((2, -1, (5, 5), 0), {}, "obstacles must not be negative"),
        ((2, 1, (5, 5), -4), {}, "seed must not be negative"),
        ((2, 1, (2, 5), 0), {}, "size must be between"),
        ((2, 1, (5, 5), 0), {"goals": 4}, "goals must be 1, 2 or 3"),
        ((2, 1, (5, 5), 0), {"corridor": True}, "rooms and a corridor cannot fit"),
        ((2, 1, (300, 300), 0), {"resolution": 0.01}, "grid cells"),
    ],
)
def test_bad_requests(args: tuple, opts: dict, fragment: str) -> None:
    with pytest.raises(GenerationError, match=fragment):
        generate_world(*args, **opts)


def test_parse_size_and_name() -> None:
    assert parse_size("20x15") == (20.0, 15.0)
    assert parse_size(" 12.5X8 ") == (12.5, 8.0)
    for bad in ("5by5", "5", "x5", "-5x5", ""):
        with pytest.raises(GenerationError, match="WIDTHxHEIGHT"):
            parse_size(bad)
    assert world_name(3, 10, (12.5, 8.0), 4, 2) == "gen-r3-o10-12.5x8-s4-2"
    with pytest.raises(TypeError, match="unknown option"):
        generate_world(2, 1, (5, 5), 0, colour="red")


# --------------------------------------------------------------------------- files and CLI


def test_generate_files_atomic_and_equal_to_generate_world(tmp_path: Path) -> None:
    out = tmp_path / "a" / "b"
    paths = generate_files(3, 4, (8, 6), 9, out, count=3)
    assert [p.name for p in paths] == [f"gen-r3-o4-8x6-s9-{k}.yaml" for k in range(3)]
    assert sorted(os.listdir(out)) == sorted(p.name for p in paths)  # no temp files left
    for k, p in enumerate(paths):
        assert p.read_text(encoding="utf-8") == scenario_to_yaml(generate_world(3, 4, (8, 6), 9, k))
        load_scenario(p)


def _app() -> typer.Typer:
    app = typer.Typer()

    @app.callback()
    def _root() -> None:
        pass

    generate_cmd.register(app)
    return app


runner = CliRunner()


def test_cli_writes_count_files(tmp_path: Path) -> None:
    args = ["generate", "--rooms", "3", "--obstacles", "6", "--size", "9x7", "--seed", "2"]
    r = runner.invoke(_app(), [*args, "-o", str(tmp_path / "x"), "--count", "6", "--goals", "3"])
    assert r.exit_code == 0, r.output
    files = sorted((tmp_path / "x").glob("*.yaml"))
    assert len(files) == 6 and r.stdout.split() == [str(f) for f in files]
    for f in files:
        s = load_scenario(f)
        assert len(s.robot.goals) == 3 and len(s.world.obstacles) == 6
    r2 = runner.invoke(_app(), [*args, "-o", str(tmp_path / "y"), "--count", "6", "--goals", "3"])
    assert r2.exit_code == 0
    for f in files:  # byte-identical on a second run
        assert (tmp_path / "y" / f.name).read_bytes() == f.read_bytes()


def test_cli_options(tmp_path: Path) -> None:
    r = runner.invoke(
        _app(),
        ["generate", "-r", "6", "-n", "5", "--size", "18x12", "-o", str(tmp_path),
         "--resolution", "0.1", "--no-corridor", "--carpets", "0", "--radius", "0.4"],
    )  # fmt: skip
    assert r.exit_code == 0, r.output
    s = load_scenario(next(tmp_path.glob("*.yaml")))
    assert s.resolution == 0.1 and s.robot.radius == 0.4
    assert not [t for t in s.world.taboo_zones if t.id.startswith("carpet")]
    assert "corridor" not in s.description.split(";")[0]


@pytest.mark.parametrize(
    ("extra", "fragment"),
    [
        (["--size", "5by5"], "WIDTHxHEIGHT"),
        (["--obstacles", "-3"], "obstacles must not be negative"),
        (["--count", "-1"], "--count must be at least 1"),
        (["--rooms", "30", "--size", "5x5"], "30 rooms cannot fit"),
        (["--goals", "0"], "goals must be 1, 2 or 3"),
        (["--resolution", "fine"], "--resolution must be a number"),
        (["--resolution", "-0.1"], "--resolution must be positive"),
        (["--seed", "-1"], "seed must not be negative"),
    ],
)
def test_cli_bad_input_exits_2(extra: list[str], fragment: str, tmp_path: Path) -> None:
    r = runner.invoke(_app(), ["generate", "-o", str(tmp_path / "out"), *extra])
    assert r.exit_code == 2, r.output
    assert fragment in r.stderr and r.stderr.strip().count("\n") == 0
    assert "Traceback" not in r.output
    assert not (tmp_path / "out").exists() or not list((tmp_path / "out").iterdir())
