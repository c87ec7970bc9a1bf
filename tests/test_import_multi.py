"""namosim SVG scenarios with several ``<agent>``s: the authors' files and the refusals.

Fixtures in tests/data/namosim/multi/ are copies of the authors' files (MIT licence,
Chroma-CITI/namosim; see the LICENSE and README.md there).
"""

from __future__ import annotations

from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from snamo.cli import convert_cmd
from snamo.errors import ScenarioError
from snamo.importers import import_file, load_any, load_scenario
from snamo.importers.namosim_svg import convert
from snamo.scenario.write import save_scenario, scenario_to_dict

DATA = Path(__file__).resolve().parent / "data" / "namosim"
MULTI = DATA / "multi"

# file -> (robots, resolution, walls, movable obstacles, coordination.horizon), from the files
FILES = {
    "multi_robot.svg": (2, 0.05, 3, 1, 40),
    "three_robots.svg": (3, 0.05, 8, 1, 40),
    "evasion.svg": (2, 0.07, 4, 0, 40),
    "evasion_nonsocial.svg": (2, 0.03, 4, 0, 40),
    "space_conflict.svg": (2, 0.05, 4, 0, 10),  # conflict_horizon="10" on both agents
    "stealing_movable.svg": (2, 0.05, 4, 1, 10),
    "repulsive_dr_fail_b.svg": (2, 0.06, 7, 0, 40),
    "repulsive_dr_fail_c.svg": (2, 0.04, 6, 0, 40),
    "social_dr_success_a.svg": (2, 0.06, 7, 0, 40),
    "social_dr_success_d.svg": (2, 0.04, 6, 0, 40),
}


def test_every_multi_robot_file_of_the_authors_is_here() -> None:
    assert sorted(p.name for p in MULTI.glob("*.svg")) == sorted(FILES)


@pytest.mark.parametrize("name", sorted(FILES))
def test_authors_multi_robot_files_load(name: str) -> None:
    robots, res, walls, obstacles, horizon = FILES[name]
    s = load_scenario(MULTI / name)  # through the registered importer, no options
    assert s.multi_robot and len(s.robots) == robots
    assert [r.id for r in s.robots] == [f"robot_{k}" for k in range(robots)]  # file order
    assert all(len(r.goals) == 1 for r in s.robots)
    assert s.resolution == res
    assert (len(s.world.walls), len(s.world.obstacles)) == (walls, obstacles)
    assert all(r.knows == "everything" and r.movable_classes == {"movable"} for r in s.robots)
    assert all(r.push_only_classes == frozenset() for r in s.robots)
    assert [s.planner_of(r).algorithm for r in s.robots] == ["stilman"] * robots
    assert s.coordination.horizon == horizon


@pytest.mark.parametrize("name", ["three_robots.svg", "stealing_movable.svg"])
def test_multi_robot_files_round_trip_through_snamo_1(tmp_path: Path, name: str) -> None:
    s = load_any(MULTI / name)
    save_scenario(s, tmp_path / "out.yaml")
    assert scenario_to_dict(load_scenario(tmp_path / "out.yaml")) == scenario_to_dict(s)


def test_three_robots_geometry_is_each_agents_own() -> None:
    # 1160 x 760 cm viewBox; robot_k is the circle of id robot_k, its goal the circle goal_k
    # (the goals are drawn in the order goal_0, goal_2, goal_1: the agent's <goal> decides)
    r = import_file(MULTI / "three_robots.svg")
    s = r.scenario
    starts = [c for p in s.robots for c in (p.start.x, p.start.y)]
    goals = [c for p in s.robots for c in (p.goals[0].x, p.goals[0].y)]
    assert starts == pytest.approx([0.7, 3.8, 5.8, 2.8, 10.775239, 3.9727808], abs=1e-6)
    assert goals == pytest.approx([10.21, 3.79, 5.81, 6.592749, 1.3264909, 3.7907245], abs=1e-6)
    assert [p.radius for p in s.robots] == pytest.approx([0.2] * 3, abs=1e-6)
    assert s.world.obstacles["obstacle_0"].polygon.bounds == pytest.approx((5.6, 3.6, 6.0, 4.0))
    # robot_1 and robot_2 carry orientation="90", which namosim does not read either
    assert all(p.start.yaw == 0.0 for p in s.robots)
    assert [w for w in r.warnings if "orientation" in w] == [
        f"path#robot_{k}: orientation='90' is ignored, as namosim ignores it (the yaw is the "
        "angle attribute, in degrees)"
        for k in (1, 2)
    ]


def test_one_agent_still_writes_robot() -> None:
    d = convert(DATA / "minimal_stilman_2005.svg").data
    assert "robot" in d and "robots" not in d and "coordination" not in d
    assert "id" not in d["robot"] and "planner" not in d["robot"] and "planner" not in d


def test_several_agents_write_robots_with_ids() -> None:
    d = convert(MULTI / "space_conflict.svg").data
    assert "robot" not in d and [r["id"] for r in d["robots"]] == ["robot_0", "robot_1"]
    assert d["coordination"] == {"horizon": 10}
    # stilman_2005_behavior: namosim's agent, snamo's stilman (the one mapping of both importers)
    assert all(r["planner"] == {"algorithm": "stilman"} for r in d["robots"])


# ----------------------------------------------------------------------------- hand-made files

HEAD = '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 400 300">'
FRAME = '<path id="frame" type="wall" d="M0,0 H400 V10 H0 Z"/>'
SHAPES = (
    '<circle id="r0" cx="50" cy="250" r="20"/><circle id="r1" cx="350" cy="250" r="20"/>'
    '<path id="g0" d="M 340,40 h 20 v 20 h -20 z"/><path id="g1" d="M 40,40 h 20 v 20 h -20 z"/>'
)


def agent(ident: str, goals: str = "", behaviour: str = "stilman_2005_behavior",
          params: str = "", battrs: str = "") -> str:  # fmt: skip
    g = goals or f'<goal goal_id="g{ident[-1]}"/>'
    return (
        f'<agent agent_id="{ident}">{g}<behavior type="{behaviour}" {battrs}>'
        f"<parameters {params}/></behavior></agent>"
    )


def svg(tmp_path: Path, *agents: str, body: str = SHAPES) -> Path:
    f = tmp_path / "m.svg"
    cfg = f'<namo_config cell_size_cm="5">{"".join(agents)}</namo_config>'
    f.write_text(f"{HEAD}{cfg}{FRAME}{body}</svg>")
    return f


def refused(f: Path) -> ScenarioError:
    with pytest.raises(ScenarioError) as info:
        load_scenario(f)
    assert str(f) in str(info.value)
    return info.value


def test_two_hand_made_agents_load(tmp_path: Path) -> None:
    s = load_scenario(svg(tmp_path, agent("r0"), agent("r1", params='push_only="true"')))
    assert [r.id for r in s.robots] == ["r0", "r1"]
    starts = [c for r in s.robots for c in (r.start.x, r.start.y)]
    goals = [c for r in s.robots for c in (r.goals[0].x, r.goals[0].y)]
    assert starts == pytest.approx([0.5, 0.5, 3.5, 0.5]) and goals == pytest.approx(
        [3.5, 2.5, 0.5, 2.5]
    )
    assert [r.push_only_classes for r in s.robots] == [frozenset(), {"movable"}]


def test_duplicate_agent_ids_are_refused(tmp_path: Path) -> None:
    e = refused(svg(tmp_path, agent("r0"), agent("r0", goals='<goal goal_id="g1"/>')))
    [p] = [p for p in e.problems if "agent_id" in p.message]
    assert p.path == "namo_config.agent[1]"
    assert "agent_id 'r0' is also the id of the agent on line 1" in p.message
    assert "each robot needs its own agent_id" in p.message


def test_an_agent_without_id_is_refused(tmp_path: Path) -> None:
    e = refused(svg(tmp_path, agent("r0"), '<agent><goal goal_id="g1"/></agent>'))
    assert [(p.path, p.message) for p in e.problems] == [
        ("namo_config.agent[1]", "the <agent> (number 2) has no agent_id")
    ]


def test_an_agent_without_goals_is_refused(tmp_path: Path) -> None:
    f = tmp_path / "m.svg"
    f.write_text(
        f'{HEAD}<namo_config cell_size_cm="5">{agent("r0")}<agent agent_id="r1">'
        f'<behavior type="stilman_2005_behavior"/></agent></namo_config>{FRAME}{SHAPES}</svg>'
    )
    e = refused(f)
    assert [(p.path, p.message) for p in e.problems] == [
        (
            "namo_config.agent[1]",
            "agent 'r1' has no <goal goal_id=...>: snamo needs at least one goal per robot",
        )
    ]


@pytest.mark.parametrize(
    ("behaviour", "expect"),
    [
        ("teleop_behavior", "agent 'r1': behaviour 'teleop_behavior' has no snamo planner (in "
         "namosim a person drives that robot with the keyboard)"),
        ("stilman_2042", "agent 'r1': unknown behaviour type 'stilman_2042'"),
    ],
)  # fmt: skip
def test_behaviours_without_a_planner_are_refused(
    tmp_path: Path, behaviour: str, expect: str
) -> None:
    e = refused(svg(tmp_path, agent("r0"), agent("r1", behaviour=behaviour)))
    [p] = e.problems
    assert p.path == "namo_config.agent[1]" and p.message.startswith(expect)
    assert "navigation_only_behavior -> navigation" in p.message  # what would work


def test_unknown_behaviour_of_a_single_agent_is_refused_too(tmp_path: Path) -> None:
    e = refused(svg(tmp_path, agent("r0", behaviour="ppo"), body=SHAPES))
    assert e.problems[0].path == "namo_config.agent"
    assert "unknown behaviour type 'ppo'" in e.problems[0].message


@pytest.mark.parametrize(
    ("params", "expect"),
    [
        ('push_only="maybe"', "push_only='maybe' is not true or false"),
        ('conflict_horizon="ten"', "conflict_horizon='ten' is not a positive whole number"),
        ('conflict_horizon="0"', "conflict_horizon='0' is not a positive whole number"),
        ('deadlock_strategy="RANDOM"', "deadlock_strategy='RANDOM' is not SOCIAL or DISTANCE"),
        ('resolve_conflicts="nope"', "resolve_conflicts='nope' is not true or false"),
    ],
)
def test_bad_behaviour_parameters_are_refused(tmp_path: Path, params: str, expect: str) -> None:
    e = refused(svg(tmp_path, agent("r0"), agent("r1", params=params)))
    assert [(p.path, p.message) for p in e.problems] == [("namo_config.agent[1]", expect)]


def test_behaviours_map_to_planners(tmp_path: Path) -> None:
    flags = 'social_movability_evaluation_activated="false" social_placement_choice_activated="0"'
    r = import_file(
        svg(
            tmp_path,
            agent("r0", behaviour="navigation_only_behavior"),
            agent("r1", behaviour="wu_levihn_2014_behavior", battrs=flags),
        )
    )
    s = r.scenario
    assert [s.planner_of(p).algorithm for p in s.robots] == ["navigation", "namo"]
    assert r.warnings == []
    social = 'social_movability_evaluation_activated="true"'
    r = import_file(
        svg(
            tmp_path,
            agent("r0", behaviour="rrt"),
            agent("r1", behaviour="wu_levihn_2014_behavior", battrs=social),
        )
    )
    s = r.scenario
    assert [s.planner_of(p).algorithm for p in s.robots] == ["navigation", "snamo"]
    assert r.warnings == [
        "agent 'r0': namosim's 'rrt' searches its paths by sampling (RRT); snamo's navigation "
        "planner searches a grid"
    ]


def test_coordination_parameters_map_and_disagreements_warn(tmp_path: Path) -> None:
    p0 = 'conflict_horizon="12" resolve_deadlocks="false" deadlock_strategy="SOCIAL"'
    p1 = 'conflict_horizon="30" resolve_conflicts="true"'
    r = import_file(svg(tmp_path, agent("r0", params=p0), agent("r1", params=p1)))
    c = r.scenario.coordination
    assert (c.horizon, c.deadlocks, c.evade_by, c.conflicts) == (12, False, "social", True)
    assert r.warnings == [
        "the agents give different conflict_horizon (r0: 12, r1: 30); snamo's "
        "coordination.horizon is shared by all robots: 12 (agent 'r0', the first) is used"
    ]


def test_robot_shape_missing_names_the_agent(tmp_path: Path) -> None:
    body = SHAPES.replace('id="r1"', 'id="other"')
    e = refused(svg(tmp_path, agent("r0"), agent("r1"), body=body))
    assert [p.message for p in e.problems] == [
        "the robot 'r1' named in <namo_config> is not in the file"
    ]


def test_validation_problems_name_the_svg_elements(tmp_path: Path) -> None:
    # robot r1 drawn inside the frame wall: the problem is reported on its circle
    body = SHAPES.replace('cx="350" cy="250"', 'cx="350" cy="5"')
    e = refused(svg(tmp_path, agent("r0"), agent("r1"), body=body))
    [p] = e.problems
    assert p.path == "circle#r1" and "collides with wall 'frame' (path#frame)" in p.message
    assert "--repair-start" in p.message
    r = import_file(svg(tmp_path, agent("r0"), agent("r1"), body=body), repair_start=True)
    assert r.scenario.robots[1].start.y <= 2.9 - 0.2 + 1e-9  # moved out of the wall
    assert len(r.warnings) == 1 and r.warnings[0].startswith("repair_start: robot 'r1'")


def test_robots_overlapping_at_start_are_named_by_their_shapes(tmp_path: Path) -> None:
    body = SHAPES.replace('cx="350" cy="250"', 'cx="70" cy="250"')
    e = refused(svg(tmp_path, agent("r0"), agent("r1"), body=body))
    [p] = e.problems
    assert p.path == "circle#r1" and "overlaps robot 'r0' (circle#r0" in p.message


def test_replacement_goals_are_refused_for_several_robots(tmp_path: Path) -> None:
    f = svg(tmp_path, agent("r0"), agent("r1"))
    with pytest.raises(ScenarioError) as info:
        import_file(f, goals=[(2.0, 1.5, 0.0)])
    assert str(f) in str(info.value) and info.value.problems[0].path == "robots"
    assert "replacement goals (--goal) are for a one-robot scenario" in str(info.value)


runner = CliRunner()


def test_convert_cli_refuses_a_bad_multi_agent_file_with_exit_2(tmp_path: Path) -> None:
    a = typer.Typer()
    convert_cmd.register(a)

    @a.callback()
    def _root() -> None:
        pass

    f = svg(tmp_path, agent("r0"), agent("r0", goals='<goal goal_id="g1"/>'))
    r = runner.invoke(a, ["convert", str(f), "-o", str(tmp_path / "o.yaml")])
    assert r.exit_code == 2 and "Traceback" not in r.output
    assert "agent_id 'r0' is also the id of the agent" in r.stderr
    ok = svg(tmp_path, agent("r0"), agent("r1"))
    r = runner.invoke(a, ["convert", str(ok), "-o", str(tmp_path / "o.yaml")])
    assert r.exit_code == 0, r.output
    assert [p.id for p in load_scenario(tmp_path / "o.yaml").robots] == ["r0", "r1"]
