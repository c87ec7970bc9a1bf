"""The physics executor (issue 23, ``--executor physics``): pushes by pymunk, the same
promises at every step, deterministic, and close to the kinematic model on a
straight box push (docs/design.md, "The physics executor")."""

from __future__ import annotations

import math
import sys

import pytest
import shapely

from snamo.sim.executor import ExecutorUnavailable, KinematicExecutor, make_executor
from snamo.sim.safety import TruthIndex
from snamo.sim.simulator import SimOptions, Simulation
from snamo.world.world import Obstacle
from worlds import corridor_world, make_scenario, rect

pytest.importorskip("pymunk")

from snamo.sim.physics import CLASS_PHYSICS, PhysicsExecutor

NO_DIAG = SimOptions(diagnose=False)
PHYSICS = SimOptions(diagnose=False, executor="physics")


def _angle(p: shapely.Polygon) -> float:
    """Heading (deg) of a rectangle's first edge."""
    (x0, y0), (x1, y1) = list(p.exterior.coords)[:2]
    return math.degrees(math.atan2(y1 - y0, x1 - x0)) % 90.0


def test_physics_and_the_kinematic_model_agree_on_a_straight_box_push() -> None:
    """The corridor's box pushed 2.6 m east, centred on the robot: physics ends it within
    3 cm of the kinematic model (the robot starts 1 cm off the edge, the manipulation
    clearance, and the box slides on when the robot stops: about 2.5 cm at 0.5 m/s with
    a box's floor friction), not turned, and the run is the same otherwise."""
    s = corridor_world()
    kin = Simulation(s, "snamo", 0, NO_DIAG).run()
    phy = Simulation(s, "snamo", 0, PHYSICS).run()
    gk, gp = kin.report.goals[0], phy.report.goals[0]
    assert gk.reached and gp.reached
    assert gk.pushes == gp.pushes == 1 and gp.failed_pushes == 0
    a, b = kin.truth.obstacles["box_1"].polygon, phy.truth.obstacles["box_1"].polygon
    assert a.centroid.distance(b.centroid) < 0.03
    assert a.centroid.distance(b.centroid) > 1e-4  # physics is not the kinematic model
    assert min(_angle(b), 90.0 - _angle(b)) < 0.5
    assert phy.report.options["executor"] == "physics"
    assert "executor" not in kin.report.options


def test_physics_runs_are_deterministic() -> None:
    s = corridor_world(cls="bin")
    runs = [Simulation(s, "snamo", 3, PHYSICS).run() for _ in range(2)]
    steps = [[(st.pose, tuple(sorted(st.truth.items()))) for st in r.trace.steps] for r in runs]
    assert len(steps[0]) == len(steps[1])
    for (p0, o0), (p1, o1) in zip(steps[0], steps[1], strict=True):
        assert p0 == p1
        assert [(i, g.wkt) for i, g in o0] == [(i, g.wkt) for i, g in o1]


def _box_world(box: shapely.Polygon) -> tuple[object, TruthIndex]:
    s = make_scenario((6.0, 4.0), obstacles=[Obstacle("b", "box", box)])
    w = s.world.copy()
    return w, TruthIndex(w, 0.4)


def test_a_step_that_would_interpenetrate_is_refused_and_reported() -> None:
    """The box flush against the east wall, pushed into it: the engine cannot move it,
    the robot would enter it. The step is refused (nothing moves), naming both
    overlaps, never taken silently."""
    w, index = _box_world(rect(5.0, 1.5, 6.0, 2.5))
    ex = PhysicsExecutor(dt=0.1)
    res = ex.push_step(w, index, "b", 4.6, 2.0, 4.65, 2.0, False, False)
    assert res.failed
    assert any(b.startswith("physics: b would overlap wall:east") for b in res.blockers)
    assert any("the robot would overlap b" for b in res.blockers)
    assert ex.refused == 1
    # the kinematic model stops the same step with the sweep rule
    kin = KinematicExecutor().push_step(w, index, "b", 4.6, 2.0, 4.65, 2.0, False, False)
    assert kin.failed and "wall:east" in kin.blockers


def test_a_free_push_step_moves_the_box_without_overlap() -> None:
    """Pushed in the open, step by step: every step keeps the box clear of the robot and
    the walls by the contact tolerance (the safety invariant's rule), and the box ends
    about where the robot pushed it."""
    w, index = _box_world(rect(2.0, 1.5, 3.0, 2.5))
    ex = PhysicsExecutor(dt=0.1)
    x = 1.59
    for i in range(20):
        res = ex.push_step(w, index, "b", x, 2.0, x + 0.05, 2.0, False, i == 19)
        assert not res.failed, res.blockers
        w.obstacles["b"] = Obstacle("b", "box", res.apply(w.obstacles["b"].polygon))
        index.rebuild()
        x += 0.05
        index.check(x, 2.0, "b", f"step {i}")  # raises SafetyViolation on any overlap
    c = w.obstacles["b"].polygon.centroid
    assert 3.49 < c.x < 3.56 and abs(c.y - 2.0) < 1e-3


def test_a_held_turn_rotates_the_obstacle_with_the_robot() -> None:
    """A turn in place holding the box (a grasp: pivot and gear joints): the box turns
    with the robot about its centre and stops with it."""
    w, index = _box_world(rect(2.0, 1.5, 3.0, 2.5))
    ex = PhysicsExecutor(dt=0.1)
    res = ex.turn_step(w, index, "b", 1.59, 2.0, math.radians(22.5), True)
    assert not res.failed
    assert math.degrees(res.dtheta) == pytest.approx(22.5, abs=0.5)
    moved = res.apply(w.obstacles["b"].polygon)
    assert moved.distance(shapely.points(1.59, 2.0)) == pytest.approx(0.41, abs=0.005)


def test_chairs_roll_further_than_boxes() -> None:
    """Per class defaults: a chair on casters has far less floor friction than a box,
    so when the robot stops it slides further."""
    assert CLASS_PHYSICS["chair"].floor_mu < CLASS_PHYSICS["box"].floor_mu
    ends = {}
    for cls in ("box", "chair"):
        s = make_scenario((8.0, 4.0), obstacles=[Obstacle("b", cls, rect(2.0, 1.5, 3.0, 2.5))])
        w = s.world.copy()
        index = TruthIndex(w, 0.4)
        ex = PhysicsExecutor(dt=0.1)
        x = 1.59
        for i in range(10):
            res = ex.push_step(w, index, "b", x, 2.0, x + 0.05, 2.0, False, i == 9)
            assert not res.failed
            w.obstacles["b"] = Obstacle("b", cls, res.apply(w.obstacles["b"].polygon))
            index.rebuild()
            x += 0.05
        ends[cls] = w.obstacles["b"].polygon.bounds[0]
    assert ends["chair"] > ends["box"] + 0.05


def test_without_pymunk_the_physics_executor_says_how_to_install_it(monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "pymunk", None)
    with pytest.raises(ExecutorUnavailable, match=r"pip install 'snamo\[physics\]'"):
        make_executor("physics")
    with pytest.raises(ValueError, match="unknown executor 'fast'"):
        make_executor("fast")


def test_the_cli_refuses_an_unknown_executor_and_a_missing_engine(monkeypatch, tmp_path) -> None:
    from typer.testing import CliRunner

    from snamo.cli.main import app

    runner = CliRunner()
    r = runner.invoke(app, ["run", "--executor", "fast", "-q", "-o", str(tmp_path / "a")])
    assert r.exit_code == 2 and "choose one of kinematic, physics" in r.output
    monkeypatch.setitem(sys.modules, "pymunk", None)
    for cmd in (["run"], ["compare", "--planners", "snamo"]):
        r = runner.invoke(app, [*cmd, "--executor", "physics", "-q", "-o", str(tmp_path / "b")])
        assert r.exit_code == 2 and "pip install 'snamo[physics]'" in r.output, r.output


def test_a_batch_on_physics_is_another_job_and_the_default_keeps_the_keys() -> None:
    from snamo.batch.jobs import Job, JobSettings

    def key(settings: JobSettings) -> str:
        return Job("w.yaml", "0" * 64, "snamo", 0, settings).key

    assert key(JobSettings.make()) == key(JobSettings())
    assert "executor" not in JobSettings.make().as_dict()
    assert key(JobSettings.make(executor="physics")) != key(JobSettings.make())
