"""ROS map_server maps as walls: ``world.map`` in a snamo/1 file (maps written by the tests)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import shapely
from PIL import Image

from snamo.errors import ScenarioError
from snamo.importers import load_scenario
from snamo.scenario.load import scenario_from_dict
from snamo.scenario.rosmap import map_walls, read_map, rectangles
from snamo.scenario.write import save_scenario, scenario_to_dict

RES = 0.05
ORIGIN = (-1.0, -0.5)
OCC, FREE, UNK = 0, 254, 205  # map_server's usual grey levels (negate: 0)


def room() -> np.ndarray:
    """Image classes [row, col], row 0 north: 'o' occupied, 'f' free, 'u' unknown.

    A 40 x 30 cell room (2 m x 1.5 m) with 2-cell walls, an interior wall at columns
    19-20 with a 6-cell doorway (rows 12-17), and a 3 x 3 unknown patch.
    """
    c = np.full((30, 40), "f")
    c[:2, :] = c[-2:, :] = "o"
    c[:, :2] = c[:, -2:] = "o"
    c[:, 19:21] = "o"
    c[12:18, 19:21] = "f"
    c[5:8, 30:33] = "u"
    return c


def write_map(
    folder: Path,
    classes: np.ndarray,
    negate: int = 0,
    name: str = "room",
    extra: str = "",
    origin: str | None = None,
) -> Path:
    levels = {"o": OCC, "f": FREE, "u": UNK}
    img = np.vectorize(levels.get)(classes).astype(np.uint8)
    if negate:
        img = 255 - img
    folder.mkdir(parents=True, exist_ok=True)
    Image.fromarray(img, "L").save(folder / f"{name}.pgm")
    o = origin or f"[{ORIGIN[0]}, {ORIGIN[1]}, 0.0]"
    f = folder / f"{name}.yaml"
    f.write_text(
        f"image: {name}.pgm\nresolution: {RES}\norigin: {o}\nnegate: {negate}\n"
        f"occupied_thresh: 0.65\nfree_thresh: 0.196\n{extra}"
    )
    return f


def cell_centres(shape: tuple[int, int]) -> np.ndarray:
    rows, cols = np.indices(shape)
    x = ORIGIN[0] + (cols + 0.5) * RES
    y = ORIGIN[1] + (shape[0] - 1 - rows + 0.5) * RES  # row 0 is the northern edge
    return np.stack([x, y], axis=-1)


def walled(walls: list[dict], shape: tuple[int, int]) -> np.ndarray:
    """Which cell centres lie inside a wall polygon."""
    union = shapely.union_all([shapely.Polygon(w["polygon"]) for w in walls])
    c = cell_centres(shape).reshape(-1, 2)
    return shapely.contains_xy(union, c[:, 0], c[:, 1]).reshape(shape)


@pytest.mark.parametrize("negate", [0, 1])
def test_walls_are_cell_exact(tmp_path: Path, negate: int) -> None:
    classes = room()
    m = read_map(write_map(tmp_path, classes, negate))
    assert np.array_equal(m.occupied, classes == "o")
    assert np.array_equal(m.unknown, classes == "u")
    assert m.bounds == (-1.0, -0.5, 1.0, 1.0)
    walls = map_walls(m)  # unknown cells are walls by default
    assert [w["id"] for w in walls] == [f"map_{k}" for k in range(len(walls))]
    assert len(walls) <= 8  # runs merged: the room is a handful of rectangles
    assert np.array_equal(walled(walls, classes.shape), classes != "f")
    area = sum(shapely.Polygon(w["polygon"]).area for w in walls)
    assert area == pytest.approx((classes != "f").sum() * RES * RES)  # disjoint, exact
    free = map_walls(m, "free")
    assert np.array_equal(walled(free, classes.shape), classes == "o")
    # a known wall cell and a known free cell, by hand: the north-west corner cell is
    # x in [-1, -0.95], y in [0.95, 1.0]; the doorway is free
    union = shapely.union_all([shapely.Polygon(w["polygon"]) for w in walls])
    assert union.contains(shapely.Point(-0.975, 0.975))
    assert not union.contains(shapely.Point(-1.0 + 19.5 * RES, -0.5 + (29 - 14 + 0.5) * RES))
    assert union.contains(shapely.Point(-1.0 + 19.5 * RES, -0.5 + (29 - 5 + 0.5) * RES))


def test_rectangles_cover_random_masks_exactly() -> None:
    rng = np.random.default_rng(7)
    for _ in range(50):
        shape = (int(rng.integers(1, 25)), int(rng.integers(1, 25)))
        mask = rng.random(shape) < rng.random()
        cover = np.zeros(shape, dtype=int)
        for r0, r1, c0, c1 in rectangles(mask):
            assert 0 <= r0 < r1 <= shape[0] and 0 <= c0 < c1 <= shape[1]
            cover[r0:r1, c0:c1] += 1
        assert np.array_equal(cover, mask.astype(int))  # disjoint and exact


SCENARIO = """\
format: snamo/1
name: mapped
resolution: 0.05
world:
  map: maps/room.yaml
{extra}
robot:
  radius: 0.2
  start: [-0.5, 0.25, 0]
  goals: [[0.5, 0.25, 0]]
"""


def test_world_map_key_adds_walls_and_bounds(tmp_path: Path) -> None:
    write_map(tmp_path / "maps", room())
    f = tmp_path / "s.yaml"
    f.write_text(
        SCENARIO.format(extra="  walls:\n    - {id: pillar, polygon: [[0, 0], [0.1, 0], [0, 0.1]]}")
    )
    s = load_scenario(f)
    ids = [w.id for w in s.world.walls]
    assert ids[0] == "pillar" and ids[1:] == [f"map_{k}" for k in range(len(ids) - 1)]
    assert s.world.bounds == (-1.0, -0.5, 1.0, 1.0)
    # converted: the walls are written out and load back identically
    out = tmp_path / "out" / "converted.yaml"
    out.parent.mkdir()
    save_scenario(s, out)
    assert scenario_to_dict(load_scenario(out)) == scenario_to_dict(s)
    # unknown cells as free: fewer walls
    f.write_text(SCENARIO.format(extra="  map_unknown: free"))
    assert len(load_scenario(f).world.walls) == len(ids) - 2
    # scenario_from_dict resolves a relative map against base_dir
    data = {
        "format": "snamo/1",
        "name": "d",
        "resolution": 0.05,
        "world": {"map": "maps/room.yaml"},
        "robot": {"radius": 0.2, "start": [-0.5, 0.25, 0], "goals": [[0.5, 0.25, 0]]},
    }
    assert len(scenario_from_dict(data, base_dir=tmp_path).world.walls) == len(ids) - 1


def test_robot_in_a_map_wall_is_reported(tmp_path: Path) -> None:
    write_map(tmp_path / "maps", room())
    f = tmp_path / "s.yaml"
    f.write_text(SCENARIO.format(extra="").replace("[-0.5, 0.25, 0]", "[0.02, 0.6, 0]"))
    with pytest.raises(ScenarioError) as info:
        load_scenario(f)
    [p] = info.value.problems
    assert p.path == "robot.start" and "wall 'map_" in p.message


@pytest.mark.parametrize(
    ("edit", "key", "expect"),
    [
        ("origin", "origin", "rotated maps are not supported"),
        ("resolution: 0.05", "resolution", "positive number"),
        ("image: room.pgm", "image", "no such image file"),
        ("negate: 0", "negate", "negate must be 0 or 1"),
        ("mode", "mode", "unknown mode 'fancy'"),
        ("free_thresh: 0.196", "free_thresh", "must not exceed"),
    ],
)
def test_bad_map_yaml_is_named(tmp_path: Path, edit: str, key: str, expect: str) -> None:
    mf = write_map(tmp_path / "maps", room(), origin="[0, 0, 0.5]" if edit == "origin" else None)
    text = mf.read_text()
    text = {
        "resolution: 0.05": text.replace(edit, "resolution: -1"),
        "image: room.pgm": text.replace(edit, "image: nope.pgm"),
        "negate: 0": text.replace(edit, "negate: 2"),
        "mode": text + "mode: fancy\n",
        "free_thresh: 0.196": text.replace(edit, "free_thresh: 0.9"),
    }.get(edit, text)
    mf.write_text(text)
    with pytest.raises(ScenarioError) as info:
        read_map(mf)
    assert info.value.source == str(mf)
    p = next(p for p in info.value.problems if p.path == key)
    assert expect in p.message
    assert p.line is not None and text.splitlines()[p.line - 1].startswith(key)
    # through a scenario: the problem is at world.map and names the map file
    f = tmp_path / "s.yaml"
    f.write_text(SCENARIO.format(extra="  walls: []"))
    with pytest.raises(ScenarioError) as info:
        load_scenario(f)
    [q] = info.value.problems
    assert q.path == "world.map" and q.line == 5
    assert str(mf) in q.message and expect in q.message


def test_missing_map_file(tmp_path: Path) -> None:
    f = tmp_path / "s.yaml"
    f.write_text(SCENARIO.format(extra=""))
    with pytest.raises(ScenarioError) as info:
        load_scenario(f)
    assert "no such map file" in str(info.value) and "maps/room.yaml" in str(info.value)


def test_colour_raw_and_scale_images(tmp_path: Path) -> None:
    classes = room()
    # RGB: map_server averages the channels
    rgb = np.zeros((*classes.shape, 3), dtype=np.uint8)
    rgb[classes == "f"] = (254, 254, 254)
    rgb[classes == "u"] = (205, 200, 210)
    rgb[classes == "o"] = (0, 30, 0)
    Image.fromarray(rgb, "RGB").save(tmp_path / "c.png")
    (tmp_path / "c.yaml").write_text(
        "image: c.png\nresolution: 0.05\norigin: [-1.0, -0.5, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: scale\n"
    )
    m = read_map(tmp_path / "c.yaml")
    assert np.array_equal(m.occupied, classes == "o") and np.array_equal(m.unknown, classes == "u")
    # raw: values are occupancy percentages, 255 unknown
    raw = np.vectorize({"o": 100, "f": 0, "u": 255}.get)(classes).astype(np.uint8)
    Image.fromarray(raw, "L").save(tmp_path / "r.pgm")
    (tmp_path / "r.yaml").write_text(
        "image: r.pgm\nresolution: 0.05\norigin: [-1.0, -0.5, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: raw\n"
    )
    m = read_map(tmp_path / "r.yaml")
    assert np.array_equal(m.occupied, classes == "o") and np.array_equal(m.unknown, classes == "u")


def test_maps_beyond_the_pixel_and_wall_budgets_are_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import snamo.scenario.rosmap as rosmap

    f = write_map(tmp_path, room())
    monkeypatch.setattr(rosmap, "MAX_CELLS", 40 * 30 - 1)  # one pixel too many
    with pytest.raises(ScenarioError) as ei:
        read_map(f)
    [p] = ei.value.problems
    assert p.path == "image" and "40 x 30 = 1,200 pixels" in p.message and p.line == 1
    monkeypatch.setattr(rosmap, "MAX_CELLS", 40 * 30)
    checker = np.where((np.indices((30, 40)).sum(axis=0) % 2) == 0, "o", "f")
    m = read_map(write_map(tmp_path, checker, name="noise"))
    monkeypatch.setattr(rosmap, "MAX_MAP_WALLS", 599)  # a checkerboard: 600 rectangles
    with pytest.raises(ScenarioError) as ei:
        map_walls(m)
    assert "600 wall rectangles" in ei.value.problems[0].message
