"""Import the Inkscape SVG scenarios of namosim (Chroma-CITI/namosim, 2025) as ``snamo/1``.

The format, as namosim's ``World.load_from_svg`` reads it (and the shared README):

* the root ``viewBox`` is in centimetres, y pointing down. World coordinates are
  ``x = (x_svg - min_x) / 100`` and ``y = (min_y + height - y_svg) / 100`` (metres,
  y up), after the ``transform`` attributes of the element and its ancestors.
* shape elements (``<path>``, and also ``<rect>``, ``<circle>``, ``<ellipse>``,
  ``<polygon>``, ``<polyline>``) with ``type="wall"`` are static walls, with
  ``type="movable"`` movable obstacles of class ``movable``. A ``type`` attribute in
  a namespace whose URI contains ``namo`` (``namo:type="movable"``) counts too
  (namosim itself drops such attributes; ``1_robot_2_goals.svg`` uses one for its box).
* ``<namo_config cell_size_cm=..>`` -> ``resolution``; each ``<agent agent_id=..>`` names
  a robot's shape, its ``<goal goal_id=..>`` children that robot's goals, in order.
  ``<parameters push_only="true">`` of the agent's behaviour makes ``movable`` push-only
  for that robot. One agent gives ``robot:`` (exactly as before several were read);
  several give ``robots:`` in file order (= priority order), ``id`` = ``agent_id``
  (unique: a repeated one is refused, as is an agent with no goal).
* behaviours (``<behavior type=..>``) map to snamo's planners by the one mapping of both
  namosim importers (:mod:`snamo.importers.namosim_behaviours`):
  ``stilman_2005_behavior`` -> ``stilman``, ``wu_levihn_2014_behavior`` -> ``snamo``, or
  ``namo`` when neither of its ``social_*_activated`` switches is on,
  ``navigation_only_behavior`` -> ``navigation``; the sampling ones (``stilman_rrt``,
  ``stilman_rrt_star_behavior`` -> ``stilman``, ``rrt`` -> ``navigation``) with a
  warning: snamo searches a grid. Other types (``teleop_behavior``, the learning agents,
  typos) are refused naming the agent. With several robots a planner other than
  ``snamo`` is written as that robot's ``planner: {algorithm: ..}``; with one the planner
  stays the default (as before).
* with several robots the coordination parameters map to ``coordination:``
  (``conflict_horizon`` -> ``horizon``, ``resolve_conflicts`` -> ``conflicts``,
  ``resolve_deadlocks`` -> ``deadlocks``, ``deadlock_strategy`` SOCIAL/DISTANCE ->
  ``evade_by``); snamo shares them between robots, so where agents differ the first
  agent's value is used, with a warning. namosim's own planner settings
  (``use_social_cost``, ``robot_rotation_unit_angle``, ``drive_type``, ``grab_*``,
  ``manip_search_bound_percentage``, ``collision_margin_cm`` ...) have no snamo
  counterpart and are ignored.
* the robot's start and each goal are the area centroids of their shapes; the robot
  radius is the shape's circumscribed radius about that centroid (namosim makes the
  robot a circle of that radius). An optional ``angle`` attribute on the robot or goal
  element is its yaw in degrees. **Angle convention:** namosim puts the attribute
  unchanged into its y-up world pose (it flips the geometry, not the angle), so the
  angle is read as a world yaw, counter-clockwise from +x, *not* negated. None of the
  shared files carries one; transforms do not rotate it. An ``orientation`` attribute
  (``three_robots.svg``) is ignored, as namosim ignores it, with a warning.

Geometry (XML, path data, arcs, curves, transforms, flattening within
:data:`~snamo.importers.svg.FLATTEN_TOL_M`, the limits on hostile files) is in
:mod:`snamo.importers.svg`, on svgelements; this module is namosim's semantics.

These files cannot express taboo zones, classes or sensors: the world is fully known
(``knows: everything``), sensors are the defaults, and every obstacle is of the one
white-listed class ``movable``. The planner is the default ``snamo`` unless a robot's
behaviour maps to another (above); with no taboo zones and everything white-listed it
plans as NAMO does.

Movable obstacles must be convex in ``snamo/1``: a concave one is refused naming the
element, unless ``convexify=True`` replaces it by its convex hull (with a warning).
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import shapely
from shapely.geometry import Point, Polygon

from snamo.errors import Problem, ScenarioError
from snamo.importers._common import Converted, PathMap, fmt
from snamo.importers.namosim_agents import Agent, read_agents, read_coordination
from snamo.importers.svg import (
    IDENTITY,
    NUM_RE,
    SHAPES,
    Affine,
    Element,
    Pt,
    SvgError,
    parse_xml,
    world_subpaths,
)
from snamo.scenario.checks import polygon_problems
from snamo.scenario.limits import MAX_SVG_NUMBERS, MAX_SVG_POINTS, read_limited

#: Concavity (metres) below which an obstacle outline counts as convex (flattening noise).
CONVEX_TOL_M = 1e-6
_SVG_UNITS_PER_M = 100.0
_NOT_RENDERED = ("defs", "metadata", "namedview", "clipPath", "mask", "pattern", "symbol",
                 "marker", "title", "desc", "style", "script")  # fmt: skip


# --------------------------------------------------------------------------- the importer


def _namo_type(el: Element) -> str | None:
    t = el.attrs.get("type")
    if t is not None:
        return t
    for k, v in el.attrs.items():
        if k.startswith("{") and k.endswith("}type") and "namo" in k[1:-5].lower():
            return v
    return None


def _rendered(root: Element) -> Iterator[Element]:
    """Elements in document order, skipping subtrees that are never drawn."""
    stack = [root]
    while stack:
        el = stack.pop()
        if el.tag in _NOT_RENDERED or el.tag == "namo_config":
            continue
        yield el
        stack.extend(reversed(el.children))


def _clean(points: list[Pt]) -> list[Pt]:
    """Round to 1e-9 m and drop repeated consecutive points (and a closing repeat)."""
    out: list[Pt] = []
    for x, y in points:
        p = (round(x, 9) + 0.0, round(y, 9) + 0.0)
        if not out or math.dist(p, out[-1]) > 1e-9:
            out.append(p)
    while len(out) > 1 and math.dist(out[0], out[-1]) <= 1e-9:
        out.pop()
    return out


def _concavity(points: list[Pt]) -> tuple[float, Pt | None, list[Pt]]:
    """(deepest concavity in metres, where, the hull vertices in the outline's order)."""
    hull = shapely.convex_hull(shapely.MultiPoint(points))
    if not isinstance(hull, Polygon):
        return (0.0, None, points)
    ring = hull.exterior
    hull_set = {(float(x), float(y)) for x, y in ring.coords}
    depth, at = 0.0, None
    for p in points:
        if p not in hull_set:
            dd = float(ring.distance(Point(p)))
            if dd > depth:
                depth, at = dd, p
    return (depth, at, [p for p in points if p in hull_set])


class _Reader:
    def __init__(self, path: Path, root: Element) -> None:
        self.path = path
        self.root = root
        self.problems: list[Problem] = []
        self.warnings: list[str] = []
        self.to_world: Affine = IDENTITY
        self.points_left = MAX_SVG_POINTS
        self.numbers_left = MAX_SVG_NUMBERS

    def problem(self, el: Element | None, msg: str, where: str | None = None) -> None:
        path = where if where is not None else (el.label() if el is not None else "")
        self.problems.append(Problem(path, msg, el.line if el is not None else None))

    def world_rings(self, el: Element) -> list[list[Pt]] | None:
        """The element's subpaths in world metres, or None (problem recorded)."""
        self.numbers_left -= sum(len(NUM_RE.findall(el.attrs.get(k, ""))) for k in ("d", "points"))
        if self.numbers_left < 0:  # fatal: the rest of the file would cost as much
            msg = f"the file's shapes have more than {MAX_SVG_NUMBERS:,} numbers"
            raise ScenarioError(str(self.path), [*self.problems, Problem(el.label(), msg, el.line)])
        try:
            subs = world_subpaths(el, self.to_world, self.points_left)
        except SvgError as e:
            self.problem(el, str(e))
            if "points in all" in str(e):
                raise ScenarioError(str(self.path), self.problems) from None
            return None
        self.points_left -= sum(len(s.points) for s in subs)
        return [_clean(list(s.points)) for s in subs]

    def area_parts(self, el: Element, what: str) -> list[list[Pt]] | None:
        rings = self.world_rings(el)
        if rings is None:
            return None
        parts = [r for r in rings if len(r) >= 3]
        if not parts:
            self.problem(el, f"the {what}'s outline has no area (fewer than 3 distinct points)")
            return None
        return parts


def _viewbox(reader: _Reader) -> tuple[float, float, float, float] | None:
    root = reader.root
    raw = root.attrs.get("viewBox")
    if raw is None:
        reader.problem(
            root, "the <svg> has no viewBox; namosim scenarios give it in centimetres", "svg"
        )
        return None
    parts = [p for p in re.split(r"[\s,]+", raw.strip()) if p]
    if len(parts) != 4 or not all(NUM_RE.fullmatch(p) for p in parts):
        reader.problem(root, f"viewBox {raw!r} is not 4 numbers", "svg.viewBox")
        return None
    x, y, w, h = (float(p) for p in parts)
    if w <= 0 or h <= 0:
        reader.problem(root, f"viewBox {raw!r} has no area", "svg.viewBox")
        return None
    return (x, y, w, h)


def _float_attr(reader: _Reader, el: Element, name: str, where: str) -> float | None:
    raw = el.attrs.get(name)
    if raw is None:
        return None
    try:
        v = float(raw)
    except ValueError:
        v = math.nan
    if not math.isfinite(v):
        reader.problem(el, f"{name}={raw!r} is not a number", where)
        return None
    return v


def convert(path: Path, *, convexify: bool = False) -> Converted:
    """Read a namosim SVG scenario into an (unvalidated) ``snamo/1`` dict.

    Raises :class:`ScenarioError` listing every problem of the file it can see.
    """
    source = str(path)
    data = read_limited(Path(path), source)
    root = parse_xml(data, source)
    r = _Reader(Path(path), root)
    if root.tag != "svg":
        raise ScenarioError(source, [Problem("", f"the root element is <{root.tag}>, not <svg>")])
    vb = _viewbox(r)
    if vb is not None:
        mx, my, _, h = vb
        s = 1.0 / _SVG_UNITS_PER_M
        r.to_world = (s, 0.0, 0.0, -s, -mx * s, (my + h) * s)

    # -- namo_config
    configs = [e for e in root.iter() if e.tag == "namo_config"]
    resolution = None
    agents: list[Agent] = []
    if not configs:
        r.problem(
            None,
            "no <namo_config> element: a namosim scenario names its robot (agent_id), goals "
            "(goal_id) and cell_size_cm there",
            "namo_config",
        )
    else:
        cfg = configs[0]
        cell = _float_attr(r, cfg, "cell_size_cm", "namo_config.cell_size_cm")
        if cell is None and "cell_size_cm" not in cfg.attrs:
            r.problem(cfg, "missing attribute cell_size_cm (the grid cell size)", "namo_config")
        elif cell is not None and cell <= 0:
            r.problem(cfg, f"cell_size_cm must be positive (got {cell:g})", "namo_config")
        elif cell is not None:
            resolution = round(cell / _SVG_UNITS_PER_M, 12)
        agents = read_agents(r, cfg)
    multi = len(agents) > 1

    by_id: dict[str, Element] = {}
    for e in root.iter():
        ident = e.attrs.get("id")
        if ident and ident not in by_id:
            by_id[ident] = e

    # -- walls and movable obstacles
    paths = PathMap(keep_rest=False)
    walls: list[dict[str, Any]] = []
    obstacles: list[dict[str, Any]] = []
    special = {a.ident for a in agents if a.ident} | {g for a in agents for g, _ in a.goals}
    for el in _rendered(root):
        kind = _namo_type(el)
        if kind not in ("wall", "movable"):
            continue
        if el.tag not in SHAPES:
            r.problem(el, f'type="{kind}" on a <{el.tag}>, which is not a shape element')
            continue
        if el.attrs.get("id") in special:
            r.problem(el, f'the robot or a goal cannot also be type="{kind}"')
            continue
        parts = r.area_parts(el, kind if kind == "wall" else "movable obstacle")
        if parts is None:
            continue
        ident = el.attrs.get("id") or f"{kind}@line{el.line}"
        if kind == "wall":
            holes = [
                (i, j)
                for i, a in enumerate(parts)
                for j, b in enumerate(parts)
                if i != j and Polygon(a).is_valid and Polygon(a).contains(Polygon(b))
            ]
            if holes:
                i, j = holes[0]
                r.problem(
                    el,
                    f"subpath {j + 1} lies inside subpath {i + 1} (a wall with a hole); "
                    "draw the wall as separate paths without holes",
                )
                continue
            for k, ring in enumerate(parts):
                wid = ident if len(parts) == 1 else f"{ident}#{k + 1}"
                paths.add(f"world.walls[{len(walls)}]", el.label(), el.line)
                walls.append({"id": wid, "polygon": [list(p) for p in ring]})
            continue
        if len(parts) != 1:
            r.problem(el, f"a movable obstacle must be one polygon, this path has {len(parts)}")
            continue
        ring = parts[0]
        reasons = polygon_problems(ring, convex=False)
        if reasons:
            r.problem(el, "; ".join(reasons))
            continue
        depth, at, hull = _concavity(ring)
        if depth > CONVEX_TOL_M:
            if not convexify:
                assert at is not None
                r.problem(
                    el,
                    f"movable obstacles must be convex; this one is concave by {fmt(depth)} m "
                    f"at ({fmt(at[0])}, {fmt(at[1])}) (split it into convex paths, or import "
                    "with convexify=True / --convexify to use its convex hull)",
                )
                continue
            r.warnings.append(
                f"convexify: obstacle {ident!r} was concave by {fmt(depth)} m; replaced by its "
                "convex hull"
            )
        paths.add(f"world.obstacles[{len(obstacles)}]", el.label(), el.line)
        obstacles.append(
            {"id": ident, "class": "movable", "polygon": [list(p) for p in hull], "movable": True}
        )

    # -- robot and goals
    def element_for(ident: str | None, what: str, ref: Element | None) -> Element | None:
        if not ident:
            return None
        el = by_id.get(ident)
        if el is None:
            r.problem(ref, f"{what} {ident!r} named in <namo_config> is not in the file")
            return None
        return el

    def shape_of(el: Element, what: str) -> tuple[Polygon, float] | None:
        shapes = [el]
        if el.tag not in SHAPES:  # a group: its type="shape" child, else its shapes
            inner = [e for e in el.iter() if e is not el and e.tag in SHAPES]
            shapes = [e for e in inner if e.attrs.get("type") == "shape"] or inner
            if not shapes:
                r.problem(el, f"the {what} element has no shape (path) inside it")
                return None
        pts: list[Pt] = []
        for e in shapes:
            parts = r.area_parts(e, what)
            if parts is None:
                return None
            pts.extend(p for ring in parts for p in ring)
        poly = shapely.convex_hull(shapely.MultiPoint(pts))
        if not isinstance(poly, Polygon) or poly.area <= 0.0:
            r.problem(el, f"the {what}'s shape has no area")
            return None
        shape = Polygon(pts) if len(shapes) == 1 and Polygon(pts).is_valid else poly
        angle = 0.0
        if "orientation" in el.attrs and "angle" not in el.attrs:
            r.warnings.append(
                f"{el.label()}: orientation={el.attrs['orientation']!r} is ignored, as namosim "
                "ignores it (the yaw is the angle attribute, in degrees)"
            )
        if "angle" in el.attrs:
            a = _float_attr(r, el, "angle", el.label())
            if a is None:
                return None
            angle = a
        return shape, angle

    cfg_el = configs[0] if configs else None
    robots: list[dict[str, Any]] = []
    for i, agent in enumerate(agents):
        pre = f"robots[{i}]" if multi else "robot"
        robot: dict[str, Any] = {"id": agent.ident} if multi else {}
        rob_el = element_for(agent.ident, "the robot", cfg_el)
        if rob_el is not None:
            got = shape_of(rob_el, "robot")
            if got is not None:
                shape, angle = got
                c = shape.centroid
                cx, cy = float(c.x), float(c.y)
                radius = max(math.dist((cx, cy), p) for p in shape.exterior.coords)
                inscribed = float(shape.exterior.distance(c))
                if inscribed < 0.9 * radius:
                    r.warnings.append(
                        f"the robot shape {rob_el.label()} is not round: its radius is taken as "
                        f"the circumscribed radius {fmt(radius)} m (inscribed {fmt(inscribed)} m)"
                    )
                robot["radius"] = round(radius, 9)
                robot["start"] = [round(cx, 9) + 0.0, round(cy, 9) + 0.0, angle]
                for key in (f"{pre}.start", f"{pre}.radius", pre):
                    paths.add(key, rob_el.label(), rob_el.line)
        if multi:
            paths.add(f"{pre}.id", agent.where, agent.el.line)
        goals: list[list[float]] = []
        for gid, gref in agent.goals:
            gel = element_for(gid, "the goal", gref)
            if gel is None:
                continue
            got = shape_of(gel, "goal")
            if got is None:
                continue
            shape, angle = got
            c = shape.centroid
            paths.add(f"{pre}.goals[{len(goals)}]", gel.label(), gel.line)
            goals.append([round(float(c.x), 9) + 0.0, round(float(c.y), 9) + 0.0, angle])
        robot.update(
            {
                "goals": goals,
                "movable_classes": ["movable"],
                "push_only_classes": ["movable"] if agent.push_only else [],
                "knows": "everything",
            }
        )
        if multi and agent.algorithm != "snamo":
            robot["planner"] = {"algorithm": agent.algorithm}
            paths.add(f"{pre}.planner", agent.where, agent.el.line)
        robots.append(robot)
    coordination = read_coordination(r, agents) if multi else {}
    if r.problems:
        raise ScenarioError(source, r.problems)

    assert vb is not None and resolution is not None
    vb_m = (0.0, 0.0, vb[2] / _SVG_UNITS_PER_M, vb[3] / _SVG_UNITS_PER_M)
    xs = [p[0] for e in (*walls, *obstacles) for p in e["polygon"]]
    ys = [p[1] for e in (*walls, *obstacles) for p in e["polygon"]]
    bounds = [
        round(min([vb_m[0], *xs]), 9) + 0.0,
        round(min([vb_m[1], *ys]), 9) + 0.0,
        round(max([vb_m[2], *xs]), 9) + 0.0,
        round(max([vb_m[3], *ys]), 9) + 0.0,
    ]
    paths.add("world.bounds", "svg.viewBox", root.line)
    paths.add("resolution", "namo_config.cell_size_cm", cfg_el.line if cfg_el else None)
    n_goals = sum(len(rb["goals"]) for rb in robots)
    what = _n(n_goals, "goal")
    if multi:
        what = f"{_n(len(robots), 'robot')}, {what}"
    description = (
        f"Imported from the namosim SVG scenario {Path(path).name} ({_n(len(walls), 'wall')}, "
        f"{_n(len(obstacles), 'movable obstacle')}, {what}). Fully known "
        "world; every "
        "obstacle is of the white-listed class 'movable' and there are no taboo zones, so "
        "the S-NAMO planner plans as NAMO."
    )
    if multi:
        description += (
            " Robots in priority order: "
            + ", ".join(f"{a.ident} ({a.algorithm})" for a in agents)
            + "."
        )
    out: dict[str, Any] = {
        "format": "snamo/1",
        "name": Path(path).stem,
        "description": description,
        "resolution": resolution,
        "world": {"bounds": bounds, "walls": walls, "obstacles": obstacles, "taboo_zones": []},
    }
    if multi:
        out["robots"] = robots
        if coordination:
            out["coordination"] = coordination
            paths.add("coordination", "namo_config", cfg_el.line if cfg_el else None)
    else:
        out["robot"] = robots[0]
    return Converted(out, source, paths, r.warnings, Path(path).parent)


def _n(k: int, what: str) -> str:
    return f"{k} {what}{'' if k == 1 else 's'}"


def looks_like_svg(path: Path, text: str) -> bool:
    """Detector: an ``.svg`` file, or XML whose root element is ``svg``."""
    if path.suffix.lower() == ".svg":
        return True
    head = text[:2048].lstrip()
    return head.startswith("<") and re.search(r"<(?:\w+:)?svg[\s>]", head) is not None
