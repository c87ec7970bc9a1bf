"""Writing a :class:`~snamo.scenario.model.Scenario` as a ``snamo/1`` file.

``scenario_from_dict(scenario_to_dict(s))`` rebuilds ``s``: same polygons in the
same vertex order, same bounds (always written explicitly), yaw and fov back in
degrees (rounded to 1e-10 degree so that 90 stays 90). A plain one-robot scenario is
written with ``robot:``; several robots, or one with its own id or planner settings,
with ``robots:``; ``coordination:`` when it differs from the defaults; ``humans:`` when
there are people, ``people:`` when it differs from the defaults.
"""

from __future__ import annotations

import math
from dataclasses import asdict
from pathlib import Path
from typing import Any

import yaml
from shapely.geometry import Polygon

from snamo.geometry import Pose
from snamo.people.state import HumanSpec
from snamo.scenario.model import (
    CoordinationSettings,
    PeopleSettings,
    PlannerSettings,
    RobotSpec,
    Scenario,
    SensorSpec,
)
from snamo.scenario.schema import FORMAT
from snamo.world.push_model import DEFAULT_KEY, PushModel


class _Flow(list):  # type: ignore[type-arg]
    """A list written in YAML flow style (``[x, y]``)."""


class _Dumper(yaml.SafeDumper):
    """SafeDumper that indents block sequences under their key."""

    def increase_indent(self, flow: bool = False, indentless: bool = False) -> None:
        super().increase_indent(flow, False)


def _represent_str(d: yaml.SafeDumper, v: str) -> yaml.Node:
    style = None
    if "\n" in v:
        style = "|"
    elif len(v) > 80 and v == v.strip() and "  " not in v:
        style = ">"
    return d.represent_scalar("tag:yaml.org,2002:str", v, style=style)


_Dumper.add_representer(
    _Flow, lambda d, v: d.represent_sequence("tag:yaml.org,2002:seq", v, flow_style=True)
)
_Dumper.add_representer(str, _represent_str)


def _deg(rad: float) -> float:
    return round(math.degrees(rad), 10) + 0.0  # + 0.0 turns -0.0 into 0.0


def _points(p: Polygon) -> _Flow:
    coords = list(p.exterior.coords)[:-1]  # shapely closes the ring
    return _Flow(_Flow([float(x), float(y)]) for x, y in coords)


def _pose(p: Pose) -> _Flow:
    return _Flow([float(p.x), float(p.y), _deg(p.yaw)])


def _sensor(s: SensorSpec) -> dict[str, float]:
    return {"min_range": s.min_range, "max_range": s.max_range, "fov_deg": _deg(s.fov)}


def _planner(p: PlannerSettings) -> dict[str, Any]:
    out: dict[str, Any] = {"algorithm": p.algorithm}
    if p.push_step is not None:
        out["push_step"] = p.push_step
    out["push_cost"] = p.push_cost
    out["time_budget_s"] = p.time_budget_s
    if p.expansion_budget is not None:
        out["expansion_budget"] = p.expansion_budget
    if p.max_moves != 1:
        out["max_moves"] = p.max_moves
    if p.robust:
        out["robust"] = True
    if p.robust_k != 2.0:
        out["robust_k"] = p.robust_k
    sc = p.social_cost
    if sc.weight or sc.auto_taboo is not None or sc.layer:
        social: dict[str, Any] = {"weight": sc.weight}
        if sc.auto_taboo is not None:
            social["auto_taboo"] = sc.auto_taboo
        for key, v in sc.layer:
            social[key] = [list(p) for p in v] if key == "table" else v
        out["social_cost"] = social
    return out


def _robot(r: RobotSpec) -> dict[str, Any]:
    return {
        "radius": r.radius,
        "start": _pose(r.start),
        "goals": [_pose(g) for g in r.goals],
        "movable_classes": _Flow(sorted(r.movable_classes)),
        "push_only_classes": _Flow(sorted(r.push_only_classes)),
        "sensors": {"geometric": _sensor(r.geometric), "semantic": _sensor(r.semantic)},
        "knows": r.knows,
        **({"ask_to_pass": True} if r.ask_to_pass else {}),
    }


def _human(h: HumanSpec) -> dict[str, Any]:
    out: dict[str, Any] = {
        "id": h.id,
        "radius": h.radius,
        "start": _Flow(float(c) for c in h.start),
        "route": [_Flow(float(c) for c in p) for p in h.route],
        "speed": h.speed,
    }
    if h.waits:
        out["waits"] = _Flow(float(w) for w in h.waits)
    out["yields"] = h.yields
    out["yield_delay_s"] = h.yield_delay_s
    return out


def needs_robots_list(s: Scenario) -> bool:
    """Whether ``s`` is written with ``robots:``: several robots, or one whose id or
    planner settings are not the defaults of a ``robot:`` file."""
    r = s.robots[0]
    return s.multi_robot or r.id != RobotSpec.id or r.planner is not None


def scenario_to_dict(s: Scenario) -> dict[str, Any]:
    """The ``snamo/1`` dict of a scenario (every key explicit, bounds included)."""
    w = s.world
    out: dict[str, Any] = {
        "format": FORMAT,
        "name": s.name,
        "description": s.description,
        "resolution": s.resolution,
        "world": {
            "bounds": _Flow(float(b) for b in w.bounds),
            "walls": [{"id": x.id, "polygon": _points(x.polygon)} for x in w.walls],
            "obstacles": [
                {"id": o.id, "class": o.cls, "polygon": _points(o.polygon), "movable": o.movable}
                for o in w.obstacles.values()
            ],
            "taboo_zones": [{"id": t.id, "polygon": _points(t.polygon)} for t in w.taboo_zones],
        },
    }
    if needs_robots_list(s):
        entries = []
        for r in s.robots:
            entry = {"id": r.id, **_robot(r)}
            if r.planner is not None:
                entry["planner"] = _planner(r.planner)
            entries.append(entry)
        out["robots"] = entries
    else:
        out["robot"] = _robot(s.robot)
    out["planner"] = _planner(s.planner)
    if s.coordination != CoordinationSettings():
        out["coordination"] = asdict(s.coordination)
    if s.humans:
        out["humans"] = [_human(h) for h in s.humans]
    if s.people != PeopleSettings():
        out["people"] = asdict(s.people)
    if s.push_model is not None:
        out["push_model"] = _push_model(s.push_model)
    return out


def _push_model(m: PushModel) -> dict[str, Any]:
    """``push_model:`` as the file gave it (its entries and keys), else every class's
    complete model (a model built in code)."""
    if m.given:
        return {name: dict(keys) for name, keys in m.given}
    out: dict[str, Any] = {name: p.as_dict() for name, p in m.classes}
    if m.default is not None:
        out[DEFAULT_KEY] = m.default.as_dict()
    return out


def scenario_to_yaml(s: Scenario) -> str:
    """The scenario as ``snamo/1`` YAML text (flow style for points and poses)."""
    return yaml.dump(
        scenario_to_dict(s),
        Dumper=_Dumper,
        sort_keys=False,
        allow_unicode=True,
        width=100,
        default_flow_style=False,
    )


def save_scenario(s: Scenario, path: Path) -> None:
    """Write ``s`` to ``path`` as a ``snamo/1`` YAML file."""
    Path(path).write_text(scenario_to_yaml(s), encoding="utf-8")
