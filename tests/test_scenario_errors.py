"""Every problem of a bad ``snamo/1`` file: field path, line, file name and reason."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from snamo.errors import Problem, ScenarioError
from snamo.grid.frame import MAX_CELLS, GridFrame
from snamo.importers import load_scenario
from snamo.scenario.load import scenario_from_dict

# A valid file; tests replace numbered lines (1-based) to break it.
BASE = """\
format: snamo/1
name: t
resolution: 0.1
world:
  walls:
    - {id: south, polygon: [[0, 0], [10, 0], [10, 0.2], [0, 0.2]]}
    - {id: north, polygon: [[0, 9.8], [10, 9.8], [10, 10], [0, 10]]}
  obstacles:
    - {id: box_1, class: box, polygon: [[4, 4], [5, 4], [5, 5], [4, 5]]}
    - {id: box_2, class: box, polygon: [[6, 4], [7, 4], [7, 5], [6, 5]]}
  taboo_zones:
    - {id: door, polygon: [[0, 5], [1, 5], [1, 6], [0, 6]]}
robot:
  radius: 0.5
  start: [2, 2, 90]
  goals: [[8, 8, 0]]
  movable_classes: [box]
  sensors:
    geometric: {max_range: 2.4, fov_deg: 180}
    semantic: {min_range: 0.5, max_range: 2.0, fov_deg: 100}
  knows: walls
planner:
  algorithm: snamo
  push_cost: 2.0
  time_budget_s: 5
"""


def make(tmp_path: Path, changes: dict[int, str | None], name: str = "bad.yaml") -> Path:
    """BASE with line ``n`` replaced by ``changes[n]`` (None deletes it)."""
    lines = BASE.splitlines()
    for n, text in changes.items():
        lines[n - 1] = text  # type: ignore[call-overload]
    f = tmp_path / name
    f.write_text("\n".join(x for x in lines if x is not None) + "\n")
    return f


def obstacle(ident: str, polygon: str) -> str:
    """An obstacle line of BASE's ``world.obstacles`` list."""
    return f"    - {{id: {ident}, class: box, polygon: {polygon}}}"


def fail(path: Path) -> ScenarioError:
    with pytest.raises(ScenarioError) as ei:
        load_scenario(path)
    err = ei.value
    assert err.source == str(path)
    assert str(path) in str(err)
    return err


def problem(err: ScenarioError, path: str, line: int | None, *fragments: str) -> Problem:
    """The one problem at ``path``; checks its line and that the fragments are in its text."""
    found = [p for p in err.problems if p.path == path]
    assert found, f"no problem at {path!r}: {err}"
    p = found[0]
    assert p.line == line, str(p)
    for frag in fragments:
        assert frag in p.message, f"{frag!r} not in {p.message!r}"
    # and the formatted one-paragraph message carries all of it
    text = str(err)
    assert path in text and (line is None or f"line {line}," in text)
    return p


def one(tmp_path: Path, changes: dict[int, str | None]) -> ScenarioError:
    err = fail(make(tmp_path, changes))
    assert len(err.problems) == 1, str(err)
    return err


def test_base_is_valid(tmp_path: Path) -> None:
    s = load_scenario(make(tmp_path, {}, "ok.yaml"))
    assert len(s.world.obstacles) == 2 and s.world.bounds == (0.0, 0.0, 10.0, 10.0)


# ----------------------------------------------------------------------------- syntax & keys


def test_yaml_syntax_error_has_the_line(tmp_path: Path) -> None:
    err = one(tmp_path, {9: "    - {id: box_1, class: box, polygon: [[4, 4], [5, 4]"})
    p = err.problems[0]
    assert p.line in (9, 10) and "YAML syntax error" in p.message
    err = one(tmp_path, {3: "resolution: 0.1: 2"})
    assert err.problems[0].line == 3 and "YAML syntax error" in str(err)


def test_unknown_key_suggests_the_closest(tmp_path: Path) -> None:
    err = fail(
        make(tmp_path, {9: "    - {id: box_1, class: box, polygn: [[4, 4], [5, 4], [5, 5]]}"})
    )
    problem(err, "world.obstacles[0].polygn", 9, "unknown key 'polygn'", "did you mean 'polygon'")
    problem(err, "world.obstacles[0].polygon", 9, "missing required key 'polygon'")
    err = one(tmp_path, {25: "  time_budget: 5"})
    problem(err, "planner.time_budget", 25, "did you mean 'time_budget_s'")
    err = fail(make(tmp_path, {3: "resolutoin: 0.1"}))
    problem(err, "resolutoin", 3, "did you mean 'resolution'")
    problem(err, "resolution", None, "missing required key 'resolution'")


def test_duplicate_yaml_key(tmp_path: Path) -> None:
    err = one(tmp_path, {2: "name: t\nname: u"})
    problem(err, "name", 3, "duplicate key 'name'", "line 2")


def test_missing_keys(tmp_path: Path) -> None:
    err = one(tmp_path, {14: None})
    problem(err, "robot.radius", 13, "missing required key 'radius'")
    err = one(tmp_path, {5: None, 6: None, 7: None})
    problem(err, "world.walls", 4, "missing required key 'walls'", "walls: []")
    err = one(tmp_path, {1: None})
    problem(err, "format", None, "missing required key 'format'")
    # a missing key points at its parent's line, even when that is line 1
    f = tmp_path / "first.yaml"
    f.write_text("robot:\n  start: [2, 2, 90]\n  goals: [[8, 8, 0]]\n" + BASE.split("robot:")[0])
    err = fail(f)
    assert len(err.problems) == 1
    problem(err, "robot.radius", 1, "missing required key 'radius'")


def test_wrong_types(tmp_path: Path) -> None:
    err = one(tmp_path, {3: 'resolution: "0.1"'})
    problem(err, "resolution", 3, "expected a number", "the string '0.1'", "remove the quotes")
    err = one(tmp_path, {14: "  radius: true"})
    problem(err, "robot.radius", 14, "expected a number", "boolean")
    err = one(tmp_path, {15: "  start: [2, 2]"})
    problem(err, "robot.start", 15, "pose of 3 numbers", "got 2 values")
    err = one(tmp_path, {16: "  goals: [[8, eight, 0]]"})
    problem(err, "robot.goals[0][1]", 16, "expected a number", "'eight'")
    err = one(
        tmp_path, {10: "    - {id: box_2, class: box, movable: yes please, polygon: [[6, 4]]}"}
    )
    problem(err, "world.obstacles[1].movable", 10, "expected true or false")
    err = one(tmp_path, {2: "name: 12"})
    problem(err, "name", 2, "expected a string", "the number 12")
    err = one(tmp_path, {18: "  sensors: [1, 2]", 19: None, 20: None})
    problem(err, "robot.sensors", 18, "expected a mapping", "a list of 2 items")


def test_non_finite_numbers(tmp_path: Path) -> None:
    err = one(tmp_path, {3: "resolution: .nan"})
    problem(err, "resolution", 3, "finite")


def test_top_level_not_a_mapping(tmp_path: Path) -> None:
    f = tmp_path / "list.yaml"
    f.write_text("- a\n- b\n")
    assert "expected a 'snamo/1' mapping" in str(fail(f))
    f = tmp_path / "empty.yaml"
    f.write_text("# nothing\n")
    assert "the file is empty" in str(fail(f))


# ----------------------------------------------------------------------------- polygons


@pytest.mark.parametrize(
    ("polygon", "reason"),
    [
        ("[[4, 4], [5, 4]]", "at least 3 points, got 2"),
        ("[[4, 4], [5, 4], [5, 4], [4, 5]]", "point 2 (5, 4) repeats the previous point"),
        ("[[4, 4], [5, 4], [4, 4.5], [5, 5], [4, 4]]", "drop the last point"),
        ("[[4, 4], [5, 4], [5, 5], [4.5, 4.5], [5, 4], [4, 5]]", "point 4 (5, 4) repeats point 1"),
        ("[[4, 4], [5, 5], [5, 4], [4, 5]]", "intersects itself at (4.5, 4.5)"),
        ("[[4, 4], [5, 5], [6, 6]]", "zero area"),
        ("[[4, 4], [6, 4], [5, 4.5], [6, 5], [4, 5]]", "must be convex"),
    ],
)
def test_bad_obstacle_polygons(tmp_path: Path, polygon: str, reason: str) -> None:
    err = one(tmp_path, {9: f"    - {{id: box_1, class: box, polygon: {polygon}}}"})
    problem(err, "world.obstacles[0].polygon", 9, reason)


def test_walls_and_taboo_zones_may_be_concave_but_must_be_simple(tmp_path: Path) -> None:
    wall = "[[0, 9.8], [10, 9.8], [10, 10], [5, 10], [5, 9.9], [0, 9.9]]"
    taboo = "[[0, 5], [3, 5], [3, 6], [1, 6], [1, 7], [0, 7]]"
    s = load_scenario(
        make(
            tmp_path,
            {
                7: f"    - {{id: north, polygon: {wall}}}",
                12: f"    - {{id: door, polygon: {taboo}}}",
            },
            "ok.yaml",
        )
    )
    assert s.world.walls[1].polygon.area == pytest.approx(1.5)
    assert s.world.taboo_zones[0].polygon.area == pytest.approx(4.0)
    err = one(tmp_path, {12: "    - {id: door, polygon: [[0, 5], [1, 6], [1, 5], [0, 6]]}"})
    problem(err, "world.taboo_zones[0].polygon", 12, "intersects itself")
    err = one(tmp_path, {7: "    - {id: north, polygon: [[0, 9.8], [10, 9.8]]}"})
    problem(err, "world.walls[1].polygon", 7, "at least 3 points")


def test_duplicate_ids_across_layers(tmp_path: Path) -> None:
    err = fail(
        make(
            tmp_path,
            {
                10: "    - {id: south, class: box, polygon: [[6, 4], [7, 4], [7, 5], [6, 5]]}",
                12: "    - {id: box_1, polygon: [[0, 5], [1, 5], [1, 6], [0, 6]]}",
            },
        )
    )
    assert len(err.problems) == 2
    problem(err, "world.obstacles[1].id", 10, "duplicate id 'south'", "world.walls[0]")
    problem(err, "world.taboo_zones[0].id", 12, "duplicate id 'box_1'", "world.obstacles[0]")


def test_obstacle_overlaps(tmp_path: Path) -> None:
    err = one(
        tmp_path,
        {9: "    - {id: box_1, class: box, polygon: [[4, 0.1], [5, 0.1], [5, 1], [4, 1]]}"},
    )
    problem(err, "world.obstacles[0].polygon", 9, "overlaps wall 'south'", "0.1 m²")
    err = one(
        tmp_path,
        {10: "    - {id: box_2, class: box, polygon: [[4.5, 4], [7, 4], [7, 5], [4.5, 5]]}"},
    )
    problem(err, "world.obstacles[1].polygon", 10, "overlaps obstacle 'box_1'")


def test_touching_is_allowed(tmp_path: Path) -> None:
    # box_1 flush against the south wall and against box_2; start touching box_1 exactly.
    s = load_scenario(
        make(
            tmp_path,
            {
                9: obstacle("box_1", "[[5, 0.2], [6, 0.2], [6, 1.2], [5, 1.2]]"),
                10: obstacle("box_2", "[[6, 0.2], [7, 0.2], [7, 1.2], [6, 1.2]]"),
                15: "  start: [4.5, 0.7, 0]",
            },
            "ok.yaml",
        )
    )
    assert len(s.world.obstacles) == 2


# ----------------------------------------------------------------------------- robot & goals


def test_start_collisions(tmp_path: Path) -> None:
    err = one(tmp_path, {15: "  start: [2, 0.5, 90]"})
    problem(err, "robot.start", 15, "collides with wall 'south'", "0.3 m from it")
    err = one(tmp_path, {15: "  start: [4.5, 4.5, 90]"})
    problem(err, "robot.start", 15, "collides with obstacle 'box_1'", "inside it")
    err = one(tmp_path, {15: "  start: [3.6, 4.5, 90]"})  # 0.4 m from box_1 < radius
    problem(err, "robot.start", 15, "obstacle 'box_1'")


def test_goals_in_walls_and_outside_bounds(tmp_path: Path) -> None:
    err = one(tmp_path, {16: "  goals: [[8, 8, 0], [3, 9.5, 0]]"})
    problem(err, "robot.goals[1]", 16, "goal (3, 9.5)", "overlap wall 'north'")
    err = one(tmp_path, {16: "  goals: [[8, 8, 0], [12, 5, 0]]"})
    problem(err, "robot.goals[1]", 16, "outside the world bounds [0, 0, 10, 10]")
    # A goal covered by an obstacle is fine: the robot may move it away.
    s = load_scenario(make(tmp_path, {16: "  goals: [[4.5, 4.5, 0]]"}, "ok.yaml"))
    assert s.robot.goals[0].x == 4.5
    err = one(tmp_path, {16: "  goals: []"})
    problem(err, "robot.goals", 16, "at least one goal")


def test_explicit_bounds_are_checked(tmp_path: Path) -> None:
    err = one(tmp_path, {5: "  bounds: [0, 0, -1, 10]\n  walls:"})
    problem(err, "world.bounds", 5, "xmin < xmax")
    err = one(tmp_path, {5: "  bounds: [0, 0, 10, 5]\n  walls:"})
    problem(err, "robot.goals[0]", 17, "outside the world bounds [0, 0, 10, 5]")


# ----------------------------------------------------------------------------- value ranges


@pytest.mark.parametrize(
    ("line", "text", "path", "reason"),
    [
        (14, "  radius: 0", "robot.radius", "radius must be positive (got 0)"),
        (14, "  radius: -0.5", "robot.radius", "must be positive"),
        (3, "resolution: 0", "resolution", "resolution must be positive"),
        (19, "    geometric: {max_range: 0}", "robot.sensors.geometric.max_range", "positive"),
        (
            19,
            "    geometric: {min_range: -0.1}",
            "robot.sensors.geometric.min_range",
            "must not be negative",
        ),
        (
            20,
            "    semantic: {min_range: 2.0, max_range: 2.0}",
            "robot.sensors.semantic.min_range",
            "min_range (2) must be less than max_range (2)",
        ),
        (20, "    semantic: {fov_deg: 0}", "robot.sensors.semantic.fov_deg", "must be positive"),
        (20, "    semantic: {fov_deg: 361}", "robot.sensors.semantic.fov_deg", "<= 360"),
        (24, "  push_cost: 0.5", "planner.push_cost", "push_cost must be >= 1 (got 0.5)"),
        (24, "  push_step: 0", "planner.push_step", "push_step must be >= 0.0001"),
        (25, "  time_budget_s: 0", "planner.time_budget_s", "must be positive"),
        (23, "  algorithm: snamoo", "planner.algorithm", "did you mean 'snamo'"),
        (21, "  knows: all", "robot.knows", "expected one of: nothing, walls, everything"),
        (1, "format: snamo/2", "format", "must be exactly 'snamo/1'"),
    ],
)
def test_value_ranges(tmp_path: Path, line: int, text: str, path: str, reason: str) -> None:
    err = one(tmp_path, {line: text})
    problem(err, path, line, reason)


def test_full_circle_fov_is_allowed(tmp_path: Path) -> None:
    s = load_scenario(make(tmp_path, {20: "    semantic: {fov_deg: 360}"}, "ok.yaml"))
    assert s.robot.semantic.fov == pytest.approx(2 * math.pi)


def test_grid_too_large_suggests_a_resolution(tmp_path: Path) -> None:
    err = one(tmp_path, {3: "resolution: 0.001"})
    p = problem(err, "resolution", 3, "100,000,000 grid cells", f"{MAX_CELLS:,}")
    m = re.search(r"use resolution: ([0-9.e-]+) or coarser", p.message)
    assert m, p.message
    nice = float(m.group(1))
    assert nice == 0.002  # 10 m x 10 m: 0.002 gives 25e6 cells exactly
    assert GridFrame.cells_for((0, 0, 10, 10), nice) <= MAX_CELLS
    assert GridFrame.cells_for((0, 0, 10, 10), nice * 0.99) > MAX_CELLS


# ----------------------------------------------------------------------------- all at once


def test_every_problem_is_reported_at_once(tmp_path: Path) -> None:
    f = make(
        tmp_path,
        {
            3: 'resolution: "fine"',
            7: "    - {id: north, polygon: [[0, 9.8], [10, 9.8]]}",
            # box_1 overlaps the south wall; box_2 has an unknown key (so no geometry for it)
            9: "    - {id: box_1, class: box, polygon: [[4, 0.1], [5, 0.1], [5, 1], [4, 1]]}",
            10: "    - {id: box_2, klass: box, polygon: [[4, 0.1], [5, 0.1], [5, 1], [4, 1]]}",
            14: "  radius: 0.5",
            15: "  start: [4.5, 0.5, 90]",
            20: "    semantic: {min_range: 3, max_range: 2.0, fov_deg: 400}",
            21: "  knows: wals",
            24: "  push_cost: 0",
        },
    )
    err = fail(f)
    expected = {
        ("resolution", 3),
        ("world.walls[1].polygon", 7),
        ("world.obstacles[0].polygon", 9),
        ("world.obstacles[1].klass", 10),
        ("world.obstacles[1].class", 10),
        ("robot.start", 15),
        ("robot.sensors.semantic.min_range", 20),
        ("robot.sensors.semantic.fov_deg", 20),
        ("robot.knows", 21),
        ("planner.push_cost", 24),
    }
    got = {(p.path, p.line) for p in err.problems}
    assert expected <= got, str(err)
    # box_2 failed structurally: it is left out of the geometric checks (no overlap reported
    # for it), while box_1's overlap and the start collision with box_1 still are.
    assert len([p for p in err.problems if "overlaps" in p.message]) == 1
    assert len(err.problems) == len(expected) + 1  # the start also collides with the wall
    assert f"{len(err.problems)} problems found" in str(err)
    lines = [p.line for p in err.problems]
    assert lines == sorted(lines)


def test_scenario_from_dict_reports_paths_without_lines() -> None:
    d = {
        "format": "snamo/1",
        "name": "d",
        "resolution": 0.1,
        "world": {"walls": [], "obstacles": [{"id": "a", "class": "box", "polygon": [[0, 0]]}]},
        "robot": {"radius": 0.5, "start": [5, 5, 0], "goals": [[6, 6, 0]], "colour": "red"},
    }
    with pytest.raises(ScenarioError) as ei:
        scenario_from_dict(d, source="import.svg")
    err = ei.value
    assert err.source == "import.svg"
    assert {p.path for p in err.problems} == {"world.obstacles[0].polygon", "robot.colour"}
    assert all(p.line is None for p in err.problems)
    assert str(err).startswith("import.svg: 2 problems found")


def test_robot_key_missing_or_empty(tmp_path: Path) -> None:
    err = one(tmp_path, dict.fromkeys(range(13, 22)))
    problem(err, "robot", None, "missing required key 'robot'", "or 'robots', a list of robots")
    err = one(tmp_path, {n: None for n in range(14, 22)})
    problem(err, "robot", 13, "wrong type: expected a mapping, got nothing (null)")
