"""Many-move S-NAMO by select-connect: the fallback of a Wu & Levihn planner of
``max_moves`` 0 (as many moves as needed) with ``select_connect`` on (the default).

The paper's planner (``snamo``, or ``namo``) searches its one-move plans first, with
its whole budget and every part of it (the obligation of a box left in a taboo zone,
the people term, the look when stuck and the keep of the next goal after the call;
with ``robust`` the factory plugs the nested search in instead). Only when that
search ends without a plan and budget is left, :func:`select_connect` goes on with
Stilman & Kuffner's select-connect (:class:`~snamo.planners.stilman.StilmanPlanner`)
under the same rules and settings,
on what is left of the call's budget: S-NAMO's white-list and observation detour on
every move, no release in a taboo zone, the weighted placement cost of each release
(``social_weight``), turns with ``rotations``. Select-connect's own first step at its
root is that same one-move search (the one that just ended without a plan): it is
skipped there, and kept deeper, where it ends SC's moves with the best single move.

Why select-connect rather than the nested search of several moves of
:mod:`snamo.planners.many_moves` (``select_connect=false``, or ``robust``, and the
search of ``max_moves`` N >= 2): the nested search grows about 40-fold per move added
(docs/benchmarks.md, "Plans of many moves"), so that most goals needing three moves or
more ended undecided on its budget, while select-connect's RCH names the obstacle to
move next. The nested search was also tried after a select-connect that ends without
a plan, on the rest of the budget: on the 38 goals of the study's worlds measured
(2026-12-24), it reached no goal more and took 7 times the work (60.5 million
expansions against 8.5), turning 6 goals with no plan into undecided ones; it is not
done.
"""

from __future__ import annotations

from dataclasses import fields
from typing import TYPE_CHECKING, Any

from snamo.geometry import Pose
from snamo.planners.plan import Plan, PlanStats
from snamo.planners.stilman import StilmanPlanner
from snamo.planners.stilman.search import _Search
from snamo.world.knowledge import Knowledge

if TYPE_CHECKING:
    from snamo.planners.call import Call
    from snamo.planners.wu_levihn import WuLevihnPlanner


class AfterOneMove(StilmanPlanner):
    """Select-connect whose root skips the one-move step (its caller's search, which
    ended without a plan); deeper nodes keep it."""

    def _one_move(self, s: _Search, k: Knowledge, q: Pose, depth: int) -> Plan | None:
        return None if depth == 0 else super()._one_move(s, k, q, depth)


def _sc_of(planner: WuLevihnPlanner, k: Knowledge) -> AfterOneMove:
    """The planner's select-connect (built on first use; its grid its own)."""
    sc = getattr(planner, "_select_connect", None)
    if sc is None:
        sc = AfterOneMove(
            planner.config, planner.robot, k.bounds, planner.resolution,
            clock=planner.clock, social_settings=planner._social_settings,
        )  # fmt: skip
        planner._select_connect = sc  # type: ignore[attr-defined]
    return sc


def select_connect(planner: WuLevihnPlanner, call: Call) -> None:
    """The call's plan by select-connect when its one-move search found none (module
    doc), within what is left of the call's budget; sets ``call.p_opt`` when it finds
    one. Its work counts in the call's statistics and budget (its expansions and
    searches added to the call's search's counters, as the social layer's cells are),
    and a select-connect cut short by the budget marks the call out of budget."""
    budget: dict[str, Any]
    search = call.search
    if call.expansion_limit is not None and search is not None:
        left = call.expansion_limit - search.expansions
        if left < 1:
            return
        budget = {"expansion_budget": left}
    else:
        left_s = call.deadline - call.clock()
        if left_s <= 0.0:
            return
        budget = {"time_budget_s": left_s, "expansion_budget": None}
    sc = _sc_of(planner, call.knowledge)
    sc.config = planner.config.with_(**budget)
    plan = sc.make_plan(call.knowledge, call.q_r, call.q_goal)
    add_stats(call.stats, plan.stats)
    if search is not None:
        search.expansions += plan.stats.expansions
        search.calls += plan.stats.astar_calls
    if plan.timed_out:  # the caller says so, in the plan's reason too
        call.timed_out = True
        for what in ("expansion", "time"):
            plan.reason = plan.reason.removesuffix(f" ({what} budget exhausted: best plan so far)")
    if plan.found:
        call.p_opt = plan
    elif call.p_opt.reason == "no plan found":
        call.p_opt.reason = "no plan found (one move, then select-connect)"


def add_stats(total: PlanStats, part: PlanStats) -> None:
    """``total`` += ``part``, field by field, but for what the caller's search counters
    and clock give (expansions, searches, planning time)."""
    for f in fields(PlanStats):
        if f.name not in ("planning_time_s", "expansions", "astar_calls"):
            setattr(total, f.name, getattr(total, f.name) + getattr(part, f.name))
