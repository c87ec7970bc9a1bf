"""A box is never stranded in a taboo zone (issue 19, item 5)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import shapely

from snamo import load_scenario
from snamo.geometry import Pose
from snamo.planners import make_planner
from snamo.planners.lookahead import enters_a_zone, needs_look
from snamo.planners.plan import Kind
from snamo.planners.social import TabooLayer
from snamo.scenario.model import Scenario, SensorSpec
from snamo.sim import run_scenario
from snamo.sim.planning import plan_once
from snamo.sim.simulator import SimOptions
from snamo.world.world import Obstacle, TabooZone, Wall
from worlds import knowledge_of, make_scenario, rect

NO_DIAG = SimOptions(diagnose=False)


def test_a_step_limit_in_the_middle_of_a_push_finishes_the_push() -> None:
    """S-NAMO's first push of the two-room world takes its box out of the bottom doorway
    zone. A step limit that falls while the box is still in the zone lets the push end
    (bounded: its remaining steps) before the goal stops: the box is left out of the
    zone, as planned, and the goal fails on its limit."""
    s = load_scenario()
    full = run_scenario(s, "snamo", options=NO_DIAG)
    steps = [st for st in full.trace.steps if st.goal == 0 and st.action != "idle"]
    pushing = [i for i, st in enumerate(steps) if st.pushed is not None]
    first, last = pushing[0], pushing[-1]
    assert last - first > 6
    for limit in (first + 1, (first + last) // 2, last):
        res = run_scenario(s, "snamo", options=SimOptions(diagnose=False, max_steps_per_goal=limit))
        g = res.report.goals[0]
        assert not g.reached and g.failure == f"step limit ({limit}) reached"
        assert g.steps == last + 1  # the push's last step, not one more
        assert g.taboo_intrusions == 0 and g.taboo_intrusion_area == 0.0, limit
        oid = steps[first].pushed
        assert res.truth.obstacles[oid].polygon.equals_exact(steps[last].truth[oid], 1e-9)


def test_snamo_does_not_strand_a_box_in_the_corridor_for_the_second_goal_alone() -> None:
    """The two-room world with only its second goal: the cheapest optimistic plan pushes
    the bottom box 4 m north through the all-taboo corridor, into space not seen yet
    (where the second box is). S-NAMO first needs that end placement observed, which no
    look can do cheaply, so it pushes the box east out of the doorway zone instead (the
    push stays in the zone the box was in), and reaches the goal with no intrusion."""
    s = load_scenario()
    s = replace(s, robots=(replace(s.robot, goals=s.robot.goals[1:]),))
    res = run_scenario(s, "snamo", options=NO_DIAG)
    g = res.report.goals[0]
    assert g.reached and g.taboo_intrusions == 0
    assert "push blocked" not in g.replan_reasons
    first = res.trace.plans[0].plan
    assert first.obstacle_id == "movable_box" and first.action is not None
    assert first.action.direction[0] > 0.9  # east, not north


def corridor_world() -> Scenario:
    """A start room (x < 1.5), a 1 m corridor blocked by a box, a taboo zone across the
    corridor to its end (x = 6), a room beyond it with the goal and a pillar (a wall)
    1.6 m beyond the corridor: the only plan pushes the box through the zone into the
    room, about 4.7 m, and an obstacle met in the near part of its end placement would
    stop the box in the zone (no push on through,
    :func:`~snamo.planners.lookahead.recoverable`). The geometric cone is long and
    narrow (8 m, 9 degrees): from ``q_manip`` and the poses of the push before the box
    enters the zone, the box's end placement is too wide to fit it; from the start
    room, looking east, it fits."""
    walls = [
        Wall("s", rect(1.5, 0.0, 6.0, 1.5)),
        Wall("n", rect(1.5, 2.5, 6.0, 4.0)),
        Wall("pillar", rect(7.6, 1.5, 7.9, 2.5)),
    ]
    box = Obstacle("b", "box", rect(2.0, 1.6, 2.8, 2.4))
    zone = TabooZone("z", rect(3.5, 1.5, 6.0, 2.5))
    return make_scenario(
        (9.0, 4.0), walls, [box], [zone],
        start=Pose(1.0, 2.0, math.pi), goals=(Pose(8.0, 3.5, 0.0),), radius=0.3,
        knows="walls", geometric=SensorSpec(0.0, 8.0, math.radians(9)),
    )  # fmt: skip


def test_a_push_into_a_zone_over_unseen_space_gets_a_look_first() -> None:
    s = corridor_world()
    k = knowledge_of(s)
    k.knew_every_obstacle = False  # the robot knows the walls and what it saw
    k.looks = [(1.0, 2.0, math.pi)]  # looking back: nothing east of the box seen
    box = k.obstacles["b"].polygon
    taboo = TabooLayer(k.taboo_zones)
    assert enters_a_zone(taboo, box, 3.0, 0.0)
    assert not enters_a_zone(taboo, box, 0.5, 0.0)
    assert needs_look(k, taboo, s.robot.geometric, box, 3.0, 0.0, 0.1) is not None
    assert needs_look(k, taboo, s.robot.geometric, box, 0.5, 0.0, 0.1) is None
    plan = make_planner("snamo", s).make_plan(k, s.robot.start, s.robot.goals[0])
    assert plan.found and plan.obstacle_id == "b"
    assert plan.components[0].kind == Kind.OBSERVATION  # a look at where the box ends
    end = shapely.transform(box, lambda c: c + (plan.push_distance, 0.0))
    look = plan.components[0]
    x, y = look.points[-1]
    assert needs_look(
        replace(k, looks=[*k.looks, (float(x), float(y), float(look.end_yaw))]),
        taboo, s.robot.geometric, box, plan.push_distance, 0.0, 0.1,
    ) is None  # fmt: skip
    assert TabooLayer(k.taboo_zones).intrusion_area(end) == 0.0
    # Seen from where it stands (looking east), no look is needed; NAMO never looks.
    k.looks = [(0.4, 2.0, 0.0)]
    seen = make_planner("snamo", s).make_plan(k, s.robot.start, s.robot.goals[0])
    assert seen.found and seen.components[0].kind != Kind.OBSERVATION
    assert seen.cost <= plan.cost  # the look is a turn on the way: it costs no more
    k.looks = [(1.0, 2.0, math.pi)]
    namo = make_planner("namo", s).make_plan(k, s.robot.start, s.robot.goals[0])
    assert all(c.kind != Kind.OBSERVATION for c in namo.components)


def test_a_robust_push_through_a_zone_needs_what_it_sweeps_there_observed() -> None:
    """Robust planning's rule for a push through a zone (``needs_look(sweep=True)``): the
    end placement seen (a look all round, 1 m, beside it) is enough for the plain rule,
    not for the robust one, which needs what the box sweeps while in the zone seen too
    (from x 3.5 on: 1.9 m from the look, out of its reach). Seen from the zone's middle
    as well, both rules are satisfied."""
    s = corridor_world()
    k = knowledge_of(s)
    k.knew_every_obstacle = False
    box = k.obstacles["b"].polygon
    taboo = TabooLayer(k.taboo_zones)
    ring = SensorSpec(0.0, 1.0, 2.0 * math.pi)
    k.looks = [(5.4, 2.0, 0.0)]  # the end placement (x 5.0..5.8) whole, the zone not
    assert needs_look(k, taboo, ring, box, 3.0, 0.0, 0.1) is None
    missing = needs_look(k, taboo, ring, box, 3.0, 0.0, 0.1, sweep=True)
    assert missing is not None
    assert missing[:, 0].min() < 4.4 and missing[:, 0].max() <= 5.0 + 1e-9  # in the zone
    k.looks = [(5.4, 2.0, 0.0), (4.0, 2.0, 0.0), (3.2, 2.0, 0.0)]
    assert needs_look(k, taboo, ring, box, 3.0, 0.0, 0.1, sweep=True) is None
    # a push that enters no zone needs nothing, with either rule
    k.looks = []
    assert needs_look(k, taboo, ring, box, 0.5, 0.0, 0.1, sweep=True) is None


# -- the study's worlds that ended goals with a box stranded in a zone (issue 19) --------
STUDY = Path(__file__).parent / "data" / "study"


def test_study_world_16_does_not_push_the_doorway_box_blind_into_the_next_zone() -> None:
    """gen-r8-o50-15x15-s0-16 (docs/benchmarks.md's study): box_1 fills a doorway (in its
    zone), push-only, and the only plan to goal 1 pushes it 2.95 m north through the next
    doorway's zone into space no look can see first. It used to be pushed anyway (a risk
    weight), met table_1 on the way and was left in the zones for both goals. Now that
    push is no plan: the box stays where it was, and no goal ends with an intrusion (in
    the true world S-NAMO has no plan to either goal: both fail). The look when stuck is
    off here: this test is about the push rule, and its five looks (each ending in a
    no-plan search of this 15 x 15 m world) would make it 50 s instead of 11 s; the looks
    on the study worlds are the study's (0 intrusions on all 200) and
    tests/test_stuck_look.py's."""
    s = load_scenario(STUDY / "gen-r8-o50-15x15-s0-16.yaml")
    res = run_scenario(s, "snamo:look_when_stuck=false", options=NO_DIAG)
    before = s.world.obstacles["box_1"].polygon
    assert res.truth.obstacles["box_1"].polygon.equals_exact(before, 1e-9)
    for g in res.report.goals:
        assert g.taboo_intrusions == 0 and "push blocked" not in g.replan_reasons, g.index


def test_study_world_33_does_not_strand_the_doorway_box() -> None:
    """gen-r8-o50-15x15-s0-33, goal 1 (its first 520 steps: past the point where the old
    rules pushed box_3 west out of its doorway over unseen space, met box_15 after 5 cm
    and left it in the zone): the push is not planned blind, box_3 is not moved, and the
    goal has no intrusion."""
    s = load_scenario(STUDY / "gen-r8-o50-15x15-s0-33.yaml")
    s = replace(s, robots=(replace(s.robot, goals=s.robot.goals[:1]),))
    res = run_scenario(s, "snamo", options=SimOptions(diagnose=False, max_steps_per_goal=520))
    g = res.report.goals[0]
    assert g.steps >= 500 and g.taboo_intrusions == 0 and g.pushes == 0
    assert "push blocked" not in g.replan_reasons
    before = s.world.obstacles["box_3"].polygon
    assert res.truth.obstacles["box_3"].polygon.equals_exact(before, 1e-9)


def test_the_executor_stops_a_push_before_it_enters_a_zone_over_unobserved_space() -> None:
    """The executor's side of the rule: a plan made as if the robot had seen where the
    box ends (looks it never makes: here its sensing records none) is stopped before the
    step that would carry the box into the zone (``unobserved placement``), the box
    pushed up to the zone's border and still out of it."""
    from snamo.sim.report import GoalReport
    from snamo.sim.simulator import GoalState, Simulation

    s = corridor_world()
    sim = Simulation(s, "snamo", options=NO_DIAG)
    goal = s.robot.goals[0]
    sim.knowledge.obstacles = dict(knowledge_of(s).obstacles)  # the box, identified
    k = sim.knowledge.copy()
    k.looks = [(1.0, 2.0, 0.0)]  # from the back of the start room, east: it sees the end
    sim.knowledge.looks = []
    sim.knowledge.note_look = lambda x, y, yaw: None  # type: ignore[method-assign]
    g = GoalState(GoalReport(0, [goal.x, goal.y, 0.0]))
    ex = plan_once(sim, 0, goal, "start", g, knowledge=k)
    assert ex.plan.found and ex.plan.obstacle_id == "b"
    assert ex.plan.components[0].kind != Kind.OBSERVATION  # no look planned: "seen"
    why = None
    while why is None and not ex.done:
        why = sim.step_once(0, ex, g, None)
    assert why == "unobserved placement"
    box = sim.truth.obstacles["b"].polygon
    assert TabooLayer(s.world.taboo_zones).intrusion_area(box) == 0.0
    assert 3.4 < box.bounds[2] <= 3.5 + 1e-6  # pushed up to the zone's border


# -- a push on through: an unknown obstacle in the unseen end cannot strand the box ----
def push_on_world(zone_x1: float = 4.0, blocker: bool = False) -> Scenario:
    """A start room (x < 1.5), a 1 m corridor to x = 6 blocked by a box (x 2.0 to 2.8), a
    taboo zone across the corridor from x = 3.5 to ``zone_x1``, a room beyond with the
    goal: the only plan pushes the box 5 m east, through the zone into the room. The
    geometric cone reaches 2.5 m: when the box enters the zone, the robot sees up to
    x = 4.9 (the part of the sweep where an obstacle would stop the box in the zone),
    not where the box ends (x 7.0 to 7.8), and no look can see that first.
    ``blocker``: a cabinet the robot does not know stands where the box would end."""
    walls = [Wall("s", rect(1.5, 0.0, 6.0, 1.5)), Wall("n", rect(1.5, 2.5, 6.0, 4.0))]
    obstacles = [Obstacle("b", "box", rect(2.0, 1.6, 2.8, 2.4))]
    if blocker:
        obstacles.append(Obstacle("c", "cabinet", rect(7.3, 1.5, 7.9, 2.5)))
    zone = TabooZone("z", rect(3.5, 1.5, zone_x1, 2.5))
    return make_scenario(
        (10.0, 4.0), walls, obstacles, [zone],
        start=Pose(1.0, 2.0, 0.0), goals=(Pose(8.5, 3.5, 0.0),), radius=0.3,
        knows="walls", geometric=SensorSpec(0.0, 2.5, math.pi),
    )  # fmt: skip


def test_a_push_whose_unseen_end_can_only_stop_it_beyond_the_zone_needs_no_look() -> None:
    """The end placement is unobserved when the box enters the zone, but an obstacle
    anywhere on the unseen part of the sweep would be met (or seen) only after the box
    left the zone (at 2.0 m of push; the unseen part begins at x = 4.9, met at 2.1 m):
    the push is planned, with no look. With the zone reaching the corridor's end
    (x = 6), the unseen part is met before the box is out of the zone: that push stays
    blind, no plan."""
    for zone_x1, plannable in ((4.0, True), (6.0, False)):
        s = push_on_world(zone_x1)
        k = knowledge_of(s)
        k.knew_every_obstacle = False
        k.looks = [(1.0, 2.0, 0.0)]
        box = k.obstacles["b"].polygon
        taboo = TabooLayer(k.taboo_zones)
        sensor = s.robot.geometric
        assert needs_look(k, taboo, sensor, box, 5.0, 0.0, 0.1) is not None  # unseen end
        q = (1.7, 2.0, 0.0)  # q_manip, facing the box
        left = needs_look(k, taboo, sensor, box, 5.0, 0.0, 0.1, q, 0.1)
        assert (left is None) == plannable, zone_x1
        plan = make_planner("snamo", s).make_plan(k, s.robot.start, s.robot.goals[0])
        assert plan.found == plannable, zone_x1
        if plannable:
            assert plan.obstacle_id == "b" and plan.push_distance >= 4.5
            assert all(c.kind != Kind.OBSERVATION for c in plan.components)


def test_a_push_stopped_beyond_the_zone_by_what_it_sees_there_strands_nothing() -> None:
    """Run: with the room free, the box is pushed through the zone and the goal reached;
    with an unknown cabinet where the box would end, the robot sees it only after the
    box left the zone, the push stops there (``push blocked``), and the box is out of
    the zone: no goal ends with an intrusion."""
    free = run_scenario(push_on_world(), "snamo", options=NO_DIAG).report.goals[0]
    assert free.reached and free.taboo_intrusions == 0 and free.pushes == 1
    res = run_scenario(push_on_world(blocker=True), "snamo", options=NO_DIAG)
    g = res.report.goals[0]
    assert g.pushes >= 1 and g.replan_reasons.get("push blocked", 0) >= 1
    assert g.taboo_intrusions == 0
    box = res.truth.obstacles["b"].polygon
    assert box.bounds[0] >= 4.0 and TabooLayer(res.truth.taboo_zones).intrusion_area(box) == 0.0
