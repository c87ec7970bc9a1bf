"""The pedestrian model: every person of a run, stepped by ``dt`` per tick.

People walk by ORCA (optimal reciprocal collision avoidance, van den Berg, Guy, Lin
and Manocha 2011), through the RVO2 library's Python bindings (``pyrvo``, a PyPI
package; why this one: docs/design.md, "People"). Each tick, every person gets a
preferred velocity (towards their next waypoint at their speed) and ORCA picks,
for every person walking, the velocity nearest to it that keeps them clear of the
other walkers (reciprocally) and of ORCA obstacles: the walls and obstacles near the
walkers (as they are now: a pushed obstacle where the push left it), the robots, and
the people who stand (waiting, route done or empty route). Robots and standing people
are obstacles rather than agents because they do not reciprocate: a walker takes the
whole avoidance on itself. The ORCA simulator is built anew every tick with what is
near the walkers (RVO2's obstacle tree grows quadratically with the obstacles, so the
world is clipped to the walkers' neighbourhood). People who stand hold their place:
only a request to let a robot pass moves them (:meth:`Crowd.ask_to_yield`).

**Who is responsible for a contact.** ORCA alone guarantees nothing exact, so every
move a person makes is checked by the project's contact rule
(:data:`~snamo.geometry.CONTACT_TOL`, as the simulator's safety invariant): a move
whose swept disc would overlap a wall, an obstacle, a robot disc or another person
is cut short (half, quarter, eighth of it) or not made at all. So people never move
into contact. In a tick the people walk first, then the robots step with people where they
are, and the simulator checks after each robot step that the robot (and what it pushes) touches
no person (:mod:`snamo.sim.promises`): a contact there is always the robot's move.

Deterministic per seed: ORCA has no randomness; a tiny turn of each preferred
velocity, drawn from a generator seeded by the run's seed, breaks perfect symmetries
(two people walking at each other on one line would otherwise stop face to face);
people are stepped in id order, and the aside spot of a request is chosen from a
fixed pattern of candidates.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from snamo.geometry import CONTACT_TOL
from snamo.people.state import Activity, HumanSpec, HumanState, Point
from snamo.world.world import World

#: ORCA parameters (RVO2's names): neighbours considered within this distance (m), at
#: most this many; velocities are safe for this long against other agents and
#: obstacles (s).
NEIGHBOR_DIST = 3.0
MAX_NEIGHBORS = 10
TIME_HORIZON = 2.0
TIME_HORIZON_OBST = 1.0
#: Extra radius people keep from each other and from robots in ORCA (m): a small
#: comfort gap (the exact contact rule is the guard's).
PERSON_MARGIN = 0.05
ROBOT_MARGIN = 0.15
#: The ORCA world reaches this far (m) beyond the walkers (obstacles matter within
#: TIME_HORIZON_OBST of walk, other walkers are agents wherever they are).
WINDOW_MARGIN = 2.0
#: A walker who made no headway (under STUCK_MOVE m a tick) for STUCK_S seconds (a jam:
#: ORCA agents can lock each other in a door) steps to a random free spot nearby (seeded,
#: within SIDESTEP_REACH m), stays SIDESTEP_STAY_S there, then walks on.
STUCK_S = 3.0
STUCK_MOVE = 0.005
SIDESTEP_REACH = 1.2
SIDESTEP_STAY_S = 1.5
#: Static outlines with more vertices than this are clipped to the walkers' neighbourhood.
BIG_OUTLINE = 64
#: Largest seeded turn of a preferred velocity (radians), against perfect symmetries.
PERTURB = 0.01
#: A waypoint is reached within this distance (m).
ARRIVE_TOL = 0.02
#: A person asked to let a robot pass stays aside at most this long (s), then resumes.
ASIDE_TIMEOUT_S = 30.0
#: Aside spots searched up to this far (m) from the person, on rings this far apart.
ASIDE_REACH = 4.0
ASIDE_RING = 0.1
ASIDE_ANGLES = 32
#: Clearance of an aside spot from the geometry to keep clear (m).
ASIDE_CLEARANCE = 0.05
#: The walk to an aside spot is checked against the asking robot's space at points
#: this far apart (m).
ASIDE_WALK_STEP = 0.05


@dataclass(frozen=True, slots=True)
class RobotDisc:
    """A robot as the people see it: centre, radius, velocity (m/s)."""

    id: str
    x: float
    y: float
    radius: float
    vx: float = 0.0
    vy: float = 0.0


def _ccw(coords: np.ndarray) -> list[tuple[float, float]]:
    """Ring vertices (no closing point) in counter-clockwise order (RVO2's obstacles)."""
    v = coords[:-1] if len(coords) > 1 and np.allclose(coords[0], coords[-1]) else coords
    area2 = float(np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]))
    if area2 < 0:
        v = v[::-1]
    return [(float(x), float(y)) for x, y in v]


def _outlines(geom: BaseGeometry) -> Iterable[np.ndarray]:
    for g in getattr(geom, "geoms", [geom]):
        if g.geom_type == "Polygon" and not g.is_empty:
            yield np.asarray(g.exterior.coords)


class Crowd:
    """Every person of a run in the true world ``world`` (shared with the robots: its
    obstacles move when pushed). ``dt`` is the default tick (s); ``seed`` seeds the
    symmetry-breaking turns and the sidesteps of stuck walkers (the run's seed)."""

    def __init__(
        self, specs: Sequence[HumanSpec], world: World, dt: float = 0.1, seed: int = 0
    ) -> None:
        import pyrvo  # the pedestrian model's package (imported only when people exist)

        self._rvo = pyrvo
        self.specs: dict[str, HumanSpec] = {h.id: h for h in sorted(specs, key=lambda h: h.id)}
        self.world = world
        self.dt = float(dt)
        self.seed = int(seed)
        self.t = 0.0
        self.states: dict[str, HumanState] = {
            h.id: HumanState(
                h.id,
                (float(h.start[0]), float(h.start[1])),
                (0.0, 0.0),
                h.radius,
                h.initial_heading,
                Activity.WALKING if h.route else Activity.STANDING,
            )
            for h in self.specs.values()
        }
        #: Past centres per person (one per tick), for drawings.
        self.tracks: dict[str, list[Point]] = {i: [s.position] for i, s in self.states.items()}
        #: Pending requests: person id -> (robot id, when asked, geometry to keep clear).
        self._asks: dict[str, tuple[str, float, BaseGeometry]] = {}
        #: What a person did before being asked (resumed afterwards).
        self._before: dict[str, Activity] = {}
        #: The personal space (m, s: ``personal_space_m``, ``front_time_s``) each pending
        #: request asks its person to keep from the robot on their way aside.
        self._keep_away: dict[str, tuple[float, float]] = {}
        #: The robots of the last :meth:`step`, by id (an aside spot keeps out of their way).
        self._robots: dict[str, RobotDisc] = {}
        self._static_key: tuple[int, ...] | None = None
        self._static_tree: shapely.STRtree | None = None
        self._static: list[BaseGeometry] = []
        self._sim: Any = None
        self._agents: dict[str, int] = {}
        self._rng = np.random.default_rng(self.seed)
        self._stuck_since: dict[str, float] = {}
        self._sidesteps: set[str] = set()  # stepping aside on their own (not asked)

    # -- queries ------------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.specs)

    def snapshot(self) -> tuple[HumanState, ...]:
        """Every person now, in id order (immutable: safe to keep in a trace)."""
        return tuple(self.states.values())

    def home(self, hid: str) -> Point:
        """Where a person stays once their route is done."""
        h = self.specs[hid]
        return h.route[-1] if h.route else h.start

    # -- the static world -----------------------------------------------------------------
    def _static_shapes(self) -> list[BaseGeometry]:
        return [w.polygon for w in self.world.walls] + [
            o.polygon for o in self.world.obstacles.values()
        ]

    def _sync_static(self) -> bool:
        """Index the walls and obstacles again if a push moved one. True if it did."""
        shapes = self._static_shapes()
        key = tuple(id(s) for s in shapes)
        if key == self._static_key:
            return False
        self._static_key = key
        self._static = shapes
        self._static_tree = shapely.STRtree(shapes) if shapes else None
        self._ring_cache: dict[int, list[list[tuple[float, float]]]] = {}
        return True

    def _rings(
        self, i: int, box: BaseGeometry, window: tuple[float, float, float, float]
    ) -> list[list[tuple[float, float]]]:
        """ORCA obstacle rings of static shape ``i``: its own outline (kept between
        ticks), or, for a large outline (an imported map's), its part in ``window``."""
        got = self._ring_cache.get(i)
        if got is not None:
            return got
        shape = self._static[i]
        big = shapely.get_num_coordinates(shape) > BIG_OUTLINE
        if big and not box.contains(shape):
            shape = shapely.clip_by_rect(shape, *window)
        rings = [v for ring in _outlines(shape) if len(v := _ccw(ring)) >= 3]
        if not big:
            self._ring_cache[i] = rings
        return rings

    def _disc_ring(self, x: float, y: float, r: float, n: int = 16) -> list[tuple[float, float]]:
        """A disc as an ORCA obstacle: a regular ``n``-gon whose edges lie outside it."""
        rr = r / math.cos(math.pi / n)
        return [
            (x + rr * math.cos(2 * math.pi * k / n), y + rr * math.sin(2 * math.pi * k / n))
            for k in range(n)
        ]

    def _build_orca(self, walkers: list[str], robots: Sequence[RobotDisc], dt: float) -> None:
        """A new RVO2 simulator for this tick: the walking people are its agents; the
        walls and obstacles near them (clipped to their neighbourhood), the robots and
        the people who stand are its obstacles (so walkers take the whole avoidance on
        themselves: a robot or a standing person does not reciprocate)."""
        rvo = self._rvo
        sim = rvo.RVOSimulator(
            dt, NEIGHBOR_DIST, MAX_NEIGHBORS, TIME_HORIZON, TIME_HORIZON_OBST, 0.3, 1.0
        )
        xs = [self.states[h].x for h in walkers]
        ys = [self.states[h].y for h in walkers]
        m = WINDOW_MARGIN
        window = (min(xs) - m, min(ys) - m, max(xs) + m, max(ys) + m)
        if self._static_tree is not None:
            box = shapely.box(*window)
            for i in sorted(int(k) for k in self._static_tree.query(box)):
                for verts in self._rings(i, box, window):
                    sim.add_obstacle(verts)
        for r in robots:
            if window[0] - r.radius <= r.x <= window[2] + r.radius and (
                window[1] - r.radius <= r.y <= window[3] + r.radius
            ):
                sim.add_obstacle(self._disc_ring(r.x, r.y, r.radius + ROBOT_MARGIN))
        for hid, st in self.states.items():
            if hid not in walkers:
                sim.add_obstacle(self._disc_ring(st.x, st.y, st.radius + PERSON_MARGIN, 12))
        x0, y0, x1, y1 = self.world.bounds
        sim.add_obstacle([(x0, y0), (x0, y1), (x1, y1), (x1, y0)])  # clockwise: an enclosure
        sim.process_obstacles()
        self._agents = {}
        for hid in walkers:
            st = self.states[hid]
            a = sim.add_agent(st.position)
            sim.set_agent_radius(a, st.radius + PERSON_MARGIN)
            sim.set_agent_velocity(a, st.velocity)
            sim.set_agent_max_speed(a, self.specs[hid].speed)
            self._agents[hid] = a
        self._sim = sim

    # -- stepping ---------------------------------------------------------------------------
    def _target(self, s: HumanState) -> Point:
        h = self.specs[s.id]
        if s.activity in (Activity.STEPPING_ASIDE, Activity.ASIDE) and s.aside is not None:
            return s.aside
        return h.route[s.waypoint] if s.waypoint < len(h.route) else self.home(s.id)

    def _update_activity(self, s: HumanState, t: float) -> HumanState:
        """Route bookkeeping at time ``t``: arrivals, waits, requests, resuming."""
        h = self.specs[s.id]
        act = s.activity
        if act == Activity.ASKED and t >= s.until_s:
            return self._start_aside(s, t)
        if act == Activity.ASIDE and t >= s.until_s:
            return self._resume(s)
        if act == Activity.STEPPING_ASIDE and s.aside is not None:
            if math.dist(s.position, s.aside) <= ARRIVE_TOL:
                if s.id in self._sidesteps:  # on their own: a short stay from now
                    return replace(s, activity=Activity.ASIDE, until_s=t + SIDESTEP_STAY_S)
                return replace(s, activity=Activity.ASIDE, until_s=s.until_s)
            if s.id in self._sidesteps and t >= s.until_s + STUCK_S:
                return self._resume(s)  # could not get there: walk on
            return s
        if act == Activity.WAITING and t >= s.until_s:
            act = Activity.WALKING if s.waypoint < len(h.route) else Activity.STANDING
            s = replace(s, activity=act)
        if act == Activity.WALKING:
            target = self._target(s)
            if math.dist(s.position, target) <= ARRIVE_TOL:
                if s.waypoint < len(h.route):
                    wait = h.wait_at(s.waypoint)
                    wp = s.waypoint + 1
                    if wait > 0:
                        return replace(s, activity=Activity.WAITING, waypoint=wp, until_s=t + wait)
                    nxt = Activity.WALKING if wp < len(h.route) else Activity.STANDING
                    return replace(s, activity=nxt, waypoint=wp)
                return replace(s, activity=Activity.STANDING)
        elif act == Activity.STANDING and math.dist(s.position, self.home(s.id)) > ARRIVE_TOL:
            return replace(s, activity=Activity.WALKING)  # back to their place
        return s

    def _preferred(self, s: HumanState, dt: float) -> Point:
        if s.activity not in (Activity.WALKING, Activity.STEPPING_ASIDE):
            return (0.0, 0.0)
        tx, ty = self._target(s)
        dx, dy = tx - s.x, ty - s.y
        d = math.hypot(dx, dy)
        if d <= 1e-12:
            return (0.0, 0.0)
        v = min(self.specs[s.id].speed, d / dt)  # do not overshoot the waypoint
        return (dx / d * v, dy / d * v)

    def step(self, dt: float | None, robots: Sequence[RobotDisc] = ()) -> list[str]:
        """Advance every person by ``dt`` seconds (None: the crowd's tick), with the
        robots where they are now. Returns events ("h1 waiting", "h2 stepping aside")."""
        dt = self.dt if dt is None else float(dt)
        events: list[str] = []
        self._robots = {r.id: r for r in robots}  # where a request's aside spot looks from
        self._sync_static()
        for hid in self.states:
            s = self._update_activity(self.states[hid], self.t)
            if s.activity != self.states[hid].activity:
                events.append(f"{hid} {s.activity.value}")
            self.states[hid] = s
        walkers = [
            hid
            for hid, s in self.states.items()
            if s.activity in (Activity.WALKING, Activity.STEPPING_ASIDE)
        ]
        want: dict[str, Point] = {}
        if walkers:
            self._build_orca(walkers, robots, dt)
            sim = self._sim
            assert sim is not None
            for hid in walkers:
                vx, vy = self._preferred(self.states[hid], dt)
                # a tiny seeded turn of the preferred velocity breaks perfect symmetries
                # (two people face to face on one line), as RVO2's own examples do
                a = float(self._rng.uniform(-PERTURB, PERTURB))
                c, s_ = math.cos(a), math.sin(a)
                sim.set_agent_pref_velocity(self._agents[hid], (c * vx - s_ * vy, s_ * vx + c * vy))
            sim.do_step()
            for hid in walkers:
                p = sim.get_agent_position(self._agents[hid])
                want[hid] = (float(p.x), float(p.y))
        for hid, s in self.states.items():
            new = self._guarded(s, want[hid], robots) if hid in want else s.position
            vx, vy = (new[0] - s.x) / dt, (new[1] - s.y) / dt
            heading = math.atan2(vy, vx) if math.hypot(vx, vy) > 1e-6 else s.heading
            self.states[hid] = replace(s, position=new, velocity=(vx, vy), heading=heading)
            self.tracks[hid].append(new)
            if hid in want and math.dist(new, s.position) < STUCK_MOVE:
                since = self._stuck_since.setdefault(hid, self.t)
                if self.t + dt - since >= STUCK_S - 1e-9:
                    del self._stuck_since[hid]
                    if self._sidestep(hid, robots):
                        events.append(f"{hid} steps aside (stuck)")
            else:
                self._stuck_since.pop(hid, None)
        self.t += dt
        return events

    def _sidestep(self, hid: str, robots: Sequence[RobotDisc]) -> bool:
        """A stuck walker heads for a random free spot nearby for a moment (a jam breaks)."""
        s = self.states[hid]
        for _ in range(24):
            a = float(self._rng.uniform(0.0, 2 * math.pi))
            d = float(self._rng.uniform(0.3, SIDESTEP_REACH))
            p = (s.x + d * math.cos(a), s.y + d * math.sin(a))
            if not self.blockers(hid, s.position, p, robots):
                if s.activity == Activity.WALKING:
                    self._before[hid] = Activity.WALKING
                self.states[hid] = replace(
                    s, activity=Activity.STEPPING_ASIDE, aside=p, until_s=self.t + SIDESTEP_STAY_S
                )
                self._sidesteps.add(hid)
                return True
        return False

    # -- the contact guard --------------------------------------------------------------------
    def blockers(self, hid: str, a: Point, b: Point, robots: Sequence[RobotDisc]) -> list[str]:
        """What the disc of person ``hid`` moving from ``a`` to ``b`` would overlap (by more
        than the contact tolerance): walls, obstacles, robots, other people, the bounds."""
        r = self.specs[hid].radius
        reach = r - CONTACT_TOL
        out: list[str] = []
        seg = shapely.linestrings([a, b]) if a != b else shapely.points(b)
        if self._static_tree is not None:
            for i in self._static_tree.query(seg, predicate="dwithin", distance=reach):
                out.append(f"static:{int(i)}")
        x0, y0, x1, y1 = self.world.bounds
        t = CONTACT_TOL
        if not (x0 + r - t <= b[0] <= x1 - r + t and y0 + r - t <= b[1] <= y1 - r + t):
            out.append("bounds")
        for rb in robots:
            if math.dist(b, (rb.x, rb.y)) < r + rb.radius - CONTACT_TOL:
                out.append(rb.id)
        for oid, o in self.states.items():
            if oid != hid and math.dist(b, o.position) < r + o.radius - CONTACT_TOL:
                out.append(oid)
        return out

    def _guarded(self, s: HumanState, want: Point, robots: Sequence[RobotDisc]) -> Point:
        """``want``, or the longest of its halvings that is free, or where ``s`` is."""
        a = s.position
        dx, dy = want[0] - a[0], want[1] - a[1]
        for f in (1.0, 0.5, 0.25, 0.125):
            b = (a[0] + f * dx, a[1] + f * dy)
            if not self.blockers(s.id, a, b, robots):
                return b
        return a

    # -- level 3: asking a person to let a robot pass ---------------------------------------
    def ask_to_yield(
        self,
        human_id: str,
        t: float | None,
        keep_clear: BaseGeometry,
        robot_id: str = "robot",
        personal_space_m: float = 0.0,
        front_time_s: float = 0.0,
    ) -> str:
        """A robot asks person ``human_id`` (at time ``t``, None: now) to let it pass,
        keeping ``keep_clear`` free (a shapely geometry: the robot's path swept by its
        disc, or an area). A person with ``yields: true`` does, ``yield_delay_s`` later:
        walks to a free spot out of that geometry and out of the robot's way
        (:meth:`aside_spot`: away from the robot, reached without entering the personal
        space ``personal_space_m`` / ``front_time_s`` that the robot keeps from them,
        where such a spot exists) and stays there until :meth:`release` (the robot
        passed) or :data:`ASIDE_TIMEOUT_S`, then resumes. A person with
        ``yields: false`` never moves. Returns the trace event."""
        h = self.specs[human_id]
        s = self.states[human_id]
        t = self.t if t is None else float(t)
        if not h.yields:
            return f"asked {human_id} to let {robot_id} pass: {human_id} does not yield"
        self._keep_away[human_id] = (float(personal_space_m), float(front_time_s))
        if s.activity in (Activity.ASKED, Activity.STEPPING_ASIDE, Activity.ASIDE):
            self._asks[human_id] = (robot_id, t, keep_clear)
            return f"asked {human_id} to let {robot_id} pass again"
        self._asks[human_id] = (robot_id, t, keep_clear)
        self._before[human_id] = s.activity
        self.states[human_id] = replace(s, activity=Activity.ASKED, until_s=t + h.yield_delay_s)
        return f"asked {human_id} to let {robot_id} pass"

    def release(self, human_id: str) -> None:
        """The robot passed: a person aside (or about to step aside) resumes."""
        s = self.states[human_id]
        if s.activity in (Activity.ASKED, Activity.STEPPING_ASIDE, Activity.ASIDE):
            self.states[human_id] = self._resume(s)

    def _resume(self, s: HumanState) -> HumanState:
        self._asks.pop(s.id, None)
        self._sidesteps.discard(s.id)
        before = self._before.pop(s.id, Activity.STANDING)
        h = self.specs[s.id]
        act = before if before in (Activity.WALKING, Activity.WAITING) else Activity.WALKING
        if act == Activity.WAITING:
            act = Activity.WALKING if s.waypoint < len(h.route) else Activity.STANDING
        return replace(s, activity=act, aside=None, until_s=self.t)

    def _start_aside(self, s: HumanState, t: float) -> HumanState:
        ask = self._asks.get(s.id)
        spot = None
        if ask is not None:
            space, front = self._keep_away.get(s.id, (0.0, 0.0))
            spot = self.aside_spot(s.id, ask[2], self._robots.get(ask[0]), space, front)
        if spot is None:  # nowhere to go: stays (and is not asked any more)
            return self._resume(s)
        return replace(s, activity=Activity.STEPPING_ASIDE, aside=spot, until_s=t + ASIDE_TIMEOUT_S)

    def aside_spot(
        self,
        hid: str,
        keep_clear: BaseGeometry,
        robot: RobotDisc | None = None,
        personal_space_m: float = 0.0,
        front_time_s: float = 0.0,
    ) -> Point | None:
        """Where person ``hid`` steps to when asked to let ``robot`` pass: a free spot
        out of ``keep_clear`` (their disc :data:`ASIDE_CLEARANCE` from it), reached by a
        straight walk clear of walls, obstacles and the robot, within
        :data:`ASIDE_REACH`; None if there is none.

        Out of the robot's way, by rank: (1) a spot no nearer the robot than the person
        stands now, reached by a walk that keeps the robot out of their personal space
        (``personal_space_m`` beyond both discs, plus ``front_time_s`` x their speed
        ahead as they walk: :func:`~snamo.people.proxemics.extent`), or, if the robot is
        in it already (as they move now), never lets it in deeper; (2) failing that,
        any spot reached by such a walk; (3) failing that, any spot, the walk that lets
        the robot in least first. The nearest spot of the best rank wins (a fixed
        pattern of candidates: rings outwards, angles in turn). Without a robot every
        free spot is of rank 1."""
        s = self.states[hid]
        r = s.radius
        clear = keep_clear.buffer(r + ASIDE_CLEARANCE)
        rings = np.arange(0.0, ASIDE_REACH + 1e-9, ASIDE_RING)
        ang = np.linspace(0.0, 2 * math.pi, ASIDE_ANGLES, endpoint=False)
        cand = [(s.x, s.y)] + [
            (s.x + d * math.cos(a), s.y + d * math.sin(a)) for d in rings[1:] for a in ang
        ]
        pts = shapely.points(np.asarray(cand))
        outside = ~shapely.intersects(pts, clear)
        idx = np.flatnonzero(outside)
        if idx.size == 0:
            return None
        xy = np.asarray(cand)[idx]
        key = np.zeros((idx.size, 2))  # (rank, least margin of the walk, negated)
        if robot is not None:
            key = self._aside_ranks(s, xy, robot, personal_space_m, front_time_s)
        robots = () if robot is None else (robot,)
        # the best rank first, then (rank 2) the walk that enters the robot's space
        # least, then the nearest (the candidates' order)
        for i in np.lexsort((np.arange(idx.size), key[:, 1], key[:, 0])).tolist():
            p = (float(xy[i, 0]), float(xy[i, 1]))
            if not self.blockers(hid, s.position, p, robots):
                return p
        return None

    def _aside_ranks(
        self,
        s: HumanState,
        xy: np.ndarray,
        robot: RobotDisc,
        personal_space_m: float,
        front_time_s: float,
    ) -> np.ndarray:
        """:meth:`aside_spot`'s ranks of spots ``xy`` (``(n, 2)``) for person ``s``:
        ``(n, 2)`` rows (rank 0 best to 2, and for rank 2 the negated least margin of
        the walk: how far the robot disc stays out of the walking person's space, at
        points :data:`ASIDE_WALK_STEP` apart)."""
        rx, ry = robot.x, robot.y
        here = math.hypot(s.x - rx, s.y - ry)
        away = np.hypot(xy[:, 0] - rx, xy[:, 1] - ry) >= here - 1e-9
        d = xy - np.asarray([s.x, s.y])
        length = np.hypot(d[:, 0], d[:, 1])
        u = d / np.maximum(length, 1e-12)[:, None]
        m = max(1, math.ceil(float(length.max(initial=0.0)) / ASIDE_WALK_STEP))
        f = np.linspace(0.0, 1.0, m + 1)
        qx = s.x + f[None, :] * d[:, :1]  # (n, m + 1) points of each walk
        qy = s.y + f[None, :] * d[:, 1:]
        ox, oy = rx - qx, ry - qy
        dist = np.hypot(ox, oy)
        c = np.clip((ox * u[:, :1] + oy * u[:, 1:]) / np.maximum(dist, 1e-12), 0.0, None)
        lobe = front_time_s * self.specs[s.id].speed
        margin = dist - (s.radius + robot.radius + personal_space_m + lobe * c * c)
        worst = margin[:, 1:].min(axis=1) if m else margin[:, 0]
        # where the robot stands now in their space (as they move now: standing, round)
        vx, vy = s.velocity
        v = math.hypot(vx, vy)
        c0 = max(0.0, ((rx - s.x) * vx + (ry - s.y) * vy) / max(here * v, 1e-12)) if v else 0.0
        start = here - (s.radius + robot.radius + personal_space_m + front_time_s * v * c0 * c0)
        kept = (worst >= min(start, 0.0) - 1e-9) | (length <= 1e-12)
        rank = np.where(kept, np.where(away, 0, 1), 2)
        return np.column_stack([rank, np.where(rank == 2, -worst, 0.0)])

    @property
    def asks(self) -> dict[str, tuple[str, float, BaseGeometry]]:
        """Pending requests: person id -> (robot id, time asked, geometry to keep clear)."""
        return dict(self._asks)
