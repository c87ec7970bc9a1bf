"""Planner settings and the named variants (navigation, namo, snamo).

One planner, switchable parts: each social extension, the opening filter, the
cost bound and the obstacle ordering can be turned off on their own for
ablation studies. With ``opening_filter``, ``cost_bound`` and
``obstacle_ordering`` all off the planner is an exhaustive search over every
candidate obstacle, action and push length (the local-optimality reference).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, fields, replace
from typing import Any

from snamo.scenario.model import Scenario, SensorSpec, planner_setting_problem


@dataclass(frozen=True)
class PlannerConfig:
    name: str = "snamo"
    #: False: never move anything (plain navigation).
    allow_moves: bool = True
    #: Social movability evaluation: white-list, unknown obstacles need an observation c0.
    social_movability: bool = True
    #: Social placement choice: no moved obstacle may end in a taboo zone.
    social_placement: bool = True
    #: Levihn & Stilman's check-new-opening filter before each c3 search.
    opening_filter: bool = True
    #: Stop a push simulation once C_est exceeds cost(p_opt).
    cost_bound: bool = True
    #: Levihn 2014 iteration (sorted lower bounds, early stop); off = every candidate.
    obstacle_ordering: bool = True
    push_cost: float = 2.0
    push_step: float = 0.05
    time_budget_s: float = 10.0
    #: Bound each call by this many grid search expansions (cells expanded by its A*,
    #: multi-goal A* and Dijkstra searches) instead of by ``time_budget_s``: the same
    #: plans on a loaded laptop and on a cluster. None: the time budget. Default: the
    #: environment variable :data:`EXPANSION_BUDGET_ENV` when set (the tests set it).
    expansion_budget: int | None = None
    #: Gap between the robot disc and the obstacle edge at q_manip (metres).
    manip_clearance: float = 0.01
    #: Longest push considered (metres); None = the world's diagonal.
    max_push: float | None = None
    #: Obstacles one plan may move: 1 as in the paper (class L1); N >= 2 searches, when
    #: no one-move plan exists, plans that move 2, 3, ... N obstacles in sequence
    #: (extension, :mod:`snamo.planners.many_moves`); 0: as many as needed.
    max_moves: int = 1
    #: In plans of several moves, may a later move push an obstacle an earlier one
    #: moved (in another direction: a box pushed through a door, then aside)? Off:
    #: every obstacle moved at most once (Stilman's class LP1).
    move_again: bool = True
    #: Plans of as many moves as needed (``max_moves`` 0): when the one-move search
    #: finds none, Stilman's select-connect under the planner's rules on what is left
    #: of the budget (:mod:`snamo.planners.stilman.fallback`). Off, or with ``robust``
    #: (select-connect's transfers are not costed by the push model): the nested
    #: search of :mod:`~snamo.planners.many_moves` instead.
    select_connect: bool = True
    #: Weight W of the social placement cost: a plan pays W x the placement cost of the
    #: moved obstacle's final footprint (snamo.social; beyond the paper). 0: off.
    social_weight: float = 0.0
    #: Social cost from which a cell is taboo (auto taboo zones, for maps nobody
    #: annotated; applies with social_placement). None: off.
    auto_taboo: float | None = None
    #: Reuse work across calls where it is proven safe: goal cost fields kept from
    #: earlier calls while they stay lower bounds (no cell freed since), and push
    #: step checks of an action while nothing near its sweep changed. Off: every
    #: call from scratch (same plans, same costs; for benchmarks and tests).
    incremental: bool = True
    #: The robot may turn an obstacle it holds (never a push-only one), by this unit
    #: angle (namosim's ``robot_rotation_unit_angle``, 15 deg), each unit costing this
    #: many translation steps (namosim's ``rotation_unit_cost``, 2), times ``push_cost``
    #: while holding. On in ``stilman`` (namosim's ``forbid_rotations`` off); off by
    #: default elsewhere (the paper's pushes and pulls): with it, many-move S-NAMO's
    #: moves that make room for later ones may end with a turn
    #: (:mod:`snamo.planners.many_moves`).
    rotations: bool = False
    rotation_unit_deg: float = 15.0
    rotation_unit_cost: float = 2.0
    #: People-aware planning (issue 22, :mod:`snamo.planners.people`), on whenever the
    #: scenario has people: their bodies are hard obstacles, their personal space a cost
    #: in transit and a temporary taboo zone; false: plan as without people (the executor
    #: still never lets the robot touch one).
    humans: bool = True
    #: Prediction horizon of people's motion (seconds; constant velocity).
    human_horizon_s: float = 3.0
    #: Peak of the personal-space cost (a move through the centre of someone's space
    #: costs 1 + this many times its length).
    human_weight: float = 4.0
    #: The choice of obstacle and push pays people too (:class:`snamo.planners.people.
    #: PeopleTerm`, in the planner's action evaluation): a push leg through someone's
    #: personal space costs like a transit move there, and no push sweeps its obstacle
    #: across a person's personal space or a walker's predicted track. false: only the
    #: chosen plan's transit legs are re-routed for people.
    human_actions: bool = True
    #: A push pauses while a person is this close (metres, surface to surface, to the
    #: robot or the pushed obstacle) and resumes when they have gone.
    push_pause_m: float = 1.0
    #: Longest wait for a person who blocks the way before re-planning (seconds); after
    #: as many seconds of waiting for the same standing person in a goal, the robot
    #: plans with their whole personal space closed, or passes them if no way avoids it
    #: (``human_pass``).
    human_wait_max_s: float = 10.0
    #: Pass someone standing in the way for good when no way avoids their personal
    #: space (after ``human_wait_max_s`` of waiting for them; never touching them, the
    #: entry counted). false: pass them only by a plan that keeps out of their space,
    #: else wait on (and ask, with ``ask_to_pass``); a goal lost so is class ``people``.
    human_pass: bool = True
    #: Re-plan when a person's prediction moved by more than this (metres).
    human_replan_m: float = 0.5
    #: Plan knowing pushes can go wrong (issue 23, :mod:`snamo.planners.robust`): a push
    #: costs its expected cost (slip probability x a re-approach bound on top), its
    #: end and its sweep keep ``robust_k`` standard deviations of the expected drift
    #: from taboo zones (plans keeping less rank after), and a push through a zone
    #: needs what it sweeps there observed. Reads the push model the run executes
    #: pushes with (the scenario's ``push_model:`` scaled by ``--push-noise``); without
    #: one it changes nothing.
    robust: bool = False
    robust_k: float = 2.0
    #: Look when stuck (issue 19, :mod:`snamo.planners.stuck_look`): when a call finds
    #: no plan, a plan that goes and looks at an obstacle known only in part whose
    #: unseen part could open a way (the simulator executes it and plans again;
    #: bounded). Never changes a plan found. false: the robot gives up there.
    look_when_stuck: bool = True
    #: Keep the next goal (issue 19, :mod:`snamo.sim.next_goal`): a plan that moves an
    #: obstacle to where, in what the robot knows, its next goal would have no plan
    #: (and has one with the obstacle where it is) is refused for the next best plan
    #: ending it elsewhere, if there is one. Never loses the current goal for the next.
    keep_next_goal: bool = True

    def __post_init__(self) -> None:
        """Refuse settings out of range (the same ranges as scenario files)."""
        for f in fields(self):
            problem = planner_setting_problem(f.name, getattr(self, f.name))
            if problem is not None:
                raise ValueError(f"planner {self.name!r}: {problem}")

    def with_(self, **changes: Any) -> PlannerConfig:
        return replace(self, **changes)


#: The named variants. ``namo`` is Wu & Levihn: every obstacle is a candidate
#: until a push fails, taboo zones ignored; ``snamo`` adds both extensions.
VARIANTS: dict[str, dict[str, Any]] = {
    "navigation": {
        "allow_moves": False,
        "social_movability": False,
        "social_placement": False,
        "keep_next_goal": False,
    },
    "namo": {"social_movability": False, "social_placement": False, "keep_next_goal": False},
    "snamo": {},
    "stilman": {
        "social_movability": False,
        "social_placement": False,
        "max_moves": 0,
        "rotations": True,
        "keep_next_goal": False,
    },
}


#: Environment variable giving the default ``expansion_budget`` of every planner whose
#: scenario and settings give none (``snamo`` processes and batch workers it starts).
EXPANSION_BUDGET_ENV = "SNAMO_EXPANSION_BUDGET"


def default_expansion_budget() -> int | None:
    """The expansion budget of :data:`EXPANSION_BUDGET_ENV`, or None (unset or empty).
    Raises ValueError when it is not a positive integer."""
    raw = os.environ.get(EXPANSION_BUDGET_ENV, "").strip()
    if not raw:
        return None
    try:
        value = int(float(raw))
    except ValueError:
        value = 0
    if value < 1 or float(raw) != value:
        raise ValueError(f"{EXPANSION_BUDGET_ENV}={raw!r} is not a positive whole number")
    return value


def split_spec(spec: str) -> tuple[str, dict[str, Any]]:
    """``"snamo:opening_filter=false:push_cost=2"`` -> ``("snamo", {"opening_filter": False,
    "push_cost": 2.0})``: a name, then ``:``-separated ``field=value`` settings of
    :class:`PlannerConfig` (booleans true/false/on/off/1/0, numbers). Raises ValueError."""
    name, _, rest = spec.partition(":")
    fields_ = {f.name for f in fields(PlannerConfig)} - {"name"}
    defaults = PlannerConfig()
    out: dict[str, Any] = {}
    for item in filter(None, (x.strip() for x in rest.split(":"))):
        key, eq, raw = (t.strip() for t in item.partition("="))
        if not eq or key not in fields_:
            valid = ", ".join(sorted(fields_))
            raise ValueError(
                f"planner {spec!r}: {item!r} is not field=value with a field of {valid}"
            )
        default = getattr(defaults, key)
        try:
            if isinstance(default, bool):
                if raw.lower() not in ("true", "false", "1", "0", "on", "off"):
                    raise ValueError
                out[key] = raw.lower() in ("true", "1", "on")
            elif key == "expansion_budget":
                value = float(raw)
                if value != int(value):
                    raise ValueError
                out[key] = int(value)
            elif default is None or isinstance(default, float):
                out[key] = float(raw)
            else:
                out[key] = type(default)(raw)
        except ValueError:
            raise ValueError(f"planner {spec!r}: bad value {raw!r} for {key}") from None
        problem = planner_setting_problem(key, out[key])
        if problem is not None:
            raise ValueError(f"planner {spec!r}: {problem}")
    if name.strip() == "stilman" and out.get("robust"):
        raise ValueError(
            f"planner {spec!r}: robust is a setting of navigation, namo and snamo (the Wu & "
            "Levihn planners); stilman's transfers are not costed by the push model"
        )
    return name.strip(), out


def config_for(variant: str, scenario: Scenario | None = None, **overrides: Any) -> PlannerConfig:
    """The configuration of a named variant (or a spec ``name:field=value:...``), with a
    scenario's planner settings applied, then the spec's settings, then ``overrides``.
    ``expansion_budget`` defaults to :data:`EXPANSION_BUDGET_ENV` unless the spec or
    ``overrides`` give a ``time_budget_s`` (or an ``expansion_budget``, None included)."""
    variant, settings = split_spec(variant)
    overrides = {**settings, **overrides}
    if variant not in VARIANTS:
        raise ValueError(f"unknown planner {variant!r}; choose one of {', '.join(VARIANTS)}")
    base: dict[str, Any] = {"name": variant, **VARIANTS[variant]}
    if "time_budget_s" not in overrides:  # a time budget asked for is a time budget
        base["expansion_budget"] = default_expansion_budget()
    if scenario is not None:
        p = scenario.planner
        base.update(
            push_cost=p.push_cost,
            push_step=scenario.push_step,
            time_budget_s=p.time_budget_s,
            max_moves=p.max_moves,
            social_weight=p.social_cost.weight,
            auto_taboo=p.social_cost.auto_taboo,
        )
        if p.expansion_budget is not None:
            base["expansion_budget"] = p.expansion_budget
        if variant != "stilman":  # a file's robust is the Wu & Levihn planners' setting
            base.update(robust=p.robust, robust_k=p.robust_k)
        if variant == "stilman" and p.max_moves == 1:
            base["max_moves"] = 0  # the file's default (one move) is the paper planner's
    base.update(overrides)
    return PlannerConfig(**base)


@dataclass(frozen=True)
class RobotModel:
    """What the planner needs of the robot: its radius and sensors (the geometric one
    for the look before a push into a taboo zone, :mod:`snamo.planners.lookahead`)."""

    radius: float
    semantic: SensorSpec
    geometric: SensorSpec | None = None
