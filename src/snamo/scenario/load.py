"""Loading ``snamo/1`` scenario files into :class:`~snamo.scenario.model.Scenario`.

Validation happens in three passes, and every problem of a file is reported
at once in one :class:`~snamo.errors.ScenarioError`:

1. YAML syntax (:mod:`snamo.scenario.yamlpos`, which also maps field paths to lines);
2. structure, types and value ranges (pydantic, :mod:`snamo.scenario.schema`; its
   errors worded by :mod:`snamo.scenario.messages`);
3. geometry across entries (:mod:`snamo.scenario.checks`), on the entries that passed 2.

Every pass honours the limits of :mod:`snamo.scenario.limits` (file size, special
files, YAML nesting and alias expansion, number ranges, the grid-cell budget), so
that hostile files are refused quickly with a message naming the field. A
``world.map`` (a ROS map) is read by :mod:`snamo.scenario.rosmap` before pass 2.

This module reads ``snamo/1`` only. Other formats (namosim SVG, the 2019 simulator)
are converted to ``snamo/1`` dicts by :mod:`snamo.importers`, above this package,
whose :func:`snamo.importers.load_scenario` (``snamo.load_scenario``) reads any
supported file and ends in :func:`scenario_from_dict`.
"""

from __future__ import annotations

import math
from importlib.abc import Traversable
from importlib.resources import files
from pathlib import Path
from typing import Any

from pydantic import ValidationError
from shapely.geometry import Polygon

from snamo.errors import Problem, ScenarioError
from snamo.geometry import Pose, wrap_angle
from snamo.people.state import HumanSpec
from snamo.scenario.checks import Entity, HumanPart, Parts, RobotPart, check_geometry
from snamo.scenario.limits import read_text_limited
from snamo.scenario.messages import describe, loc_path, translate
from snamo.scenario.model import (
    CoordinationSettings,
    PeopleSettings,
    PlannerSettings,
    RobotSpec,
    Scenario,
    SensorSpec,
    SocialCostSettings,
)
from snamo.scenario.rosmap import expand_map
from snamo.scenario.schema import (
    FORMAT,
    CoordinationModel,
    PlannerModel,
    RobotModel,
    ScenarioFile,
    SensorModel,
    SocialCostModel,
)
from snamo.scenario.yamlpos import LineMap, load_yaml, parent_path
from snamo.world.push_model import BUILTIN, DEFAULT_KEY, PushModel
from snamo.world.world import Obstacle, TabooZone, Wall, World

__all__ = [
    "default_scenario_path",
    "expand_map",
    "load_snamo_file",
    "scenario_from_dict",
    "scenario_from_yaml",
]


def default_scenario_path() -> Traversable:
    """The embedded default scenario, the paper's two-room experiment."""
    return files("snamo") / "data" / "two_rooms.yaml"


# --------------------------------------------------------------------------- loading


def load_snamo_file(path: str | Path | None = None, text: str | None = None) -> Scenario:
    """Load and validate a ``snamo/1`` file; None loads the embedded default.

    ``text``: the file's contents when the caller has read them already. Any file is
    read as ``snamo/1`` YAML (see :func:`snamo.importers.load_scenario` for the other
    formats). Raises :class:`ScenarioError`.
    """
    if path is None:
        res = default_scenario_path()
        src = res if isinstance(res, Path) else Path(str(res))
        return scenario_from_yaml(res.read_text(encoding="utf-8"), src)
    p = Path(path).expanduser()
    return scenario_from_yaml(read_text_limited(p) if text is None else text, p)


def scenario_from_yaml(text: str, path: Path, base_dir: Path | None = None) -> Scenario:
    """Validate the ``snamo/1`` YAML ``text`` of the file ``path`` (a relative
    ``world.map`` resolves against ``base_dir``, default the file's folder)."""
    data, lines, yaml_problems = load_yaml(text, str(path))
    base = base_dir if base_dir is not None else path.parent
    return _validate(data, str(path), lines, yaml_problems, base)


def scenario_from_dict(
    data: Any,
    source: str = "<dict>",
    lines: LineMap | None = None,
    base_dir: Path | None = None,
) -> Scenario:
    """Validate a ``snamo/1`` dict (as read from YAML) and build the :class:`Scenario`.

    ``source`` names the input in messages; unless it is a ``<placeholder>`` it is also
    the scenario's ``source`` path. ``lines`` maps field paths to lines for messages.
    ``base_dir`` is where a relative ``world.map`` resolves (default: the current
    directory). Tuples and numpy values are accepted in place of lists and numbers.
    """
    return _validate(data, source, lines if lines is not None else LineMap(), [], base_dir)


def _validate(
    data: Any, source: str, lines: LineMap, extra: list[Problem], base_dir: Path | None = None
) -> Scenario:
    problems = list(extra)
    data = _normalise(data)
    data, lines, map_problems = expand_map(data, base_dir, lines)
    problems.extend(map_problems)
    if not isinstance(data, dict):
        what = "the file is empty" if data is None else f"got {describe(data)}"
        problems.append(Problem("", f"expected a '{FORMAT}' mapping at the top level, {what}"))
        raise ScenarioError(source, _with_lines(problems, lines))

    model: ScenarioFile | None = None
    try:
        model = ScenarioFile.model_validate(data)
        bad: list[tuple[Any, ...]] = []
    except ValidationError as e:
        errs = e.errors(include_url=False)
        bad = [tuple(err["loc"]) for err in errs]
        problems.extend(translate(err, lines.quoted) for err in errs)

    problems.extend(_robot_keys(data))
    problems.extend(_push_model_classes(data))
    parts = _collect_parts(data, bad)
    result = check_geometry(parts)
    problems.extend(result.problems)
    if problems or model is None or result.bounds is None:
        if not problems:  # cannot happen with a valid model; be explicit rather than crash
            problems.append(Problem("world.bounds", "cannot compute the world bounds"))
        raise ScenarioError(source, _with_lines(problems, lines))
    src = None if source.startswith("<") and source.endswith(">") else Path(source)
    return _build(model, result.bounds, src)


def _robot_keys(data: dict[str, Any]) -> list[Problem]:
    """Exactly one of ``robot:`` and ``robots:``."""
    if "robot" in data and "robots" in data:
        return [
            Problem(
                "robots",
                "give either 'robot:' (one robot) or 'robots:' (a list of robots), not both",
            )
        ]
    if "robot" not in data and "robots" not in data:
        return [Problem("robot", "missing required key 'robot' (or 'robots', a list of robots)")]
    return []


def _push_model_classes(data: dict[str, Any]) -> list[Problem]:
    """Every class ``push_model:`` names must be one the file can mean: a class of its
    obstacles, of a robot's white-lists, a built-in one (bin, box, chair) or
    ``default``; anything else is most likely a typo, which would silently leave the
    class it meant on the default model."""
    pm = data.get("push_model")
    if not isinstance(pm, dict):
        return []
    known = set(BUILTIN) | {DEFAULT_KEY}
    world = data.get("world")
    obstacles = world.get("obstacles") if isinstance(world, dict) else None
    for o in obstacles if isinstance(obstacles, list) else []:
        if isinstance(o, dict) and isinstance(o.get("class"), str):
            known.add(o["class"])
    robots = data.get("robots") if isinstance(data.get("robots"), list) else [data.get("robot")]
    for r in robots:
        if isinstance(r, dict):
            for key in ("movable_classes", "push_only_classes"):
                classes = r.get(key)
                if isinstance(classes, list):
                    known.update(c for c in classes if isinstance(c, str))
    out = []
    for name in pm:
        if isinstance(name, str) and name not in known:
            listed = ", ".join(sorted(known - {DEFAULT_KEY}))
            out.append(
                Problem(
                    f"push_model.{name}",
                    f"unknown obstacle class {name!r}: the push model is per class, and no "
                    f"obstacle or white-list of this file has that class (classes: {listed}; "
                    f"'{DEFAULT_KEY}' applies to every class not listed)",
                )
            )
    return out


def _with_lines(problems: list[Problem], lines: LineMap) -> list[Problem]:
    out = []
    for p in problems:
        line = p.line
        if line is None:
            q = p.path  # the path itself, else its closest ancestor (for a missing key) ...
            while q and q not in lines:
                q = parent_path(q)
            line = lines[q] if q else None  # ... but not the root: no useful line
        out.append(Problem(p.path, p.message, line))
    order = {id(p): i for i, p in enumerate(out)}
    return sorted(out, key=lambda p: (p.line if p.line is not None else 0, order[id(p)]))


def _normalise(v: Any) -> Any:
    """Tuples -> lists, numpy scalars/arrays -> Python values, recursively."""
    if isinstance(v, dict):
        return {k: _normalise(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_normalise(x) for x in v]
    if isinstance(v, str | bytes | bool | int | float) or v is None:
        return v
    tolist = getattr(v, "tolist", None)
    if callable(tolist):
        return _normalise(tolist())
    return v


# --------------------------------------------------------------------------- parts & build


_MISSING = object()
_SENSOR_DEFAULTS = SensorModel()
_COORD_DEFAULTS = CoordinationModel()


def _valid_at(data: Any, below: set[tuple[Any, ...]]) -> Any:
    """``ok(loc)``: the value at ``loc`` is given and has no structural error at or below it."""

    def ok(sub: tuple[Any, ...]) -> bool:
        return sub not in below and _get(data, sub) is not _MISSING

    return ok


def _get(data: Any, loc: tuple[Any, ...]) -> Any:
    cur = data
    for k in loc:
        if isinstance(k, int):
            if not isinstance(cur, list) or k >= len(cur):
                return _MISSING
        elif not isinstance(cur, dict) or k not in cur:
            return _MISSING
        cur = cur[k]
    return cur


def _collect_parts(data: dict[str, Any], bad: list[tuple[Any, ...]]) -> Parts:
    """The pieces of ``data`` with no structural error at or below them."""
    below = {b[:k] for b in bad for k in range(len(b) + 1)}  # locations with an error below

    def ok(loc: tuple[Any, ...]) -> bool:
        return loc not in below and _get(data, loc) is not _MISSING

    parts = Parts()
    if ok(("resolution",)):
        parts.resolution = float(data["resolution"])
    if _get(data, ("world", "bounds")) not in (_MISSING, None):
        parts.bounds_given = True
        if ok(("world", "bounds")):
            b = data["world"]["bounds"]
            parts.bounds = (float(b[0]), float(b[1]), float(b[2]), float(b[3]))

    layers = (("walls", "wall", parts.walls), ("obstacles", "obstacle", parts.obstacles))
    for key, kind, out in (*layers, ("taboo_zones", "taboo zone", parts.taboo_zones)):
        items = _get(data, ("world", key))
        if not isinstance(items, list):
            if key == "walls" and items not in (_MISSING, None):
                parts.walls_complete = False
            continue
        for i, raw in enumerate(items):
            path = f"world.{key}[{i}]"
            if isinstance(raw, dict) and isinstance(raw.get("id"), str) and raw["id"]:
                parts.ids.append((f"{path}.id", raw["id"]))
            if ok(("world", key, i)):
                pts = tuple((float(x), float(y)) for x, y in raw["polygon"])
                out.append(Entity(kind, path, raw["id"], pts))
            elif key == "walls":
                parts.walls_complete = False

    robots = _get(data, ("robots",))
    if "robot" in data:
        _collect_robot(data, below, ("robot",), "the robot", parts)
        parts.implicit_robot_id = True
    elif isinstance(robots, list) and ("robots",) not in bad:  # e.g. too many robots
        for i, raw in enumerate(robots):
            ident = raw.get("id") if isinstance(raw, dict) else None
            named = isinstance(ident, str) and ident != ""
            if named:
                parts.robot_ids.append((f"robots[{i}].id", ident))
            label = f"robot {ident!r}" if named and len(ident) <= 40 else f"robot {i}"
            _collect_robot(data, below, ("robots", i), label, parts)

    humans = _get(data, ("humans",))
    if isinstance(humans, list) and ("humans",) not in bad:
        for i, raw in enumerate(humans):
            ident = raw.get("id") if isinstance(raw, dict) else None
            named = isinstance(ident, str) and ident != ""
            if named:
                parts.human_ids.append((f"humans[{i}].id", ident))
            label = f"person {ident!r}" if named and len(ident) <= 40 else f"person {i}"
            _collect_human(data, below, ("humans", i), label, parts)

    coord = _get(data, ("coordination",))
    if isinstance(coord, dict):
        w = []
        for key in ("wait_min", "wait_max"):
            loc = ("coordination", key)
            if loc in below:
                break
            w.append(int(coord.get(key, getattr(_COORD_DEFAULTS, key))))
        else:
            parts.wait_range = (w[0], w[1])
    return parts


def _collect_robot(
    data: dict[str, Any],
    below: set[tuple[Any, ...]],
    loc: tuple[Any, ...],
    label: str,
    parts: Parts,
) -> None:
    """The valid pieces of the robot entry at ``loc`` (``robot`` or ``robots[i]``); ``below``:
    the locations with a structural error at or below them."""

    ok = _valid_at(data, below)
    prefix = loc_path(loc)
    robot = RobotPart(prefix, label)
    if ok((*loc, "radius")):
        robot.radius = float(_get(data, (*loc, "radius")))
    if ok((*loc, "start")):
        robot.start = tuple(float(c) for c in _get(data, (*loc, "start")))  # type: ignore[assignment]
    for name in ("geometric", "semantic"):
        sloc = (*loc, "sensors", name)
        lo_loc, hi_loc = (*sloc, "min_range"), (*sloc, "max_range")
        if lo_loc not in below and hi_loc not in below:
            sensor = _get(data, sloc)
            if isinstance(sensor, dict):
                lo = float(sensor.get("min_range", _SENSOR_DEFAULTS.min_range))
                hi = float(sensor.get("max_range", _SENSOR_DEFAULTS.max_range))
                parts.sensor_ranges.append((loc_path(sloc), lo, hi))
    goals = _get(data, (*loc, "goals"))
    if isinstance(goals, list):
        for j in range(len(goals)):
            if ok((*loc, "goals", j)):
                g = tuple(float(c) for c in goals[j])
                robot.goals.append((f"{prefix}.goals[{j}]", g))  # type: ignore[arg-type]
    parts.robots.append(robot)


def _collect_human(
    data: dict[str, Any],
    below: set[tuple[Any, ...]],
    loc: tuple[Any, ...],
    label: str,
    parts: Parts,
) -> None:
    """The valid pieces of the person entry at ``loc`` (``humans[i]``)."""

    ok = _valid_at(data, below)
    prefix = loc_path(loc)
    h = HumanPart(prefix, label)
    if ok((*loc, "radius")):
        h.radius = float(_get(data, (*loc, "radius")))
    if ok((*loc, "start")):
        x, y = _get(data, (*loc, "start"))
        h.start = (float(x), float(y))
    route = _get(data, (*loc, "route"))
    if isinstance(route, list):
        for j in range(len(route)):
            if ok((*loc, "route", j)):
                x, y = route[j]
                h.route.append((f"{prefix}.route[{j}]", (float(x), float(y))))
    parts.humans.append(h)


def _pose(v: list[float]) -> Pose:
    return Pose(float(v[0]), float(v[1]), wrap_angle(math.radians(v[2])))


def _sensor(s: SensorModel) -> SensorSpec:
    return SensorSpec(s.min_range, s.max_range, math.radians(s.fov_deg))


def _build(
    m: ScenarioFile, bounds: tuple[float, float, float, float], src: Path | None
) -> Scenario:
    def poly(points: list[list[float]]) -> Polygon:
        return Polygon([(float(x), float(y)) for x, y in points])

    world = World(
        bounds=bounds,
        walls=tuple(Wall(w.id, poly(w.polygon)) for w in m.world.walls),
        obstacles={
            o.id: Obstacle(o.id, o.cls, poly(o.polygon), o.movable) for o in m.world.obstacles
        },
        taboo_zones=tuple(TabooZone(t.id, poly(t.polygon)) for t in m.world.taboo_zones),
    )
    if m.robots is not None:
        robots = tuple(
            _robot(r, r.id, _planner(r.planner) if r.planner is not None else None)
            for r in m.robots
        )
    else:
        assert m.robot is not None  # the loader refuses a file with neither
        robots = (_robot(m.robot, "robot_0", None),)
    coordination = CoordinationSettings(**m.coordination.model_dump())
    humans = tuple(
        HumanSpec(
            h.id,
            h.radius,
            (h.start[0], h.start[1]),
            tuple((p[0], p[1]) for p in h.route),
            h.speed,
            tuple(h.waits),
            h.yields,
            h.yield_delay_s,
        )
        for h in m.humans
    )
    return Scenario(
        name=m.name,
        resolution=m.resolution,
        world=world,
        robots=robots,
        planner=_planner(m.planner),
        description=m.description,
        source=src,
        coordination=coordination,
        humans=humans,
        people=PeopleSettings(**m.people.model_dump()),
        push_model=_push_model(m),
    )


def _push_model(m: ScenarioFile) -> PushModel | None:
    if m.push_model is None:
        return None
    entries = {
        name: {k: v for k, v in e.model_dump().items() if v is not None}
        for name, e in m.push_model.items()
    }
    return PushModel.from_entries(entries)


def _robot(r: RobotModel, ident: str, planner: PlannerSettings | None) -> RobotSpec:
    return RobotSpec(
        radius=r.radius,
        start=_pose(r.start),
        goals=tuple(_pose(g) for g in r.goals),
        movable_classes=frozenset(r.movable_classes),
        push_only_classes=frozenset(r.push_only_classes),
        geometric=_sensor(r.sensors.geometric),
        semantic=_sensor(r.sensors.semantic),
        knows=r.knows,
        id=ident,
        planner=planner,
        ask_to_pass=r.ask_to_pass,
    )


def _planner(p: PlannerModel) -> PlannerSettings:
    return PlannerSettings(
        p.algorithm,
        p.push_step,
        p.push_cost,
        p.time_budget_s,
        p.expansion_budget,
        p.max_moves,
        _social(p.social_cost),
        p.robust,
        float(p.robust_k),
    )


def _social(m: SocialCostModel | None) -> SocialCostSettings:
    """``planner.social_cost`` as settings: the layer's keys that the file gives."""
    if m is None:
        return SocialCostSettings()
    layer = []
    for key in ("decay", "decay_length", "spur_ratio", "spur_length", "table", "aggregate"):
        v = getattr(m, key)
        if v is not None:
            layer.append((key, tuple(tuple(p) for p in v) if key == "table" else v))
    return SocialCostSettings(m.weight, m.auto_taboo, tuple(layer))
