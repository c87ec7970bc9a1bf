"""namosim SVG scenarios: the ``<agent>`` elements of ``<namo_config>`` (robots, their goals,
``push_only``), their behaviours mapped to snamo's planners, and the coordination parameters
of several robots (the rules: :mod:`snamo.importers.namosim_svg`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from snamo.importers.namosim_behaviours import (
    BEHAVIOURS,
    NO_PLANNER,
    behaviour_names,
    planner_of,
    sampling_warning,
)
from snamo.importers.svg import Element

if TYPE_CHECKING:
    from snamo.importers.namosim_svg import _Reader

__all__ = ["BEHAVIOURS", "Agent", "read_agents", "read_coordination"]


#: namosim behaviour ``<parameters>`` -> ``coordination:`` key (several robots only).
_COORDINATION = {
    "conflict_horizon": "horizon",
    "resolve_conflicts": "conflicts",
    "resolve_deadlocks": "deadlocks",
    "deadlock_strategy": "evade_by",
}
_TRUE, _FALSE = ("true", "1"), ("false", "0")


@dataclass
class Agent:
    """One ``<agent>`` of ``<namo_config>``, as read (problems recorded by the reader)."""

    el: Element
    ident: str | None
    where: str  # problem path: "namo_config.agent" (one agent) or "namo_config.agent[k]"
    goals: list[tuple[str, Element]] = field(default_factory=list)
    push_only: bool = False
    algorithm: str = "snamo"
    #: ``<parameters>`` attribute -> (raw value, element), coordination ones only.
    params: dict[str, tuple[str, Element]] = field(default_factory=dict)


def _bool_attr(reader: _Reader, el: Element, name: str, where: str) -> bool | None:
    raw = el.attrs.get(name)
    if raw is None:
        return None
    v = raw.strip().lower()
    if v in _TRUE or v in _FALSE:
        return v in _TRUE
    reader.problem(el, f"{name}={raw!r} is not true or false", where)
    return None


def _read_behaviour(reader: _Reader, agent: Agent, name: str) -> None:
    """Set ``agent.algorithm`` (and coordination parameters) from its ``<behavior>``."""
    behaviours = [e for e in agent.el.children if e.tag == "behavior"]
    if len(behaviours) > 1:
        reader.problem(
            behaviours[1],
            f"{name} has {len(behaviours)} <behavior> elements; namosim reads one",
            agent.where,
        )
        return
    if not behaviours:  # namosim requires one; snamo plans with its default planner
        return
    b = behaviours[0]
    kind = b.attrs.get("type")
    if not kind:
        reader.problem(b, f"the <behavior> of {name} has no type", agent.where)
        return
    if kind not in BEHAVIOURS:
        why = NO_PLANNER.get(kind)
        head = (
            f"{name}: behaviour {kind!r} has no snamo planner ({why})"
            if why
            else f"{name}: unknown behaviour type {kind!r}"
        )
        reader.problem(
            b,
            f"{head}. snamo imports namosim behaviours by their planner: "
            f"{behaviour_names()}; give the agent one of these types",
            agent.where,
        )
        return
    agent.algorithm = planner_of(kind, lambda a: _bool_attr(reader, b, a, agent.where))
    warning = sampling_warning(name, kind, agent.algorithm)
    if warning is not None:
        reader.warnings.append(warning)
    for p in (e for e in b.iter() if e.tag == "parameters"):
        for attr in _COORDINATION:
            if attr in p.attrs and attr not in agent.params:
                agent.params[attr] = (p.attrs[attr], p)


def read_agents(reader: _Reader, cfg: Element) -> list[Agent]:
    """The ``<agent>`` children of ``<namo_config>``, in order (robot priority order)."""
    els = [e for e in cfg.children if e.tag == "agent"]
    if not els:
        reader.problem(
            cfg,
            "the <namo_config> has no <agent agent_id=...>: a namosim scenario names each "
            "robot there, with its <goal goal_id=...> children",
            "namo_config",
        )
    seen: dict[str, Element] = {}
    agents = []
    for k, el in enumerate(els):
        where = "namo_config.agent" if len(els) == 1 else f"namo_config.agent[{k}]"
        agent = Agent(el, el.attrs.get("agent_id") or None, where)
        name = f"agent {agent.ident!r}" if agent.ident else "the agent"
        if agent.ident is None:
            reader.problem(el, f"the <agent> (number {k + 1}) has no agent_id", where)
        elif agent.ident in seen:
            reader.problem(
                el,
                f"agent_id {agent.ident!r} is also the id of the agent on line "
                f"{seen[agent.ident].line}; each robot needs its own agent_id (the id of its "
                "shape in the drawing)",
                where,
            )
        else:
            seen[agent.ident] = el
        for g in (e for e in el.children if e.tag == "goal"):
            gid = g.attrs.get("goal_id")
            if not gid:
                reader.problem(g, f"a <goal> of {name} has no goal_id", f"{where}.goal")
            else:
                agent.goals.append((gid, g))
        if not agent.goals:
            reader.problem(
                el,
                f"{name} has no <goal goal_id=...>: snamo needs at least one goal per robot",
                where,
            )
        for p in (e for e in el.iter() if e.tag == "parameters"):
            agent.push_only = _bool_attr(reader, p, "push_only", where) or agent.push_only
        _read_behaviour(reader, agent, name)
        agents.append(agent)
    return agents


def read_coordination(reader: _Reader, agents: list[Agent]) -> dict[str, Any]:
    """``coordination:`` from the agents' parameters (snamo's settings are shared: where
    agents differ, the first one's, the highest priority, is taken, with a warning)."""
    out: dict[str, Any] = {}
    for attr, key in _COORDINATION.items():
        given: list[tuple[str, Any]] = []
        for a in agents:
            if attr not in a.params:
                continue
            raw, el = a.params[attr]
            v: Any = None
            if key == "horizon":
                try:
                    v = int(raw.strip())
                except ValueError:
                    v = None
                if v is None or v < 1:
                    reader.problem(el, f"{attr}={raw!r} is not a positive whole number", a.where)
                    continue
            elif key == "evade_by":
                v = raw.strip().lower()
                if not v:  # namosim's default: no strategy named
                    continue
                if v not in ("social", "distance"):
                    reader.problem(el, f"{attr}={raw!r} is not SOCIAL or DISTANCE", a.where)
                    continue
            else:
                v = _bool_attr(reader, el, attr, a.where)
                if v is None:
                    continue
            given.append((str(a.ident), v))
        if not given:
            continue
        out[key] = given[0][1]
        if len({v for _, v in given}) > 1:
            vals = ", ".join(f"{i}: {v}" for i, v in given)
            reader.warnings.append(
                f"the agents give different {attr} ({vals}); snamo's coordination.{key} is "
                f"shared by all robots: {given[0][1]} (agent {given[0][0]!r}, the first) is used"
            )
    return out
