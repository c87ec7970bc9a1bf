"""The hard rule of a robot's step among people (issue 22): never move into a person,
nor move an obstacle into one. A step that would (its swept disc, or the moved
obstacle's swept footprint by :mod:`snamo.world.sweep`'s rule) is a wait instead
(``human_wait_s``), the plan kept; a robot that waited :data:`PERSON_REPLAN_S` plans
around the people it sees. The people guard (:mod:`snamo.sim.people_guard`) decides
before a step what the robot does about people; this rule holds in any case."""

from __future__ import annotations

import math
from typing import Any

import shapely
from shapely.geometry import Polygon

from snamo.geometry import CONTACT_TOL, Pose, wrap_angle
from snamo.sim import promises
from snamo.sim.motion import step_towards
from snamo.sim.planning import plan_once
from snamo.sim.validity import Exec
from snamo.world.knowledge import PERSON_PREFIX, KnownObstacle
from snamo.world.sweep import swept_footprint, swept_rotation

#: The robot's simulation (:class:`snamo.sim.simulator.Simulation`, which imports this
#: module: sim/ imports downward only) and its goal state.
Simulation = Any
GoalState = Any

#: A robot that waited this long (s) for people in its way plans around them (as
#: unmovable discs, in a copy of its knowledge); if that finds no plan it waits on and
#: tries again as long again later.
PERSON_REPLAN_S = 2.0
#: People last seen longer ago than this (s) are not planned around.
PERSON_SEEN_S = 1.0
#: Why such a plan is made (``replan_reasons``).
PERSON_IN_THE_WAY = "person in the way"


def touches_people(sim: Simulation, x: float, y: float, held: Polygon) -> list[str]:
    """The people promise's rule (:func:`~snamo.sim.promises.people_touched`) on the
    outcome of a step the executor did not plan exactly (a drift, physics): the robot
    at (x, y) holding ``held``. Such a step is not taken when it would touch someone."""
    if sim.crowd is None:
        return []
    return promises.people_touched(x, y, sim.radius, held, sim.humans())


def push_paused(sim: Simulation, g: GoalState, touched: list[str]) -> tuple[str, None, list[str]]:
    """The outcome of a push step not taken because it would touch ``touched``
    (:func:`touches_people`): a wait for them (``human_wait_s``, and
    ``GoalState.people_wait`` at the step's count: the simulator counts it when the step
    returns), as :func:`~snamo.sim.stepping.execute_step` returns it."""
    g.report.human_wait_s += sim.dt
    g.people_wait = (g.report.steps + 1, tuple(touched))
    return "wait", None, [f"push paused: {', '.join(touched)}"]


def people_in_the_way(sim: Simulation, ex: Exec) -> list[str]:
    """People the next step of ``ex`` would touch (robot disc swept along the step;
    a held obstacle's swept footprint, by the one sweep rule); empty: free."""
    humans = sim.humans()
    if not humans:
        return []
    m = ex.current
    x, y = sim.pose.x, sim.pose.y
    sweep = None
    if m.op == "rotate":
        return []
    if m.op == "turn":
        assert m.obstacle is not None
        d = wrap_angle(m.yaw - sim.pose.yaw)
        if abs(d) > sim.options.rotation_step + 1e-12:
            d = math.copysign(sim.options.rotation_step, d)
        sweep = swept_rotation(sim.truth.obstacles[m.obstacle].polygon, x, y, d)
        nx, ny = x, y
    else:
        nx, ny, _ = step_towards(x, y, m.x, m.y, sim.step_length)
        if m.op != "move" and m.obstacle is not None:
            poly = sim.truth.obstacles[m.obstacle].polygon
            sweep = swept_footprint(poly, nx - x, ny - y)
    seg = shapely.linestrings([(x, y), (nx, ny)]) if (nx, ny) != (x, y) else None
    out = []
    for h in humans:
        c = shapely.points(h.position)
        d_robot = math.hypot(h.x - x, h.y - y) if seg is None else float(shapely.distance(seg, c))
        if d_robot < sim.radius + h.radius - CONTACT_TOL or (
            sweep is not None and float(shapely.distance(sweep, c)) < h.radius
        ):
            out.append(h.id)
    return out


def plan_around_people(sim: Simulation, gi: int, goal: Pose, g: GoalState) -> Exec | None:
    """A plan from here with the people the robot sees (seen within
    :data:`PERSON_SEEN_S`) as unmovable discs (their radius plus twice the contact
    tolerance), or None if there is none (then the robot
    keeps its plan and waits on)."""
    k = sim.knowledge.copy()
    now = sim.step_index * sim.dt
    for h in sim.knowledge.humans.values():
        if now - h.time_s > PERSON_SEEN_S:
            continue  # seen a while ago: elsewhere by now
        disc = shapely.Point(h.position).buffer(h.radius + 2 * CONTACT_TOL, quad_segs=8)
        k.set_obstacle(
            KnownObstacle(PERSON_PREFIX + h.id, disc, "person", complete=True, blacklisted=True)
        )
    alt = plan_once(sim, gi, goal, PERSON_IN_THE_WAY, g, knowledge=k)
    return alt if alt.plan.found else None


def ask_to_pass(
    sim: Simulation,
    human_id: str,
    keep_clear: shapely.Geometry,
    personal_space_m: float = 0.0,
    front_time_s: float = 0.0,
) -> str:
    """Level 3: ask person ``human_id`` to let robot ``sim`` pass, keeping ``keep_clear``
    free and, on their way aside, the robot out of their personal space
    (``personal_space_m``, ``front_time_s``: the scenario's ``people`` settings;
    :meth:`~snamo.people.crowd.Crowd.ask_to_yield`); counted in the goal's
    ``pass_requests``. Returns the event for the trace ("asked h1 to let ... pass")."""
    assert sim.crowd is not None, "no people in this run"
    if sim.goal_state is not None:
        sim.goal_state.report.pass_requests += 1
    return sim.crowd.ask_to_yield(
        human_id, None, keep_clear, sim.id, personal_space_m, front_time_s
    )
