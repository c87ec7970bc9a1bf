"""People-aware planning (issue 22, items 2, 3 and 5): plan around the people the robot
has seen, as the paper's *social action planning* asks ("all robot actions are in
themselves as safe and comfortable for humans as possible").

:class:`PeopleAware` wraps a planner. When the knowledge holds seen people
(``Knowledge.humans``) and the planner setting ``humans`` is on (the default), a call

1. predicts each person's motion over ``human_horizon_s`` (:mod:`snamo.people.predict`);
2. plans in a *planning copy* of the knowledge where each person's body is an unmovable
   disc (``human:<id>``: every exact check and the grid keep the robot, and any pushed
   obstacle's sweep, off it) and where each person's personal space (the one definition,
   :mod:`snamo.people.proxemics`) and predicted path are *temporary taboo zones*
   (``personal:<id>``, ``personal:<id>:path``): the planner's own placement rule (the
   same :class:`~snamo.planners.social.TabooLayer` test, not a copy) then forbids any
   push that would leave an obstacle in someone's space or on their way, and a push
   whose sweep crosses a predicted path is re-planned with that path as a hard disc;
3. re-routes the plan's transit legs on the same grid with the people's cost layer
   (:mod:`snamo.grid.kernels.proxemics`: the asymmetric personal-space cost, larger in
   front of a person; only this layer changes when people move, the world is not
   rasterised again), first with everyone's personal space closed to the robot, then,
   when a leg has no way around someone, through it: the plan then names them in
   ``Plan.blocked_by`` and the executor waits, or asks them to let it pass, before it
   enters their space (:mod:`snamo.sim.people_guard`);
4. when nothing gets through because a person's body closes the only passage, plans
   as if they were not there (the zones kept) and names them in ``blocked_by``.

With ``humans=false`` the wrapper is a pass-through: the planner plans as without
people (the executor still never lets the robot touch one).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely
import shapely.affinity
from shapely.geometry import Point, Polygon
from shapely.geometry.base import BaseGeometry

from snamo.geometry import CONTACT_TOL, Pose
from snamo.grid.kernels.proxemics import paint_kernel
from snamo.people import proxemics
from snamo.people.predict import Prediction, predict
from snamo.planners import pass_clear
from snamo.planners.plan import Component, Kind, Plan
from snamo.planners.transit import transit_paying
from snamo.world.knowledge import (
    PERSON_PREFIX,
    PERSONAL_ZONE_PREFIX,
    Knowledge,
    KnownObstacle,
)
from snamo.world.world import TabooZone

if TYPE_CHECKING:
    from snamo.planners import Planner
    from snamo.planners.config import PlannerConfig

#: Gap kept between the robot and a person's body in the planning copy (metres): one
#: execution step of a person walking at 1 m/s is about this (0.1 s at 0.5 m/s).
BODY_MARGIN = 0.05
#: Gap kept outside the personal space of a person standing in the way for good
#: (:attr:`PeopleAware.closed`), metres: the robot passes by at the border, not on it.
CLOSED_MARGIN = 0.05
#: Predicted positions painted into the cost layer, every this many seconds.
PAINT_EVERY_S = 1.0


# ----------------------------------------------------------------------------------------
# The personal space of a person: snamo.people.proxemics, THE one definition
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Space:
    """How big personal space is (the scenario's ``people`` settings)."""

    personal_space_m: float = proxemics.DEFAULT_PERSONAL_SPACE_M
    front_time_s: float = proxemics.DEFAULT_FRONT_TIME_S

    @classmethod
    def of(cls, scenario: Any) -> Space:
        people = getattr(scenario, "people", None)
        return cls(
            float(getattr(people, "personal_space_m", proxemics.DEFAULT_PERSONAL_SPACE_M)),
            float(getattr(people, "front_time_s", proxemics.DEFAULT_FRONT_TIME_S)),
        )

    def rows(self, people: list[Any], grow: float) -> np.ndarray:
        """``(k, 7)`` rows (x, y, hx, hy, radius, base, lobe) of the spaces of ``people``
        (anything with ``position``, ``velocity``, ``radius``) for the kernel
        (:func:`~snamo.grid.kernels.proxemics.paint_kernel`), grown by ``grow`` (the
        robot's radius: a row then holds the robot's *centre* out)."""
        out = np.empty((len(people), 7), np.float64)
        for i, h in enumerate(people):
            x, y = h.position
            vx, vy = h.velocity
            speed = math.hypot(vx, vy)
            moving = speed >= proxemics.STANDING_SPEED
            hx, hy = (vx / speed, vy / speed) if moving else (1.0, 0.0)
            lobe = self.front_time_s * speed if moving else 0.0
            out[i] = (x, y, hx, hy, h.radius, self.personal_space_m + grow, lobe)
        return out

    def polygon(self, h: Any) -> Polygon:
        return proxemics.personal_space_polygon(h, self.personal_space_m, self.front_time_s)

    def intrudes(self, xy: tuple[float, float], robot_radius: float, h: Any) -> bool:
        return proxemics.personal_space_intrusion(
            xy, robot_radius, h, self.personal_space_m, self.front_time_s
        )


def inside(rows: np.ndarray, x: np.ndarray, y: np.ndarray, slack: float = 0.0) -> np.ndarray:
    """``(k, n)``: is each point (a robot centre) inside each row's (grown) space, less
    ``slack``? The kernel's formula (:func:`snamo.grid.kernels.proxemics._px_reach`)."""
    dx = x[None, :] - rows[:, 0:1]
    dy = y[None, :] - rows[:, 1:2]
    d = np.hypot(dx, dy)
    c = np.where(d > 0, (dx * rows[:, 2:3] + dy * rows[:, 3:4]) / np.maximum(d, 1e-12), 0.0)
    reach = rows[:, 5:6] + rows[:, 6:7] * np.maximum(c, 0.0) ** 2
    return d - rows[:, 4:5] < reach - slack


@dataclass(frozen=True)
class At:
    """A person-like at another place (a predicted position)."""

    position: tuple[float, float]
    velocity: tuple[float, float]
    radius: float


def ahead_of(preds: list[Prediction], every_s: float) -> list[At]:
    """The predicted positions of the walking ``preds``, every ``every_s`` seconds."""
    out = []
    for p in preds:
        if p.heading is None:
            continue
        t = every_s
        while t <= float(p.times[-1]) + 1e-9:
            out.append(At(p.at(t), p.velocity, p.radius))
            t += every_s
    return out


# ----------------------------------------------------------------------------------------
# The people's layer of the grid
# ----------------------------------------------------------------------------------------


class PeopleLayer:
    """The people's cost layer (float32) and the cells inside their personal space
    (int16), on the planner's grid frame; painted in windows, cleared in the last ones."""

    def __init__(self, frame: Any) -> None:
        self.frame = frame
        self.cost = np.zeros(frame.shape, np.float32)
        self.inside = np.zeros(frame.shape, np.int16)
        self._scratch = np.zeros(frame.shape, np.int16)  # marks of predicted spaces
        self._windows: list[tuple[int, int, int, int]] = []

    def paint(self, now: np.ndarray, ahead: np.ndarray, peak: float) -> None:
        """Paint the spaces ``now`` (cost and inside marks) and ``ahead`` (predicted
        positions: half the cost, no marks), after clearing what was painted last."""
        for ix0, iy0, ix1, iy1 in self._windows:
            self.cost[iy0:iy1, ix0:ix1] = 0.0
            self.inside[iy0:iy1, ix0:ix1] = 0
        f = self.frame
        self._windows = []
        for rows, target, w in ((ahead, self._scratch, 0.5 * peak), (now, self.inside, peak)):
            if len(rows) == 0:
                continue
            win = paint_kernel(
                self.cost, target, f.xmin, f.ymin, f.resolution,
                np.ascontiguousarray(rows, dtype=np.float64), float(w),
            )  # fmt: skip
            if win[2] > win[0]:
                self._windows.append((int(win[0]), int(win[1]), int(win[2]), int(win[3])))


class PeopleTerm:
    """People in the planner's action evaluation (``human_actions``; the planner calls
    it for each simulated push, :attr:`snamo.planners.wu_levihn.WuLevihnPlanner.
    people_term`): a push leg costs what a transit move pays on the people's layer
    (its length times the mean layer value along it, as
    :func:`~snamo.planners.transit.transit_paying` charges, times ``push_cost``) plus the
    layer value where the approach ends (the robot must stand there); a push whose
    obstacle sweep crosses someone's personal space now or a walker's predicted track
    is not allowed (inf)."""

    def __init__(self, layer: PeopleLayer, keep_out: BaseGeometry | None, push_cost: float) -> None:
        self.layer = layer
        self.keep_out = keep_out
        if keep_out is not None:
            shapely.prepare(keep_out)
            self._box = keep_out.bounds
        self.push_cost = push_cost

    def _at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        f = self.layer.frame
        ix = np.clip(((x - f.xmin) / f.resolution).astype(np.int64), 0, f.nx - 1)
        iy = np.clip(((y - f.ymin) / f.resolution).astype(np.int64), 0, f.ny - 1)
        return self.layer.cost[iy, ix].astype(np.float64)  # type: ignore[no-any-return]

    def __call__(
        self, ax: float, ay: float, bx: float, by: float, verts: np.ndarray, dx: float, dy: float
    ) -> float:
        if self.keep_out is not None:
            vx0, vy0 = verts.min(axis=0)
            vx1, vy1 = verts.max(axis=0)
            x0, y0, x1, y1 = self._box
            if (
                min(vx0, vx0 + dx) <= x1 and max(vx1, vx1 + dx) >= x0
                and min(vy0, vy0 + dy) <= y1 and max(vy1, vy1 + dy) >= y0
            ):  # fmt: skip
                both = np.vstack([verts, verts + (dx, dy)])
                if shapely.intersects(shapely.multipoints(both).convex_hull, self.keep_out):
                    return math.inf
        d = math.hypot(bx - ax, by - ay)
        n = max(2, math.ceil(d / self.layer.frame.resolution) + 1)
        t = np.linspace(0.0, 1.0, n)
        along = self._at(ax + (bx - ax) * t, ay + (by - ay) * t)
        return float(self.push_cost * d * along.mean() + along[0])


# ----------------------------------------------------------------------------------------
# The wrapper
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PeopleView:
    """What one call knew of people: their predictions (for the executor's re-plan
    check) and the personal-space rows the robot's centre stays out of."""

    predictions: tuple[Prediction, ...]
    rows: np.ndarray
    ids: tuple[str, ...]


def seen_people(k: Knowledge) -> dict[str, Any]:
    return dict(getattr(k, "humans", None) or {})


def predictions_of(k: Knowledge, horizon_s: float) -> list[Prediction]:
    """The predictions of every person seen in ``k``, in id order, stopped by known walls,
    each from their last sighting as it is, however old: the planner keeps its way off
    where it last saw people walk (a memory of their ways), while the executor's guard,
    which decides waits and give-ways, places them where they would be by now
    (:func:`~snamo.people.predict.sighting_age`) and leaves out walkers unseen longer
    than the horizon (:func:`~snamo.people.predict.stale`). The guard's rule for the
    planner too was measured no better and dropped (docs/design.md, "People-aware
    planning and acting": 51 entries into people's space against 50, a goal lost)."""
    people = seen_people(k)
    if not people:
        return []
    walls = shapely.union_all([w.polygon for w in k.walls.values()]) if k.walls else None
    return [predict(people[hid], horizon_s, walls=walls) for hid in sorted(people)]


class PeopleAware:
    """A planner that plans around seen people (module doc); ``base`` does the rest."""

    def __init__(self, base: Planner, robot_radius: float, space: Space | None = None) -> None:
        self.base = base
        self.radius = robot_radius
        #: The scenario's personal-space settings (snamo.people.proxemics).
        self.space = space or Space()
        self.layer: PeopleLayer | None = None
        self._discs: dict[tuple[str, float, float, float], Polygon] = {}
        #: What the last call knew of people (None: no people-aware planning then).
        self.view: PeopleView | None = None
        #: People standing in the way for good (set by the executor's guard,
        #: :mod:`snamo.sim.people_guard`): their whole personal space is an unmovable disc
        #: of the planning copy, so that a plan takes another way around it if one exists.
        self.closed: frozenset[str] = frozenset()
        #: People standing in the way whom no other way avoids, passed by as the plain
        #: planner does (the guard's ``passing``): their body only, with the executor's
        #: contact gap (twice the contact tolerance) instead of :data:`BODY_MARGIN`, and
        #: their space no taboo zone for pushes (the cost layer still keeps the robot as
        #: far from them as the way allows).
        self.passing: frozenset[str] = frozenset()
        #: Did the last call's plan go through someone's body (step 4 of the module doc:
        #: nothing gets past them as they stand)?
        self.through_bodies = False
        self._passed: list[pass_clear.Passed] = []
        #: Does the last call's plan enter the exact space of someone it passes
        #: (:func:`~snamo.planners.pass_clear.enters`; the guard's ``human_pass=false``)?
        self.pass_enters = False

    @property
    def name(self) -> str:
        return self.base.name

    @property
    def config(self) -> PlannerConfig:
        return self.base.config  # type: ignore[attr-defined, no-any-return]

    def __getattr__(self, item: str) -> Any:  # the base planner's other attributes
        if item == "base":
            raise AttributeError(item)
        return getattr(self.base, item)

    # -- the planning copy ------------------------------------------------------------------
    def _disc(self, p: Prediction, grow: float) -> Polygon:
        x, y = p.now
        key = (p.id, round(x, 9), round(y, 9), round(p.radius + grow, 9))
        d = self._discs.get(key)
        if d is None:
            if len(self._discs) > 4096:
                self._discs.clear()
            d = self._discs[key] = Point(x, y).buffer(p.radius + grow, quad_segs=8)
        return d

    def planning_knowledge(
        self,
        k: Knowledge,
        preds: list[Prediction],
        q_r: Pose,
        bodies: bool,
        paths_hard: bool = False,
    ) -> Knowledge:
        """``k`` with people's bodies (``bodies``; those of :attr:`closed` always, with
        their whole personal space) as unmovable discs, their personal space and
        predicted paths as temporary taboo zones, and (``paths_hard``) their predicted
        paths as unmovable too. The margin around a body shrinks for a person
        the robot is already closer to (the robot's own disc must stay free)."""
        kp = k.copy()
        zones = list(kp.taboo_zones)
        for p in preds:
            if bodies or p.id in self.closed:  # a closed space holds in any case
                gap = math.dist(q_r.xy, p.now) - self.radius - p.radius - 2 * CONTACT_TOL
                keep = 2 * CONTACT_TOL if p.id in self.passing else BODY_MARGIN
                if p.id in self.closed:  # standing in the way for good: all of their space
                    keep = self.space.personal_space_m + CLOSED_MARGIN
                margin = max(min(keep, gap), 0.02 - p.radius)
                kp.obstacles[PERSON_PREFIX + p.id] = KnownObstacle(
                    PERSON_PREFIX + p.id, self._disc(p, margin), "human",
                    complete=True, blacklisted=True,
                )  # fmt: skip
            if paths_hard and p.heading is not None:
                track = p.swept(BODY_MARGIN)
                if isinstance(track, Polygon):
                    kp.obstacles[PERSON_PREFIX + p.id + ":path"] = KnownObstacle(
                        PERSON_PREFIX + p.id + ":path", track, "human", complete=True,
                        blacklisted=True,
                    )  # fmt: skip
            if p.id in self.passing:
                continue  # passed as the plain planner does: their body only
            zones.append(TabooZone(PERSONAL_ZONE_PREFIX + p.id, self.space.polygon(p)))
            if p.heading is not None:
                track = p.swept()
                if isinstance(track, Polygon):
                    zones.append(TabooZone(PERSONAL_ZONE_PREFIX + p.id + ":path", track))
        kp.taboo_zones = tuple(zones)
        return kp

    # -- make-plan --------------------------------------------------------------------------
    def make_plan(self, knowledge: Knowledge, q_r: Pose, q_goal: Pose) -> Plan:
        cfg = self.config
        self.through_bodies = False
        self.pass_enters = False
        preds = predictions_of(knowledge, cfg.human_horizon_s) if cfg.humans else []
        if not preds:
            self.view = None
            return self.base.make_plan(knowledge, q_r, q_goal)
        now_rows = self.space.rows(list(preds), self.radius)
        self.view = PeopleView(tuple(preds), now_rows, tuple(p.id for p in preds))
        kp = self.planning_knowledge(knowledge, preds, q_r, bodies=True)
        self._term(preds, now_rows)
        try:
            plan = self.base.make_plan(kp, q_r, q_goal)
            if plan.found and self._push_meets_paths(plan, knowledge, preds):
                kp2 = self.planning_knowledge(knowledge, preds, q_r, bodies=True, paths_hard=True)
                again = self.base.make_plan(kp2, q_r, q_goal)
                plan = _merged_stats(again, plan)
                kp = kp2
        finally:
            if hasattr(self.base, "people_term"):
                self.base.people_term = None
        if not plan.found:
            # A person closes the only way (their body), or stands where the only push
            # must end (their space): plan as if they stepped aside, the rest of the
            # rules kept; the executor waits, or asks, before entering their space
            # (and a push pauses while a person is near).
            for bodies, zones in ((False, True), (False, False)):
                kq = self.planning_knowledge(knowledge, preds, q_r, bodies=bodies)
                if not zones:
                    kq.taboo_zones = knowledge.taboo_zones
                open_ = self.base.make_plan(kq, q_r, q_goal)
                plan = _merged_stats(open_, plan)
                if open_.found:
                    self.through_bodies = True
                    blocked = self._intruded(open_, now_rows, preds, q_r)
                    if not zones:
                        blocked = tuple(
                            dict.fromkeys(
                                blocked + self._placed_near(open_, k=knowledge, preds=preds)
                            )
                        )
                    if blocked:
                        return replace(plan, blocked_by=blocked, reason=plan.reason + _by(blocked))
                    return plan
            return plan
        return self._comfortable(plan, kp, preds, now_rows, q_r)

    def _term(self, preds: list[Prediction], rows: np.ndarray) -> None:
        """Paint the people's layer and hand the planner its :class:`PeopleTerm`
        (``human_actions``, a planner with a grid and that evaluation only)."""
        gw = getattr(self.base, "gw", None)
        if gw is None:
            return
        self._paint(gw, preds, rows)
        if not self.config.human_actions or not hasattr(self.base, "people_term"):
            return
        assert self.layer is not None
        zones = [self.space.polygon(p) for p in preds if p.id not in self.passing]
        zones += [p.swept() for p in preds if p.heading is not None]
        keep_out = shapely.union_all(zones) if zones else None
        self.base.people_term = PeopleTerm(self.layer, keep_out, self.config.push_cost)

    def _paint(self, gw: Any, preds: list[Prediction], rows: np.ndarray) -> None:
        """The people's layer of this call (now and ahead), on the planner's frame."""
        if self.layer is None or self.layer.frame != gw.frame:
            self.layer = PeopleLayer(gw.frame)
        ahead = self.space.rows(ahead_of(preds, PAINT_EVERY_S), self.radius)
        self.layer.paint(
            np.ascontiguousarray(rows), np.ascontiguousarray(ahead), self.config.human_weight
        )

    def _push_meets_paths(self, plan: Plan, k: Knowledge, preds: list[Prediction]) -> bool:
        """Does a push of the plan (each move of a plan of several; a ``stilman``
        transfer pose by pose) sweep its obstacle across a person's predicted path?"""
        tracks = [p.swept() for p in preds if p.heading is not None]
        if not tracks:
            return False
        movers = iter(_mover_ids(plan))
        moved: dict[str, Polygon] = {}
        for c in plan.components:
            if c.kind != Kind.PUSH:
                continue
            oid = next(movers, None)
            if oid is None or oid not in k.obstacles:
                continue
            poses = carried(moved.get(oid, k.obstacles[oid].polygon), c)
            moved[oid] = poses[-1]
            sweep = shapely.union_all(
                [shapely.convex_hull(shapely.union(a, b)) for a, b in itertools.pairwise(poses)]
                or poses
            )
            if any(sweep.intersects(t) for t in tracks):
                return True
        return False

    def _placed_near(self, plan: Plan, k: Knowledge, preds: list[Prediction]) -> tuple[str, ...]:
        """People whose personal space the plan's moved obstacle ends in."""
        if plan.obstacle_id is None or plan.action is None:
            return ()
        o = k.obstacles.get(plan.obstacle_id)
        if o is None:
            return ()
        ux, uy = plan.action.direction
        d = plan.push_distance
        end = shapely.affinity.translate(o.polygon, ux * d, uy * d)
        return tuple(p.id for p in preds if end.intersects(self.space.polygon(p)))

    def _intruded(
        self, plan: Plan, rows: np.ndarray, preds: list[Prediction], q_r: Pose
    ) -> tuple[str, ...]:
        """People whose (robot-grown) personal space the plan's path enters, the robot
        not being in it already."""
        start = inside(rows, np.array([q_r.x]), np.array([q_r.y]))[:, 0]
        out: list[str] = []
        for c in plan.components:
            pts = pass_clear.densify(c.points, 0.05)
            ins = inside(rows, pts[:, 0], pts[:, 1])
            for j, p in enumerate(preds):
                if ins[j].any() and not start[j] and p.id not in out:
                    out.append(p.id)
        return tuple(out)

    def _comfortable(
        self, plan: Plan, kp: Knowledge, preds: list[Prediction], rows: np.ndarray, q_r: Pose
    ) -> Plan:
        """The plan with its transit legs re-routed paying the people's cost layer: every
        leg of a plan of one or several moves (``max_moves``, ``stilman`` transfers), each
        between the same end points, with the obstacles the plan moved before it where
        the plan leaves them (on the grid and for the exact checks)."""
        base = self.base
        gw = getattr(base, "gw", None)
        if gw is None:
            return replace(plan, blocked_by=self._intruded(plan, rows, preds, q_r))
        self._paint(gw, preds, rows)
        layer = self.layer
        assert layer is not None
        from snamo.planners.context import OBST, ExactIndex

        index = ExactIndex(kp, self.radius)
        self._passed = pass_clear.passed(preds, self.passing, self.space, self.radius)
        grid = gw.grid
        comps: list[Component] = []
        extra = 0.0
        search = gw.search
        saved_limit = search.expansion_limit
        search.expansion_limit = None  # the comfort pass is not the plan's search work
        movers = iter(_mover_ids(plan))
        moved: dict[str, Polygon] = {}  # obstacles moved so far, where the plan leaves them
        try:
            for c in plan.components:
                if c.kind == Kind.PUSH:
                    oid = next(movers, None)
                    if oid is not None and oid in kp.obstacles:
                        moved[oid] = carried(moved.get(oid, kp.obstacles[oid].polygon), c)[-1]
                    comps.append(c)
                    continue
                got = self._leg(c, kp, moved, index, grid, search, layer, OBST, ExactIndex)
                if got is None:
                    comps.append(c)
                    continue
                new, pay = got
                comps.append(new)
                extra += pay
        finally:
            search.expansion_limit = saved_limit
        out = replace(plan, components=comps, people_cost=plan.people_cost + extra)
        self.pass_enters = pass_clear.enters(out.components, self._passed)
        blocked = self._intruded(out, rows, preds, q_r)
        if blocked:
            out = replace(out, blocked_by=blocked, reason=out.reason + _by(blocked))
        return out

    def _leg(
        self,
        c: Component,
        kp: Knowledge,
        moved: dict[str, Polygon],
        index: Any,
        grid: Any,
        search: Any,
        layer: PeopleLayer,
        obst: str,
        exact_index: Any,
    ) -> tuple[Component, float] | None:
        """One transit leg re-routed on the people's layer (first closed to their
        personal space, then through it), the ``moved`` obstacles at their new places."""
        kl = kp
        if moved:
            kl = kp.copy()
            for oid, poly in moved.items():
                kl.obstacles[oid] = replace(kl.obstacles[oid], polygon=poly)
            index = exact_index(kl, self.radius)
        saved = {oid: grid.mask(obst + oid) for oid in moved}
        try:
            for oid, poly in moved.items():
                grid.set_mask(obst + oid, grid.mask_for(np.asarray(poly.exterior.coords)[:-1]))

            def clear(ax: float, ay: float, bx: float, by: float) -> bool:
                return bool(index.segment_clear(ax, ay, bx, by))

            occ = grid.occ
            closed = np.where(layer.inside != 0, np.int16(1), occ).astype(np.int16)
            got = transit_paying(
                grid, search, closed, layer.cost, c.start, c.end, c.kind, c.end_yaw, clear
            )
            if got is None:
                got = transit_paying(
                    grid, search, occ, layer.cost, c.start, c.end, c.kind, c.end_yaw, clear
                )
            if got is not None and self._passed:  # a pass: out of their space if room
                got = (pass_clear.leg(got[0], self._passed, kl, self.radius), got[1])
            return got
        finally:
            for oid, m in saved.items():
                grid.restore(obst + oid, m)


def _mover_ids(plan: Plan) -> list[str | None]:
    """The obstacle of each push component of ``plan``, in order (its follow-ups')."""
    out: list[str | None] = []
    p: Plan | None = plan
    while p is not None:
        out.append(p.obstacle_id)
        p = p.follow_up
    return out


def carried(poly: Polygon, c: Component) -> list[Polygon]:
    """Where a push component leaves a held obstacle at each of its points: rigidly with
    the robot (a straight push or pull translates it; a ``stilman`` transfer's turns
    rotate it about the robot's centre, as the executor moves it)."""
    pts = np.asarray(c.points, dtype=np.float64)
    x0, y0 = float(pts[0, 0]), float(pts[0, 1])
    out = []
    for i in range(len(pts)):
        q = poly
        if c.yaws is not None:
            dyaw = float(c.yaws[i] - c.yaws[0])
            if abs(dyaw) > 1e-12:
                q = shapely.affinity.rotate(q, dyaw, origin=(x0, y0), use_radians=True)
        q = shapely.affinity.translate(q, float(pts[i, 0]) - x0, float(pts[i, 1]) - y0)
        out.append(q)
    return out


def _by(ids: tuple[str, ...]) -> str:
    return f" (through the personal space of {', '.join(ids)})"


def _merged_stats(plan: Plan, earlier: Plan) -> Plan:
    """``plan`` with the search work of ``earlier`` calls of the same plan added."""
    s, e = plan.stats, earlier.stats
    stats = replace(
        s,
        astar_calls=s.astar_calls + e.astar_calls,
        expansions=s.expansions + e.expansions,
        planning_time_s=s.planning_time_s + e.planning_time_s,
    )
    return replace(plan, stats=stats)
