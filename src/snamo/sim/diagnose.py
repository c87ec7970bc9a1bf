"""Why a goal was not reached: a failure class decided by independent checks after the run.

From where the robot gave up, in the *true* world (every obstacle known with
its true outline and class; physically fixed ones, ``movable: false``, known
as such), in this order:

``unreachable``
    no path even with every movable obstacle removed (the navigation planner
    on the walls and fixed obstacles only);
``social``
    the run's planner finds no plan in the truth, but the same planner without
    the social rules (plain NAMO rules, same settings) does: S-NAMO's rules
    forbid every plan;
``needs_more_moves``
    reachable with the movables removed, yet no plan moving at most the run's
    ``max_moves`` obstacles exists in the truth, even under NAMO's rules
    (``diagnosis.two_moves`` says whether the two-move planner finds one, in at
    most 2 s: None when undecided);
``budget``
    the run's planner finds a plan in the truth, and the goal ended on a step
    or plan limit or after a plan that ran out of time;
``knowledge``
    the run's planner finds a plan in the truth but had none in what the robot
    knew when it gave up.

Each check is one planning call (the run's time budget); the planners are
built once per simulation.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from snamo.planners import Planner, make_planner
from snamo.world.knowledge import Knowledge
from snamo.world.world import World

if TYPE_CHECKING:
    from snamo.geometry import Pose
    from snamo.sim.report import GoalReport
    from snamo.sim.robot import Robot

#: The last, ``deadlock``, is decided during a run of several robots (not here): robots
#: of a wait-for cycle none of which can reach a place off the others' paths.
FAILURE_CLASSES = (
    "unreachable",
    "needs_more_moves",
    "social",
    "knowledge",
    "budget",
    "deadlock",
)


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


def _planner(sim: Robot, key: str, spec: str, **overrides: Any) -> Planner:
    cache: dict[str, Planner] = sim.__dict__.setdefault("_diagnosis_planners", {})
    if key not in cache:
        cache[key] = make_planner(spec, sim.scenario, **overrides)
    return cache[key]


def diagnose(sim: Robot, goal: Pose, rep: GoalReport) -> tuple[str, dict[str, Any]]:
    """``(failure_class, checks)`` for an unreached goal (module doc)."""
    q = sim.pose
    checks: dict[str, Any] = {
        "free_path": None,
        "planner_in_truth": None,
        "namo_rules_in_truth": None,
        "two_moves": None,
        "timed_out": False,
    }

    def found(p: Planner, k: Knowledge) -> bool:
        plan = p.make_plan(k, q, goal)
        checks["timed_out"] = bool(checks["timed_out"] or plan.timed_out)
        return plan.found

    fixed = World(
        sim.truth.bounds,
        sim.truth.walls,
        {i: o for i, o in sim.truth.obstacles.items() if not o.movable},
        sim.truth.taboo_zones,
    )
    nav = _planner(sim, "navigation", "navigation")
    checks["free_path"] = found(nav, truth_knowledge(sim, fixed))
    if not checks["free_path"]:
        return "unreachable", checks
    k = truth_knowledge(sim)
    own = _planner(sim, "own", sim.planner_name, **sim.planner_overrides)
    checks["planner_in_truth"] = found(own, k)
    if checks["planner_in_truth"]:
        limited = rep.failure is not None and "limit" in rep.failure
        budget = limited or rep.plans_timed_out > 0
        return ("budget" if budget else "knowledge"), checks
    social = sim.social_movability or sim.social_placement
    if social:
        namo = _planner(
            sim,
            "namo_rules",
            sim.planner_name,
            **{**sim.planner_overrides, "social_movability": False, "social_placement": False},
        )
        checks["namo_rules_in_truth"] = found(namo, k)
        if checks["namo_rules_in_truth"]:
            return "social", checks
    else:
        checks["namo_rules_in_truth"] = False
    max_moves = int(getattr(getattr(own, "config", None), "max_moves", 1))
    if max_moves < 2:
        # Informative only (the class is decided): a bounded search, None if undecided.
        budget = min(float(getattr(getattr(own, "config", None), "time_budget_s", 10.0)), 2.0)
        two = _planner(
            sim,
            "two_moves",
            sim.planner_name,
            **{
                **sim.planner_overrides,
                "social_movability": False,
                "social_placement": False,
                "max_moves": 2,
                "time_budget_s": budget,
            },
        )
        plan = two.make_plan(k, q, goal)
        checks["two_moves"] = True if plan.found else (None if plan.timed_out else False)
    return "needs_more_moves", checks
