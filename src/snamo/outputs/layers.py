"""Map layers: one ``draw_*`` function per layer, each returning a :class:`Layer`.

Each function adds one layer to an :class:`~matplotlib.axes.Axes` and returns
the artists it added, so an animation can draw the static background once
(:data:`~snamo.outputs.style.STATIC_LAYERS`) and redraw only the moving layers
per frame (:meth:`RobotLayer.update` moves the robot without new artists).

Frame: metres, x east, y north, equal aspect (no flipping).
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection, PatchCollection
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, PathPatch, Rectangle, Wedge
from matplotlib.path import Path as MplPath
from matplotlib.text import Text
from shapely.geometry.polygon import orient

from snamo.geometry import Pose
from snamo.outputs.figure import Colour, _points_per_metre, _rgba, scale_of
from snamo.outputs.style import (
    PALETTE,
    ZORDER,
    Palette,
    PatchStyle,
    darken,
    movability_of,
    obstacle_style,
)
from snamo.scenario.model import SensorSpec
from snamo.world.world import Obstacle, TabooZone, Wall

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


def draw_robot_label(
    ax: Axes, pose: Pose, radius: float, text: str, *, palette: Palette = PALETTE
) -> Text:
    """A robot's id at the upper left of its disc (clear of a reached goal's tick, at
    the upper right), boxed in its colours (``palette.robot`` fill,
    ``palette.goal`` outline: see :meth:`~snamo.outputs.style.Palette.for_robot`);
    :func:`place_robot_label` moves it."""
    s = scale_of(ax)
    label = ax.text(
        0.0,
        0.0,
        text,
        fontsize=6.5 * s,
        fontweight="bold",
        ha="right",
        va="bottom",
        color=palette.text,
        zorder=ZORDER["robot"] + 0.2,
        clip_on=True,
        bbox={
            "boxstyle": "round,pad=0.2",
            "facecolor": palette.robot,
            "edgecolor": palette.goal,
            "linewidth": 0.8 * s,
        },
    )
    place_robot_label(label, pose, radius)
    return label


def place_robot_label(label: Text, pose: Pose, radius: float) -> None:
    """Move a :func:`draw_robot_label` label over the disc at ``pose``."""
    label.set_position((pose.x - 0.72 * radius, pose.y + 0.72 * radius))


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
