"""Import namosim's YAML scenario form (a ROS map, an SVG of the movables, goals and
robots, and agents with behaviours) as ``snamo/1``.

The form, as namosim's ``World.load_from_yaml`` reads it (its ``NamoConfigYamlModel``;
e.g. ``tests/scenarios/citi_ing/namo.yaml``)::

    map_yaml: citi_ing.yaml          # a ROS map_server map: the static walls
    svg_file: citi_ing.svg           # optional: movables, goals and robots
    agents:
      - id: robot_0
        initial_pose: [6.6, 9.5, 0]  # metres, metres, degrees (optional)
        radius: 0.2
        behavior:
          type: stilman_2005_behavior
          parameters: {push_only: true}

* ``map_yaml`` (relative to the file) gives the walls (its occupied cells, as
  ``world.map``), the bounds (the map's extent) and the resolution (the map's).
* In ``svg_file``, the shapes of the layer ``movables_layer`` are movable obstacles
  (class ``movable``, white-listed), those of ``goals_layer`` goals of the robot their
  ``agent_id`` names (in document order, the centroid, yaw 0), those of ``robots_layer``
  robot shapes (the start of the robot their ``agent_id`` names, where it has no
  ``initial_pose``: the centroid, yaw 0). SVG units are map cells, y down from the top of
  the map: ``x = x_svg * resolution``, ``y = y_max - y_svg * resolution`` (namosim's
  conversion; transforms applied). Other layers (the map image) are not read.
* ``agents`` in order are the robots in priority order (one gives ``robot:``);
  ``radius`` the robot radius; ``push_only`` (in ``behavior.parameters``, or on the agent
  in namosim's older form) makes ``movable`` push-only. ``behavior`` (``{type: ..}``, or
  the type alone) maps to a snamo planner by the one mapping of both namosim importers
  (:mod:`snamo.importers.namosim_behaviours`): ``stilman_2005_behavior`` -> ``stilman``,
  ``navigation_only_behavior`` -> ``navigation``, ``wu_levihn_2014_behavior`` ->
  ``snamo`` (``namo`` when neither social switch is on), the sampling ones to the grid
  planner of the same rules with a warning. A planner a scenario file cannot name in
  this snamo (:func:`format_planners`) is refused naming the behaviour, as are
  behaviours with no snamo planner (``teleop_behavior``) and unknown ones.
* The world is fully known (``knows: everything``: namosim's robots have an
  omniscient sensor), sensors are the defaults, there are no taboo zones.
  ``collision_margin``, ``random_seed`` and ``generate_report`` have no snamo
  counterpart and are ignored (with a warning for the margin).
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any, get_args

import shapely
from shapely.geometry import Polygon

from snamo.errors import Problem, ScenarioError
from snamo.importers._common import Converted, PathMap, fmt
from snamo.importers.namosim_behaviours import (
    BEHAVIOURS,
    NO_PLANNER,
    behaviour_names,
    planner_of,
    sampling_warning,
)
from snamo.importers.svg import SHAPES, Element, SvgError, parse_xml, world_subpaths
from snamo.scenario.limits import read_limited, read_text_limited
from snamo.scenario.yamlpos import LineMap, load_yaml

__all__ = ["BEHAVIOURS", "convert", "format_planners", "looks_like_namosim_yaml"]

_KEYS = ("map_yaml", "svg_file", "agents", "collision_margin", "collision_margin_cm",
         "random_seed", "generate_report")  # fmt: skip
_AGENT_KEYS = ("id", "initial_pose", "radius", "behavior", "push_only", "grab_start_distance",
               "grab_end_distance")  # fmt: skip
_LAYERS = ("movables_layer", "goals_layer", "robots_layer")


def format_planners() -> tuple[str, ...]:
    """The planners a ``snamo/1`` file can name (``planner.algorithm``), as the format's
    schema accepts them: the planner registry's names that scenario files take."""
    from snamo.scenario.schema import PlannerModel

    return tuple(get_args(PlannerModel.model_fields["algorithm"].annotation))


def looks_like_namosim_yaml(path: Path, text: str) -> bool:
    """Detector: a YAML file with a top-level ``map_yaml`` key and no ``format`` key."""
    if path.suffix.lower() not in (".yaml", ".yml"):
        return False
    return bool(re.search(r"^map_yaml\s*:", text, re.M)) and not re.search(
        r"^format\s*:", text, re.M
    )


def _num(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


class _Reader:
    def __init__(self, source: str, lines: LineMap) -> None:
        self.source = source
        self.lines = lines
        self.problems: list[Problem] = []
        self.warnings: list[str] = []

    def bad(self, path: str, msg: str) -> None:
        self.problems.append(Problem(path, msg, self.lines.find(path)))


def _behaviour(r: _Reader, agent: dict[str, Any], where: str, name: str) -> tuple[str, bool]:
    """(snamo planner, push_only) of an agent; problems recorded."""
    raw = agent.get("behavior")
    push_only = agent.get("push_only", False)
    params: Any = {}
    kind: Any = raw
    if isinstance(raw, dict):
        kind, params = raw.get("type"), raw.get("parameters") or {}
        if not isinstance(params, dict):
            r.bad(f"{where}.behavior.parameters", f"{name}: expected a mapping, got {params!r}")
            params = {}
        push_only = params.get("push_only", push_only)
    if not isinstance(push_only, bool):
        r.bad(f"{where}.behavior", f"{name}: push_only must be true or false, got {push_only!r}")
        push_only = False
    known = behaviour_names()
    if raw is None:
        r.bad(where, f"{name} has no behavior: namosim requires one ({known})")
        return "snamo", push_only
    if not isinstance(kind, str) or not kind:
        r.bad(f"{where}.behavior", f"{name}: the behavior has no type ({known})")
        return "snamo", push_only
    if kind in NO_PLANNER:
        r.bad(
            f"{where}.behavior.type",
            f"{name}: namosim's behaviour {kind!r} has no snamo planner ({NO_PLANNER[kind]}); "
            f"snamo maps {known}",
        )
        return "snamo", push_only
    if kind not in BEHAVIOURS:
        r.bad(f"{where}.behavior.type", f"{name}: unknown behaviour {kind!r}; snamo maps {known}")
        return "snamo", push_only
    planner = planner_of(kind, lambda s: params.get(s) is True)
    warning = sampling_warning(name, kind, planner)
    if warning is not None:
        r.warnings.append(warning)
    if planner not in format_planners():
        r.bad(
            f"{where}.behavior.type",
            f"{name}: namosim's behaviour {kind!r} maps to snamo's planner {planner!r}, which "
            f"this snamo does not have (the planners a scenario can name: "
            f"{', '.join(format_planners())}); give the agent another behaviour "
            "(wu_levihn_2014_behavior: snamo's NAMO planner; navigation_only_behavior)",
        )
    return planner, push_only


def _svg_shapes(
    r: _Reader, svg: Path, ymax: float, scale: float
) -> dict[str, list[tuple[Element, Polygon]]]:
    """The shapes of each of :data:`_LAYERS`, in world metres (document order)."""
    where = "svg_file"
    try:
        root = parse_xml(read_limited(svg, str(svg)), str(svg))
    except ScenarioError as e:
        r.bad(where, f"in {svg}: " + "; ".join(str(p) for p in e.problems))
        return {}
    to_world = (scale, 0.0, 0.0, -scale, 0.0, ymax)
    out: dict[str, list[tuple[Element, Polygon]]] = {k: [] for k in _LAYERS}
    layers = {e.attrs.get("id"): e for e in root.iter() if e.attrs.get("id") in _LAYERS}
    for name, layer in layers.items():
        for el in (e for e in layer.iter() if e.tag in SHAPES):
            try:
                subs = world_subpaths(el, to_world)
            except SvgError as e:
                r.bad(where, f"{svg}, {el.label()} (line {el.line}): {e}")
                continue
            pts = [p for s in subs for p in s.points]
            hull = shapely.convex_hull(shapely.MultiPoint(pts)) if len(pts) >= 3 else None
            if not isinstance(hull, Polygon) or hull.area <= 0.0:
                r.bad(where, f"{svg}, {el.label()} (line {el.line}): the shape has no area")
                continue
            ring = Polygon(pts) if len(subs) == 1 and Polygon(pts).is_valid else hull
            out[str(name)].append((el, ring))
    return out


def _ring(p: Polygon) -> list[list[float]]:
    return [[round(float(x), 9) + 0.0, round(float(y), 9) + 0.0] for x, y in p.exterior.coords[:-1]]


def convert(path: Path) -> Converted:
    """Read a namosim YAML scenario into an (unvalidated) ``snamo/1`` dict.

    Raises :class:`ScenarioError` listing every problem it can see, with lines."""
    from snamo.scenario.rosmap import read_map

    p = Path(path)
    source = str(p)
    data, lines, problems = load_yaml(read_text_limited(p), source)
    r = _Reader(source, lines)
    r.problems += problems
    if not isinstance(data, dict):
        raise ScenarioError(source, [Problem("", "expected a namosim scenario (a mapping)")])
    for k in data:
        if k not in _KEYS:
            r.warnings.append(f"{source}: key {k!r} is not one namosim reads; ignored")
    for k in ("collision_margin", "collision_margin_cm"):
        if k in data:
            r.warnings.append(f"{k} has no snamo counterpart (contacts use 1 mm); ignored")
    ref = data.get("map_yaml")
    if not isinstance(ref, str) or not ref:
        r.bad("map_yaml", f"expected the ROS map YAML file name, got {ref!r}")
        raise ScenarioError(source, r.problems)
    map_path = (p.parent / ref).resolve()
    try:
        m = read_map(map_path)
    except ScenarioError as e:
        r.bad("map_yaml", f"in the map file {e.source}: " + "; ".join(str(q) for q in e.problems))
        raise ScenarioError(source, r.problems) from None
    x0, y0, x1, y1 = m.bounds
    paths = PathMap()
    paths.add("world.walls", "map_yaml", lines.find("map_yaml"))
    paths.add("world.bounds", "map_yaml", lines.find("map_yaml"))

    shapes: dict[str, list[tuple[Element, Polygon]]] = {k: [] for k in _LAYERS}
    svg_ref = data.get("svg_file")
    if svg_ref is not None:
        if not isinstance(svg_ref, str) or not svg_ref:
            r.bad("svg_file", f"expected the SVG file name, got {svg_ref!r}")
        elif not (p.parent / svg_ref).is_file():
            r.bad("svg_file", f"no such file: {p.parent / svg_ref}")
        else:
            shapes = {**shapes, **_svg_shapes(r, p.parent / svg_ref, y1, m.resolution)}

    obstacles = []
    for el, poly in shapes["movables_layer"]:
        paths.add(f"world.obstacles[{len(obstacles)}]", f"svg_file: {el.label()}", None)
        ident = el.attrs.get("id") or f"movable@line{el.line}"
        obstacles.append({"id": ident, "class": "movable", "polygon": _ring(poly), "movable": True})

    agents = data.get("agents")
    if not isinstance(agents, list) or not agents:
        r.bad("agents", "expected a list of agents (id, radius, behavior): snamo needs a robot")
        raise ScenarioError(source, r.problems)
    multi = len(agents) > 1
    robots: list[dict[str, Any]] = []
    seen: set[str] = set()
    for i, a in enumerate(agents):
        where = f"agents[{i}]"
        if not isinstance(a, dict):
            r.bad(where, f"expected an agent (id, radius, behavior), got {a!r}")
            continue
        ident = a.get("id")
        name = f"agent {ident!r}"
        if not isinstance(ident, str) or not ident:
            r.bad(f"{where}.id", f"the agent has no id (got {ident!r})")
            continue
        if ident in seen:
            r.bad(f"{where}.id", f"{name} is listed twice; each robot needs its own id")
            continue
        seen.add(ident)
        for k in a:
            if k not in _AGENT_KEYS:
                r.warnings.append(f"{name}: key {k!r} is not one namosim reads; ignored")
        radius = a.get("radius")
        if not (_num(radius) and radius > 0):
            r.bad(f"{where}.radius", f"{name}: radius must be a positive number of metres, "
                  f"got {radius!r}")  # fmt: skip
            radius = 0.2
        planner, push_only = _behaviour(r, a, where, name)
        pose = a.get("initial_pose")
        own = [(e, q) for e, q in shapes["robots_layer"] if e.attrs.get("agent_id") == ident]
        pre = f"robots[{i}]" if multi else "robot"
        if pose is not None:
            if not (isinstance(pose, list) and len(pose) == 3 and all(map(_num, pose))):
                r.bad(f"{where}.initial_pose", f"{name}: expected [x, y, angle_deg], got {pose!r}")
                continue
            start = [float(pose[0]), float(pose[1]), float(pose[2])]
            paths.add(f"{pre}.start", f"{where}.initial_pose",
                      lines.find(f"{where}.initial_pose"))  # fmt: skip
        elif own:
            c = own[0][1].centroid
            start = [round(float(c.x), 9) + 0.0, round(float(c.y), 9) + 0.0, 0.0]
        else:
            r.bad(where, f"{name} has no initial_pose and no shape with agent_id={ident!r} in "
                  "the SVG's robots_layer: snamo needs its start")  # fmt: skip
            continue
        goals = []
        for el, poly in shapes["goals_layer"]:
            if el.attrs.get("agent_id") == ident:
                c = poly.centroid
                goals.append([round(float(c.x), 9) + 0.0, round(float(c.y), 9) + 0.0, 0.0])
        paths.add(f"{pre}.goals", f"{where} (goals_layer paths with agent_id={ident})",
                  lines.find(where))  # fmt: skip
        paths.add(pre, where, lines.find(where))
        robot: dict[str, Any] = {"id": ident} if multi else {}
        robot.update(
            {
                "start": start,
                "goals": goals,
                "radius": float(radius),
                "movable_classes": ["movable"],
                "push_only_classes": ["movable"] if push_only else [],
                "knows": "everything",
            }
        )
        if multi:
            robot["planner"] = {"algorithm": planner}
        robots.append(robot)
    if r.problems:
        raise ScenarioError(source, r.problems)
    algorithm = robots[0].get("planner", {}).get("algorithm") if multi else planner
    description = (
        f"Imported from the namosim YAML scenario {p.name} (map {ref}"
        + (f", drawing {svg_ref}" if svg_ref else "")
        + f", {len(obstacles)} movable obstacle{'s' if len(obstacles) != 1 else ''}, "
        f"{len(robots)} robot{'s' if multi else ''}). Fully known world; every obstacle is of "
        f"the white-listed class 'movable'; no taboo zones. Resolution {fmt(m.resolution)} m."
    )
    out: dict[str, Any] = {
        "format": "snamo/1",
        "name": p.stem if p.stem != "namo" else p.parent.name or p.stem,
        "description": description,
        "resolution": m.resolution,
        "world": {
            "bounds": [x0, y0, x1, y1],
            "map": str(map_path),
            "obstacles": obstacles,
            "taboo_zones": [],
        },
        "planner": {"algorithm": algorithm},
    }
    if multi:
        out["robots"] = robots
    else:
        out["robot"] = robots[0]
    return Converted(out, source, paths, r.warnings, p.parent)
