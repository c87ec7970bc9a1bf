"""Planner settings: one validation path for files and specs; the time budget on an
injected clock (counts, never wall time)."""

from __future__ import annotations

import pytest

from snamo.errors import ScenarioError
from snamo.planners import make_planner, parse_planner_spec
from snamo.planners.config import PlannerConfig
from snamo.scenario.load import scenario_from_dict
from snamo.scenario.write import scenario_to_dict
from worlds import corridor_world, knowledge_of


@pytest.mark.parametrize(
    ("setting", "value"),
    [("push_cost", 0.5), ("push_cost", 0.999), ("push_step", 0.0), ("time_budget_s", -1.0),
     ("max_moves", -1), ("expansion_budget", 0)],
    # social_weight and auto_taboo: files spell them planner.social_cost.{weight,auto_taboo}
)  # fmt: skip
def test_out_of_range_settings_are_refused_by_specs_and_files(setting: str, value: float) -> None:
    spec = f"snamo:{setting}={value}"
    with pytest.raises(ValueError, match=setting):
        parse_planner_spec(spec)
    with pytest.raises(ValueError, match=setting):
        PlannerConfig(**{setting: value})
    s = corridor_world()
    doc = scenario_to_dict(s)
    doc["planner"][setting] = value
    with pytest.raises(ScenarioError, match=setting):
        scenario_from_dict(doc, "hand.yaml")


@pytest.mark.parametrize(("setting", "key", "value"),
                         [("social_weight", "weight", -1.0), ("auto_taboo", "auto_taboo", 1.5),
                          ("auto_taboo", "auto_taboo", 0.0)])  # fmt: skip
def test_out_of_range_social_settings_are_refused(setting: str, key: str, value: float) -> None:
    with pytest.raises(ValueError, match=setting):
        parse_planner_spec(f"snamo:{setting}={value}")
    doc = scenario_to_dict(corridor_world())
    doc["planner"]["social_cost"] = {key: value}
    with pytest.raises(ScenarioError, match=key):
        scenario_from_dict(doc, "hand.yaml")


def test_in_range_settings_are_accepted_by_specs_and_files() -> None:
    name, settings = parse_planner_spec("snamo:push_cost=1:max_moves=2:push_step=0.05")
    assert (name, settings) == ("snamo", {"push_cost": 1.0, "max_moves": 2, "push_step": 0.05})
    doc = scenario_to_dict(corridor_world())
    doc["planner"].update(push_cost=1.0, max_moves=2)
    assert scenario_from_dict(doc, "hand.yaml").planner.push_cost == 1.0


class TickClock:
    """A clock that advances by ``tick`` each time it is read, and counts its reads."""

    def __init__(self, tick: float) -> None:
        self.t, self.tick, self.reads = 0.0, tick, 0

    def __call__(self) -> float:
        self.reads += 1
        self.t += self.tick
        return self.t


def test_budget_runs_out_on_the_injected_clock_and_the_plan_says_so() -> None:
    s = corridor_world()
    k = knowledge_of(s)
    ok = make_planner("snamo", s).make_plan(k, s.robot.start, s.robot.goals[0])
    assert ok.found and ok.obstacle_id == "box_1" and not ok.timed_out
    planner = make_planner("snamo", s, time_budget_s=1.0)
    planner.clock = TickClock(10.0)  # every read jumps past the deadline
    plan = planner.make_plan(k, s.robot.start, s.robot.goals[0])
    assert plan.timed_out
    assert "time budget exhausted" in plan.reason
    # Out of time at the first check: no obstacle evaluated, no push step simulated.
    assert plan.stats.obstacles_evaluated == 0
    assert plan.stats.steps_simulated == 0


def test_budget_stops_the_search_after_the_deadline_without_new_work() -> None:
    s = corridor_world()
    k = knowledge_of(s)
    reads_in_full = TickClock(0.0)
    planner = make_planner("snamo", s, expansion_budget=None)  # the clock's reads as timed
    planner.clock = reads_in_full
    full = planner.make_plan(k, s.robot.start, s.robot.goals[0])
    assert full.found and not full.timed_out
    n = reads_in_full.reads
    assert n > 6
    for cut in (3, n // 2, n - 3):
        clock = TickClock(1.0)
        planner = make_planner("snamo", s, time_budget_s=cut - 0.5)
        planner.clock = clock
        plan = planner.make_plan(k, s.robot.start, s.robot.goals[0])
        assert plan.timed_out
        # The deadline is passed at read cut + 1. After it, each grid search already
        # under way stops at its next clock read, every later one returns at its first,
        # and the planner's own checks are sticky: a handful of reads, whatever the
        # size of the work left (here about half of it).
        assert clock.reads <= cut + 10


class SlowClock:
    """A machine a million times slower: every read advances 1000 s."""

    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        self.t += 1000.0
        return self.t


def test_an_expansion_budget_gives_the_same_plans_on_any_machine() -> None:
    """Bounded by search work, a call plans the same on a fast clock and on a clock
    that makes every deadline pass at once (a time budget times out there)."""
    s = corridor_world()
    k = knowledge_of(s)
    fast = make_planner("snamo", s, expansion_budget=10**6)
    ref = fast.make_plan(k, s.robot.start, s.robot.goals[0])
    assert ref.found and not ref.timed_out and 0 < ref.stats.expansions < 10**6
    slow = make_planner("snamo", s, expansion_budget=10**6)
    slow.clock = SlowClock()  # type: ignore[attr-defined]
    plan = slow.make_plan(k, s.robot.start, s.robot.goals[0])
    assert not plan.timed_out and plan.cost == ref.cost and plan.reason == ref.reason
    assert plan.stats.expansions == ref.stats.expansions
    timed = make_planner("snamo", s, time_budget_s=10.0, expansion_budget=None)
    timed.clock = SlowClock()  # type: ignore[attr-defined]
    assert timed.make_plan(k, s.robot.start, s.robot.goals[0]).timed_out


def test_an_expansion_budget_stops_the_call_exactly_and_says_so() -> None:
    s = corridor_world()
    k = knowledge_of(s)
    full = make_planner("snamo", s, expansion_budget=10**6).make_plan(
        k, s.robot.start, s.robot.goals[0]
    )
    for budget in (1, 50, full.stats.expansions // 2):
        p = make_planner("snamo", s, expansion_budget=budget)
        plan = p.make_plan(k, s.robot.start, s.robot.goals[0])
        assert plan.timed_out and "expansion budget exhausted" in plan.reason
        assert plan.stats.expansions == budget  # the searches stop at the count exactly
        again = make_planner("snamo", s, expansion_budget=budget)
        assert str(again.make_plan(k, s.robot.start, s.robot.goals[0])) == str(plan)


def test_the_expansion_budget_from_specs_files_and_the_environment(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from snamo.planners.config import EXPANSION_BUDGET_ENV, config_for

    assert parse_planner_spec("snamo:expansion_budget=5000")[1] == {"expansion_budget": 5000}
    with pytest.raises(ValueError, match="expansion_budget"):
        parse_planner_spec("snamo:expansion_budget=12.5")
    s = corridor_world()
    doc = scenario_to_dict(s)
    doc["planner"]["expansion_budget"] = 123456
    s2 = scenario_from_dict(doc, "hand.yaml")
    assert s2.planner.expansion_budget == 123456
    assert scenario_to_dict(s2)["planner"]["expansion_budget"] == 123456
    monkeypatch.setenv(EXPANSION_BUDGET_ENV, "777")
    assert config_for("snamo", s).expansion_budget == 777
    assert config_for("snamo", s2).expansion_budget == 123456  # the file's first
    assert config_for("snamo:expansion_budget=9", s2).expansion_budget == 9
    assert config_for("snamo", s, time_budget_s=2.0).expansion_budget is None
    monkeypatch.setenv(EXPANSION_BUDGET_ENV, "")
    assert config_for("snamo", s).expansion_budget is None
    monkeypatch.setenv(EXPANSION_BUDGET_ENV, "lots")
    with pytest.raises(ValueError, match=EXPANSION_BUDGET_ENV):
        config_for("snamo", s)


def test_the_report_says_what_the_plans_expanded() -> None:
    from snamo.sim import run_scenario

    rep = run_scenario(corridor_world(), "snamo", expansion_budget=10**6).report
    assert rep.planner["expansion_budget"] == 10**6
    g = rep.goals[0]
    assert g.reached and g.expansions > 0
    assert g.to_dict()["expansions"] == g.expansions


def test_building_the_grid_counts_against_the_budget_and_goes_on_next_call() -> None:
    """The first call of a planner rasterises every entity inside its clock: a deadline
    passing there ends the call before any search (timed out), and the next call goes
    on from the entities done, to the plan a fresh planner makes."""
    s = corridor_world()
    k = knowledge_of(s)
    ref = make_planner("snamo", s, expansion_budget=None).make_plan(
        k, s.robot.start, s.robot.goals[0]
    )
    planner = make_planner("snamo", s, time_budget_s=2.5, expansion_budget=None)
    planner.clock = TickClock(1.0)  # t0 = 1, deadline 3.5: the third entity check stops
    first = planner.make_plan(k, s.robot.start, s.robot.goals[0])
    assert first.timed_out and not first.found and "time budget exhausted" in first.reason
    assert first.stats.expansions == 0 and first.stats.astar_calls == 0
    gw = planner.gw  # type: ignore[attr-defined]
    n_entities = len(k.walls) + len(k.obstacles)
    assert 0 < len(gw.grid.ids()) < n_entities  # some entities rasterised, not all
    planner.config = planner.config.with_(time_budget_s=1e6)  # type: ignore[attr-defined]
    second = planner.make_plan(k, s.robot.start, s.robot.goals[0])
    assert len(gw.grid.ids()) == n_entities
    assert second.found and not second.timed_out
    assert second.cost == ref.cost and second.reason == ref.reason
