"""One closed loop for every executor (issue 23, docs/design.md "Pushes that can go
wrong"): a push that is not exact (the push model, or an executor that is not exact,
``--executor physics``) goes through the same contact correction, drift re-plan and
slip handling. Here the world's response is an executor of the test's own, whose
moves are known exactly, then the physics engine itself."""

from __future__ import annotations

import math

import pytest
import shapely

from snamo.sim.held import HeldMove
from snamo.sim.simulator import SimOptions, Simulation
from worlds import corridor_world

NO_DIAG = SimOptions(diagnose=False)


class Scripted:
    """An inexact executor: the obstacle follows the robot, plus ``side`` metres to the
    left of the motion per step; at the ``slip_at``-th push step (counted over the run,
    once) it shoots 0.2 m ahead, away from the robot (the contact is lost)."""

    name = "scripted"
    exact = False

    def __init__(self, side: float = 0.0, slip_at: int | None = None) -> None:
        self.side, self.slip_at, self.n = side, slip_at, 0
        self.heading: float | None = None

    def push_step(self, truth, index, oid, x, y, nx, ny, grasp, release) -> HeldMove:
        blockers = index.push_blockers(oid, x, y, nx, ny)
        if blockers:
            return HeldMove(tuple(blockers))
        self.n += 1
        # a push moves the obstacle with the robot's forward motion (a robot sliding
        # along the pushed face, re-centring or steering, does not drag it sideways)
        if self.heading is None:  # the push's direction: its first step's
            self.heading = math.atan2(ny - y, nx - x)
        hx, hy = math.cos(self.heading), math.sin(self.heading)
        f = (nx - x) * hx + (ny - y) * hy
        dx, dy = f * hx, f * hy
        n = math.hypot(dx, dy) or 1.0
        ahead = 0.2 if self.n == self.slip_at else 0.0
        lx, ly = -dy / n * self.side, dx / n * self.side
        move = HeldMove(dx=dx + lx + ahead * dx / n, dy=dy + ly + ahead * dy / n)
        # an executor answers only moves that overlap nothing (the Executor protocol):
        # a drift the one sweep rule blocks is dropped, as the push model drops it
        after = move.apply(truth.obstacles[oid].polygon)
        if index.drift_blockers(oid, move.dx, move.dy, (x, y), 0.0, after, ((x, y), (nx, ny))):
            return HeldMove(dx=dx + ahead * dx / n, dy=dy + ahead * dy / n)
        return move

    def turn_step(self, truth, index, oid, x, y, dtheta, release) -> HeldMove:
        return HeldMove(dtheta=dtheta, cx=x, cy=y)

    def push_stopped(self) -> None:
        self.heading = None


def _run(executor: Scripted, **opts):
    s = corridor_world()
    sim = Simulation(s, "snamo", 0, SimOptions(diagnose=False, **opts))
    sim.executor = executor
    return sim.run()


def test_an_inexact_executor_gets_contact_correction_and_drift_replans() -> None:
    """The box creeps 1 cm left per 5 cm pushed: the robot, watching it, re-centres on
    its edge (corrections), re-plans when it is off its planned pose by more than the
    tolerance, and still reaches the goal; the exact kinematic run does none of it."""
    run = _run(Scripted(side=0.01), drift_tolerance=0.05)
    g = run.report.goals[0]
    assert g.reached
    assert g.drift_corrections > 0
    assert g.drift_replans >= 1 and g.replan_reasons.get("drift", 0) >= 1
    assert g.max_drift > 0.05
    exact = Simulation(corridor_world(), "snamo", 0, NO_DIAG).run().report.goals[0]
    assert exact.drift_corrections == exact.drift_replans == 0 and exact.max_drift == 0.0


def test_an_inexact_executor_whose_obstacle_leaves_the_contact_is_a_slip() -> None:
    """At its 10th push step the box runs 0.2 m ahead of the robot: the robot feels the
    load drop (a slip), the push ends there, it re-plans (a re-approach) and reaches
    the goal; the box is where the executor put it (the robot does not carry it)."""
    run = _run(Scripted(slip_at=10))
    g = run.report.goals[0]
    assert g.reached
    assert g.push_slips == 1 and g.replan_reasons.get("slip", 0) == 1
    slips = [st for st in run.trace.steps if st.action == "slip"]
    assert len(slips) == 1
    k = next(i for i, st in enumerate(run.trace.steps) if st.action == "slip")
    box = run.trace.steps[k].truth["box_1"]
    robot = shapely.points(run.trace.steps[k].pose.x, run.trace.steps[k].pose.y)
    assert box.distance(robot) > 0.4 + 0.15  # left ahead, out of contact


def test_physics_pushes_go_through_the_closed_loop() -> None:
    """Under the physics engine the same loop watches the box: its largest deviation
    from the planned pose is measured (the slide when the robot stops), where exact
    pushes measure none."""
    pytest.importorskip("pymunk")
    s = corridor_world()
    phy = Simulation(s, "snamo", 0, SimOptions(diagnose=False, executor="physics")).run()
    g = phy.report.goals[0]
    assert g.reached and g.push_slips == 0
    assert 0.0 < g.max_drift < 0.05
