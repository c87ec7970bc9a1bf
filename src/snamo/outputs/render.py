"""Drawing a scenario with matplotlib, one layer per function.

Object-oriented matplotlib only: a :class:`~matplotlib.figure.Figure` on an Agg
canvas, no ``pyplot`` state, no GUI backend. Each ``draw_*`` function adds one
layer to an :class:`~matplotlib.axes.Axes` and returns a :class:`Layer` holding
its artists, so an animation can draw the static background once
(:data:`~snamo.outputs.style.STATIC_LAYERS`), cache it with
:class:`BackgroundCache`, and redraw only the moving layers per frame
(:meth:`RobotLayer.update` moves the robot without new artists).

Frame: metres, x east, y north, equal aspect (no flipping).
"""

from __future__ import annotations

import math
import textwrap
import weakref
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection, PatchCollection
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.legend import Legend
from matplotlib.legend_handler import HandlerTuple
from matplotlib.lines import Line2D
from matplotlib.offsetbox import AnchoredOffsetbox, AuxTransformBox, TextArea, VPacker
from matplotlib.patches import Circle, Patch, PathPatch, Rectangle, Wedge
from matplotlib.path import Path as MplPath
from matplotlib.text import Text
from matplotlib.ticker import MaxNLocator
from matplotlib.transforms import offset_copy
from shapely.geometry.polygon import orient

from snamo.geometry import Pose
from snamo.outputs.style import (
    PALETTE,
    ZORDER,
    Movability,
    Palette,
    PatchStyle,
    darken,
    movability_of,
    obstacle_style,
)
from snamo.scenario.model import Scenario, SensorSpec
from snamo.world.world import Obstacle, TabooZone, Wall

#: Figure size (longer side, inches) at which fonts and line widths are nominal.
REFERENCE_SIZE_IN = 8.0

# Layout at scale 1, inches: margins around the map and the right-hand column
# that holds the legend and the scale bar.
_LEFT_IN, _BOTTOM_IN, _TOP_IN = 0.62, 0.55, 0.66
_COLUMN_GAP_IN, _COLUMN_IN, _RIGHT_PAD_IN = 0.22, 2.55, 0.1
_MIN_MAP_HEIGHT_IN = 3.6  # the legend column needs about this much

Colour = Any  # anything matplotlib.colors.to_rgba accepts


# ---------------------------------------------------------------------------
# Layers


@dataclass
class Layer:
    """The artists one ``draw_*`` call added, in drawing order."""

    name: str
    artists: list[Artist] = field(default_factory=list)

    def __iter__(self) -> Iterator[Artist]:
        return iter(self.artists)

    def __len__(self) -> int:
        return len(self.artists)

    def set_animated(self, animated: bool = True) -> None:
        """Mark the artists as moving (skipped by a full draw, drawn by the cache)."""
        for a in self.artists:
            a.set_animated(animated)

    def remove(self) -> None:
        """Take the artists off their axes (to redraw the layer from scratch)."""
        for a in self.artists:
            a.remove()
        self.artists.clear()


@dataclass
class RobotLayer(Layer):
    """The robot disc, its heading tick and its sensor cones; :meth:`update` moves them."""

    disc: Circle | None = None
    heading: Line2D | None = None
    cones: dict[str, tuple[Wedge, SensorSpec]] = field(default_factory=dict)
    radius: float = 0.0

    def update(self, pose: Pose) -> None:
        """Move every part to ``pose`` in place (no new artists)."""
        if self.disc is not None:
            self.disc.set_center(pose.xy)
        if self.heading is not None:
            self.heading.set_data(*_tick(pose, 0.0, self.radius))
        for wedge, spec in self.cones.values():
            t1, t2 = _cone_angles(pose.yaw, spec.fov)
            wedge.set_center(pose.xy)
            wedge.set_theta1(t1)
            wedge.set_theta2(t2)


# ---------------------------------------------------------------------------
# Helpers


def polygon_path(geom: shapely.Geometry) -> MplPath:
    """A matplotlib path of a (multi)polygon, holes included."""
    # Exteriors counter-clockwise, holes clockwise: matplotlib fills by the
    # non-zero winding rule, so a hole must turn the other way to stay empty.
    polys = [orient(p, 1.0) for p in (geom.geoms if hasattr(geom, "geoms") else [geom])]
    verts: list[np.ndarray] = []
    codes: list[int] = []
    for poly in polys:
        for ring in (poly.exterior, *poly.interiors):
            c = np.asarray(ring.coords, dtype=float)[:, :2]
            if len(c) < 4:
                continue
            verts.append(c)
            codes.extend([MplPath.MOVETO, *([MplPath.LINETO] * (len(c) - 2)), MplPath.CLOSEPOLY])
    if not verts:
        return MplPath(np.zeros((0, 2)))
    return MplPath(np.concatenate(verts), codes)


#: Per-figure scale overrides set by :func:`set_figure_scale` (multi-panel figures).
_SCALE_OVERRIDES: weakref.WeakKeyDictionary[Figure, float] = weakref.WeakKeyDictionary()


def set_figure_scale(fig: Figure, scale: float | None) -> None:
    """Fix the font and line-width factor of ``fig`` (None: back to its size).

    A figure with several map panels uses the scale of one panel, not of the
    whole figure, so each panel looks like a single picture of that size.
    """
    if scale is None:
        _SCALE_OVERRIDES.pop(fig, None)
    elif scale <= 0:
        raise ValueError(f"scale must be positive, got {scale}")
    else:
        _SCALE_OVERRIDES[fig] = float(scale)


def scale_of(ax: Axes) -> float:
    """Font and line-width factor of ``ax``'s figure (1 at :data:`REFERENCE_SIZE_IN`)."""
    fig = _figure_of(ax)
    override = _SCALE_OVERRIDES.get(fig)
    if override is not None:
        return override
    return float(max(fig.get_size_inches())) / REFERENCE_SIZE_IN


def _figure_of(ax: Axes) -> Figure:
    """The root figure of ``ax`` (also through subfigures)."""
    fig = ax.get_figure()
    root = getattr(fig, "figure", fig)
    assert isinstance(root, Figure)
    return root


def _rgba(colour: Colour, alpha: float | None = None) -> tuple[float, float, float, float]:
    return to_rgba(colour, alpha)


def _tick(pose: Pose, r0: float, r1: float) -> tuple[list[float], list[float]]:
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    return [pose.x + r0 * c, pose.x + r1 * c], [pose.y + r0 * s, pose.y + r1 * s]


def _cone_angles(yaw: float, fov: float) -> tuple[float, float]:
    half = math.degrees(min(fov, 2.0 * math.pi)) / 2.0
    centre = math.degrees(yaw)
    return centre - half, centre + half


def _apply_hatch_colour(artist: Patch | PatchCollection, colour: Colour | None) -> None:
    """Hatch colour, on matplotlib >= 3.10 (older ones hatch in the edge colour)."""
    if colour is None:
        return
    if hasattr(artist, "set_hatchcolor"):
        artist.set_hatchcolor(colour)


def _styled_collection(
    paths: Sequence[MplPath], styles: Sequence[PatchStyle], scale: float, zorder: float
) -> PatchCollection:
    """One collection for patches sharing hatch and line style (colours may differ)."""
    first = styles[0]
    coll = PatchCollection(
        [PathPatch(p) for p in paths],
        facecolors=[_rgba(s.face, s.alpha) for s in styles],
        edgecolors=[_rgba(s.edge) for s in styles],
        linewidths=[s.linewidth * scale for s in styles],
        linestyles=first.linestyle,
        hatch=first.hatch,
        zorder=zorder,
        match_original=False,
    )
    if first.hatch is not None:
        _apply_hatch_colour(coll, [_rgba(s.hatch_colour or s.edge) for s in styles])
    return coll


def _wrap_label(text: str, width_pt: float, fontsize: float) -> str:
    """Break ``text`` at ``_``/``-``/spaces so that it fits ``width_pt`` (rough estimate)."""
    per_char = 0.56 * fontsize
    max_chars = max(6, int(width_pt / per_char))
    if len(text) <= max_chars:
        return text
    spaced = text.replace("_", "_\u200b").replace("-", "-\u200b")
    lines = textwrap.wrap(spaced.replace("\u200b", " "), max_chars, break_long_words=False)
    # Re-glue: wrap() put spaces after separators; drop them.
    return "\n".join(line.replace("_ ", "_").replace("- ", "-").strip() for line in lines)


def _points_per_metre(ax: Axes) -> float:
    (x0, _), (x1, _) = ax.transData.transform([(0.0, 0.0), (1.0, 0.0)])
    fig = _figure_of(ax)
    return abs(x1 - x0) * 72.0 / fig.dpi


# ---------------------------------------------------------------------------
# Figure


def figure_size_in(
    bounds: tuple[float, float, float, float], size_in: float, dpi: float
) -> tuple[float, float]:
    """Figure (width, height) in inches: the longer side is ``size_in``, the other
    follows the world's aspect; both sides are rounded to an even pixel count
    (video encoders need that)."""
    s = size_in / REFERENCE_SIZE_IN
    xmin, ymin, xmax, ymax = _padded(bounds)
    aspect = (ymax - ymin) / (xmax - xmin)
    side_w = (_LEFT_IN + _COLUMN_GAP_IN + _COLUMN_IN + _RIGHT_PAD_IN) * s
    side_h = (_BOTTOM_IN + _TOP_IN) * s
    map_w = size_in - side_w
    map_h = max(map_w * aspect, _MIN_MAP_HEIGHT_IN * s)
    if map_h + side_h > size_in:  # tall world: the height is the longer side
        map_h = size_in - side_h
        map_w = map_h / aspect
    w, h = map_w + side_w, map_h + side_h

    def even(v: float) -> float:
        return max(2, 2 * round(v * dpi / 2.0)) / dpi

    return even(w), even(h)


def _padded(bounds: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
    xmin, ymin, xmax, ymax = bounds
    pad = 0.03 * max(xmax - xmin, ymax - ymin, 1e-9)
    return xmin - pad, ymin - pad, xmax + pad, ymax + pad


def style_map_axes(
    ax: Axes, bounds: tuple[float, float, float, float], s: float, *, ylabel: bool = True
) -> None:
    """Limits (bounds plus a margin), equal aspect, ticks, axis labels and spines of a map."""
    xmin, ymin, xmax, ymax = _padded(bounds)
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal", adjustable="box", anchor="NW")
    ax.set_facecolor(PALETTE.outside)
    ax.xaxis.set_major_locator(MaxNLocator(steps=[1, 2, 5, 10], integer=False))
    ax.yaxis.set_major_locator(MaxNLocator(steps=[1, 2, 5, 10], integer=False))
    ax.tick_params(labelsize=7.0 * s, length=3.0 * s, width=0.6 * s, colors="#555555")
    ax.set_xlabel("x (m, east)", fontsize=7.5 * s, color="#555555", labelpad=2.0 * s)
    if ylabel:
        ax.set_ylabel("y (m, north)", fontsize=7.5 * s, color="#555555", labelpad=2.0 * s)
    for spine in ax.spines.values():
        spine.set_linewidth(0.6 * s)
        spine.set_color("#AAAAAA")


def padded_bounds(
    bounds: tuple[float, float, float, float],
) -> tuple[float, float, float, float]:
    """The map limits drawn for ``bounds`` (3 % margin on every side)."""
    return _padded(bounds)


def new_figure(
    scenario: Scenario,
    size_in: float = REFERENCE_SIZE_IN,
    dpi: float = 150.0,
    *,
    title: str | None = None,
    subtitle: str | None = None,
) -> tuple[Figure, Axes]:
    """A figure on an Agg canvas with one map axes: limits, equal aspect, title.

    ``size_in`` is the longer side of the figure in inches. The map axes is
    placed so that the world keeps its aspect; the right-hand column is left
    for :func:`draw_legend` and :func:`draw_scale_bar`. ``title`` replaces the
    scenario's name; ``subtitle`` the line above the map (default: a summary of
    the scenario; ``""``: none).
    """
    if size_in <= 0 or dpi <= 0:
        raise ValueError(f"size and dpi must be positive, got {size_in} in, {dpi} dpi")
    bounds = scenario.world.bounds
    w, h = figure_size_in(bounds, size_in, dpi)
    s = size_in / REFERENCE_SIZE_IN
    fig = Figure(figsize=(w, h), dpi=dpi, facecolor="white")
    FigureCanvasAgg(fig)
    left, bottom = _LEFT_IN * s, _BOTTOM_IN * s
    map_w = w - (_LEFT_IN + _COLUMN_GAP_IN + _COLUMN_IN + _RIGHT_PAD_IN) * s
    map_h = h - (_BOTTOM_IN + _TOP_IN) * s
    ax = fig.add_axes((left / w, bottom / h, map_w / w, map_h / h))
    style_map_axes(ax, bounds, s)
    n_obs, n_goals = len(scenario.world.obstacles), len(scenario.robot.goals)
    summary = (
        f"{n_obs} obstacle{'s' * (n_obs != 1)} · {n_goals} goal{'s' * (n_goals != 1)}"
        f" · {len(scenario.world.taboo_zones)} taboo zone"
        f"{'s' * (len(scenario.world.taboo_zones) != 1)} · grid {scenario.resolution:g} m"
    )
    if subtitle is None or subtitle:
        draw_subtitle(ax, summary if subtitle is None else subtitle)
    ax.set_title(
        scenario.name if title is None else title,
        loc="left",
        fontsize=12.0 * s,
        fontweight="bold",
        color=PALETTE.text,
        pad=17.0 * s,
    )
    return fig, ax


def draw_subtitle(ax: Axes, text: str, *, colour: Colour = "#666666") -> Text:
    """The grey line just above the map, left-aligned (below the title)."""
    s = scale_of(ax)
    return ax.text(
        0.0,
        1.0,
        text,
        transform=offset_copy(ax.transAxes, _figure_of(ax), y=4.0 * s, units="points"),
        ha="left",
        va="bottom",
        fontsize=7.5 * s,
        color=colour,
    )


# ---------------------------------------------------------------------------
# Static layers


def draw_bounds(
    ax: Axes, bounds: tuple[float, float, float, float], *, palette: Palette = PALETTE
) -> Layer:
    """The world's rectangle: floor colour inside, a thin outline."""
    xmin, ymin, xmax, ymax = bounds
    rect = Rectangle(
        (xmin, ymin),
        xmax - xmin,
        ymax - ymin,
        facecolor=palette.floor,
        edgecolor=palette.bounds,
        linewidth=0.8 * scale_of(ax),
        zorder=ZORDER["bounds"],
    )
    ax.add_patch(rect)
    return Layer("bounds", [rect])


def draw_walls(ax: Axes, walls: Iterable[Wall], *, palette: Palette = PALETTE) -> Layer:
    """Walls as one dark-grey filled collection."""
    paths = [polygon_path(w.polygon) for w in walls]
    if not paths:
        return Layer("walls")
    coll = PatchCollection(
        [PathPatch(p) for p in paths],
        facecolors=palette.wall,
        edgecolors=palette.wall_edge,
        linewidths=0.6 * scale_of(ax),
        zorder=ZORDER["walls"],
    )
    ax.add_collection(coll, autolim=False)
    return Layer("walls", [coll])


def draw_taboo_zones(ax: Axes, zones: Iterable[TabooZone], *, palette: Palette = PALETTE) -> Layer:
    """Taboo zones (notes §7): translucent red, red hatch, dashed red outline."""
    paths = [polygon_path(z.polygon) for z in zones]
    if not paths:
        return Layer("taboo")
    s = scale_of(ax)
    coll = PatchCollection(
        [PathPatch(p) for p in paths],
        facecolors=_rgba(palette.taboo, palette.taboo_alpha),
        edgecolors=_rgba(palette.taboo, 0.9),
        linewidths=1.1 * s,
        linestyles=(0, (4.0, 2.5)),
        hatch="\\\\\\",
        zorder=ZORDER["taboo"],
    )
    _apply_hatch_colour(coll, _rgba(palette.taboo, 0.45))
    ax.add_collection(coll, autolim=False)
    return Layer("taboo", [coll])


# ---------------------------------------------------------------------------
# Moving layers


def draw_obstacles(
    ax: Axes,
    obstacles: Iterable[Obstacle] | Mapping[str, Obstacle],
    colour_of: Callable[[Obstacle], Colour] | None = None,
    *,
    movable_classes: Iterable[str] | None = None,
    push_only_classes: Iterable[str] = (),
    labels: bool = True,
    class_colours: Mapping[str, str] | None = None,
    palette: Palette = PALETTE,
) -> Layer:
    """Obstacles, filled by class hue (or ``colour_of(o)``, e.g. a knowledge state).

    With ``movable_classes`` (the robot's white-list) the fill pattern shows the
    movability (see :func:`~snamo.outputs.style.obstacle_style`); without it
    every obstacle is drawn solid. Push-only classes get a small circled "P";
    ``labels`` writes each id. Patches sharing a style share one collection.
    """
    obs = list(obstacles.values() if isinstance(obstacles, Mapping) else obstacles)
    layer = Layer("obstacles")
    if not obs:
        return layer
    s = scale_of(ax)
    hues = dict(class_colours) if class_colours else palette.class_colours(o.cls for o in obs)
    white = None if movable_classes is None else frozenset(movable_classes)
    push_only = frozenset(push_only_classes)

    groups: dict[tuple[str | None, str], tuple[list[MplPath], list[PatchStyle]]] = {}
    for o in obs:
        colour = colour_of(o) if colour_of is not None else hues.get(o.cls, palette.class_hues[0])
        hue = colour if isinstance(colour, str) and colour.startswith("#") else None
        if white is None:
            base = hue or "#777777"
            style = PatchStyle(face=base, edge=darken(base, 0.55), linewidth=1.2)
        else:
            style = obstacle_style(hue or "#777777", movability_of(o, white))
        if hue is None:  # a non-hex colour from colour_of: use it as is
            style = PatchStyle(
                face=colour,
                edge=style.edge,
                linewidth=style.linewidth,
                linestyle=style.linestyle,
                hatch=style.hatch,
                hatch_colour=style.hatch_colour,
            )
        paths, styles = groups.setdefault((style.hatch, style.linestyle), ([], []))
        paths.append(polygon_path(o.polygon))
        styles.append(style)
    for paths, styles in groups.values():
        coll = _styled_collection(paths, styles, s, ZORDER["obstacles"])
        ax.add_collection(coll, autolim=False)
        layer.artists.append(coll)

    if labels or push_only:
        ppm = _points_per_metre(ax)
        for o in obs:
            c = o.polygon.centroid
            if not o.polygon.contains(c):
                c = o.polygon.representative_point()
            cx, cy = c.x, c.y
            if labels:
                xmin, _, xmax, _ = o.polygon.bounds
                fs = 6.3 * s
                text = _wrap_label(o.id, (xmax - xmin) * ppm * 0.92, fs)
                layer.artists.append(
                    ax.text(
                        cx,
                        cy,
                        text,
                        fontsize=fs,
                        ha="center",
                        va="center",
                        color=palette.text,
                        linespacing=1.15,
                        zorder=ZORDER["labels"],
                        clip_on=True,
                        bbox={
                            "boxstyle": "round,pad=0.18",
                            "facecolor": palette.label_box,
                            "edgecolor": "none",
                            "alpha": 0.78,
                        },
                    )
                )
            if o.cls in push_only:
                coords = np.asarray(o.polygon.exterior.coords)[:-1]
                v = coords[np.argmax(coords[:, 0] + coords[:, 1])]
                bx, by = cx + 0.74 * (v[0] - cx), cy + 0.74 * (v[1] - cy)
                layer.artists.append(
                    ax.text(
                        bx,
                        by,
                        "P",
                        fontsize=5.6 * s,
                        fontweight="bold",
                        ha="center",
                        va="center",
                        color=palette.text,
                        zorder=ZORDER["labels"],
                        clip_on=True,
                        bbox={
                            "boxstyle": "circle,pad=0.22",
                            "facecolor": palette.label_box,
                            "edgecolor": palette.text,
                            "linewidth": 0.7 * s,
                        },
                    )
                )
    return layer


def draw_robot(
    ax: Axes,
    pose: Pose,
    radius: float,
    geometric: SensorSpec | None = None,
    semantic: SensorSpec | None = None,
    *,
    palette: Palette = PALETTE,
) -> RobotLayer:
    """The robot disc with a heading tick, and its sensor cones as annular sectors.

    The geometric cone is filled; the semantic one is dotted with a dashed
    outline, so both stay visible where they coincide (paper §III: both are
    perfect annular sectors centred on the heading).
    """
    s = scale_of(ax)
    layer = RobotLayer("robot", radius=radius)
    for name, spec in (("geometric", geometric), ("semantic", semantic)):
        if spec is None:
            continue
        colour = palette.geometric if name == "geometric" else palette.semantic
        t1, t2 = _cone_angles(pose.yaw, spec.fov)
        width = spec.max_range - spec.min_range if spec.min_range > 0 else None
        if name == "geometric":
            kw: dict[str, Any] = {
                "facecolor": _rgba(colour, palette.sensor_alpha),
                "edgecolor": _rgba(colour, 0.95),
                "linewidth": 1.2 * s,
                "linestyle": "-",
            }
        else:
            kw = {
                "facecolor": _rgba(colour, palette.sensor_alpha * 0.45),
                "edgecolor": _rgba(darken(colour, 0.1), 0.95),
                "linewidth": 1.3 * s,
                "linestyle": (0, (3.0, 2.0)),
                "hatch": "...",
            }
        wedge = Wedge(pose.xy, spec.max_range, t1, t2, width=width, zorder=ZORDER["sensors"], **kw)
        if name == "semantic":
            _apply_hatch_colour(wedge, _rgba(colour, 0.7))
            if hasattr(wedge, "set_hatch_linewidth"):
                wedge.set_hatch_linewidth(0.8 * s)
        ax.add_patch(wedge)
        layer.cones[name] = (wedge, spec)
        layer.artists.append(wedge)
    disc = Circle(
        pose.xy,
        radius,
        facecolor=palette.robot,
        edgecolor=palette.robot_edge,
        linewidth=1.4 * s,
        zorder=ZORDER["robot"],
    )
    ax.add_patch(disc)
    xs, ys = _tick(pose, 0.0, radius)
    (heading,) = ax.plot(
        xs,
        ys,
        color=palette.heading,
        linewidth=2.0 * s,
        solid_capstyle="butt",
        zorder=ZORDER["robot"] + 0.1,
    )
    layer.disc, layer.heading = disc, heading
    layer.artists.extend([disc, heading])
    return layer


def draw_goals(
    ax: Axes,
    goals: Sequence[Pose],
    radius: float,
    reached: set[int] | frozenset[int] = frozenset(),
    *,
    palette: Palette = PALETTE,
) -> Layer:
    """Goals in order: a circle of the robot radius, a heading tick on the rim and
    the goal's 1-based number. ``reached`` holds 0-based indices, drawn filled."""
    layer = Layer("goals")
    if not goals:
        return layer
    s = scale_of(ax)
    faces = [
        _rgba(palette.goal, palette.goal_reached_alpha if i in reached else 0.0)
        for i in range(len(goals))
    ]
    circles = PatchCollection(
        [Circle(g.xy, radius) for g in goals],
        facecolors=faces,
        edgecolors=_rgba(palette.goal),
        linewidths=1.6 * s,
        linestyles=(0, (5.0, 2.0)),
        zorder=ZORDER["goals"],
    )
    ax.add_collection(circles, autolim=False)
    ticks = LineCollection(
        [np.column_stack(_tick(g, 0.55 * radius, 1.25 * radius)) for g in goals],
        colors=_rgba(palette.goal),
        linewidths=2.0 * s,
        capstyle="butt",
        zorder=ZORDER["goals"],
    )
    ax.add_collection(ticks, autolim=False)
    layer.artists.extend([circles, ticks])
    for i, g in enumerate(goals):
        layer.artists.append(
            ax.text(
                g.x,
                g.y,
                str(i + 1),
                fontsize=9.0 * s,
                fontweight="bold",
                ha="center",
                va="center",
                color=darken(palette.goal, 0.35),
                zorder=ZORDER["goals"] + 0.1,
                clip_on=True,
            )
        )
    return layer


# ---------------------------------------------------------------------------
# Furniture: scale bar and legend


def nice_length(span: float) -> float:
    """A 1-2-5 length near a fifth of ``span`` (metres), for a scale bar."""
    target = max(span, 1e-9) / 5.0
    exp = math.floor(math.log10(target))
    for m in (5.0, 2.0, 1.0):
        if m * 10.0**exp <= target:
            return m * 10.0**exp
    return 10.0**exp


def draw_scale_bar(
    ax: Axes,
    length: float | None = None,
    *,
    anchor: tuple[float, float] | None = None,
    palette: Palette = PALETTE,
) -> Layer:
    """A metre scale bar, by default at the foot of the right-hand column.

    ``anchor`` is its lower-left corner in axes coordinates. The bar is drawn
    in data units, so it stays true if the limits change.
    """
    s = scale_of(ax)
    x0, x1 = ax.get_xlim()
    length = length if length is not None else nice_length(abs(x1 - x0))
    bar_h_m = 0.045 / max(_points_per_metre(ax) / 72.0, 1e-9) * s  # about 0.045 inches
    box = AuxTransformBox(ax.transData)
    half = length / 2.0
    for k in range(2):  # two alternating halves, like a map scale
        box.add_artist(
            Rectangle(
                (k * half, 0.0),
                half,
                bar_h_m,
                facecolor=palette.text if k == 0 else "white",
                edgecolor=palette.text,
                linewidth=0.7 * s,
            )
        )
    text = f"{length:g} m"
    label = TextArea(text, textprops={"fontsize": 7.5 * s, "color": palette.text})
    packed = VPacker(children=[label, box], align="left", pad=0, sep=2.0 * s)
    fig = _figure_of(ax)
    if anchor is None:
        gap = _COLUMN_GAP_IN * s / (ax.get_position().width * fig.get_size_inches()[0])
        anchor = (1.0 + gap, 0.0)
    bar = AnchoredOffsetbox(
        loc="lower left",
        child=packed,
        pad=0.0,
        borderpad=0.0,
        frameon=False,
        bbox_to_anchor=anchor,
        bbox_transform=ax.transAxes,
    )
    bar.set_clip_on(False)
    bar.set_zorder(ZORDER["robot"] + 1)
    ax.add_artist(bar)
    return Layer("scale_bar", [bar])


LegendEntry = tuple[Any, str]  # (handle, label)


def _patch_handle(style: PatchStyle, s: float) -> Patch:
    p = Patch(
        facecolor=_rgba(style.face, style.alpha),
        edgecolor=style.edge,
        linewidth=style.linewidth * s,
        linestyle=style.linestyle,
        hatch=style.hatch,
    )
    _apply_hatch_colour(p, style.hatch_colour)
    return p


def _badge_handles(palette: Palette, s: float) -> tuple[Line2D, Line2D]:
    """A white disc with a bold "P", like the push-only tag on the map."""
    disc = Line2D(
        [],
        [],
        linestyle="",
        marker="o",
        markersize=7.0 * s,
        markerfacecolor=palette.label_box,
        markeredgecolor=palette.text,
        markeredgewidth=0.7 * s,
    )
    letter = Line2D(
        [], [], linestyle="", marker="$\\mathbf{P}$", markersize=4.2 * s, color=palette.text
    )
    return disc, letter


def robot_handle(palette: Palette, s: float) -> Line2D:
    """Legend handle of the robot's disc."""
    return Line2D(
        [],
        [],
        linestyle="",
        marker="o",
        markersize=9.0 * s,
        markerfacecolor=palette.robot,
        markeredgecolor=palette.robot_edge,
        markeredgewidth=1.3 * s,
    )


def goal_handle(palette: Palette, s: float) -> Line2D:
    """Legend handle of a goal's circle."""
    return Line2D(
        [],
        [],
        linestyle="",
        marker="o",
        markersize=9.0 * s,
        markerfacecolor="none",
        markeredgecolor=palette.goal,
        markeredgewidth=1.4 * s,
    )


def sensor_handle(palette: Palette, s: float, semantic: bool) -> Patch:
    """Legend handle of the geometric (False) or semantic (True) sensor cone."""
    if not semantic:
        return Patch(
            facecolor=_rgba(palette.geometric, palette.sensor_alpha),
            edgecolor=palette.geometric,
            linewidth=1.2 * s,
        )
    h = Patch(
        facecolor=_rgba(palette.semantic, palette.sensor_alpha * 0.45),
        edgecolor=darken(palette.semantic, 0.1),
        linewidth=1.3 * s,
        linestyle=(0, (3.0, 2.0)),
        hatch="...",
    )
    _apply_hatch_colour(h, _rgba(palette.semantic, 0.7))
    return h


def scenario_legend_entries(
    scenario: Scenario, *, palette: Palette = PALETTE, scale: float = 1.0
) -> list[LegendEntry]:
    """Legend entries for :func:`draw_scenario`: walls, taboo zones, each
    (class, movability, push-only) present, the robot, its sensors, goals."""
    s = scale
    world, robot = scenario.world, scenario.robot
    out: list[LegendEntry] = [
        (_patch_handle(PatchStyle(palette.wall, palette.wall_edge, 0.6), s), "wall")
    ]
    if world.taboo_zones:
        taboo = Patch(
            facecolor=_rgba(palette.taboo, palette.taboo_alpha),
            edgecolor=_rgba(palette.taboo, 0.9),
            linewidth=1.1 * s,
            linestyle=(0, (4.0, 2.5)),
            hatch="\\\\\\",
        )
        _apply_hatch_colour(taboo, _rgba(palette.taboo, 0.45))
        out.append((taboo, "taboo zone (no obstacle may end here)"))
    hues = palette.class_colours(o.cls for o in world.obstacles.values())
    kinds: dict[tuple[str, Movability, bool], None] = {}
    for o in world.obstacles.values():
        m = movability_of(o, robot.movable_classes)
        kinds[(o.cls, m, o.cls in robot.push_only_classes)] = None
    words = {
        Movability.MOVABLE: "movable, white-listed",
        Movability.NOT_WHITELISTED: "not white-listed",
        Movability.FIXED: "fixed (movable: false)",
    }
    order = list(Movability)
    for cls, m, push in sorted(kinds, key=lambda k: (k[0], order.index(k[1]), k[2])):
        patch = _patch_handle(obstacle_style(hues[cls], m), s)
        label = f"{cls}: {words[m]}" + (", push-only (P)" if push else "")
        out.append(((patch, *_badge_handles(palette, s)) if push else patch, label))
    disc = robot_handle(palette, s)
    tick = Line2D(
        [],
        [],
        linestyle="",
        marker=MplPath([(0.0, 0.0), (1.0, 0.0)]),  # centre to rim, like the map's tick
        markersize=9.0 * s,
        markeredgewidth=1.8 * s,
        color=palette.heading,
    )
    out.append(((disc, tick), f"robot (r = {robot.radius:g} m), heading"))
    for name, spec in (("geometric", robot.geometric), ("semantic", robot.semantic)):
        h = sensor_handle(palette, s, semantic=name == "semantic")
        rng = f"{spec.min_range:g}–{spec.max_range:g} m, {math.degrees(spec.fov):.0f}°"
        out.append((h, f"{name} sensor ({rng})"))
    if robot.goals:
        out.append((goal_handle(palette, s), "goal, numbered in order"))
    return out


def knowledge_legend_entries(
    *, palette: Palette = PALETTE, scale: float = 1.0
) -> list[LegendEntry]:
    """Legend entries of the robot's knowledge states (for animations)."""
    k = palette.knowledge
    return [
        (_patch_handle(PatchStyle(c, darken(c, 0.55), 1.2), scale), name)
        for name, c in k.as_dict().items()
    ]


def plan_legend_entries(*, palette: Palette = PALETTE, scale: float = 1.0) -> list[LegendEntry]:
    """Legend entries of the plan components c0..c3 (for animations)."""
    names = {
        "observation": "c0 observation",
        "transit": "c1 transit",
        "push": "c2 push",
        "transit_after": "c3 transit after",
    }
    return [
        (
            Line2D([], [], color=st.colour, linestyle=st.linestyle, linewidth=st.linewidth * scale),
            names[n],
        )
        for n, st in palette.plan.as_dict().items()
    ]


def draw_legend(
    ax: Axes,
    entries: Sequence[LegendEntry],
    *,
    title: str | None = None,
    anchor: tuple[float, float] | None = None,
    palette: Palette = PALETTE,
) -> Legend:
    """A legend in the right-hand column (top-left corner at ``anchor``, axes coords).

    Tuple handles are drawn on top of each other (e.g. a swatch and its "P").
    """
    s = scale_of(ax)
    fig = _figure_of(ax)
    if anchor is None:
        gap = _COLUMN_GAP_IN * s / (ax.get_position().width * fig.get_size_inches()[0])
        anchor = (1.0 + gap, 1.0)
    leg = ax.legend(
        [h for h, _ in entries],
        [lbl for _, lbl in entries],
        loc="upper left",
        bbox_to_anchor=anchor,
        borderaxespad=0.0,
        borderpad=0.0,
        frameon=False,
        fontsize=7.3 * s,
        title=title,
        title_fontsize=8.0 * s,
        alignment="left",
        handlelength=2.0,
        handleheight=1.3,
        handletextpad=0.6,
        labelspacing=0.75,
        labelcolor=palette.text,
        handler_map={tuple: HandlerTuple(ndivide=1, pad=0.0)},
    )
    leg.set_zorder(ZORDER["robot"] + 1)
    return leg


# ---------------------------------------------------------------------------
# Whole pictures


def draw_scenario(
    ax: Axes, scenario: Scenario, *, labels: bool = True, palette: Palette = PALETTE
) -> dict[str, Layer | Legend]:
    """Every layer of a scenario's initial state, plus the legend and scale bar."""
    world, robot = scenario.world, scenario.robot
    layers: dict[str, Layer | Legend] = {
        "bounds": draw_bounds(ax, world.bounds, palette=palette),
        "taboo": draw_taboo_zones(ax, world.taboo_zones, palette=palette),
        "walls": draw_walls(ax, world.walls, palette=palette),
        "obstacles": draw_obstacles(
            ax,
            world.obstacles,
            movable_classes=robot.movable_classes,
            push_only_classes=robot.push_only_classes,
            labels=labels,
            palette=palette,
        ),
        "goals": draw_goals(ax, robot.goals, robot.radius, palette=palette),
        "robot": draw_robot(
            ax, robot.start, robot.radius, robot.geometric, robot.semantic, palette=palette
        ),
        "scale_bar": draw_scale_bar(ax, palette=palette),
    }
    layers["legend"] = draw_legend(
        ax, scenario_legend_entries(scenario, palette=palette, scale=scale_of(ax)), palette=palette
    )
    return layers


def render_scenario(
    scenario: Scenario,
    path: str | Path,
    dpi: float = 150.0,
    size: float = REFERENCE_SIZE_IN,
    *,
    palette: Palette = PALETTE,
) -> Path:
    """Write a PNG picture of ``scenario`` (longer side ``size`` inches) and return its path."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig, ax = new_figure(scenario, size, dpi)
    draw_scenario(ax, scenario, palette=palette)
    fig.savefig(out, format="png", dpi=dpi, metadata={"Software": None})
    return out


def figure_to_rgb(fig: Figure) -> np.ndarray:
    """Draw ``fig`` on its Agg canvas and return the pixels, ``(h, w, 3)`` uint8."""
    canvas = fig.canvas
    if not isinstance(canvas, FigureCanvasAgg):
        canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


class BackgroundCache:
    """Draw a figure's static artists once, then compose frames with moving ones.

    Usage: draw the static layers, :meth:`Layer.set_animated` the moving
    layers, ``cache = BackgroundCache(fig)``; per frame update the moving
    artists and call ``cache.frame(artists)``. Moving artists must lie above
    every static one (see :data:`~snamo.outputs.style.ZORDER`); they are drawn
    in z-order.
    """

    def __init__(self, fig: Figure) -> None:
        canvas = fig.canvas
        if not isinstance(canvas, FigureCanvasAgg):
            canvas = FigureCanvasAgg(fig)
        self.fig = fig
        self.canvas: FigureCanvasAgg = canvas
        canvas.draw()  # animated artists are skipped
        self.background = canvas.copy_from_bbox(fig.bbox)

    def frame(self, artists: Iterable[Artist]) -> np.ndarray:
        """The cached background with ``artists`` drawn over it, ``(h, w, 3)`` uint8."""
        self.canvas.restore_region(self.background)
        for a in sorted(artists, key=lambda a: a.get_zorder()):
            self.fig.draw_artist(a)
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()
