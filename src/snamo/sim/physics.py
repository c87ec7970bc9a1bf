"""The physics executor (``snamo run --executor physics``, issue 23): pushes executed
by a 2D rigid-body engine (pymunk, the optional extra ``physics``), so that the
paper's exact pushes can be checked against friction and mass.

Each step of a held obstacle is one short simulation, top-down (no gravity):

* the **robot** is a kinematic disc driven along its plan: over the step's duration
  (the simulator's ``dt``) it moves at constant velocity from where it is to where
  the plan says, exactly (its path is the plan's; the engine never moves it);
* the **pushed obstacle** is a dynamic polygon with its class's mass and friction
  (:data:`CLASS_PHYSICS`). Its friction against the floor is the standard top-down
  pattern of pymunk: a pivot joint and a gear joint to the static body, with no
  bias and a maximum force of ``mu m g`` (and ``mu m g`` times its radius of
  gyration for the gear): Coulomb friction on its translation and rotation. Its
  velocity is carried from step to step while the push goes on;
* **walls and the other obstacles** are static segments (their outlines near the
  step), and so are the world's bounds: the engine sees the true world;
* a **push** is contact only (the robot's disc against the obstacle: the obstacle
  may turn, slide along the robot and slip off it); a **pull** and a **turn in
  place** (``stilman``'s transfers) hold the obstacle: a pivot and a gear joint
  between robot and obstacle (a grasp). When a push ends the robot stops and the
  obstacle slides on until friction stops it (at most :data:`SETTLE_S`); a held
  obstacle stops with the robot, which then lets go.

The engine steps at a fixed time step (:data:`SUBSTEP_S`) with fixed solver
iterations and no wall clock, and every space is built in the same order from the
same true world: the same run gives the same result (a test).

**The promises hold at every step.** After the step the executor checks the
obstacle's new footprint, shrunk by the contact tolerance, against every other true
entity and the bounds, and the robot's disc against the obstacle, exactly as the
safety invariant does. A step after which anything would overlap beyond the contact
tolerance is not taken: it fails as a blocked push step does (nothing moves, the
obstacle is blacklisted, the robot re-plans) and its blockers name what overlapped,
prefixed ``physics:`` (the trace's event ``push of X failed: physics: ...``). The
engine is never allowed to leave things interpenetrating silently.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import shapely
from shapely.geometry import Polygon

from snamo.geometry import CONTACT_TOL
from snamo.sim.held import ExecutorUnavailable, HeldMove

if TYPE_CHECKING:
    import pymunk

    from snamo.sim.safety import TruthIndex
    from snamo.world.world import World

#: The lowest pymunk this module is tested with (the extra ``physics``).
PYMUNK_MIN = "7.0"

#: The engine's fixed time step (seconds).
SUBSTEP_S = 0.0025
#: Solver iterations per time step.
ITERATIONS = 30
#: Penetration the engine allows before it pushes shapes apart (metres): well below
#: the contact tolerance (1 mm), so a resting contact never counts as an overlap.
SLOP = 0.0002
#: Longest slide of a released obstacle (seconds of simulated time).
SETTLE_S = 3.0
#: A released obstacle is at rest below this speed (m/s).
REST_SPEED = 1e-3
G = 9.81


@dataclass(frozen=True)
class BodyParams:
    """A class's physical parameters: areal density (kg/m²), Coulomb friction against
    the floor (translation and rotation) and against other bodies (the robot, walls)."""

    density: float
    floor_mu: float
    contact_mu: float = 0.5


#: Per class defaults (``default`` for any other class), in the spirit of the paper's
#: tests with Pepper: a cardboard box is light and slides with moderate friction, a
#: bin is heavier, a chair on casters rolls (little floor friction) and drifts.
CLASS_PHYSICS: dict[str, BodyParams] = {
    "box": BodyParams(density=12.0, floor_mu=0.5),
    "bin": BodyParams(density=30.0, floor_mu=0.4),
    "chair": BodyParams(density=20.0, floor_mu=0.08),
    "default": BodyParams(density=40.0, floor_mu=0.5),
}
#: The robot's disc against obstacles.
ROBOT_MU = 0.6
#: Static entities (walls, other obstacles, bounds) against the pushed one.
STATIC_MU = 0.5


def body_params(cls: str | None) -> BodyParams:
    return CLASS_PHYSICS.get(cls or "default", CLASS_PHYSICS["default"])


def _pymunk() -> object:
    try:
        import pymunk
    except ImportError:
        raise ExecutorUnavailable(
            "the physics executor needs pymunk (a 2D physics engine): install it with "
            f"pip install 'snamo[physics]' (pymunk>={PYMUNK_MIN})"
        ) from None
    return pymunk


class PhysicsExecutor:
    """Steps of a held obstacle simulated by pymunk (see the module doc)."""

    name = "physics"
    exact = False

    def __init__(self, dt: float = 0.1, speed: float = 0.5) -> None:
        """``dt``: the duration of one simulator step (seconds)."""
        self.pm = _pymunk()
        self.dt = dt
        self.speed = speed
        #: (obstacle, vx, vy, angular velocity) carried while a push goes on.
        self._carried: tuple[str, float, float, float] | None = None
        #: Steps simulated and steps refused (interpenetration), for the curious.
        self.steps = 0
        self.refused = 0

    # -- the executor interface ---------------------------------------------------------
    def push_step(
        self,
        truth: World,
        index: TruthIndex,
        oid: str,
        x: float,
        y: float,
        nx: float,
        ny: float,
        grasp: bool,
        release: bool,
    ) -> HeldMove:
        o = truth.obstacles[oid]
        if not o.movable:
            return HeldMove(("(does not move)",))
        # The robot's own path is the plan's: it must be clear as in the kinematic model.
        hits = index.hits_disc(shapely.linestrings([(x, y), (nx, ny)]), oid)
        if hits:
            return HeldMove(tuple(hits))
        vx, vy = (nx - x) / self.dt, (ny - y) / self.dt
        return self._simulate(truth, index, oid, x, y, vx, vy, 0.0, grasp, release, (nx, ny))

    def turn_step(
        self,
        truth: World,
        index: TruthIndex,
        oid: str,
        x: float,
        y: float,
        dtheta: float,
        release: bool,
    ) -> HeldMove:
        o = truth.obstacles[oid]
        if not o.movable:
            return HeldMove(("(does not move)",))
        w = dtheta / self.dt
        return self._simulate(truth, index, oid, x, y, 0.0, 0.0, w, True, release, (x, y))

    def push_stopped(self) -> None:
        self._carried = None

    # -- one step -----------------------------------------------------------------------
    def _simulate(
        self,
        truth: World,
        index: TruthIndex,
        oid: str,
        x: float,
        y: float,
        vx: float,
        vy: float,
        w: float,
        grasp: bool,
        release: bool,
        robot_end: tuple[float, float],
    ) -> HeldMove:
        pm = self.pm
        o = truth.obstacles[oid]
        poly = o.polygon
        c = poly.centroid
        cx, cy = float(c.x), float(c.y)
        reach = math.hypot(vx, vy) * self.dt + abs(w) * self.dt * _radius(poly, x, y)
        space, body = self._space(truth, oid, poly, cx, cy, x, y, reach)
        robot = pm.Body(body_type=pm.Body.KINEMATIC)
        robot.position = (x, y)
        disc = pm.Circle(robot, index.radius)
        disc.friction = ROBOT_MU
        space.add(robot, disc)
        carried = self._carried
        if carried is not None and carried[0] == oid:
            body.velocity = (carried[1], carried[2])
            body.angular_velocity = carried[3]
        elif grasp:
            body.velocity = (vx, vy)
        if grasp:
            pivot = pm.PivotJoint(robot, body, (x, y))
            pivot.collide_bodies = False
            gear = pm.GearJoint(robot, body, 0.0, 1.0)
            space.add(pivot, gear)
        n = max(1, round(self.dt / SUBSTEP_S))
        h = self.dt / n
        robot.velocity = (vx, vy)
        robot.angular_velocity = w
        for _ in range(n):
            space.step(h)
        # the robot ends exactly where the plan says (the engine integrates it there)
        robot.velocity, robot.angular_velocity = (0.0, 0.0), 0.0
        robot.position = robot_end
        events: list[str] = []
        if release:  # a held obstacle stops with the robot, a pushed one slides on
            settled = self._settle(space, body)
            if not settled:
                events.append(f"physics: {oid} still sliding after {SETTLE_S:g} s")
        self.steps += 1
        move = HeldMove(
            dtheta=float(body.angle),
            cx=cx,
            cy=cy,
            dx=float(body.position.x) - cx,
            dy=float(body.position.y) - cy,
            events=tuple(events),
        )
        blockers = self._overlaps(index, oid, move.apply(poly), robot_end)
        if blockers:
            self.refused += 1
            self._carried = None
            return HeldMove(tuple(blockers))
        if release:
            self._carried = None
        else:
            v = body.velocity
            self._carried = (oid, float(v.x), float(v.y), float(body.angular_velocity))
        return move

    def _settle(self, space: pymunk.Space, body: pymunk.Body) -> bool:
        """Step until the released obstacle rests (friction stops it): True if it does."""
        n = round(SETTLE_S / SUBSTEP_S)
        for i in range(n):
            if (
                i % 8 == 0
                and body.velocity.length < REST_SPEED
                and abs(body.angular_velocity) < REST_SPEED
            ):
                return True
            space.step(SUBSTEP_S)
        return False

    def _space(
        self,
        truth: World,
        oid: str,
        poly: Polygon,
        cx: float,
        cy: float,
        x: float,
        y: float,
        reach: float,
    ) -> tuple[pymunk.Space, pymunk.Body]:
        """A space with the obstacle as a dynamic body (centred on its centroid), its
        floor friction, and the static outlines near it."""
        pm = self.pm
        space = pm.Space()
        space.iterations = ITERATIONS
        space.collision_slop = SLOP
        space.gravity = (0.0, 0.0)
        params = body_params(truth.obstacles[oid].cls)
        verts = np.asarray(poly.convex_hull.exterior.coords)[:-1] - (cx, cy)
        mass = max(params.density * poly.area, 1e-3)
        moment = pm.moment_for_poly(mass, [tuple(v) for v in verts.tolist()])
        body = pm.Body(mass, moment)
        body.position = (cx, cy)
        shape = pm.Poly(body, [tuple(v) for v in verts.tolist()])
        shape.friction = params.contact_mu
        space.add(body, shape)
        # top-down Coulomb friction against the floor (pymunk's tank pattern)
        floor = space.static_body
        slide = pm.PivotJoint(floor, body, (0.0, 0.0), (0.0, 0.0))
        slide.max_bias = 0.0
        slide.max_force = params.floor_mu * mass * G
        spin = pm.GearJoint(floor, body, 0.0, 1.0)
        spin.max_bias = 0.0
        spin.max_force = params.floor_mu * mass * G * math.sqrt(moment / mass)
        space.add(slide, spin)
        # static outlines within reach of anything this step can move
        slide_max = (self.speed + reach / self.dt) ** 2 / (2.0 * G * params.floor_mu)
        margin = reach + slide_max + 0.2
        x0, y0, x1, y1 = poly.bounds
        box = (min(x0, x) - margin, min(y0, y) - margin, max(x1, x) + margin, max(y1, y) + margin)
        statics: list[Polygon] = [wl.polygon for wl in truth.walls]
        statics += [ob.polygon for i, ob in truth.obstacles.items() if i != oid]
        near = np.asarray(statics, dtype=object)
        if len(near):
            near = near[shapely.intersects(near, shapely.box(*box))]
        for g in near.tolist():
            for seg in _segments(shapely.clip_by_rect(g, *box)):
                s = pm.Segment(floor, seg[0], seg[1], 0.0)
                s.friction = STATIC_MU
                space.add(s)
        bx0, by0, bx1, by1 = truth.bounds
        corners = [(bx0, by0), (bx1, by0), (bx1, by1), (bx0, by1)]
        for a, b in zip(corners, corners[1:] + corners[:1], strict=True):
            s = pm.Segment(floor, a, b, 0.0)
            s.friction = STATIC_MU
            space.add(s)
        return space, body

    @staticmethod
    def _overlaps(
        index: TruthIndex, oid: str, moved: Polygon, robot: tuple[float, float]
    ) -> list[str]:
        """The safety invariant's rule on the step's outcome: what would overlap."""
        shrunk = moved.buffer(-CONTACT_TOL, join_style="mitre")
        out = [f"physics: {oid} would overlap {h}" for h in index.hits_poly(shrunk, oid)]
        d = float(shapely.distance(shapely.points(*robot), moved))
        inside = bool(shapely.contains_xy(moved, *robot))
        if inside or d < index.radius - CONTACT_TOL:
            depth = index.radius + d if inside else index.radius - d
            out.append(f"physics: the robot would overlap {oid} by {1000 * depth:.1f} mm")
        return out


def _radius(poly: Polygon, x: float, y: float) -> float:
    """The farthest vertex of ``poly`` from (x, y)."""
    v = np.asarray(poly.exterior.coords)
    return float(np.hypot(v[:, 0] - x, v[:, 1] - y).max())


def _segments(geom: shapely.Geometry) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """The edges of every ring of a (multi)polygon."""
    out: list[tuple[tuple[float, float], tuple[float, float]]] = []
    for ring in shapely.get_rings(shapely.get_parts(geom)).tolist() if not geom.is_empty else []:
        pts = np.asarray(ring.coords)
        for a, b in itertools.pairwise(pts):
            if float(np.hypot(*(b - a))) > 1e-9:
                out.append(((float(a[0]), float(a[1])), (float(b[0]), float(b[1]))))
    return out
