"""Tests of snamo.outputs.style / render and of ``snamo show``.

The two-room fixture is the paper's world, snamo-sim-2019/03.yaml, built by hand.
MIT licence; Copyright (c) 2019 Benoit Renault, (c) 2025 David Brown, from Chroma-CITI/namosim
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from shapely.geometry import Polygon, box
from typer.testing import CliRunner

from snamo.cli.main import app
from snamo.geometry import Pose
from snamo.outputs import render
from snamo.outputs.style import (
    PALETTE,
    Movability,
    hex_to_rgb,
    lighten,
    movability_of,
    obstacle_style,
)
from snamo.scenario.model import RobotSpec, Scenario, SensorSpec
from snamo.world.world import Obstacle, TabooZone, Wall, World

DPI, SIZE = 60.0, 6.0  # small pictures keep the tests fast


def two_rooms() -> Scenario:
    """The paper's two-room world (03.yaml), goals as the authors set them."""
    walls = {
        "wall_ext_top": box(-2.2, 3.5, 3.2, 3.7),
        "wall_ext_bottom": box(-2.2, -3.7, 3.2, -3.5),
        "wall_ext_left": box(-2.2, -3.5, -2.0, 3.5),
        "wall_ext_right": box(3.0, -3.5, 3.2, 3.5),
        "wall_mid_top_left": box(-2.0, 0.7, -1.0, 0.9),
        "wall_mid_top_right": box(1.0, 0.7, 3.0, 0.9),
        "wall_mid_bottom_left": box(-2.0, -0.9, -1.0, -0.7),
        "wall_mid_bottom_right": box(1.0, -0.9, 3.0, -0.7),
    }
    obstacles = [
        Obstacle("movable_box", "box", box(-0.5, -2.1, 0.5, -1.1)),
        Obstacle("second_movable_box", "box", box(-0.5, 1.5, 0.5, 2.5)),
    ]
    taboo = (
        TabooZone("top_doorway_taboo", box(-0.95, 0.0, 0.95, 1.9)),
        TabooZone("bottom_doorway_taboo", box(-0.95, -1.9, 0.95, 0.0)),
        TabooZone("wall_mid_bottom_left_taboo", box(-1.95, -2.1, -1.0, -0.95)),
    )
    world = World(
        (-2.2, -3.7, 3.2, 3.7),
        tuple(Wall(k, p) for k, p in walls.items()),
        {o.id: o for o in obstacles},
        taboo,
    )
    sensor = SensorSpec(0.0, 2.4, math.radians(100.0))
    robot = RobotSpec(
        radius=0.5,
        start=Pose(0.0, -2.7, math.radians(90.0)),
        goals=(Pose(2.0, 0.0, 0.0), Pose(2.0, 2.0, 0.0)),
        movable_classes=frozenset({"box"}),
        push_only_classes=frozenset({"box"}),
        geometric=sensor,
        semantic=sensor,
    )
    return Scenario("two_rooms", 0.1, world, (robot,))


def with_more_obstacles(sc: Scenario) -> Scenario:
    """Adds a non-white-listed chair and a fixed (``movable: false``) box."""
    w = sc.world.copy()
    w.obstacles["chair_1"] = Obstacle("chair_1", "chair", box(1.5, -3.0, 2.5, -2.0))
    w.obstacles["heavy"] = Obstacle("heavy", "box", box(1.5, 1.2, 2.5, 2.2), movable=False)
    return dataclasses.replace(sc, world=w)


def picture(sc: Scenario, **kw: object) -> tuple[np.ndarray, render.Axes]:
    fig, ax = render.new_figure(sc, SIZE, DPI)
    render.draw_scenario(ax, sc, **kw)  # type: ignore[arg-type]
    return render.figure_to_rgb(fig), ax


def pixel_box(ax: render.Axes, img: np.ndarray, x0: float, y0: float, x1: float, y1: float):
    """Image rows/cols of a data-space rectangle (row 0 is the top of the image)."""
    (c0, r1), (c1, r0) = ax.transData.transform([(x0, y0), (x1, y1)])
    h = img.shape[0]
    return img[int(h - r0) + 1 : int(h - r1), int(c0) + 1 : int(c1)]


def rgb_distance(a: object, b: object) -> float:
    return float(np.linalg.norm(np.asarray(a, float) - np.asarray(b, float), axis=-1).max())


# --------------------------------------------------------------------------- style


# Machado, Oliveira & Fernandes (2009), severity 1, on linear RGB.
CVD = {
    "deuteranopia": np.array(
        [
            [0.367322, 0.860646, -0.227968],
            [0.280085, 0.672501, 0.047413],
            [-0.01182, 0.04294, 0.968881],
        ]
    ),
    "protanopia": np.array(
        [
            [0.152286, 1.052583, -0.204868],
            [0.114503, 0.786281, 0.099216],
            [-0.003882, -0.048116, 1.051998],
        ]
    ),
}


def simulate(rgb: tuple[int, int, int], m: np.ndarray | None) -> np.ndarray:
    c = np.asarray(rgb, float) / 255.0
    if m is None:
        return c * 255.0
    lin = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    out = np.clip(m @ lin, 0.0, 1.0)
    return 255.0 * np.where(out <= 0.0031308, 12.92 * out, 1.055 * out ** (1 / 2.4) - 0.055)


@pytest.mark.parametrize("vision", [None, *CVD])
def test_knowledge_colours_pairwise_distinct(vision: str | None) -> None:
    colours = PALETTE.knowledge.as_dict()
    assert set(colours) == {"unknown", "movable", "unmovable", "blacklisted"}
    m = CVD[vision] if vision else None
    sim = {k: simulate(hex_to_rgb(v), m) for k, v in colours.items()}
    d = min(np.linalg.norm(sim[a] - sim[b]) for a, b in itertools.combinations(sim, 2))
    assert d >= 60.0, (vision, d)
    # and none of them reads as a wall or as the floor
    for c in colours.values():
        assert rgb_distance(hex_to_rgb(c), hex_to_rgb(PALETTE.wall)) > 60.0
        assert rgb_distance(hex_to_rgb(c), hex_to_rgb(PALETTE.floor)) > 40.0


def test_plan_styles_distinct() -> None:
    plan = PALETTE.plan.as_dict()
    assert list(plan) == ["observation", "transit", "push", "transit_after"]
    rgb = [np.asarray(hex_to_rgb(st.colour), float) for st in plan.values()]
    assert min(np.linalg.norm(a - b) for a, b in itertools.combinations(rgb, 2)) >= 60.0
    assert len({(st.colour, st.linestyle) for st in plan.values()}) == 4


def test_movability_styles() -> None:
    chair = Obstacle("c", "chair", box(0, 0, 1, 1))
    assert movability_of(chair, {"box"}) is Movability.NOT_WHITELISTED
    assert movability_of(chair, {"chair"}) is Movability.MOVABLE
    fixed = dataclasses.replace(chair, movable=False)
    assert movability_of(fixed, {"chair"}) is Movability.FIXED
    styles = [obstacle_style("#DDCC77", m) for m in Movability]
    assert len({(s.face, s.hatch, s.linestyle, s.linewidth) for s in styles}) == 3
    assert styles[0].hatch is None and all(s.hatch for s in styles[1:])


def test_class_colours_independent_of_order() -> None:
    a = PALETTE.class_colours(["table", "box", "chair"])
    b = PALETTE.class_colours(["chair", "chair", "table", "box"])
    assert a == b and len(set(a.values())) == 3


# --------------------------------------------------------------------------- geometry helpers


@pytest.mark.parametrize("hole_ccw", [False, True])
def test_walls_with_holes_are_drawn_hollow(hole_ccw: bool) -> None:
    hole = [(1, 1), (3, 1), (3, 3), (1, 3)]
    ring = Polygon([(0, 0), (4, 0), (4, 4), (0, 4)], [hole if hole_ccw else hole[::-1]])
    sc = two_rooms()
    sc = dataclasses.replace(sc, world=World((-1.0, -1.0, 5.0, 5.0), (Wall("ring", ring),)))
    fig, ax = render.new_figure(sc, SIZE, DPI)
    render.draw_bounds(ax, sc.world.bounds)
    render.draw_walls(ax, sc.world.walls)
    img = render.figure_to_rgb(fig)
    assert rgb_distance(pixel_box(ax, img, 0.2, 0.2, 0.8, 3.8), hex_to_rgb(PALETTE.wall)) <= 2
    assert rgb_distance(pixel_box(ax, img, 1.5, 1.5, 2.5, 2.5), hex_to_rgb(PALETTE.floor)) <= 2


def test_nice_length() -> None:
    assert render.nice_length(5.6) == 1.0
    assert render.nice_length(60.0) == 10.0
    assert render.nice_length(0.9) == pytest.approx(0.1)
    assert render.nice_length(30.0) == 5.0


def test_wrap_label_breaks_at_underscores() -> None:
    assert render._wrap_label("box", 10.0, 6.0) == "box"
    wrapped = render._wrap_label("second_movable_box", 40.0, 6.0)
    assert "\n" in wrapped and wrapped.replace("\n", "") == "second_movable_box"


# --------------------------------------------------------------------------- pictures


@pytest.mark.parametrize(("size", "dpi"), [(6.0, 50.0), (4.0, 101.0), (9.0, 40.0)])
def test_png_pixel_size(tmp_path: Path, size: float, dpi: float) -> None:
    sc = two_rooms()
    out = render.render_scenario(sc, tmp_path / "sub" / "w.png", dpi=dpi, size=size)
    assert out.exists()
    with Image.open(out) as im:
        w, h = im.size
    longer = 2 * round(size * dpi / 2)
    assert max(w, h) == longer
    assert w % 2 == 0 and h % 2 == 0
    fw, fh = render.figure_size_in(sc.world.bounds, size, dpi)
    assert (w, h) == (round(fw * dpi), round(fh * dpi))
    fig, _ = render.new_figure(sc, size, dpi)
    assert render.figure_to_rgb(fig).shape == (h, w, 3)


def test_picture_is_not_blank_and_has_walls() -> None:
    img, ax = picture(two_rooms())
    assert img.dtype == np.uint8 and img.ndim == 3
    colours = np.unique(img.reshape(-1, 3), axis=0)
    assert len(colours) > 200
    wall = np.asarray(hex_to_rgb(PALETTE.wall))
    assert np.all(img == wall, axis=-1).sum() > 2000
    # inside the left outer wall, everything is wall grey
    inner = pixel_box(ax, img, -2.16, -3.0, -2.04, 0.5)
    assert inner.size and rgb_distance(inner, wall) <= 2


def reddish(px: np.ndarray) -> np.ndarray:
    p = px.astype(int)
    return (p[..., 0] - np.maximum(p[..., 1], p[..., 2])) > 25


def test_taboo_red_in_taboo_zone() -> None:
    sc = two_rooms()
    img, ax = picture(sc)
    area = pixel_box(ax, img, -0.85, 0.1, 0.85, 1.35)  # top doorway taboo, clear of the box
    assert reddish(area).mean() > 0.9
    # the same area is not red without taboo zones, nor is an ordinary room corner
    img2, ax2 = picture(
        dataclasses.replace(sc, world=dataclasses.replace(sc.world, taboo_zones=()))
    )
    assert reddish(pixel_box(ax2, img2, -0.85, 0.1, 0.85, 1.35)).mean() < 0.01
    assert reddish(pixel_box(ax, img, 1.5, 2.7, 2.8, 3.3)).mean() < 0.01


def test_obstacle_pixel_has_its_class_colour() -> None:
    img, ax = picture(two_rooms())
    hue = hex_to_rgb(PALETTE.class_colours(["box"])["box"])
    patch = pixel_box(ax, img, -0.42, 1.6, -0.2, 1.8)  # a corner of second_movable_box
    assert patch.size and rgb_distance(patch, hue) <= 3


def test_movability_is_visible() -> None:
    sc = with_more_obstacles(two_rooms())
    img, ax = picture(sc)
    chair_hue = PALETTE.class_colours(["box", "chair"])["chair"]
    chair = pixel_box(ax, img, 1.6, -2.3, 2.4, -2.1)  # hatched, pale chair hue
    movable = pixel_box(ax, img, -0.42, 1.6, -0.2, 1.8)  # solid fill
    fixed = pixel_box(ax, img, 1.6, 1.3, 2.4, 1.5)
    assert len(np.unique(movable.reshape(-1, 3), axis=0)) <= 2
    for hatched in (chair, fixed):  # a hatch pattern: dark lines over the fill
        px = hatched.reshape(-1, 3).astype(float)
        spread = np.linalg.norm(px - np.median(px, axis=0), axis=1)
        assert len(np.unique(px, axis=0)) >= 3 and spread.max() > 40 and np.mean(spread > 20) > 0.1
    # the fill between hatch lines is the pale chair hue
    pale = hex_to_rgb(lighten(chair_hue, 0.55))
    assert np.mean(np.linalg.norm(chair.astype(float) - pale, axis=-1) <= 3) > 0.3


def test_colour_of_overrides_fill() -> None:
    sc = two_rooms()
    fig, ax = render.new_figure(sc, SIZE, DPI)
    render.draw_bounds(ax, sc.world.bounds)
    green = PALETTE.knowledge.movable
    layer = render.draw_obstacles(ax, sc.world.obstacles, lambda o: green, labels=False)
    assert len(layer) == 1  # both boxes share one PatchCollection
    img = render.figure_to_rgb(fig)
    patch = pixel_box(ax, img, -0.3, -1.9, 0.3, -1.3)
    assert rgb_distance(patch, hex_to_rgb(green)) <= 3


def test_title_and_layers() -> None:
    sc = two_rooms()
    _, ax = render.new_figure(sc, SIZE, DPI)
    layers = render.draw_scenario(ax, sc)
    assert ax.get_title(loc="left") == "two_rooms"
    assert ax.get_aspect() == 1.0
    assert ax.get_xlim()[0] < -2.2 and ax.get_ylim()[1] > 3.7  # bounds plus a margin
    labels = [t.get_text() for t in layers["legend"].get_texts()]  # type: ignore[union-attr]
    assert any("taboo" in t for t in labels) and any("semantic" in t for t in labels)
    assert any(t.startswith("box: movable") and "push-only" in t for t in labels)
    ids = {t.get_text().replace("\n", "") for t in layers["obstacles"] if hasattr(t, "get_text")}
    assert {"movable_box", "second_movable_box", "P"} <= ids


def test_robot_update_moves_the_disc() -> None:
    sc = two_rooms()
    fig, ax = render.new_figure(sc, SIZE, DPI)
    render.draw_bounds(ax, sc.world.bounds)
    robot = render.draw_robot(ax, sc.robot.start, 0.5, sc.robot.geometric, sc.robot.semantic)
    face, floor = hex_to_rgb(PALETTE.robot), hex_to_rgb(PALETTE.floor)
    old_place = (-0.3, -2.95, -0.1, -2.75)  # behind the robot: no cone there
    img = render.figure_to_rgb(fig)
    assert rgb_distance(pixel_box(ax, img, *old_place), face) <= 3
    assert rgb_distance(pixel_box(ax, img, 1.7, 1.75, 1.9, 1.95), floor) <= 3
    robot.update(Pose(2.0, 2.0, 0.0))
    img = render.figure_to_rgb(fig)
    assert rgb_distance(pixel_box(ax, img, 1.7, 1.75, 1.9, 1.95), face) <= 3
    assert rgb_distance(pixel_box(ax, img, *old_place), floor) <= 3
    wedge, _ = robot.cones["geometric"]
    assert (wedge.theta1, wedge.theta2) == pytest.approx((-50.0, 50.0))


def test_background_cache_matches_a_full_draw() -> None:
    sc = two_rooms()

    def build(animated: bool):
        fig, ax = render.new_figure(sc, SIZE, DPI)
        render.draw_bounds(ax, sc.world.bounds)
        render.draw_taboo_zones(ax, sc.world.taboo_zones)
        render.draw_walls(ax, sc.world.walls)
        moving = [
            render.draw_obstacles(ax, sc.world.obstacles),
            render.draw_goals(ax, sc.robot.goals, 0.5, reached={0}),
            render.draw_robot(ax, sc.robot.start, 0.5, sc.robot.geometric, sc.robot.semantic),
        ]
        if animated:
            for layer in moving:
                layer.set_animated(True)
        return fig, moving

    fig_full, _ = build(False)
    full = render.figure_to_rgb(fig_full)
    fig, moving = build(True)
    cache = render.BackgroundCache(fig)
    artists = [a for layer in moving for a in layer]
    frame = cache.frame(artists)
    assert frame.shape == full.shape
    assert np.abs(frame.astype(int) - full.astype(int)).max() <= 2
    moving[2].update(Pose(2.0, -2.5, math.pi))  # type: ignore[attr-defined]
    frame2 = cache.frame(artists)
    changed = np.any(frame2 != frame, axis=-1)
    assert 0.005 < changed.mean() < 0.3  # only the robot's neighbourhood changed


def test_render_does_not_use_pyplot() -> None:
    code = (
        "import sys, math;"
        "from snamo import load_scenario;"
        "from snamo.outputs.render import new_figure, draw_scenario, figure_to_rgb;"
        "sc = load_scenario(None); fig, ax = new_figure(sc, 3.0, 40); draw_scenario(ax, sc);"
        "figure_to_rgb(fig); print('matplotlib.pyplot' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# --------------------------------------------------------------------------- CLI


runner = CliRunner()


def test_cli_show_default(tmp_path: Path) -> None:
    out = tmp_path / "world.png"
    res = runner.invoke(app, ["show", "-o", str(out), "--dpi", "40", "--size", "5"])
    assert res.exit_code == 0, res.output
    assert str(out) in res.output
    with Image.open(out) as im:
        assert max(im.size) == 200


def test_cli_show_file(tmp_path: Path) -> None:
    from snamo.scenario.load import default_scenario_path

    src = tmp_path / "copy.yaml"
    src.write_text(default_scenario_path().read_text())
    out = tmp_path / "pic.png"
    res = runner.invoke(app, ["show", str(src), "--output", str(out), "--dpi", "30"])
    assert res.exit_code == 0, res.output
    assert out.stat().st_size > 1000


@pytest.mark.parametrize("content", [None, "format: snamo/1\nname: [oops\n"])
def test_cli_show_bad_file_exits_2(tmp_path: Path, content: str | None) -> None:
    src = tmp_path / "bad.yaml"
    if content is not None:
        src.write_text(content)
    res = runner.invoke(app, ["show", str(src), "-o", str(tmp_path / "x.png")])
    assert res.exit_code == 2
    assert "Traceback" not in res.output
    assert "error" in res.output.lower()
    assert not (tmp_path / "x.png").exists()


def test_cli_show_bad_options(tmp_path: Path) -> None:
    res = runner.invoke(app, ["show", "-o", str(tmp_path / "x.jpg")])
    assert res.exit_code == 2 and "png" in res.output
    res = runner.invoke(app, ["show", "-o", str(tmp_path / "x.png"), "--dpi", "0"])
    assert res.exit_code == 2


def test_show_refuses_a_picture_too_small_or_too_large(tmp_path: Path) -> None:
    """A 40 px picture crashed the font renderer (exit 1); now a clear error, exit 2."""
    for dpi, size in (("20", "2"), ("1000", "50")):
        args = ["show", "-o", str(tmp_path / "x.png"), "--dpi", dpi, "--size", size]
        res = runner.invoke(app, args)
        assert res.exit_code == 2, res.output
        assert "px on its longer side" in res.output
