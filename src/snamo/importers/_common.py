"""Shared pieces of the importers: error translation, goal replacement, start repair.

Every importer builds a ``snamo/1`` dict and validates it with
:func:`snamo.scenario.load.scenario_from_dict`; the problems found there name
``snamo/1`` fields (``world.obstacles[1].polygon``), which :class:`PathMap`
translates back into the terms of the imported file (``objects[9].polygon``,
``path#box_1``) with the line where that thing was written.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from shapely.geometry import Polygon

from snamo.errors import Problem, ScenarioError
from snamo.geometry import CONTACT_TOL
from snamo.scenario.yamlpos import parent_path

#: Goals as given by callers: ``(x, y, yaw_deg)`` (metres, degrees), like the files.
GoalsArg = Sequence[Sequence[float]]

REPAIR_HINT = (
    "; to move the start to the nearest free position, load with repair_start=True "
    "(snamo convert/run --repair-start)"
)

_ENTITY_IN_TEXT = re.compile(
    r"world\.(?:walls|obstacles|taboo_zones)\[\d+\]|robot\.goals\[\d+\]"
    r"|robots\[\d+\](?:\.goals\[\d+\])?"
)
_START = re.compile(r"robot\.start|robots\[\d+\]\.start")


@dataclass
class PathMap:
    """``snamo/1`` field path prefixes -> (path in the imported file, line or None).

    ``renames`` rewrites the rest of a path after the matched prefix (e.g. ``.id``
    -> ``.name``); ``keep_rest`` False drops it (an SVG polygon has no sub-fields a
    user could find). ``line_of`` finds the line of a translated path when the map
    has none.
    """

    prefixes: dict[str, tuple[str, int | None]] = field(default_factory=dict)
    renames: dict[str, str] = field(default_factory=dict)
    keep_rest: bool = True
    line_of: Callable[[str], int | None] | None = None

    def add(self, snamo_path: str, path: str, line: int | None = None) -> None:
        self.prefixes[snamo_path] = (path, line)

    def translate(self, path: str) -> tuple[str, int | None]:
        best = path  # the longest prefix: the path itself or its closest ancestor in the map
        while best and best not in self.prefixes:
            best = parent_path(best)
        if not best:
            return path, (self.line_of(path) if self.line_of else None)
        new, line = self.prefixes[best]
        rest = path[len(best) :]
        if self.keep_rest:
            for old, repl in self.renames.items():
                if rest == old or rest.startswith(old + ".") or rest.startswith(old + "["):
                    rest = repl + rest[len(old) :]
                    break
            new += rest
        if line is None and self.line_of is not None:
            line = self.line_of(new)
        return new, line

    def translate_text(self, text: str) -> str:
        return _ENTITY_IN_TEXT.sub(lambda m: self.translate(m.group(0))[0], text)

    def error(self, e: ScenarioError, source: str) -> ScenarioError:
        """``e`` (from validating the converted dict) in the imported file's terms."""
        out = []
        for p in e.problems:
            path, line = self.translate(p.path)
            msg = self.translate_text(p.message)
            if _START.fullmatch(p.path) and "collides with" in p.message:
                msg += REPAIR_HINT
            out.append(Problem(path, msg, line if line is not None else p.line))
        return ScenarioError(source, out)


@dataclass
class Converted:
    """An imported file as a ``snamo/1`` dict, before validation."""

    data: dict[str, Any]
    source: str
    paths: PathMap
    warnings: list[str] = field(default_factory=list)
    base_dir: Path | None = None


def fmt(v: float) -> str:
    return f"{v:.4g}"


def replace_goals(data: dict[str, Any], goals: GoalsArg, source: str = "<scenario>") -> None:
    """Set ``robot.goals`` to ``goals`` (``(x, y[, yaw_deg])`` each; validated later).

    A ``robots:`` list of one robot has its goals replaced; of several robots, it is
    refused (the goals would not say whose they are).
    """
    out = []
    for g in goals:
        g = list(g)
        out.append([*g, 0.0] if len(g) == 2 else g)
    robots = data.get("robots")
    if isinstance(robots, list):
        if len(robots) == 1 and isinstance(robots[0], dict):
            robots[0]["goals"] = out
            return
        raise ScenarioError(
            source,
            [
                Problem(
                    "robots",
                    f"the scenario has {len(robots)} robots: replacement goals (--goal) are "
                    "for a one-robot scenario; convert it (snamo convert) and edit each "
                    "robot's goals: in the snamo/1 file instead",
                )
            ],
        )
    robot = data.setdefault("robot", {})
    if isinstance(robot, dict):
        robot["goals"] = out


def _points(raw: Any) -> list[tuple[float, float]] | None:
    """A raw polygon as float points, or None if it is not a list of number pairs."""
    if not isinstance(raw, list):
        return None
    try:
        pts = [(float(x), float(y)) for x, y in raw]
    except (TypeError, ValueError):
        return None
    return pts if all(math.isfinite(c) for p in pts for c in p) else None


def _entity_polygons(data: dict[str, Any]) -> list[tuple[str, str, Polygon]]:
    """(kind, id, polygon) of every wall and obstacle with a usable polygon."""
    world = data.get("world") if isinstance(data.get("world"), dict) else {}
    out = []
    for key, kind in (("walls", "wall"), ("obstacles", "obstacle")):
        items = world.get(key) if isinstance(world, dict) else None
        for raw in items if isinstance(items, list) else []:
            if not isinstance(raw, dict):
                continue
            pts = _points(raw.get("polygon"))
            if pts is None or len(pts) < 3:
                continue
            poly = Polygon(pts)
            if not poly.is_valid:
                poly = shapely.make_valid(poly)
            out.append((kind, str(raw.get("id")), poly))
    return out


def _bounds_for_repair(
    data: dict[str, Any], polys: list[tuple[str, str, Polygon]], radius: float
) -> tuple[float, float, float, float] | None:
    world = data.get("world") if isinstance(data.get("world"), dict) else {}
    b = world.get("bounds") if isinstance(world, dict) else None
    if isinstance(b, list) and len(b) == 4:
        try:
            return (float(b[0]), float(b[1]), float(b[2]), float(b[3]))
        except (TypeError, ValueError):
            return None
    walls = [p for k, _, p in polys if k == "wall"]
    geoms = walls or [p for _, _, p in polys]
    if not geoms:
        return None
    x0, y0, x1, y1 = shapely.total_bounds(geoms)
    grow = 0.0 if walls else radius
    return (float(x0) - grow, float(y0) - grow, float(x1) + grow, float(y1) + grow)


def repair_start(data: dict[str, Any], source: str = "<scenario>") -> str | None:
    """Move ``robot.start`` (or each ``robots[i].start``) to the nearest free position if
    that robot starts in collision with a wall or obstacle.

    Free means the robot disc touches no wall or obstacle (centre at least one radius
    away from each) and the centre is inside the world bounds. Candidates are the
    points ``start + (i, j) * resolution``, searched ring by ring outwards
    (``max(|i|, |j|) = 1, 2, ...``); the nearest free one wins, ties broken by
    ``(j, i)``, so the result is deterministic. Other robots are not obstacles here
    (robots overlapping each other are reported by validation). Returns what was done
    (None: nothing to do, or the dict is too broken to tell; validation then reports
    it), one sentence per robot moved, joined by "; ". Raises :class:`ScenarioError` if
    no free position exists.
    """
    robots = data.get("robots")
    if isinstance(robots, list):
        done = [
            _repair_one(data, rb, f"robots[{k}].start", f"robot {rb.get('id')!r}", source)
            for k, rb in enumerate(robots)
            if isinstance(rb, dict)
        ]
        return "; ".join(m for m in done if m) or None
    robot = data.get("robot")
    if not isinstance(robot, dict):
        return None
    return _repair_one(data, robot, "robot.start", "the robot", source)


def _repair_one(
    data: dict[str, Any], robot: dict[str, Any], path: str, who: str, source: str
) -> str | None:
    """:func:`repair_start` for one robot entry (``path`` and ``who`` name it)."""
    try:
        radius = float(robot["radius"])
        sx, sy = float(robot["start"][0]), float(robot["start"][1])
        res = float(data["resolution"])
    except (KeyError, IndexError, TypeError, ValueError):
        return None
    if not (radius > 0 and res > 0 and math.isfinite(sx) and math.isfinite(sy)):
        return None
    polys = _entity_polygons(data)
    hits = [
        (k, i)
        for k, i, p in polys
        if float(shapely.distance(shapely.Point(sx, sy), p)) < radius - CONTACT_TOL
    ]
    if not hits:
        return None
    bounds = _bounds_for_repair(data, polys, radius)
    if bounds is None:
        return None
    union = shapely.union_all([p for _, _, p in polys])
    reach = max(abs(bx - sx) + abs(by - sy) for bx in bounds[0::2] for by in bounds[1::2])
    k_max = min(math.ceil(reach / res) + 1, 20_000)  # rings beyond cover no point in bounds
    best: tuple[float, int, int] | None = None
    for k in range(1, k_max + 1):
        side = np.arange(-k, k + 1)
        inner = np.arange(-k + 1, k)
        ii = np.concatenate([side, side, np.full(inner.size, -k), np.full(inner.size, k)])
        jj = np.concatenate([np.full(side.size, -k), np.full(side.size, k), inner, inner])
        px = sx + ii * res
        py = sy + jj * res
        inside = (px >= bounds[0]) & (px <= bounds[2]) & (py >= bounds[1]) & (py <= bounds[3])
        if inside.any():
            ii, jj, px, py = ii[inside], jj[inside], px[inside], py[inside]
            d = shapely.distance(shapely.points(px, py), union)
            for n in np.flatnonzero(d >= radius):
                cand = (round(math.hypot(ii[n] * res, jj[n] * res), 12), int(jj[n]), int(ii[n]))
                if best is None or cand < best:
                    best = cand
        if best is not None and best[0] <= (k + 1) * res:
            break
    what = ", ".join(f"{kind} {ident!r}" for kind, ident in hits)
    if best is None:
        raise ScenarioError(
            source,
            [
                Problem(
                    path,
                    f"{who} starts in collision with {what} and no free "
                    "position for it exists in the world bounds",
                )
            ],
        )
    dist, j, i = best
    nx, ny = round(sx + i * res, 9) + 0.0, round(sy + j * res, 9) + 0.0
    start = list(robot["start"])
    start[0], start[1] = nx, ny
    robot["start"] = start
    msg = (
        f"repair_start: {who} (radius {fmt(radius)} m) started at ({fmt(sx)}, {fmt(sy)}) "
        f"in collision with {what}; moved its start by {fmt(dist)} m to the nearest free "
        f"position ({fmt(nx)}, {fmt(ny)})"
    )
    desc = data.get("description")
    data["description"] = (f"{desc.rstrip()} " if isinstance(desc, str) and desc else "") + (
        f"[{msg}.]"
    )
    return msg
