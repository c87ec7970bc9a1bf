"""Several robots in a ``snamo/1`` file: ``robots:``, per-robot planner settings,
``coordination:``; their errors (field path, line, reason) and the round trip."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from snamo.cli.main import app
from snamo.errors import Problem, ScenarioError
from snamo.geometry import Pose
from snamo.importers import load_scenario
from snamo.scenario.limits import MAX_ROBOTS
from snamo.scenario.load import scenario_from_dict
from snamo.scenario.model import CoordinationSettings, PlannerSettings, Scenario
from snamo.scenario.write import save_scenario, scenario_to_dict, scenario_to_yaml

# A valid two-robot file; tests replace numbered lines (1-based) to break it.
BASE = """\
format: snamo/1
name: multi
resolution: 0.1
world:
  walls:
    - {id: south, polygon: [[0, 0], [10, 0], [10, 0.2], [0, 0.2]]}
    - {id: north, polygon: [[0, 9.8], [10, 9.8], [10, 10], [0, 10]]}
  obstacles:
    - {id: box_1, class: box, polygon: [[4, 4], [5, 4], [5, 5], [4, 5]]}
robots:
  - id: alpha
    radius: 0.3
    start: [1, 1, 0]
    goals: [[8, 8, 90]]
    movable_classes: [box]
  - id: beta
    radius: 0.4
    start: [2, 1, 180]
    goals: [[8, 2, 0], [1, 8, 0]]
    sensors:
      semantic: {min_range: 0.5, max_range: 2.0, fov_deg: 100}
    knows: everything
    planner: {algorithm: namo, push_cost: 3}
planner:
  algorithm: snamo
  push_cost: 2.0
coordination:
  horizon: 20
  wait_min: 1
  wait_max: 5
  evade_by: social
"""

ONE_ROBOT = """\
format: snamo/1
name: one
resolution: 0.1
world:
  walls: []
robot:
  radius: 0.5
  start: [1, 1, 0]
  goals: [[5, 5, 0]]
"""


def make(tmp_path: Path, changes: dict[int, str | None], text: str = BASE) -> Path:
    """``text`` with line ``n`` replaced by ``changes[n]`` (None deletes it)."""
    lines: list[str | None] = list(text.splitlines())
    for n, new in changes.items():
        lines[n - 1] = new
    f = tmp_path / "multi.yaml"
    f.write_text("\n".join(x for x in lines if x is not None) + "\n")
    return f


def fail(path: Path) -> ScenarioError:
    with pytest.raises(ScenarioError) as ei:
        load_scenario(path)
    assert ei.value.source == str(path) and str(path) in str(ei.value)
    return ei.value


def problem(err: ScenarioError, path: str, line: int | None, *fragments: str) -> Problem:
    """The one problem at ``path``; checks its line and the fragments of its message."""
    found = [p for p in err.problems if p.path == path]
    assert len(found) == 1, f"not one problem at {path!r}: {err}"
    p = found[0]
    assert p.line == line, str(p)
    for frag in fragments:
        assert frag in p.message, f"{frag!r} not in {p.message!r}"
    assert path in str(err) and (line is None or f"line {line}," in str(err))
    return p


# --------------------------------------------------------------------------- loading


def test_robots_load_in_file_order_with_their_settings(tmp_path: Path) -> None:
    s = load_scenario(make(tmp_path, {}))
    assert s.multi_robot and [r.id for r in s.robots] == ["alpha", "beta"]
    a, b = s.robots
    assert s.robot is a
    assert (a.radius, b.radius) == (0.3, 0.4)
    assert b.start == Pose(2.0, 1.0, math.pi)
    assert [(g.x, g.y) for g in b.goals] == [(8.0, 2.0), (1.0, 8.0)]
    assert a.movable_classes == {"box"} and b.movable_classes == frozenset()
    assert (a.knows, b.knows) == ("walls", "everything")
    assert (b.semantic.min_range, b.semantic.max_range) == (0.5, 2.0)
    assert b.semantic.fov == pytest.approx(math.radians(100))
    assert a.semantic.max_range == 2.4  # the default
    assert s.coordination == CoordinationSettings(
        horizon=20, wait_min=1, wait_max=5, evade_by="social"
    )


def test_per_robot_planner_settings_reach_planner_of(tmp_path: Path) -> None:
    s = load_scenario(make(tmp_path, {}))
    a, b = s.robots
    assert a.planner is None and s.planner_of(a) == PlannerSettings("snamo", push_cost=2.0)
    assert b.planner == PlannerSettings("namo", push_cost=3.0)
    assert s.planner_of(b) == b.planner
    view = s.for_robot(1)
    assert view.robots == (b,) and view.planner == b.planner and not view.multi_robot
    assert view.world is s.world
    assert s.for_robot(0).planner == s.planner


def test_every_planner_key_per_robot(tmp_path: Path) -> None:
    f = make(
        tmp_path,
        {
            23: "    planner:\n      algorithm: snamo\n      push_step: 0.02\n"
            "      push_cost: 1.5\n      time_budget_s: 2\n      max_moves: 2\n"
            "      social_cost: {weight: 0.5, auto_taboo: 0.9, decay: 0.8}"
        },
    )
    b = load_scenario(f).robots[1]
    assert b.planner is not None
    assert (b.planner.push_step, b.planner.push_cost, b.planner.time_budget_s) == (0.02, 1.5, 2.0)
    assert b.planner.max_moves == 2
    assert b.planner.social_cost.weight == 0.5 and b.planner.social_cost.auto_taboo == 0.9
    assert b.planner.social_cost.layer == (("decay", 0.8),)


def test_a_robot_file_is_one_robot_named_robot_0(tmp_path: Path) -> None:
    f = tmp_path / "one.yaml"
    f.write_text(ONE_ROBOT)
    s = load_scenario(f)
    assert len(s.robots) == 1 and not s.multi_robot
    assert s.robot.id == "robot_0" and s.robot.planner is None
    assert s.coordination == CoordinationSettings()
    assert s.planner_of(s.robot) is s.planner


def test_a_robots_list_of_one(tmp_path: Path) -> None:
    s = load_scenario(make(tmp_path, {n: None for n in range(16, 24)}))
    assert [r.id for r in s.robots] == ["alpha"] and not s.multi_robot


def test_touching_robots_are_allowed(tmp_path: Path) -> None:
    s = load_scenario(make(tmp_path, {18: "    start: [1.7, 1, 180]"}))  # 0.3 + 0.4 apart
    assert s.robots[1].start.x == 1.7


def test_coordination_without_robots_list_and_switches(tmp_path: Path) -> None:
    f = tmp_path / "one.yaml"
    f.write_text(
        ONE_ROBOT + "coordination: {conflicts: false, wait: false, replan: false,\n"
        "  deadlocks: false, evade: false, evade_radius: 2, evade_wait: 0, wait_min: 0}\n"
    )
    c = load_scenario(f).coordination
    assert not (c.conflicts or c.wait or c.replan or c.deadlocks or c.evade)
    assert (c.evade_radius, c.evade_wait, c.wait_min, c.wait_max) == (2.0, 0, 0, 8)
    assert isinstance(c.evade_radius, float)


# --------------------------------------------------------------------------- errors


def test_robot_and_robots_both(tmp_path: Path) -> None:
    f = tmp_path / "both.yaml"
    f.write_text(BASE + "robot:\n  radius: 0.5\n  start: [5, 5, 0]\n  goals: [[6, 6, 0]]\n")
    err = fail(f)
    problem(err, "robots", 10, "either 'robot:'", "not both")


def test_neither_robot_nor_robots(tmp_path: Path) -> None:
    err = fail(make(tmp_path, {n: None for n in range(10, 24)}))
    problem(err, "robot", None, "missing required key 'robot'", "'robots'")


@pytest.mark.parametrize("value", ["[]", ""])
def test_empty_robots_list(tmp_path: Path, value: str) -> None:
    changes: dict[int, str | None] = {n: None for n in range(11, 24)}
    changes[10] = f"robots: {value}".rstrip()
    err = fail(make(tmp_path, changes))
    problem(err, "robots", 10, "at least one robot is needed")


def test_too_many_robots() -> None:
    d = yaml.safe_load(BASE)
    entry = d["robots"][0]
    d["robots"] = [dict(entry, id=f"r{i}") for i in range(MAX_ROBOTS + 1)]
    with pytest.raises(ScenarioError) as ei:
        scenario_from_dict(d)
    assert [p.path for p in ei.value.problems] == ["robots"]
    assert f"at most {MAX_ROBOTS} robots" in ei.value.problems[0].message


def test_duplicate_robot_ids(tmp_path: Path) -> None:
    err = fail(make(tmp_path, {16: "  - id: alpha"}))
    problem(err, "robots[1].id", 16, "duplicate robot id 'alpha'", "robots[0]")


def test_robot_ids_are_not_obstacle_ids(tmp_path: Path) -> None:
    s = load_scenario(make(tmp_path, {16: "  - id: box_1"}))  # robots have their own ids
    assert s.robots[1].id == "box_1"


@pytest.mark.parametrize(
    ("line", "fragment"),
    [
        ("  - id: ''", "must not be empty"),
        ("  - id: 'robot 1'", "letters, digits and underscores"),
        ("  - id: 2nd", "not starting with a digit"),
        ("  - id: a/b", "tf frame"),
        ("  - id: 7", "expected a string"),
    ],
)
def test_bad_robot_id(tmp_path: Path, line: str, fragment: str) -> None:
    err = fail(make(tmp_path, {16: line}))
    problem(err, "robots[1].id", 16, fragment)


def test_missing_robot_id(tmp_path: Path) -> None:
    err = fail(make(tmp_path, {11: "  - radius: 0.3", 12: None}))
    problem(err, "robots[0].id", 11, "missing required key 'id'")


def test_robots_overlapping_at_start(tmp_path: Path) -> None:
    err = fail(make(tmp_path, {18: "    start: [1.5, 1.2, 180]"}))
    p = problem(err, "robots[1].start", 18, "robot 'beta'", "overlaps robot 'alpha' (robots[0]")
    assert "0.539 m apart" in p.message and "touching is allowed" in p.message
    assert len(err.problems) == 1


def test_three_robots_report_each_overlap_once(tmp_path: Path) -> None:
    third = "  - {id: gamma, radius: 0.3, start: [1.5, 1, 0], goals: [[5, 8, 0]]}"
    err = fail(make(tmp_path, {23: "    planner: {algorithm: namo}\n" + third}))
    assert [p.path for p in err.problems] == ["robots[2].start", "robots[2].start"]
    assert "robot 'alpha'" in err.problems[0].message
    assert "robot 'beta'" in err.problems[1].message


def test_each_robot_is_checked_against_walls_obstacles_and_bounds(tmp_path: Path) -> None:
    err = fail(
        make(
            tmp_path,
            {
                13: "    start: [4.5, 4.5, 0]",  # in box_1
                18: "    start: [12, 1, 180]",  # outside the bounds
                19: "    goals: [[8, 0.3, 0], [1, 11, 0]]",  # in the south wall; outside
            },
        )
    )
    problem(err, "robots[0].start", 13, "robot 'alpha' (radius 0.3)", "obstacle 'box_1'")
    problem(err, "robots[1].start", 18, "outside the world bounds [0, 0, 10, 10]")
    problem(err, "robots[1].goals[0]", 19, "robot 'beta' (radius 0.4)", "wall 'south'")
    problem(err, "robots[1].goals[1]", 19, "the goal (1, 11) is outside the world bounds")
    assert len(err.problems) == 4


def test_sensor_ranges_per_robot(tmp_path: Path) -> None:
    err = fail(make(tmp_path, {21: "      semantic: {min_range: 2.5, fov_deg: 100}"}))
    problem(err, "robots[1].sensors.semantic.min_range", 21, "(2.5) must be less than", "(2.4)")


def test_schema_errors_inside_robot_entries(tmp_path: Path) -> None:
    err = fail(
        make(
            tmp_path,
            {
                12: "    radius: -1",
                14: "    gols: [[8, 8, 90]]",
                17: "    radius: '0.4'",
                23: "    planner: {algoritm: namo, push_cost: 0.5}",
            },
        )
    )
    problem(err, "robots[0].radius", 12, "radius must be positive")
    problem(err, "robots[0].gols", 14, "unknown key 'gols'", "did you mean 'goals'?", "id, planner")
    problem(err, "robots[0].goals", 11, "missing required key 'goals'")
    problem(err, "robots[1].radius", 17, "remove the quotes")
    problem(err, "robots[1].planner.algoritm", 23, "did you mean 'algorithm'?")
    problem(err, "robots[1].planner.push_cost", 23, "must be >= 1", "push_cost * L")


def test_planner_limits_are_those_of_the_top_level(tmp_path: Path) -> None:
    err = fail(
        make(tmp_path, {23: "    planner: {max_moves: -1, time_budget_s: 0, push_step: 0.00001}"})
    )
    problem(err, "robots[1].planner.max_moves", 23, "must not be negative")
    problem(err, "robots[1].planner.time_budget_s", 23, "must be positive")
    problem(err, "robots[1].planner.push_step", 23, "must be >= 0.0001")


# BASE's coordination section: horizon on line 28, wait_min 29, wait_max 30, evade_by 31.
@pytest.mark.parametrize(
    ("n", "text", "path", "fragment"),
    [
        (28, "  horizon: 0", "coordination.horizon", "horizon must be >= 1"),
        (28, "  horizon: 2.5", "coordination.horizon", "expected an integer"),
        (28, "  horizon: 2000000", "coordination.horizon", "must be <= 1e+06"),
        (28, "  horizn: 3", "coordination.horizn", "did you mean 'horizon'?"),
        (29, "  wait_min: -1", "coordination.wait_min", "must not be negative"),
        (29, "  wait_min: 6", "coordination.wait_min", "wait_min (6) must not exceed wait_max (5)"),
        (30, "  wait_max: 0", "coordination.wait_min", "wait_min (1) must not exceed wait_max (0)"),
        (31, "  evade_by: sociall", "coordination.evade_by", "did you mean 'social'?"),
        (31, "  evade_by: 3", "coordination.evade_by", "expected one of: distance, social"),
        (31, "  evade_radius: 0", "coordination.evade_radius", "evade_radius must be positive"),
        (31, "  evade_wait: -2", "coordination.evade_wait", "must not be negative"),
        (31, "  conflicts: 1", "coordination.conflicts", "expected true or false"),
    ],
)
def test_coordination_errors(tmp_path: Path, n: int, text: str, path: str, fragment: str) -> None:
    err = fail(make(tmp_path, {n: text}))
    problem(err, path, 29 if path == "coordination.wait_min" else n, fragment)
    assert len(err.problems) == 1


def test_wait_min_against_the_default_wait_max(tmp_path: Path) -> None:
    err = fail(make(tmp_path, {29: "  wait_min: 9", 30: None}))
    problem(err, "coordination.wait_min", 29, "wait_min (9) must not exceed wait_max (8)")


def test_every_problem_at_once(tmp_path: Path) -> None:
    err = fail(
        make(
            tmp_path,
            {
                16: "  - id: alpha",
                18: "    start: [1.2, 1, 0]",
                21: "      semantic: {max_range: 0}",
            },
        )
    )
    assert {p.path for p in err.problems} == {
        "robots[1].id",
        "robots[1].start",
        "robots[1].sensors.semantic.max_range",
    }


# --------------------------------------------------------------------------- writing


def test_round_trip_of_a_multi_robot_file(tmp_path: Path) -> None:
    s = load_scenario(make(tmp_path, {}))
    out = tmp_path / "out.yaml"
    save_scenario(s, out)
    d = yaml.safe_load(out.read_text())
    assert "robot" not in d and [r["id"] for r in d["robots"]] == ["alpha", "beta"]
    assert "planner" not in d["robots"][0]
    assert d["robots"][1]["planner"] == {
        "algorithm": "namo",
        "push_cost": 3.0,
        "time_budget_s": 10.0,
    }
    assert d["coordination"]["horizon"] == 20 and d["coordination"]["evade_by"] == "social"
    back = load_scenario(out)
    assert scenario_to_dict(back) == scenario_to_dict(s)
    assert back.robots == s.robots  # ids, poses, sensors, planners: exact
    assert back.coordination == s.coordination and back.planner == s.planner


def _one(s: Scenario, **changes: object) -> Scenario:
    return replace(s, robots=(replace(s.robot, **changes),))  # type: ignore[arg-type]


def test_what_is_written_for_one_robot(tmp_path: Path) -> None:
    f = tmp_path / "one.yaml"
    f.write_text(ONE_ROBOT)
    s = load_scenario(f)
    d = scenario_to_dict(s)
    assert "robot" in d and "robots" not in d and "coordination" not in d
    for variant in (_one(s, id="solo"), _one(s, planner=PlannerSettings("namo"))):
        d = scenario_to_dict(variant)
        assert "robot" not in d and len(d["robots"]) == 1
        back = scenario_from_dict(yaml.safe_load(scenario_to_yaml(variant)))
        assert back.robots == variant.robots
    c = replace(s, coordination=CoordinationSettings(wait=False, evade_radius=1.5))
    d = scenario_to_dict(c)
    assert "robot" in d and d["coordination"]["wait"] is False
    assert scenario_from_dict(yaml.safe_load(scenario_to_yaml(c))).coordination == c.coordination


def test_show_and_validate_summarise_every_robot(tmp_path: Path) -> None:
    runner = CliRunner()
    f = make(tmp_path, {})
    r = runner.invoke(app, ["validate", str(f)])
    assert r.exit_code == 0, r.output
    out = " ".join(r.stdout.split())
    for frag in (
        "robots 2, in priority order: alpha, beta",
        "robot alpha radius 0.3 m, start (1.000, 1.000, 0.0°)",
        "alpha goals 1: (8.000, 8.000, 90.0°)",
        "beta sensors geometric 0–2.4 m, 180°; semantic 0.5–2 m, 100°",
        "beta goals 2:",
        "beta planner namo, push_step 0.1 m (resolution), push_cost 3",
        "planner (default) snamo",
        "coordination horizon 20 steps, wait 1–5 steps, evade by social",
        "white-listed movable alpha 1 / beta 0, push-only 0, physically unmovable 0",
    ):
        assert frag in out, (frag, out)
    png = tmp_path / "w.png"
    r = runner.invoke(app, ["show", str(f), "-o", str(png), "--dpi", "30", "--size", "5"])
    assert r.exit_code == 0, r.output
    lines = r.stdout.splitlines()
    assert lines[0] == str(png) and lines[1] == "2 robots, in priority order:"
    assert lines[2].strip().startswith("alpha: radius 0.3 m, start (1.000, 1.000, 0.0°), 1 goal")
    assert lines[3].strip().endswith("2 goals, planner namo (its own)")


def test_validate_reports_a_bad_multi_robot_file(tmp_path: Path) -> None:
    r = CliRunner().invoke(app, ["validate", str(make(tmp_path, {16: "  - id: alpha"}))])
    assert r.exit_code == 2 and r.stdout == "" and "Traceback" not in r.output
    assert "line 16, robots[1].id: duplicate robot id 'alpha'" in " ".join(r.stderr.split())


# --------------------------------------------------------------------------- property


def _discs(n: int) -> st.SearchStrategy[list[tuple[float, float, float]]]:
    c = st.floats(0.5, 4.5).map(lambda v: round(v, 2))
    r = st.sampled_from([0.2, 0.3, 0.5])
    return st.lists(st.tuples(c, c, r), min_size=n, max_size=n)


@settings(max_examples=40, deadline=None)
@given(st.integers(2, 5).flatmap(_discs))
def test_robots_load_exactly_when_no_two_overlap(discs: list[tuple[float, float, float]]) -> None:
    d = {
        "format": "snamo/1",
        "name": "p",
        "resolution": 0.1,
        "world": {"bounds": [0, 0, 5, 5], "walls": []},
        "robots": [
            {"id": f"r{i}", "radius": r, "start": [x, y, 0], "goals": [[x, y, 0]]}
            for i, (x, y, r) in enumerate(discs)
        ],
    }
    overlapping = {
        j
        for j, (xj, yj, rj) in enumerate(discs)
        for (xi, yi, ri) in discs[:j]
        if math.hypot(xi - xj, yi - yj) < ri + rj - 1e-3
    }
    try:
        s = scenario_from_dict(d)
    except ScenarioError as e:
        assert {p.path for p in e.problems} == {f"robots[{j}].start" for j in overlapping}
        assert overlapping
    else:
        assert not overlapping
        assert scenario_from_dict(scenario_to_dict(s)).robots == s.robots
