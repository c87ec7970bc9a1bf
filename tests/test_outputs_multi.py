"""Pictures and bags of a run with several robots (snamo.outputs, issue 12).

The results are stand-ins for ``snamo.sim.multi.MultiRunResult`` with its interface
(``runs`` by robot id, ``events``): each robot's run is its one-robot run, alone in the
world; one robot's trace is shifted by a few ticks so that the robots start, act and
finish at different ticks, as they do under the lock-step simulator.
"""

from __future__ import annotations

import dataclasses
import math
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from snamo.geometry import Pose
from snamo.outputs import animate
from snamo.outputs.compare_png import compare_figure
from snamo.outputs.frames import frame_count, run_figure
from snamo.outputs.mcap_log import TOPICS, write_mcap
from snamo.outputs.mcap_topics import FRAME_MAP, multi_topics, robot_namespaces
from snamo.outputs.render import draw_scenario, figure_to_rgb, new_figure
from snamo.outputs.replay import MultiReplay, drawn_state, is_multi
from snamo.outputs.run_view import MultiRunView
from snamo.outputs.style import PALETTE, hex_to_rgb
from snamo.scenario.model import Scenario, SensorSpec
from snamo.sim import run_scenario
from snamo.sim.report import MultiRunReport
from snamo.sim.simulator import RunResult
from snamo.sim.trace import Trace
from snamo.world.world import World
from worlds import corridor_world

SIZE = animate.FrameSize(8.0, 60.0)
SHIFT = 3  # robot_1 starts SHIFT ticks late


@dataclass(frozen=True)
class Event:
    tick: int
    kind: str
    robots: tuple[str, ...]
    detail: str


@dataclass(frozen=True)
class MultiRun:
    """The interface of MultiRunResult the outputs read."""

    report: MultiRunReport
    runs: dict[str, RunResult]
    truth: World
    events: list[Event]


def three_robots() -> Scenario:
    """The corridor world (a box in the corridor) with three robots: robot_0 crosses it
    (pushing the box), robot_1 and robot_2 take short walks north and south of its way
    in the west room (their runs are independent: their discs must not overlap);
    robot_2 sees the box from afar but is too short-sighted to identify it (so in the
    end it deems it unidentifiable)."""
    sensors = SensorSpec(0.0, 2.5, math.radians(120))
    s = corridor_world(knows="walls", geometric=sensors, semantic=sensors)
    r0 = s.robot
    r1 = dataclasses.replace(
        r0, id="robot_1", start=Pose(1.0, 5.0, 0.0), goals=(Pose(4.2, 4.8, 0.0),)
    )
    r2 = dataclasses.replace(
        r0,
        id="robot_2",
        start=Pose(1.0, 1.0, 0.0),
        goals=(Pose(3.0, 1.2, 0.0),),
        geometric=SensorSpec(0.0, 5.0, math.radians(120)),  # sees the box, never identifies it
        semantic=SensorSpec(0.0, 1.0, math.radians(120)),
    )
    return dataclasses.replace(s, name="three robots", robots=(r0, r1, r2))


def shifted(result: RunResult, ticks: int) -> RunResult:
    """The same run, ``ticks`` later: step indices, times and plan steps shifted."""
    tr = result.trace
    steps = [
        dataclasses.replace(st, index=st.index + ticks, t=st.t + ticks * tr.dt) for st in tr.steps
    ]
    plans = [dataclasses.replace(p, step=p.step + ticks) for p in tr.plans]
    trace = Trace(tr.scenario, tr.planner, tr.seed, tr.dt, steps, plans, tr.options)
    return dataclasses.replace(result, trace=trace)


@pytest.fixture(scope="module")
def multi() -> tuple[Scenario, MultiRun]:
    s = three_robots()
    runs = {}
    for i, r in enumerate(s.robots):
        res = run_scenario(s.for_robot(i), "snamo")
        runs[r.id] = shifted(res, SHIFT) if i == 1 else res
    events = [
        Event(0, "robot-robot", ("robot_0", "robot_1"), "plans cross at (6.0, 3.0)"),
        Event(SHIFT + 2, "wait", ("robot_1",), "waits 2 steps"),
    ]
    report = MultiRunReport(
        {"name": s.name}, 0, [(k, r.report) for k, r in runs.items()], runs["robot_0"].trace.dt
    )
    return s, MultiRun(report, runs, runs["robot_0"].truth, events)


def ticks_of(res: RunResult) -> list[int]:
    return [st.index for st in res.trace.steps]


def disc_share(img: np.ndarray, centre: tuple[int, int], r_px: float, colour: str) -> float:
    """Share of the pixels within 0.7 radius of ``centre`` (row, col) that have exactly
    (+-6 per channel) the disc ``colour``."""
    rows, cols = np.mgrid[0 : img.shape[0], 0 : img.shape[1]]
    inside = (rows - centre[0]) ** 2 + (cols - centre[1]) ** 2 <= (0.7 * r_px) ** 2
    px = img[inside].astype(int)
    close = np.all(np.abs(px - np.asarray(hex_to_rgb(colour))) <= 6, axis=-1)
    return float(close.mean())


def pixel_of(fig: Any, ax: Any, x: float, y: float) -> tuple[int, int]:
    cx, cy = ax.transData.transform((x, y))
    return int(fig.bbox.height - cy), int(cx)


def radius_px(ax: Any, r: float) -> float:
    return float(ax.transData.transform((r, 0.0))[0] - ax.transData.transform((0.0, 0.0))[0])


# --------------------------------------------------------------------------- tick by tick


def test_the_replay_follows_global_ticks(multi) -> None:
    s, res = multi
    mr = MultiReplay(s, res)
    assert is_multi(res) and not is_multi(res.runs["robot_0"])
    all_ticks = sorted({t for r in res.runs.values() for t in ticks_of(r)})
    assert list(mr.ticks) == all_ticks
    n = [len(res.runs[r.id].trace.steps) for r in s.robots]
    assert n[2] < n[0], "robot_2 finishes first"
    for k, tick in enumerate(mr.ticks):
        for i, p in enumerate(mr.positions(k)):
            ix = ticks_of(res.runs[s.robots[i].id])
            # the last step at or before the tick; the first one before the robot started
            assert ix[p] <= tick or p == 0
            assert p == len(ix) - 1 or ix[p + 1] > tick
    assert mr.positions(0)[1] == 0 and not mr.active(0)[1]
    last = mr.positions(len(mr) - 1)
    assert last == tuple(m - 1 for m in n)
    assert mr.events == {0: [res.events[0]], SHIFT + 2: [res.events[1]]}


def test_merged_knowledge_takes_the_most_informed_robot(multi) -> None:
    s, res = multi
    mr = MultiReplay(s, res)
    both = 0
    for k in range(len(mr)):
        merged = mr.known(k)
        views = {
            rid: (st.known["box_1"], rp.state(st.known["box_1"]).value)
            for rid, rp, st in zip(mr.ids, mr.replays, mr.steps(k), strict=True)
            if "box_1" in st.known
        }
        assert ("box_1" in merged) == bool(views)
        others = [v for rid, (_, v) in views.items() if rid != "robot_0"]
        if views.get("robot_0", (None, ""))[1] == "movable" and "unknown" in others:
            both += 1  # robot_0 identified it, another robot has not: robot_0's view wins
            assert merged["box_1"][0] is views["robot_0"][0]
            assert merged["box_1"][1].value == "movable"
        if list(views) == ["robot_2"]:  # robot_2 alone sees it (unidentifiable: unmovable)
            assert merged["box_1"][0] is views["robot_2"][0]
            assert merged["box_1"][1] == drawn_state(mr.replays[2].state(views["robot_2"][0]))
    assert both > 0, "no tick where robot_0 knows the box is movable and another does not"


# --------------------------------------------------------------------------- pictures


def test_final_png_draws_every_robot_in_its_colour(multi, tmp_path: Path) -> None:
    s, res = multi
    out = animate.render_final_png(s, res, tmp_path / "final.png", size=SIZE)
    img = np.asarray(Image.open(out).convert("RGB"))
    fig, view = run_figure(s, res, size=SIZE)  # same geometry as the file
    assert isinstance(view, MultiRunView)
    assert img.shape == figure_to_rgb(fig).shape
    fills = [PALETTE.robot_fill(i) for i in range(3)]
    assert fills[0] == PALETTE.robot and len(set(fills)) == 3
    for i, r in enumerate(s.robots):
        end = res.runs[r.id].trace.steps[-1].pose
        share = disc_share(
            img, pixel_of(fig, view.ax, end.x, end.y), radius_px(view.ax, r.radius), fills[i]
        )
        assert share > 0.6, f"{r.id}: only {share:.0%} of its disc has its colour {fills[i]}"
    # and nowhere else: the other robots' colours are not at this robot's place
    end0 = res.runs["robot_0"].trace.steps[-1].pose
    c0 = pixel_of(fig, view.ax, end0.x, end0.y)
    assert disc_share(img, c0, radius_px(view.ax, s.robot.radius), fills[1]) == 0.0


def test_scenario_picture_draws_every_robot_at_its_start() -> None:
    s = three_robots()
    fig, ax = new_figure(s, 8.0, 60.0)
    layers = draw_scenario(ax, s)
    img = figure_to_rgb(fig)
    for i, r in enumerate(s.robots):
        centre = pixel_of(fig, ax, r.start.x, r.start.y)
        assert disc_share(img, centre, radius_px(ax, r.radius), PALETTE.robot_fill(i)) > 0.6
    assert [t.get_text() for t in layers["robot_labels"]] == [r.id for r in s.robots]
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert [x for x in legend if x.startswith("robot_")] == [
        f"{r.id} (r = 0.4 m)" for r in s.robots
    ]


def test_every_robot_has_its_label_legend_entry_and_caption(multi) -> None:
    s, res = multi
    _, view = run_figure(s, res, size=SIZE)
    view.show(len(view) // 2)
    texts = [t.get_text() for t in view.ax.texts]
    legend = [t.get_text() for t in view.ax.get_legend().get_texts()]
    caption = view.caption(len(view) // 2)
    for r in s.robots:
        assert texts.count(r.id) == 1
        assert f"{r.id} (snamo)" in legend
        assert r.id in caption


def test_each_robot_has_its_plan_and_cones_where_it_is(multi) -> None:
    s, res = multi
    _, view = run_figure(s, res, size=SIZE)
    k = view.replay.ticks.index(SHIFT + 4)  # every robot is under way
    view.show(k)
    for i, (overlay, st) in enumerate(zip(view._robots, view.replay.steps(k), strict=True)):
        lines = [ln for ln in overlay._plan.values() if len(ln.get_xdata())]
        assert lines, f"robot {i} shows no plan"
        assert {ln.get_color() for ln in lines} == {PALETTE.robot_line(i)}
        assert set(overlay._robot.cones) == {"geometric", "semantic"}
        for wedge, _ in overlay._robot.cones.values():
            assert wedge.center == pytest.approx(st.pose.xy)


def test_gif_frames_show_all_robots(multi, tmp_path: Path) -> None:
    s, res = multi
    size = animate.FrameSize(8.0, 50.0)
    n = frame_count(s, res)
    every = max(1, n // 5)
    stats = animate.write_animation(s, res, gif=tmp_path / "m.gif", every=every, size=size)
    frames_at = animate.frame_indices(n, every)
    assert stats.frames == len(frames_at)
    anim = animate.Animator(s, res, size=size)
    mr = MultiReplay(s, res)
    with Image.open(stats.outputs["gif"]) as gif:
        assert gif.n_frames == len(frames_at)
        for j in (0, len(frames_at) // 2, len(frames_at) - 1):
            gif.seek(j)
            img = np.asarray(gif.convert("RGB"))
            for i, (r, st) in enumerate(zip(s.robots, mr.steps(frames_at[j]), strict=True)):
                rpx = radius_px(anim.ax, r.radius)
                share = disc_share(
                    img, anim.pixel_of(st.pose.x, st.pose.y), rpx, PALETTE.robot_fill(i)
                )
                assert share > 0.6, f"frame {j}: {r.id} is not drawn at its pose"


def test_compare_panels_draw_every_robot(multi) -> None:
    s, res = multi
    fig = compare_figure(s, {"first": res, "second": res}, panel_in=3.0, dpi=60.0)
    img = figure_to_rgb(fig)
    axes = [ax for ax in fig.axes if ax.get_title(loc="left") in ("first", "second")]
    assert len(axes) == 2
    for ax in axes:
        for i, r in enumerate(s.robots):
            end = res.runs[r.id].trace.steps[-1].pose
            centre = pixel_of(fig, ax, end.x, end.y)
            assert disc_share(img, centre, radius_px(ax, r.radius), PALETTE.robot_fill(i)) > 0.6
    legend = [t.get_text() for t in axes[-1].get_legend().get_texts()]
    assert [x for x in legend if x.startswith("robot_")] == [r.id for r in s.robots]


# --------------------------------------------------------------------------- ROS 2 bag


@pytest.fixture(scope="module")
def bag(multi, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    mcap_reader = pytest.importorskip("mcap.reader")
    decoder = pytest.importorskip("mcap_ros2.decoder")
    s, res = multi
    path = tmp_path_factory.mktemp("multi") / "run.mcap"
    stats = write_mcap(s, res, path)
    msgs: dict[str, list[tuple[int, Any]]] = defaultdict(list)
    with path.open("rb") as f:
        reader = mcap_reader.make_reader(f, decoder_factories=[decoder.DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None
        channels = {c.topic for c in summary.channels.values()}
        for _, channel, message, decoded in reader.iter_decoded_messages():
            msgs[channel.topic].append((message.log_time, decoded))
    return {"stats": stats, "msgs": msgs, "channels": channels}


def test_bag_has_per_robot_namespaces(multi, bag) -> None:
    s, _ = multi
    ids = [r.id for r in s.robots]
    assert bag["channels"] == {t.name for t in multi_topics(ids)}
    per_robot = {"/map", "/snamo/knowledge", "/snamo/goals", "/snamo/plan", "/snamo/plan_path"}
    per_robot |= {"/snamo/sensors", "/snamo/robot", "/snamo/events"}
    for rid in ids:
        for t in per_robot:
            assert f"/{rid}{t}" in bag["channels"]
    # the world's topics stay global (/map: the true world), the robots' are only namespaced
    world = {t.name for t in TOPICS} - per_robot | {"/map", "/snamo/coordination"}
    assert {c for c in bag["channels"] if not c.startswith("/robot_")} == world


def test_each_robot_pose_is_written_at_each_of_its_steps(multi, bag) -> None:
    s, res = multi
    for r in s.robots:
        steps = res.runs[r.id].trace.steps
        poses = bag["msgs"][f"/{r.id}/snamo/robot"]
        assert len(poses) == len(steps)
        for (t_ns, msg), st in zip(poses, steps, strict=True):
            assert t_ns == round(st.t * 1e9)
            assert (msg.pose.position.x, msg.pose.position.y) == pytest.approx(st.pose.xy)
        labels = [
            m.text
            for _, arr in bag["msgs"][f"/{r.id}/snamo/sensors"]
            for m in arr.markers
            if m.ns == "robot_label"
        ]
        assert labels == [r.id] * len(steps)


def test_tf_has_map_to_every_robot_base_link(multi, bag) -> None:
    s, res = multi
    mr = MultiReplay(s, res)
    tfs = bag["msgs"]["/tf"]
    assert len(tfs) == len(mr)
    for k, (_, msg) in enumerate(tfs):
        frames = {tf.child_frame_id: tf for tf in msg.transforms}
        assert set(frames) == {f"{r.id}/base_link" for r in s.robots}
        for r, st in zip(s.robots, mr.steps(k), strict=True):
            tf = frames[f"{r.id}/base_link"]
            assert tf.header.frame_id == FRAME_MAP
            assert (tf.transform.translation.x, tf.transform.translation.y) == pytest.approx(
                st.pose.xy
            )


def test_global_map_is_the_truth_and_events_are_logged(multi, bag) -> None:
    s, res = multi
    maps = bag["msgs"]["/map"]
    assert maps and maps[0][0] == 0
    grid = np.asarray(maps[0][1].data).reshape(maps[0][1].info.height, maps[0][1].info.width)
    # the box is in the true map from the start, though no robot knows it yet
    res_m = maps[0][1].info.resolution
    ox, oy = maps[0][1].info.origin.position.x, maps[0][1].info.origin.position.y
    box = s.world.obstacles["box_1"].polygon.centroid
    assert grid[int((box.y - oy) / res_m), int((box.x - ox) / res_m)] == 100
    # robot_0's own map is its knowledge: it has not seen the box yet
    assert "box_1" not in res.runs["robot_0"].trace.steps[0].known
    own = bag["msgs"]["/robot_0/map"][0][1]
    own_grid = np.asarray(own.data).reshape(own.info.height, own.info.width)
    assert own_grid[int((box.y - oy) / res_m), int((box.x - ox) / res_m)] == 0
    texts = [m.data for _, m in bag["msgs"]["/snamo/coordination"]]
    assert texts == [
        "robot-robot [robot_0, robot_1]: plans cross at (6.0, 3.0)",
        "wait [robot_1]: waits 2 steps",
    ]
    dt = res.runs["robot_0"].trace.dt
    assert [t for t, _ in bag["msgs"]["/snamo/coordination"]] == [0, round((SHIFT + 2) * dt * 1e9)]


def test_robot_namespaces_are_valid_ros_names() -> None:
    assert robot_namespaces(["robot-a", "robot_a", "2nd", "é", "a  b__c"]) == {
        "robot-a": "robot_a",
        "robot_a": "robot_a_1",
        "2nd": "r2nd",
        "é": "robot",
        "a  b__c": "a_b_c",
    }


def test_outputs_of_a_lock_step_run(tmp_path: Path) -> None:
    """The simulator's own multi-robot result (global ticks, shared truth) goes through
    the same entry points: every robot drawn at its last pose, one /tf per tick."""
    multi_sim = pytest.importorskip("snamo.sim.multi")
    s = three_robots()
    res = run_scenario(s, "snamo")
    assert isinstance(res, multi_sim.MultiRunResult) and is_multi(res)
    out = animate.render_final_png(s, res, tmp_path / "final.png", size=SIZE)
    img = np.asarray(Image.open(out).convert("RGB"))
    fig, view = run_figure(s, res, size=SIZE)
    for i, r in enumerate(s.robots):
        end = res.runs[r.id].trace.steps[-1].pose
        centre = pixel_of(fig, view.ax, end.x, end.y)
        assert disc_share(img, centre, radius_px(view.ax, r.radius), PALETTE.robot_fill(i)) > 0.6
    stats = write_mcap(s, res, tmp_path / "run.mcap")
    assert stats.messages["/tf"] == len(MultiReplay(s, res))
    for r in s.robots:
        assert stats.messages[f"/{r.id}/snamo/robot"] == len(res.runs[r.id].trace.steps)
