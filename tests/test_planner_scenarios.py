"""Scenario tests of the S-NAMO planner: assertions on the plans themselves."""

from __future__ import annotations

import math

import pytest
from shapely.geometry import Point

from plan_checks import collisions, final_footprint, sees_whole, straight_line
from reference_planner import reference_for
from snamo.geometry import Pose
from snamo.planners import Kind, make_planner
from snamo.scenario.model import Scenario, SensorSpec
from snamo.sim import run_scenario
from snamo.world.world import Obstacle, TabooZone, Wall
from worlds import corridor_world, knowledge_of, make_scenario, rect

EXHAUSTIVE = {"opening_filter": False, "cost_bound": False, "obstacle_ordering": False}
#: Planner vs independent reference (tests/reference_planner.py): one grid step.
REF_TOL = 0.1 + 1e-6


def plan_for(s, name="snamo", identified=True, **overrides):
    k = knowledge_of(s, identified)
    planner = make_planner(name, s, **overrides)
    return planner.make_plan(k, s.robot.start, s.robot.goals[0]), k


def test_open_room_is_transit_only() -> None:
    s = make_scenario((6.0, 4.0), start=Pose(1.0, 1.0, 0.0), goals=(Pose(5.0, 3.0, 0.0),))
    for name in ("navigation", "namo", "snamo"):
        plan, k = plan_for(s, name)
        assert plan.is_transit_only, plan
        assert [c.kind for c in plan.components] == [Kind.TRANSIT]
        d = straight_line((1.0, 1.0), (5.0, 3.0))
        # Octile paths are at most 8.24 % longer than straight lines; the exact end
        # points attach to cell centres at most two cells away.
        assert d - 1e-9 <= plan.cost <= d * 1.0824 + 4 * s.resolution
        assert plan.stats.obstacles_evaluated == 0
        assert not collisions(k, plan, s.robot.radius)


def test_corridor_box_is_pushed_at_exhaustive_cost() -> None:
    s = corridor_world()
    plan, k = plan_for(s, "snamo")
    assert plan.found and plan.obstacle_id == "box_1"
    assert [c.kind for c in plan.components] == [Kind.TRANSIT, Kind.PUSH, Kind.TRANSIT_AFTER]
    assert plan.action is not None and plan.action.mode == "push"
    ref, _ = plan_for(s, "snamo", **EXHAUSTIVE)
    assert ref.found
    # The filtered, bounded planner finds the exhaustive optimum within one grid step.
    assert abs(plan.cost - ref.cost) <= s.resolution * s.planner.push_cost + 1e-9
    assert plan.stats.c3_searches < ref.stats.c3_searches
    # ... and that optimum is the independent reference's.
    assert abs(ref.cost - reference_for(s, k, social=True).cost) <= REF_TOL
    assert not collisions(k, plan, s.robot.radius)
    # Navigation alone has no way through.
    nav, _ = plan_for(s, "navigation")
    assert not nav.found


def test_two_boxes_cheaper_wins_and_iteration_stops_early() -> None:
    walls = [
        Wall("b0", rect(5.0, 0.0, 7.0, 2.3)),
        Wall("b1", rect(5.0, 3.7, 7.0, 7.3)),
        Wall("b2", rect(5.0, 8.7, 7.0, 10.0)),
    ]
    obstacles = [
        Obstacle("box_far", "box", rect(5.5, 7.5, 6.5, 8.5)),
        Obstacle("box_near", "box", rect(5.5, 2.5, 6.5, 3.5)),
    ]
    s = make_scenario(
        (12.0, 10.0), walls, obstacles, start=Pose(2.0, 3.0, 0.0), goals=(Pose(10.0, 1.5, 0.0),)
    )
    plan, k = plan_for(s)
    assert plan.obstacle_id == "box_near"
    assert plan.stats.obstacles_evaluated == 1  # box_far's lower bound cannot beat it
    full, _ = plan_for(s, obstacle_ordering=False)
    assert full.stats.obstacles_evaluated == 2
    assert full.cost == pytest.approx(plan.cost)
    assert not collisions(k, plan, s.robot.radius)


def test_taboo_zone_changes_the_placement() -> None:
    zone = TabooZone("carpet", rect(7.0, 1.9, 9.6, 4.1))
    s = corridor_world(taboo=[zone], goal=Pose(10.8, 1.0, 0.0), push_cost=2.0)
    namo, k = plan_for(s, "namo")
    snamo, _ = plan_for(s, "snamo")
    assert namo.found and snamo.found
    assert final_footprint(k, namo).intersects(zone.polygon)
    fp = final_footprint(k, snamo)
    assert fp.intersection(zone.polygon).area < 1e-6
    assert snamo.cost > namo.cost  # social placement pays more
    assert not collisions(k, snamo, s.robot.radius)


def test_class_off_the_white_list_is_never_pushed() -> None:
    s = corridor_world(cls="chair")
    snamo, _ = plan_for(s, "snamo")
    assert not snamo.found  # no other route: S-NAMO gives up rather than move it
    namo, _ = plan_for(s, "namo")
    assert namo.found and namo.obstacle_id == "box_1"


def test_class_off_the_white_list_detour() -> None:
    # A second, longer corridor exists: S-NAMO takes it instead of moving the chair.
    walls = [Wall("b0", rect(5.0, 0.0, 7.0, 2.3)), Wall("b1", rect(5.0, 3.7, 7.0, 4.8))]
    obstacles = [Obstacle("chair_1", "chair", rect(5.5, 2.5, 6.5, 3.5))]
    s = make_scenario(
        (12.0, 6.0), walls, obstacles, start=Pose(2.0, 3.0, 0.0), goals=(Pose(10.0, 1.5, 0.0),)
    )
    snamo, k = plan_for(s, "snamo")
    assert snamo.is_transit_only
    namo, _ = plan_for(s, "namo")
    assert namo.obstacle_id == "chair_1"  # plain NAMO: a push is shorter
    assert namo.cost < snamo.cost
    assert not collisions(k, snamo, s.robot.radius)


def test_unknown_obstacle_too_close_gets_an_observation_component() -> None:
    sem = SensorSpec(0.7, 2.0, math.radians(100))
    s = corridor_world(start=Pose(4.85, 3.0, 0.0), semantic=sem)
    plan, k = plan_for(s, "snamo", identified=False)
    assert plan.found and plan.obstacle_id == "box_1"
    c0 = plan.component(Kind.OBSERVATION)
    assert c0 is not None and c0.length > 0.0
    assert plan.components[0].kind == Kind.OBSERVATION
    x, y = c0.end
    assert sees_whole(k.obstacles["box_1"].polygon, x, y, c0.end_yaw, sem)
    # From the start it cannot: too close for the semantic sensor's minimum range.
    assert Point(4.85, 3.0).distance(k.obstacles["box_1"].polygon) < sem.min_range
    # The detour costs something: identified, the same box needs none.
    known, _ = plan_for(s, "snamo", identified=True)
    assert known.component(Kind.OBSERVATION) is None
    assert plan.cost > known.cost + 0.1
    # And it is the cheapest observation there is (independent reference).
    assert abs(plan.cost - reference_for(s, k, social=True).cost) <= REF_TOL
    assert not collisions(k, plan, s.robot.radius)
    # NAMO does not look first.
    namo, _ = plan_for(s, "namo", identified=False)
    assert namo.found and namo.component(Kind.OBSERVATION) is None


def test_unknown_obstacle_seen_on_the_way_splits_c1() -> None:
    sem = SensorSpec(0.0, 3.0, math.radians(120))
    s = corridor_world(semantic=sem)
    plan, k = plan_for(s, "snamo", identified=False)
    c0 = plan.component(Kind.OBSERVATION)
    assert c0 is not None
    assert sees_whole(k.obstacles["box_1"].polygon, *c0.end, c0.end_yaw, sem)
    known, _ = plan_for(s, "snamo", identified=True)
    # Splitting c1 costs nothing: same total as when the box is already identified.
    assert plan.cost == pytest.approx(known.cost)


def test_goal_covered_by_a_box_moves_it_off() -> None:
    goal = Pose(4.0, 3.0, 0.0)
    obstacles = [Obstacle("box_1", "box", rect(3.5, 2.5, 4.5, 3.5))]
    s = make_scenario((8.0, 6.0), obstacles=obstacles, start=Pose(1.0, 3.0, 0.0), goals=(goal,))
    plan, k = plan_for(s)
    assert plan.found and plan.obstacle_id == "box_1"
    fp = final_footprint(k, plan)
    assert fp.distance(Point(goal.x, goal.y)) >= s.robot.radius - 1e-3
    assert not collisions(k, plan, s.robot.radius)
    nav, _ = plan_for(s, "navigation")
    assert not nav.found


def test_time_budget_returns_best_so_far_flagged() -> None:
    # A spent budget (1 ns) is checked before the first obstacle: nothing is evaluated,
    # no plan exists without moving the box, and the answer says why (counts, no clock).
    s = corridor_world(time_budget_s=1e-9)
    plan, _ = plan_for(s, "snamo", expansion_budget=None, **EXHAUSTIVE)
    assert plan.timed_out and not plan.found
    assert "time budget" in plan.reason
    assert plan.stats.obstacles_evaluated == 0 and plan.stats.c3_searches == 0
    roomy, _ = plan_for(corridor_world(time_budget_s=60.0), "snamo", **EXHAUSTIVE)
    assert roomy.found and not roomy.timed_out


class TickClock:
    """A fake clock: every read advances one second (the planner's ``clock``)."""

    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        self.t += 1.0
        return self.t


def test_time_budget_is_honoured_on_the_planners_clock() -> None:
    # Deterministic: the budget counts clock reads (one per check), not measured time.
    s = corridor_world()
    k = knowledge_of(s)
    done = -1
    for budget in (0.5, 2.5, 3.5, 5.5):
        planner = make_planner("snamo", s, time_budget_s=budget, **EXHAUSTIVE)
        planner.clock = TickClock()  # type: ignore[attr-defined]
        plan = planner.make_plan(k, s.robot.start, s.robot.goals[0])
        assert plan.timed_out and "time budget" in plan.reason, (budget, str(plan))
        assert not plan.found  # the only plan moves the box: not reached in time
        assert plan.stats.actions_evaluated >= done  # more budget, more work
        done = plan.stats.actions_evaluated
    unbounded, _ = plan_for(s, "snamo", **EXHAUSTIVE)
    assert done < unbounded.stats.actions_evaluated
    planner = make_planner("snamo", s, time_budget_s=1e6, **EXHAUSTIVE)
    planner.clock = TickClock()  # type: ignore[attr-defined]
    plan = planner.make_plan(k, s.robot.start, s.robot.goals[0])
    assert not plan.timed_out and plan.cost == pytest.approx(unbounded.cost)


def test_planner_specs_name_ablations() -> None:
    from snamo.planners import parse_planner_spec

    assert parse_planner_spec("snamo") == ("snamo", {})
    name, settings = parse_planner_spec("snamo:opening_filter=false:push_cost=2")
    assert name == "snamo" and settings == {"opening_filter": False, "push_cost": 2.0}
    for bad in ("astar", "snamo:opening_filter", "snamo:nope=1", "snamo:cost_bound=maybe"):
        with pytest.raises(ValueError):
            parse_planner_spec(bad)
    s = corridor_world()
    p = make_planner("snamo:social_placement=false", s)
    assert not p.config.social_placement and p.config.social_movability


def test_config_for_accepts_specs() -> None:
    from snamo.planners.config import config_for

    cfg = config_for("namo:max_moves=2:opening_filter=off", corridor_world())
    assert cfg.name == "namo" and cfg.max_moves == 2 and not cfg.opening_filter
    assert not cfg.social_placement  # the variant's own settings stay
    assert config_for("snamo:max_moves=2", max_moves=1).max_moves == 1  # overrides win


def test_the_goal_attaches_in_the_grid_with_the_obstacle_moved() -> None:
    """A box in a doorway, the goal just beyond it. Pushed 1.00 m east the box ends
    0.24 m from the goal (clear of the robot there), but it covers the goal's nearest
    free cell of the grid *without* it; the next nearest is free and clear, so c3
    exists (docs/design.md: end points attach in the grid the path is planned in).
    Found by the reference oracle (small_world(527305, 3)), reduced by hand."""
    walls = [Wall("w0", rect(2.07, 0.0, 2.22, 0.9)), Wall("w1", rect(2.07, 1.73, 2.22, 3.0))]
    s = make_scenario(
        (4.0, 3.0),
        walls,
        [Obstacle("box_1", "box", rect(2.34, 0.96, 2.58, 1.44))],
        start=Pose(1.07, 2.5, 0.0),
        goals=(Pose(3.10, 1.07, 0.0),),
        radius=0.2,
        push_cost=2.0,
    )
    plan, k = plan_for(s, "namo", opening_filter=False)
    ref = reference_for(s, k, social=False)
    assert ref.found and ref.distance == pytest.approx(1.0)
    assert plan.found and plan.push_distance == pytest.approx(1.0), str(plan)
    assert abs(plan.cost - ref.cost) <= REF_TOL
    assert not collisions(k, plan, s.robot.radius)


# -- pulls ---------------------------------------------------------------------------------
def dead_end(push_only: tuple[str, ...] = (), cls: str = "cart", **kw) -> Scenario:
    """A 1.2 m alcove north of a room, closed at its back; a 1 m cart fills its mouth and
    the goal is at its back. A push only drives the cart deeper (it would end on the goal
    or leave the robot behind it, and both side edges face the alcove's walls); pulling
    it out into the room, then walking round it, is the only way in."""
    walls = [
        Wall("alcove_w", rect(0.0, 3.5, 3.0, 6.5)),
        Wall("alcove_e", rect(4.2, 3.5, 8.0, 6.5)),
    ]
    cart = Obstacle("cart_1", cls, rect(3.1, 3.7, 4.1, 4.3))
    return make_scenario(
        (8.0, 6.5),
        walls,
        [cart],
        start=Pose(1.0, 1.0, 0.0),
        goals=(Pose(3.6, 5.9, math.pi / 2),),
        movable=("box", "cart"),
        push_only=push_only,
        **kw,
    )


@pytest.mark.parametrize("name", ["namo", "snamo"])
def test_a_cart_is_pulled_out_of_a_dead_end(name: str) -> None:
    s = dead_end()
    plan, k = plan_for(s, name)
    assert plan.found and plan.obstacle_id == "cart_1", plan
    assert plan.action is not None and plan.action.mode == "pull"
    assert plan.action.direction == pytest.approx((0.0, -1.0))
    # Out far enough to walk round it, not so far that the robot backs into the wall.
    assert 1.6 <= plan.push_distance <= 2.9
    assert [c.kind for c in plan.components] == [Kind.TRANSIT, Kind.PUSH, Kind.TRANSIT_AFTER]
    assert not collisions(k, plan, s.robot.radius)
    assert abs(plan.cost - reference_for(s, k, social=name == "snamo").cost) <= REF_TOL
    assert not plan_for(s, "navigation")[0].found


@pytest.mark.parametrize("name", ["namo", "snamo"])
def test_a_push_only_cart_stays_in_the_dead_end(name: str) -> None:
    s = dead_end(push_only=("cart",))
    plan, k = plan_for(s, name)
    assert not plan.found, plan
    assert not reference_for(s, k, social=name == "snamo").found


def test_an_unidentified_cart_is_never_pulled() -> None:
    # Pulls need an identified class that is not push-only (docs/design.md).
    s = dead_end()
    for name in ("namo", "snamo"):
        plan, _ = plan_for(s, name, identified=False)
        assert not plan.found, (name, plan)


def test_a_run_pulls_the_cart_and_reaches_the_goal() -> None:
    res = run_scenario(dead_end(), "snamo")
    g = res.report.goals[0]
    assert g.reached and g.pushes >= 1
    (m,) = g.moved
    assert m.id == "cart_1" and m.dy < -1.5 and abs(m.dx) < 1e-6
    assert res.report.totals()["taboo_intrusions"] == 0
