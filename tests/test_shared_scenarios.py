"""Every shared scenario file imports, validates and RUNS, with the outcomes its
folder's README lists (copies under tests/data, MIT licence, Chroma-CITI/namosim)."""

from __future__ import annotations

from pathlib import Path

import pytest

from snamo.errors import ScenarioError
from snamo.importers import import_file, load_any
from snamo.sim import run_scenario

DATA = Path(__file__).resolve().parent / "data"
NAMOSIM = DATA / "namosim"
SIM2019 = DATA / "snamo-sim-2019"


def reached(res) -> list[bool]:
    return [g.reached for g in res.report.goals]


@pytest.mark.parametrize(
    ("name", "goals"),
    [
        ("minimal_nav_only.svg", 1),
        ("minimal_stilman_2005.svg", 1),
        ("1_robot_2_goals.svg", 2),
        ("obstacle_on_goal.svg", 1),
    ],
)
def test_namosim_files_reach_their_goals(name: str, goals: int) -> None:
    s = load_any(NAMOSIM / name)
    res = run_scenario(s, "snamo")
    assert reached(res) == [True] * goals
    if name == "minimal_nav_only.svg":
        assert res.report.totals()["pushes"] == 0
    if name == "obstacle_on_goal.svg":  # the obstacle covering the goal is moved off it
        assert res.report.totals()["pushes"] >= 1


def test_namosim_robot_in_collision_is_refused_or_repaired() -> None:
    path = NAMOSIM / "robot_starts_in_collision.svg"
    with pytest.raises(ScenarioError) as e:
        load_any(path)
    assert "collides" in str(e.value) and "repair" in str(e.value)
    result = import_file(path, repair_start=True)
    assert result.warnings and "moved its start" in result.warnings[0]
    assert reached(run_scenario(result.scenario, "snamo")) == [True]


@pytest.mark.xfail(
    reason="two boxes one behind the other in the only corridor: Wu & Levihn moves one "
    "obstacle per plan (namosim's Stilman 2005 planner solves it)",
    strict=True,
)
def test_namosim_two_obstacles_in_a_row() -> None:
    res = run_scenario(load_any(NAMOSIM / "1_robot_2_obstacles.svg"), "snamo")
    assert reached(res) == [True]


# The 2019 files store no goals: the shared README gives them.
GOALS_2019 = {
    "01.yaml": [(2.0, 0.0, 0.0), (2.0, 2.0, 0.0)],
    "02.yaml": [(2.0, 0.0, 0.0), (2.0, 2.0, 0.0)],
    "03.yaml": [(2.0, 0.0, 0.0), (2.0, 2.0, 0.0)],
    "04.yaml": [(-1.0, -1.0, 180.0)],
}


#: Goals plain NAMO reaches on each 2019 file (S-NAMO reaches all of them). On 03, the
#: paper's experiment, NAMO leaves the first box in a doorway and misses goal 2.
NAMO_REACHES_2019 = {
    "01.yaml": [True, True],
    "02.yaml": [True, True],
    "03.yaml": [True, False],
    "04.yaml": [True],
}


@pytest.mark.parametrize("name", sorted(GOALS_2019))
def test_2019_files_import_and_run(name: str) -> None:
    s = load_any(SIM2019 / name, goals=GOALS_2019[name])
    snamo = run_scenario(s, "snamo")  # no SafetyViolation, a complete report
    assert reached(snamo) == [True] * len(GOALS_2019[name])
    assert snamo.report.totals()["taboo_intrusions"] == 0
    assert reached(run_scenario(s, "namo")) == NAMO_REACHES_2019[name]


def test_2019_two_rooms_outcome_from_the_original_file() -> None:
    s = load_any(SIM2019 / "03.yaml", goals=GOALS_2019["03.yaml"])
    namo, snamo = run_scenario(s, "namo"), run_scenario(s, "snamo")
    assert reached(namo) == [True, False] and namo.report.totals()["taboo_intrusions"] >= 1
    assert reached(snamo) == [True, True] and snamo.report.totals()["taboo_intrusions"] == 0


def test_2019_observation_case_from_the_original_file() -> None:
    res = run_scenario(load_any(SIM2019 / "04.yaml", goals=GOALS_2019["04.yaml"]), "snamo")
    g = res.report.goals[0]
    assert g.reached and g.observations >= 1
    assert "unmovable_box" not in {m.id for m in g.moved}


def test_namosim_two_obstacles_in_a_row_with_two_move_plans() -> None:
    """The extension beyond the paper: a plan may move two obstacles in sequence."""
    res = run_scenario(load_any(NAMOSIM / "1_robot_2_obstacles.svg"), "snamo:max_moves=2")
    g = res.report.goals[0]
    assert g.reached and g.pushes == 2
    assert {m.id for m in g.moved} == {"box_1", "box_2"}
    assert g.replan_reasons == {"next move": 1}
    assert res.trace.plans[0].plan.follow_up is not None
