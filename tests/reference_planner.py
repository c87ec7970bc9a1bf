"""An independent, deliberately simple reference of the one-move NAMO / S-NAMO planner.

Tests only. It shares no code with ``snamo.planners`` or ``snamo.grid``: its own
occupancy grid, its own Dijkstra / A*, its own step checks, its own sensor test.
It takes the robot's knowledge as plain data (:class:`RefWorld`) and enumerates
*every* candidate obstacle, *every* edge action (push, and pull unless the class
is push-only or unknown), *every* push length in grid steps up to the world's
diagonal, and scores each plan ``c0 + c1 + push_cost * c2 + c3`` by the rules
snamo publishes (docs/design.md "Geometry", notes sections 4, 6, 7, 8):

- grid: a cell is blocked when its centre is within ``r + res**2 / (4 r)`` of an
  entity (exact point-to-polygon distance, 0 inside); 8-connected moves of
  cost ``res`` / ``res * sqrt(2)``, no corner cutting;
- an exact end point attaches to the nearest free cell centre within two cells
  whose joining segment keeps the robot disc clear (distance > r - tol); the
  segment is part of the path and of its cost;
- ``q_manip``: edge midpoint moved out along the outward normal by ``r + 1 cm``;
  a push moves the obstacle along the inward normal, a pull along the outward one;
- a step succeeds when the obstacle's footprint shrunk by the contact tolerance,
  swept from before the step to after it (the convex hull of both), meets no
  other entity, the robot's
  swept disc keeps clear of them, and obstacle and robot stay in bounds; the
  first failure ends the push;
- social placement: a placement whose footprint, shrunk by the tolerance, meets
  a taboo zone makes no plan (the push goes on);
- social movability: candidates are the white-listed and the unidentified
  obstacles; for an unidentified one ``c0 + c1 = min`` over observation points
  ``L`` (``q_r`` itself, ``q_manip``, or a free cell) from which the whole
  obstacle fits in the semantic annular sector with the heading that centres it,
  of ``d(q_r, L) + d(L, q_manip)``;
- ``c1`` is planned with the obstacle where it is, ``c3`` with it moved; the
  moved obstacle must not overlap the robot disc at the goal;
- with ``opening_filter``, check-new-opening (notes, section 5, polygon form, with
  its two fixes), written from the notes in :class:`RefOpening`: a placement
  whose move opened nothing makes no plan (the push goes on), unless the step's
  sweep, inflated by ``r``, passes over the goal.

Exhaustive, but evaluated best-first: placements are sorted by the trivially
admissible bound ``c0 + c1 + push_cost * d + |q_sim - q_goal|`` (a path is never
shorter than the straight line) and ``c3`` is searched only while that bound can
still beat the best plan, which keeps it exact and fast enough for small worlds.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely
from shapely.geometry import LineString, MultiPoint, Point, Polygon

#: The published contact tolerance (docs/design.md, "Geometry"), written again here.
TOL = 1e-3
#: Gap between the robot disc and the edge at ``q_manip`` (docs/design.md).
MANIP_CLEARANCE = 0.01
SQRT2 = math.sqrt(2.0)

Vertices = Sequence[tuple[float, float]]
Cell = tuple[int, int]


@dataclass(frozen=True)
class RefObstacle:
    """An obstacle as the robot knows it: ``cls`` None until identified."""

    id: str
    vertices: Vertices
    cls: str | None = None
    blacklisted: bool = False


@dataclass(frozen=True)
class RefSensor:
    min_range: float
    max_range: float
    fov: float  # full opening, radians


@dataclass(frozen=True)
class RefWorld:
    """Everything the reference needs, as plain data."""

    bounds: tuple[float, float, float, float]
    walls: tuple[Vertices, ...]
    obstacles: tuple[RefObstacle, ...]
    taboo: tuple[Vertices, ...]
    movable_classes: frozenset[str]
    push_only_classes: frozenset[str]
    radius: float
    resolution: float
    semantic: RefSensor
    push_cost: float
    step: float
    #: True: S-NAMO (white-list, observation c0, taboo zones); False: plain NAMO.
    social: bool
    #: check-new-opening on (the planners' default): :class:`RefOpening`.
    opening_filter: bool = False


@dataclass(frozen=True)
class RefPlan:
    cost: float = math.inf
    obstacle: str | None = None
    mode: str | None = None
    edge: int | None = None
    distance: float = 0.0
    c01: float = 0.0  # c0 + c1 (or the transit path of a transit-only plan)
    c3: float = 0.0

    @property
    def found(self) -> bool:
        return math.isfinite(self.cost)

    def __str__(self) -> str:
        if not self.found:
            return "RefPlan(none)"
        if self.obstacle is None:
            return f"RefPlan(cost {self.cost:.3f}: transit)"
        return (
            f"RefPlan(cost {self.cost:.3f}: c0+c1 {self.c01:.3f}, {self.mode} {self.obstacle} "
            f"edge {self.edge} {self.distance:.2f} m, c3 {self.c3:.3f})"
        )


def ref_world_of(
    scenario: Any, knowledge: Any, social: bool, opening_filter: bool = False
) -> RefWorld:
    """The plain data of a snamo ``Scenario`` and ``Knowledge`` (read by attribute only)."""
    sem = scenario.robot.semantic
    return RefWorld(
        bounds=tuple(knowledge.bounds),
        walls=tuple(tuple(w.polygon.exterior.coords) for w in knowledge.walls.values()),
        obstacles=tuple(
            RefObstacle(o.id, tuple(o.polygon.exterior.coords), o.cls, o.blacklisted)
            for o in knowledge.obstacles.values()
        ),
        taboo=tuple(tuple(z.polygon.exterior.coords) for z in knowledge.taboo_zones),
        movable_classes=frozenset(knowledge.movable_classes),
        push_only_classes=frozenset(knowledge.push_only_classes),
        radius=scenario.robot.radius,
        resolution=scenario.resolution,
        semantic=RefSensor(sem.min_range, sem.max_range, sem.fov),
        push_cost=scenario.planner.push_cost,
        step=scenario.push_step,
        social=social,
        opening_filter=opening_filter,
    )


def reference_for(
    scenario: Any, knowledge: Any, social: bool, goal: int = 0, opening_filter: bool = False
) -> RefPlan:
    """:func:`reference_plan` from the scenario's start to its goal number ``goal``."""
    world = ref_world_of(scenario, knowledge, social, opening_filter)
    return reference_plan(world, scenario.robot.start.xy, scenario.robot.goals[goal].xy)


# -- grid ------------------------------------------------------------------------------
class RefGrid:
    """Cell centres of the world's bounds; blocked masks are flat bool arrays."""

    def __init__(self, bounds: tuple[float, float, float, float], res: float, radius: float):
        self.xmin, self.ymin, xmax, ymax = bounds
        self.res = res
        self.nx = max(1, math.ceil((xmax - self.xmin) / res - 1e-9))
        self.ny = max(1, math.ceil((ymax - self.ymin) / res - 1e-9))
        ix, iy = np.meshgrid(np.arange(self.nx), np.arange(self.ny))
        self.cx = (self.xmin + (ix.ravel() + 0.5) * res).astype(float)
        self.cy = (self.ymin + (iy.ravel() + 0.5) * res).astype(float)
        self.inflation = radius + res * res / (4.0 * radius)

    def centre(self, i: int) -> tuple[float, float]:
        return (float(self.cx[i]), float(self.cy[i]))

    def blocked_by(self, polygon: Polygon) -> np.ndarray:
        """Cells whose centre lies within the inflation radius of ``polygon``."""
        x0, y0, x1, y1 = polygon.bounds
        m = self.inflation + 1e-9
        near = (self.cx >= x0 - m) & (self.cx <= x1 + m) & (self.cy >= y0 - m) & (self.cy <= y1 + m)
        out = np.zeros(self.cx.shape, dtype=bool)
        idx = np.flatnonzero(near)
        if idx.size:
            d = shapely.distance(shapely.points(self.cx[idx], self.cy[idx]), polygon)
            out[idx[d <= m]] = True
        return out

    def cell_of(self, x: float, y: float) -> Cell:
        ix = min(max(math.floor((x - self.xmin) / self.res), 0), self.nx - 1)
        iy = min(max(math.floor((y - self.ymin) / self.res), 0), self.ny - 1)
        return ix, iy

    def attach(
        self, blocked: np.ndarray, x: float, y: float, clear: Callable[[Point | LineString], bool]
    ) -> tuple[int, float] | None:
        """Nearest free cell centre within two cells whose joining segment is clear.

        Ties (a point on a cell border) go to the cell holding the point (cells are
        half-open, ``[x0, x0 + res)``), then to the smaller ``(ix, iy)``.
        """
        ix, iy = self.cell_of(x, y)
        found: list[tuple[float, bool, int, int, int]] = []
        for jy in range(iy - 2, iy + 3):
            for jx in range(ix - 2, ix + 3):
                if 0 <= jx < self.nx and 0 <= jy < self.ny:
                    i = jy * self.nx + jx
                    if not blocked[i]:
                        d = math.hypot(self.cx[i] - x, self.cy[i] - y)
                        found.append((round(d, 12), (jx, jy) != (ix, iy), jx, jy, i))
        for d, *_, i in sorted(found):
            c = self.centre(i)
            g = Point(x, y) if d < 1e-12 else LineString([(x, y), c])
            if clear(g):
                return i, d
        return None

    def _moves(self, blocked: list[bool], i: int) -> list[tuple[int, float]]:
        nx, ny = self.nx, self.ny
        ix, iy = i % nx, i // nx
        out = []
        free = {}
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            jx, jy = ix + dx, iy + dy
            ok = 0 <= jx < nx and 0 <= jy < ny and not blocked[jy * nx + jx]
            free[dx, dy] = ok
            if ok:
                out.append((jy * nx + jx, 1.0))
        for dx, dy in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
            jx, jy = ix + dx, iy + dy
            if free[dx, 0] and free[0, dy] and not blocked[jy * nx + jx]:
                out.append((jy * nx + jx, SQRT2))
        return out

    def dijkstra(self, blocked: np.ndarray, source: int) -> np.ndarray:
        """Cost (metres) from ``source`` to every cell; inf where unreachable."""
        b = blocked.tolist()
        dist = [math.inf] * len(b)
        if b[source]:
            return np.array(dist)
        dist[source] = 0.0
        heap = [(0.0, source)]
        while heap:
            d, i = heapq.heappop(heap)
            if d > dist[i]:
                continue
            for j, w in self._moves(b, i):
                nd = d + w
                if nd < dist[j]:
                    dist[j] = nd
                    heapq.heappush(heap, (nd, j))
        return np.array(dist) * self.res

    def astar(self, blocked: np.ndarray, source: int, target: int) -> float:
        """Shortest path cost (metres) from ``source`` to ``target``, octile heuristic."""
        b = blocked.tolist()
        if b[source] or b[target]:
            return math.inf
        nx = self.nx
        tx, ty = target % nx, target // nx

        def h(i: int) -> float:
            dx, dy = abs(i % nx - tx), abs(i // nx - ty)
            return max(dx, dy) + (SQRT2 - 1.0) * min(dx, dy)

        g = {source: 0.0}
        heap = [(h(source), 0.0, source)]
        while heap:
            _, d, i = heapq.heappop(heap)
            if i == target:
                return d * self.res
            if d > g[i]:
                continue
            for j, w in self._moves(b, i):
                nd = d + w
                if nd < g.get(j, math.inf):
                    g[j] = nd
                    heapq.heappush(heap, (nd + h(j), nd, j))
        return math.inf


# -- geometry ------------------------------------------------------------------------------
def ccw(vertices: Vertices) -> list[tuple[float, float]]:
    """Open ring, counter-clockwise, closing duplicate dropped."""
    v = [(float(x), float(y)) for x, y in vertices]
    if len(v) > 1 and v[0] == v[-1]:
        v = v[:-1]
    n = len(v)
    area2 = sum(v[i][0] * v[(i + 1) % n][1] - v[(i + 1) % n][0] * v[i][1] for i in range(n))
    return v[::-1] if area2 < 0 else v


def shrink(p: Polygon) -> Polygon:
    return p.buffer(-TOL, join_style="mitre")


def sees_whole(px: np.ndarray, py: np.ndarray, poly: Polygon, s: RefSensor) -> np.ndarray:
    """Does the convex ``poly`` fit the annular sector at each point, turned to centre it?"""
    v = np.asarray(ccw(list(poly.exterior.coords)))
    d_near = shapely.distance(shapely.points(px, py), poly)
    ok = (d_near > 0.0) & (d_near >= s.min_range - 1e-9)
    dx = v[None, :, 0] - px[:, None]
    dy = v[None, :, 1] - py[:, None]
    ok &= np.hypot(dx, dy).max(axis=1) <= s.max_range + 1e-9
    if s.fov < 2.0 * math.pi - 1e-9:
        c = poly.centroid
        mid = np.arctan2(c.y - py, c.x - px)
        rel = np.angle(np.exp(1j * (np.arctan2(dy, dx) - mid[:, None])))
        ok &= rel.max(axis=1) - rel.min(axis=1) <= s.fov + 1e-9
    return ok


# -- check-new-opening ---------------------------------------------------------------------
class RefOpening:
    """check-new-opening (Levihn & Stilman 2011) as the notes state it (section 5).

    ``old`` is the obstacle where it stands, ``others`` every other entity's polygon
    (not inflated), ``goal`` the goal point and ``r`` the robot radius. Called with
    the obstacle's footprint ``new`` after a move, it says whether the move may have
    opened a passage (then ``c3`` is worth searching):

    1. ``old`` grown by ``2r`` contains the goal: yes (it sat on the way to the goal);
    2. ``new`` grown by ``r`` contains the goal: no (it would sit on the goal);
    3. the blocking areas before are the non-empty intersections of ``old`` grown by
       ``2r`` with each polygon of ``others``: none, yes (open space, the filter
       cannot judge);
    4. the blocking areas after, the same with ``new`` grown by ``2r``;
    5. yes when a blocking area before meets no blocking area after (a gap of a
       robot's width opened beside the obstacle), else no.
    """

    def __init__(
        self, old: Polygon, others: Sequence[Polygon], goal: tuple[float, float], r: float
    ) -> None:
        self.others = list(others)
        self.goal = Point(goal)
        self.r = r
        self.sat_on_the_way = old.buffer(2.0 * r).contains(self.goal)
        self.before = self.blocking_areas(old)

    def blocking_areas(self, footprint: Polygon) -> list[shapely.Geometry]:
        grown = footprint.buffer(2.0 * self.r)
        out = []
        for e in self.others:
            part = grown.intersection(e)
            if not part.is_empty:
                out.append(part)
        return out

    def __call__(self, new: Polygon) -> bool:
        if self.sat_on_the_way:
            return True
        if new.buffer(self.r).contains(self.goal):
            return False
        if not self.before:
            return True
        after = self.blocking_areas(new)
        return any(not any(area.intersects(a) for a in after) for area in self.before)


# -- the planner ---------------------------------------------------------------------------
@dataclass
class _Placement:
    bound: float
    order: int
    c01: float
    obstacle: int
    mode: str
    edge: int
    distance: float
    q_sim: tuple[float, float]
    moved: Polygon


def reference_plan(
    world: RefWorld,
    start: tuple[float, float],
    goal: tuple[float, float],
    moves_out: list[_Placement] | None = None,
) -> RefPlan:
    """The cheapest plan moving at most one obstacle, by exhaustive enumeration.

    ``moves_out``: receives every move the enumeration makes (each placement of each
    candidate, with its ``c0 + c1`` and its bound), for the many-move reference
    (tests/reference_many.py), also those that make no plan because the goal stays
    covered, by the moved obstacle or another one (a later move may uncover it)."""
    r, res = world.radius, world.resolution
    grid = RefGrid(world.bounds, res, r)
    walls = [Polygon(v) for v in world.walls]
    obst = [Polygon(o.vertices) for o in world.obstacles]
    entities = np.array(walls + obst, dtype=object)
    n_walls = len(walls)
    masks = [grid.blocked_by(p) for p in entities]
    full = np.logical_or.reduce(masks) if masks else np.zeros(grid.cx.shape, dtype=bool)
    taboo = [Polygon(v) for v in world.taboo] if world.social else []
    xmin, ymin, xmax, ymax = world.bounds

    def clear_of(g: shapely.Geometry, skip: int = -1, extra: Polygon | None = None) -> bool:
        others = [e for i, e in enumerate(entities) if i != skip]
        if extra is not None:
            others.append(extra)
        if not others:
            return True
        return bool(np.all(shapely.distance(np.array(others, dtype=object), g) > r - TOL))

    gp = Point(goal)
    if any(gp.distance(w) <= r - TOL for w in walls):
        return RefPlan()

    best = RefPlan()
    # Transit-only.
    s_att = grid.attach(full, *start, clear_of)
    from_start = grid.dijkstra(full, s_att[0]) if s_att else None
    if s_att and clear_of(gp):
        g_att = grid.attach(full, *goal, clear_of)
        if g_att and from_start is not None:
            c = s_att[1] + from_start[g_att[0]] + g_att[1]
            if math.isfinite(c):
                best = RefPlan(c, c01=c)
    if s_att is None or from_start is None:
        return best
    s_off = s_att[1]

    placements: list[_Placement] = []
    #: moves leaving their obstacle on the goal: first moves only (``moves_out``)
    goal_moves: list[_Placement] = []
    diag = math.hypot(xmax - xmin, ymax - ymin)
    k_max = max(1, int(diag / world.step))
    for io, o in enumerate(world.obstacles):
        j = n_walls + io  # entity index of o
        if o.blacklisted:
            continue
        if world.social and o.cls is not None and o.cls not in world.movable_classes:
            continue
        # the goal stays covered by another entity: no plan, but moves for a many-move
        # plan whose later move uncovers it
        covered = not clear_of(gp, skip=j)
        if covered and moves_out is None:
            continue
        poly = obst[io]
        verts = ccw(list(poly.exterior.coords))
        va = np.asarray(verts)
        observe = world.social and o.cls is None
        pull = o.cls is not None and o.cls not in world.push_only_classes
        opening = None
        if world.opening_filter:
            others = [e for i, e in enumerate(entities) if i != j]
            opening = RefOpening(poly, others, goal, r)
        looks = None
        if observe:
            free = np.flatnonzero(~full)
            ok = sees_whole(grid.cx[free], grid.cy[free], poly, world.semantic)
            looks = free[ok]
        for e in range(len(verts)):
            (ax, ay), (bx, by) = verts[e], verts[(e + 1) % len(verts)]
            ln = math.hypot(bx - ax, by - ay)
            if ln < 1e-9:
                continue
            nx_, ny_ = (by - ay) / ln, -(bx - ax) / ln  # outward normal (CCW)
            off = r + MANIP_CLEARANCE
            qm = ((ax + bx) / 2 + nx_ * off, (ay + by) / 2 + ny_ * off)
            if not (xmin <= qm[0] <= xmax and ymin <= qm[1] <= ymax):
                continue
            if not clear_of(Point(qm), skip=j):
                continue
            m_att = grid.attach(full, *qm, clear_of)
            if m_att is None:
                continue
            c01 = s_off + from_start[m_att[0]] + m_att[1]
            if not math.isfinite(c01):
                continue
            if observe:
                assert looks is not None
                pts = np.array([start, qm])
                direct = sees_whole(pts[:, 0], pts[:, 1], poly, world.semantic).any()
                if not direct:
                    if looks.size == 0:
                        continue
                    from_manip = grid.dijkstra(full, m_att[0])
                    via = s_off + from_start[looks] + from_manip[looks] + m_att[1]
                    c01 = float(via.min())
                    if not math.isfinite(c01):
                        continue
            for mode, (ux, uy) in (("push", (-nx_, -ny_)), ("pull", (nx_, ny_))):
                if mode == "pull" and not pull:
                    continue
                for k in range(1, k_max + 1):
                    d0, d1 = (k - 1) * world.step, k * world.step
                    before = va + (ux * d0, uy * d0)
                    after = va + (ux * d1, uy * d1)
                    # the footprint shrunk by the tolerance, swept (docs/design.md)
                    small = np.asarray(shrink(Polygon(before)).exterior.coords)
                    delta = (ux * world.step, uy * world.step)
                    hull = MultiPoint(np.vstack([small, small + delta])).convex_hull
                    if not clear_hull(hull, entities, j):
                        break
                    ra = (qm[0] + ux * d0, qm[1] + uy * d0)
                    rb = (qm[0] + ux * d1, qm[1] + uy * d1)
                    if not clear_of(LineString([ra, rb]), skip=j):
                        break
                    if not (
                        after[:, 0].min() >= xmin - TOL
                        and after[:, 0].max() <= xmax + TOL
                        and after[:, 1].min() >= ymin - TOL
                        and after[:, 1].max() <= ymax + TOL
                        and xmin <= rb[0] <= xmax
                        and ymin <= rb[1] <= ymax
                    ):
                        break
                    moved = Polygon(after)
                    if any(shrink(moved).intersects(z) for z in taboo):
                        continue  # social placement: no plan here, the push goes on
                    # no plan when it sits on the goal (or another obstacle does)
                    on_goal = covered or moved.distance(gp) < r - TOL
                    if on_goal and moves_out is None:
                        continue  # a move only a many-move plan could use
                    # check-new-opening; the notes' fix: a step whose sweep, grown by
                    # r, passes over the goal is evaluated whatever the filter says
                    if opening is not None and hull.distance(gp) > r and not opening(moved):
                        continue
                    bound = c01 + world.push_cost * d1 + math.dist(rb, goal)
                    p = _Placement(
                        bound, len(placements) + len(goal_moves), c01, io, mode, e, d1, rb, moved
                    )
                    # a first move may leave it on the goal if a later one moves it again
                    (goal_moves if on_goal else placements).append(p)

    placements.sort(key=lambda p: (p.bound, p.order))
    if moves_out is not None:
        moves_out.extend(sorted(placements + goal_moves, key=lambda p: (p.bound, p.order)))
    without: dict[int, np.ndarray] = {}
    for p in placements:
        if p.bound >= best.cost - 1e-12:
            break
        j = n_walls + p.obstacle
        if p.obstacle not in without:
            rest = [m for i, m in enumerate(masks) if i != j]
            without[p.obstacle] = (
                np.logical_or.reduce(rest) if rest else np.zeros(grid.cx.shape, dtype=bool)
            )
        blocked = without[p.obstacle] | grid.blocked_by(p.moved)

        def clear3(g: shapely.Geometry, _j: int = j, _m: Polygon = p.moved) -> bool:
            return clear_of(g, skip=_j, extra=_m)

        a = grid.attach(blocked, *p.q_sim, clear3)
        b = grid.attach(blocked, *goal, clear3)
        if a is None or b is None:
            continue
        c3 = a[1] + grid.astar(blocked, a[0], b[0]) + b[1]
        total = p.c01 + world.push_cost * p.distance + c3
        if total < best.cost:
            best = RefPlan(
                total,
                world.obstacles[p.obstacle].id,
                p.mode,
                p.edge,
                p.distance,
                p.c01,
                c3,
            )
    return best


def clear_hull(hull: Polygon, entities: np.ndarray, skip: int) -> bool:
    """Does the (shrunk) swept hull of the pushed obstacle miss every other entity?"""
    if hull.is_empty:
        return True
    hits = shapely.intersects(entities, hull)
    hits[skip] = False
    return not bool(hits.any())
