"""Hostile scenario files: each failure class the fuzzer found is refused, naming the field.

One test per class (docs/format.md, "Limits"): a :class:`ScenarioError` naming the file,
the field and, where it has one, the line; never another exception.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import pytest

from snamo.errors import ScenarioError
from snamo.importers import load_scenario
from snamo.scenario import limits
from snamo.scenario.load import scenario_from_dict
from snamo.scenario.write import scenario_to_dict

ROOT = Path(__file__).resolve().parents[1]
TWO_ROOMS = (ROOT / "examples" / "two_rooms.yaml").read_text()
SVG_FILE = Path(__file__).resolve().parent / "data" / "namosim" / "1_robot_2_goals.svg"


def refused(tmp_path: Path, text: str, name: str = "bad.yaml") -> ScenarioError:
    f = tmp_path / name
    f.write_text(text)
    with pytest.raises(ScenarioError) as ei:
        load_scenario(f)
    assert ei.value.source == str(f) and str(f) in str(ei.value)
    return ei.value


def edit(old: str, new: str) -> str:
    assert old in TWO_ROOMS
    return TWO_ROOMS.replace(old, new)


# ----------------------------------------------------------------------------- YAML structure

BOMB = "\n".join(
    ["a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    + [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 9)]
)


@pytest.mark.parametrize(
    ("text", "path", "fragment"),
    [
        ("format: snamo/1\nw: " + "[" * 100 + "]" * 100 + "\n", "w" + "[0]" * 31,
         "nested deeper than 32 levels"),
        ("[" * 5000 + "]" * 5000, "", "maximum nesting depth"),  # libyaml's own limit
        (BOMB + "\nformat: snamo/1\n", "a4", "an alias bomb"),
        ("format: snamo/1\nname: &n [*n]\n", "name[0]", "recursive structure"),
        ("format: snamo/1\nworld: &w {<<: *w}\n", "world.<<", "recursive structure"),
        ("format: snamo/1\nname: " + "x" * 20_000 + "\n", "name", "20,000 characters"),
        ("format: snamo/1\nresolution: " + "9" * 5000 + "\n", "resolution", "4300 digits"),
        ("format: snamo/1\nname: 2001-13-45\n", "name", "month must be in 1..12"),
        ("format: snamo/1\nname: !!bool maybe\n", "name", "cannot read the value 'maybe'"),
        ("format: snamo/1\nname: !!python/object:os.system x\n", "", "could not determine"),
    ],
)  # fmt: skip
def test_hostile_yaml_structure(tmp_path: Path, text: str, path: str, fragment: str) -> None:
    [p] = refused(tmp_path, text).problems
    assert p.path == path and fragment in p.message and p.line is not None, p


def test_alias_expansion_is_counted_not_expanded(tmp_path: Path) -> None:
    # 10^9 values once expanded, a few hundred bytes on disk: refused at once
    text = BOMB + "\n" + "b: [" + ", ".join(["*a8"] * 10) + "]\n"
    [p] = refused(tmp_path, text).problems
    assert f"{limits.MAX_YAML_NODES:,} values" in p.message


def test_files_over_the_size_limit_are_refused_unread(tmp_path: Path) -> None:
    big = "# " + "x" * limits.MAX_FILE_BYTES + "\n" + TWO_ROOMS
    [p] = refused(tmp_path, big).problems
    assert "larger than 4 MiB" in p.message
    [p] = refused(tmp_path, "<svg>" + " " * limits.MAX_FILE_BYTES + "</svg>", "big.svg").problems
    assert "larger than 4 MiB" in p.message


# ----------------------------------------------------------------------------- numbers


@pytest.mark.parametrize(
    ("old", "new", "path", "fragment"),
    [
        ("resolution: 0.1", "resolution: 5e-324", "resolution", "at least 0.0001 m"),
        ("resolution: 0.1", "resolution: 1e300", "resolution", "out of range"),
        ("resolution: 0.1", "resolution: 5000", "resolution", "must be <= 1000"),
        ("radius: 0.5", "radius: 1e308", "robot.radius", "out of range"),
        ("radius: 0.5", "radius: 1e400", "robot.radius", "finite number, got .inf"),
        ("radius: 0.5", "radius: " + "9" * 400, "robot.radius", "a number of 400 digits"),
        ("start: [0.0, -2.7, 90.0]", "start: [0.0, .nan, 90.0]", "robot.start[1]", "got .nan"),
        ("start: [0.0, -2.7, 90.0]", "start: [0.0, -2.7, 1e300]", "robot.start[2]",
         "out of range"),
        ("time_budget_s: 10.0", "time_budget_s: 1e300", "planner.time_budget_s",
         "out of range"),
        ("push_cost: 1.0", "push_cost: 1.0\n  push_step: 5e-324", "planner.push_step",
         "push_step must be >= 0.0001"),
    ],
)  # fmt: skip
def test_numbers_out_of_range(tmp_path: Path, old: str, new: str, path: str, fragment: str) -> None:
    err = refused(tmp_path, edit(old, new))
    found = [p for p in err.problems if p.path == path]
    assert found and fragment in found[0].message and found[0].line is not None, str(err)


def test_coordinates_out_of_range_in_a_polygon(tmp_path: Path) -> None:
    text = TWO_ROOMS.replace("[[-2.2, 3.5]", "[[-1e300, 3.5]", 1)
    assert text != TWO_ROOMS
    err = refused(tmp_path, text)
    assert any(p.path.endswith("polygon[0][0]") and "out of range" in p.message
               for p in err.problems), str(err)  # fmt: skip


def test_the_grid_cell_budget_holds_for_the_largest_world(tmp_path: Path) -> None:
    s = load_scenario(ROOT / "examples" / "two_rooms.yaml")
    d = scenario_to_dict(s)
    d["world"]["bounds"] = [-1e6, -1e6, 1e6, 1e6]
    d["resolution"] = limits.MIN_RESOLUTION
    with pytest.raises(ScenarioError) as ei:
        scenario_from_dict(d)
    assert any(p.path == "resolution" and "grid cells" in p.message for p in ei.value.problems)


def test_the_overlap_check_has_a_pair_budget(monkeypatch: pytest.MonkeyPatch) -> None:
    from snamo.scenario import checks

    monkeypatch.setattr(checks, "MAX_OVERLAP_PAIRS", 10)
    box = [[0, 0], [1, 0], [1, 1], [0, 1]]
    d = scenario_to_dict(load_scenario(ROOT / "examples" / "two_rooms.yaml"))
    d["world"]["obstacles"] = [
        {"id": f"b{i}", "class": "box", "polygon": box, "movable": True} for i in range(20)
    ]
    with pytest.raises(ScenarioError) as ei:
        scenario_from_dict(d)
    assert any(p.path == "world.obstacles" and "too many to check" in p.message
               for p in ei.value.problems)  # fmt: skip


# ----------------------------------------------------------------------------- SVG


def svg_with(body: str) -> str:
    text = SVG_FILE.read_text()
    at = text.rfind("</svg>")
    return text[:at] + body + text[at:]


@pytest.mark.parametrize(
    ("body", "path", "fragment"),
    [
        ('<path id="a" type="wall" d="M10,10 A1e300,1e300 0 0 1 20,10 Z"/>', "path#a",
         "arc's radius"),
        ('<g transform="scale(1e200)"><path id="a" type="wall" d="M1,1 h1 v1 z"/></g>',
         "path#a", "beyond the ±1e+06 m"),
        ('<g transform="scale(1e200) scale(1e200)"><path id="a" type="wall" d="M1,1 h1 v1z"/>'
         "</g>", "path#a", "not finite"),
        ('<path id="a" type="wall" d="M1e308,10 h1e308 v1 z"/>', "path#a", "not finite"),
        ("<g>" * 2000 + '<path type="wall" d="M1,1 h1 v1 z"/>' + "</g>" * 2000, "",
         "nested deeper than 256 levels"),
        ("<g/>" * (limits.MAX_SVG_ELEMENTS + 1), "",
         f"more than {limits.MAX_SVG_ELEMENTS:,} elements"),
        ('<path id="a" type="wall" d="M0,0 ' + "C1e9,1e9 -1e9,1e9 0,0 " * 300 + 'z"/>',
         "path#a", "points in all"),
        ('<circle id="a" type="movable" cx="1" cy="1" r="1e300"/>', "circle#a", "arc's radius"),
        ('<rect id="a" type="wall" x="nan" width="1" height="1"/>', "rect#a", "x='nan'"),
    ],
)  # fmt: skip
def test_hostile_svg(tmp_path: Path, body: str, path: str, fragment: str) -> None:
    err = refused(tmp_path, svg_with(body), "bad.svg")
    found = [p for p in err.problems if p.path == path and fragment in p.message]
    assert found and found[0].line is not None, str(err)


def test_unknown_xml_encoding(tmp_path: Path) -> None:
    err = refused(tmp_path, '<?xml version="1.0" encoding="UTF-1e300"?><svg/>', "enc.svg")
    assert "unknown encoding" in err.problems[0].message


def test_xml_entity_expansion_bomb(tmp_path: Path) -> None:
    ents = '<!ENTITY a0 "xxxxxxxxxx">' + "".join(
        f'<!ENTITY a{i} "{f"&a{i - 1};" * 10}">' for i in range(1, 10)
    )
    body = '<svg viewBox="0 0 1 1"><desc>&a9;</desc></svg>'
    text = f'<?xml version="1.0"?><!DOCTYPE svg [{ents}]>{body}'
    err = refused(tmp_path, text, "laughs.svg")
    assert "amplification" in err.problems[0].message


# -------------------------------------------------------------------------- files a scenario names

MAP_SCENARIO = """\
format: snamo/1
name: mapped
resolution: 0.1
world:
  map: {ref}
  walls: []
robot:
  radius: 0.2
  start: [1.0, 1.0, 0.0]
  goals: [[1.5, 1.5, 0.0]]
"""
MAP_YAML = "image: {image}\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n" \
    "occupied_thresh: 0.65\nfree_thresh: 0.196\n"  # fmt: skip


def map_problem(tmp_path: Path, ref: str) -> str:
    """The one problem of a scenario whose world.map is ``ref``: at world.map, its line."""
    f = tmp_path / "s.yaml"
    f.write_text(MAP_SCENARIO.format(ref=ref))
    with pytest.raises(ScenarioError) as ei:
        load_scenario(f)
    [p] = ei.value.problems
    assert ei.value.source == str(f) and p.path == "world.map" and p.line == 5, p
    return p.message


@pytest.mark.parametrize(
    ("image", "data", "fragment"),
    [
        ("p2.pgm", b"P2\n4 4\n255\n" + b"255 x 255 255\n" * 4, "cannot read the image"),
        ("p5.pgm", b"P5\n4 \xff4\n255\n" + bytes(16), "cannot read the image"),
        ("trunc.png", b"\x89PNG\r\n\x1a\n\x00\x00", "cannot read the image"),
        ("empty.pgm", b"", "cannot read the image"),
    ],
)
def test_corrupt_map_images_are_named(
    tmp_path: Path, image: str, data: bytes, fragment: str
) -> None:
    (tmp_path / image).write_bytes(data)
    (tmp_path / "m.yaml").write_text(MAP_YAML.format(image=image))
    msg = map_problem(tmp_path, "m.yaml")
    assert "m.yaml" in msg and "image" in msg and fragment in msg, msg


def unblocked(fn: Callable[[], str]) -> str:
    """``fn()``, failing (not hanging) should it block on a FIFO: a hang guard, not a timing."""
    import threading

    out: list[str] = []
    t = threading.Thread(target=lambda: out.append(fn()), daemon=True)
    t.start()
    t.join(60)
    assert out, "blocked reading a FIFO (or failed: see the thread's exception above)"
    return out[0]


def test_special_files_are_refused_for_every_path_a_scenario_names(tmp_path: Path) -> None:
    import os

    os.mkfifo(tmp_path / "fifo.yaml")  # no writer: reading it would block for ever
    os.mkfifo(tmp_path / "fifo.pgm")
    (tmp_path / "m.yaml").write_text(MAP_YAML.format(image="fifo.pgm"))
    assert "is a FIFO (named pipe), not a regular file" in unblocked(
        lambda: map_problem(tmp_path, "fifo.yaml")
    )
    assert "fifo.pgm is a FIFO (named pipe)" in unblocked(lambda: map_problem(tmp_path, "m.yaml"))
    assert "a character device" in map_problem(tmp_path, "/dev/zero")
    assert "is a folder" in map_problem(tmp_path, str(tmp_path))
    assert "contains a NUL byte" in map_problem(tmp_path, '"m\\0.yaml"')
    # and the scenario file itself, as any importer reads it
    for bad in (tmp_path / "fifo.yaml", Path("/dev/null"), tmp_path):
        with pytest.raises(ScenarioError, match=r"not a regular file|is a folder"):
            load_scenario(bad)
    with pytest.raises(ScenarioError, match="NUL byte"):
        load_scenario(str(tmp_path / "a\0.yaml"))


def test_oversized_map_images_are_refused_before_reading(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(limits, "MAX_MAP_IMAGE_BYTES", 100)
    import snamo.scenario.rosmap as rosmap

    monkeypatch.setattr(rosmap, "MAX_MAP_IMAGE_BYTES", 100)
    (tmp_path / "big.pgm").write_bytes(b"P5\n20 20\n255\n" + bytes(400))
    (tmp_path / "m.yaml").write_text(MAP_YAML.format(image="big.pgm"))
    assert "larger than 100 bytes" in map_problem(tmp_path, "m.yaml")


# ----------------------------------------------------------------------- values that make no sense


@pytest.mark.parametrize(
    ("old", "new", "path", "fragment"),
    [
        ("radius: 0.5", "radius: 1e-300", "robot.radius", "below the grid resolution (0.1 m)"),
        ("radius: 0.5", "radius: 0.09", "robot.radius", "below the grid resolution"),
        ("[[-0.5, 1.5], [-0.5, 2.5], [0.5, 2.5], [0.5, 1.5]]",
         "[[20.5, 1.5], [20.5, 2.5], [21.5, 2.5], [21.5, 1.5]]", "world.obstacles[1].polygon",
         "entirely outside the world bounds"),
        ("[[-0.5, 1.5], [-0.5, 2.5], [0.5, 2.5], [0.5, 1.5]]",
         "[[2.5, 1.5], [2.5, 2.5], [3.5, 2.5], [3.5, 1.5]]", "world.obstacles[1].polygon",
         "partly outside the world bounds"),
        ("goals: [[2.0, 0.0, 0.0]", "goals: [[2.0, 40.0, 0.0]", "robot.goals[0]",
         "outside the world bounds"),
        ("id: movable_box", "id: " + "b" * 201, "world.obstacles[0].id",
         "an id of 201 characters is longer than the limit of 200"),
    ],
)  # fmt: skip
def test_values_that_make_no_sense(
    tmp_path: Path, old: str, new: str, path: str, fragment: str
) -> None:
    err = refused(tmp_path, edit(old, new))
    found = [p for p in err.problems if p.path == path and fragment in p.message]
    assert found and found[0].line is not None, str(err)


def test_an_id_of_200_characters_is_accepted(tmp_path: Path) -> None:
    f = tmp_path / "ok.yaml"
    f.write_text(edit("id: movable_box", "id: " + "b" * 200))
    assert "b" * 200 in load_scenario(f).world.obstacles


def test_robot_ids_are_limited_too() -> None:
    d = scenario_to_dict(load_scenario(ROOT / "examples" / "two_rooms.yaml"))
    robot = d.pop("robot")
    d["robots"] = [{**robot, "id": "r" * 300}]
    with pytest.raises(ScenarioError) as ei:
        scenario_from_dict(d)
    [p] = ei.value.problems
    assert p.path == "robots[0].id" and "300 characters" in p.message


@pytest.mark.parametrize("attr", ["id", "agent_id", "goal_id"])
def test_long_svg_ids_are_refused(tmp_path: Path, attr: str) -> None:
    text = SVG_FILE.read_text()
    old = {"id": 'id="', "agent_id": 'agent_id="', "goal_id": 'goal_id="'}[attr]
    assert old in text
    err = refused(tmp_path, text.replace(old, old + "x" * 200_000, 1), "long.svg")
    [p] = err.problems
    assert f"the {attr} of a <" in p.message and "200,0" in p.message and p.line is not None


# ------------------------------------------------------------------------- refused before the work


def test_huge_lists_are_refused_before_composing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from snamo.scenario.yamlpos import SnamoYamlLoader

    composed = [0]
    compose = SnamoYamlLoader.compose_node

    def counting(self, parent, index):  # type: ignore[no-untyped-def]
        composed[0] += 1
        return compose(self, parent, index)

    monkeypatch.setattr(SnamoYamlLoader, "compose_node", counting)
    items = ", ".join(["box"] * 200_000)
    err = refused(tmp_path, edit("movable_classes: [box]", f"movable_classes: [{items}]"))
    [p] = err.problems
    assert p.path == f"robot.movable_classes[{limits.MAX_YAML_NODES - 267}]" or (
        p.path.startswith("robot.movable_classes[")
    ), p
    assert "more than 100,000 values" in p.message and p.line is not None
    assert composed[0] == 0  # refused from libyaml's events, no node composed


def test_thousands_of_overlapping_obstacles_are_refused_with_a_bounded_report(
    tmp_path: Path,
) -> None:
    tri = (
        "    - {{id: t{i}, class: box, polygon: [[0, 0], [0.3, {dy}], [0.1, 0.3]], movable: true}}"
    )
    rows = "\n".join(tri.format(i=i, dy=0.01 * (i % 10)) for i in range(3000))
    err = refused(tmp_path, edit("  obstacles:\n", "  obstacles:\n" + rows + "\n"))
    overlaps = [p for p in err.problems if "overlaps" in p.message]
    assert len(overlaps) == limits.MAX_OVERLAP_PROBLEMS
    assert overlaps[0].path == "world.obstacles[1].polygon"  # the first pairs, in order
    assert any("only the first are listed" in p.message for p in err.problems)


def test_the_overlap_pair_budget_counts_touching_pairs(monkeypatch: pytest.MonkeyPatch) -> None:
    from snamo.scenario import checks

    monkeypatch.setattr(checks, "MAX_OVERLAP_PAIRS", 50)
    d = scenario_to_dict(load_scenario(ROOT / "examples" / "two_rooms.yaml"))
    # a fan of 40 thin triangles around one point: they all touch, none overlaps
    fan = []
    for i in range(40):
        a, b = 2 * math.pi * i / 40, 2 * math.pi * (i + 1) / 40
        pts = [[1.5, -2.7], [1.5 + 0.4 * math.cos(a), -2.7 + 0.4 * math.sin(a)],
               [1.5 + 0.4 * math.cos(b), -2.7 + 0.4 * math.sin(b)]]  # fmt: skip
        fan.append({"id": f"f{i}", "class": "box", "polygon": pts, "movable": True})
    d["world"]["obstacles"] = fan
    d["robot"]["start"] = [-1.0, -2.7, 0.0]
    with pytest.raises(ScenarioError) as ei:
        scenario_from_dict(d)
    [p] = [p for p in ei.value.problems if p.path == "world.obstacles"]
    assert "more than 50 pairs" in p.message
    monkeypatch.setattr(checks, "MAX_OVERLAP_PAIRS", 10_000)
    assert len(scenario_from_dict(d).world.obstacles) == 40  # touching is allowed


# ----------------------------------------------------------------------------------- kernel inputs


def test_kernel_inputs_are_checked_where_python_hands_them_over() -> None:
    import numpy as np

    from snamo.grid.guards import polygon_mask

    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    # a radius of 1e297 (a robot of radius 1e-300 inflates by res²/4r) once wrote out of
    # bounds: clamped to the window's reach it gives the same (full) mask
    for r in (2.5e297, 1e19, 100.0):
        assert polygon_mask(square, -3.0, -3.0, 0.1, 0, 0, 60, 60, r).all()
    bad = [
        (square * np.nan, -3.0, -3.0, 0.1, 0, 0, 6, 6, 0.5),
        (square, -3.0, -3.0, 0.0, 0, 0, 6, 6, 0.5),
        (square, -3.0, -3.0, 0.1, 0, 0, -1, 6, 0.5),
        (square, -3.0, -3.0, 0.1, -2, 0, 6, 6, 0.5),
        (square, -3.0, -3.0, 0.1, 0, 0, 6, 6, math.nan),
        (square * 1e30, -3.0, -3.0, 1e-6, 0, 0, 6, 6, 0.5),
        (square[:, :1], -3.0, -3.0, 0.1, 0, 0, 6, 6, 0.5),
    ]
    for args in bad:
        with pytest.raises(ValueError):
            polygon_mask(*args)


def test_the_occupancy_grid_refuses_a_non_finite_inflation() -> None:
    from snamo.grid.frame import GridFrame
    from snamo.grid.occupancy import OccupancyGrid

    frame = GridFrame.from_bounds((0.0, 0.0, 1.0, 1.0), 0.1)
    for bad in (math.inf, math.nan, -1.0):
        with pytest.raises(ValueError, match="inflation"):
            OccupancyGrid(frame, bad)


# ----------------------------------------------------------------------------- output folders


def test_run_refuses_an_empty_out_and_a_folder_being_written(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from snamo.cli.main import app
    from snamo.locks import FolderLock

    runner = CliRunner()
    r = runner.invoke(app, ["run", "-q", "--out", ""])
    assert r.exit_code == 2 and "must not be empty" in r.stderr, r.output
    out = tmp_path / "out"
    out.mkdir()
    with FolderLock(out, "held by the test"):  # as another snamo process would
        for args in (["run", "-q", "-o", str(out)], ["compare", "-q", "-o", str(out)]):
            r = runner.invoke(app, args)
            assert r.exit_code == 2, r.output
            assert "another snamo command is writing its results here" in r.stderr
        assert not (out / "report.json").exists() and not (out / "compare.json").exists()
    r = runner.invoke(app, ["run", "-q", "--no-trace", "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in out.iterdir()) == ["report.json"]  # the lock is gone


def test_a_lock_taken_over_after_its_file_was_removed_is_still_exclusive(tmp_path: Path) -> None:
    from snamo.locks import FolderBusy, FolderLock

    with FolderLock(tmp_path, "busy"), pytest.raises(FolderBusy, match="busy"):
        FolderLock(tmp_path, "busy").__enter__()
    assert not list(tmp_path.iterdir())
    with FolderLock(tmp_path, "busy"), pytest.raises(FolderBusy):
        FolderLock(tmp_path, "busy").__enter__()


def test_huge_jobs_are_estimated_and_refused_above_a_limit_the_user_can_raise(
    tmp_path: Path,
) -> None:
    from typer.testing import CliRunner

    from snamo.cli.job_size import check_job_size, parse_count
    from snamo.cli.main import app

    f = tmp_path / "fine.yaml"
    f.write_text(edit("resolution: 0.1", "resolution: 0.0013"))
    r = CliRunner().invoke(app, ["run", str(f), "-o", str(tmp_path / "o")])
    assert r.exit_code == 2, r.output
    err = " ".join(r.stderr.split())
    assert str(f) in err and "23.6 M cells: about 2." in err and " GB and " in err, err
    assert "--max-cells 24M" in err and "resolution: 0.004" in err, err
    g = tmp_path / "goals.yaml"
    goals = ", ".join(["[2.0, 0.0, 0.0]"] * 10_000)
    g.write_text(edit("goals: [[2.0, 0.0, 0.0], [2.0, 2.0, 0.0]]", f"goals: [{goals}]"))
    r = CliRunner().invoke(app, ["run", str(g), "-o", str(tmp_path / "o")])
    assert r.exit_code == 2, r.output
    err = " ".join(r.stderr.split())
    assert "10,000 goals" in err and "--max-goals 10000" in err, err
    # under the limits: the estimate of a long job is a line said before the run
    s = load_scenario(ROOT / "examples" / "two_rooms.yaml")
    size, line = check_job_size(s, 4_000_000, 1_000)
    assert size.cells == 54 * 74 and line is None
    fine = scenario_from_dict(
        {**scenario_to_dict(s), "resolution": 0.004}, source=str(tmp_path / "mid.yaml")
    )
    size, line = check_job_size(fine, 4_000_000, 1_000)
    assert line is not None and line.startswith("a long job: 2.5 M cells: about ")
    assert parse_count("4M") == 4_000_000 and parse_count("250k") == 250_000
    with pytest.raises(ValueError):
        parse_count("lots")
