"""Several robots from the command line: ``snamo generate --robots``, the report tables
of ``snamo summarize`` / ``snamo compare``, ``snamo run`` and batch rows of a
multi-robot world (issue 12)."""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from pathlib import Path
from typing import Any

import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from rich.console import Console
from typer.testing import CliRunner

from snamo.batch.jobs import Job, JobSettings, sha256_bytes
from snamo.batch.rows import make_rows
from snamo.batch.summary import summarize, summary_table
from snamo.cli import report_view
from snamo.cli.main import app
from snamo.cli.report_view import compare_lines, report_lines
from snamo.importers import load_scenario
from snamo.scenario.model import Scenario
from snamo.sim.report import GoalReport, MultiRunReport, RunReport
from snamo.worldgen import GenerationError, build_world, generate_files
from snamo.worldgen.placement import robot_gap

runner = CliRunner()

#: sha256 of ``snamo generate`` (default arguments) before ``--robots`` existed: one robot
#: must keep writing today's file, byte for byte.
DEFAULT_WORLD_SHA256 = "f1bccb52e9e7d3dd400a7741fe0e89c659f71d7931002f3bd627b09b36a258f4"


def _render(items: list[Any], width: int = 80) -> list[str]:
    con = Console(width=width, record=True, color_system=None, force_terminal=False)
    for item in items:
        con.print(item)
    return [ln.rstrip() for ln in con.export_text().splitlines()]


def _poses(s: Scenario) -> list[tuple[str, float, float]]:
    return [(r.id, p.x, p.y) for r in s.robots for p in (r.start, *r.goals)]


# --------------------------------------------------------------------------- generate


def test_generate_robots_3_loads_with_3_distinct_non_overlapping_robots(tmp_path: Path) -> None:
    args = ["generate", "--rooms", "4", "--size", "12x10", "-n", "12", "--robots", "3"]
    r = runner.invoke(app, [*args, "-o", str(tmp_path / "a")])
    assert r.exit_code == 0, r.output
    path = Path(r.stdout.strip())
    assert path.name == "gen-r4-o12-12x10-s0-0-3robots.yaml"
    text = path.read_text(encoding="utf-8")
    assert "\nrobots:\n" in text and "\nrobot:\n" not in text
    s = load_scenario(path)
    assert [rb.id for rb in s.robots] == ["robot_0", "robot_1", "robot_2"]
    rad = s.robot.radius
    # every pose of a robot is at least robot_gap from every pose of another (discs apart)
    for (a, ax, ay), (b, bx, by) in itertools.combinations(_poses(s), 2):
        if a != b:
            assert math.hypot(ax - bx, ay - by) >= robot_gap(rad) - 1e-9 > 2 * rad
    # and clear of walls and obstacles
    for _, x, y in _poses(s):
        pt = shapely.Point(x, y)
        for w in s.world.walls:
            assert shapely.distance(w.polygon, pt) > rad
        for o in s.world.obstacles.values():
            assert shapely.distance(o.polygon, pt) > rad + 0.05
    # deterministic: the same arguments write the same bytes
    r2 = runner.invoke(app, [*args, "-o", str(tmp_path / "b")])
    assert r2.exit_code == 0
    assert (tmp_path / "b" / path.name).read_bytes() == path.read_bytes()


def test_one_robot_file_is_unchanged_and_more_robots_share_the_world(tmp_path: Path) -> None:
    r = runner.invoke(app, ["generate", "-o", str(tmp_path), "--robots", "1,2,4"])
    assert r.exit_code == 0, r.output
    names = [Path(p).name for p in r.stdout.split()]
    assert names == [
        "gen-r4-o10-10x10-s0-0.yaml",
        "gen-r4-o10-10x10-s0-0-2robots.yaml",
        "gen-r4-o10-10x10-s0-0-4robots.yaml",
    ]
    one = (tmp_path / names[0]).read_bytes()
    assert hashlib.sha256(one).hexdigest() == DEFAULT_WORLD_SHA256
    worlds = [load_scenario(tmp_path / n) for n in names]
    for s in worlds[1:]:
        assert s.world.walls == worlds[0].world.walls
        assert s.world.obstacles == worlds[0].world.obstacles
        assert s.world.taboo_zones == worlds[0].world.taboo_zones
    # the robots of a world are the first robots of any larger one
    assert worlds[0].robots == worlds[1].robots[:1]
    assert worlds[1].robots == worlds[2].robots[:2]
    assert all(len(rb.goals) == 2 for rb in worlds[2].robots)


def test_generate_robots_bad_requests_exit_2(tmp_path: Path) -> None:
    for extra, words in (
        (["--robots", "x"], "--robots must be a number"),
        (["--robots", "0"], "robots must be within 1..32"),
        (["--robots", "12", "--rooms", "1", "--size", "4x4"], "does not fit"),
    ):
        r = runner.invoke(app, ["generate", "-o", str(tmp_path), *extra])
        assert r.exit_code == 2, (extra, r.output)
        assert words in r.stderr and "Traceback" not in r.output


def test_generate_files_api_writes_each_count(tmp_path: Path) -> None:
    paths = generate_files(2, 3, (8, 6), 5, tmp_path, count=2, robots=[1, 3])
    assert [p.name for p in paths] == [
        "gen-r2-o3-8x6-s5-0.yaml",
        "gen-r2-o3-8x6-s5-0-3robots.yaml",
        "gen-r2-o3-8x6-s5-1.yaml",
        "gen-r2-o3-8x6-s5-1-3robots.yaml",
    ]
    w = build_world(2, 3, (8, 6), 5, 1, robots=3)
    assert load_scenario(paths[3]).robots == w.scenario.robots
    assert "3 robots (robot_0 to robot_2" in w.scenario.description


@settings(max_examples=max(4, settings.default.max_examples // 4))
@given(
    rooms=st.integers(1, 4),
    obstacles=st.integers(0, 12),
    robots=st.integers(2, 5),
    goals=st.integers(1, 3),
    seed=st.integers(0, 10_000),
)
def test_generated_robots_never_overlap_anything(
    rooms: int, obstacles: int, robots: int, goals: int, seed: int
) -> None:
    """Random requests: a world with its robots apart and clear of walls and obstacles,
    or a one-sentence GenerationError saying a robot does not fit."""
    try:
        s = build_world(rooms, obstacles, (9, 8), seed, robots=robots, goals=goals).scenario
    except GenerationError as e:
        assert "does not fit" in str(e)
        return
    assert [r.id for r in s.robots] == [f"robot_{k}" for k in range(robots)]
    rad = s.robot.radius
    for (a, ax, ay), (b, bx, by) in itertools.combinations(_poses(s), 2):
        assert a == b or math.hypot(ax - bx, ay - by) >= robot_gap(rad) - 1e-9
    solid = [w.polygon for w in s.world.walls] + [o.polygon for o in s.world.obstacles.values()]
    for _, x, y in _poses(s):
        assert min(shapely.distance(p, shapely.Point(x, y)) for p in solid) > rad


# --------------------------------------------------------------------------- report tables


def _goal(i: int, **kw: Any) -> GoalReport:
    return GoalReport(i, [float(i), 0.0, 0.0], **kw)


def _multi_report() -> MultiRunReport:
    """Three robots: robot_1 waits and evades once, robot_2 misses its second goal."""
    r0 = RunReport({"name": "snamo"}, {"name": "w"}, 0, [_goal(0, reached=True, steps=30)])
    r1 = RunReport(
        {"name": "snamo"},
        {"name": "w"},
        0,
        [
            _goal(
                0,
                reached=True,
                steps=50,
                wait_steps=10,
                conflicts={"robot-robot": 2, "stolen-obstacle": 1},
                evasions=1,
                evasion_length=0.75,
            )
        ],
    )
    r2 = RunReport(
        {"name": "snamo"},
        {"name": "w"},
        0,
        [
            _goal(0, reached=True, steps=20, conflicts={"concurrent-grab": 1}),
            _goal(1, reached=False, failure="no plan found", steps=5),
        ],
    )
    return MultiRunReport(
        {"name": "corridor", "goals": 4},
        7,
        [("robot_0", r0), ("robot_1", r1), ("robot_2", r2)],
        dt=0.2,
        finish_steps={"robot_0": 30, "robot_1": 60, "robot_2": 25},
        deadlocks_found=1,
        deadlocks_resolved=1,
        ticks=60,
    )


def _row(lines: list[str], first: str) -> list[str]:
    return next(ln.split() for ln in lines if ln.split()[:1] == [first])


def _line(lines: list[str], start: str) -> str:
    return next(ln for ln in lines if ln.strip().startswith(start))


def test_multi_report_shows_per_robot_table_and_totals() -> None:
    lines = _render(report_lines(_multi_report().to_dict()))
    assert max(len(ln) for ln in lines) <= 80 and "…" not in "\n".join(lines)
    assert _row(lines, "robot") == [
        "robot", "goals", "steps", "wait", "s", "confl", "evade", "evade", "m", "plan", "s",
        "done", "s",
    ]  # fmt: skip
    # id, goals reached, steps, wait s (10 steps x 0.2 s), conflicts, evasions, evade m
    assert _row(lines, "robot_1")[:7] == ["robot_1", "1/1", "50", "2.0", "3", "1", "0.75"]
    assert _row(lines, "robot_1")[-1] == "12.0"  # done at tick 60 x 0.2 s
    assert _row(lines, "robot_2")[:5] == ["robot_2", "1/2", "25", "0.0", "1"]
    assert _row(lines, "all")[:5] == ["all", "3/4", "105", "2.0", "4"]
    assert _line(lines, "makespan (s)").split()[-1] == "12.0"
    assert _line(lines, "sum of times (s)").split()[-1] == "23.0"  # (30 + 60 + 25) x 0.2
    assert _line(lines, "waiting (s)").split()[-1] == "2.0"
    assert _line(lines, "conflicts").split()[-1] == "4"
    assert _line(lines, "robot-robot").split() == ["robot-robot", "2"]
    assert _line(lines, "stolen-obstacle").split() == ["stolen-obstacle", "1"]
    assert _line(lines, "concurrent-grab").split() == ["concurrent-grab", "1"]
    assert _line(lines, "deadlocks found / resolved").split()[-3:] == ["1", "/", "1"]
    assert _line(lines, "evasion distance (m)").split()[-1] == "0.75"
    assert "robot_2: goal 2 not reached: no plan found" in lines


def test_hand_written_report_without_optional_keys() -> None:
    """The design's layout, written by hand, with keys left out: nothing raises, what is
    missing shows as '-', what can be is summed from the goals."""
    report = {
        "schema": "snamo-report/1",
        "scenario": {"name": "swap"},
        "seed": 0,
        "robots": [
            {"id": "a", "goals": [{"index": 0, "reached": True, "steps": 12, "wait_steps": 0}]},
            {"id": "b", "goals": [{"index": 0, "reached": False, "steps": "many"}], "totals": 3},
        ],
        "totals": {"makespan_s": 4.5},
    }
    lines = _render(report_lines(report))
    assert _row(lines, "a")[:4] == ["a", "1/1", "12", "0.0"]
    assert _row(lines, "b")[:4] == ["b", "0/1", "0", "-"]
    assert _line(lines, "makespan (s)").split()[-1] == "4.5"
    assert _line(lines, "waiting (s)").split()[-1] == "-"


def test_one_robot_report_shows_the_goal_table() -> None:
    rep = RunReport({"name": "namo"}, {"name": "w"}, 3, [_goal(0, reached=True, steps=9)])
    lines = _render(report_lines(rep.to_dict()))
    assert lines[0].strip() == "w · namo · seed 3"
    assert _row(lines, "goal")[:3] == ["goal", "reached", "transit"]
    assert not any(ln.startswith("robot") or "makespan" in ln for ln in lines)


def test_summarize_and_compare_of_multi_reports(tmp_path: Path) -> None:
    multi = _multi_report().to_dict()
    goal = _goal(0, reached=True, sim_time_s=4.0)
    one = RunReport({"name": "namo"}, {"name": "w"}, 0, [goal]).to_dict()
    (tmp_path / "report.json").write_text(json.dumps(multi), encoding="utf-8")
    r = runner.invoke(app, ["summarize", str(tmp_path)], env={"COLUMNS": "80"})
    assert r.exit_code == 0, r.output
    assert "robot_1" in r.stdout and "makespan (s)" in r.stdout

    data = {"scenario": "corridor", "seed": 7, "planners": {"snamo": multi, "namo": one}}
    cmp = tmp_path / "compare.json"
    cmp.write_text(json.dumps(data), encoding="utf-8")
    r = runner.invoke(app, ["summarize", str(cmp)], env={"COLUMNS": "80"})
    assert r.exit_code == 0, r.output
    lines = _render(compare_lines(data))
    assert _row(lines, "metric") == ["metric", "snamo", "namo"]
    # one robot: makespan = its simulated time, no waiting, no conflict, no deadlock
    assert _line(lines, "makespan (s)").split()[-2:] == ["12.0", "4.0"]
    assert _line(lines, "waiting (s)").split()[-2:] == ["2.0", "0.0"]
    assert _line(lines, "robot-robot").split()[-2:] == ["2", "0"]
    assert _line(lines, "deadlocks found / resolved").split()[-6:] == ["1", "/", "1", "0", "/", "0"]
    assert _line(lines, "goals reached").split()[-2:] == ["3/4", "1/1"]
    # the per-robot table of the multi-robot planner only
    assert _row(lines, "robot_0")[:2] == ["robot_0", "1/1"]
    assert sum(ln.split()[:1] == ["robot"] for ln in lines) == 1


def test_summarize_rejects_what_is_not_a_report(tmp_path: Path) -> None:
    for text, words in (
        ("{", "invalid JSON"),
        ("[1, 2]", "expected a JSON object"),
        ('{"a": 1}', "not a snamo report"),
        ('{"robots": [1]}', "'robots' must be a list of objects"),
        ('{"planners": {"x": 1}}', "'planners' must map"),
    ):
        p = tmp_path / "report.json"
        p.write_text(text, encoding="utf-8")
        r = runner.invoke(app, ["summarize", str(p)])
        assert r.exit_code == 2, (text, r.output)
        assert words in r.stderr and "Traceback" not in r.output


# --------------------------------------------------------------------------- batch rows


def test_batch_rows_and_summary_of_multi_robot_jobs() -> None:
    settings = JobSettings()
    multi = _multi_report()
    one = RunReport({"name": "snamo"}, {"name": "w"}, 0, [_goal(0, reached=True, sim_time_s=3.0)])
    facts_m = {"robots": 3, "goals": 4, "obstacles": 2, "push_cost": 2.0}
    facts_1 = {"robots": 1, "goals": 1, "obstacles": 2, "push_cost": 2.0}
    rows_m = make_rows(
        Job("m.yaml", "a" * 64, "snamo", 0, settings), "ok", report=multi, facts=facts_m
    )
    rows_1 = make_rows(
        Job("o.yaml", "b" * 64, "snamo", 0, settings), "ok", report=one, facts=facts_1
    )
    assert [r["robot_id"] for r in rows_m] == ["robot_0", "robot_1", "robot_2", "robot_2"]
    assert {r["job_rows"] for r in rows_m} == {4}
    assert [r["makespan_s"] for r in rows_m] == pytest.approx([12.0] * 4)
    assert {r["deadlocks_found"] for r in rows_m} == {1}
    assert [r["conflicts"] for r in rows_m] == [0, 3, 1, 0]  # the run's 4, by (robot, goal)
    assert json.loads(rows_m[1]["conflict_kinds"]) == {"robot-robot": 2, "stolen-obstacle": 1}
    assert (rows_1[0]["robot_id"], rows_1[0]["makespan_s"], rows_1[0]["wait_time_s"]) == (
        "robot_0",
        3.0,
        0.0,
    )

    s = summarize(rows_m + rows_1)
    assert list(s["planners"]) == ["snamo", "snamo ×3"]
    m = s["planners"]["snamo ×3"]
    assert (m["goals"], m["reached"]) == (4, 3)
    assert m["robots"] == [3] and m["makespan_s"]["mean"] == pytest.approx(12.0)
    assert m["wait_time_s"]["mean"] == pytest.approx(2.0)
    assert m["conflicts"] == {"total": 4, "per_job": 4.0}
    assert m["deadlocks"] == {"found": 1, "resolved": 1}
    line = _line(_render([summary_table(s)], width=120), "│ makespan s mean / median")
    assert [c.strip() for c in line.split("│")[2:4]] == ["3.0 / 3.0", "12.0 / 12.0"]


# --------------------------------------------------------------------------- run


TWO_LANES = """\
format: snamo/1
name: two-lanes
resolution: 0.1
world:
  bounds: [0, 0, 4, 3]
  walls: []
  obstacles:
    - {id: box_1, class: box, polygon: [[1.8, 1.3], [2.2, 1.3], [2.2, 1.7], [1.8, 1.7]]}
  taboo_zones: []
robots:
"""
ROBOT = """\
  - id: {id}
    radius: 0.3
    start: [0.5, {y}, 0]
    goals: [[3.5, {y}, 0]]
    movable_classes: [box]
    push_only_classes: [box]
    sensors:
      geometric: {{min_range: 0, max_range: 3, fov_deg: 180}}
      semantic: {{min_range: 0, max_range: 2.5, fov_deg: 100}}
"""


@pytest.fixture
def two_lanes(tmp_path: Path) -> Path:
    p = tmp_path / "two.yaml"
    text = TWO_LANES + ROBOT.format(id="left", y=0.5) + ROBOT.format(id="right", y=2.5)
    p.write_text(text + "planner: {algorithm: snamo, push_cost: 2}\n", encoding="utf-8")
    return p


def test_run_of_a_two_robot_world(two_lanes: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    r = runner.invoke(app, ["run", str(two_lanes), "-o", str(out)], env={"COLUMNS": "80"})
    assert r.exit_code == 0, r.output
    rep = json.loads((out / "report.json").read_text(encoding="utf-8"))
    assert [x["id"] for x in rep["robots"]] == ["left", "right"]
    assert rep["totals"]["reached"] == 2 and rep["totals"]["robots"] == 2
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == [
        "events.jsonl",
        "report.json",
        "scenario.yaml",
        "trace-left.jsonl",
        "trace-right.jsonl",
    ]
    lines = r.stdout.splitlines()
    assert max(len(ln) for ln in lines) <= 80
    assert _row(lines, "left")[1] == "1/1" and _row(lines, "right")[1] == "1/1"
    assert "makespan (s)" in r.stdout
    # the same table from the file, later
    r2 = runner.invoke(app, ["summarize", str(out / "report.json")], env={"COLUMNS": "80"})
    assert _row(r2.stdout.splitlines(), "left") == _row(lines, "left")


def test_batch_job_of_a_two_robot_world(two_lanes: Path) -> None:
    from snamo.batch.worker import JobSpec, run_job

    data = two_lanes.read_bytes()
    job = Job(str(two_lanes), sha256_bytes(data), "snamo", 0, JobSettings())
    outcome = run_job(JobSpec(job, data, timeout_s=120.0, watchdog=False))
    assert outcome.status == "ok", outcome.error
    rows = outcome.rows
    assert [r["robot_id"] for r in rows] == ["left", "right"]
    assert all(r["robots"] == 2 and r["goals"] == 2 and r["reached"] for r in rows)
    assert rows[0]["makespan_s"] == rows[1]["makespan_s"] > 0


def test_report_view_reads_every_numeric_shape() -> None:
    assert report_view.conflict_total({"a": 1, "b": "x", "c": 2.0}) == 3
    assert report_view.conflict_kinds({"stolen-obstacle": 1, "zz": 2, "robot-robot": 3}) == [
        ("robot-robot", 3),
        ("stolen-obstacle", 1),
        ("zz", 2),
    ]
    assert report_view.conflict_total(None) is None


def test_generated_two_robot_world_runs_from_the_command_line(tmp_path: Path) -> None:
    gen = ["generate", "--rooms", "2", "--size", "6x5", "-n", "2", "--goals", "1"]
    r = runner.invoke(app, [*gen, "--robots", "2", "--seed", "1", "-o", str(tmp_path / "w")])
    assert r.exit_code == 0, r.output
    out = tmp_path / "out"
    r = runner.invoke(app, ["run", r.stdout.strip(), "-q", "--no-trace", "-o", str(out)])
    assert r.exit_code == 0, r.output
    rep = json.loads((out / "report.json").read_text(encoding="utf-8"))
    assert [x["id"] for x in rep["robots"]] == ["robot_0", "robot_1"]
    t = rep["totals"]
    assert t["goals"] == 2 and 0 <= t["reached"] <= 2
    assert 0 < t["makespan_s"] <= t["sum_of_times_s"]
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == ["report.json"]
