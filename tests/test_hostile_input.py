"""Hostile scenario files: each failure class the fuzzer found is refused, naming the field.

One test per class (docs/format.md, "Limits"): a :class:`ScenarioError` naming the file,
the field and, where it has one, the line; never another exception.
"""

from __future__ import annotations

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
