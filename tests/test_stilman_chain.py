"""Chain pushes (issue 21): a pushed obstacle pushes the movable obstacles it meets
ahead of it, by one world rule (:mod:`snamo.world.chain`) shared by ``stilman``'s
manipulation search (:mod:`snamo.planners.stilman.chain`) and the exact executor
(:mod:`snamo.sim.chain_step`).

- ``tests/data/stilman/chain_push.yaml`` (a trimmed copy of
  ``gen-r3-o10-8x8-s0-16.yaml``'s second goal): box_2 must be pushed 0.843 m into the
  goal's room and box_3, which the robot cannot reach, stops it at about 0.839 m.
  With chain pushes the plan pushes box_3 ahead of box_2 and the run reaches the goal
  with box_3 where the plan put it; without them there is no plan.
- The rule's geometry on random boxes in a line: no two bodies overlap after a step,
  no body moves farther than the step, and a step cut in parts (the simulator's step
  against the planner's) moves every body to the same place.
- The promises on a chained body: the placement promise when a push ends, and the
  movability promise (never push, even by another obstacle, what is not identified).
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely import affinity
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

import snamo.planners.stilman as stilman_mod
import snamo.planners.stilman.chain as chain
from snamo.geometry import CONTACT_TOL, Pose
from snamo.importers import load_any
from snamo.planners import make_planner
from snamo.planners.plan import Action, Kind, Plan
from snamo.planners.stilman import StilmanPlanner
from snamo.scenario.model import SensorSpec
from snamo.sim import promises, run_scenario
from snamo.sim.chain_step import chain_push_step
from snamo.sim.held_steps import push_ended
from snamo.sim.motion import Motion
from snamo.sim.promises import PromiseViolation
from snamo.sim.report import GoalReport
from snamo.sim.simulator import GoalState, SimOptions, Simulation
from snamo.sim.validity import Exec, not_pushable, remaining_collides
from snamo.world.chain import BOUNDS, CHAIN_GAP, chain_push, known_chain_push
from snamo.world.world import Obstacle, TabooZone, Wall
from worlds import make_scenario, rect, three_crates_in_a_corridor, truth_of

DATA = Path(__file__).parent / "data" / "stilman"
BUDGET = 2_000_000


def _plan(s, budget: int = BUDGET) -> Plan:  # type: ignore[no-untyped-def]
    p = make_planner("stilman", s, expansion_budget=budget)
    return p.make_plan(truth_of(s), s.robot.start, s.robot.goals[0])


# -- the scenario -------------------------------------------------------------------------


def test_a_chain_push_finds_the_plan() -> None:
    plan = _plan(load_any(DATA / "chain_push.yaml"))
    assert plan.found and not plan.timed_out, plan.reason
    assert plan.obstacle_id == "box_2" and plan.action is not None
    assert plan.action.chained == ("box_3",)


def test_a_chained_body_left_touching_lets_the_pusher_be_pushed_again() -> None:
    """gen-r3-o10-8x8-s0-8.yaml#1 (issue 21): box_1 must be pushed south, pushing bin_1
    ahead of it, then west along its contact with bin_1; a chain push that left the two
    overlapping by more than the contact tolerance blocked that push (no plan)."""
    plan = _plan(load_any(DATA / "chain_then_push.yaml"))
    assert plan.found and not plan.timed_out, plan.reason
    moves = []
    p: Plan | None = plan
    while p is not None and p.action is not None:
        moves.append((p.obstacle_id, p.action.chained))
        p = p.follow_up
    assert ("box_1", ("bin_1",)) in moves
    assert moves[-1][0] == "box_1" and moves.index(("box_1", ("bin_1",))) < len(moves) - 1


def test_without_chain_pushes_there_is_no_plan(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(chain, "CHAIN_PUSH", False)
    plan = _plan(load_any(DATA / "chain_push.yaml"))
    assert not plan.found and not plan.timed_out, plan.reason


def test_the_run_executes_the_planned_chain_push(monkeypatch: pytest.MonkeyPatch) -> None:
    """The run reaches the goal by the chain push, and box_3 ends where the plan that
    pushed it put it (every transfer the run's plans chose, spied on)."""
    s = load_any(DATA / "chain_push.yaml")
    chosen: list[tuple[Polygon, Polygon]] = []
    real = StilmanPlanner._move

    def spy(self, index, k, q, o, t, *rest):  # type: ignore[no-untyped-def]
        for cid, poly in t.chained:
            chosen.append((index.geoms[index.obstacle_index(cid)], poly))
        return real(self, index, k, q, o, t, *rest)

    monkeypatch.setattr(StilmanPlanner, "_move", spy)
    res = run_scenario(s, "stilman", options=SimOptions(diagnose=False), expansion_budget=BUDGET)
    g = res.report.goals[0]
    assert g.reached, g.failure
    assert [m.id for m in g.moved] == ["box_2", "box_3"] and g.obstacles_moved == 2
    assert g.failed_pushes == 0
    assert chosen, "no plan pushed box_3"
    # the plan moved box_3's known outline (partly seen) by this; the run, its truth
    (was, planned) = chosen[-1]
    ran = res.truth.obstacles["box_3"].polygon
    start = s.world.obstacles["box_3"].polygon
    want = (planned.centroid.x - was.centroid.x, planned.centroid.y - was.centroid.y)
    got = (ran.centroid.x - start.centroid.x, ran.centroid.y - start.centroid.y)
    assert got == pytest.approx(want, abs=1e-9)
    assert ran.centroid.x < start.centroid.x  # pushed west, ahead of box_2


# -- the rule's geometry ------------------------------------------------------------------


def _line_world(
    widths: list[float], gaps: list[float], chainable: int, turns: list[float] | None = None
) -> tuple[dict[str, Polygon], set[str]]:
    """Boxes in a line along +x (each turned by ``turns`` degrees about its centre):
    ``held`` first, then the others, their boxes ``gaps`` apart; the first
    ``chainable`` of the others may be pushed."""
    polys: dict[str, Polygon] = {}
    x = 0.0
    turns = turns or [0.0] * len(widths)
    for i, (w, gap, a) in enumerate(zip(widths, [0.0, *gaps], turns, strict=False)):
        p = affinity.rotate(rect(0.0, 0.0, w, 1.0), a, origin="centroid")
        p = shapely.transform(p, lambda c, dx=x + gap - p.bounds[0]: c + (dx, 0.0))
        polys["held" if i == 0 else f"b{i}"] = p
        x = p.bounds[2]
    return polys, {f"b{i}" for i in range(1, chainable + 1)}


def _step(
    polys: dict[str, Polygon], pushable: set[str], dx: float
) -> tuple[dict[str, Polygon], float]:
    """One step of ``held`` by dx under the rule; the bodies after it."""

    def hits(g: BaseGeometry) -> list[str]:
        return [n for n, p in polys.items() if n != "held" and shapely.intersects(g, p)]

    res = chain_push("held", dx, 0.0, polys.__getitem__, hits, pushable.__contains__,
                     (-100.0, -100.0, 100.0, 100.0))  # fmt: skip
    out = dict(polys)
    out["held"] = shapely.transform(polys["held"], lambda c: c + (res.length, 0.0))
    for n, d in res.pushed:
        out[n] = shapely.transform(polys[n], lambda c, d=d: c + (d, 0.0))
    assert BOUNDS not in res.blockers
    return out, res.length


@settings(derandomize=True, max_examples=60, deadline=None)
@given(
    widths=st.lists(st.floats(0.2, 1.0), min_size=2, max_size=4),
    gaps=st.lists(st.floats(0.0, 0.3), min_size=3, max_size=3),
    chainable=st.integers(0, 3),
    step=st.floats(0.01, 0.6),
    cut=st.floats(0.05, 0.95),
    turns=st.lists(st.floats(-40.0, 40.0), min_size=4, max_size=4),
)
def test_chain_steps_overlap_nothing_move_at_most_the_step_and_split_alike(
    widths: list[float],
    gaps: list[float],
    chainable: int,
    step: float,
    cut: float,
    turns: list[float],
) -> None:
    polys, pushable = _line_world(widths, gaps, chainable, turns)
    after, length = _step(polys, pushable, step)
    assert length <= step + 1e-12
    for n, p in after.items():
        moved = p.centroid.x - polys[n].centroid.x
        assert -1e-12 <= moved <= step + 1e-12, (n, moved)
    shrunk = {n: p.buffer(-CONTACT_TOL, join_style="mitre") for n, p in after.items()}
    moved = {"held"} | {n for n in after if not after[n].equals(polys[n])}
    for a in moved:  # the safety invariant of every moved body: shrunk, it meets nothing
        for b in after:
            assert a == b or not shapely.intersects(shrunk[a], after[b]), (a, b)
            # and two bodies of a chain never overlap (either may be pushed again along
            # their contact once the push ends)
            if a != b and b in moved:
                assert shapely.intersection(after[a], after[b]).area < 1e-12, (a, b)
    # the same step in two parts (another step length): the same end, where it is whole
    part, l1 = _step(polys, pushable, step * cut)
    if l1 >= step * cut - 1e-12:
        twice, l2 = _step(part, pushable, step * (1.0 - cut))
        assert l1 + l2 == pytest.approx(length, abs=1e-9)
        for n in after:
            assert shapely.hausdorff_distance(twice[n], after[n]) < 1e-9, n


def test_a_body_not_allowed_stops_the_chain_just_before_the_contact() -> None:
    polys, _ = _line_world([0.5, 0.5], [0.1], 0)
    after, length = _step(polys, set(), 0.3)
    assert length == pytest.approx(0.1 + CONTACT_TOL - CHAIN_GAP, abs=1e-9)
    assert after["b1"].equals(polys["b1"])


# -- the promises on a chained body -------------------------------------------------------


def _line_sim(spec: str, taboo: tuple[TabooZone, ...] = (), b_movable: bool = True) -> Simulation:
    """box A held by the robot (pushing east), box B 2 cm ahead of it."""
    obs = [
        Obstacle("A", "box", rect(3.0, 1.0, 4.0, 2.0)),
        Obstacle("B", "box", rect(4.02, 1.0, 5.0, 2.0), movable=b_movable),
    ]
    s = make_scenario((10.0, 3.0), (), obs, taboo, start=Pose(2.69, 1.5, 0.0),
                      goals=(Pose(8.0, 1.5, 0.0),), radius=0.3)  # fmt: skip
    return Simulation(s, spec)


def _exec(sim: Simulation) -> tuple[Exec, GoalState]:
    act = Action("A", 3, "push", (1.0, 0.0), Pose(2.69, 1.5, 0.0), 0.05, ("B",))
    ex = Exec(0, Plan([], obstacle_id="A", action=act), [])
    return ex, GoalState(GoalReport(0, [8.0, 1.5, 0.0]))


def test_the_executor_pushes_the_chained_body_ahead() -> None:
    sim = _line_sim("stilman")
    ex, g = _exec(sim)
    chain_push_step(sim, ex, g, "A", (2.74, 1.5), False, False)
    b = sim.truth.obstacles["B"].polygon
    # B joins CHAIN_GAP before the true contact (A then moves 0.05 m in all)
    assert b.bounds[0] == pytest.approx(4.02 + 0.05 - (0.02 - CHAIN_GAP), abs=1e-9)
    assert g.moved_ids == ["A", "B"] and ex.chain_moved == ["B"]
    assert sim.knowledge.obstacles["B"].polygon.equals(b)


def test_a_chained_body_ending_in_a_taboo_zone_breaks_the_placement_promise() -> None:
    zone = TabooZone("z", rect(4.5, 0.5, 6.0, 2.5))  # B is in it, A is not
    sim = _line_sim("stilman:social_movability=true:social_placement=true", (zone,))
    ex, _ = _exec(sim)
    ex.pushing = True
    push_ended(sim, ex, promises.END)  # nothing chained: A's end is fine
    ex.pushing, ex.chain_moved = True, ["B"]
    with pytest.raises(PromiseViolation, match="B"):
        push_ended(sim, ex, promises.END)


def test_chaining_an_unidentified_body_breaks_the_movability_promise() -> None:
    sim = _line_sim("stilman:social_movability=true:social_placement=true")
    k = sim.knowledge
    k.set_obstacle(replace(k.obstacles["B"], cls=None))
    ex, g = _exec(sim)
    with pytest.raises(PromiseViolation, match="B"):
        chain_push_step(sim, ex, g, "A", (2.74, 1.5), False, False)
    assert math.isclose(sim.truth.obstacles["B"].polygon.bounds[0], 4.02)


def test_a_chained_body_that_does_not_move_is_learned_fixed_not_the_held_one() -> None:
    sim = _line_sim("stilman", b_movable=False)
    sim.knowledge.set_obstacle(replace(sim.knowledge.obstacles["B"], blacklisted=False))
    ex, g = _exec(sim)
    for i in range(3):  # up to the contact, then stuck
        to = (2.69 + 0.01 * (i + 1), 1.5)
        action, _, events = chain_push_step(sim, ex, g, "A", to, False, False)
        if action == "failed-push":
            break
    assert action == "failed-push", events
    assert sim.knowledge.obstacles["B"].blacklisted
    assert not sim.knowledge.obstacles["A"].blacklisted
    assert math.isclose(sim.truth.obstacles["B"].polygon.bounds[0], 4.02)


def test_stilman_opens_the_held_doorway_of_the_failure_tests_by_a_chain_push() -> None:
    """``tests/test_failure_class.py``'s held doorway (box_b, out of the robot's reach,
    stops box_a 0.1 m in; no number of moves of the other actions opens it): box_a
    pushes box_b ahead of it, and the robot passes."""
    from test_failure_class import held_doorway

    g = run_scenario(held_doorway(), "stilman", options=SimOptions(diagnose=False)).report.goals[0]
    assert g.reached, g.failure
    assert [m.id for m in g.moved] == ["box_a", "box_b"] and g.failed_pushes == 0


def test_a_chain_push_pauses_for_a_person_beside_the_body_it_pushes_ahead() -> None:
    """People-aware acting (issue 22: no push moves an obstacle into a person's
    personal space; a push pauses while a person is near) holds for the bodies a chain
    push pushes ahead, not only for the held one: h1 stands 0.18 m from box_3, inside
    their personal space, where box_2's chain push would push box_3 6 cm closer."""
    import yaml

    from snamo.scenario.load import scenario_from_dict

    d = yaml.safe_load((DATA / "chain_push.yaml").read_text())
    d["humans"] = [{"id": "h1", "radius": 0.25, "start": [0.45, 5.2], "route": [], "speed": 1.0}]
    s = scenario_from_dict(d)
    sim = Simulation(s, "stilman", 0, SimOptions(max_steps_per_goal=400))
    b0 = sim.truth.obstacles["box_3"].polygon
    start_gap = b0.distance(shapely.Point(0.45, 5.2))
    gaps: list[float] = []

    def watch(gi: int, steps: int) -> None:
        h = sim.humans()[0]
        gaps.append(sim.truth.obstacles["box_3"].polygon.distance(shapely.Point(h.x, h.y)))

    res = sim.run(watch)
    assert gaps and min(gaps) >= start_gap - 1e-9  # box_3 never brought nearer to h1
    events = [e for s_ in res.trace.steps for e in (s_.events or ())]
    assert any("push paused for h1" in e for e in events)


def test_a_chain_push_longer_than_the_held_body_is_not_read_as_blocked() -> None:
    """gen-r3-o10-8x8-s0-46.yaml#1 with 3 bodies (issue 21): the robot, pushing A 1.5 m,
    crosses where B (ahead of A, pushed by it) is now; the validity check read that as a
    blocked push at every step (24 pushes of one step, 140 plans). Not blocked: B moves
    ahead; blocked when B is not in the chain."""
    sim = _line_sim("stilman")
    act = Action("A", 3, "push", (1.0, 0.0), Pose(2.69, 1.5, 0.0), 0.05, ("B",))
    push = Motion("push", 4.19, 1.5, 0.0, Kind.PUSH, "A")
    for pushing in (False, True):
        ex = Exec(0, Plan([], obstacle_id="A", action=act), [push], pushing=pushing)
        assert not remaining_collides(sim, ex)
    alone = replace(act, chained=())
    assert remaining_collides(sim, Exec(0, Plan([], obstacle_id="A", action=alone), [push]))


def test_a_second_pass_of_select_connect_finds_a_far_release(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """gen-r6-o30-12x12-s0-36.yaml#1 (issue 21): the plan pushes box_4 (box_3 ahead of
    it) farther than the first pass's three releases of it; one pass: no plan."""
    s = load_any(DATA / "far_release.yaml")
    plan = _plan(s)
    assert plan.found and not plan.timed_out, plan.reason
    assert plan.obstacle_id == "box_4" and plan.action is not None
    assert plan.action.chained == ("box_3",) and plan.push_distance > 2.5 + 1e-9
    monkeypatch.setattr(stilman_mod, "TRANSFERS_PER_OBSTACLE", (3,))
    assert not _plan(s).found


def _corridor_of_three() -> object:
    """Three crates in a 1.4 m corridor (tests/test_simulation.py's world), crate_1
    already pulled out, the robot behind crate_2: crate_2, pushed east, meets crate_3
    after 1.4 m, and the two stop where crate_3 meets the world's east bound."""
    return three_crates_in_a_corridor(5.1, Pose(9.19, 3.0, 0.0))


def test_a_chain_push_to_its_limit_is_planned_where_the_executor_stops_it() -> None:
    """The planner's push steps meet the chain rule's answer: a plain step that ends
    within ``CHAIN_GAP`` of a body (by the true footprints) is the rule's step, which
    joins the body ``CHAIN_GAP`` before the contact, as the executor does, whatever the
    step lengths. Before, crate_3 joined at the step's end, 0.1 mm later, so the push
    to crate_3's stop at the bound was planned 0.1 mm longer than the rule allows: the
    executor's validity check read it as blocked at its first step, and the goal was
    lost. The plan's push is the rule's own length, and the run executes it."""
    s = _corridor_of_three()
    plan = _plan(s)
    assert plan.found and plan.obstacle_id == "crate_2"
    assert plan.action is not None and plan.action.chained == ("crate_3",)
    k = truth_of(s)
    limit = known_chain_push(k, "crate_2", ("crate_3",), 6.0, 0.0)  # the executor's rule
    assert limit.blockers == ("wall:east",)
    assert plan.push_distance == pytest.approx(limit.length, abs=1e-9)
    res = run_scenario(s, "stilman", options=SimOptions(diagnose=False))
    g = res.report.goals[0]
    assert g.reached and g.failed_pushes == 0 and "push blocked" not in g.replan_reasons


def _two_boxes_unseen() -> object:
    """A 1.4 m corridor closed by two push-only boxes in a row, box_b 0.3 m past box_a;
    the goal lies past the corridor's east end. The robot, starting in the west room,
    knows the walls only: its geometric sensor (6 m) sees both boxes, its semantic one
    (3 m) identifies neither from the start, box_b only from near box_a's grasp."""
    walls = [Wall("block_s", rect(4.0, 0.0, 9.0, 2.3)), Wall("block_n", rect(4.0, 3.7, 9.0, 6.0))]
    obstacles = [
        Obstacle("box_a", "box", rect(4.5, 2.5, 5.5, 3.5)),
        Obstacle("box_b", "box", rect(5.8, 2.5, 6.8, 3.5)),
    ]
    return make_scenario(
        (13.0, 6.0), walls, obstacles, start=Pose(1.5, 3.0, 0.0), goals=(Pose(11.5, 1.5, 0.0),),
        movable=("box",), push_only=("box",), knows="walls",
        semantic=SensorSpec(0.0, 3.0, math.radians(180)),
        geometric=SensorSpec(0.0, 6.0, math.radians(180)),
    )  # fmt: skip


@pytest.mark.parametrize("spec", ["snamo:max_moves=0", "stilman:social_movability=true"])
def test_under_social_rules_a_chain_push_identifies_the_body_ahead_first(spec: str) -> None:
    """Under S-NAMO's rules an unidentified obstacle is a candidate for a chain push too,
    pushed ahead only once identified: the plan goes through the observation detour
    (the simulator's promise checks would raise at a push of an unidentified body, and
    its validity check never starts one). Before, a chain never took an unidentified
    body: no plan pushes box_a alone far enough (box_b stops it), and the robot gave up
    at the start (``knowledge``: a plan exists in the truth)."""
    res = run_scenario(_two_boxes_unseen(), spec, options=SimOptions(diagnose=False))
    g = res.report.goals[0]
    assert g.reached and g.pushes == 1 and g.observations >= 1
    assert {m.id for m in g.moved} == {"box_a", "box_b"}
    first = res.trace.plans[0].plan
    assert first.action is not None and first.action.chained == ("box_b",)
    assert first.component(Kind.OBSERVATION) is not None  # the detour comes first
    pushed = next(i for i, st in enumerate(res.trace.steps) if st.action == "push")
    before = res.trace.steps[pushed - 1].known  # what the robot knew as the push began
    assert before["box_a"].cls == "box" and before["box_b"].cls == "box"  # identified


def test_a_chain_push_of_an_unidentified_body_plans_the_detour_that_sees_it() -> None:
    """The planner's side: box_a identified, box_b not: the plan pushing box_b ahead
    begins with an observation ``c0`` ending where the semantic sensor (3 m) reaches
    every corner of box_b (without it, the push could not start: box_b unidentified)."""
    s = _two_boxes_unseen()
    k = truth_of(s)
    k.obstacles["box_b"] = replace(k.obstacles["box_b"], cls=None)
    plan = make_planner("snamo:max_moves=0", s, expansion_budget=BUDGET).make_plan(
        k, s.robot.start, s.robot.goals[0]
    )
    assert plan.found and plan.obstacle_id == "box_a"
    assert plan.action is not None and plan.action.chained == ("box_b",)
    c0 = plan.component(Kind.OBSERVATION)
    assert c0 is not None
    x, y = c0.points[-1]
    corners = list(k.obstacles["box_b"].polygon.exterior.coords)
    assert max(math.hypot(cx - x, cy - y) for cx, cy in corners) <= 3.0 + 1e-9


def test_a_push_never_starts_while_a_body_it_may_push_ahead_is_not_identified() -> None:
    """The simulator's guard before a push starts (``not_pushable``): under S-NAMO's
    rules, a body the chain push may push ahead must be identified and white-listed as
    the held obstacle must; else the robot plans again (the promise check would raise
    at the first step that moved it)."""
    sim = _line_sim("stilman:social_movability=true")
    ex, _ = _exec(sim)
    assert not_pushable(sim, ex) is None  # both identified boxes
    sim.knowledge.obstacles["B"] = replace(sim.knowledge.obstacles["B"], cls=None)
    assert not_pushable(sim, ex) == "not identified"
    sim.knowledge.obstacles["B"] = replace(sim.knowledge.obstacles["B"], cls="table")
    assert not_pushable(sim, ex) == "identified unmovable"
    alone = Exec(0, Plan([], obstacle_id="A", action=replace(ex.plan.action, chained=())), [])
    assert not_pushable(sim, alone) is None  # a push of A alone may start
