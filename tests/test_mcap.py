"""The ROS 2 bag of a run (snamo.outputs.mcap_log), read back with an independent reader:
the ``mcap`` package and ``mcap_ros2``'s decoder (not rosbags, which wrote it)."""

from __future__ import annotations

import itertools
import math
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from snamo.cli.main import app
from snamo.grid.frame import GridFrame
from snamo.outputs.mcap_log import TOPICS, write_mcap
from snamo.outputs.replay import Replay
from snamo.outputs.style import PALETTE, hex_to_rgb
from snamo.scenario.model import Scenario, SensorSpec
from snamo.sim import run_scenario
from snamo.sim.simulator import RunResult
from worlds import corridor_world

mcap_reader = pytest.importorskip("mcap.reader")
mcap_ros2_decoder = pytest.importorskip("mcap_ros2.decoder")

DELETEALL, TEXT_VIEW_FACING, LINE_STRIP = 3, 9, 4


@pytest.fixture(scope="module")
def run() -> tuple[Scenario, RunResult]:
    """The corridor world seen through short sensors: the box is discovered on the way
    (knowledge changes), identified, then pushed (the true world changes)."""
    sensors = SensorSpec(0.0, 2.0, math.radians(120))
    s = corridor_world(knows="walls", geometric=sensors, semantic=sensors)
    return s, run_scenario(s, "snamo")


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory, run) -> dict[str, Any]:
    s, res = run
    path = tmp_path_factory.mktemp("bag") / "run.mcap"
    stats = write_mcap(s, res, path)
    msgs: dict[str, list[tuple[int, Any]]] = defaultdict(list)
    with path.open("rb") as f:
        reader = mcap_reader.make_reader(f, decoder_factories=[mcap_ros2_decoder.DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None
        channels = {c.topic: c for c in summary.channels.values()}
        schemas = {c.topic: summary.schemas[c.schema_id] for c in summary.channels.values()}
        for _, channel, message, decoded in reader.iter_decoded_messages():
            msgs[channel.topic].append((message.log_time, decoded))
    return {
        "path": path,
        "stats": stats,
        "msgs": msgs,
        "channels": channels,
        "schemas": schemas,
        "dir": path.parent,
    }


def test_topics_types_and_encoding(bag) -> None:
    assert set(bag["channels"]) == {t.name for t in TOPICS}
    for t in TOPICS:
        ch = bag["channels"][t.name]
        assert ch.message_encoding == "cdr"
        assert bag["schemas"][t.name].name == t.msgtype
        assert bag["schemas"][t.name].encoding == "ros2msg"
    assert {t: len(m) for t, m in bag["msgs"].items() if m} == {
        k: v for k, v in bag["stats"].messages.items() if v
    }
    # a single file: no bag folder or temporary directory left behind
    assert sorted(p.name for p in bag["dir"].iterdir()) == ["run.mcap"]


def test_latched_topics_offer_transient_local(bag) -> None:
    for t in TOPICS:
        qos = bag["channels"][t.name].metadata["offered_qos_profiles"]
        assert ("durability: transient_local" in qos) == t.latched, t.name
        assert "durability: volatile" in qos or t.latched


def executed_plans(s: Scenario, res: RunResult) -> list[Any]:
    """The plan records in the order they were executed (each once)."""
    rp = Replay(s, res)
    out: list[Any] = []
    for k in range(len(rp)):
        r = rp.plan_record(k)
        if not out or r is not out[-1]:
            out.append(r)
    return out


def test_message_counts_follow_the_trace(run, bag) -> None:
    s, res = run
    steps = res.trace.steps
    n = len(steps)
    count = Counter({t: len(m) for t, m in bag["msgs"].items()})
    assert count["/tf"] == count["/snamo/robot"] == count["/snamo/sensors"] == n
    changes = sum(
        1
        for a, b in itertools.pairwise(steps)
        if b.known is not a.known or b.known_walls != a.known_walls
    )
    assert changes >= 2  # the box was discovered and refined on the way
    assert count["/map"] == changes + 1
    assert count["/snamo/knowledge"] == changes + 1
    pushes = sum(1 for st in steps[1:] if st.pushed is not None)
    assert pushes > 0 and count["/snamo/world"] == pushes + 1
    assert count["/snamo/events"] == sum(len(st.events) for st in steps)
    assert count["/snamo/plan"] == count["/snamo/plan_path"] == len(executed_plans(s, res))
    assert count["/snamo/goals"] == 2  # at the start, and when the goal was reached


def test_timestamps_are_simulation_time(run, bag) -> None:
    _, res = run
    tf = bag["msgs"]["/tf"]
    assert [t for t, _ in tf] == [round(st.t * 1e9) for st in res.trace.steps]
    for log_time, m in tf:
        stamp = m.transforms[0].header.stamp
        assert stamp.sec * 10**9 + stamp.nanosec == log_time


def test_frames(bag) -> None:
    for topic, msgs in bag["msgs"].items():
        for _, m in msgs:
            if topic == "/tf":
                (tr,) = m.transforms
                assert (tr.header.frame_id, tr.child_frame_id) == ("map", "base_link")
            elif hasattr(m, "markers"):
                assert all(k.header.frame_id == "map" for k in m.markers)
            elif hasattr(m, "header"):
                assert m.header.frame_id == "map"


def yaw_of(q: Any) -> float:
    return 2.0 * math.atan2(q.z, q.w)


def test_last_robot_pose_is_the_traces(run, bag) -> None:
    _, res = run
    last = res.trace.steps[-1].pose
    _, pose = bag["msgs"]["/snamo/robot"][-1]
    p = pose.pose
    assert (p.position.x, p.position.y) == pytest.approx((last.x, last.y), abs=1e-9)
    assert math.remainder(yaw_of(p.orientation) - last.yaw, 2 * math.pi) == pytest.approx(0.0)
    _, tf = bag["msgs"]["/tf"][-1]
    t = tf.transforms[0].transform
    assert (t.translation.x, t.translation.y) == pytest.approx((last.x, last.y), abs=1e-9)


def test_map_is_the_knowledge_on_the_scenario_grid(run, bag) -> None:
    s, res = run
    f = GridFrame.from_bounds(s.world.bounds, s.resolution)
    maps = bag["msgs"]["/map"]
    for _, m in maps:
        info = m.info
        assert (info.width, info.height) == (f.nx, f.ny)
        assert info.resolution == pytest.approx(s.resolution)
        assert (info.origin.position.x, info.origin.position.y) == pytest.approx((f.xmin, f.ymin))
        assert info.origin.orientation.w == pytest.approx(1.0)
        assert len(m.data) == f.nx * f.ny
        assert set(np.unique(np.asarray(m.data, dtype=np.int8))) <= {0, 100}
    first = np.asarray(maps[0][1].data, dtype=np.int8).reshape(f.ny, f.nx)
    last = np.asarray(maps[-1][1].data, dtype=np.int8).reshape(f.ny, f.nx)

    def cell(grid: np.ndarray, x: float, y: float) -> int:
        ix, iy = f.world_to_cell(x, y)
        return int(grid[iy, ix])

    assert cell(first, 6.0, 1.0) == 100  # inside the known wall block_s
    assert cell(first, 6.0, 3.0) == 0  # the box is not known yet
    assert cell(last, 6.0, 1.0) == 100
    box = res.trace.steps[-1].known["box_1"].polygon.centroid
    assert cell(last, box.x, box.y) == 100  # known at the end, where the robot left it
    end = res.trace.steps[-1].pose
    assert cell(last, end.x, end.y) == 0
    # not inflated: a cell next to the wall, within the robot radius, is free
    assert cell(first, 4.85, 1.0) == 0


def test_knowledge_markers_label_and_colour_each_state(run, bag) -> None:
    s, res = run
    rp = Replay(s, res)
    _, arr = bag["msgs"]["/snamo/knowledge"][-1]
    markers = arr.markers
    assert markers[0].action == DELETEALL
    texts = [m.text for m in markers if m.type == TEXT_VIEW_FACING]
    o = res.trace.steps[-1].known["box_1"]
    state = rp.state(o).value
    assert texts == [f"box_1: {state} ({o.cls})"]
    fill = next(m for m in markers if m.ns == "obstacles")
    rgb = tuple(round(255 * c) for c in (fill.color.r, fill.color.g, fill.color.b))
    assert rgb == hex_to_rgb(PALETTE.knowledge.as_dict()[state])
    assert len(fill.points) % 3 == 0 and len(fill.points) >= 6  # triangles
    ids = [(m.ns, m.id) for m in markers[1:]]
    assert len(ids) == len(set(ids))  # unique ids per namespace


def test_world_markers_have_walls_taboo_and_labels(bag) -> None:
    _, arr = bag["msgs"]["/snamo/world"][0]
    ns = Counter(m.ns for m in arr.markers[1:])
    assert arr.markers[0].action == DELETEALL
    assert ns["walls"] == 6 and ns["obstacles"] == 1 and ns["labels"] == 1
    label = next(m for m in arr.markers if m.ns == "labels")
    assert label.type == TEXT_VIEW_FACING and label.text == "box_1 (box)"


def test_plan_markers_one_line_strip_per_component(run, bag) -> None:
    s, res = run
    records = executed_plans(s, res)
    assert len(records) >= 2  # the first plan did not know the box: a re-plan
    for (_, arr), (_, path), record in zip(
        bag["msgs"]["/snamo/plan"], bag["msgs"]["/snamo/plan_path"], records, strict=True
    ):
        kinds = [c.kind.value for c in record.plan.components]
        strips = [m for m in arr.markers if m.type == LINE_STRIP and m.ns != "target"]
        assert [m.ns for m in strips] == kinds
        for m, c in zip(strips, record.plan.components, strict=True):
            assert (m.points[-1].x, m.points[-1].y) == pytest.approx(c.end)
        if record.plan.found:
            end = record.plan.components[-1].end
            last = path.poses[-1].pose.position
            assert (last.x, last.y) == pytest.approx(end)
        has_target = any(m.ns == "target" for m in arr.markers)
        assert has_target == (record.plan.obstacle_id is not None)


def test_overwrites_an_existing_file(tmp_path: Path, run) -> None:
    s, res = run
    out = tmp_path / "x.mcap"
    out.write_bytes(b"old")
    write_mcap(s, res, out)
    assert out.read_bytes()[:8] == b"\x89MCAP0\r\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.mcap"]


def test_cli_run_mcap(tmp_path: Path) -> None:
    out = tmp_path / "bag" / "run.mcap"
    out.parent.mkdir()  # an output into a missing folder is a user mistake (exit 2)
    res = CliRunner().invoke(app, ["run", "-o", str(tmp_path), "-q", "--mcap", str(out)])
    assert res.exit_code == 0, res.output
    with out.open("rb") as f:
        summary = mcap_reader.make_reader(f).get_summary()
    assert summary is not None and summary.statistics is not None
    assert summary.statistics.message_count > 100


def test_docs_list_every_topic() -> None:
    doc = (Path(__file__).resolve().parent.parent / "docs" / "outputs.md").read_text()
    from snamo.outputs.mcap_topics import HUMANS_TOPIC, PEOPLE_TOPIC

    for t in (*TOPICS, PEOPLE_TOPIC, HUMANS_TOPIC):
        assert f"| `{t.name}` | `{t.msgtype}` |" in doc, t.name
