"""Several robots on small hand-made worlds (tests/multi_worlds.py): outcomes asserted on
the run's metrics, events and traces, and ablations (no evasion, no deadlock or conflict
detection) under which the corridor swap cannot complete."""

from __future__ import annotations

import itertools
import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest

from multi_worlds import (
    ALCOVE,
    DOOR_Y,
    corridor_swap,
    opened_by_another,
    shared_box,
    stolen_box,
    three_cycle,
)
from snamo.importers import load_scenario
from snamo.scenario.model import CoordinationSettings, Scenario
from snamo.sim import run_scenario
from snamo.sim.multi import CONFLICT_KINDS, CoordEvent, MultiRunResult
from snamo.sim.simulator import SimOptions
from snamo.sim.trace import Step

OPTS = SimOptions(max_steps_per_goal=1500, max_plans_per_goal=60, diagnose=False)
#: The authors' multi-robot scenario files (namosim, MIT licence).
AUTHORS = sorted((Path(__file__).parent / "data" / "namosim" / "multi").glob("*.svg"))
#: Report keys that measure the machine, not the run.
CLOCK_KEYS = {"wall_time_s", "timings_s", "planning_time_s", "first_plan_time_s"}


def run(s: Scenario, seed: int = 0, options: SimOptions = OPTS, **kw: Any) -> MultiRunResult:
    res = run_scenario(s, seed=seed, options=options, **kw)
    assert isinstance(res, MultiRunResult)
    assert set(res.runs) == {r.id for r in s.robots}
    return res


def reached(res: MultiRunResult, rid: str) -> bool:
    goals = res.runs[rid].report.goals
    return bool(goals) and all(g.reached for g in goals)


def events(res: MultiRunResult, kind: str) -> list[CoordEvent]:
    return [e for e in res.events if e.kind == kind]


def totals(res: MultiRunResult) -> dict[str, Any]:
    return res.report.to_dict()["totals"]


def robot_totals(res: MultiRunResult, rid: str) -> dict[str, Any]:
    return res.runs[rid].report.totals()


def evade_steps(res: MultiRunResult, rid: str) -> list[Step]:
    """The steps ``rid`` moved (or turned) to step aside: under a plan made to evade."""
    trace = res.runs[rid].trace
    aside = {p.index for p in trace.plans if p.reason == "evade"}
    return [s for s in trace.steps if s.plan in aside and s.action != "wait"]


def stable(d: Any) -> Any:
    """A report without its clock readings (they measure the machine)."""
    if isinstance(d, dict):
        return {k: stable(v) for k, v in d.items() if k not in CLOCK_KEYS}
    if isinstance(d, list):
        return [stable(v) for v in d]
    return d


def trace_of(res: MultiRunResult, rid: str) -> list[tuple[Any, ...]]:
    return [
        (s.index, s.pose, s.action, s.component, s.pushed, s.events, s.reached)
        for s in res.runs[rid].trace.steps
    ]


@pytest.fixture(scope="module")
def swap() -> MultiRunResult:
    return run(corridor_swap())


# ------------------------------------------------------------------------ corridor swap


def test_corridor_swap_both_reach_their_goals(swap: MultiRunResult) -> None:
    assert reached(swap, "robot_0") and reached(swap, "robot_1")
    assert totals(swap)["reached"] == 2


def test_corridor_swap_deadlock_found_and_resolved(swap: MultiRunResult) -> None:
    t = totals(swap)
    assert t["deadlocks_found"] >= 1
    assert t["deadlocks_resolved"] == t["deadlocks_found"]
    found = events(swap, "deadlock")
    assert len(found) == t["deadlocks_found"]
    assert all(set(e.robots) == {"robot_0", "robot_1"} for e in found)
    assert swap.report.deadlock_cycles == [2] * len(found)
    resolved = events(swap, "deadlock-resolved")
    assert resolved and resolved[0].tick >= found[0].tick


def evader(res: MultiRunResult) -> tuple[str, str]:
    """(the robot that stepped aside, the other one) of a two-robot run."""
    ids = sorted(res.runs)
    aside = [r for r in ids if robot_totals(res, r)["evasions"] > 0]
    assert len(aside) == 1, aside
    return aside[0], next(r for r in ids if r != aside[0])


def test_corridor_swap_one_evasion_into_the_alcove(swap: MultiRunResult) -> None:
    t = totals(swap)
    assert t["evasions"] == 1
    # One robot steps aside (the one with the shorter way there), and where it stops is
    # the alcove.
    rid, other = evader(swap)
    assert robot_totals(swap, rid)["evasions"] == 1
    assert not evade_steps(swap, other)
    aside = evade_steps(swap, rid)
    assert aside
    x0, y0, x1, y1 = ALCOVE
    end = aside[-1].pose
    assert x0 < end.x < x1 and y0 < end.y < y1
    # Its evasion length is the length of its evade steps.
    steps = swap.runs[rid].trace.steps
    moves = {id(s) for s in aside}
    walked = sum(
        math.hypot(b.pose.x - a.pose.x, b.pose.y - a.pose.y)
        for a, b in itertools.pairwise(steps)
        if id(b) in moves
    )
    assert robot_totals(swap, rid)["evasion_length"] == pytest.approx(walked, abs=1e-6)
    assert walked > 0.45  # out of the corridor: at least to the alcove's mouth


def test_corridor_swap_evasion_steps_are_labelled(swap: MultiRunResult) -> None:
    """The trace labels stepping aside (multi_design.md): action transit (or rotate),
    component "evade"."""
    aside = evade_steps(swap, evader(swap)[0])
    assert aside and all(s.component == "evade" for s in aside)
    assert {s.action for s in aside} <= {"transit", "rotate"}


def test_corridor_swap_waits_are_counted(swap: MultiRunResult) -> None:
    for rid in ("robot_0", "robot_1"):
        waits = sum(1 for s in swap.runs[rid].trace.steps if s.action == "wait")
        assert robot_totals(swap, rid)["wait_steps"] == waits
    assert totals(swap)["wait_time_s"] == pytest.approx(
        totals(swap)["wait_steps"] * swap.runs["robot_0"].trace.dt
    )


def test_corridor_swap_report_adds_up(swap: MultiRunResult) -> None:
    """report.json of a run with several robots: one entry per robot (priority order)
    with its goals and totals; the top-level totals and event counts add them up."""
    d = swap.report.to_dict()
    assert [r["id"] for r in d["robots"]] == ["robot_0", "robot_1"]
    for r in d["robots"]:
        assert r["totals"] == robot_totals(swap, r["id"])
        assert [g["reached"] for g in r["goals"]] == [True]
    t = d["totals"]
    assert t["robots"] == 2 and t["goals"] == 2
    for key in ("steps", "wait_steps", "evasions", "replans", "plans"):
        assert t[key] == sum(r["totals"][key] for r in d["robots"]), key
    kinds: dict[str, int] = {}
    for e in swap.events:
        kinds[e.kind] = kinds.get(e.kind, 0) + 1
    assert d["events"] == kinds
    conflicts = {k: n for k, n in kinds.items() if k in CONFLICT_KINDS}
    assert t["conflicts"] == conflicts
    dt = swap.runs["robot_0"].trace.dt
    finish = [max(s.index for s in swap.runs[rid].trace.steps) for rid in ("robot_0", "robot_1")]
    assert t["makespan_s"] == pytest.approx(max(finish) * dt)


def test_corridor_swap_same_seed_same_run(swap: MultiRunResult) -> None:
    again = run(corridor_swap())
    assert stable(again.report.to_dict()) == stable(swap.report.to_dict())
    assert again.events == swap.events
    for rid in ("robot_0", "robot_1"):
        assert trace_of(again, rid) == trace_of(swap, rid)


@pytest.mark.parametrize("part", ["evade", "deadlocks", "conflicts"])
def test_corridor_swap_ablation_ends_unfinished(part: str) -> None:
    """Ablation: without evasion, deadlock detection or conflict detection nobody steps
    aside, so the swap cannot complete; the run still ends, by the step limit."""
    limit = 300
    coord = replace(CoordinationSettings(), **{part: False})
    opts = replace(OPTS, max_steps_per_goal=limit, max_plans_per_goal=40)
    res = run(corridor_swap(), options=opts, coordination=coord)
    assert not (reached(res, "robot_0") and reached(res, "robot_1"))
    t = totals(res)
    assert t["evasions"] == 0  # (without conflicts, evasions are tried and find no place)
    assert res.report.ticks <= 2 * limit
    for rid in ("robot_0", "robot_1"):
        assert not evade_steps(res, rid)
        goals = res.runs[rid].report.goals
        assert all(g.failure for g in goals) or reached(res, rid)
        assert all(g.steps <= limit for g in goals)


# ------------------------------------------------------------------------ one box, two robots


def test_shared_box_moved_once_both_reach() -> None:
    res = run(shared_box())
    assert reached(res, "robot_0") and reached(res, "robot_1")
    r0, r1 = robot_totals(res, "robot_0"), robot_totals(res, "robot_1")
    # The box is moved once, by the robot of higher priority, out of the doorway.
    assert (r0["pushes"], r0["obstacles_moved"]) == (1, 1)
    assert (r1["pushes"], r1["obstacles_moved"]) == (0, 0)
    assert totals(res)["pushes"] == 1
    x0, y0, _, _ = res.truth.obstacles["door_box"].polygon.bounds
    assert x0 >= 4.1 or y0 >= DOOR_Y[1]  # clear of the doorway
    # The second robot planned to push it too, then re-planned and walked through.
    plans = res.runs["robot_1"].trace.plans
    assert plans[0].plan.obstacle_id == "door_box"
    assert r1["replans"] >= 1 and events(res, "replan")
    assert plans[-1].plan.found and plans[-1].plan.obstacle_id is None


# ------------------------------------------------------------------------ stolen obstacle


def test_stolen_obstacle_then_replan_and_goal() -> None:
    res = run(stolen_box())
    assert reached(res, "robot_0") and reached(res, "robot_1")
    stolen = [e for e in events(res, "stolen-obstacle") if "robot_1" in e.robots]
    assert stolen
    assert robot_totals(res, "robot_1")["conflicts"].get("stolen-obstacle", 0) >= 1
    replans = [
        e for e in events(res, "replan") if "robot_1" in e.robots and e.tick >= stolen[0].tick
    ]
    assert replans
    plans = res.runs["robot_1"].trace.plans
    assert plans[0].plan.obstacle_id == "door_box"  # its first plan pushed the box...
    assert plans[-1].plan.obstacle_id is None  # ...its last one walks through the doorway
    assert robot_totals(res, "robot_1")["pushes"] == 0
    assert robot_totals(res, "robot_0")["pushes"] == 1


# ------------------------------------------------------------------ no plan yet, not for ever


def test_a_goal_with_no_plan_waits_for_another_robot_to_open_the_way() -> None:
    """``robot_1`` may not move the doorway's box: no plan at first. Among robots that
    still move obstacles that is not the goal's end: it waits, plans again once
    ``robot_0`` has pushed the box out, and reaches its goal (it gave up at once before)."""
    res = run(opened_by_another())
    assert reached(res, "robot_0") and reached(res, "robot_1")
    first = res.runs["robot_1"].trace.plans[0]
    assert first.reason == "start" and not first.plan.found
    assert res.runs["robot_1"].report.goals[0].replan_reasons.get("world changed", 0) >= 1
    assert res.truth.obstacles["door_box"].polygon.bounds[0] > 4.1  # pushed east by robot_0


def test_a_goal_with_no_plan_ends_once_nobody_can_change_the_world() -> None:
    """Nobody ever moves the box: ``robot_1``'s goal still ends with "no plan found"
    (not on a limit), within the quiet steps after ``robot_0`` parked."""
    from snamo.sim.coordination.coordinator import QUIET_STEPS

    res = run(opened_by_another(robot_0_pushes=False))
    assert reached(res, "robot_0")
    g = res.runs["robot_1"].report.goals[0]
    assert not g.reached and g.failure == "no plan found"
    assert g.steps <= res.runs["robot_0"].report.goals[0].steps + QUIET_STEPS + 2


def test_a_goal_with_no_plan_waits_while_the_others_are_still_on_their_way() -> None:
    """``robot_0`` opens the doorway only after three rounds along the south wall, well
    over :data:`QUIET_STEPS` steps in which it moves nothing ``robot_1`` knows. While
    another robot still moves, the world may yet change: ``robot_1`` waits for it, plans
    again once the box is out and reaches its goal (the K=8 fleet's ``robot_6``,
    docs/benchmarks.md; it gave up after the quiet steps before)."""
    from snamo.sim.coordination.coordinator import QUIET_STEPS

    res = run(opened_by_another(rounds=3))
    assert reached(res, "robot_0") and reached(res, "robot_1")
    pushes = [st.index for st in res.runs["robot_0"].trace.steps if st.pushed == "door_box"]
    assert pushes and pushes[0] > QUIET_STEPS + 20  # the box moved long after the stall
    g = res.runs["robot_1"].report.goals[0]
    assert g.replan_reasons.get("world changed", 0) >= 1
    assert res.runs["robot_1"].trace.plans[0].plan.found is False


def test_a_goal_with_no_plan_ends_on_no_plan_not_on_its_step_limit() -> None:
    """``robot_0`` keeps moving (rounds) past ``robot_1``'s step limit and never opens the
    doorway: ``robot_1`` waits for it, and gives up one step before its limit with "no
    plan found" (a goal that ended on a limit would read as a budget failure)."""
    limit = 150
    res = run(opened_by_another(robot_0_pushes=False, rounds=4),
              options=replace(OPTS, max_steps_per_goal=limit))  # fmt: skip
    g = res.runs["robot_1"].report.goals[0]
    assert not g.reached and g.failure == "no plan found"
    assert limit - 2 <= g.steps < limit
    assert sum(x.steps for x in res.runs["robot_0"].report.goals) > limit  # still moving


# ------------------------------------------------------------------------ three-robot cycle


def test_three_robot_cycle_deadlock_found_and_broken() -> None:
    res = run(three_cycle())
    ids = {"robot_0", "robot_1", "robot_2"}
    found = [e for e in events(res, "deadlock") if len(e.robots) == 3]
    assert found and all(set(e.robots) == ids for e in found)
    assert 3 in res.report.deadlock_cycles
    t = totals(res)
    assert t["deadlocks_resolved"] >= 1 and t["deadlocks_resolved"] == t["deadlocks_found"]
    assert [e for e in events(res, "deadlock-resolved") if e.tick >= found[0].tick]
    assert t["evasions"] >= 1
    assert all(reached(res, rid) for rid in ids)


# ------------------------------------------------------------------------ the authors' files


@pytest.mark.parametrize("path", AUTHORS, ids=[p.name for p in AUTHORS])
def test_authors_multi_robot_file_runs_to_the_end(path: Path) -> None:
    """Every multi-robot file of namosim loads, runs to the end with no violation, and
    every robot reaches every goal (benchmarks: docs/benchmarks.md, "The authors'
    multi-robot files")."""
    s = load_scenario(path)
    assert s.multi_robot
    res = run(s)
    cap = sum(OPTS.max_steps_per_goal * len(r.goals) for r in s.robots)
    assert res.report.ticks < cap
    for r in s.robots:
        assert reached(res, r.id), (r.id, [g.failure for g in res.runs[r.id].report.goals])


def test_a_goal_that_hits_its_step_limit_is_still_reported() -> None:
    """Every goal of every robot has a report, also one that ends at its step limit
    (a one-robot MultiSimulation: the run's own tick bound must not cut it first)."""
    from snamo.sim.multi import MultiSimulation

    s = corridor_swap(CoordinationSettings(evade=False))
    one = replace(s, robots=s.robots[:1])
    for scenario in (s, one):
        opts = SimOptions(max_steps_per_goal=60, max_plans_per_goal=500, diagnose=False)
        res = MultiSimulation(scenario, None, 0, opts).run()
        for r in scenario.robots:
            goals = res.runs[r.id].report.goals
            assert len(goals) == len(r.goals)
            assert all(g.reached or g.failure for g in goals)
            assert all(g.steps <= 60 for g in goals)
