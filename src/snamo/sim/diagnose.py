"""Why a goal was not reached: a failure class decided by independent checks after the run.

From where the robot gave up, in the *true* world (every obstacle known with
its true outline and class; physically fixed ones, ``movable: false``, known
as such), in this order. *A plan of the run's moves* is one moving at most
``max_moves`` obstacles (the run's planner's setting; ``stilman`` and
``snamo:max_moves=0`` have 0: no bound, any number of moves its search makes):

``unreachable``
    no path even with every movable obstacle removed (the navigation planner
    on the walls and fixed obstacles only);
``budget``
    the run's planner finds a plan in the truth, and the goal ended on a step
    or plan limit or after a plan that ran out of its budget; or the goal's plans
    ran out of budget and the planner finds no plan of its moves from where the
    robot gave up (the robot gave up because the budget ran out, not because the
    planner proved there was no plan: typically where an earlier goal, out of
    budget too, left it), or the checks ran out of budget as well (undecided);
``people``
    the run's planner finds a plan in the truth (people are not in it), and the
    goal ended on a step or plan limit at a step the robot spent waiting for
    people (the people guard's waits, the executor's stop before someone:
    ``GoalState.people_wait``): someone stood, or kept coming, where its plans pass
    (``diagnosis.people``: who it waited for then); before ``budget``, which would
    blame the limit;
``knowledge``
    the run's planner finds a plan in the truth but had none in what the robot
    knew when it gave up;
``social``
    the run's planner finds no plan in the truth, but the same planner without
    the social rules (plain NAMO rules, same settings) does: S-NAMO's rules
    forbid every plan;
``stuck``
    no plan of the run's moves from where the robot gave up, even under NAMO's
    rules, but one from where the goal started (the truth as it was then, NAMO's
    rules): the robot got itself stuck, its own pushes closed a way that a free
    path (``free_path``) and a plan had left open;
``needs_more_moves``
    (a planner bounded by ``max_moves`` >= 1: ``namo``, ``snamo``,
    ``snamo:max_moves=N``) reachable with the movables removed, yet no plan moving
    at most the run's ``max_moves`` obstacles exists in the truth, even under NAMO's
    rules, neither from where the robot gave up nor from where the goal started
    (``diagnosis.two_moves`` says, for a one-move planner, whether the two-move
    planner finds one, in at most 2 s: None when undecided);
``no_plan``
    (a planner of unbounded moves, ``max_moves`` 0: ``stilman``,
    ``snamo:max_moves=0``) reachable with the movables removed, yet the run's
    planner, searching to the end (no check ran out of its budget), finds no plan
    in the truth, even under NAMO's rules, neither from where the robot gave up nor
    from where the goal started: no plan its actions can make, as far as its search
    goes ("more moves" would not help: it had no bound on them).

Each check is one planning call with a budget of its own, never less than
:data:`DIAGNOSIS_BUDGET_S` (a run with a tiny budget is diagnosed by searches
that can answer), or, when the run's planner is bounded by search work
(``expansion_budget``), that many expansions and no clock, so that the class
does not depend on the machine either. ``diagnosis.message`` says the class in
words (for ``budget``, which of its cases, worded for the planner's bound). The
planners are built once per simulation.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING, Any

from snamo.planners import Planner, make_planner
from snamo.world.knowledge import Knowledge
from snamo.world.world import World

if TYPE_CHECKING:
    from snamo.geometry import Pose
    from snamo.sim.report import GoalReport
    from snamo.sim.robot import Robot

#: Least time budget of one diagnosis check (seconds), whatever the run's.
DIAGNOSIS_BUDGET_S = 10.0
#: Least expansion budget of one check when the run's planner has one.
DIAGNOSIS_EXPANSIONS = 20_000_000
#: Time budget of the informative two-move check (seconds).
TWO_MOVES_BUDGET_S = 2.0

#: ``diagnosis.message`` of each class (and of ``budget``'s cases; ``*_unbounded``: the
#: wording for a planner of unbounded moves, ``max_moves`` 0).
MESSAGES = {
    "unreachable": "no path even with every movable obstacle removed",
    "budget": "a plan exists in the true world, but the run's planner ran out of budget "
    "(or the goal hit a step or plan limit) before it could carry one out",
    "budget_no_plan": "the run's planner ran out of budget on this goal; from where it "
    "gave up no plan moving at most max_moves obstacles exists in the true world either "
    "(see two_moves and plan_at_goal_start)",
    "budget_no_plan_unbounded": "the run's planner ran out of budget on this goal; from "
    "where it gave up its search in the true world (moves unbounded) ends without a plan "
    "either (see plan_at_goal_start)",
    "budget_undecided": "the checks in the true world ran out of their budget without "
    "finding a plan moving at most max_moves obstacles, and without proving that none "
    "exists: a search that gave up on its budget (timed_out; plans_timed_out says whether "
    "the run's own plans ran out too)",
    "budget_undecided_unbounded": "the checks in the true world ran out of their budget "
    "without finding a plan (moves unbounded), and without their search ending: a search "
    "that gave up on its budget (timed_out; plans_timed_out says whether the run's own "
    "plans ran out too)",
    "knowledge": "a plan exists in the true world, but not in what the robot knew when it gave up",
    "people": "a plan exists in the true world (nobody in it), but the goal hit its step or "
    "plan limit while the robot waited for people (diagnosis.people names them; "
    "human_wait_s says how long it waited): someone stood, or kept coming, where its plans "
    "pass; with ask_to_pass the robot asks such people to let it pass (those who yield "
    "step aside); with human_pass=false it never passes someone standing in its way where "
    "no plan keeps out of their personal space",
    "social": "only plans that S-NAMO's rules forbid exist (NAMO's rules find one)",
    "stuck": "the robot got itself stuck: a free path exists with the movable obstacles "
    "removed and a plan existed when the goal started, but none from where it gave up "
    "(its own moves closed the way)",
    "needs_more_moves": "a free path exists with the movable obstacles removed, but no "
    "plan moving at most max_moves obstacles, neither now nor when the goal started",
    "no_plan": "a free path exists with the movable obstacles removed, but the run's "
    "planner, whose moves are unbounded (max_moves 0), searched to the end in the true "
    "world without a plan, even under NAMO's rules, neither now nor when the goal "
    "started: no plan its actions can make, as far as its search goes",
    "deadlock": "robots wait for each other in a cycle and none of them can reach a place "
    "off the others' paths on the static map (several robots; decided during the run)",
}


def move_bound(planner: Planner) -> int:
    """The most obstacles one plan of ``planner`` may move: its ``max_moves`` (0: no
    bound; a planner without the setting moves at most one)."""
    return int(getattr(getattr(planner, "config", None), "max_moves", 1))


def truth_knowledge(sim: Robot, world: World | None = None) -> Knowledge:
    """Full knowledge of ``world`` (default: the truth now): every obstacle identified,
    complete, and blacklisted when it cannot move (``movable: false``)."""
    w = world if world is not None else sim.truth
    r = sim.scenario.robot
    k = Knowledge.seeded(w, "everything", r.movable_classes, r.push_only_classes)
    for oid, o in w.obstacles.items():
        if not o.movable:
            k.blacklist(oid)
    return k


def check_budget(sim: Robot) -> dict[str, Any]:
    """The budget settings of a diagnosis check (planner overrides): never less than
    :data:`DIAGNOSIS_BUDGET_S`, or an expansion budget when the run's planner has one."""
    cfg = getattr(sim.planner, "config", None)
    expansions = getattr(cfg, "expansion_budget", None)
    if expansions is not None:
        return {"expansion_budget": max(int(expansions), DIAGNOSIS_EXPANSIONS)}
    seconds = float(getattr(cfg, "time_budget_s", DIAGNOSIS_BUDGET_S))
    return {"time_budget_s": max(seconds, DIAGNOSIS_BUDGET_S)}


def _planner(
    sim: Robot, key: str, spec: str, budget: dict[str, Any] | None = None, **overrides: Any
) -> Planner:
    """The check's planner ``spec`` with ``overrides`` and ``budget`` (default:
    :func:`check_budget`), built once per simulation."""
    cache: dict[str, Planner] = sim.__dict__.setdefault("_diagnosis_planners", {})
    if key not in cache:
        budget = check_budget(sim) if budget is None else budget
        cache[key] = make_planner(spec, sim.scenario, **{**overrides, **budget})
    return cache[key]


def _start_world(sim: Robot) -> tuple[World, Pose] | None:
    """The truth as it was when the current goal started, and the robot's pose then."""
    g = getattr(sim, "goal_state", None)  # the simulator's GoalState of the current goal
    if g is None or g.start_pose is None:
        return None
    obstacles = {
        i: (o if g.start_poly.get(i) is None else replace(o, polygon=g.start_poly[i]))
        for i, o in sim.truth.obstacles.items()
    }
    t = sim.truth
    return World(t.bounds, t.walls, obstacles, t.taboo_zones), g.start_pose


#: The ``steps`` a simulation's progress callback gets while it diagnoses a goal (its
#: checks are planning calls in the true world: they may take a while).
DIAGNOSING = -1


def diagnose_goal(
    sim: Robot,
    gi: int,
    goal: Pose,
    rep: GoalReport,
    progress: Callable[[int, int], None] | None,
) -> tuple[str, dict[str, Any]]:
    """:func:`diagnose`, timed (``sim.timings["diagnosis"]``), after telling
    ``progress`` (``steps`` :data:`DIAGNOSING`)."""
    if progress is not None:
        progress(gi, DIAGNOSING)
    t0 = time.perf_counter()
    try:
        return diagnose(sim, goal, rep)
    finally:
        sim.timings["diagnosis"] += time.perf_counter() - t0


def diagnose(sim: Robot, goal: Pose, rep: GoalReport) -> tuple[str, dict[str, Any]]:
    """``(failure_class, checks)`` for an unreached goal (module doc)."""
    q = sim.pose
    checks: dict[str, Any] = {
        "free_path": None,
        "planner_in_truth": None,
        "namo_rules_in_truth": None,
        "plan_at_goal_start": None,
        "two_moves": None,
        "timed_out": False,
        "message": "",
    }

    def found(p: Planner, k: Knowledge, at: Pose = q) -> bool:
        plan = p.make_plan(k, at, goal)
        checks["timed_out"] = bool(checks["timed_out"] or plan.timed_out)
        return plan.found

    own = _planner(sim, "own", sim.planner_name, **sim.planner_overrides)
    max_moves = move_bound(own)

    def done(cls: str, message: str | None = None) -> tuple[str, dict[str, Any]]:
        key = message or cls
        if max_moves == 0 and f"{key}_unbounded" in MESSAGES:
            key = f"{key}_unbounded"
        checks["message"] = MESSAGES[key]
        return cls, checks

    fixed = World(
        sim.truth.bounds,
        sim.truth.walls,
        {i: o for i, o in sim.truth.obstacles.items() if not o.movable},
        sim.truth.taboo_zones,
    )
    nav = _planner(sim, "navigation", "navigation")
    checks["free_path"] = found(nav, truth_knowledge(sim, fixed))
    if not checks["free_path"]:
        if checks["timed_out"]:  # undecided: not proven unreachable
            return done("budget", None if rep.plans_timed_out > 0 else "budget_undecided")
        return done("unreachable")
    k = truth_knowledge(sim)
    checks["planner_in_truth"] = found(own, k)
    if checks["planner_in_truth"]:
        limited = rep.failure is not None and "limit" in rep.failure
        g = getattr(sim, "goal_state", None)  # the simulator's GoalState of this goal
        last, who = getattr(g, "people_wait", (-1, ()))
        if limited and last == rep.steps:  # it ended waiting for people
            checks["people"] = list(who)
            return done("people")
        budget = limited or rep.plans_timed_out > 0
        return done("budget" if budget else "knowledge")
    if checks["timed_out"] and rep.plans_timed_out > 0:
        return done("budget", "budget_undecided")  # undecided within the check's budget too
    social = sim.social_movability or sim.social_placement
    namo = own
    if social:
        namo = _planner(
            sim,
            "namo_rules",
            sim.planner_name,
            **{**sim.planner_overrides, "social_movability": False, "social_placement": False},
        )
        checks["namo_rules_in_truth"] = found(namo, k)
        if checks["namo_rules_in_truth"]:
            return done("social")
    else:
        checks["namo_rules_in_truth"] = False
    start = _start_world(sim)
    if start is not None:
        world0, q0 = start
        same = q0 == q and all(
            world0.obstacles[i].polygon is o.polygon for i, o in sim.truth.obstacles.items()
        )
        # Nothing moved since the goal started: the answer is the one just found.
        checks["plan_at_goal_start"] = (
            bool(checks["namo_rules_in_truth"])
            if same
            else found(namo, truth_knowledge(sim, world0), q0)
        )
        if checks["plan_at_goal_start"]:
            return done("budget", "budget_no_plan") if rep.plans_timed_out else done("stuck")
    if max_moves == 1:
        # Informative only (the class is decided): a bounded search, None if undecided.
        budget = check_budget(sim)
        if "time_budget_s" in budget:
            budget["time_budget_s"] = TWO_MOVES_BUDGET_S
        two = _planner(
            sim,
            "two_moves",
            sim.planner_name,
            budget,
            **{
                **sim.planner_overrides,
                "social_movability": False,
                "social_placement": False,
                "max_moves": 2,
            },
        )
        plan = two.make_plan(k, q, goal)
        checks["two_moves"] = True if plan.found else (None if plan.timed_out else False)
    if rep.plans_timed_out:
        return done("budget", "budget_no_plan")
    if checks["timed_out"]:
        # A check ran out of its budget without a plan: "no plan" is not proven.
        return done("budget", "budget_undecided")
    # Every check ended within its budget without a plan: a bounded planner's plans
    # would need more moves than it may make; an unbounded one's search is exhausted.
    return done("no_plan" if max_moves == 0 else "needs_more_moves")
