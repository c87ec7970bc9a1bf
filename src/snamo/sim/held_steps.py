"""What a step's outcome does to the run, whichever loop executed it (the exact step of
:mod:`snamo.sim.stepping` or the closed loop of :mod:`snamo.sim.noisy_push`): a step of
a held obstacle done (the obstacle moved in the truth, its index and the robot's
knowledge) or failed (the obstacle blacklisted), a push ended (the placement promise),
and a motion ended (the plan goes on with the next one; the end of an observation
component is a look to check)."""

from __future__ import annotations

from typing import Any

from shapely.geometry import Polygon

from snamo.planners.plan import Kind
from snamo.sim import promises
from snamo.sim.validity import Exec
from snamo.world.world import Obstacle

#: The robot's simulation (:class:`snamo.sim.simulator.Simulation`, which imports this
#: module: sim/ imports downward only) and its goal state.
Simulation = Any
GoalState = Any


def held_step_failed(
    sim: Simulation, ex: Exec, g: GoalState, oid: str, blockers: list[str]
) -> tuple[str, str | None, list[str]]:
    """A push, pull or turn step of ``oid`` is stopped by ``blockers``: the obstacle
    is blacklisted, the push failed."""
    sim.knowledge.blacklist(oid)
    g.report.failed_pushes += 1
    events = [f"push of {oid} failed: {', '.join(blockers)}"]
    if ex.pushing:
        events += push_ended(sim, ex, promises.FAILED)
    return "failed-push", None, events


def held_step_done(
    sim: Simulation, ex: Exec, g: GoalState, oid: str, moved: Obstacle, new_known: Polygon
) -> None:
    """A step of a held obstacle succeeded: move it in the truth and in ``w``."""
    if not ex.pushing:
        ex.pushing = True
        g.report.pushes += 1
    sim.truth.obstacles[oid] = moved
    sim.truth_index.rebuild()
    sim.moved_ever.add(oid)
    if oid not in g.moved_ids:
        g.moved_ids.append(oid)
    sim.knowledge.move_obstacle(oid, new_known)
    ex.expected = sim.knowledge.obstacles[oid].polygon


def push_ended(sim: Simulation, ex: Exec, how: str) -> list[str]:
    """A push ended (``how``: at its end, or why it stopped): the placement promise."""
    oid = ex.plan.obstacle_id
    ex.pushing = False
    sim.executor.push_stopped()
    ex.draw, ex.push_start, ex.steer = None, None, None
    if oid is None:
        return []
    noisy = sim.push_sampler is not None or not sim.executor.exact
    promises.check_push_end(sim, oid, how, ex.planned_end if noisy else None)
    for b in ex.chain_moved:  # what a chain push pushed ahead of it (issue 21)
        promises.check_push_end(sim, b, how)
    ex.chain_moved = []
    sim.last_push[oid] = (ex.planned_end, ex.plan.push_distance)
    return [f"push of {oid} ended" if how == promises.END else f"push of {oid} stopped: {how}"]


def advance(ex: Exec, g: GoalState) -> None:
    """The current motion of ``ex`` ended: on to the next (the end of an observation
    component counts an observation, and its look is checked after the step)."""
    m = ex.current
    if m.end_of_component and m.component == Kind.OBSERVATION:
        g.report.observations += 1
        ex.looked = True
    ex.i += 1
