"""Deadlocks are broken for sure on small worlds, or found impossible at once (issue 20).

Worlds of ``multi_worlds.py``: the 8 m corridor swap with its only alcove near either
end (and its variants: the robots in the other order, the space around the corridor
filled with walls, a larger evade radius), three robots on a ring, four robots through
one doorway, and the swap whose alcove an unmovable pillar fills. Every run must end
with every goal reached (or, for the impossible swap, every goal failed with class
``deadlock`` long before any limit) in a bounded number of ticks.
"""

from __future__ import annotations

from typing import Any

import pytest

from multi_worlds import (
    doorway_four,
    long_swap,
    long_swap_alcove,
    three_cycle,
)
from snamo.scenario.model import CoordinationSettings, Scenario
from snamo.sim import run_scenario
from snamo.sim.multi import MultiRunResult
from snamo.sim.simulator import SimOptions

#: Far more than any of these worlds needs (an 8 m corridor is 80 steps of 0.1 m).
LIMIT = 3000
OPTS = SimOptions(max_steps_per_goal=LIMIT, max_plans_per_goal=200, diagnose=True)
#: Ticks within which every world here ends (a tenth of the limit).
BOUND = LIMIT // 10


def run(s: Scenario) -> MultiRunResult:
    res = run_scenario(s, seed=0, options=OPTS)
    assert isinstance(res, MultiRunResult)
    return res


def goals(res: MultiRunResult) -> list[Any]:
    return [g for r in res.runs.values() for g in r.report.goals]


def assert_all_reached(res: MultiRunResult) -> None:
    failed = [(g.failure, g.failure_class) for g in goals(res) if not g.reached]
    assert not failed, failed
    assert res.report.ticks < BOUND, res.report.ticks


SWAPS = {
    "alcove-west": dict(alcove_at="west"),
    "alcove-east": dict(alcove_at="east"),
    "alcove-west-other-order": dict(alcove_at="west", order=("east", "west")),
    "alcove-east-other-order": dict(alcove_at="east", order=("east", "west")),
    "alcove-west-walled": dict(alcove_at="west", walled=True),
    "alcove-east-walled": dict(alcove_at="east", walled=True),
    "alcove-west-radius-8": dict(
        alcove_at="west", coordination=CoordinationSettings(evade_radius=8.0)
    ),
}


@pytest.mark.parametrize("case", list(SWAPS))
def test_long_corridor_swap_resolved(case: str) -> None:
    """The robots meet far from the alcove; the one nearer to it backs up there, whatever
    its priority; the deadlock is found once and resolved once."""
    kw = SWAPS[case]
    res = run(long_swap(**kw))  # type: ignore[arg-type]
    assert_all_reached(res)
    t = res.report.totals()
    assert t["deadlocks_found"] == 1 and t["deadlocks_resolved"] == 1
    near = kw["alcove_at"]  # the robot that starts at the alcove's end gives way
    assert res.runs[near].report.totals()["evasions"] == 1
    far = "east" if near == "west" else "west"
    assert res.runs[far].report.totals()["evasions"] == 0
    x0, y0, x1, y1 = long_swap_alcove(near)
    aside = [s for s in res.runs[near].trace.steps if s.component == "evade"]
    assert aside and x0 < aside[-1].pose.x < x1 and y0 < aside[-1].pose.y < y1


def test_resolved_only_once_the_robots_have_passed() -> None:
    """ "Resolved" is recorded when the robot that waited in the corridor has gone past
    the alcove, not when the other one sets off towards it."""
    res = run(long_swap("west"))
    [found] = [e for e in res.events if e.kind == "deadlock"]
    [done] = [e for e in res.events if e.kind == "deadlock-resolved"]
    east = {s.index: s.pose for s in res.runs["east"].trace.steps}
    _, _, x1, _ = long_swap_alcove("west")
    assert done.tick > found.tick
    # east goes west: at the resolution it has gone past the alcove (west waits in it)
    assert east[done.tick].x < x1
    assert east[found.tick].x > x1 + 2.0  # they met far from the alcove


def test_impossible_swap_ends_at_once_with_deadlock() -> None:
    """The only alcove is filled by an unmovable pillar: no robot can ever step aside.
    Both goals end early, class ``deadlock``, the message naming the robots and the
    place."""
    res = run(long_swap("west", alcove_box=True))
    [found] = [e for e in res.events if e.kind == "deadlock"]
    assert res.report.ticks <= found.tick + 2  # at once, not after waiting for the world
    for g in goals(res):
        assert not g.reached
        assert g.failure_class == "deadlock"
        assert "east, west" in g.failure and "near (" in g.failure
        assert g.diagnosis["robots"] == ["east", "west"]
    assert res.report.totals()["failure_classes"] == {"deadlock": 2}
    assert [e.kind for e in res.events].count("deadlock-unresolvable") == 1


def test_robots_that_stopped_close_still_give_way() -> None:
    """The two robots stand face to face 0.62 m apart, closer than the discs a plan
    around robots keeps off (the radii plus three quarters of a step: 0.675 m), as robots
    meeting at an angle stop in crowded generated worlds (8 robots, seeds 134, 143, 148).
    Every plan from there used to start in collision: no plan around the other robot,
    no way to any place aside, the deadlock found and tried without end until the step
    limit. The west robot must back up 2 m to the alcove, and both goals are reached."""
    res = run(long_swap("west", apart=0.62))
    assert_all_reached(res)
    t = res.report.totals()
    assert t["deadlocks_found"] >= 1
    assert t["deadlocks_resolved"] == t["deadlocks_found"]
    x0, y0, x1, y1 = long_swap_alcove("west")
    aside = [s for s in res.runs["west"].trace.steps if s.component == "evade"]
    assert aside and x0 < aside[-1].pose.x < x1 and y0 < aside[-1].pose.y < y1


def test_a_deadlock_that_stays_ends_deadlock_never_on_a_limit() -> None:
    """A box fills the only alcove, out of every robot's reach: the static map has a
    place aside (the box is movable), so the deadlock is not impossible, but every try
    to give way fails and nobody ever moves the box. Once no robot has moved for
    ``QUIET_STEPS`` steps the goals end with class ``deadlock``, the message naming the
    robots and the place; never on the step limit (class ``budget``)."""
    from snamo.sim.coordination.coordinator import QUIET_STEPS

    res = run(long_swap("west", alcove_movable=True))
    assert res.report.ticks < 2 * QUIET_STEPS + 100
    for g in goals(res):
        assert not g.reached
        assert g.failure_class == "deadlock", (g.failure, g.failure_class)
        assert "limit" not in g.failure
        assert "east, west" in g.failure and "near (" in g.failure
        assert g.diagnosis["robots"] == ["east", "west"]
    kinds = [e.kind for e in res.events]
    assert kinds.count("deadlock-unresolvable") == 1
    assert res.report.deadlocks_found >= 1


def test_a_deadlock_still_stuck_on_the_last_step_ends_deadlock() -> None:
    """The same world with a step limit that comes before ``QUIET_STEPS`` quiet steps
    (the deadlock is found at about step 50): the goals end one step before the limit
    with class ``deadlock``, not on it."""
    opts = SimOptions(max_steps_per_goal=120, max_plans_per_goal=200, diagnose=True)
    res = run_scenario(long_swap("west", alcove_movable=True), seed=0, options=opts)
    assert isinstance(res, MultiRunResult)
    for g in goals(res):
        assert g.failure_class == "deadlock", (g.failure, g.failure_class)
        assert "limit" not in g.failure and g.steps < 120
        assert "at its last step" in g.failure


def test_three_robots_on_a_ring() -> None:
    res = run(three_cycle())
    assert_all_reached(res)
    assert 3 in res.report.deadlock_cycles
    t = res.report.totals()
    assert t["deadlocks_resolved"] == t["deadlocks_found"] >= 1


def test_four_robots_through_one_doorway() -> None:
    res = run(doorway_four())
    assert_all_reached(res)
    t = res.report.totals()
    assert t["deadlocks_found"] >= 1
    assert t["deadlocks_resolved"] == t["deadlocks_found"]


def test_other_robots_never_enter_the_static_social_layer(monkeypatch: Any) -> None:
    """With a social cost weight the planner keeps the social layer of the static map:
    computed once per robot, never again because robots moved (their discs are in the
    planning copy of the knowledge only)."""
    from snamo.social import SocialCostLayer

    computed: list[int] = []
    original = SocialCostLayer._stages  # one computation (in stages) per static map

    def counted(self: SocialCostLayer, geoms: Any) -> Any:
        computed.append(len(geoms))
        return original(self, geoms)

    monkeypatch.setattr(SocialCostLayer, "_stages", counted)
    s = long_swap("west")
    res = run_scenario(s, "snamo:social_weight=1", seed=0, options=OPTS)
    assert isinstance(res, MultiRunResult)
    assert sum(r.report.totals()["replans"] for r in res.runs.values()) >= 2
    # once per robot on its static map (an empty layer is made first), never again
    assert sum(1 for n in computed if n) == len(s.robots)


def test_static_map_has_no_robot_discs() -> None:
    import shapely

    from snamo.social.static import static_polygons
    from snamo.world.knowledge import ROBOT_PREFIX, Knowledge, KnownObstacle

    k = Knowledge((0.0, 0.0, 5.0, 5.0), frozenset(), frozenset())
    disc = shapely.Point(1.0, 1.0).buffer(0.35)
    k.set_obstacle(KnownObstacle(ROBOT_PREFIX + "r", disc, "robot", True, True))
    k.set_obstacle(KnownObstacle("pillar", disc, "pillar", True, True))
    assert set(static_polygons(k)) == {"obstacle:pillar"}


def test_a_deadlock_of_later_goals_is_resolved_when_those_goals_are_reached() -> None:
    """At the end of a run, a deadlock is resolved when its robots reached every goal from
    the one each pursued when it was found: a goal that failed *before* the deadlock
    (for its own reasons) does not keep it open (the K = 8 fleet, seed 0, had one so)."""
    from multi_worlds import corridor_swap
    from snamo.sim.multi import MultiSimulation
    from snamo.sim.report import GoalReport

    sim = MultiSimulation(corridor_swap(), None, 0, SimOptions(diagnose=False))
    c = sim.coord
    for a in sim.agents:
        a.new_report()
    r0, r1 = (a.report for a in sim.agents)
    assert r0 is not None and r1 is not None
    r0.goals += [GoalReport(0, [0, 0, 0], reached=False, failure="no plan found"),
                 GoalReport(1, [1, 0, 0], reached=True)]  # fmt: skip
    r1.goals += [GoalReport(0, [2, 0, 0], reached=True)]
    c.deadlocks = [("robot_0", "robot_1"), ("robot_0", "robot_1")]
    c._goals_then = {0: {"robot_0": 1, "robot_1": 0}, 1: {"robot_0": 0, "robot_1": 0}}
    c.resolve_finished()
    assert c.resolved == {0}  # the second was found while robot_0's failed goal was pursued


def test_crowded_generated_world_ends_no_goal_on_a_limit() -> None:
    """A generated 12 x 12 m world with 4 robots (the benchmark's, seed 100) where two
    goals cannot be reached: a parked robot once gave way by a few centimetres again and
    again, and the robot behind it re-planned to its plan limit (a livelock). Every goal
    must end by itself: reached, or failed with a reason that is not a limit."""
    from snamo.sim.multi import MultiSimulation
    from snamo.worldgen import generate_world

    s = generate_world(3, 12, (12.0, 12.0), 100, robots=4, goals=1)
    res = MultiSimulation(s, None, 100, SimOptions(max_steps_per_goal=2000, diagnose=False)).run()
    goals = [g for r in res.runs.values() for g in r.report.goals]
    assert len(goals) == 4 and sum(g.reached for g in goals) >= 2
    assert all(g.reached or "limit" not in (g.failure or "") for g in goals), [
        g.failure for g in goals
    ]
    assert res.report.deadlocks_resolved == res.report.deadlocks_found
