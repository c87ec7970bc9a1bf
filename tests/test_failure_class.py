"""Every unreached goal gets a failure class, decided after the run by independent checks
in the true world (issue 9; docs/report.md)."""

from __future__ import annotations

import pytest

from snamo.geometry import Pose
from snamo.sim import run_scenario
from snamo.sim.simulator import SimOptions
from snamo.world.world import Obstacle, TabooZone, Wall
from worlds import corridor_world, make_scenario, rect


def test_a_goal_behind_a_wall_is_unreachable() -> None:
    walls = [Wall("split", rect(5.0, 0.0, 5.2, 6.0))]
    s = make_scenario((12.0, 6.0), walls, start=Pose(2.0, 3.0, 0.0), goals=(Pose(9.0, 3.0, 0.0),))
    g = run_scenario(s, "snamo").report.goals[0]
    assert not g.reached and g.failure_class == "unreachable"
    assert g.diagnosis is not None and g.diagnosis["free_path"] is False


def test_a_fixed_obstacle_in_the_only_corridor_makes_the_goal_unreachable() -> None:
    s = corridor_world()
    fixed = Obstacle("box_1", "box", rect(5.5, 2.5, 6.5, 3.5), movable=False)
    s = make_scenario(
        (12.0, 6.0),
        list(s.world.walls[4:]),
        [fixed],
        start=Pose(2.0, 3.0, 0.0),
        goals=(Pose(10.0, 1.5, 0.0),),
    )
    g = run_scenario(s, "namo").report.goals[0]
    assert not g.reached and g.failure_class == "unreachable"


def two_crates() -> object:
    walls = [Wall("block_s", rect(5.0, 0.0, 9.0, 2.3)), Wall("block_n", rect(5.0, 3.7, 9.0, 6.0))]
    obstacles = [
        Obstacle("crate_1", "crate", rect(5.3, 2.5, 6.3, 3.5)),
        Obstacle("crate_2", "crate", rect(7.6, 2.5, 8.6, 3.5)),
    ]
    return make_scenario(
        (14.0, 6.0),
        walls,
        obstacles,
        start=Pose(2.0, 3.0, 0.0),
        goals=(Pose(12.0, 1.5, 0.0),),
        movable=("crate",),
        push_only=(),
    )


def test_a_corridor_blocked_twice_needs_more_moves() -> None:
    g = run_scenario(two_crates(), "snamo").report.goals[0]
    assert not g.reached and g.failure_class == "needs_more_moves"
    assert g.diagnosis is not None
    assert g.diagnosis["free_path"] and not g.diagnosis["namo_rules_in_truth"]
    assert g.diagnosis["two_moves"] is True  # the two-move planner finds one


def test_a_box_only_movable_into_a_taboo_zone_is_a_social_failure() -> None:
    # The corridor and the east room are taboo: NAMO pushes the box east and gets
    # through; S-NAMO may end it nowhere there (and may not pull a push-only box back).
    zone = TabooZone("east", rect(4.9, 0.0, 12.0, 6.0))
    s = corridor_world(taboo=[zone])
    namo = run_scenario(s, "namo").report.goals[0]
    assert namo.reached
    g = run_scenario(s, "snamo").report.goals[0]
    assert not g.reached and g.failure_class == "social"
    assert g.diagnosis is not None and g.diagnosis["namo_rules_in_truth"] is True


def test_a_plan_limit_is_a_budget_failure() -> None:
    s = corridor_world(knows="walls")  # the box is discovered: the first plan is re-planned
    res = run_scenario(s, "snamo", options=SimOptions(max_plans_per_goal=1))
    g = res.report.goals[0]
    assert not g.reached and "plan limit" in (g.failure or "")
    assert g.failure_class == "budget"


def test_reached_goals_have_no_failure_class_and_diagnosis_can_be_off() -> None:
    g = run_scenario(corridor_world(), "snamo").report.goals[0]
    assert g.reached and g.failure_class is None and g.diagnosis is None
    walls = [Wall("split", rect(5.0, 0.0, 5.2, 6.0))]
    s = make_scenario((12.0, 6.0), walls, start=Pose(2.0, 3.0, 0.0), goals=(Pose(9.0, 3.0, 0.0),))
    g = run_scenario(s, "snamo", options=SimOptions(diagnose=False)).report.goals[0]
    assert not g.reached and g.failure_class is None


def test_batch_rows_carry_the_class_and_summarize_counts_it_per_planner() -> None:
    from snamo.batch.results import COLUMN_NAMES
    from snamo.batch.rows import _goal_values
    from snamo.batch.summary import planner_stats, summary_table

    walls = [Wall("split", rect(5.0, 0.0, 5.2, 6.0))]
    s = make_scenario((12.0, 6.0), walls, start=Pose(2.0, 3.0, 0.0), goals=(Pose(9.0, 3.0, 0.0),))
    g = run_scenario(s, "snamo").report.goals[0]
    assert "failure_class" in COLUMN_NAMES
    row = {**_goal_values(g, 1.0), "status": "ok", "job_rows": 1}
    assert row["failure_class"] == "unreachable"
    reached = {**row, "reached": True, "failure_class": None}
    stats = planner_stats([[row], [dict(row)], [reached]])
    assert stats["failure_classes"] == {"unreachable": 2}
    table = summary_table({"planners": {"snamo": stats}})
    assert "unreached goals by class" in [c for c in table.columns[0].cells]


def test_a_tiny_time_budget_makes_every_goal_a_budget_failure() -> None:
    """Every plan of the run times out; the diagnosis' own searches do not (their
    budget is never less than DIAGNOSIS_BUDGET_S), so they can tell that the budget,
    not the world, failed the goals (goal 2 from where goal 1 left the robot needs
    two moves: still the budget's doing, as the message says)."""
    from snamo import load_scenario

    rep = run_scenario(load_scenario(), "snamo", time_budget_s=0.0001).report
    assert [g.failure_class for g in rep.goals] == ["budget", "budget"]
    for g in rep.goals:
        assert g.plans_timed_out >= 1 and g.diagnosis is not None
        assert g.diagnosis["timed_out"] is False and g.diagnosis["free_path"] is True
        assert "budget" in g.diagnosis["message"]
    assert rep.goals[0].diagnosis["planner_in_truth"] is True  # type: ignore[index]
    assert rep.goals[1].diagnosis["planner_in_truth"] is False  # type: ignore[index]


def test_a_robot_that_closed_its_own_way_is_stuck() -> None:
    """When the goal started, crate_1 sat in the west room and one push (crate_2 out of
    the corridor) opened the way; now crate_1 sits in the corridor too (as a push of
    the robot could leave it): no one-move plan from here, though there was one."""
    from snamo.sim.diagnose import diagnose
    from snamo.sim.report import GoalReport
    from snamo.sim.simulator import GoalState, Simulation

    walls = [Wall("block_s", rect(5.0, 0.0, 9.0, 2.3)), Wall("block_n", rect(5.0, 3.7, 9.0, 6.0))]
    obstacles = [
        Obstacle("crate_1", "crate", rect(2.0, 4.5, 3.0, 5.5)),
        Obstacle("crate_2", "crate", rect(7.6, 2.5, 8.6, 3.5)),
    ]
    goal = Pose(12.0, 1.5, 0.0)
    s = make_scenario((14.0, 6.0), walls, obstacles, start=Pose(2.0, 3.0, 0.0),
                      goals=(goal,), movable=("crate",), push_only=())  # fmt: skip
    sim = Simulation(s, "snamo")
    rep = GoalReport(0, [goal.x, goal.y, 0.0], failure="no plan found")
    start_poly = {i: o.polygon for i, o in sim.truth.obstacles.items()}
    sim.goal_state = GoalState(rep, start_poly, start_pose=sim.pose)
    sim.truth.obstacles["crate_1"] = sim.truth.obstacles["crate_1"].translated(3.3, -2.0)
    cls, checks = diagnose(sim, goal, rep)
    assert cls == "stuck"
    assert checks["free_path"] is True and checks["namo_rules_in_truth"] is False
    assert checks["plan_at_goal_start"] is True
    assert "stuck" in checks["message"]


def test_every_failure_class_has_a_message() -> None:
    from snamo.sim.diagnose import MESSAGES
    from snamo.sim.report import FAILURE_CLASSES

    assert set(FAILURE_CLASSES) <= set(MESSAGES)


def test_a_check_that_runs_out_of_budget_is_never_needs_more_moves() -> None:
    """The corridor blocked twice needs more moves than the one-move planner's, but
    here the NAMO-rules check of the diagnosis (two moves allowed, one expansion)
    gives up on its budget: that no plan exists is not proven, so the class is
    ``budget`` and the message says the checks ran out (issue 21)."""
    from snamo.planners import make_planner
    from snamo.sim.diagnose import MESSAGES, diagnose
    from snamo.sim.report import GoalReport
    from snamo.sim.simulator import Simulation

    s = two_crates()
    sim = Simulation(s, "snamo")
    goal = s.robot.goals[0]
    rep = GoalReport(0, [goal.x, goal.y, 0.0], failure="no plan found")
    cache = sim.__dict__.setdefault("_diagnosis_planners", {})
    cache["namo_rules"] = make_planner("namo", s, max_moves=2, expansion_budget=1)
    cls, checks = diagnose(sim, goal, rep)
    assert checks["free_path"] is True and checks["namo_rules_in_truth"] is False
    assert checks["timed_out"] is True
    assert cls == "budget" and checks["message"] == MESSAGES["budget_undecided"]
    # With the check's own budget it is decided: no plan of one move exists.
    del cache["namo_rules"]
    cls, checks = diagnose(sim, goal, rep)
    assert cls == "needs_more_moves" and checks["timed_out"] is False


def held_doorway() -> object:
    """The east room opens only through a doorway held by a push-only box whose one
    possible push (east, away from the robot) box_b stops after 0.1 m: no number of
    moves of these actions opens it (the robot can never reach box_b), yet the way is
    free with the movables removed (gen-r3-o10-8x8-s0-11's doorways, in small). Without
    ``stilman``'s chain pushes (box_a would push box_b ahead of it: the tests using this
    world switch them off, ``no_chain``)."""
    walls = [Wall("split_s", rect(5.0, 0.0, 5.2, 2.5)), Wall("split_n", rect(5.0, 3.5, 5.2, 6.0))]
    obstacles = [
        Obstacle("box_a", "box", rect(4.9, 2.52, 5.5, 3.48)),
        Obstacle("box_b", "box", rect(5.6, 2.0, 6.4, 4.0)),
    ]
    return make_scenario((12.0, 6.0), walls, obstacles, start=Pose(2.0, 3.0, 0.0),
                         goals=(Pose(10.0, 3.0, 0.0),))  # fmt: skip


@pytest.fixture
def no_chain(monkeypatch: pytest.MonkeyPatch) -> None:
    """``stilman`` without chain pushes (:data:`snamo.planners.stilman.chain.CHAIN_PUSH`)."""
    import snamo.planners.stilman.chain as chain

    monkeypatch.setattr(chain, "CHAIN_PUSH", False)


@pytest.mark.usefixtures("no_chain")
@pytest.mark.parametrize("spec", ["stilman", "snamo:max_moves=0"])
def test_a_planner_of_unbounded_moves_that_searched_to_the_end_has_no_plan(spec: str) -> None:
    """A planner whose moves are not bounded (``max_moves`` 0: ``stilman``, many-move
    S-NAMO) that finds no plan, its searches ending within their budget, is ``no_plan``,
    never ``needs_more_moves`` ("no plan moving at most max_moves obstacles" says
    nothing of a planner without such a bound); the one-move planners keep theirs."""
    from snamo.sim.diagnose import MESSAGES

    g = run_scenario(held_doorway(), spec).report.goals[0]
    assert not g.reached and g.failure_class == "no_plan"
    assert g.diagnosis is not None and g.diagnosis["message"] == MESSAGES["no_plan"]
    assert g.diagnosis["free_path"] is True and g.diagnosis["timed_out"] is False
    assert g.diagnosis["planner_in_truth"] is False and g.diagnosis["two_moves"] is None
    one = run_scenario(held_doorway(), "namo").report.goals[0]
    assert not one.reached and one.failure_class == "needs_more_moves"
    assert one.diagnosis is not None and one.diagnosis["two_moves"] is False


@pytest.mark.usefixtures("no_chain")
def test_a_budget_failure_of_a_planner_of_unbounded_moves_says_so_in_its_terms() -> None:
    """Every plan of the run times out; the checks then find that its search, moves
    unbounded, ends without a plan from there: ``budget`` (the budget failed the goal),
    with the message for a planner without a move bound (no "max_moves obstacles")."""
    from snamo.sim.diagnose import MESSAGES

    g = run_scenario(held_doorway(), "stilman", time_budget_s=0.0001).report.goals[0]
    assert not g.reached and g.plans_timed_out >= 1 and g.failure_class == "budget"
    assert g.diagnosis is not None and g.diagnosis["timed_out"] is False
    assert g.diagnosis["message"] == MESSAGES["budget_no_plan_unbounded"]
    assert "max_moves obstacles" not in g.diagnosis["message"]


def test_progress_is_told_when_a_goal_is_diagnosed() -> None:
    """The diagnosis may take a while (planning calls in the true world): the progress
    callback hears of it (``DIAGNOSING``) once per goal not reached, after its steps,
    and never for a goal reached or with the diagnosis off."""
    from snamo.sim.diagnose import DIAGNOSING
    from snamo.sim.simulator import Simulation

    walls = [Wall("split", rect(5.0, 0.0, 5.2, 6.0))]
    goals = (Pose(3.0, 3.0, 0.0), Pose(9.0, 3.0, 0.0))  # reachable, then behind the wall
    s = make_scenario((12.0, 6.0), walls, start=Pose(2.0, 3.0, 0.0), goals=goals)
    for diagnose, expected in ((True, [1]), (False, [])):
        calls: list[tuple[int, int]] = []
        sim = Simulation(s, "snamo", 0, SimOptions(diagnose=diagnose))
        report = sim.run(lambda gi, steps, seen=calls: seen.append((gi, steps))).report
        assert [g.reached for g in report.goals] == [True, False]
        assert [gi for gi, steps in calls if steps == DIAGNOSING] == expected
        if diagnose:
            assert calls[-1] == (1, DIAGNOSING)  # after the goal's last step
            assert report.goals[1].failure_class == "unreachable"


def _narrow_door_with_someone_in_it(yields: bool = False) -> object:
    """The people tests' hall (tests/worlds.py) with a 0.9 m door, a person standing in it
    for good: beside them 0.2 m at most each side, less than the robot's 0.5 m disc."""
    import copy

    from snamo.scenario.load import scenario_from_dict
    from worlds import hall_document

    d = copy.deepcopy(hall_document())
    d["world"]["walls"] = [
        {"id": "w_low", "polygon": [[4.8, 0], [5.2, 0], [5.2, 1.55], [4.8, 1.55]]},
        {"id": "w_high", "polygon": [[4.8, 2.45], [5.2, 2.45], [5.2, 4], [4.8, 4]]},
    ]
    d["humans"] = [{"id": "d", "radius": 0.25, "start": [5.0, 2.0], "route": [], "speed": 1.0,
                    "yields": yields}]  # fmt: skip
    return scenario_from_dict(d)


@pytest.mark.parametrize("planner", ["snamo", "snamo:humans=false"])
def test_a_goal_lost_waiting_for_someone_in_the_only_door_is_a_people_failure(
    planner: str,
) -> None:
    """Someone stands for good in the only door; the robot waits for them (people-aware:
    at their personal space; planned as if nobody were there: the executor's stop at
    their body) until the goal's step limit. The goal is lost because of that person,
    not of a budget: class ``people``, the diagnosis naming them, most of the goal spent
    waiting. The same world without them is reached."""
    s = _narrow_door_with_someone_in_it()
    report = run_scenario(s, planner, 0, SimOptions(max_steps_per_goal=400)).report
    g = report.goals[0]
    assert not g.reached and g.failure == "step limit (400) reached"
    assert g.failure_class == "people"
    assert g.diagnosis is not None and g.diagnosis["people"] == ["d"]
    assert g.diagnosis["planner_in_truth"] is True
    assert g.human_wait_s > 0.5 * g.sim_time_s
    from snamo.cli.report_view import goal_notes  # what snamo run prints

    notes = goal_notes(report.to_dict())
    assert "goal 1 not reached: step limit (400) reached" in notes
    assert any(n.startswith("goal 1 failure class people: a plan exists") for n in notes)
    assert any(n.endswith("(waited for d)") for n in notes)
    from dataclasses import replace

    nobody = run_scenario(replace(s, humans=()), planner, 0, SimOptions(max_steps_per_goal=400))
    assert nobody.report.goals[0].reached


def test_asked_the_person_in_the_door_steps_aside_and_the_goal_is_reached() -> None:
    """The same door, the person willing to yield and the robot asking: reached (the
    class is the person's, not the world's)."""
    import dataclasses

    s = _narrow_door_with_someone_in_it(yields=True)
    s = dataclasses.replace(
        s, robots=tuple(dataclasses.replace(r, ask_to_pass=True) for r in s.robots)
    )
    g = run_scenario(s, "snamo", 0, SimOptions(max_steps_per_goal=400)).report.goals[0]
    assert g.reached and g.pass_requests >= 1
