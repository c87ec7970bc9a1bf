"""Many-move S-NAMO on its expansion budget (issue 21): a call of a planner of several
moves per plan that ran out of budget without a plan is undecided, not beaten, so the
robot may look when stuck after it (:func:`snamo.sim.look_when_stuck.undecided_may_look`);
the one-move planners keep issue 19's rule (no look after a call cut short), and no plan
call changes."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import snamo.sim.look_when_stuck as lws
from random_worlds import small_world
from snamo import load_scenario
from snamo.planners import make_planner
from snamo.sim import run_scenario
from snamo.sim.look_when_stuck import LOOK_WHEN_STUCK
from snamo.sim.simulator import RunResult, SimOptions

#: ``snamo generate 4 20 10x10`` world 10 (the many-moves study, docs/benchmarks.md):
#: goal 1 is behind box_8, known only in part from where the robot plans it.
KEYHOLE = Path(__file__).parent / "data" / "study" / "gen-r4-o20-10x10-s0-10.yaml"
#: The study's bound (``SNAMO_EXPANSION_BUDGET=2000000`` in the issue's runs).
STUDY_BUDGET = 2_000_000
NO_DIAG = SimOptions(diagnose=False)


#: Many-move S-NAMO's nested search (``select_connect`` off): the search these tests
#: are about (select-connect, the default of ``max_moves`` 0, is tested below).
NESTED = "snamo:max_moves=0:select_connect=false"


def _run(s: object, planner: str, budget: int) -> RunResult:
    res = run_scenario(s, planner, options=NO_DIAG, expansion_budget=budget)  # type: ignore[arg-type]
    assert isinstance(res, RunResult)
    return res


def _old_rule(monkeypatch: pytest.MonkeyPatch) -> None:
    """The code before issue 21's change: no look after a call cut short, any planner."""
    monkeypatch.setattr(lws, "undecided_may_look", lambda planner: False)


def test_many_move_snamo_looks_after_a_search_cut_short_and_reaches_the_goal() -> None:
    """With 2 million expansions per call, the two-move search from what the robot
    knows at goal 1 needs 3.6 million and the three-move one 29.5 million (no plan in
    either: box_8 is known in part, its known outline's actions do not open the
    way), so the call runs out of budget; the robot used to give up there (class
    ``budget``, ``test_..._gave_up_...`` below). It now looks at the obstacles known in
    part that could open a way, plans again and reaches both goals: a two-move plan
    (box_1, then box_8) once box_8 is seen whole."""
    res = _run(load_scenario(KEYHOLE), NESTED, STUDY_BUDGET)
    goals = res.report.goals
    assert [g.reached for g in goals] == [True, True]
    g1 = goals[1]
    assert g1.replan_reasons.get(LOOK_WHEN_STUCK, 0) >= 1
    g1_plans = [p.plan for p in res.trace.plans if p.goal == 1]
    cut = [i for i, p in enumerate(g1_plans) if p.timed_out and not p.found]
    assert cut, "the search of goal 1 is no longer cut short: the test lost its point"
    assert g1_plans[cut[0] + 1].looks_at is not None  # the look follows the cut-short call
    assert {"box_1", "box_8"} <= {m.id for m in g1.moved}
    assert all(g.taboo_intrusions == 0 for g in goals)


def test_many_move_snamo_gave_up_on_its_budget_before(monkeypatch: pytest.MonkeyPatch) -> None:
    """The same run under the old rule: goal 1 ends on the call cut short."""
    _old_rule(monkeypatch)
    res = _run(load_scenario(KEYHOLE), NESTED, STUDY_BUDGET)
    g1 = res.report.goals[1]
    assert not g1.reached and LOOK_WHEN_STUCK not in g1.replan_reasons
    assert "expansion budget exhausted" in (g1.failure or "")


def test_many_move_snamo_by_select_connect_needs_no_look_there() -> None:
    """Many-move S-NAMO's default search (select-connect after the one-move search)
    on the same world: no call of goal 1 runs out of its budget (the nested search's
    three-move search needed 29.5 million expansions there) and the robot reaches
    both goals, box_1 then box_8 moved, in about a quarter of the nested search's
    work with its look (516,756 expansions for goal 1 against 2,628,389)."""
    res = _run(load_scenario(KEYHOLE), "snamo:max_moves=0", STUDY_BUDGET)
    goals = res.report.goals
    assert [g.reached for g in goals] == [True, True]
    g1_plans = [p.plan for p in res.trace.plans if p.goal == 1]
    assert not any(p.timed_out for p in g1_plans)
    assert LOOK_WHEN_STUCK not in goals[1].replan_reasons
    assert {"box_1", "box_8"} <= {m.id for m in goals[1].moved}
    assert goals[1].expansions < STUDY_BUDGET
    assert any(p.reason.startswith("stilman:") for p in g1_plans)  # select-connect's plan
    assert all(g.taboo_intrusions == 0 for g in goals)


@pytest.mark.parametrize(
    ("planner", "may"),
    [
        ("snamo:max_moves=0", True),
        ("snamo:max_moves=2", True),
        ("namo:max_moves=3", True),
        ("snamo", False),
        ("namo", False),
        ("stilman", True),  # several moves; its look is its one-move planner's
        ("navigation", False),
    ],
)
def test_only_planners_of_several_moves_look_after_a_call_cut_short(
    planner: str, may: bool
) -> None:
    """The one-move planners (the defaults ``snamo`` and ``namo``, and ``navigation``)
    keep issue 19's rule; ``stilman``, of many moves too, looks as many-move S-NAMO."""
    assert lws.undecided_may_look(make_planner(planner, load_scenario(KEYHOLE))) is may


def _same_run(a: RunResult, b: RunResult) -> None:
    """Every plan call and every goal's outcome equal (timings apart)."""
    pa, pb = [p.plan for p in a.trace.plans], [p.plan for p in b.trace.plans]
    assert [(p.found, p.cost, p.reason, p.stats.expansions) for p in pa] == [
        (p.found, p.cost, p.reason, p.stats.expansions) for p in pb
    ]
    keys = ("reached", "failure", "pushes", "push_length", "transit_length", "steps", "expansions")

    def outcome(r: RunResult) -> list[list[object]]:
        return [[getattr(g, k) for k in keys] for g in r.report.goals]

    assert outcome(a) == outcome(b)


@settings(max_examples=max(1, settings.default.max_examples // 5))
@given(
    seed=st.integers(0, 2**16),
    n=st.integers(1, 5),
    planner=st.sampled_from(["snamo:max_moves=0", "snamo:max_moves=2", "snamo", "namo"]),
    budget=st.sampled_from([3_000, 30_000, 300_000]),
)
def test_plans_equal_the_old_rules_until_a_search_is_cut_short(
    seed: int, n: int, planner: str, budget: int
) -> None:
    """On small random worlds and budgets: the one-move planners' runs are identical
    to the old rule's (plans, costs, expansions, outcomes), and so are the many-move
    planner's wherever no call ran out of budget without a plan; where one did, every
    plan call up to it is identical, and the next is a look when stuck or the goal
    ends there as before. The planner itself is not changed: its plans are checked
    against the independent reference in tests/test_reference_many.py."""
    s = small_world(seed, n)
    new = _run(s, planner, budget)
    with pytest.MonkeyPatch.context() as mp:
        _old_rule(mp)
        old = _run(s, planner, budget)
    cut = next(
        (i for i, p in enumerate(old.trace.plans) if p.plan.timed_out and not p.plan.found), None
    )
    if cut is None or planner in ("snamo", "namo"):
        _same_run(new, old)
        return
    pn, po = new.trace.plans, old.trace.plans
    head = [(p.plan.found, p.plan.cost, p.plan.reason) for p in po[: cut + 1]]
    assert [(p.plan.found, p.plan.cost, p.plan.reason) for p in pn[: cut + 1]] == head
    if len(pn) > cut + 1 and pn[cut + 1].goal == po[cut].goal:
        assert pn[cut + 1].plan.looks_at is not None
