"""Import the world files of the paper's own simulator (S-NAMO, May 2019) as ``snamo/1``.

One YAML file, metres, polygons inline, yaw in degrees (shared README,
``snamo-sim-2019/``). The mapping:

* ``discretization_data.res`` -> ``resolution`` (the ``cost_*`` keys are ignored);
* ``robot.radius``, ``robot.initial_pose`` -> ``robot.radius``, ``robot.start``;
* ``robot.g_fov_*`` / ``robot.s_fov_*`` (``min_radius``, ``max_radius``,
  ``opening_angle``, the full cone in degrees) -> ``robot.sensors.geometric`` /
  ``.semantic`` (``min_range``, ``max_range``, ``fov_deg``);
* ``objects`` of ``type: wall`` -> ``world.walls`` (``name`` -> ``id``); other
  ``objects`` -> ``world.obstacles`` (``type`` -> ``class``);
* ``whitelist`` -> ``robot.movable_classes``; ``push_only_list`` ->
  ``robot.push_only_classes``, or every obstacle class with ``force_pushes_only: True``;
* ``taboos`` (``cost`` unused) -> ``world.taboo_zones``.

Physical movability: the README says "types not listed [in the whitelist] are
unmovable", so an obstacle is ``movable: true`` exactly when its class is
white-listed (as in ``examples/observation.yaml``, converted by hand from ``04.yaml``).
The robot knows the walls (``knows: walls``) and the planner weights pushes by 1.0, as
the 2019 simulator did (``planner.push_cost: 1.0``).

Goals are not stored in these files. They come from the ``goals`` argument
(``snamo convert FILE --goal x,y,yaw_deg ...``) or from a sidecar file next to it,
``<stem>.goals.yaml`` (or ``<name>.goals.yaml``), holding
``goals: [[x, y, yaw_deg], ...]``.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from snamo.errors import Problem, ScenarioError
from snamo.importers._common import Converted, GoalsArg, PathMap, replace_goals
from snamo.scenario.limits import read_text_limited
from snamo.scenario.yamlpos import LineMap, load_yaml, parent_path

_SENSORS = (("g_fov", "geometric"), ("s_fov", "semantic"))
_SENSOR_KEYS = (
    ("min_radius", "min_range"),
    ("max_radius", "max_range"),
    ("opening_angle", "fov_deg"),
)


def looks_like_2019(path: Path, text: str) -> bool:
    """Detector: a YAML file with a top-level ``objects`` key and no ``format`` key."""
    if path.suffix.lower() not in (".yaml", ".yml"):
        return False
    return bool(re.search(r"^objects\s*:", text, re.M)) and not re.search(
        r"^format\s*:", text, re.M
    )


def sidecar_paths(path: Path) -> list[Path]:
    """Where the goals of a 2019 world may be stored, in the order they are looked for."""
    p = Path(path)
    return [p.with_name(p.stem + ".goals.yaml"), p.with_name(p.name + ".goals.yaml")]


def _goals_help(path: Path) -> str:
    side = sidecar_paths(path)[0].name
    return (
        "the 2019 simulator's world files do not store goals; give them on the command line "
        f"with --goal x,y,yaw_deg (repeatable), e.g. 'snamo convert {Path(path).name} "
        f"--goal 2,0,0 --goal 2,2,0 -o out.yaml', or in a sidecar file {side} next to it "
        "containing 'goals: [[x, y, yaw_deg], ...]'"
    )


def read_sidecar(path: Path) -> tuple[list[list[float]], LineMap]:
    """The goals of a sidecar file; raises :class:`ScenarioError` naming it."""
    source = str(path)
    text = read_text_limited(Path(path), source, "goals file")
    data, lines, problems = load_yaml(text, source)
    goals = data.get("goals") if isinstance(data, dict) else None
    if not isinstance(goals, list) or not goals:
        problems.append(
            Problem("goals", "expected 'goals: [[x, y, yaw_deg], ...]' with at least one goal")
        )
    else:
        for i, g in enumerate(goals):
            ok = (
                isinstance(g, list)
                and len(g) in (2, 3)
                and all(isinstance(c, int | float) and not isinstance(c, bool) for c in g)
            )
            if not ok:
                problems.append(
                    Problem(
                        f"goals[{i}]",
                        f"expected a goal [x, y, yaw_deg] of numbers, got {g!r}",
                        lines.find(f"goals[{i}]"),
                    )
                )
    if problems:
        raise ScenarioError(source, problems)
    return [[float(c) for c in g] for g in goals], lines  # type: ignore[union-attr]


def convert(path: Path, goals: GoalsArg | None = None) -> Converted:
    """Read a 2019 world file into an (unvalidated) ``snamo/1`` dict.

    ``goals`` (``(x, y, yaw_deg)`` each) take precedence over a sidecar file.
    Raises :class:`ScenarioError` for what only this format can tell (missing
    sections, missing goals); values are checked when the dict is validated.
    """
    p = Path(path)
    source = str(p)
    text = read_text_limited(p, source)
    data, lines, problems = load_yaml(text, source)

    def line_of(q: str) -> int | None:
        while q and q not in lines:
            q = parent_path(q)
        return lines[q] if q else None

    def problem(where: str, msg: str) -> None:
        problems.append(Problem(where, msg, line_of(where)))

    if not isinstance(data, dict):
        raise ScenarioError(source, [Problem("", "expected a mapping at the top level")])
    paths = PathMap(renames={".id": ".name", ".class": ".type"}, line_of=line_of)

    robot = data.get("robot")
    out_robot: dict[str, Any] = {"knows": "walls"}
    if not isinstance(robot, dict):
        problem("robot", "missing or not a mapping: the robot's radius, initial_pose and sensors")
        robot = {}
    for key, ours in (("radius", "radius"), ("initial_pose", "start")):
        if robot.get(key) is None:
            if "robot" in data:
                problem(f"robot.{key}", f"missing required key {key!r}")
        else:
            out_robot[ours] = robot[key]
            paths.add(f"robot.{ours}", f"robot.{key}")
    sensors: dict[str, dict[str, Any]] = {}
    for prefix, name in _SENSORS:
        sensor: dict[str, Any] = {}
        for theirs, ours in _SENSOR_KEYS:
            key = f"{prefix}_{theirs}"
            if robot.get(key) is not None:
                sensor[ours] = robot[key]
            paths.add(f"robot.sensors.{name}.{ours}", f"robot.{key}")
        sensors[name] = sensor
    out_robot["sensors"] = sensors

    disc = data.get("discretization_data")
    res = disc.get("res") if isinstance(disc, dict) else None
    if res is None:
        problem("discretization_data.res", "missing: the grid resolution in metres")
    paths.add("resolution", "discretization_data.res")

    def str_list(key: str) -> list[Any]:
        v = data.get(key)
        if v is None:
            return []
        if not isinstance(v, list):
            problem(key, f"expected a list of object types, got {v!r}")
            return []
        return v

    whitelist = str_list("whitelist")
    push_only = str_list("push_only_list")
    force = data.get("force_pushes_only", False)
    if not isinstance(force, bool):
        problem("force_pushes_only", f"expected true or false, got {force!r}")
        force = False

    walls: list[dict[str, Any]] = []
    obstacles: list[dict[str, Any]] = []
    objects = data.get("objects")
    if not isinstance(objects, list):
        problem("objects", "missing or not a list of objects (name, type, polygon)")
        objects = []
    for j, obj in enumerate(objects):
        where = f"objects[{j}]"
        if not isinstance(obj, dict):
            problem(where, "expected a mapping with name, type and polygon")
            continue
        bad = False
        for key in ("name", "type", "polygon"):
            if obj.get(key) is None:
                problem(f"{where}.{key}", f"missing required key {key!r}")
                bad = True
            elif key != "polygon" and (not isinstance(obj[key], str) or not obj[key]):
                problem(f"{where}.{key}", f"expected a non-empty string, got {obj[key]!r}")
                bad = True
        if bad:
            continue
        if obj["type"] == "wall":
            paths.add(f"world.walls[{len(walls)}]", where)
            walls.append({"id": obj["name"], "polygon": obj["polygon"]})
        else:
            paths.add(f"world.obstacles[{len(obstacles)}]", where)
            obstacles.append(
                {
                    "id": obj["name"],
                    "class": obj["type"],
                    "polygon": obj["polygon"],
                    "movable": obj["type"] in whitelist,
                }
            )

    taboos = data.get("taboos")
    zones: list[dict[str, Any]] = []
    if taboos is not None and not isinstance(taboos, list):
        problem("taboos", "expected a list of taboo zones (name, polygon)")
    for i, t in enumerate(taboos if isinstance(taboos, list) else []):
        where = f"taboos[{i}]"
        if not isinstance(t, dict) or t.get("polygon") is None:
            problem(where, "expected a mapping with name and polygon")
            continue
        paths.add(f"world.taboo_zones[{len(zones)}]", where)
        zones.append({"id": t.get("name") or f"taboo_{i}", "polygon": t["polygon"]})

    classes = sorted(
        {o["class"] for o in obstacles} | {c for c in whitelist + push_only if isinstance(c, str)}
    )
    out_robot["movable_classes"] = whitelist
    out_robot["push_only_classes"] = classes if force else push_only
    paths.add("robot.movable_classes", "whitelist")
    paths.add("robot.push_only_classes", "force_pushes_only" if force else "push_only_list")

    goal_source = "given"
    if goals is None:
        side = next((s for s in sidecar_paths(p) if s.is_file()), None)
        if side is not None:
            side_goals, side_lines = read_sidecar(side)
            goals = side_goals
            goal_source = side.name
            for i in range(len(side_goals)):
                ln = side_lines.find(f"goals[{i}]")
                paths.add(f"robot.goals[{i}]", f"{side.name}, line {ln}: goals[{i}]")
        else:
            problems.append(Problem("goals", _goals_help(p)))
    else:
        for i in range(len(goals)):
            paths.add(f"robot.goals[{i}]", f"goal {i + 1} (given)")
    if problems:
        raise ScenarioError(source, sorted(problems, key=lambda q: q.line or 0))

    name = robot.get("name")
    description = (
        f"Imported from the 2019 S-NAMO simulator world {p.name}"
        + (f" (robot {name!r})" if isinstance(name, str) else "")
        + f"; goals from {'the caller' if goal_source == 'given' else goal_source}."
    )
    out: dict[str, Any] = {
        "format": "snamo/1",
        "name": p.stem,
        "description": description,
        "resolution": res,
        "world": {"walls": walls, "obstacles": obstacles, "taboo_zones": zones},
        "robot": out_robot,
        "planner": {"algorithm": "snamo", "push_cost": 1.0},
    }
    assert goals is not None
    replace_goals(out, goals)
    return Converted(out, source, paths, [], p.parent)
