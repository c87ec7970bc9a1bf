"""Stepping aside (an evasion): the robot chosen to break a deadlock, or a parked robot
asked to give way, plans a navigation move to a place off the others' ways
(:class:`~.ways.Ways`), goes there (the collision guard may hold it), waits there until
the others have passed (or long enough), and plans towards its goal again; a parked
robot parks again where it stepped aside. Run by the coordinator (:mod:`.coordinator`),
whose reactions and deadlock bookkeeping it uses."""

from __future__ import annotations

from collections.abc import Generator
from typing import Any

from snamo.geometry import Pose
from snamo.sim.coordination.state import Evasion
from snamo.sim.planning import exec_of, plan_with
from snamo.sim.simulator import GoalState, Simulation
from snamo.sim.validity import Exec

#: The coordinator (:class:`~.coordinator.Coordinator`, which imports this module:
#: sim/ imports downward only).
Coordinator = Any

#: Navigation plans tried towards places to step aside, per try to break a deadlock.
MAX_EVASION_TRIES = 24


def evading(
    co: Coordinator, a: Simulation, gi: int, goal: Pose, ex: Exec, g: GoalState
) -> Exec | list[str] | None:
    """The coordinator's decision before a step of ``a``, which steps aside: plan the
    move aside, follow it, wait aside, then plan towards the goal again."""
    st = co.state[a.id]
    ev = st.evade
    assert ev is not None
    if ev.phase == "plan":
        st.phase, st.hard, st.waiting_on, st.wait_left = "free", False, frozenset(), 0
        new = evasion_exec(co, a, gi, g, ev)
        if new is None:
            st.evade = None
            co.event("evade", (a.id,), "no place to step aside")
            if ev.deadlock is not None:  # another robot of the cycle, or other places
                co.give_way(ev.deadlock, ev.members)
            return co.wait(a, frozenset(ev.members) - {a.id}, True, "cannot step aside")
        ev.phase, ev.exec = "go", new
        g.report.evasions += 1
        a.evading = True
        return new
    if ev.phase == "go":
        if ex is not ev.exec:  # the evasion was given up (re-planned for another reason)
            st.evade, a.evading = None, False
            return None
        if ex.done or not ex.plan.found:
            a.evading = False
            ev.phase, ev.wait_left = "wait", co.cfg.evade_wait
            length = sum(c.length for c in ex.plan.components)
            g.report.evasion_length += length
            co.event("evaded", (a.id,), f"{length:.2f} m")
            ev.cap = (
                co.cfg.evade_wait
                + 4 * co.cfg.wait_max
                + sum(
                    co.ways.way_length(b) / b.step_length
                    for b in co.agents
                    if b.id in ev.members and b is not a
                )
            )
        else:
            held = co.found.guard(a, ex)
            if not held:
                return None
            ev.held += 1
            if ev.held > 4 * co.cfg.wait_max + 10:
                st.evade, a.evading = None, False
                if ev.deadlock is not None and ev.exec is not None:
                    end = ev.exec.motions[-1] if ev.exec.motions else None
                    if end is not None:
                        co.tried.setdefault(ev.deadlock, set()).add((a.id, end.x, end.y))
                return co.replan(a, gi, goal, g, "evasion blocked", frozenset())
            return [f"held while stepping aside: {', '.join(held)}"]
    ev.waited += 1
    if ev.wait_left > 0:
        ev.wait_left -= 1
        return ["wait aside"]
    passed = ev.deadlock is None or co.ways.passed(a, ev)
    if not passed and ev.waited < ev.cap:
        return ["wait aside for the others to pass"]
    st.evade = None
    if passed:
        co.mark_resolved(ev, a)
    return co.replan(a, gi, goal, g, "after evasion", frozenset())


def evasion_exec(co: Coordinator, a: Simulation, gi: int, g: GoalState, ev: Evasion) -> Exec | None:
    """Plan ``a``'s move to the best place of ``ev`` (found now when it has none): off
    every other member's remaining way, reachable among the robots (None: none)."""
    others = [b for b in co.agents if b is not a]
    k = co.planning_knowledge(a, frozenset(b.id for b in others))
    places = ev.spots if ev.spots is not None else co.ways.spots(a, ev.members)
    tried = co.tried.setdefault(ev.deadlock, set()) if ev.deadlock is not None else set()
    nav, plans = co.ways.nav_of(a), 0
    for p in places:  # the tries are not plans of the run: only the one followed
        if (a.id, p.x, p.y) in tried:
            continue
        tried.add((a.id, p.x, p.y))
        plan = plan_with(a, nav, k, Pose(p.x, p.y, a.pose.yaw))
        if plan.found:
            return exec_of(a, plan, gi, "evade", g, k)
        plans += 1
        if plans >= MAX_EVASION_TRIES:
            break
    return None


def step_aside(co: Coordinator, a: Simulation) -> Generator[None, None, None]:
    """The steps of parked robot ``a`` asked to step aside (the coordinator's deadlock
    check: a hard wait on a parked robot)."""
    st = co.state[a.id]
    g = a.goal_state
    assert g is not None and st.evade is not None
    gi = g.report.index
    ex = evasion_exec(co, a, gi, g, st.evade)
    if ex is None:
        co.event("evade", (a.id,), "no place to step aside")
        st.evade = None
        return
    g.report.evasions += 1
    st.parked, a.evading = False, True
    held = 0
    while not ex.done and held < 4 * co.cfg.wait_max + 10:
        a.ex = ex
        if co.found.guard(a, ex):
            held += 1
            a.wait_step(gi, ex, g, ["held while stepping aside"])
            yield
            continue
        if a.step_once(gi, ex, g, None) is not None:
            yield
            break
        yield
    a.evading = False
    length = sum(c.length for c in ex.plan.components) if ex.done else 0.0
    g.report.evasion_length += length
    co.event("evaded", (a.id,), f"{length:.2f} m")
    st.evade, st.parked = None, True
