"""Planners, registered by name. Every planner has the same interface::

    planner.make_plan(knowledge, q_r, q_goal) -> Plan

so the simulator never knows which one it drives.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

from snamo.geometry import Pose
from snamo.planners.config import VARIANTS, PlannerConfig, RobotModel, config_for, split_spec
from snamo.planners.plan import Action, Component, Kind, Plan, PlanStats
from snamo.scenario.model import Scenario
from snamo.world.knowledge import Knowledge


class Planner(Protocol):
    name: str

    def make_plan(self, knowledge: Knowledge, q_r: Pose, q_goal: Pose) -> Plan: ...


PlannerFactory = Callable[..., Planner]
_REGISTRY: dict[str, PlannerFactory] = {}


def register_planner(name: str, factory: PlannerFactory) -> None:
    """Make ``factory(scenario, **overrides)`` available under ``name``."""
    _REGISTRY[name] = factory


def available_planners() -> list[str]:
    return list(_REGISTRY)


def parse_planner_spec(spec: str) -> tuple[str, dict[str, Any]]:
    """``"snamo:opening_filter=false:push_cost=2"`` -> ``("snamo", {...})``.

    A registered planner name, optionally followed by ``:``-separated
    ``field=value`` settings of :class:`PlannerConfig` (see
    :func:`~snamo.planners.config.split_spec`). Raises ValueError.
    """
    name, settings = split_spec(spec)
    if name not in _REGISTRY:
        raise ValueError(f"unknown planner {name!r}; choose one of {', '.join(_REGISTRY)}")
    return name, settings


def make_planner(name: str, scenario: Scenario, **overrides: Any) -> Planner:
    """A planner by name for ``scenario``; ``overrides`` set PlannerConfig fields
    (e.g. ``opening_filter=False`` for an ablation). ``name`` may carry settings
    itself: ``"snamo:opening_filter=false"`` (see :func:`parse_planner_spec`).

    In a scenario with people, the planner is wrapped in
    :class:`~snamo.planners.people.PeopleAware` (people-aware planning; a pass-through
    with the setting ``humans=false`` or while the robot has seen nobody)."""
    base, settings = parse_planner_spec(name)
    planner = _REGISTRY[base](scenario, **{**settings, **overrides})
    if getattr(scenario, "humans", ()) and hasattr(planner, "config"):
        from snamo.planners.people import PeopleAware

        planner = PeopleAware(planner, scenario.robot.radius)
    return planner


def robot_model(scenario: Scenario) -> RobotModel:
    """What every planner knows of the scenario's robot: its radius and both sensors
    (the semantic one for observation detours, the geometric one for the look when
    stuck and the observed-placement rule)."""
    r = scenario.robot
    return RobotModel(r.radius, r.semantic, r.geometric)


def _wu_levihn_factory(variant: str) -> PlannerFactory:
    def factory(scenario: Scenario, **overrides: Any) -> Planner:
        from snamo.planners.wu_levihn import Fallback, WuLevihnPlanner

        cfg = config_for(variant, scenario, **overrides)
        robot = robot_model(scenario)
        fallback: Fallback | None = None
        sc = cfg.max_moves == 0 and cfg.select_connect and not cfg.robust
        if sc:  # as many moves as needed: select-connect after the one-move search
            from snamo.planners.stilman.fallback import select_connect

            fallback = select_connect
        elif cfg.max_moves != 1:  # plans of several moves, plugged into the core
            from snamo.planners.many_moves import many_moves

            fallback = many_moves
        planner = WuLevihnPlanner(
            cfg,
            robot,
            scenario.world.bounds,
            scenario.resolution,
            fallback,
            social_settings=dict(scenario.planner.social_cost.layer),
        )
        planner.keeps_follow_up = sc
        return planner

    return factory


def _stilman_factory(scenario: Scenario, **overrides: Any) -> Planner:
    from snamo.planners.stilman import StilmanPlanner

    cfg = config_for("stilman", scenario, **overrides)
    robot = robot_model(scenario)
    return StilmanPlanner(
        cfg,
        robot,
        scenario.world.bounds,
        scenario.resolution,
        social_settings=dict(scenario.planner.social_cost.layer),
    )


for _v in VARIANTS:
    if _v != "stilman":
        register_planner(_v, _wu_levihn_factory(_v))
register_planner("stilman", _stilman_factory)

__all__ = [
    "Action",
    "Component",
    "Kind",
    "Plan",
    "PlanStats",
    "Planner",
    "PlannerConfig",
    "available_planners",
    "make_planner",
    "parse_planner_spec",
    "register_planner",
]
