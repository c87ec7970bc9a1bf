"""Loading ``snamo/1`` scenario files into :class:`~snamo.scenario.model.Scenario`.

Validation happens in three passes, and every problem of a file is reported
at once in one :class:`~snamo.errors.ScenarioError`:

1. YAML syntax (:mod:`snamo.scenario.yamlpos`, which also maps field paths to lines);
2. structure, types and value ranges (pydantic, :mod:`snamo.scenario.schema`);
3. geometry across entries (:mod:`snamo.scenario.checks`), on the entries that passed 2.

Every pass honours the limits of :mod:`snamo.scenario.limits` (file size, YAML nesting
and alias expansion, number ranges, the grid-cell budget), so that hostile files are
refused quickly with a message naming the field.

Other formats plug in through :data:`IMPORTERS`: a detector ``(path, raw_text) -> bool``
and a converter ``path -> snamo/1 dict``; the dict then goes through
:func:`scenario_from_dict`, i.e. through all of the validation above.
"""

from __future__ import annotations

import difflib
import importlib
import math
import re
from collections.abc import Callable, Iterable
from importlib.abc import Traversable
from importlib.resources import files
from pathlib import Path
from typing import Any, get_args, get_origin

from pydantic import BaseModel, ValidationError
from shapely.geometry import Polygon

from snamo.errors import Problem, ScenarioError
from snamo.geometry import Pose, wrap_angle
from snamo.scenario.checks import Entity, Parts, RobotPart, check_geometry
from snamo.scenario.limits import MAX_COORD, read_text_limited
from snamo.scenario.model import (
    CoordinationSettings,
    PlannerSettings,
    RobotSpec,
    Scenario,
    SensorSpec,
    SocialCostSettings,
)
from snamo.scenario.schema import (
    FORMAT,
    CoordinationModel,
    PlannerModel,
    RobotModel,
    ScenarioFile,
    SensorModel,
    SocialCostModel,
)
from snamo.scenario.yamlpos import YAML12_FLOAT, LineMap, join_path, load_yaml, parent_path
from snamo.world.world import Obstacle, TabooZone, Wall, World

Detector = Callable[[Path, str], bool]
Converter = Callable[[Path], dict[str, Any]]

#: Importers for other file formats, consulted in order by :func:`load_scenario`.
IMPORTERS: list[tuple[Detector, Converter]] = []

#: Module imported once, on first use, so that it can register its importers.
IMPORTERS_MODULE = "snamo.importers"

_YAML_SUFFIXES = (".yaml", ".yml")
_importers_loaded = False


def register_importer(detector: Detector, converter: Converter) -> None:
    """Add an importer (idempotent: the same pair is registered once)."""
    if (detector, converter) not in IMPORTERS:
        IMPORTERS.append((detector, converter))


def _load_importers() -> None:
    global _importers_loaded
    if _importers_loaded:
        return
    _importers_loaded = True
    try:
        importlib.import_module(IMPORTERS_MODULE)
    except ModuleNotFoundError as e:
        if e.name != IMPORTERS_MODULE:
            raise


def default_scenario_path() -> Traversable:
    """The embedded default scenario, the paper's two-room experiment."""
    return files("snamo") / "data" / "two_rooms.yaml"


# --------------------------------------------------------------------------- loading


def load_scenario(path: str | Path | None = None) -> Scenario:
    """Load and validate a scenario file; None loads the embedded default.

    ``.yaml``/``.yml`` files with ``format: snamo/1`` are read here; anything else
    is offered to the :data:`IMPORTERS`. Raises :class:`ScenarioError`.
    """
    if path is None:
        res = default_scenario_path()
        src = res if isinstance(res, Path) else Path(str(res))
        return _load_snamo_text(res.read_text(encoding="utf-8"), src)

    p = Path(path).expanduser()
    if not p.exists():
        raise ScenarioError(str(p), [Problem("", "no such file")])
    if not p.is_file():
        raise ScenarioError(str(p), [Problem("", f"not a file: {p}")])
    text = read_text_limited(p)

    is_yaml = p.suffix.lower() in _YAML_SUFFIXES
    parsed: tuple[Any, LineMap, list[Problem]] | None = None
    data: Any = None
    yaml_error: ScenarioError | None = None
    if is_yaml:
        try:
            parsed = load_yaml(text, str(p))
            data = parsed[0]
        except ScenarioError as e:
            yaml_error = e
        if parsed is not None and isinstance(data, dict) and data.get("format") == FORMAT:
            return _validate(parsed[0], str(p), parsed[1], parsed[2], p.parent)

    _load_importers()
    for detect, convert in IMPORTERS:
        if detect(p, text):
            return scenario_from_dict(convert(p), source=str(p), base_dir=p.parent)

    if yaml_error is not None:
        raise yaml_error
    if parsed is not None:
        if isinstance(data, dict) and "objects" in data and "format" not in data:
            raise ScenarioError(
                str(p),
                [
                    Problem(
                        "",
                        "this looks like a file of the 2019 S-NAMO simulator (it has an "
                        "'objects' key and no 'format' key), and no importer for that format "
                        f"is registered; convert it to a '{FORMAT}' file",
                    )
                ],
            )
        # reports the missing or wrong 'format' and everything else
        return _validate(parsed[0], str(p), parsed[1], parsed[2], p.parent)
    raise ScenarioError(
        str(p),
        [
            Problem(
                "",
                f"unsupported scenario file type {p.suffix or '(no suffix)'!r}: expected a "
                f"'{FORMAT}' YAML file (.yaml or .yml)"
                + (" or a format one of the registered importers reads" if IMPORTERS else ""),
            )
        ],
    )


def _load_snamo_text(text: str, path: Path) -> Scenario:
    data, lines, yaml_problems = load_yaml(text, str(path))
    return _validate(data, str(path), lines, yaml_problems)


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


def expand_map(
    data: Any, base_dir: Path | None, lines: LineMap | None = None
) -> tuple[Any, LineMap, list[Problem]]:
    """Replace ``world.map`` (a ROS map YAML) by the walls of its occupied cells.

    Returns the new data (the input is not modified), its line map (the new walls map
    to the line of ``world.map``) and the problems of the map file, which leave ``data``
    unexpanded. Values of the wrong type are left for the schema to report.
    """
    lines = lines if lines is not None else LineMap()
    world = data.get("world") if isinstance(data, dict) else None
    if not isinstance(world, dict) or world.get("map") is None:
        return data, lines, []
    ref, unknown = world["map"], world.get("map_unknown", "occupied")
    walls = world.get("walls", [])
    walls = [] if walls is None else walls
    if not isinstance(ref, str) or not ref or unknown not in ("occupied", "free"):
        return data, lines, []
    if not isinstance(walls, list):
        return data, lines, []
    from snamo.importers.rosmap import map_walls, read_map

    p = Path(ref).expanduser()
    if not p.is_absolute():
        p = (base_dir if base_dir is not None else Path.cwd()) / p
    try:
        m = read_map(p)
        new = map_walls(m, unknown)
    except ScenarioError as e:
        world = {**world, "walls": walls}
        text = "; ".join(str(q) for q in e.problems)
        return (
            {**data, "world": world},
            lines,
            [Problem("world.map", f"in the map file {e.source}: {text}")],
        )
    out = {k: v for k, v in world.items() if k not in ("map", "map_unknown")}
    out["walls"] = [*walls, *new]
    if world.get("bounds") is None:
        x0, y0, x1, y1 = m.bounds
        for w in walls:
            pts = w.get("polygon") if isinstance(w, dict) else None
            for pt in pts if isinstance(pts, list) else []:
                if (
                    isinstance(pt, list)
                    and len(pt) == 2
                    and all(isinstance(c, int | float) and math.isfinite(c) for c in pt)
                ):
                    x0, y0 = min(x0, pt[0]), min(y0, pt[1])
                    x1, y1 = max(x1, pt[0]), max(y1, pt[1])
        out["bounds"] = [x0, y0, x1, y1]
    lines = LineMap(lines)
    at = lines.get("world.map")
    if at is not None:
        for i in range(len(walls), len(walls) + len(new)):
            lines[f"world.walls[{i}]"] = at
        lines.setdefault("world.bounds", at)
    return {**data, "world": out}, lines, []


def _validate(
    data: Any, source: str, lines: LineMap, extra: list[Problem], base_dir: Path | None = None
) -> Scenario:
    problems = list(extra)
    data = _normalise(data)
    data, lines, map_problems = expand_map(data, base_dir, lines)
    problems.extend(map_problems)
    if not isinstance(data, dict):
        what = "the file is empty" if data is None else f"got {_describe(data)}"
        problems.append(Problem("", f"expected a '{FORMAT}' mapping at the top level, {what}"))
        raise ScenarioError(source, _with_lines(problems, lines))

    model: ScenarioFile | None = None
    try:
        model = ScenarioFile.model_validate(data)
        bad: list[tuple[Any, ...]] = []
    except ValidationError as e:
        errs = e.errors(include_url=False)
        bad = [tuple(err["loc"]) for err in errs]
        problems.extend(_translate(err, lines.quoted) for err in errs)

    problems.extend(_robot_keys(data))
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


# --------------------------------------------------------------------------- messages


def _loc_path(loc: Iterable[Any]) -> str:
    path = ""
    for k in loc:
        path = join_path(path, k)
    return path


def _describe(v: Any) -> str:
    if v is None:
        return "nothing (null)"
    if isinstance(v, bool):
        return f"the boolean {str(v).lower()}"
    if isinstance(v, str):
        return f"the string {v!r}"
    if isinstance(v, int) and abs(v) >= 10**20:
        return f"a number of {len(str(abs(v)))} digits"
    if isinstance(v, int | float):
        return f"the number {v!r}"
    if isinstance(v, list):
        return f"a list of {len(v)} item{'s' if len(v) != 1 else ''}"
    if isinstance(v, dict):
        return "a mapping"
    return f"a {type(v).__name__}"


def _unwrap(tp: Any) -> Any:
    """Strip Annotated/Optional wrappers from a type."""
    while True:
        origin = get_origin(tp)
        args = [a for a in get_args(tp) if a is not type(None)]
        if origin is None or not args or origin is list:
            return tp
        tp = args[0]


def _model_at(loc: Iterable[Any]) -> type[BaseModel] | None:
    """The schema model that validates the value at ``loc``."""
    tp: Any = ScenarioFile
    for k in loc:
        tp = _unwrap(tp)
        if isinstance(k, int):
            if get_origin(tp) is not list:
                return None
            tp = get_args(tp)[0]
        elif isinstance(tp, type) and issubclass(tp, BaseModel):
            field = next(
                (f for n, f in tp.model_fields.items() if (f.alias or n) == k),
                None,
            )
            if field is None:
                return None
            tp = field.annotation
        else:
            return None
    tp = _unwrap(tp)
    return tp if isinstance(tp, type) and issubclass(tp, BaseModel) else None


def _keys_of(model: type[BaseModel]) -> list[str]:
    return [f.alias or n for n, f in model.model_fields.items()]


def _shape(loc: tuple[Any, ...]) -> str | None:
    """What a list at ``loc`` must look like, for points, poses and bounds."""
    last = loc[-1] if loc else None
    prev = loc[-2] if len(loc) >= 2 else None
    if isinstance(last, int) and prev == "polygon":
        return "a point of 2 numbers (x, y)"
    if last == "start" or (isinstance(last, int) and prev == "goals"):
        return "a pose of 3 numbers (x, y, yaw_deg)"
    if last == "bounds":
        return "4 numbers (xmin, ymin, xmax, ymax)"
    return None


_EXPECTED = {
    "float_type": "a number",
    "int_type": "an integer",
    "string_type": "a string",
    "bool_type": "true or false",
    "list_type": "a list",
    "model_type": "a mapping",
    "model_attributes_type": "a mapping",
    "dict_type": "a mapping",
}

_HINTS = {
    "fov_deg": "; fov_deg is the full opening angle in degrees, in (0, 360]",
    "push_cost": "; a push of length L costs push_cost * L, so push_cost must be at least 1",
}


def _bound_text(op: str, limit: float) -> str:
    if op == ">" and limit == 0:
        return "must be positive"
    if op == ">=" and limit == 0:
        return "must not be negative"
    return f"must be {op} {limit:g}"


def _number_hint(value: str, quoted: bool) -> str:
    """Why a string that reads as a number is not one, or ``""``."""
    if not _is_number(value):
        return ""
    if quoted:
        return " (remove the quotes)"
    if YAML12_FLOAT.match(value) or re.fullmatch(r"[-+]?[0-9]+", value):
        return " (a string holding a number; give the number itself)"
    return (
        " (YAML does not read this spelling as a number: write digits with an optional "
        "dot and exponent, such as 1000.5 or 1.5e3)"
    )


def _translate(err: Any, quoted: set[str] | frozenset[str] = frozenset()) -> Problem:
    """One pydantic error -> one :class:`Problem` with a human message.

    ``quoted`` holds the paths of the file's quoted scalars (for "remove the quotes")."""
    loc = tuple(err["loc"])
    typ = err["type"]
    ctx = err.get("ctx") or {}
    value = err.get("input")
    key = loc[-1] if loc else ""
    path = _loc_path(loc)
    hint = _HINTS.get(key, "") if isinstance(key, str) else ""

    if typ == "missing":
        extra = " (use 'walls: []' for none)" if key == "walls" else ""
        return Problem(path, f"missing required key {key!r}{extra}")
    if typ == "extra_forbidden":
        model = _model_at(loc[:-1])
        valid = _keys_of(model) if model else []
        close = difflib.get_close_matches(str(key), valid, n=1)
        msg = f"unknown key {key!r}"
        if close:
            msg += f" (did you mean {close[0]!r}?)"
        if valid:
            msg += f"; valid keys here: {', '.join(valid)}"
        return Problem(path, msg)
    if typ == "invalid_key":
        return Problem(_loc_path(loc[:-1]), f"keys must be strings, got {_describe(key)}")
    if typ == "literal_error":
        choices = re.findall(r"'([^']*)'", str(ctx.get("expected", "")))
        if key == "format":
            return Problem(path, f"format must be exactly {FORMAT!r}, got {_describe(value)}")
        msg = f"unknown value {value!r}; expected one of: {', '.join(choices)}"
        close = difflib.get_close_matches(str(value), choices, n=1)
        if close:
            msg += f" (did you mean {close[0]!r}?)"
        return Problem(path, msg)
    if typ == "float_type" and isinstance(value, int) and not isinstance(value, bool):
        return Problem(  # an int too large for a float
            path,
            f"{_describe(value)} is out of range: numbers in a scenario must be within "
            f"±{MAX_COORD:g}",
        )
    if typ in _EXPECTED:
        expected = _shape(loc) if typ == "list_type" else None
        msg = f"wrong type: expected {expected or _EXPECTED[typ]}, got {_describe(value)}"
        if typ in ("float_type", "int_type") and isinstance(value, str):
            msg += _number_hint(value, path in quoted)
        return Problem(path, msg)
    if typ in ("too_short", "too_long"):
        n = ctx.get("actual_length", len(value) if isinstance(value, list) else "?")
        shape = _shape(loc)
        if shape:
            return Problem(path, f"expected {shape}, got {n} value{'s' if n != 1 else ''}")
        if key == "goals":
            return Problem(path, "at least one goal is needed")
        if key == "robots" and typ == "too_short":
            return Problem(path, "at least one robot is needed")
        if key == "robots":
            return Problem(path, f"at most {ctx.get('max_length')} robots are allowed, got {n}")
        if typ == "too_short":
            return Problem(path, f"needs at least {ctx.get('min_length')} item(s), got {n}")
        return Problem(path, f"allows at most {ctx.get('max_length')} item(s), got {n}")
    if typ == "string_too_short":
        return Problem(path, "must not be empty")
    ops = {
        "greater_than": (">", "gt"),
        "greater_than_equal": (">=", "ge"),
        "less_than": ("<", "lt"),
        "less_than_equal": ("<=", "le"),
    }
    if typ in ops:
        op, name = ops[typ]
        got = _describe(value) if isinstance(value, int) and abs(value) >= 10**20 else repr(value)
        return Problem(path, f"{key} {_bound_text(op, ctx[name])} (got {got}){hint}")
    if typ == "finite_number":
        spelled = {"inf": ".inf", "-inf": "-.inf", "nan": ".nan"}.get(repr(value), repr(value))
        return Problem(path, f"must be a finite number, got {spelled}")
    msg = str(err.get("msg", typ))
    return Problem(path, msg.removeprefix("Value error, "))


def _is_number(s: str) -> bool:
    try:
        float(s)
    except ValueError:
        return False
    return True


# --------------------------------------------------------------------------- parts & build


_MISSING = object()
_SENSOR_DEFAULTS = SensorModel()
_COORD_DEFAULTS = CoordinationModel()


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

    def ok(loc: tuple[Any, ...]) -> bool:
        n = len(loc)
        return _get(data, loc) is not _MISSING and not any(b[:n] == loc for b in bad)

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
        _collect_robot(data, bad, ("robot",), "the robot", parts)
    elif isinstance(robots, list) and ("robots",) not in bad:  # e.g. too many robots
        for i, raw in enumerate(robots):
            ident = raw.get("id") if isinstance(raw, dict) else None
            named = isinstance(ident, str) and ident != ""
            if named:
                parts.robot_ids.append((f"robots[{i}].id", ident))
            label = f"robot {ident!r}" if named and len(ident) <= 40 else f"robot {i}"
            _collect_robot(data, bad, ("robots", i), label, parts)

    coord = _get(data, ("coordination",))
    if isinstance(coord, dict):
        w = []
        for key in ("wait_min", "wait_max"):
            loc = ("coordination", key)
            if any(b[:2] == loc for b in bad):
                break
            w.append(int(coord.get(key, getattr(_COORD_DEFAULTS, key))))
        else:
            parts.wait_range = (w[0], w[1])
    return parts


def _collect_robot(
    data: dict[str, Any], bad: list[tuple[Any, ...]], loc: tuple[Any, ...], label: str, parts: Parts
) -> None:
    """The valid pieces of the robot entry at ``loc`` (``robot`` or ``robots[i]``)."""

    def ok(sub: tuple[Any, ...]) -> bool:
        n = len(sub)
        return _get(data, sub) is not _MISSING and not any(b[:n] == sub for b in bad)

    prefix = _loc_path(loc)
    robot = RobotPart(prefix, label)
    if ok((*loc, "radius")):
        robot.radius = float(_get(data, (*loc, "radius")))
    if ok((*loc, "start")):
        robot.start = tuple(float(c) for c in _get(data, (*loc, "start")))  # type: ignore[assignment]
    for name in ("geometric", "semantic"):
        sloc = (*loc, "sensors", name)
        lo_loc, hi_loc = (*sloc, "min_range"), (*sloc, "max_range")
        if all(not any(b[: len(x)] == x for b in bad) for x in (lo_loc, hi_loc)):
            sensor = _get(data, sloc)
            if isinstance(sensor, dict):
                lo = float(sensor.get("min_range", _SENSOR_DEFAULTS.min_range))
                hi = float(sensor.get("max_range", _SENSOR_DEFAULTS.max_range))
                parts.sensor_ranges.append((_loc_path(sloc), lo, hi))
    goals = _get(data, (*loc, "goals"))
    if isinstance(goals, list):
        for j in range(len(goals)):
            if ok((*loc, "goals", j)):
                g = tuple(float(c) for c in goals[j])
                robot.goals.append((f"{prefix}.goals[{j}]", g))  # type: ignore[arg-type]
    parts.robots.append(robot)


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
    return Scenario(
        name=m.name,
        resolution=m.resolution,
        world=world,
        robots=robots,
        planner=_planner(m.planner),
        description=m.description,
        source=src,
        coordination=coordination,
    )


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
