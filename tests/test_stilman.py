"""The ``stilman`` planner (Stilman & Kuffner 2005) and plans of several moves.

Scenario tests on outcomes: namosim's own two-box file, a world of several shapes
that needs two moves (as namosim's willow_garage_multi_shape), a bar that only a
rotation clears; the sweep rule of a rotation against a fine sampling of the
true motion; the plan shapes the simulator and outputs rely on.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

from random_worlds import small_world
from snamo.geometry import Pose
from snamo.importers import load_any
from snamo.planners import available_planners, make_planner
from snamo.planners.config import config_for
from snamo.planners.plan import Kind
from snamo.scenario.model import Scenario, SensorSpec
from snamo.sim import run_scenario
from snamo.sim.motion import plan_motions
from snamo.sim.simulator import SimOptions, Simulation
from snamo.world.sweep import rotate_about, swept_footprint, swept_rotation
from snamo.world.world import Obstacle, TabooZone, Wall
from worlds import corridor_world, knowledge_of, make_scenario, rect

NAMOSIM = Path(__file__).parent / "data" / "namosim"


def multi_shape_world() -> Scenario:
    """Two obstacles of different shapes one behind the other in the only corridor
    to the goal's room (a table and a pentagonal chair), as in namosim's
    willow_garage_multi_shape: no single move opens the way."""
    walls = [Wall("block_s", rect(5.0, 0.0, 9.0, 2.3)), Wall("block_n", rect(5.0, 3.7, 9.0, 6.0))]
    chair = Polygon([(7.6, 2.5), (8.4, 2.5), (8.8, 3.0), (8.4, 3.5), (7.6, 3.5)])
    obstacles = [
        Obstacle("table", "table", rect(5.3, 2.45, 6.5, 3.55)),
        Obstacle("chair", "chair", chair),
    ]
    return make_scenario(
        (14.0, 6.0), walls, obstacles, start=Pose(2.0, 3.0, 0.0),
        goals=(Pose(12.0, 1.5, 0.0),), movable=("table", "chair"), push_only=(),
    )  # fmt: skip


def bar_in_a_tube() -> Scenario:
    """A closed tube, the robot at one end and the goal at the other; a bar across it
    against the north wall leaves 0.6 m (the robot needs 0.8): pushing it along the
    tube ends on the goal, pulling it has no room; turning it 90 deg holding it opens
    the way."""
    bar = Obstacle("bar", "box", rect(4.0, 0.6, 4.2, 1.6))
    return make_scenario(
        (8.0, 1.6), [], [bar], start=Pose(1.0, 0.8, 0.0), goals=(Pose(7.5, 0.8, 0.0),),
        movable=("box",), push_only=(),
    )  # fmt: skip


def test_stilman_is_registered_with_namosim_parameters() -> None:
    assert "stilman" in available_planners()
    cfg = config_for("stilman", bar_in_a_tube())
    assert cfg.max_moves == 0 and cfg.rotations  # as many moves as needed, rotations on
    assert cfg.rotation_unit_deg == 15.0 and cfg.rotation_unit_cost == 2.0
    assert cfg.push_cost == 1.0  # the scenario's (namosim's transfer coefficient is 2)
    assert not cfg.social_movability and not cfg.social_placement
    assert config_for("stilman:max_moves=2", bar_in_a_tube()).max_moves == 2


def test_stilman_solves_namosim_two_boxes_in_a_row() -> None:
    res = run_scenario(load_any(NAMOSIM / "1_robot_2_obstacles.svg"), "stilman")
    g = res.report.goals[0]
    assert g.reached and g.pushes == 2 and g.failed_pushes == 0
    assert {m.id for m in g.moved} == {"box_1", "box_2"}
    first = res.trace.plans[0].plan
    assert first.follow_up is not None and first.follow_up.obstacle_id != first.obstacle_id
    # the robot goes on with the plan's second move (still valid): no plan after the first
    assert g.plans == 1 and "next move" not in g.replan_reasons


@pytest.mark.parametrize("spec", ["stilman", "snamo:max_moves=2", "snamo:max_moves=0"])
def test_multi_shape_world_needs_two_moves(spec: str) -> None:
    s = multi_shape_world()
    one = run_scenario(s, "snamo").report.goals[0]
    assert not one.reached and one.failure_class == "needs_more_moves"
    g = run_scenario(s, spec).report.goals[0]
    assert g.reached and g.pushes == 2 and g.failed_pushes == 0
    assert {m.id for m in g.moved} == {"table", "chair"}


def test_only_a_rotation_clears_the_bar() -> None:
    s = bar_in_a_tube()
    for spec in ("snamo", "snamo:max_moves=0", "stilman:rotations=false"):
        assert not run_scenario(s, spec).report.goals[0].reached, spec
    res = run_scenario(s, "stilman")
    g = res.report.goals[0]
    assert g.reached and g.pushes == 1 and g.push_rotation_deg >= 45.0
    plan = res.trace.plans[0].plan
    c2 = plan.component(Kind.PUSH)
    assert c2 is not None and c2.yaws is not None and len(c2.yaws) == len(c2.points)
    ops = {m.op for m in plan_motions(plan, s.robot.start.x, s.robot.start.y, 0.0)}
    assert "turn" in ops
    assert any(st.action == "turn" for st in res.trace.steps)
    # the bar ends clear of the way: lengthwise (wider than tall)
    x0, y0, x1, y1 = res.truth.obstacles["bar"].polygon.bounds
    assert x1 - x0 > y1 - y0


def test_plan_costs_count_translations_and_rotations() -> None:
    s = bar_in_a_tube()
    plan = make_planner("stilman", s).make_plan(knowledge_of(s), s.robot.start, s.robot.goals[0])
    c2 = plan.component(Kind.PUSH)
    assert c2 is not None and c2.yaws is not None
    turned = float(np.abs(np.diff(np.unwrap(c2.yaws))).sum())
    units = round(math.degrees(turned) / 15.0)
    step, cost = s.push_step, s.planner.push_cost
    assert units >= 3
    assert c2.cost == pytest.approx(cost * (c2.length + units * 2.0 * step), abs=1e-9)
    assert plan.cost == pytest.approx(sum(c.cost for c in plan.components))


def test_rotation_sweep_holds_the_true_motion() -> None:
    """Oracle: the polygon at 2000 intermediate angles lies inside its rotation's sweep
    (the rule's shrinking off, ``tol=0``); for a turn
    of up to one unit (15 deg, the planner's and the simulator's step) the sweep is at
    most 10 % larger than the true swept area."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        cx, cy = rng.uniform(-1, 1, 2)
        w, h = rng.uniform(0.1, 1.5, 2)
        x0, y0 = rng.uniform(-2, 2, 2)
        poly = rect(x0, y0, x0 + w, y0 + h)
        d = float(rng.uniform(-math.pi / 2, math.pi / 2))
        sweep = swept_rotation(poly, cx, cy, d, tol=0.0).buffer(1e-9)
        for a in np.linspace(0.0, d, 2000):
            assert sweep.contains(rotate_about(poly, cx, cy, float(a)))
        d = math.copysign(math.radians(15.0), d)
        sweep = swept_rotation(poly, cx, cy, d, tol=0.0)
        fine = shapely.union_all(
            [rotate_about(poly, cx, cy, float(a)) for a in np.linspace(0.0, d, 400)]
        )
        assert sweep.area <= fine.area * 1.1 + 1e-6


def test_translation_sweep_is_the_hull_of_before_and_after() -> None:
    poly = rect(0.0, 0.0, 1.0, 0.5)
    sweep = swept_footprint(poly, 2.0, 1.0, tol=0.0)
    expected = shapely.union(poly, shapely.affinity.translate(poly, 2.0, 1.0)).convex_hull
    assert sweep.symmetric_difference(expected).area < 1e-12


def test_outputs_draw_where_a_transfer_leaves_its_obstacle(tmp_path: Path) -> None:
    """The replay's target outline of a plan with rotations is the obstacle carried
    along the transfer (where the run leaves it), and the trace keeps the headings."""
    import json

    from snamo.outputs.replay import Replay

    s = bar_in_a_tube()
    res = run_scenario(s, "stilman")
    rec = res.trace.plans[0]
    target = Replay(s, res).target_polygon(rec)  # type: ignore[arg-type]
    assert target is not None
    end = res.truth.obstacles["bar"].polygon
    assert target.symmetric_difference(end).area < 1e-6
    path = res.trace.write_jsonl(tmp_path / "trace.jsonl")
    plans = [json.loads(x) for x in path.read_text().splitlines()]
    plans = [p for p in plans if p.get("type") == "plan"]
    assert any("yaws_deg" in c for c in plans[0]["components"])


def test_stilman_is_anytime_within_its_budget() -> None:
    """A budget too small for a plan ends the call with no plan, said to be cut short
    (an expansion budget: no clock, the same on any machine)."""
    s = load_any(NAMOSIM / "1_robot_2_obstacles.svg")
    k = knowledge_of(s)
    plan = make_planner("stilman:expansion_budget=200", s).make_plan(
        k, s.robot.start, s.robot.goals[0]
    )
    assert not plan.found and plan.timed_out
    assert "expansion budget exhausted" in plan.reason
    full = make_planner("stilman:expansion_budget=50000000", s).make_plan(
        k, s.robot.start, s.robot.goals[0]
    )
    assert full.found and not full.timed_out and full.stats.expansions > 200


@settings(max_examples=max(1, settings.default.max_examples // 2), deadline=None)
@given(
    seed=st.integers(0, 2**20),
    n=st.integers(1, 6),
    planner=st.sampled_from(("stilman", "snamo:max_moves=0")),
)
def test_no_planned_transfer_is_stopped_by_the_executor(seed: int, n: int, planner: str) -> None:
    """Complete knowledge, a static world: every push, pull and turn a plan makes runs
    to its end (one sweep rule for planner and executor, rotations included), the
    promises and the safety invariant hold at every step (a violation raises), and a
    goal with a first plan is reached."""
    s = small_world(seed, n)
    res = Simulation(s, planner, options=SimOptions(diagnose=False, max_plans_per_goal=8)).run()
    g = res.report.goals[0]
    why = (seed, n, planner, g.failure, res.trace.plans[0].plan.reason)
    assert g.failed_pushes == 0, why
    if res.trace.plans[0].plan.found:
        assert g.reached, why


def test_many_move_snamo_turns_what_it_holds_when_asked() -> None:
    """``rotations`` is off by default (``snamo`` stays the paper's, its many-move form
    pushes and pulls only) and on in ``stilman``; with it, many-move S-NAMO's first
    moves may end with a turn of the held obstacle (issue 21): the bar in the tube
    needs one, which the simulator executes and sweeps by the one rule."""
    s = bar_in_a_tube()
    assert not config_for("snamo", s).rotations and config_for("stilman", s).rotations
    assert not run_scenario(s, "snamo:max_moves=0").report.goals[0].reached
    res = run_scenario(s, "snamo:max_moves=0:rotations=true")
    g = res.report.goals[0]
    assert g.reached and g.pushes == 1 and g.failed_pushes == 0
    assert g.push_rotation_deg >= 45.0 and g.taboo_intrusions == 0
    plan = res.trace.plans[0].plan
    c2 = plan.component(Kind.PUSH)
    # the nested search says "turn bar", select-connect "... deg turned"
    assert c2 is not None and c2.yaws is not None and "turn" in plan.reason
    assert any(st.action == "turn" for st in res.trace.steps)
    x0, y0, x1, y1 = res.truth.obstacles["bar"].polygon.bounds
    assert x1 - x0 > y1 - y0  # lengthwise, clear of the way


@pytest.mark.parametrize(
    ("spec", "x0"),
    [
        # the nested search: pushes, pulls and a turn where the bar stands
        ("snamo:max_moves=0:rotations=true:select_connect=false", 2.5),
        # select-connect: also pulled back 1.6 m while turned, ending at x 1.49-2.49
        # (outside a zone from 2.5): a zone from 1.4 leaves no placement at all
        ("snamo:max_moves=0:rotations=true", 1.4),
    ],
)
def test_many_move_snamo_never_turns_an_obstacle_into_a_taboo_zone(spec: str, x0: float) -> None:
    """The same tube with a taboo zone wherever the bar could be turned (or pushed) to:
    no plan ends it there, so the goal is not reached and nothing ends in the zone."""
    base = bar_in_a_tube()
    zone = TabooZone("rug", rect(x0, 0.0, 5.7, 1.6))
    s = make_scenario(
        (8.0, 1.6), [], list(base.world.obstacles.values()), [zone],
        start=base.robot.start, goals=base.robot.goals, movable=("box",), push_only=(),
    )  # fmt: skip
    res = run_scenario(s, spec)
    g = res.report.goals[0]
    assert not g.reached and g.pushes == 0 and g.taboo_intrusions == 0
    # Without the zone the same planner turns the bar (the zone is what forbids it).
    assert run_scenario(base, spec).report.goals[0].reached


def test_stilman_with_social_rules_looks_before_it_grasps() -> None:
    """``stilman`` with S-NAMO's rules (issue 21): the box in the corridor, unknown at
    first, is a candidate reached through the observation detour (``c0``, as S-NAMO's),
    identified before any push (the simulator's promise checks would raise), then
    moved; the goal is reached."""
    sem = SensorSpec(0.0, 2.5, math.radians(90))
    s = corridor_world(knows="walls", semantic=sem)
    res = run_scenario(s, "stilman:social_movability=true:social_placement=true")
    g = res.report.goals[0]
    assert g.reached and g.pushes == 1 and g.observations >= 1
    moving = [r.plan for r in res.trace.plans if r.plan.obstacle_id == "box_1"]
    assert moving and moving[0].component(Kind.OBSERVATION) is not None
    first_push = next(st for st in res.trace.steps if st.pushed == "box_1")
    assert first_push.known["box_1"].cls == "box"  # identified before it was touched


def test_stilman_pays_the_social_placement_cost_with_a_weight() -> None:
    s = bar_in_a_tube()
    k = knowledge_of(s)
    plain = make_planner("stilman", s).make_plan(k, s.robot.start, s.robot.goals[0])
    weighted = make_planner("stilman:social_weight=5", s).make_plan(
        k, s.robot.start, s.robot.goals[0]
    )
    assert plain.found and weighted.found and plain.social_cost == 0.0
    assert weighted.social_cost > 0.0 and weighted.breakdown["social"] == weighted.social_cost
    parts = sum(c.cost for c in weighted.components)
    assert weighted.cost == pytest.approx(parts + weighted.social_cost)
