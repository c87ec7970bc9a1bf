"""Map furniture: the scale bar, legend handles and entries, and the legend itself."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from matplotlib.axes import Axes
from matplotlib.legend import Legend
from matplotlib.legend_handler import HandlerTuple
from matplotlib.lines import Line2D
from matplotlib.offsetbox import AnchoredOffsetbox, AuxTransformBox, TextArea, VPacker
from matplotlib.patches import Patch, Rectangle
from matplotlib.path import Path as MplPath

from snamo.outputs.figure import _COLUMN_GAP_IN, _figure_of, _points_per_metre, _rgba, scale_of
from snamo.outputs.layers import Layer, _apply_hatch_colour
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
from snamo.scenario.model import Scenario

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
    (class, movability, push-only) present, the robot (each robot, in its colours),
    its sensors, goals."""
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
    if not scenario.multi_robot:
        out.append(((disc, tick), f"robot (r = {robot.radius:g} m), heading"))
    else:
        for i, r in enumerate(scenario.robots):
            pal = palette.for_robot(i)
            line = Line2D([], [], color=pal.goal, linewidth=2.0 * s)
            out.append(((line, robot_handle(pal, s), tick), f"{r.id} (r = {r.radius:g} m)"))
    for name in ("geometric", "semantic"):
        h = sensor_handle(palette, s, semantic=name == "semantic")
        specs = {getattr(r, name) for r in scenario.robots}
        if len(specs) == 1:
            (spec,) = specs
            rng = f"{spec.min_range:g}–{spec.max_range:g} m, {math.degrees(spec.fov):.0f}°"
            out.append((h, f"{name} sensor ({rng})"))
        else:
            out.append((h, f"{name} sensor"))
    if any(r.goals for r in scenario.robots):
        if scenario.multi_robot:
            goal = goal_handle(palette.for_robot(0), s)
            out.append((goal, "goal, numbered in order, in its robot's colour"))
        else:
            out.append((goal_handle(palette, s), "goal, numbered in order"))
    if scenario.humans:
        from snamo.outputs.people_draw import people_legend_entries

        out += people_legend_entries(palette, s, route=True)  # type: ignore[arg-type]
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
