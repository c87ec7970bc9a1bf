"""namosim's YAML scenario form (snamo.importers.namosim_yaml): a ROS map, an SVG of the
movables, goals and robots in map cells, agents with behaviours. The files are made here
in namosim's layout (tests/scenarios/citi_ing of Chroma-CITI/namosim: its SVG path data
and agent, on a map of our own of the same size and resolution); the coordinates are
checked against namosim's conversion worked by hand."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

from snamo.cli.main import app
from snamo.errors import ScenarioError
from snamo.importers import detect_format, import_file, load_scenario
from snamo.importers import namosim_yaml as ny

RES = 0.05
W, H = 215, 242  # citi_ing.svg's viewBox, in map cells

# citi_ing.svg's two movables and its goal (path data as in the authors' file)
BOX_0 = "m 124.34237,120.20633 5.02352,0.97648 -0.97648,5.02352 -5.02352,-0.97648 z"
BOX_1 = "m 121.80991,162.38537 6.87139,1.33567 -1.33567,6.87139 -6.87139,-1.33567 z"
GOAL = "m 151.2598,148.98772 -3,2 -3,-2 0,-4 3,-2 3,2 z"  # a hexagon about (148.26, 147)


def write_map(d: Path) -> None:
    """A 215 x 242 cell map (0.05 m) with a wall all round, 1 m thick, origin 0."""
    img = np.full((H, W), 254, dtype=np.uint8)
    img[:20, :] = img[-20:, :] = img[:, :20] = img[:, -20:] = 0
    Image.fromarray(img).save(d / "citi_ing.png")
    (d / "citi_ing.yaml").write_text(
        "image: citi_ing.png\nmode: trinary\nresolution: 0.05\norigin: [0, 0, 0]\n"
        "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n"
    )


def write_svg(d: Path, robots: str = "") -> None:
    (d / "citi_ing.svg").write_text(
        f"""<?xml version="1.0" encoding="UTF-8"?>
<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{W}" height="{H}"
     viewBox="0 0 {W} {H}">
  <g id="map_layer"><image width="{W}" height="{H}" x="0" y="0"/></g>
  <g id="movables_layer">
    <path id="box_0" d="{BOX_0}"/>
    <path id="box_0-6" d="{BOX_1}"/>
  </g>
  <g id="goals_layer">
    <path id="goal_0" d="{GOAL}" agent_id="robot_0"/>
  </g>
  <g id="robots_layer">{robots}</g>
</svg>
"""
    )


NAMO = """map_yaml: citi_ing.yaml
svg_file: citi_ing.svg
agents:
  - id: robot_0
    initial_pose: [6.6, 9.5, 0]
    radius: 0.2
    behavior:
      type: {behavior}
"""


@pytest.fixture()
def scen(tmp_path: Path) -> Path:
    write_map(tmp_path)
    write_svg(tmp_path)
    (tmp_path / "namo.yaml").write_text(NAMO.format(behavior="navigation_only_behavior"))
    return tmp_path / "namo.yaml"


def test_reads_the_form_in_namosims_coordinates(scen: Path) -> None:
    assert detect_format(scen) == "namosim-yaml"
    s = load_scenario(scen)
    assert s.resolution == RES
    assert s.world.bounds == pytest.approx((0.0, 0.0, W * RES, H * RES))
    assert s.world.walls  # from the map's occupied cells
    # namosim: x = x_svg * res, y = y_max - y_svg * res
    box = s.world.obstacles["box_0"]
    x0, y0 = 124.34237 * RES, H * RES - 120.20633 * RES
    assert tuple(box.polygon.exterior.coords[0]) == pytest.approx((x0, y0), abs=1e-9)
    assert box.cls == "movable" and box.movable and len(s.world.obstacles) == 2
    assert s.robot.start.x == 6.6 and s.robot.start.y == 9.5 and s.robot.start.yaw == 0.0
    assert s.robot.radius == 0.2 and s.robot.knows == "everything"
    (g,) = s.robot.goals
    assert (g.x, g.y) == pytest.approx((148.2598 * RES, H * RES - 147.0 * RES), abs=1e-3)
    assert s.planner.algorithm == "navigation"
    assert s.robot.movable_classes == frozenset({"movable"})


def test_it_runs_and_converts(scen: Path, tmp_path: Path) -> None:
    runner = CliRunner()
    res = runner.invoke(app, ["run", "-q", str(scen), "-o", str(tmp_path / "o")])
    assert res.exit_code == 0, res.output
    # the run folder replays without the namosim files (scenario.yaml: walls as polygons)
    res = runner.invoke(app, ["view", str(tmp_path / "o"), "-o", str(tmp_path / "v.html")])
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["convert", str(scen), "-o", str(tmp_path / "c.yaml")])
    assert res.exit_code == 0, res.output
    back = load_scenario(tmp_path / "c.yaml")
    assert set(back.world.obstacles) == {"box_0", "box_0-6"}


def test_push_only_and_the_robots_layer(tmp_path: Path) -> None:
    write_map(tmp_path)
    robot = '<path id="r" agent_id="robot_0" d="m 40,40 8,0 0,8 -8,0 z"/>'
    write_svg(tmp_path, robot)
    (tmp_path / "namo.yaml").write_text(
        "map_yaml: citi_ing.yaml\nsvg_file: citi_ing.svg\nagents:\n  - id: robot_0\n"
        "    radius: 0.2\n    behavior:\n      type: wu_levihn_2014_behavior\n"
        "      parameters:\n        push_only: true\n"
        "        social_placement_choice_activated: true\n"
    )
    s = load_scenario(tmp_path / "namo.yaml")
    assert (s.robot.start.x, s.robot.start.y) == pytest.approx((44 * RES, H * RES - 44 * RES))
    assert s.robot.push_only_classes == frozenset({"movable"})
    assert s.planner.algorithm == "snamo"


def test_stilman_maps_through_the_planners_a_file_can_name(
    scen: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    scen.write_text(NAMO.format(behavior="stilman_2005_behavior"))
    if "stilman" not in ny.format_planners():
        with pytest.raises(ScenarioError) as e:
            load_scenario(scen)
        msg = str(e.value)
        assert "stilman_2005_behavior" in msg and "'stilman'" in msg and "line 8" in msg
        # once the planner exists, the same file maps to it
        monkeypatch.setattr(ny, "format_planners", lambda: ("navigation", "namo", "snamo",
                                                            "stilman"))  # fmt: skip
    conv = ny.convert(scen)
    assert conv.data["planner"]["algorithm"] == "stilman"


@pytest.mark.parametrize(
    ("behavior", "words"),
    [
        ("teleop_behavior", "keyboard"),
        ("nonsense_behavior", "unknown behaviour 'nonsense_behavior'"),
    ],
)
def test_behaviours_that_cannot_be_mapped_are_clear_errors(
    scen: Path, behavior: str, words: str
) -> None:
    scen.write_text(NAMO.format(behavior=behavior))
    with pytest.raises(ScenarioError) as e:
        load_scenario(scen)
    msg = str(e.value)
    assert behavior in msg and words in msg and "agents[0].behavior.type" in msg
    res = CliRunner().invoke(app, ["validate", str(scen)])
    assert res.exit_code == 2 and behavior in res.output and "Traceback" not in res.output


@pytest.mark.parametrize(
    ("behavior", "planner", "how"),
    [("rrt", "navigation", "RRT"), ("stilman_rrt", "stilman", "RRT"),
     ("stilman_rrt_star_behavior", "stilman", "RRT*")],
)  # fmt: skip
def test_sampling_behaviours_map_to_grid_planners_with_a_warning(
    scen: Path, behavior: str, planner: str, how: str
) -> None:
    """The same mapping and warning as the SVG importer (importers/namosim_behaviours.py)."""
    scen.write_text(NAMO.format(behavior=behavior))
    conv = ny.convert(scen)
    assert conv.data["planner"]["algorithm"] == planner
    assert conv.warnings == [
        f"agent 'robot_0': namosim's {behavior!r} searches its paths by sampling ({how}); "
        f"snamo's {planner} planner searches a grid"
    ]


def test_both_namosim_importers_share_one_behaviour_mapping() -> None:
    from snamo.importers import namosim_agents, namosim_behaviours

    assert ny.BEHAVIOURS is namosim_behaviours.BEHAVIOURS is namosim_agents.BEHAVIOURS
    assert ny.BEHAVIOURS["stilman_2005_behavior"] == "stilman"


def test_bad_files_name_the_field(scen: Path) -> None:
    d = scen.parent
    scen.write_text("map_yaml: missing.yaml\nagents: []\n")
    with pytest.raises(ScenarioError, match=r"map_yaml.*missing\.yaml"):
        load_scenario(scen)
    scen.write_text("map_yaml: citi_ing.yaml\nagents: []\n")
    with pytest.raises(ScenarioError, match="agents"):
        load_scenario(scen)
    scen.write_text(
        "map_yaml: citi_ing.yaml\nagents:\n  - id: a\n    radius: -1\n"
        "    behavior: navigation_only_behavior\n"
    )
    with pytest.raises(ScenarioError) as e:
        load_scenario(scen)
    msg = str(e.value)
    assert "radius" in msg and "initial_pose" in msg  # both problems, in one message
    scen.write_text(NAMO.format(behavior="navigation_only_behavior").replace(
        "svg_file: citi_ing.svg", "svg_file: nope.svg"))  # fmt: skip
    with pytest.raises(ScenarioError, match=r"nope\.svg"):
        load_scenario(scen)
    assert d.exists()


def test_several_agents_are_several_robots(tmp_path: Path) -> None:
    write_map(tmp_path)
    write_svg(tmp_path)
    svg = (
        (tmp_path / "citi_ing.svg")
        .read_text()
        .replace(
            '</g>\n  <g id="robots_layer">',
            '<path id="goal_1" agent_id="robot_1" d="m 60,200 4,0 0,4 -4,0 z"/></g>\n'
            '  <g id="robots_layer">',
        )
    )
    (tmp_path / "citi_ing.svg").write_text(svg)
    (tmp_path / "namo.yaml").write_text(
        NAMO.format(behavior="navigation_only_behavior")
        + "  - id: robot_1\n    initial_pose: [2.0, 2.0, 90]\n    radius: 0.2\n"
        "    behavior: {type: wu_levihn_2014_behavior}\n"
    )
    r = import_file(tmp_path / "namo.yaml")
    s = r.scenario
    assert [x.id for x in s.robots] == ["robot_0", "robot_1"]
    assert math.degrees(s.robots[1].start.yaw) == pytest.approx(90.0)
    assert s.planner_of(s.robots[0]).algorithm == "navigation"
    assert s.planner_of(s.robots[1]).algorithm == "namo"
    assert len(s.robots[1].goals) == 1
