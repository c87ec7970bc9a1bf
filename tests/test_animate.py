"""Run pictures: animation frames, GIF, MP4, final PNG, compare PNG (snamo.outputs.animate,
snamo.outputs.compare_png, snamo.outputs.replay) and the ``snamo run``/``compare`` options.

The reference frame is tests/data/reference/states_final_64.png; regenerate it after an
intended change of the pictures with ``SNAMO_UPDATE_REFERENCE=1 pytest tests/test_animate.py``
(and look at it).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely
from PIL import Image
from typer.testing import CliRunner

from snamo.cli.main import app
from snamo.geometry import Pose
from snamo.importers import load_scenario
from snamo.outputs import animate
from snamo.outputs.compare_png import compare_figure, metrics_line, render_compare_png
from snamo.outputs.render import figure_size_in, figure_to_rgb
from snamo.outputs.replay import Replay
from snamo.outputs.style import PALETTE, LineStyle, Palette, PlanStyles, darken, hex_to_rgb
from snamo.scenario.model import Scenario, SensorSpec
from snamo.scenario.write import save_scenario
from snamo.sim import run_scenario
from snamo.sim.simulator import RunResult
from snamo.world.knowledge import Movability
from snamo.world.world import Obstacle, Wall
from worlds import corridor_world, make_scenario, rect

REFERENCE = Path(__file__).parent / "data" / "reference" / "states_final_64.png"
SMALL = animate.FrameSize(6.0, 40.0)  # 240 px wide: fast
TOLERANCE = 0.8  # mean abs difference, grey levels (0..255), of the 64 px reference frame


def states_world() -> Scenario:
    """Every knowledge state occurs: a fixed box blocks the short way (white-listed, so
    S-NAMO tries to push it: the push fails, it is blacklisted), a chair (not white-listed:
    unmovable), a box beside the route (movable), and a box in the far corner that the long
    geometric sensor sees but the short semantic one never identifies (unknown)."""
    walls = [
        Wall("b0", rect(5.0, 0.0, 7.0, 2.3)),
        Wall("b1", rect(5.0, 3.7, 7.0, 7.3)),
        Wall("b2", rect(5.0, 8.7, 7.0, 10.0)),
    ]
    obstacles = [
        Obstacle("heavy", "box", rect(5.5, 2.5, 6.5, 3.5), movable=False),
        Obstacle("chair", "chair", rect(2.5, 0.3, 3.3, 1.1)),
        Obstacle("crate", "box", rect(1.0, 5.0, 1.8, 5.8)),
        Obstacle("far", "box", rect(10.8, 8.8, 11.6, 9.6)),
    ]
    return make_scenario(
        (12.0, 10.0),
        walls,
        obstacles,
        start=Pose(2.0, 3.0, 0.0),
        goals=(Pose(10.0, 3.0, 0.0),),
        knows="walls",
        geometric=SensorSpec(0.0, 9.0, math.radians(200)),
        semantic=SensorSpec(0.0, 3.0, math.radians(200)),
    )


@pytest.fixture(scope="module")
def states_run() -> tuple[Scenario, RunResult]:
    s = states_world()
    return s, run_scenario(s, "snamo")


@pytest.fixture(scope="module")
def corridor_run() -> tuple[Scenario, RunResult]:
    s = corridor_world()
    return s, run_scenario(s, "snamo")


def near(img: np.ndarray, colour: str, tol: float = 12.0) -> np.ndarray:
    d = np.linalg.norm(img.astype(float) - np.asarray(hex_to_rgb(colour), float), axis=-1)
    return d <= tol


def inside_pixels(a: animate.Animator, img: np.ndarray, poly: shapely.Geometry) -> np.ndarray:
    """Pixels of ``img`` well inside ``poly`` (its bounds shrunk by 15 %)."""
    x0, y0, x1, y1 = poly.bounds
    dx, dy = 0.15 * (x1 - x0), 0.15 * (y1 - y0)
    r0, c0 = a.pixel_of(x0 + dx, y1 - dy)
    r1, c1 = a.pixel_of(x1 - dx, y0 + dy)
    return img[r0 : r1 + 1, c0 : c1 + 1]


# --------------------------------------------------------------------------- frame selection


def test_frame_indices_every_k_and_always_the_last() -> None:
    assert animate.frame_indices(10, 3) == [0, 3, 6, 9]
    assert animate.frame_indices(11, 3) == [0, 3, 6, 9, 10]
    assert animate.frame_indices(1, 5) == [0]
    assert animate.frame_indices(0) == []
    with pytest.raises(ValueError):
        animate.frame_indices(10, 0)


@pytest.mark.parametrize("n", [1, 2, 299, 300, 301, 302, 599, 600, 601, 5000, 20_001])
def test_default_every_keeps_gifs_short(n: int) -> None:
    k = animate.default_every(n)
    frames = animate.frame_indices(n)
    assert len(frames) <= animate.MAX_GIF_FRAMES + 1
    assert frames[-1] == n - 1
    if k > 1:  # the smallest such k: one less would give too many frames
        assert len(range(0, n - 1, k - 1)) > animate.MAX_GIF_FRAMES - 1


# --------------------------------------------------------------------------- replay


def test_every_knowledge_state_occurs_in_the_states_world(states_run) -> None:
    s, res = states_run
    rp = Replay(s, res)
    final = {o.id: rp.state(o) for o in rp.steps[-1].known.values()}
    assert final == {
        "heavy": Movability.BLACKLISTED,
        "chair": Movability.UNMOVABLE,
        "crate": Movability.MOVABLE,
        "far": Movability.UNKNOWN,
    }
    assert res.report.goals[0].failed_pushes == 1


def test_namo_policy_sees_everything_movable(states_run) -> None:
    s, _ = states_run
    namo = run_scenario(s, "namo")
    rp = Replay(s, namo)
    states = {rp.state(o) for st in rp.steps for o in st.known.values()}
    assert states <= {Movability.MOVABLE, Movability.BLACKLISTED}
    assert not rp.policy.social and rp.policy.states == (Movability.MOVABLE, Movability.BLACKLISTED)


def test_goal_is_reached_at_its_last_step(states_run) -> None:
    s, res = states_run
    rp = Replay(s, res)
    assert rp.reached(0) == ()
    assert rp.reached(len(rp) - 1) == (0,)
    assert res.trace.steps[-1].pose.distance(s.robot.goals[0]) < 1e-6


def test_target_outline_is_where_the_push_leaves_the_box(corridor_run) -> None:
    s, res = corridor_run
    rp = Replay(s, res)
    pushes = [r for r in res.trace.plans if r.plan.obstacle_id == "box_1"]
    assert pushes, "the corridor run pushes its box"
    target = rp.target_polygon(pushes[-1])
    assert target is not None
    moved = res.truth.obstacles["box_1"].polygon
    assert shapely.hausdorff_distance(target, moved) < 1e-6
    start = s.world.obstacles["box_1"].polygon
    assert shapely.hausdorff_distance(start, moved) > 0.1  # it did move


# --------------------------------------------------------------------------- frames


def test_frame_size_and_not_blank(states_run) -> None:
    s, res = states_run
    a = animate.Animator(s, res, size=SMALL)
    img = a.frame(0)
    fw, fh = figure_size_in(s.world.bounds, SMALL.size_in, SMALL.dpi)
    assert img.shape == (round(fh * SMALL.dpi), round(fw * SMALL.dpi), 3)
    assert img.shape[0] % 2 == 0 and img.shape[1] % 2 == 0
    assert img.std() > 20 and len(np.unique(img.reshape(-1, 3), axis=0)) > 50


def test_knowledge_state_colours_appear_on_the_obstacles(states_run) -> None:
    s, res = states_run
    a = animate.Animator(s, res, size=animate.FrameSize(8.0, 60.0))
    last = len(res.trace.steps) - 1
    img = a.frame(last)
    known = res.trace.steps[last].known
    expected = {
        "heavy": PALETTE.knowledge.blacklisted,
        "chair": PALETTE.knowledge.unmovable,
        "crate": PALETTE.knowledge.movable,
        "far": PALETTE.knowledge.unknown,
    }
    for oid, colour in expected.items():
        px = inside_pixels(a, img, known[oid].polygon)
        assert px.size > 0
        share = near(px, colour).mean()
        assert share > 0.5, f"{oid}: only {share:.0%} of its pixels have the {colour} fill"
    # At step 0 the heavy box is seen but not identified: unknown grey, not vermillion.
    img0 = a.frame(0)
    px = inside_pixels(a, img0, res.trace.steps[0].known["heavy"].polygon)
    assert near(px, PALETTE.knowledge.unknown).mean() > 0.5
    assert near(px, PALETTE.knowledge.blacklisted).mean() < 0.05


def test_unseen_obstacles_have_only_a_dashed_outline() -> None:
    sensors = SensorSpec(0.0, 2.0, math.radians(120))
    s = corridor_world(knows="walls", geometric=sensors, semantic=sensors)
    res = run_scenario(s, "snamo")
    assert "box_1" not in res.trace.steps[0].known
    a = animate.Animator(s, res, size=animate.FrameSize(8.0, 60.0))
    img = a.frame(0)
    box = s.world.obstacles["box_1"].polygon
    px = inside_pixels(a, img, box)
    # not filled (the transit-only plan crosses it: the robot does not know it is there)
    assert near(px, PALETTE.floor, 3.0).mean() > 0.6
    for colour in PALETTE.knowledge.as_dict().values():
        assert near(px, colour).mean() < 0.02
    # its true outline is dashed: along the west edge, dark and light pixels alternate
    x0, y0, _, y1 = box.bounds
    r_top, c = a.pixel_of(x0, y1)
    r_bot, _ = a.pixel_of(x0, y0)
    band = img[r_top + 2 : r_bot - 1, c - 1 : c + 2].astype(float).mean(axis=-1).min(axis=1)
    dark = band < 180
    assert 0.2 < dark.mean() < 0.9, dark.astype(int)


def test_background_is_cached_and_frames_change_only_where_things_move(states_run) -> None:
    s, res = states_run
    a = animate.Animator(s, res, size=SMALL)
    f1, f2 = a.frame(10), a.frame(11)
    changed = np.any(f1 != f2, axis=-1).mean()
    assert 0.0 < changed < 0.25
    # the same step twice gives the same picture (no state leaks between frames)
    a.frame(100)
    assert np.array_equal(a.frame(10), f1)


def test_frame_matches_the_reference(states_run) -> None:
    """Down-sampled greyscale final frame against the stored reference (mean abs diff).

    Plan and path are left out, so that the planner's choice of route does not count: the
    test is about the drawing (layout, legend, walls, obstacles by state, robot, goals).
    """
    s, res = states_run
    a = animate.Animator(s, res, size=animate.FrameSize(8.0, 40.0), plan=False, trail=False)
    img = Image.fromarray(a.frame(len(res.trace.steps) - 1)).convert("L")
    small = np.asarray(img.resize((64, round(64 * img.height / img.width)), Image.Resampling.BOX))
    if os.environ.get("SNAMO_UPDATE_REFERENCE"):
        REFERENCE.parent.mkdir(parents=True, exist_ok=True)
        Image.fromarray(small).save(REFERENCE)
    ref = np.asarray(Image.open(REFERENCE).convert("L"))
    assert small.shape == ref.shape
    diff = np.abs(small.astype(float) - ref.astype(float)).mean()
    assert diff < TOLERANCE, f"the final frame differs from the reference by {diff:.2f} levels"
    # the tolerance is tight enough to catch a missing layer: the same frame without the
    # obstacles (their fills turned white) is out of tolerance
    v = a.view
    v._known.set_facecolor("#FFFFFF")
    v._known.set_edgecolor("#FFFFFF")
    blank = Image.fromarray(a.cache.frame(v.artists)).convert("L")
    blank_small = np.asarray(blank.resize(small.shape[::-1], Image.Resampling.BOX))
    assert np.abs(blank_small.astype(float) - ref.astype(float)).mean() > TOLERANCE


# --------------------------------------------------------------------------- files


def test_gif_frames_follow_every_and_hold_the_last(tmp_path: Path, corridor_run) -> None:
    s, res = corridor_run
    n = len(res.trace.steps)
    stats = animate.write_animation(s, res, gif=tmp_path / "a.gif", every=7, fps=20, size=SMALL)
    assert stats.frames == len(animate.frame_indices(n, 7))
    with Image.open(tmp_path / "a.gif") as im:
        assert im.n_frames == stats.frames
        assert im.size == (stats.width, stats.height)
        assert im.info.get("loop") == 0
        durations = []
        for i in range(im.n_frames):
            im.seek(i)
            durations.append(im.info["duration"])
        last = np.asarray(im.convert("RGB"))
    assert durations[0] == 50 and durations[-1] == 2000
    direct = animate.Animator(s, res, size=SMALL).frame(n - 1)
    # the palette keeps the picture: the last GIF frame is close to the RGB frame
    assert np.abs(last.astype(int) - direct.astype(int)).mean() < 3.0


def test_mp4_is_written_with_even_size(tmp_path: Path, corridor_run) -> None:
    pytest.importorskip("imageio_ffmpeg")
    import imageio_ffmpeg

    s, res = corridor_run
    out = tmp_path / "a.mp4"
    stats = animate.write_animation(s, res, mp4=out, every=10, fps=10, size=SMALL)
    assert out.stat().st_size > 1000
    n_frames, _ = imageio_ffmpeg.count_frames_and_secs(str(out))
    assert n_frames == stats.frames - 1 + round(animate.HOLD_LAST_S * 10)
    reader = imageio_ffmpeg.read_frames(str(out))
    meta = next(reader)
    reader.close()
    assert tuple(meta["size"]) == (stats.width, stats.height)
    assert stats.width % 2 == 0 and stats.height % 2 == 0


def test_final_png(tmp_path: Path, states_run) -> None:
    s, res = states_run
    out = animate.render_final_png(s, res, tmp_path / "sub" / "f.png", size=SMALL)
    with Image.open(out) as im:
        fw, fh = figure_size_in(s.world.bounds, SMALL.size_in, SMALL.dpi)
        assert im.size == (round(fw * SMALL.dpi), round(fh * SMALL.dpi))
        img = np.asarray(im.convert("RGB"))
    assert near(img, PALETTE.knowledge.blacklisted).sum() > 20


def test_compare_png_has_a_panel_per_planner(tmp_path: Path, states_run) -> None:
    s, res = states_run
    namo = run_scenario(s, "namo")
    one = figure_to_rgb(compare_figure(s, {"snamo": res}, panel_in=3.0, dpi=40))
    two = figure_to_rgb(compare_figure(s, {"namo": namo, "snamo": res}, panel_in=3.0, dpi=40))
    assert one.shape[0] == two.shape[0] and two.shape[1] > one.shape[1] * 1.3
    fig = compare_figure(s, {"namo": namo, "snamo": res}, panel_in=3.0, dpi=40)
    maps = [ax for ax in fig.axes if ax.get_title(loc="left")]
    assert [ax.get_title(loc="left") for ax in maps] == ["namo", "snamo"]
    texts = [t.get_text() for ax in maps for t in ax.texts]
    assert metrics_line(res) in texts and metrics_line(namo) in texts
    line = metrics_line(res)
    tot = res.report.totals()
    final = res.report.goals[-1].taboo_intrusions
    assert line.startswith(f"reached {tot['reached']}/{tot['goals']} · taboo intrusions {final} ")
    out = render_compare_png(s, {"namo": namo, "snamo": res}, tmp_path / "c.png", dpi=30)
    assert out.exists() and out.stat().st_size > 1000


def unique_plan_palette() -> Palette:
    """The default palette with plan colours found nowhere else in a picture."""
    plan = PlanStyles(
        LineStyle("#FF00FF", ":", 2.2),
        LineStyle("#00FFFF", "-", 2.0),
        LineStyle("#FFFF00", "-", 3.2),
        LineStyle("#7F00FF", "--", 2.0),
    )
    return dataclasses.replace(PALETTE, plan=plan)


def plan_pixels(img: np.ndarray, palette: Palette) -> int:
    colours = [st.colour for st in palette.plan.as_dict().values()]
    colours.append(darken(palette.plan.push.colour, 0.15))  # the push target outline
    return int(sum(near(img, c, tol=30.0).sum() for c in colours))


def test_final_png_shows_the_final_state_without_plan(tmp_path: Path, corridor_run) -> None:
    s, res = corridor_run
    pal = unique_plan_palette()
    rp = Replay(s, res)
    push = next(k for k, st in enumerate(res.trace.steps) if st.action == "push")
    assert rp.executing(push) is not None and rp.executing(len(rp) - 1) is None
    mid = animate.render_final_png(s, res, tmp_path / "mid.png", size=SMALL, step=push, palette=pal)
    end = animate.render_final_png(s, res, tmp_path / "end.png", size=SMALL, palette=pal)
    with Image.open(mid) as a, Image.open(end) as b:
        mid_img, end_img = np.asarray(a.convert("RGB")), np.asarray(b.convert("RGB"))
    assert plan_pixels(mid_img, pal) > 10  # a plan being executed is drawn, with its legend
    assert plan_pixels(end_img, pal) == 0  # the final state: no plan, no push target, no entry


def test_animation_drops_the_plan_once_the_goal_is_reached(corridor_run) -> None:
    s, res = corridor_run
    pal = unique_plan_palette()
    a = animate.Animator(s, res, size=SMALL, palette=pal)
    push = next(k for k, st in enumerate(res.trace.steps) if st.action == "push")
    map_cols = slice(0, a.pixel_of(s.world.bounds[2], 0.0)[1])  # the map, not the legend
    assert plan_pixels(a.frame(push)[:, map_cols], pal) > 5
    last = a.frame(len(res.trace.steps) - 1)
    assert plan_pixels(last, pal) > 0  # the legend still explains the plan colours
    assert plan_pixels(last[:, map_cols], pal) == 0


def test_compare_png_json_and_table_agree_on_taboo_intrusions(tmp_path: Path) -> None:
    """NAMO leaves one box in a doorway for both goals: one intrusion, not two."""
    s = load_scenario(None)
    res = runner.invoke(app, ["compare", "-o", str(tmp_path)])
    assert res.exit_code == 0, res.output
    data = json.loads((tmp_path / "compare.json").read_text())
    table = " ".join(res.output.split())
    for name in ("namo", "snamo"):
        run = run_scenario(s, name)
        rep = data["planners"][name]
        n = rep["totals"]["taboo_intrusions"]
        # the independent count: moved obstacles that end the run inside a taboo zone
        zones = shapely.union_all([z.polygon for z in s.world.taboo_zones])
        final = run.trace.steps[-1].truth
        moved = {m["id"] for g in rep["goals"] for m in g["moved"]}
        inside = {i for i in moved if final[i].intersection(zones).area > 1e-6}
        assert n == len(inside) == rep["goals"][-1]["taboo_intrusions"]
        assert sorted(inside) == sorted(rep["totals"]["taboo_intruders"])
        fig = compare_figure(s, {name: run}, panel_in=3.0, dpi=30)
        texts = [t.get_text() for ax in fig.axes for t in ax.texts]
        assert any(f"taboo intrusions {n} ·" in t for t in texts), texts
    assert data["planners"]["namo"]["totals"]["taboo_intrusions"] == 1
    namo, snamo = (data["planners"][p]["totals"]["taboo_intrusions"] for p in ("namo", "snamo"))
    assert f"taboo intrusions {namo} {snamo}" in table


# --------------------------------------------------------------------------- CLI

runner = CliRunner()


@pytest.fixture(scope="module")
def states_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("scn") / "states.yaml"
    save_scenario(states_world(), path)
    return path


def test_cli_run_writes_gif_png_and_mp4(tmp_path: Path, states_file: Path) -> None:
    gif, png = tmp_path / "run.gif", tmp_path / "final.png"
    args = ["run", str(states_file), "-o", str(tmp_path), "-q", "--gif", str(gif)]
    args += ["--png", str(png), "--every", "20", "--fps", "5", "--dpi", "30"]
    mp4 = tmp_path / "run.mp4"
    has_ffmpeg = animate.mp4_available()
    if has_ffmpeg:
        args += ["--mp4", str(mp4)]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    n_steps = sum(1 for line in (tmp_path / "trace.jsonl").open() if '"type": "step"' in line)
    with Image.open(gif) as im:
        assert im.n_frames == len(animate.frame_indices(n_steps, 20))
        assert im.info["duration"] == 200
    assert png.exists()
    assert mp4.exists() == has_ffmpeg


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--gif", "x.png"], "--gif must be a .gif file"),
        (["--png", "x.gif"], "--png must be a .png file"),
        (["--mcap", "x.bag"], "--mcap must be a .mcap file"),
        (["--gif", "x.gif", "--every", "0"], "--every must be at least 1"),
        (["--gif", "x.gif", "--fps", "0"], "--fps must be within"),
    ],
)
def test_cli_bad_picture_options_exit_2(tmp_path: Path, args: list[str], message: str) -> None:
    res = runner.invoke(app, ["run", "-o", str(tmp_path), "-q", *args])
    assert res.exit_code == 2
    assert message in " ".join(res.output.split())


def test_cli_mp4_without_imageio_ffmpeg_says_how_to_get_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util,
        "find_spec",
        lambda name, *a: None if name == "imageio_ffmpeg" else real(name, *a),
    )
    res = runner.invoke(app, ["run", "-o", str(tmp_path), "-q", "--mp4", str(tmp_path / "a.mp4")])
    assert res.exit_code == 2
    assert "snamo[mp4]" in res.output and not (tmp_path / "report.json").exists()


def test_cli_compare_png(tmp_path: Path, states_file: Path) -> None:
    out = tmp_path / "cmp.png"
    res = runner.invoke(
        app, ["compare", str(states_file), "-o", str(tmp_path), "-q", "--png", str(out)]
    )
    assert res.exit_code == 0, res.output
    with Image.open(out) as im:
        assert im.width > im.height  # two panels side by side


def test_plain_run_does_not_import_drawing_or_ros_libraries(tmp_path: Path) -> None:
    code = (
        "import sys\n"
        "from snamo.cli.main import app\n"
        "try:\n"
        f"    app(['run', '-q', '--no-trace', '-o', {str(tmp_path)!r}])\n"
        "except SystemExit:\n"
        "    pass\n"
        "libs = ('matplotlib', 'rosbags', 'PIL', 'imageio_ffmpeg')\n"
        "print(sorted(m for m in libs if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip().splitlines()[-1] == "[]"
    assert (tmp_path / "report.json").exists()


def test_too_large_gif_is_refused_with_advice(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, corridor_run
) -> None:
    s, res = corridor_run
    monkeypatch.setattr(animate, "MAX_GIF_BYTES", 10 * 240 * 200)  # about 10 small frames
    with pytest.raises(animate.AnimationTooLarge, match="--every"):
        animate.write_animation(s, res, gif=tmp_path / "a.gif", every=1, size=SMALL)
    assert not (tmp_path / "a.gif").exists()
    res2 = runner.invoke(app, ["run", "-o", str(tmp_path), "-q", "--gif", str(tmp_path / "b.gif")])
    assert res2.exit_code == 2 and "larger --every" in " ".join(res2.output.split())
    assert (tmp_path / "report.json").exists()
