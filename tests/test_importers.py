"""Importers: namosim SVG scenarios, the 2019 simulator worlds, ``snamo convert``.

Fixtures in tests/data/ are copies of the authors' files (MIT licence; Copyright (c)
2019 Benoit Renault, (c) 2025 David Brown, from Chroma-CITI/namosim).
"""

from __future__ import annotations

import itertools
import math
import shutil
from pathlib import Path

import numpy as np
import pytest
import typer
from shapely.geometry import LineString, Point, Polygon
from typer.testing import CliRunner

from snamo.cli import convert_cmd
from snamo.errors import ScenarioError
from snamo.importers import import_file, load_any, load_scenario
from snamo.importers.svg import (
    FLATTEN_TOL_M,
    SvgError,
    apply,
    cubic_points,
    parse_path,
    parse_transform,
)
from snamo.scenario.write import save_scenario, scenario_to_dict

DATA = Path(__file__).resolve().parent / "data"
NAMOSIM = DATA / "namosim"
SIM2019 = DATA / "snamo-sim-2019"
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

# file -> (walls, obstacles, goals, resolution)
NAMOSIM_FILES = {
    "1_robot_2_goals.svg": (2, 1, 2, 0.01),
    "1_robot_2_obstacles.svg": (4, 2, 1, 0.15),
    "minimal_nav_only.svg": (2, 0, 1, 0.05),
    "minimal_stilman_2005.svg": (2, 1, 1, 0.03),
    "obstacle_on_goal.svg": (2, 1, 1, 0.03),
    "robot_starts_in_collision.svg": (4, 0, 1, 0.05),
}


def same(a, b) -> bool:
    return scenario_to_dict(a) == scenario_to_dict(b)


def coords(p: Polygon) -> list[tuple[float, float]]:
    return [(float(x), float(y)) for x, y in list(p.exterior.coords)[:-1]]


# ----------------------------------------------------------------------------- namosim files


@pytest.mark.parametrize("name", [n for n in NAMOSIM_FILES if "collision" not in n])
def test_namosim_files_import_and_validate(name: str) -> None:
    walls, obstacles, goals, res = NAMOSIM_FILES[name]
    s = load_scenario(NAMOSIM / name)  # through the registered importer, no options
    assert s.source == NAMOSIM / name and s.name == Path(name).stem
    assert (len(s.world.walls), len(s.world.obstacles), len(s.robot.goals)) == (
        walls,
        obstacles,
        goals,
    )
    assert s.resolution == res
    assert s.robot.knows == "everything"
    assert s.robot.movable_classes == {"movable"} and s.robot.push_only_classes == frozenset()
    assert all(o.cls == "movable" and o.movable for o in s.world.obstacles.values())
    assert s.world.taboo_zones == ()
    assert s.planner.algorithm == "snamo"
    assert same(s, load_any(NAMOSIM / name))


def test_namosim_geometry_is_flipped_and_in_metres() -> None:
    s = load_scenario(NAMOSIM / "1_robot_2_obstacles.svg")
    walls = {w.id: w for w in s.world.walls}
    # d="M 1530,0 H 0 v 50.2749 h 1530 z" in a 1530 x 1350 cm viewBox
    assert coords(walls["wall_1"].polygon) == [
        (15.3, 13.5),
        (0.0, 13.5),
        (0.0, 12.997251),
        (15.3, 12.997251),
    ]
    assert s.world.bounds == (0.0, 0.0, 15.3, 13.5)
    box = s.world.obstacles["box_1"].polygon  # m 614.65579,576.34399 h -160 v 160 h 160 z
    assert box.bounds == pytest.approx((4.5465579, 13.5 - 7.3634399, 6.1465579, 13.5 - 5.7634399))


def test_namosim_robot_and_goal_from_shapes() -> None:
    # the robot is an arc-drawn circle of r = 30 cm centred at (46.075034, 217.13056) cm
    d = import_file(NAMOSIM / "robot_starts_in_collision.svg", repair_start=True).scenario
    assert d.robot.radius == pytest.approx(0.30, abs=1e-9)
    g = d.robot.goals[0]
    assert (g.x, g.y, g.yaw) == pytest.approx((3.9100002, 5.6 - 4.5138877, 0.0), abs=1e-7)
    # a 16-gon robot (sodipodi star, r1 = 7.375 cm): the circumscribed radius
    s = load_scenario(NAMOSIM / "minimal_nav_only.svg")
    assert s.robot.radius == pytest.approx(0.073751, abs=2e-6)
    assert (s.robot.start.x, s.robot.start.y) == pytest.approx(
        (0.18915, 1.47251 - 0.2050), abs=2e-4
    )


def test_namo_namespaced_type_counts() -> None:
    # 1_robot_2_goals.svg marks its box namo:type="movable" (with a junk x="asdf")
    s = load_scenario(NAMOSIM / "1_robot_2_goals.svg")
    assert list(s.world.obstacles) == ["movable_box"]
    assert [round(g.x, 3) for g in s.robot.goals] == [1.282, 0.241]  # goal_0 then goal_1


def test_robot_starting_in_collision_is_refused_clearly() -> None:
    f = NAMOSIM / "robot_starts_in_collision.svg"
    with pytest.raises(ScenarioError) as info:
        load_scenario(f)
    err = info.value
    assert err.source == str(f)
    [p] = err.problems
    assert p.path == "path#robot_0" and p.line == 197
    assert "collides with wall 'wall_1-3' (path#wall_1-3)" in p.message
    assert "--repair-start" in p.message and "Traceback" not in str(err)


def test_repair_start_moves_to_the_nearest_free_position_and_says_so() -> None:
    f = NAMOSIM / "robot_starts_in_collision.svg"
    r = import_file(f, repair_start=True)
    s = r.scenario
    # wall_1-3 covers x <= 0.30 m; the 0.30 m robot at x = 0.46075 needs x >= 0.60:
    # three 5 cm steps east, y unchanged
    assert (s.robot.start.x, s.robot.start.y) == pytest.approx((0.61075034, 3.4286944))
    [w] = r.warnings
    assert "wall 'wall_1-3'" in w and "0.15 m" in w and "(0.6108, 3.429)" in w
    assert "repair_start" in s.description
    d = min(Point(s.robot.start.xy).distance(x.polygon) for x in s.world.walls)
    assert d >= s.robot.radius
    assert same(s, import_file(f, repair_start=True).scenario)  # deterministic
    # nothing to repair: no warning, nothing moved
    r2 = import_file(NAMOSIM / "minimal_nav_only.svg", repair_start=True)
    assert r2.warnings == [] and same(r2.scenario, load_scenario(NAMOSIM / "minimal_nav_only.svg"))


def test_repair_start_on_a_snamo_file(tmp_path: Path) -> None:
    f = tmp_path / "s.yaml"
    f.write_text(
        "format: snamo/1\nname: s\nresolution: 0.1\nworld:\n  walls:\n"
        "    - {id: w, polygon: [[0, 0], [1, 0], [1, 5], [0, 5]]}\n"
        "  bounds: [0, 0, 5, 5]\n"
        "robot: {radius: 0.4, start: [1.1, 2.0, 0], goals: [[4, 4, 0]]}\n"
    )
    with pytest.raises(ScenarioError, match="repair-start"):
        load_any(f)
    s = load_any(f, repair_start=True)
    assert (s.robot.start.x, s.robot.start.y) == pytest.approx((1.4, 2.0))


PLANNED = [
    "1_robot_2_goals.svg",
    pytest.param(
        "1_robot_2_obstacles.svg",
        marks=pytest.mark.xfail(
            reason="both boxes block the only corridor in series; a single-obstacle plan "
            "(move one, then transit) cannot reach the goal",
            strict=True,
        ),
    ),
    "minimal_nav_only.svg",
    "minimal_stilman_2005.svg",
    "obstacle_on_goal.svg",
    "robot_starts_in_collision.svg",
]


@pytest.mark.parametrize("name", PLANNED)
def test_first_goal_of_each_namosim_file_gets_a_plan(name: str) -> None:
    from snamo.planners import make_planner
    from worlds import knowledge_of

    s = load_any(NAMOSIM / name, repair_start=True)
    plan = make_planner("snamo", s).make_plan(knowledge_of(s), s.robot.start, s.robot.goals[0])
    assert plan.found, plan.reason


# ----------------------------------------------------------------------------- SVG parser


def test_relative_and_absolute_commands_agree() -> None:
    a = parse_path("m 10,10 h 5 v 5 h -5 z")
    b = parse_path("M 10 10 H 15 V 15 H 10 Z")
    assert a == b and a[0].closed
    assert list(a[0].points) == [(10, 10), (15, 10), (15, 15), (10, 15)]
    # implicit lineto after a moveto, relative; compact number syntax
    [s] = parse_path("m 1 1 2 0 0 2")
    assert list(s.points) == [(1, 1), (3, 1), (3, 3)]
    [s] = parse_path("M0-1.5L.5.5l1e1-2")
    assert list(s.points) == [(0, -1.5), (0.5, 0.5), (10.5, -1.5)]
    # after Z a drawing command continues from the subpath's start; two subpaths
    subs = parse_path("M0,0 L4,0 L4,4 Z l 1,1 1,0")
    assert [list(x.points) for x in subs] == [[(0, 0), (4, 0), (4, 4)], [(0, 0), (1, 1), (2, 1)]]


@pytest.mark.parametrize(
    ("d", "why"),
    [
        ("L 1 2", "moveto"),
        ("M 1", "expected a number"),
        ("M0,0 A 1 1 0 2 0 1 1", "arc flag"),
        ("M0,0 Z 3 4", "closepath"),
        ("M0,0 X 3 4", "expected a number"),
    ],
)
def test_bad_path_data_is_refused(d: str, why: str) -> None:
    with pytest.raises(SvgError, match=why):
        parse_path(d)


def test_arcs_are_flattened_within_tolerance() -> None:
    tol = 0.01
    [s] = parse_path("M 10,0 A 10,10 0 0 1 -10,0 A 10,10 0 0 1 10,0 Z", tol)
    pts = list(s.points)
    assert all(abs(math.hypot(x, y) - 10) < 1e-9 for x, y in pts)
    ring = [*pts, pts[0]]
    for (x0, y0), (x1, y1) in itertools.pairwise(ring):
        assert math.hypot((x0 + x1) / 2, (y0 + y1) / 2) >= 10 - tol  # chord sagitta
    assert max(y for _, y in pts) == pytest.approx(10, abs=tol)  # sweep 1 goes via +y first
    assert len(pts) < 200
    # compact flags; sweep decides the side; radii too small are scaled up (F.6.6)
    [a] = parse_path("M0,0a5,5 0 1010,0", 0.01)
    [b] = parse_path("M0,0a5,5 0 1110,0", 0.01)
    assert a.points[-1] == (10, 0) and b.points[-1] == (10, 0)
    assert max(y for _, y in a.points) == pytest.approx(5, abs=0.01)
    assert min(y for _, y in b.points) == pytest.approx(-5, abs=0.01)
    [c] = parse_path("M0,0 A1,1 0 0 1 10,0", 0.01)
    assert max(abs(y) for _, y in c.points) == pytest.approx(5, abs=0.01)
    [z] = parse_path("M0,0 A0,3 0 0 1 10,0")  # a zero radius is a straight line
    assert list(z.points) == [(0, 0), (10, 0)]
    # a rotated ellipse (two arcs between the ends of its major axis): every point is on it
    phi = math.radians(30)
    ex, ey = 4 * math.cos(phi), 4 * math.sin(phi)
    [e] = parse_path(f"M {ex},{ey} A 4,2 30 0 1 {-ex},{-ey} A 4,2 30 0 1 {ex},{ey} Z", 0.001)
    for x, y in e.points:
        u, v = x * math.cos(phi) + y * math.sin(phi), -x * math.sin(phi) + y * math.cos(phi)
        assert (u / 4) ** 2 + (v / 2) ** 2 == pytest.approx(1.0, abs=1e-9)
    assert len(e.points) > 40


def test_curves_are_flattened_within_tolerance() -> None:
    tol = 0.005

    def bez(t: float, p: list[tuple[float, float]]) -> tuple[float, float]:
        u = 1 - t
        w = (u**3, 3 * u * u * t, 3 * u * t * t, t**3)
        return (sum(wi * q[0] for wi, q in zip(w, p, strict=True)),
                sum(wi * q[1] for wi, q in zip(w, p, strict=True)))  # fmt: skip

    ctrl = [(0.0, 0.0), (0.0, 10.0), (10.0, 10.0), (10.0, 0.0)]
    [s] = parse_path("M0,0 C0,10 10,10 10,0", tol)
    line = LineString(s.points)
    assert max(line.distance(Point(bez(k / 500, ctrl))) for k in range(501)) <= tol
    assert all(min(math.dist(p, bez(k / 2000, ctrl)) for k in range(2001)) < 0.02 for p in s.points)
    # S reflects the previous control point; T likewise for Q
    [a] = parse_path("M0,0 C0,10 10,10 10,0 S 20,-10 20,0", tol)
    [b] = parse_path("M0,0 C0,10 10,10 10,0 C 10,-10 20,-10 20,0", tol)
    assert np.allclose(a.points, b.points, atol=1e-12)
    [q] = parse_path("M0,0 Q5,10 10,0 T20,0", tol)
    [r] = parse_path("M0,0 Q5,10 10,0 Q15,-10 20,0", tol)
    assert np.allclose(q.points, r.points, atol=1e-12)
    assert min(y for _, y in q.points) == pytest.approx(-5, abs=tol)  # the T half dips
    # relative curves
    [c] = parse_path("m 1,1 c 0,10 10,10 10,0", tol)
    assert c.points[-1] == (11, 1)
    assert len(cubic_points((0, 0), (0, 0), (0, 0), (0, 0), tol)) == 1


def test_transforms() -> None:
    def at(t: str, p: tuple[float, float]) -> tuple[float, float]:
        return apply(parse_transform(t), [p])[0]

    assert at("translate(10) scale(2)", (1, 1)) == pytest.approx((12, 2))
    assert at("translate(1,2), scale(3)", (1, 1)) == pytest.approx((4, 5))
    assert at("rotate(90)", (1, 0)) == pytest.approx((0, 1))
    assert at("rotate(90 1 1)", (2, 1)) == pytest.approx((1, 2))
    assert at("matrix(1 0 0 1 5 6)", (1, 1)) == pytest.approx((6, 7))
    assert at("scale(2, -1)", (1, 1)) == pytest.approx((2, -1))
    assert at("skewX(45)", (0, 1)) == pytest.approx((1, 1))
    with pytest.raises(SvgError, match="unsupported transform 'perspective"):
        parse_transform("perspective(2)")
    with pytest.raises(SvgError, match="wrong number of arguments"):
        parse_transform("rotate(1 2)")
    with pytest.raises(SvgError, match="cannot read"):
        parse_transform("translate(1")


# ----------------------------------------------------------------------------- SVG files

HEAD = '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 400 300">'
CONFIG = (
    '<namo_config cell_size_cm="5"><agent agent_id="robot"><goal goal_id="g1"/>'
    '<behavior type="stilman_2005_behavior"><parameters push_only="{push}"/></behavior>'
    "</agent></namo_config>"
)
ROBOT = '<circle id="robot" cx="50" cy="250" r="20" {attrs}/>'
GOAL = '<path id="g1" angle="90" d="M 340,40 h 20 v 20 h -20 z"/>'
FRAME = '<path id="frame" type="wall" d="M0,0 H400 V10 H0 Z"/>'


def svg(tmp_path: Path, body: str, config: str | None = None, robot: str = "", push: str = "false",
        head: str = HEAD, name: str = "s.svg") -> Path:  # fmt: skip
    cfg = CONFIG.format(push=push) if config is None else config
    f = tmp_path / name
    f.write_text(f"{head}{cfg}{FRAME}{ROBOT.format(attrs=robot)}{GOAL}{body}</svg>")
    return f


def test_svg_transforms_groups_and_shapes(tmp_path: Path) -> None:
    f = svg(
        tmp_path,
        '<g transform="translate(100,100)"><g transform="scale(2)">'
        '<rect id="box" type="movable" x="0" y="0" width="10" height="20"/></g></g>'
        '<g transform="rotate(90 200 150)">'
        '<path id="bar" type="wall" d="M150,145 h100 v10 h-100 z"/></g>'
        '<circle id="round" type="movable" cx="300" cy="200" r="15"/>',
        robot='angle="-45"',
        push="true",
    )
    s = load_scenario(f)
    assert s.world.obstacles["box"].polygon.bounds == pytest.approx(
        (1.0, 3.0 - 1.4, 1.2, 3.0 - 1.0)
    )
    wall = {w.id: w for w in s.world.walls}["bar"]
    assert wall.polygon.bounds == pytest.approx((1.95, 3.0 - 2.0, 2.05, 3.0 - 1.0))
    rnd = s.world.obstacles["round"].polygon  # a flattened circle, convex, within 1 mm
    assert all(
        0.15 - FLATTEN_TOL_M - 1e-9 <= math.dist((3.0, 1.0), p) <= 0.15 + 1e-9 for p in coords(rnd)
    )
    assert rnd.area == pytest.approx(math.pi * 0.15**2, rel=0.01)
    assert s.robot.radius == pytest.approx(0.2)
    assert math.degrees(s.robot.start.yaw) == pytest.approx(-45)  # angle: world yaw, not negated
    assert math.degrees(s.robot.goals[0].yaw) == pytest.approx(90)
    assert (s.robot.goals[0].x, s.robot.goals[0].y) == pytest.approx((3.5, 2.5))
    assert s.robot.push_only_classes == {"movable"}


@pytest.mark.parametrize(
    ("body", "config", "expect"),
    [
        ("", "", "no <namo_config> element"),
        ("", CONFIG.format(push="false").replace('goal_id="g1"', 'goal_id="g9"'),
         "the goal 'g9' named in <namo_config> is not in the file"),
        ('<g id="layer" transform="perspective(3)">'
         '<path id="w2" type="wall" d="M0,0 h1 v1 z"/></g>',
         None, "unsupported transform 'perspective(3)'"),
        ('<path id="w3" type="wall" d="M0,0 L 5"/>', None, "expected a number"),
        ('<path id="L" type="movable" d="M100,100 h30 v30 h-10 v-20 h-20 z"/>', None,
         "movable obstacles must be convex"),
        ("", CONFIG.format(push="false").replace('cell_size_cm="5"', ""), "cell_size_cm"),
        ("", CONFIG.format(push="false").replace("</agent>", '</agent><agent agent_id="r2"/>'),
         "agent 'r2' has no <goal goal_id=...>"),
    ],
)  # fmt: skip
def test_bad_svg_inputs_give_clear_errors(
    tmp_path: Path, body: str, config: str | None, expect: str
) -> None:
    f = svg(tmp_path, body, config=config)
    with pytest.raises(ScenarioError) as info:
        load_scenario(f)
    msg = str(info.value)
    assert expect in msg and str(f) in msg, msg
    if "perspective" in expect:
        assert info.value.problems[0].path == "path#w2" and "ancestor g#layer" in msg
    if "convex" in expect:
        assert info.value.problems[0].path == "path#L" and "--convexify" in msg


def test_convexify_replaces_a_concave_obstacle_by_its_hull(tmp_path: Path) -> None:
    f = svg(tmp_path, '<path id="L" type="movable" d="M100,100 h30 v30 h-10 v-20 h-20 z"/>')
    r = import_file(f, convexify=True)
    o = r.scenario.world.obstacles["L"].polygon
    assert len(coords(o)) == 5 and o.area == pytest.approx(0.3 * 0.3 - 0.5 * 0.2 * 0.2)
    assert any("convexify" in w and "'L'" in w for w in r.warnings)


def test_svg_overlap_reported_in_svg_terms(tmp_path: Path) -> None:
    f = svg(tmp_path, '<path id="b" type="movable" d="M100,0 h30 v30 h-30 z"/>')
    with pytest.raises(ScenarioError) as info:
        load_scenario(f)
    [p] = info.value.problems
    assert p.path == "path#b" and "overlaps wall 'frame' (path#frame)" in p.message
    assert p.line == 1


def test_svg_without_viewbox_and_malformed_xml(tmp_path: Path) -> None:
    f = svg(tmp_path, "", head='<svg xmlns="http://www.w3.org/2000/svg">')
    with pytest.raises(ScenarioError, match="no viewBox"):
        load_scenario(f)
    g = tmp_path / "broken.svg"
    g.write_text('<svg viewBox="0 0 1 1">\n<path d="M0,0"\n</svg>')
    with pytest.raises(ScenarioError) as info:
        load_scenario(g)
    assert "not a well-formed XML" in str(info.value) and info.value.problems[0].line == 3


# ----------------------------------------------------------------------------- 2019 worlds


def copy_2019(tmp_path: Path, *names: str) -> Path:
    for n in names or ("01", "02", "03", "04"):
        shutil.copy(SIM2019 / f"{n}.yaml", tmp_path)
    return tmp_path


def test_2019_world_with_sidecar_matches_the_hand_converted_example(tmp_path: Path) -> None:
    d = copy_2019(tmp_path, "03")
    (d / "03.goals.yaml").write_text("goals: [[2.0, 0.0, 0], [2.0, 2.0, 0]]\n")
    s = load_scenario(d / "03.yaml")
    assert s.name == "03" and "03.goals.yaml" in s.description
    ex = load_scenario(EXAMPLES / "two_rooms.yaml")
    a, b = scenario_to_dict(s), scenario_to_dict(ex)
    for k in ("name", "description"):
        del a[k], b[k]
    assert a == b
    assert s.planner.push_cost == 1.0 and s.robot.knows == "walls"


def test_2019_world_with_goals_argument(tmp_path: Path) -> None:
    d = copy_2019(tmp_path, "04")
    s = load_any(d / "04.yaml", goals=[(-1.0, -1.0, 180.0)])
    ex = load_scenario(EXAMPLES / "observation.yaml")
    a, b = scenario_to_dict(s), scenario_to_dict(ex)
    # force_pushes_only: True makes every class push-only (the example lists the
    # white-listed one only: the same behaviour, since only it can be moved)
    assert a["robot"].pop("push_only_classes") == ["cardboard_box", "concrete_box"]
    assert b["robot"].pop("push_only_classes") == ["cardboard_box"]
    for k in ("name", "description"):
        del a[k], b[k]
    assert a == b
    assert s.world.obstacles["unmovable_box"].movable is False  # not white-listed
    assert s.robot.semantic.min_range == 0.7 and s.robot.geometric.fov == pytest.approx(math.pi)


@pytest.mark.parametrize(("n", "walls", "boxes", "taboos"), [("01", 8, 2, 2), ("02", 8, 2, 3)])
def test_earlier_2019_variants(tmp_path: Path, n: str, walls: int, boxes: int, taboos: int) -> None:
    d = copy_2019(tmp_path, n)
    (d / f"{n}.yaml.goals.yaml").write_text("goals: [[2.0, 0.0, 0], [2.0, 2.0, 0]]\n")
    s = load_scenario(d / f"{n}.yaml")  # the <name>.goals.yaml spelling
    assert (len(s.world.walls), len(s.world.obstacles), len(s.world.taboo_zones)) == (
        walls,
        boxes,
        taboos,
    )
    assert s.world.bounds == (-6.0, -6.0, 6.0, 6.0)
    assert len(s.robot.goals) == 2


def test_2019_world_without_goals_says_how_to_give_them(tmp_path: Path) -> None:
    d = copy_2019(tmp_path, "03")
    with pytest.raises(ScenarioError) as info:
        load_scenario(d / "03.yaml")
    msg = str(info.value)
    assert "--goal x,y,yaw_deg" in msg and "03.goals.yaml" in msg and "goals:" in msg
    (d / "03.goals.yaml").write_text("goals: [[2.0, 0.0], [1, two, 3]]\n")
    with pytest.raises(ScenarioError) as info:
        load_scenario(d / "03.yaml")
    assert info.value.source == str(d / "03.goals.yaml")
    assert info.value.problems[0].path == "goals[1]" and info.value.problems[0].line == 1


def test_2019_problems_are_reported_in_the_files_terms(tmp_path: Path) -> None:
    text = (SIM2019 / "03.yaml").read_text()
    text = text.replace("radius: 0.5 # [m]", "radius: -0.5 # [m]")
    text = text.replace(  # move second_movable_box into wall_mid_top_right
        "      - [-0.5, 1.5]\n      - [-0.5, 2.5]\n      - [0.5, 2.5]\n      - [0.5, 1.5]",
        "      - [1.5, 0.5]\n      - [1.5, 1.5]\n      - [2.5, 1.5]\n      - [2.5, 0.5]",
    )
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    with pytest.raises(ScenarioError) as info:
        load_any(f, goals=[(2, 0, 0)])
    lines = text.splitlines()
    probs = {p.path: p for p in info.value.problems}
    assert "robot.radius" in probs and "radius" in lines[probs["robot.radius"].line - 1]
    box = probs["objects[9].polygon"]
    assert "polygon" in lines[box.line - 1] and "second_movable_box" in lines[box.line - 3]
    assert "overlaps wall 'wall_mid_top_right' (objects[5])" in box.message
    f.write_text(text.replace("res: 0.1", "ress: 0.1").replace("objects:", "objects: 3\nx:"))
    with pytest.raises(ScenarioError) as info:
        load_any(f, goals=[(2, 0, 0)])
    paths = [p.path for p in info.value.problems]
    assert "discretization_data.res" in paths and "objects" in paths


# ----------------------------------------------------------------------------- round trips, CLI


@pytest.mark.parametrize("name", list(NAMOSIM_FILES))
def test_convert_round_trip_namosim(tmp_path: Path, name: str) -> None:
    s = load_any(NAMOSIM / name, repair_start=True)
    out = tmp_path / "out.yaml"
    save_scenario(s, out)
    assert same(load_scenario(out), s)


def app() -> typer.Typer:
    a = typer.Typer()
    convert_cmd.register(a)

    @a.callback()
    def _root() -> None:
        pass

    return a


runner = CliRunner()


def test_convert_cli(tmp_path: Path) -> None:
    out = tmp_path / "o.yaml"
    r = runner.invoke(app(), ["convert", str(NAMOSIM / "obstacle_on_goal.svg"), "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert "converted" in r.stdout and "namosim-svg" in r.stdout and "obstacle_on_goal" in r.stdout
    assert same(load_scenario(out), load_scenario(NAMOSIM / "obstacle_on_goal.svg"))
    r = runner.invoke(app(), ["convert", str(NAMOSIM / "obstacle_on_goal.svg"), "-o", str(out)])
    assert r.exit_code == 2 and "--force" in r.stderr


def test_convert_cli_repair_and_goals(tmp_path: Path) -> None:
    src = NAMOSIM / "robot_starts_in_collision.svg"
    out = tmp_path / "o.yaml"
    r = runner.invoke(app(), ["convert", str(src), "-o", str(out)])
    assert r.exit_code == 2 and "--repair-start" in r.stderr and "Traceback" not in r.output
    r = runner.invoke(app(), ["convert", str(src), "-o", str(out), "--repair-start"])
    assert r.exit_code == 0, r.output
    assert "warning" in r.stderr and "wall_1-3" in r.stderr
    assert load_scenario(out).robot.start.x == pytest.approx(0.61075034)

    d = copy_2019(tmp_path, "03")
    out2 = tmp_path / "two_rooms.yaml"
    args = ["convert", str(d / "03.yaml"), "-o", str(out2)]
    r = runner.invoke(app(), args)
    assert r.exit_code == 2 and "--goal" in r.stderr
    r = runner.invoke(app(), [*args, "--goal", "2,0,0", "--goal", "2,2"])
    assert r.exit_code == 0, r.output
    s = load_scenario(out2)
    assert [(g.x, g.y, g.yaw) for g in s.robot.goals] == [(2.0, 0.0, 0.0), (2.0, 2.0, 0.0)]
    r = runner.invoke(app(), [*args, "--goal", "2;0", "--force"])
    assert r.exit_code == 2 and "expected x,y" in r.stderr
