"""The HTML run viewer's data and files (snamo.outputs.viewer), without a browser:
``snamo run --html`` and ``snamo view`` of the folder give the same file, the data holds
the trace's poses and the report's table, long runs are decimated within the size limit
with the state at every kept frame exact, and bad folders are clear errors.
The page itself is driven in a real browser by tests/test_viewer_browser.py."""

from __future__ import annotations

import base64
import gzip
import json
import math
import re
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from snamo.cli.main import app
from snamo.importers import load_scenario
from snamo.outputs.style import PALETTE
from snamo.outputs.viewer import (
    MAX_BYTES,
    MAX_FRAMES,
    RobotTrace,
    ViewerTooLarge,
    build_viewer_data,
    read_run_folder,
    write_viewer,
)
from snamo.sim.trace import read_jsonl

ROOT = Path(__file__).resolve().parent.parent
runner = CliRunner()


def page_data(path: Path) -> dict[str, Any]:
    """The JSON document inside a viewer file, read back as the page does."""
    text = path.read_text(encoding="utf-8")
    m = re.search(r'<script id="snamo-data" type="application/octet-stream">([^<]*)</script>', text)
    assert m is not None
    return json.loads(gzip.decompress(base64.b64decode(m.group(1))))


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``snamo run --html``: the two-room experiment (S-NAMO, two goals, two pushes)."""
    d = tmp_path_factory.mktemp("viewer")
    res = runner.invoke(app, ["run", "-q", "-o", str(d / "out"), "--html", str(d / "run.html")])
    assert res.exit_code == 0, res.output
    return d


def test_run_html_and_view_of_its_folder_are_the_same_file(folder: Path) -> None:
    out = folder / "out"
    files = {p.name for p in out.iterdir() if not p.name.startswith(".")}  # .snamo.lock
    assert files == {"report.json", "trace.jsonl", "scenario.yaml"}
    res = runner.invoke(app, ["view", str(out), "-o", str(folder / "view.html")])
    assert res.exit_code == 0, res.output
    assert "wrote" in res.output
    assert (folder / "view.html").read_bytes() == (folder / "run.html").read_bytes()


def test_the_file_is_self_contained(folder: Path) -> None:
    text = (folder / "run.html").read_text(encoding="utf-8")
    # nothing fetched: no external script, style sheet, image or font
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", text)
    assert "http://" not in text and "https://" not in text
    assert "{{" not in text  # every placeholder filled
    assert len(text.encode()) < 200_000


def test_frames_hold_the_trace_poses_and_the_report_table(folder: Path) -> None:
    d = page_data(folder / "run.html")
    steps = [r for r in read_jsonl(folder / "out" / "trace.jsonl") if r["type"] == "step"]
    assert d["every"] == 1 and len(d["frames"]["t"]) == len(steps)
    pose = d["robots"][0]["pose"]
    for k in (0, len(steps) // 3, len(steps) - 1):
        assert pose[3 * k : 3 * k + 3] == pytest.approx(steps[k]["pose"], abs=1e-3)
        assert d["frames"]["t"][k] == pytest.approx(steps[k]["t"], abs=1e-3)
    report = json.loads((folder / "out" / "report.json").read_text())
    table = d["tables"][0]
    assert [r["reached"] for r in table["rows"]] == [g["reached"] for g in report["goals"]]
    assert [r["push_length"] for r in table["rows"]] == [g["push_length"] for g in report["goals"]]
    assert table["total"]["reached_of"] == [report["totals"]["reached"], 2]
    # both pushes of the run are in the plans drawn, with their target outlines
    plans = d["robots"][0]["plans"]
    assert sum(1 for p in plans if p["target"] is not None) >= 2
    executed = {p for p in d["robots"][0]["plan"] if p >= 0}
    assert executed and all(any(c[0] == "push" for c in plans[p]["c"]) for p in executed)
    # the social layer is an image over the world's grid, and the knowledge states the
    # picture colours
    assert d["social"]["png"].startswith("data:image/png;base64,")
    assert d["colours"]["knowledge"] == [
        PALETTE.knowledge.as_dict()[s] for s in ("unknown", "movable", "unmovable", "blacklisted")
    ]


def test_trace_records_round_trip(tmp_path: Path) -> None:
    from snamo.sim import run_scenario

    s = load_scenario(None)
    res = run_scenario(s, "snamo")
    res.trace.write_jsonl(tmp_path / "t.jsonl")
    assert read_jsonl(tmp_path / "t.jsonl") == json.loads(json.dumps(list(res.trace.records())))
    steps = [r for r in res.trace.records() if r["type"] == "step"]
    assert steps[0]["known_walls"] == [w.id for w in s.world.walls]  # knows: walls
    assert all("known_walls" not in r for r in steps[1:])  # written when it changes


# --------------------------------------------------------------------------- long runs


def _long_trace(n: int, push_every: int = 1) -> tuple[Any, dict[str, Any], list[RobotTrace]]:
    """A synthetic run of ``n`` steps in the two-room world: the robot drives east and
    back while it pushes (and sees anew) the first box at every ``push_every``-th step."""
    s = load_scenario(None)
    box = next(iter(s.world.obstacles.values()))
    (x0, y0, x1, y1) = box.polygon.bounds
    recs: list[dict[str, Any]] = [
        {
            "type": "header",
            "format": "snamo-trace/1",
            "scenario": s.name,
            "planner": "snamo",
            "seed": 0,
            "dt": 0.1,
            "options": {},
        },
    ]
    for k in range(n):
        x = -1.0 + 2.0 * abs(math.sin(k / 500))
        st: dict[str, Any] = {
            "type": "step",
            "index": k,
            "goal": 0,
            "t": k * 0.1,
            "pose": [x, -2.0, 0.0],
            "action": "transit",
            "component": "c1",
            "plan": -1,
        }
        if k % push_every == 0:
            dx = 1e-4 * k
            poly = [[x0 + dx, y0], [x1 + dx, y0], [x1 + dx, y1], [x0 + dx, y1]]
            st["pushed"] = {"id": box.id, "polygon": poly}
            st["knowledge"] = [
                {
                    "id": box.id,
                    "polygon": poly,
                    "class": box.cls,
                    "complete": True,
                    "blacklisted": False,
                    "unidentifiable": False,
                }
            ]
        if k == 0:
            st["known_walls"] = [w.id for w in s.world.walls]
        recs.append(st)
    report = {
        "seed": 0,
        "planner": {"social_movability": True},
        "goals": [{"index": 0, "reached": False, "steps": n}],
        "totals": {"goals": 1},
    }
    return s, report, [RobotTrace(s.robot.id, recs, report)]


def test_a_long_run_is_decimated_within_the_limits_and_exact_at_kept_frames(
    tmp_path: Path,
) -> None:
    n = 3 * MAX_FRAMES + 17
    s, report, traces = _long_trace(n)
    stats = write_viewer(s, report, traces, tmp_path / "long.html")
    assert stats.bytes <= MAX_BYTES and stats.bytes == (tmp_path / "long.html").stat().st_size
    d = page_data(tmp_path / "long.html")
    frames = d["frames"]["step"]
    assert len(frames) <= MAX_FRAMES and d["every"] == 4
    assert frames[0] == 0 and frames[-1] == n - 1  # the first and the last step are kept
    # the changes merged into a kept frame give the state of its step exactly
    steps = [r for r in traces[0].records if r.get("type") == "step"]
    box = next(iter(s.world.obstacles))
    truth: dict[str, list[float]] = {}
    for f, changes in enumerate(d["changes"]):
        for c in changes:
            if c[0] == "t":
                truth[c[1]] = c[2]
        want = steps[frames[f]]["pushed"]["polygon"]
        assert truth[box] == pytest.approx([v for p in want for v in p], abs=1e-3)
        # one change per key per frame, however many steps were merged into it
        assert sum(1 for c in changes if c[0] == "t") == 1


def test_a_file_over_the_size_limit_is_decimated_further_or_refused(tmp_path: Path) -> None:
    s, report, traces = _long_trace(1500)
    full = write_viewer(s, report, traces, tmp_path / "a.html")
    assert full.every == 1
    small = write_viewer(s, report, traces, tmp_path / "b.html", max_bytes=full.bytes * 2 // 3)
    assert small.every > 1 and small.bytes <= full.bytes * 2 // 3
    with pytest.raises(ViewerTooLarge, match="limit"):
        write_viewer(s, report, traces, tmp_path / "c.html", max_bytes=10_000)
    assert not (tmp_path / "c.html").exists()


def test_data_every_is_honoured() -> None:
    s, report, traces = _long_trace(100)
    d = build_viewer_data(s, report, traces, every=10, social=False)
    assert d["frames"]["step"] == [*range(0, 100, 10), 99]
    assert d["social"] is None


# --------------------------------------------------------------------------- errors


def test_view_of_a_bad_folder_is_a_clear_error(tmp_path: Path, folder: Path) -> None:
    res = runner.invoke(app, ["view", str(tmp_path / "none"), "-o", str(tmp_path / "v.html")])
    assert res.exit_code == 2 and "not a folder" in res.output
    empty = tmp_path / "empty"
    empty.mkdir()
    res = runner.invoke(app, ["view", str(empty), "-o", str(tmp_path / "v.html")])
    assert res.exit_code == 2 and "report.json" in res.output
    old = tmp_path / "old"  # a folder of an older snamo: no scenario.yaml
    old.mkdir()
    for name in ("report.json", "trace.jsonl"):
        (old / name).write_bytes((folder / "out" / name).read_bytes())
    res = runner.invoke(app, ["view", str(old), "-o", str(tmp_path / "v.html")])
    assert res.exit_code == 2 and "--scenario" in res.output
    res = runner.invoke(
        app,
        [
            "view",
            str(old),
            "--scenario",
            str(ROOT / "examples" / "two_rooms.yaml"),
            "-o",
            str(tmp_path / "v.html"),
        ],
    )
    assert res.exit_code == 0, res.output
    (old / "trace.jsonl").write_text("not json\n")
    res = runner.invoke(
        app,
        [
            "view",
            str(old),
            "--scenario",
            str(ROOT / "examples" / "two_rooms.yaml"),
            "-o",
            str(tmp_path / "v.html"),
        ],
    )
    assert res.exit_code == 2 and "trace.jsonl, line 1" in res.output
    assert "Traceback" not in res.output
    res = runner.invoke(app, ["view", str(folder / "out"), "-o", str(tmp_path / "v.txt")])
    assert res.exit_code == 2 and ".html" in res.output
    res = runner.invoke(app, ["run", "-q", "-o", str(tmp_path / "o"), "--html", "x.htm"])
    assert res.exit_code == 2 and ".html" in res.output


def test_multi_robot_folder(tmp_path: Path) -> None:
    """Several robots: a trace each, one colour each (outputs/style.py), a table each."""
    res = runner.invoke(
        app,
        [
            "run",
            "-q",
            str(ROOT / "examples" / "corridor_swap.yaml"),
            "-o",
            str(tmp_path / "o"),
            "--html",
            str(tmp_path / "m.html"),
        ],
    )
    assert res.exit_code == 0, res.output
    s, report, traces, events = read_run_folder(tmp_path / "o")
    assert [t.id for t in traces] == [r.id for r in s.robots] and len(traces) == 2
    d = page_data(tmp_path / "m.html")
    assert [r["fill"] for r in d["robots"]] == [PALETTE.robot_fill(i) for i in range(2)]
    assert [t["id"] for t in d["tables"]] == [r["id"] for r in report["robots"]]
    n = len(d["frames"]["t"])
    assert all(len(r["pose"]) == 3 * n for r in d["robots"])
    # every tick of the run is a frame, and each robot's pose is its trace's at that tick
    ticks = sorted({r["index"] for t in traces for r in t.records if r["type"] == "step"})
    assert d["frames"]["step"] == ticks
    for i, t in enumerate(traces):
        steps = {r["index"]: r["pose"] for r in t.records if r["type"] == "step"}
        for f, tick in enumerate(ticks):
            if tick in steps:
                assert d["robots"][i]["pose"][3 * f : 3 * f + 3] == pytest.approx(
                    steps[tick], abs=1e-3
                )
    assert any(c[0] == "c" for ch in d["changes"] for c in ch) == bool(events)


@pytest.mark.parametrize("world", ["corridor", "two_rooms"])
def test_the_plan_drawn_at_each_step_is_the_one_the_pictures_show(world: str) -> None:
    """The page reads plans from trace records; the GIF/MCAP from the in-memory trace
    (outputs.replay.Replay): at every step they show the same plan, or none. A world
    the robot discovers as it goes (re-plans), then pushes through; the two-room
    experiment (two goals, a push each)."""
    from snamo.outputs.replay import Replay
    from snamo.outputs.viewer import run_traces
    from snamo.scenario.model import SensorSpec
    from snamo.sim import run_scenario
    from worlds import corridor_world

    sensors = SensorSpec(0.0, 2.0, math.radians(120))
    if world == "corridor":
        s = corridor_world(knows="walls", geometric=sensors, semantic=sensors)
    else:
        s = load_scenario(None)
    res = run_scenario(s, "snamo")
    rp = Replay(s, res)
    assert len(res.trace.plans) >= 2  # re-planned on the way, or one plan a goal
    report, traces, _ = run_traces(s, res)
    d = build_viewer_data(s, report, traces, social=False)
    want = [-1 if (r := rp.executing(k)) is None else r.index for k in range(len(rp))]
    assert d["robots"][0]["plan"] == want
    assert d["robots"][0]["reached"] == [list(rp.reached(k)) for k in range(len(rp))]
    # the target outlines are where the pictures put the pushed obstacle
    for i, rec in enumerate(res.trace.plans):
        target = rp.target_polygon(rec)
        got = d["robots"][0]["plans"][i]["target"]
        if target is None:
            assert got is None
        else:
            xy = [v for p in list(target.exterior.coords)[:-1] for v in p]
            assert got == pytest.approx(xy, abs=1e-3)
