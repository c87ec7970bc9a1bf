"""Loading, defaults, writing and importer dispatch of ``snamo/1`` scenario files."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from shapely.geometry import Point, Polygon

import snamo.importers as importers_mod
from snamo.errors import ScenarioError
from snamo.geometry import Pose
from snamo.importers import load_scenario, register_importer
from snamo.scenario.load import default_scenario_path, scenario_from_dict
from snamo.scenario.model import PlannerSettings, Scenario
from snamo.scenario.write import save_scenario, scenario_to_dict, scenario_to_yaml

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
# The authors' 2019 worlds (MIT licence; Copyright (c) 2019 Benoit Renault,
# (c) 2025 David Brown, from Chroma-CITI/namosim); compared against when present.
SIM2019 = Path("/work/shared/scenarios/snamo-sim-2019")

MINIMAL = """\
format: snamo/1
name: minimal
resolution: 0.1
world:
  walls: []
  obstacles:
    - {id: b, class: box, polygon: [[2, 2], [3, 2], [3, 3], [2, 3]]}
robot:
  radius: 0.5
  start: [0, 0, 0]
  goals: [[5, 4, 270]]
"""


def coords(p: Polygon) -> list[tuple[float, float]]:
    return [(float(x), float(y)) for x, y in list(p.exterior.coords)[:-1]]


def assert_same_scenario(a: Scenario, b: Scenario) -> None:
    """Geometric equality: same polygons (same vertex order), poses, settings."""
    assert a.name == b.name and a.description == b.description
    assert a.resolution == b.resolution
    assert a.world.bounds == pytest.approx(b.world.bounds)
    assert [w.id for w in a.world.walls] == [w.id for w in b.world.walls]
    for wa, wb in zip(a.world.walls, b.world.walls, strict=True):
        assert coords(wa.polygon) == coords(wb.polygon)
    assert list(a.world.obstacles) == list(b.world.obstacles)
    for oa, ob in zip(a.world.obstacles.values(), b.world.obstacles.values(), strict=True):
        assert (oa.cls, oa.movable) == (ob.cls, ob.movable)
        assert coords(oa.polygon) == coords(ob.polygon)
    for ta, tb in zip(a.world.taboo_zones, b.world.taboo_zones, strict=True):
        assert ta.id == tb.id and coords(ta.polygon) == coords(tb.polygon)
    ra, rb = a.robot, b.robot
    assert ra.radius == rb.radius and ra.knows == rb.knows
    for pa, pb in zip((ra.start, *ra.goals), (rb.start, *rb.goals), strict=True):
        assert (pa.x, pa.y) == (pb.x, pb.y)
        assert math.isclose(pa.yaw, pb.yaw, abs_tol=1e-12)
    assert ra.movable_classes == rb.movable_classes
    assert ra.push_only_classes == rb.push_only_classes
    for sa, sb in ((ra.geometric, rb.geometric), (ra.semantic, rb.semantic)):
        assert (sa.min_range, sa.max_range) == (sb.min_range, sb.max_range)
        assert math.isclose(sa.fov, sb.fov, abs_tol=1e-12)
    assert a.planner == b.planner


# ----------------------------------------------------------------------------- the default


def test_default_is_the_two_room_experiment() -> None:
    s = load_scenario()
    assert s.name == "two-rooms"
    assert s.source is not None and s.source.name == "two_rooms.yaml"
    assert s.resolution == 0.1
    assert s.world.bounds == (-2.2, -3.7, 3.2, 3.7)
    assert len(s.world.walls) == 8
    assert list(s.world.obstacles) == ["movable_box", "second_movable_box"]
    assert all(o.cls == "box" and o.movable for o in s.world.obstacles.values())
    assert [t.id for t in s.world.taboo_zones] == [
        "top_doorway_taboo",
        "bottom_doorway_taboo",
        "wall_mid_bottom_left_taboo",
    ]
    r = s.robot
    assert r.radius == 0.5
    assert r.start == Pose(0.0, -2.7, math.pi / 2)
    assert r.goals == (Pose(2.0, 0.0, 0.0), Pose(2.0, 2.0, 0.0))
    assert r.movable_classes == {"box"} and r.push_only_classes == {"box"}
    for sensor in (r.geometric, r.semantic):
        assert (sensor.min_range, sensor.max_range) == (0.0, 2.4)
        assert sensor.fov == pytest.approx(math.radians(100.0))
    assert r.knows == "walls"
    assert s.planner == PlannerSettings("snamo", None, 1.0, 10.0)
    assert s.push_step == 0.1
    assert "03.yaml" in s.description and "MIT licence" in s.description
    assert coords(s.world.obstacles["movable_box"].polygon) == [
        (-0.5, -1.1),
        (-0.5, -2.1),
        (0.5, -2.1),
        (0.5, -1.1),
    ]


def test_default_path_and_example_copy_are_identical() -> None:
    embedded = default_scenario_path().read_text(encoding="utf-8")
    assert embedded == (EXAMPLES / "two_rooms.yaml").read_text(encoding="utf-8")
    assert_same_scenario(load_scenario(), load_scenario(EXAMPLES / "two_rooms.yaml"))


@pytest.mark.parametrize(
    ("ours", "theirs"), [("two_rooms.yaml", "03.yaml"), ("observation.yaml", "04.yaml")]
)
def test_examples_are_faithful_to_the_2019_worlds(ours: str, theirs: str) -> None:
    src = SIM2019 / theirs
    if not src.exists():
        pytest.skip("shared 2019 fixtures not available")
    orig = yaml.safe_load(src.read_text())
    s = load_scenario(EXAMPLES / ours)
    polys = {w.id: w.polygon for w in s.world.walls}
    polys |= {o.id: o.polygon for o in s.world.obstacles.values()}
    assert len(polys) == len(orig["objects"])
    for obj in orig["objects"]:
        assert coords(polys[obj["name"]]) == [tuple(map(float, p)) for p in obj["polygon"]]
        if obj["type"] != "wall":
            assert s.world.obstacles[obj["name"]].cls == obj["type"]
    taboos = orig.get("taboos") or []
    assert [t.id for t in s.world.taboo_zones] == [t["name"] for t in taboos]
    for t, ot in zip(s.world.taboo_zones, taboos, strict=True):
        assert coords(t.polygon) == [tuple(map(float, p)) for p in ot["polygon"]]
    rob = orig["robot"]
    r = s.robot
    assert r.radius == rob["radius"]
    assert (r.start.x, r.start.y) == tuple(rob["initial_pose"][:2])
    assert r.start.yaw == pytest.approx(math.radians(rob["initial_pose"][2]))
    for spec, p in ((r.geometric, "g"), (r.semantic, "s")):
        assert spec.min_range == rob[f"{p}_fov_min_radius"]
        assert spec.max_range == rob[f"{p}_fov_max_radius"]
        assert spec.fov == pytest.approx(math.radians(rob[f"{p}_fov_opening_angle"]))
    assert r.movable_classes == set(orig["whitelist"])
    assert r.push_only_classes == set(orig["push_only_list"])
    assert s.resolution == orig["discretization_data"]["res"]


def test_observation_example() -> None:
    s = load_scenario(EXAMPLES / "observation.yaml")
    w = s.world
    assert len(w.walls) == 4 and len(w.taboo_zones) == 0
    assert w.obstacles["movable_box"].cls == "cardboard_box"
    assert w.obstacles["movable_box"].movable is True
    assert w.obstacles["unmovable_box"].cls == "concrete_box"
    assert w.obstacles["unmovable_box"].movable is False
    r = s.robot
    # The start touches both boxes exactly: touching is not a collision.
    assert (r.start.x, r.start.y) == (1.0, -2.0)
    for o in w.obstacles.values():
        assert o.polygon.distance(Point(r.start.x, r.start.y)) == r.radius
    assert r.goals == (Pose(-1.0, -1.0, math.pi),)
    assert (r.semantic.min_range, r.semantic.max_range) == (0.7, 2.0)
    assert r.semantic.fov == pytest.approx(math.radians(100))
    assert (r.geometric.min_range, r.geometric.max_range) == (0.0, 2.4)
    assert r.geometric.fov == pytest.approx(math.pi)
    assert r.movable_classes == {"cardboard_box"} and r.push_only_classes == {"cardboard_box"}
    assert s.planner.push_cost == 1.0


# ----------------------------------------------------------------------------- defaults


def test_defaults_of_optional_keys(tmp_path: Path) -> None:
    f = tmp_path / "minimal.yaml"
    f.write_text(MINIMAL)
    s = load_scenario(f)
    assert s.source == f
    assert s.description == ""
    assert s.world.walls == () and s.world.taboo_zones == ()
    assert s.world.obstacles["b"].movable is True
    r = s.robot
    assert r.movable_classes == frozenset() and r.push_only_classes == frozenset()
    for sensor in (r.geometric, r.semantic):
        assert (sensor.min_range, sensor.max_range) == (0.0, 2.4)
        assert sensor.fov == pytest.approx(math.pi)
    assert r.knows == "walls"
    assert s.planner == PlannerSettings()
    # No walls: the bounding box of everything (obstacle, start, goal) grown by the radius.
    assert s.world.bounds == pytest.approx((-0.5, -0.5, 5.5, 4.5))
    # yaw 270 degrees -> radians, wrapped to (-pi, pi]
    assert r.goals[0].yaw == pytest.approx(-math.pi / 2)


def test_explicit_bounds_vertex_order_and_yaml_floats(tmp_path: Path) -> None:
    text = MINIMAL.replace("  walls: []", "  bounds: [-1, -1, 6, 6]\n  walls: []")
    # clockwise vertex order is kept as written; 1e-1 (no dot) is a float
    text = text.replace("[[2, 2], [3, 2], [3, 3], [2, 3]]", "[[2, 2], [2, 3], [3, 3], [3, 2]]")
    text = text.replace("resolution: 0.1", "resolution: 1e-1")
    f = tmp_path / "b.yml"
    f.write_text(text)
    s = load_scenario(f)
    assert s.world.bounds == (-1.0, -1.0, 6.0, 6.0)
    assert s.resolution == 0.1
    assert coords(s.world.obstacles["b"].polygon) == [(2, 2), (2, 3), (3, 3), (3, 2)]
    assert not s.world.obstacles["b"].polygon.exterior.is_ccw


def test_null_lists_are_empty(tmp_path: Path) -> None:
    f = tmp_path / "n.yaml"
    f.write_text(MINIMAL.replace("  walls: []", "  walls:\n  taboo_zones:"))
    s = load_scenario(f)
    assert s.world.walls == () and s.world.taboo_zones == ()


# ----------------------------------------------------------------------------- writing


@pytest.mark.parametrize("name", ["two_rooms.yaml", "observation.yaml"])
def test_save_round_trip(tmp_path: Path, name: str) -> None:
    s = load_scenario(EXAMPLES / name)
    out = tmp_path / "out.yaml"
    save_scenario(s, out)
    s2 = load_scenario(out)
    assert_same_scenario(s, s2)
    assert s2.source == out
    text = out.read_text()
    assert "format: snamo/1" in text
    assert "polygon: [[" in text  # flow style for points
    assert_same_scenario(s, scenario_from_dict(scenario_to_dict(s)))


def test_round_trip_of_every_optional_value(tmp_path: Path) -> None:
    text = MINIMAL + (
        "  knows: everything\n"
        "  movable_classes: [box, chair]\n"
        "  push_only_classes: [chair]\n"
        "  sensors:\n"
        "    semantic: {min_range: 0.3, max_range: 1.5, fov_deg: 360}\n"
        "planner: {algorithm: namo, push_step: 0.02, push_cost: 3, time_budget_s: 1.5}\n"
        "description: |\n  two\n  lines\n"
    )
    f = tmp_path / "opt.yaml"
    f.write_text(text)
    s = load_scenario(f)
    assert s.planner == PlannerSettings("namo", 0.02, 3.0, 1.5)
    assert s.push_step == 0.02
    assert s.robot.semantic.fov == pytest.approx(2 * math.pi)
    assert s.description == "two\nlines\n"
    s2 = scenario_from_dict(yaml.safe_load(scenario_to_yaml(s)))
    assert_same_scenario(s, s2)
    assert s2.source is None
    d = scenario_to_dict(s)
    assert d["robot"]["goals"] == [[5.0, 4.0, -90.0]]
    assert d["robot"]["sensors"]["semantic"]["fov_deg"] == 360.0


def test_from_dict_accepts_tuples_and_numpy() -> None:
    d = yaml.safe_load(MINIMAL)
    d["world"]["obstacles"][0]["polygon"] = np.array([[2, 2], [3, 2], [3, 3], [2, 3]])
    d["robot"]["start"] = (np.float64(0.0), np.int64(0), 0)
    d["resolution"] = np.float32(0.25)
    s = scenario_from_dict(d)
    assert coords(s.world.obstacles["b"].polygon) == [(2, 2), (3, 2), (3, 3), (2, 3)]
    assert s.resolution == 0.25 and s.source is None


# ----------------------------------------------------------------------------- dispatch


def test_missing_file_names_it(tmp_path: Path) -> None:
    f = tmp_path / "nope.yaml"
    with pytest.raises(ScenarioError) as ei:
        load_scenario(f)
    assert ei.value.source == str(f)
    assert "nope.yaml" in str(ei.value) and "no such file" in str(ei.value)


@pytest.fixture
def no_importers(monkeypatch: pytest.MonkeyPatch) -> list:
    registry: list = []
    monkeypatch.setattr(importers_mod, "IMPORTERS", registry)
    return registry


def test_the_scenario_package_does_not_import_the_importers() -> None:
    # scenario/ is below importers/: loading snamo/1 files never imports snamo.importers
    import subprocess
    import sys

    code = (
        "import sys; from snamo.scenario.load import load_snamo_file; load_snamo_file(); "
        "bad = sorted(m for m in sys.modules if m.startswith('snamo.importers')); print(bad)"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "[]", r.stdout + r.stderr
    src = ROOT / "src" / "snamo" / "scenario"
    for f in src.glob("*.py"):
        text = f.read_text()
        assert not re.search(r"^\s*(from|import) snamo\.importers", text, re.M), f
        assert "import_module" not in text, f


def test_importer_hook_is_consulted(tmp_path: Path, no_importers: list) -> None:
    seen: list[tuple[Path, str]] = []

    def detect(path: Path, text: str) -> bool:
        seen.append((path, text))
        return text.startswith("FAKE")

    def convert(path: Path) -> dict:
        return yaml.safe_load(MINIMAL) | {"name": path.stem}

    register_importer(detect, convert)
    register_importer(detect, convert)  # idempotent
    assert len(no_importers) == 1
    f = tmp_path / "world.fake"
    f.write_text("FAKE format")
    s = load_scenario(f)
    assert s.name == "world" and s.source == f
    assert seen == [(f, "FAKE format")]
    # An importer's dict goes through all of the validation.
    no_importers[0] = (detect, lambda p: yaml.safe_load(MINIMAL) | {"resolution": -1})
    with pytest.raises(ScenarioError) as ei:
        load_scenario(f)
    assert "world.fake" in str(ei.value) and "resolution" in str(ei.value)
    # Files no importer claims and that are not YAML are refused clearly.
    g = tmp_path / "world.txt"
    g.write_text("<nothing/>")
    with pytest.raises(ScenarioError, match=r"unsupported scenario file type '\.txt'"):
        load_scenario(g)


def test_snamo_files_bypass_importers(tmp_path: Path, no_importers: list) -> None:
    no_importers.append((lambda p, t: True, lambda p: {}))
    f = tmp_path / "m.yaml"
    f.write_text(MINIMAL)
    assert load_scenario(f).name == "minimal"
