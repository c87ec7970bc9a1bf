"""Pushes that can go wrong (issue 23): the push model, noisy execution, the closed
loop, and the promises and metrics under uncertainty."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import shapely
import yaml
from hypothesis import example, given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon, box

from snamo.errors import ScenarioError
from snamo.geometry import CONTACT_TOL, Pose
from snamo.planners.social import TabooLayer
from snamo.scenario.load import default_scenario_path, scenario_from_dict
from snamo.scenario.write import scenario_to_dict
from snamo.sim import promises
from snamo.sim.push_noise import PushSampler, edge_offset
from snamo.sim.simulator import SimOptions, Simulation
from snamo.sim.taboo_ends import penetration_depth
from snamo.world.push_model import BUILTIN, BUILTIN_DEFAULT, PushModel, PushNoise, effective_model
from snamo.world.world import TabooZone
from worlds import corridor_world

# --------------------------------------------------------------------------- the model


def _two_rooms() -> dict:
    return yaml.safe_load(default_scenario_path().read_text())


def _load(push_model: object) -> object:
    d = _two_rooms()
    d["push_model"] = push_model
    return scenario_from_dict(d, "f.yaml")


@pytest.mark.parametrize(
    ("model", "path", "words"),
    [
        ({"chiar": {"drift": 0.1}}, "push_model.chiar", "unknown obstacle class 'chiar'"),
        ({"box": {"drift": -0.1}}, "push_model.box.drift", "negative"),
        ({"box": {"turn_deg": -1}}, "push_model.box.turn_deg", "negative"),
        ({"box": {"slip": 1.5}}, "push_model.box.slip", "<= 1"),
        ({"box": {"drift": "much"}}, "push_model.box.drift", "number"),
        ({"box": {"dirft": 0.1}}, "push_model.box.dirft", "unknown key"),
        ([0.1], "push_model", "mapping"),
    ],
)
def test_push_model_errors_name_field_and_problem(model: object, path: str, words: str) -> None:
    with pytest.raises(ScenarioError) as e:
        _load(model)
    text = str(e.value)
    assert f"{path}:" in text and words in text and "f.yaml" in text


def test_push_model_classes_keys_and_round_trip() -> None:
    s = _load({"box": {"drift": 0.1}, "bin": {"slip": 0.4}, "default": {"turn_deg": 7}})
    m = s.push_model
    assert m is not None
    # a key left out takes the built-in value of its class (or of the built-in default)
    assert m.for_class("box") == PushNoise(0.1, BUILTIN["box"].turn_deg, BUILTIN["box"].slip)
    assert m.for_class("bin") == PushNoise(BUILTIN["bin"].drift, BUILTIN["bin"].turn_deg, 0.4)
    # a class not listed takes the file's default entry
    assert m.for_class("chair") == PushNoise(BUILTIN_DEFAULT.drift, 7.0, BUILTIN_DEFAULT.slip)
    back = scenario_from_dict(scenario_to_dict(s))
    assert back.push_model == m
    assert scenario_to_dict(s)["push_model"] == {
        "box": {"drift": 0.1},
        "bin": {"slip": 0.4},
        "default": {"turn_deg": 7.0},
    }
    assert "push_model" not in scenario_to_dict(_load(None))


def test_scale_rules() -> None:
    assert effective_model(None, None) == (None, 0.0)  # no model: exact pushes by default
    assert effective_model(PushModel(), None)[1] == 1.0  # a model: on by default
    assert effective_model(PushModel(), 0.0) == (None, 0.0)
    m, f = effective_model(None, 2.0)  # no model, noise asked: the built-ins, scaled
    assert f == 2.0 and m is not None
    chair = BUILTIN["chair"]
    assert m.for_class("chair").drift == pytest.approx(2 * chair.drift)
    # slip scales by its hazard: two metres at scale 1 == one metre at scale 2
    assert m.for_class("chair").slip == pytest.approx(chair.slip_probability(2.0))
    assert m.for_class("cabinet") == BUILTIN_DEFAULT.scaled(2.0)
    with pytest.raises(ValueError, match="push noise"):
        effective_model(None, -1.0)


def test_sampler_matches_the_model() -> None:
    """Drift and turn rates have the model's standard deviation; the slip distance makes
    a slip within L metres as likely as the model says; the same seed, the same draws."""
    n = PushNoise(drift=0.2, turn_deg=10.0, slip=0.3)
    model = PushModel((("box", n),))
    a = PushSampler(model, 1.0, 7, "robot_0")
    draws = [a.draw("box") for _ in range(4000)]
    drift = np.array([d.drift_rate for d in draws])
    turn = np.array([d.turn_rate for d in draws])
    slip = np.array([d.slip_at for d in draws])
    assert drift.std() == pytest.approx(0.2, rel=0.06)
    assert turn.std() == pytest.approx(math.radians(10.0), rel=0.06)
    for length in (0.5, 1.0, 3.0):
        assert (slip <= length).mean() == pytest.approx(n.slip_probability(length), abs=0.03)
    b = PushSampler(model, 1.0, 7, "robot_0")
    assert [b.draw("box") for _ in range(50)] == draws[:50]
    c = PushSampler(model, 1.0, 8, "robot_0")
    assert [c.draw("box") for _ in range(50)] != draws[:50]


def test_edge_offset_of_the_facing_edge() -> None:
    b = box(1.0, -0.5, 2.0, 0.7)  # the west edge faces a robot at the origin heading east
    assert edge_offset(b, 0.0, 0.0, 1.0, 0.0) == pytest.approx(0.1)
    assert edge_offset(b, 0.0, 0.3, 1.0, 0.0) == pytest.approx(-0.2)


# --------------------------------------------------------------------------- execution


def _corridor(model: PushModel | None, **kw: object) -> object:
    s = corridor_world(**kw)  # type: ignore[arg-type]
    return replace(s, push_model=model)


def _run(s: object, seed: int = 0, **opt: object):  # type: ignore[no-untyped-def]
    return Simulation(s, "snamo", seed, SimOptions(**opt)).run()  # type: ignore[arg-type]


def _poses(res) -> list[tuple[float, float, float]]:  # type: ignore[no-untyped-def]
    return [(st.pose.x, st.pose.y, st.pose.yaw) for st in res.trace.steps]


def test_noise_zero_is_todays_execution() -> None:
    """No model, a model at scale 0 and a model ignored: the same steps, the same report."""
    plain = _run(_corridor(None))
    model = PushModel((("box", PushNoise(0.5, 30.0, 0.5)),))
    off = _run(_corridor(model), push_noise=0.0)
    assert _poses(off) == _poses(plain)
    a, b = plain.report.to_dict(), off.report.to_dict()
    for d in (a, b):
        d.pop("wall_time_s"), d.pop("timings_s"), d["totals"].pop("planning_time_s")
        for g in d["goals"]:
            for k in ("planning_time_s", "first_plan_time_s", "wall_time_s"):
                g.pop(k)
    assert a == b
    assert "push_noise" not in a["options"]
    assert plain.report.goals[0].pushes == 1 and plain.report.goals[0].drift_corrections == 0


def test_noisy_runs_repeat_per_seed() -> None:
    model = PushModel((("box", PushNoise(0.3, 20.0, 0.0)),))
    s = _corridor(model)
    a, b, c = _run(s, 3), _run(s, 3), _run(s, 4)
    assert _poses(a) == _poses(b)
    ta = [st.truth["box_1"].wkt for st in a.trace.steps]
    assert ta == [st.truth["box_1"].wkt for st in b.trace.steps]
    assert ta != [st.truth["box_1"].wkt for st in c.trace.steps]
    assert a.report.options["push_noise"] == 1.0
    g = a.report.goals[0]
    assert g.max_drift > 0.0 and g.drift_corrections > 0


def _overlaps(poly: Polygon, others: list[Polygon]) -> bool:
    shrunk = poly.buffer(-CONTACT_TOL, join_style="mitre")
    return any(shrunk.intersects(o) for o in others)


@settings(max_examples=5)
@given(
    drift=st.floats(0.0, 1.5),
    turn=st.floats(0.0, 90.0),
    seed=st.integers(0, 10_000),
    box_y=st.floats(2.35, 2.65),
)
@example(drift=1.5, turn=90.0, seed=0, box_y=2.35)
def test_a_drifting_push_never_collides(drift: float, turn: float, seed: int, box_y: float) -> None:
    """However far the box drifts and turns in the corridor, it never overlaps a wall, the
    world's bounds or the robot (checked on the trace with plain shapely)."""
    s = corridor_world()
    o = s.world.obstacles["box_1"]
    moved = replace(o, polygon=shapely.affinity.translate(o.polygon, 0.0, box_y - 2.5))
    world = replace(s.world, obstacles={"box_1": moved})
    s = replace(s, world=world, push_model=PushModel((("box", PushNoise(drift, turn, 0.0)),)))
    res = Simulation(s, "snamo", seed, SimOptions(max_steps_per_goal=300, diagnose=False)).run()
    walls = [w.polygon for w in s.world.walls]
    x0, y0, x1, y1 = s.world.bounds
    inside = box(x0, y0, x1, y1)
    for step in res.trace.steps:
        p = step.truth["box_1"]
        assert not _overlaps(p, walls), step.index
        assert inside.buffer(CONTACT_TOL).contains(p), step.index
        robot = shapely.points(step.pose.x, step.pose.y).buffer(s.robot.radius - CONTACT_TOL)
        assert not _overlaps(p, [robot]) or p.distance(shapely.points(step.pose.xy)) >= (
            s.robot.radius - CONTACT_TOL
        ), step.index


def test_slip_is_detected_and_handled() -> None:
    """A push that always slips: each slip ends the push and makes a re-plan (the robot
    re-approaches); after three the box is given up (blacklisted), never pushed blindly."""
    s = _corridor(PushModel((("box", PushNoise(0.0, 0.0, 1.0)),)))
    res = _run(s)
    g = res.report.goals[0]
    assert g.push_slips == 3 and g.replan_reasons.get("slip") == 3
    events = [e for st in res.trace.steps for e in st.events]
    assert sum(e.startswith("slip: contact with box_1 lost") for e in events) == 3
    assert "gave up box_1 after 3 slips" in events
    assert res.knowledge.obstacles["box_1"].blacklisted
    assert not g.reached  # the corridor's only way is through the box
    # the box never moved: a slip leaves it where the contact was lost
    assert res.truth.obstacles["box_1"].polygon.equals(s.world.obstacles["box_1"].polygon)


def test_occasional_slips_are_recovered() -> None:
    """With slips likely but not certain, the robot re-approaches and still gets there."""
    s = _corridor(PushModel((("box", PushNoise(0.02, 2.0, 0.6)),)))
    for seed in range(6):
        g = _run(s, seed).report.goals[0]
        assert g.reached
        if g.push_slips:
            assert g.replan_reasons.get("slip") == g.push_slips
            break
    else:
        pytest.fail("no seed slipped: the test no longer exercises a recovery")


def test_drift_beyond_tolerance_replans() -> None:
    s = _corridor(PushModel((("box", PushNoise(0.6, 0.0, 0.0)),)))
    g = _run(s, 1, drift_tolerance=0.05).report.goals[0]
    assert g.drift_replans >= 1 and g.replan_reasons.get("drift") == g.drift_replans
    assert g.reached


# --------------------------------------------------------------------------- promises


def _fake_sim(zones: list[Polygon]) -> SimpleNamespace:
    world = SimpleNamespace(obstacles={"b": SimpleNamespace(polygon=box(0, 0, 1, 1))})
    return SimpleNamespace(
        social_placement=True,
        taboo=TabooLayer(tuple(TabooZone(f"z{i}", z) for i, z in enumerate(zones))),
        knowledge=SimpleNamespace(obstacles={}),
        truth=world,
        step_index=5,
        planner_name="snamo",
        scenario=SimpleNamespace(name="t"),
    )


def test_placement_promise_under_noise_is_on_the_planned_end() -> None:
    """With noisy pushes, the true footprint may end in a zone (measured, not a bug); a
    planned end in a zone is still a broken promise, except for the allowed stops."""
    sim = _fake_sim([box(0.5, 0.0, 2.0, 1.0)])  # the true box intrudes
    clear = box(3.0, 0.0, 4.0, 1.0)
    promises.check_push_end(sim, "b", promises.END, planned_end=clear)  # measured only
    with pytest.raises(promises.PromiseViolation, match="planned a push of b"):
        promises.check_push_end(sim, "b", promises.END, planned_end=box(1.5, 0, 2.5, 1))
    for how in (promises.SLIP, promises.DRIFT, promises.FAILED):
        promises.check_push_end(sim, "b", how, planned_end=box(1.5, 0, 2.5, 1))
    with pytest.raises(promises.PromiseViolation):  # exact pushes: the truth, as before
        promises.check_push_end(sim, "b", promises.END)


# --------------------------------------------------------------------------- metrics


def _depth_by_axes(fp: Polygon, zone: Polygon) -> float:
    """The shortest translation separating two convex polygons, by the separating axis
    theorem: the least overlap of their projections on the edge normals of both."""
    if fp.intersection(zone).area <= 0.0:
        return 0.0
    a = np.asarray(fp.exterior.coords)[:-1]
    b = np.asarray(zone.exterior.coords)[:-1]
    best = math.inf
    for poly in (a, b):
        edges = np.roll(poly, -1, axis=0) - poly
        for ex, ey in edges:
            n = np.array([-ey, ex]) / math.hypot(ex, ey)
            pa, pb = a @ n, b @ n
            overlap = min(pa.max() - pb.min(), pb.max() - pa.min())
            best = min(best, overlap)
    return best


@settings(max_examples=40)
@given(
    x=st.floats(-1.0, 2.0),
    y=st.floats(-1.0, 2.0),
    w=st.floats(0.2, 1.5),
    h=st.floats(0.2, 1.5),
    angle=st.floats(0.0, 90.0),
)
def test_penetration_depth_against_a_direction_search(
    x: float, y: float, w: float, h: float, angle: float
) -> None:
    zone = Polygon([(0, 0), (2, 0), (2.5, 1.2), (0.3, 1.5)])
    fp = shapely.affinity.rotate(box(x, y, x + w, y + h), angle)
    expected = _depth_by_axes(fp, zone)
    assert penetration_depth(fp, zone) == pytest.approx(expected, abs=1e-9)


def test_taboo_end_fields_against_shapely() -> None:
    """A box planned to end 3 cm from a zone drifts into it: the report's taboo end has the
    area and depth plain shapely gives, the planned clearance, and says it was foreseeable
    under a model that expects more drift than that margin."""
    from snamo.sim.taboo_ends import taboo_ends
    from snamo.world.world import Obstacle, World

    zone = box(2.0, 0.0, 3.0, 1.0)
    true = box(1.1, 0.2, 2.2, 0.8)  # 0.2 m into the zone
    planned = box(0.87, 0.2, 1.97, 0.8)  # 3 cm short of it
    world = World((0, 0, 5, 5), (), {"b": Obstacle("b", "chair", true)}, (TabooZone("z", zone),))
    model = PushModel.builtin()
    (end,) = taboo_ends(["b"], world, {"b": (planned, 1.0)}, model)
    assert end.area == pytest.approx(true.intersection(zone).area)
    assert end.depth == pytest.approx(0.2)
    assert end.planned_clearance == pytest.approx(planned.distance(zone))
    assert end.expected_drift == pytest.approx(BUILTIN["chair"].drift * 1.0)
    assert end.foreseeable and end.cause == "execution" and end.zones == ["z"]
    (exact,) = taboo_ends(["b"], world, {"b": (true, 1.0)}, None)
    assert exact.cause == "planned" and exact.planned_clearance == 0.0
    _ = Pose  # (imported for symmetry with the other simulator tests)


# --------------------------------------------------------------------------- batch, CLI

U_HEADER = (
    "job_key,scenario_path,planner,seed,goal_index,job_rows,status,error,push_cost,goals,"
    "push_noise,reached,transit_length,push_length,sim_time_s,taboo_intrusions,taboo_ends,"
    "taboo_ends_foreseeable,taboo_end_depth,push_slips,drift_replans,planning_time_s"
)
U_ROWS = """\
a0,s/one.yaml,snamo,0,0,2,ok,,2.0,2,0.0,true,2.0,1.0,10.0,0,0,0,0.0,0,0,0.1
a0,s/one.yaml,snamo,0,1,2,ok,,2.0,2,0.0,true,2.0,1.0,20.0,0,0,0,0.0,0,0,0.1
a1,s/one.yaml,snamo,0,0,2,ok,,2.0,2,1.0,true,2.0,1.0,12.0,1,1,1,0.05,1,0,0.1
a1,s/one.yaml,snamo,0,1,2,ok,,2.0,2,1.0,false,2.0,1.0,30.0,0,0,0,0.0,2,1,0.1
b1,s/one.yaml,namo,0,0,1,ok,,2.0,1,1.0,true,2.0,1.0,8.0,2,2,1,0.3,0,0,0.1
"""


def test_summary_against_push_noise(tmp_path: Path) -> None:
    from snamo.batch.results import RESULTS_CSV, load_rows
    from snamo.batch.summary import UNCERTAINTY_PLOT, plot_figures, summarize

    (tmp_path / RESULTS_CSV).write_text(U_HEADER + "\n" + U_ROWS, encoding="utf-8")
    rows = load_rows(tmp_path)
    s = summarize(rows)
    # the noisy jobs are their own groups in the per-planner table ...
    assert set(s["planners"]) == {"namo noise=1", "snamo", "snamo noise=1"}
    unc = s["uncertainty"]
    assert list(unc) == ["namo", "snamo"]
    exact, noisy = unc["snamo"]
    assert (exact["push_noise"], noisy["push_noise"]) == (0.0, 1.0)
    assert exact["success_rate"] == 1.0 and noisy["success_rate"] == 0.5
    # taboo ends are a job's final state: a1's last goal has none
    assert noisy["taboo_ends"] == 0 and unc["namo"][0]["taboo_ends"] == 2
    assert unc["namo"][0]["taboo_ends_foreseeable"] == 1
    assert exact["time_to_goal_s"]["mean"] == 15.0 and noisy["time_to_goal_s"]["mean"] == 12.0
    assert noisy["push_slips"] == 3 and noisy["drift_replans"] == 1
    assert UNCERTAINTY_PLOT in plot_figures(rows)
    assert "uncertainty" not in summarize([r for r in rows if not r["push_noise"]])


def test_job_keys_unchanged_without_noise() -> None:
    """Batches of earlier versions resume: default settings hash as before."""
    from snamo.batch.jobs import JobSettings

    assert set(JobSettings().as_dict()) == {
        "occlusion",
        "max_steps_per_goal",
        "max_plans_per_goal",
        "overrides",
    }
    assert JobSettings.make(push_noise=1.0).as_dict()["push_noise"] == 1.0


def test_cli_push_noise(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from snamo.cli.main import app

    bad = CliRunner().invoke(app, ["run", "--push-noise", "-1", "-o", str(tmp_path / "x")])
    assert bad.exit_code == 2 and "--push-noise" in bad.output
    out = tmp_path / "run"
    ok = CliRunner().invoke(app, ["run", "--push-noise", "2", "-q", "--no-trace", "-o", str(out)])
    assert ok.exit_code == 0, ok.output
    report = json.loads((out / "report.json").read_text())
    assert report["options"]["push_noise"] == 2.0
    assert all("taboo_ends" in g and "push_slips" in g for g in report["goals"])
