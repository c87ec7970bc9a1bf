"""Geometric and semantic checks of a scenario, across entries.

They run on the entries that passed the structural checks of
:mod:`snamo.scenario.schema` (so one file reports all its problems at once)
and return :class:`~snamo.errors.Problem` records without line numbers (the
loader adds them). Contact rule (:data:`snamo.geometry.CONTACT_TOL`): touching
is allowed, overlapping is not.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import Point, Polygon

from snamo.errors import Problem
from snamo.geometry import CONTACT_TOL
from snamo.grid.frame import MAX_CELLS, GridFrame
from snamo.scenario.limits import MAX_OVERLAP_PAIRS, MAX_OVERLAP_PROBLEMS

BoundsT = tuple[float, float, float, float]


@dataclass(frozen=True)
class Entity:
    """A structurally valid polygon entry: ``kind`` is ``wall``, ``obstacle`` or ``taboo zone``."""

    kind: str
    path: str  # e.g. "world.obstacles[1]"
    id: str
    points: tuple[tuple[float, float], ...]


@dataclass
class Parts:
    """The structurally valid pieces of one file (None or absent: failed or missing)."""

    resolution: float | None = None
    bounds: BoundsT | None = None  # explicit bounds, when given and valid
    bounds_given: bool = False  # the file has a bounds key (valid or not)
    walls_complete: bool = True  # every wall passed the structural checks
    walls: list[Entity] = field(default_factory=list)
    obstacles: list[Entity] = field(default_factory=list)
    taboo_zones: list[Entity] = field(default_factory=list)
    ids: list[tuple[str, str]] = field(default_factory=list)  # (path of the id, id), all entries
    robots: list[RobotPart] = field(default_factory=list)
    robot_ids: list[tuple[str, str]] = field(default_factory=list)  # (path of the id, id)
    sensor_ranges: list[tuple[str, float, float]] = field(default_factory=list)  # path, min, max
    #: ``coordination.wait_min`` and ``wait_max`` (defaults filled in), when both are valid.
    wait_range: tuple[int, int] | None = None
    humans: list[HumanPart] = field(default_factory=list)
    human_ids: list[tuple[str, str]] = field(default_factory=list)  # (path of the id, id)
    #: A ``robot:`` file: its one robot is ``robot_0``.
    implicit_robot_id: bool = False


@dataclass
class HumanPart:
    """The structurally valid pieces of one ``humans[i]`` entry."""

    path: str  # "humans[0]"
    label: str  # "person 'h1'"
    radius: float | None = None
    start: tuple[float, float] | None = None
    route: list[tuple[str, tuple[float, float]]] = field(default_factory=list)


@dataclass
class RobotPart:
    """The structurally valid pieces of one robot entry (``robot`` or ``robots[i]``)."""

    path: str  # "robot" or "robots[1]"
    label: str  # how messages name it: "the robot", "robot 'a'"
    radius: float | None = None
    start: tuple[float, float, float] | None = None
    goals: list[tuple[str, tuple[float, float, float]]] = field(default_factory=list)


@dataclass
class CheckResult:
    problems: list[Problem]
    bounds: BoundsT | None  # resolved world bounds (None if they could not be computed)
    polygons: dict[str, Polygon]  # entity path -> polygon, for entities with a valid polygon


def _fmt(v: float) -> str:
    return f"{v:g}"


def _fmt_pt(p: Sequence[float]) -> str:
    return "(" + ", ".join(_fmt(c) for c in p) + ")"


def _fmt_bounds(b: Sequence[float]) -> str:
    return "[" + ", ".join(_fmt(c) for c in b) + "]"


def polygon_problems(points: Sequence[Sequence[float]], *, convex: bool) -> list[str]:
    """Reasons why ``points`` is not an acceptable polygon (empty list: it is).

    Needs at least 3 points, no repeated point (polygons close implicitly),
    non-zero area, no self-intersection; ``convex`` also requires convexity.
    """
    return polygons_problems([points], [convex])[0][0]


def polygons_problems(
    many: Sequence[Sequence[Sequence[float]]], convex: Sequence[bool]
) -> tuple[list[list[str]], list[Polygon | None]]:
    """:func:`polygon_problems` of each point list of ``many`` (``convex[i]`` for the
    i-th), and its polygon where it has none: the shapely work in one vectorised call
    for all of them, so that a file of thousands of polygons is checked in a few ms."""
    out: list[list[str]] = [[] for _ in many]
    todo: list[int] = []
    for k, points in enumerate(many):
        reasons = _point_problems(points)
        if reasons:
            out[k] = reasons
        elif _collinear(points):
            out[k] = ["the polygon has zero area (its points are collinear)"]
        else:
            todo.append(k)
    polys: list[Polygon | None] = [None] * len(many)
    if not todo:
        return out, polys
    coords = np.asarray([p for k in todo for p in many[k]], dtype=float).reshape(-1, 2)
    index = np.repeat(np.arange(len(todo)), [len(many[k]) for k in todo])
    rings = shapely.linearrings(coords, indices=index)
    shapes = shapely.polygons(rings)
    good = shapely.is_valid(shapes) & shapely.is_simple(rings)
    for j, k in enumerate(todo):
        points = many[k]
        if not good[j]:
            reason = shapely.is_valid_reason(shapes[j])
            m = re.search(r"\[([-0-9.eE+]+) ([-0-9.eE+]+)\]", reason)
            at = f" at {_fmt_pt((float(m.group(1)), float(m.group(2))))}" if m else ""
            out[k] = [f"the polygon intersects itself{at} (its edges must not cross or touch)"]
            continue
        if convex[k]:
            reflex = _reflex_vertex(points)
            if reflex is not None:
                out[k] = [
                    f"obstacles must be convex, this polygon is concave at point {reflex} "
                    f"{_fmt_pt(points[reflex])} (split it into convex obstacles)"
                ]
                continue
        polys[k] = shapes[j]
    return out, polys


def _point_problems(points: Sequence[Sequence[float]]) -> list[str]:
    """Too few points, or repeated points (at most five listed)."""
    n = len(points)
    if n < 3:
        return [f"a polygon needs at least 3 points, got {n}"]
    reasons: list[str] = []
    first_at: dict[tuple[float, float], int] = {}
    for j, (x, y) in enumerate(points):
        key = (round(float(x), 9) + 0.0, round(float(y), 9) + 0.0)
        i = first_at.setdefault(key, j)
        if i == j:
            continue
        if i == 0 and j == n - 1:
            reasons.append(
                f"the last point repeats the first {_fmt_pt(points[0])}; "
                "polygons are closed implicitly, drop the last point"
            )
        else:
            what = "the previous point" if j == i + 1 else f"point {i}"
            reasons.append(f"point {j} {_fmt_pt(points[j])} repeats {what}")
    if len(reasons) > 5:  # one polygon, one short message
        return [*reasons[:5], f"and {len(reasons) - 5:,} more repeated points"]
    return reasons


def _collinear(points: Sequence[Sequence[float]]) -> bool:
    """All points on one line (relative tolerance)."""
    x0, y0 = points[0]
    far = max(points, key=lambda p: math.dist(p, points[0]))
    dx, dy = far[0] - x0, far[1] - y0
    scale = math.hypot(dx, dy)
    if scale == 0.0:
        return True
    return all(abs(dx * (y - y0) - dy * (x - x0)) <= 1e-9 * scale * scale for x, y in points)


def _reflex_vertex(points: Sequence[Sequence[float]]) -> int | None:
    """Index of a vertex turning against the polygon's orientation, or None if convex."""
    n = len(points)
    area2 = sum(
        points[i][0] * points[(i + 1) % n][1] - points[(i + 1) % n][0] * points[i][1]
        for i in range(n)
    )
    orient = 1.0 if area2 > 0 else -1.0
    for i in range(n):
        ax, ay = points[i - 1]
        bx, by = points[i]
        cx, cy = points[(i + 1) % n]
        e1x, e1y, e2x, e2y = bx - ax, by - ay, cx - bx, cy - by
        cross = e1x * e2y - e1y * e2x
        if orient * cross < -1e-9 * math.hypot(e1x, e1y) * math.hypot(e2x, e2y):
            return i
    return None


def check_ids(ids: Sequence[tuple[str, str]]) -> list[Problem]:
    """Ids must be unique across walls, obstacles and taboo zones."""
    first: dict[str, str] = {}
    out: list[Problem] = []
    for path, ident in ids:
        if ident in first:
            out.append(Problem(path, f"duplicate id {ident!r} (already used by {first[ident]})"))
        else:
            first[ident] = path.removesuffix(".id")
    return out


def default_bounds(parts: Parts) -> BoundsT | None:
    """Bounding box of the walls; with no walls, of every entity and robot pose, grown by
    the largest robot radius. None when there is nothing to bound."""
    if parts.walls:
        pts = [p for w in parts.walls for p in w.points]
        grow = 0.0
    else:
        pts = [p for e in (*parts.obstacles, *parts.taboo_zones) for p in e.points]
        for r in parts.robots:
            if r.start is not None:
                pts.append(r.start[:2])
            pts.extend(g[:2] for _, g in r.goals)
        grow = max((r.radius or 0.0 for r in parts.robots), default=0.0)
    if not pts:
        return None
    xs = [p[0] for p in pts]
    ys = [p[1] for p in pts]
    return (min(xs) - grow, min(ys) - grow, max(xs) + grow, max(ys) + grow)


def nice_resolution(bounds: BoundsT, max_cells: int = MAX_CELLS) -> float:
    """The finest "nice" resolution (1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6 or 8 x 10^k) whose grid
    over ``bounds`` fits in ``max_cells``."""
    w = max(bounds[2] - bounds[0], 1e-12)
    h = max(bounds[3] - bounds[1], 1e-12)
    r0 = math.sqrt(w * h / max_cells)
    k = math.floor(math.log10(r0)) - 1
    while True:
        for m in (1.0, 1.2, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0):
            r = float(f"{m * 10.0**k:.12g}")
            if GridFrame.cells_for(bounds, r) <= max_cells:
                return r
        k += 1


class _Near:
    """Which of some entities a robot disc overlaps, through a spatial index."""

    def __init__(self, entities: Sequence[Entity], polys: dict[str, Polygon]) -> None:
        self.entities = [e for e in entities if e.path in polys]
        self.polys = [polys[e.path] for e in self.entities]
        self.tree = shapely.STRtree(self.polys)

    def hits(self, xy: tuple[float, float], radius: float) -> list[tuple[Entity, float]]:
        """Entities the disc at ``xy`` overlaps (distance to centre < radius - CONTACT_TOL)."""
        reach = radius - CONTACT_TOL
        if reach <= 0 or not self.entities:
            return []
        pt = Point(xy)
        out = []
        for i in sorted(int(k) for k in self.tree.query(pt, "dwithin", distance=reach)):
            d = float(shapely.distance(pt, self.polys[i]))
            if d < reach:
                out.append((self.entities[i], d))
        return out

    def hits_many(
        self, points: Sequence[tuple[float, float]], radius: float
    ) -> list[list[tuple[Entity, float]]]:
        """:meth:`hits` of each point, in one vectorised query (many goals stay cheap)."""
        out: list[list[tuple[Entity, float]]] = [[] for _ in points]
        reach = radius - CONTACT_TOL
        if reach <= 0 or not self.entities or not points:
            return out
        pts = shapely.points(np.asarray(points, dtype=np.float64))
        a, b = self.tree.query(pts, "dwithin", distance=reach)
        order = np.lexsort((b, a))
        a, b = a[order], b[order]
        d = shapely.distance(pts[a], np.asarray(self.polys, dtype=object)[b])
        for i, k, dist in zip(a.tolist(), b.tolist(), d.tolist(), strict=True):
            if dist < reach:
                out[i].append((self.entities[k], float(dist)))
        return out


def _hit_text(e: Entity, d: float) -> str:
    where = "its centre is inside it" if d == 0.0 else f"its centre is {d:.3g} m from it"
    return f"{e.kind} {e.id!r} ({e.path}): {where}"


def _inside(xy: Sequence[float], b: BoundsT) -> bool:
    t = CONTACT_TOL
    return b[0] - t <= xy[0] <= b[2] + t and b[1] - t <= xy[1] <= b[3] + t


def _overlaps(
    obstacles: Sequence[Entity], walls: Sequence[Entity], polys: dict[str, Polygon]
) -> list[Problem]:
    """Obstacles overlapping a wall or another obstacle (each obstacle pair once, at the
    later obstacle), at most :data:`MAX_OVERLAP_PROBLEMS` of them.

    Near-linear: an STRtree gives the pairs whose polygons meet, a few obstacles at a
    time, and the overlap areas are computed in vectorised batches, in order, until
    enough problems are found. More than :data:`MAX_OVERLAP_PAIRS` meeting pairs
    (touching is allowed, so a valid file may have some) are refused as too many.
    """
    if not obstacles:
        return []
    others = [*walls, *obstacles]
    nw = len(walls)
    tree = shapely.STRtree([polys[e.path] for e in others])
    mine = np.array([polys[o.path] for o in obstacles], dtype=object)
    theirs = np.array([polys[e.path] for e in others], dtype=object)
    out: list[Problem] = []
    seen = 0
    for start in range(0, len(obstacles), 64):
        a, b = tree.query(mine[start : start + 64], predicate="intersects")
        j = a + start
        keep = (b < nw) | (b - nw < j)  # each obstacle pair once, at the later one
        j, b = j[keep], b[keep]
        seen += len(j)
        if seen > MAX_OVERLAP_PAIRS:
            out.append(
                Problem(
                    "world.obstacles",
                    f"more than {MAX_OVERLAP_PAIRS:,} pairs of obstacles and walls meet: too "
                    "many to check for overlaps (are the obstacles piled on each other?)",
                )
            )
            return out
        order = np.lexsort((b, j))
        j, b = j[order], b[order]
        for s0 in range(0, len(j), 4096):
            jj, bb = j[s0 : s0 + 4096], b[s0 : s0 + 4096]
            areas = shapely.area(shapely.intersection(mine[jj], theirs[bb]))
            for i in np.flatnonzero(areas > CONTACT_TOL**2):
                o, other = obstacles[int(jj[i])], others[int(bb[i])]
                if len(out) == MAX_OVERLAP_PROBLEMS:
                    out.append(
                        Problem(
                            "world.obstacles",
                            f"more than {MAX_OVERLAP_PROBLEMS} obstacles overlap others: only "
                            "the first are listed",
                        )
                    )
                    return out
                out.append(
                    Problem(
                        f"{o.path}.polygon",
                        f"obstacle {o.id!r} overlaps {other.kind} {other.id!r} ({other.path}) "
                        f"by {float(areas[i]):.3g} m² (touching is allowed, overlapping is not)",
                    )
                )
    return out


def _outside(
    obstacles: Sequence[Entity], bounds: BoundsT, polys: dict[str, Polygon]
) -> list[Problem]:
    """Obstacles not entirely inside the world bounds (the grid and the simulator end there)."""
    out = []
    for o in obstacles:
        x0, y0, x1, y1 = polys[o.path].bounds
        if _inside((x0, y0), bounds) and _inside((x1, y1), bounds):
            continue
        how = (
            "entirely"
            if x1 < bounds[0] or x0 > bounds[2] or y1 < bounds[1] or y0 > bounds[3]
            else "partly"
        )
        out.append(
            Problem(
                f"{o.path}.polygon",
                f"obstacle {o.id!r} is {how} outside the world bounds {_fmt_bounds(bounds)} "
                f"(its bounding box is {_fmt_bounds((x0, y0, x1, y1))}); move it inside or "
                "give world.bounds that contain it",
            )
        )
    return out


def _radius_problems(robots: Sequence[RobotPart], resolution: float) -> list[Problem]:
    """A robot smaller than a grid cell: the grid cannot represent it (nor inflate by it)."""
    return [
        Problem(
            f"{r.path}.radius",
            f"{r.label}'s radius ({_fmt(r.radius)} m) is below the grid resolution "
            f"({_fmt(resolution)} m): the grid cannot represent the robot; give a radius of at "
            f"least {_fmt(resolution)} m, or a finer resolution",
        )
        for r in robots
        if r.radius is not None and r.radius < resolution
    ]


def check_robot_ids(ids: Sequence[tuple[str, str]]) -> list[Problem]:
    """Robot ids must be unique among the robots."""
    first: dict[str, str] = {}
    out: list[Problem] = []
    for path, ident in ids:
        if ident in first:
            out.append(
                Problem(path, f"duplicate robot id {ident!r} (already used by {first[ident]})")
            )
        else:
            first[ident] = path.removesuffix(".id")
    return out


def _robot_problems(
    robot: RobotPart, bounds: BoundsT | None, near_all: _Near, near_walls: _Near
) -> list[Problem]:
    """One robot's start (in a wall or an obstacle, out of bounds) and goals (in a wall,
    out of bounds)."""
    out: list[Problem] = []
    r, who = robot.radius, robot.label
    if robot.start is not None:
        spath = f"{robot.path}.start"
        sxy = (robot.start[0], robot.start[1])
        if r is not None:
            for e, d in near_all.hits(sxy, r):
                out.append(
                    Problem(
                        spath,
                        f"{who} (radius {_fmt(r)}) at its start {_fmt_pt(sxy)} collides "
                        f"with {_hit_text(e, d)}",
                    )
                )
        if bounds is not None and not _inside(sxy, bounds):
            out.append(
                Problem(
                    spath,
                    f"the start {_fmt_pt(sxy)} is outside the world bounds {_fmt_bounds(bounds)}",
                )
            )
    goal_hits = (
        near_walls.hits_many([(g[0], g[1]) for _, g in robot.goals], r)
        if r is not None
        else [[] for _ in robot.goals]
    )
    for (gpath, g), hits in zip(robot.goals, goal_hits, strict=True):
        gxy = (g[0], g[1])
        if r is not None:
            for e, d in hits:
                out.append(
                    Problem(
                        gpath,
                        f"{who} (radius {_fmt(r)}) at the goal {_fmt_pt(gxy)} would overlap "
                        f"{_hit_text(e, d)}",
                    )
                )
        if bounds is not None and not _inside(gxy, bounds):
            out.append(
                Problem(
                    gpath,
                    f"the goal {_fmt_pt(gxy)} is outside the world bounds {_fmt_bounds(bounds)}",
                )
            )
    return out


def _robots_overlap(robots: Sequence[RobotPart]) -> list[Problem]:
    """Robots whose discs overlap at their starts (reported at the later robot of a pair)."""
    placed = [
        (r, (r.start[0], r.start[1]), r.radius)
        for r in robots
        if r.start is not None and r.radius is not None
    ]
    if len(placed) < 2:
        return []
    pts = [Point(xy) for _, xy, _ in placed]
    tree = shapely.STRtree(pts)
    reach = 2 * max(radius for _, _, radius in placed)
    out: list[Problem] = []
    for j, (b, bxy, br) in enumerate(placed):
        near = sorted(int(k) for k in tree.query(pts[j], "dwithin", distance=reach))
        for i in (k for k in near if k < j):
            a, axy, ar = placed[i]
            d = math.dist(axy, bxy)
            if d < ar + br - CONTACT_TOL:
                out.append(
                    Problem(
                        f"{b.path}.start",
                        f"{b.label} (radius {_fmt(br)}) at its start {_fmt_pt(bxy)} overlaps "
                        f"{a.label} ({a.path}, radius {_fmt(ar)}) at its start {_fmt_pt(axy)}: "
                        f"the centres are {d:.3g} m apart, less than the sum of the radii "
                        "(touching is allowed, overlapping is not)",
                    )
                )
    return out


def _disc_inside(xy: Sequence[float], r: float, b: BoundsT) -> bool:
    """Is the disc of radius ``r`` at ``xy`` inside the bounds (touching allowed)?"""
    t = CONTACT_TOL
    return b[0] + r - t <= xy[0] <= b[2] - r + t and b[1] + r - t <= xy[1] <= b[3] - r + t


def _human_problems(
    h: HumanPart,
    bounds: BoundsT | None,
    near_all: _Near,
    near_walls: _Near,
    robots: Sequence[RobotPart],
) -> list[Problem]:
    """One person's start (in a wall or an obstacle, on a robot, out of bounds) and
    waypoints (in a wall, out of bounds: a waypoint on an obstacle is allowed, the
    obstacle may be moved away)."""
    out: list[Problem] = []
    r, who = h.radius, h.label
    if h.start is not None:
        spath = f"{h.path}.start"
        if r is not None:
            for e, d in near_all.hits(h.start, r):
                out.append(
                    Problem(
                        spath,
                        f"{who} (radius {_fmt(r)}) at its start {_fmt_pt(h.start)} stands in "
                        f"{_hit_text(e, d)}",
                    )
                )
            for rb in robots:
                if rb.start is None or rb.radius is None:
                    continue
                d = math.dist(h.start, rb.start[:2])
                if d < r + rb.radius - CONTACT_TOL:
                    out.append(
                        Problem(
                            spath,
                            f"{who} (radius {_fmt(r)}) at its start {_fmt_pt(h.start)} overlaps "
                            f"{rb.label} ({rb.path}, radius {_fmt(rb.radius)}) at its start "
                            f"{_fmt_pt(rb.start[:2])}: the centres are {d:.3g} m apart",
                        )
                    )
        if bounds is not None and not _disc_inside(h.start, r or 0.0, bounds):
            out.append(
                Problem(
                    spath,
                    f"{who} (radius {_fmt(r or 0.0)}) at its start {_fmt_pt(h.start)} is not "
                    f"inside the world bounds {_fmt_bounds(bounds)} (a person's disc must fit "
                    "inside them)",
                )
            )
    hits = (
        near_walls.hits_many([p for _, p in h.route], r) if r is not None else [[] for _ in h.route]
    )
    prev = h.start
    for wpath, p in h.route:
        if prev is not None and r is not None and prev != p:
            seg = shapely.linestrings([prev, p])
            near = (
                sorted(int(k) for k in near_walls.tree.query(seg, "dwithin", r - CONTACT_TOL))
                if near_walls.entities and r > CONTACT_TOL
                else []
            )
            if near:
                e = near_walls.entities[near[0]]
                out.append(
                    Problem(
                        wpath,
                        f"{who} (radius {_fmt(r)}) cannot walk straight from "
                        f"{_fmt_pt(prev)} to the waypoint {_fmt_pt(p)}: the way crosses "
                        f"wall {e.id!r} ({e.path}); people walk straight between "
                        "waypoints, so add waypoints around it (through a door)",
                    )
                )
        prev = p
    for (wpath, p), wall_hits in zip(h.route, hits, strict=True):
        for e, d in wall_hits:
            out.append(
                Problem(
                    wpath,
                    f"{who} (radius {_fmt(r)}) cannot stand at the waypoint {_fmt_pt(p)}: it "
                    f"would overlap {_hit_text(e, d)}",
                )
            )
        if bounds is not None and not _disc_inside(p, r or 0.0, bounds):
            out.append(
                Problem(
                    wpath,
                    f"{who} (radius {_fmt(r or 0.0)}) at the waypoint {_fmt_pt(p)} is not "
                    f"inside the world bounds {_fmt_bounds(bounds)} (a person's disc must fit "
                    "inside them)",
                )
            )
    return out


def _humans_overlap(humans: Sequence[HumanPart]) -> list[Problem]:
    """People whose discs overlap at their starts (reported at the later person)."""
    placed = [h for h in humans if h.start is not None and h.radius is not None]
    out: list[Problem] = []
    if len(placed) < 2:
        return out
    pts = [Point(h.start) for h in placed]
    tree = shapely.STRtree(pts)
    reach = 2 * max(h.radius for h in placed if h.radius is not None)
    for j, b in enumerate(placed):
        near = sorted(int(k) for k in tree.query(pts[j], "dwithin", distance=reach))
        for a in (placed[k] for k in near if k < j):
            assert a.start is not None and b.start is not None
            assert a.radius is not None and b.radius is not None
            d = math.dist(a.start, b.start)
            if d < a.radius + b.radius - CONTACT_TOL:
                out.append(
                    Problem(
                        f"{b.path}.start",
                        f"{b.label} (radius {_fmt(b.radius)}) at its start {_fmt_pt(b.start)} "
                        f"overlaps {a.label} ({a.path}, radius {_fmt(a.radius)}) at "
                        f"{_fmt_pt(a.start)}: the centres are {d:.3g} m apart, less than the "
                        "sum of the radii",
                    )
                )
    return out


def check_human_ids(
    ids: Sequence[tuple[str, str]], robot_ids: Sequence[tuple[str, str]]
) -> list[Problem]:
    """Person ids are unique among the people and differ from every robot id (both name
    things in the trace, the report and the ROS topics)."""
    first: dict[str, str] = {ident: path.removesuffix(".id") for path, ident in robot_ids}
    robots = set(first)
    out: list[Problem] = []
    for path, ident in ids:
        if ident in first:
            what = "a robot id" if ident in robots else "a person id"
            out.append(
                Problem(path, f"duplicate person id {ident!r} (already {what}: {first[ident]})")
            )
        else:
            first[ident] = path.removesuffix(".id")
    return out


def check_geometry(parts: Parts) -> CheckResult:
    """Every cross-entry check on the valid parts; see the module docstring."""
    problems: list[Problem] = check_ids(parts.ids)
    for path, lo, hi in parts.sensor_ranges:
        if lo >= hi:
            problems.append(
                Problem(
                    f"{path}.min_range",
                    f"min_range ({_fmt(lo)}) must be less than max_range ({_fmt(hi)})",
                )
            )
    polys: dict[str, Polygon] = {}
    entries = (*parts.walls, *parts.obstacles, *parts.taboo_zones)
    reasons, shapes = polygons_problems(
        [e.points for e in entries], [e.kind == "obstacle" for e in entries]
    )
    for e, why, shape in zip(entries, reasons, shapes, strict=True):
        problems.extend(Problem(f"{e.path}.polygon", r) for r in why)
        if shape is not None:
            polys[e.path] = shape

    walls = [w for w in parts.walls if w.path in polys]
    obstacles = [o for o in parts.obstacles if o.path in polys]
    problems.extend(_overlaps(obstacles, walls, polys))

    if parts.bounds_given:
        bounds = parts.bounds
    elif parts.walls_complete or not parts.walls:
        bounds = default_bounds(parts)
    else:
        bounds = None  # a default from an incomplete set of walls would mislead

    if bounds is not None:
        problems.extend(_outside(obstacles, bounds, polys))
    if parts.resolution is not None:
        problems.extend(_radius_problems(parts.robots, parts.resolution))

    near_all = _Near(walls + obstacles, polys)
    near_walls = _Near(walls, polys)
    for robot in parts.robots:
        problems.extend(_robot_problems(robot, bounds, near_all, near_walls))
    problems.extend(_robots_overlap(parts.robots))
    problems.extend(check_robot_ids(parts.robot_ids))
    for h in parts.humans:
        problems.extend(_human_problems(h, bounds, near_all, near_walls, parts.robots))
    problems.extend(_humans_overlap(parts.humans))
    rids = [("robot.id", "robot_0")] if parts.implicit_robot_id else parts.robot_ids
    problems.extend(check_human_ids(parts.human_ids, rids))
    if parts.wait_range is not None and parts.wait_range[0] > parts.wait_range[1]:
        lo, hi = parts.wait_range
        problems.append(
            Problem(
                "coordination.wait_min",
                f"wait_min ({lo}) must not exceed wait_max ({hi}): a robot waits a random "
                "number of steps between the two",
            )
        )

    if bounds is not None and parts.resolution is not None:
        cells = GridFrame.cells_for(bounds, parts.resolution)
        if cells > MAX_CELLS:
            w, h = bounds[2] - bounds[0], bounds[3] - bounds[1]
            nice = nice_resolution(bounds)
            problems.append(
                Problem(
                    "resolution",
                    f"a {_fmt(w)} m x {_fmt(h)} m world at resolution {_fmt(parts.resolution)} "
                    f"needs {cells:,} grid cells, more than the limit of {MAX_CELLS:,}; "
                    f"use resolution: {_fmt(nice)} or coarser",
                )
            )
    return CheckResult(problems, bounds, polys)
