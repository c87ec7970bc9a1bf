"""Map figures: size and scale, the map axes, the subtitle, pixels and blitting.

Object-oriented matplotlib only: a :class:`~matplotlib.figure.Figure` on an Agg
canvas, no ``pyplot`` state. Fonts and line widths scale with the figure
(:func:`scale_of`); :class:`BackgroundCache` draws the static artists once so
that an animation redraws only the moving ones.
"""

from __future__ import annotations

import weakref
from collections.abc import Iterable
from typing import Any

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.text import Text
from matplotlib.ticker import MaxNLocator
from matplotlib.transforms import offset_copy

from snamo.outputs.style import PALETTE
from snamo.scenario.model import Scenario

#: Figure size (longer side, inches) at which fonts and line widths are nominal.
REFERENCE_SIZE_IN = 8.0

# Layout at scale 1, inches: margins around the map and the right-hand column
# that holds the legend and the scale bar.
_LEFT_IN, _BOTTOM_IN, _TOP_IN = 0.62, 0.55, 0.66
_COLUMN_GAP_IN, _COLUMN_IN, _RIGHT_PAD_IN = 0.22, 2.55, 0.1
_MIN_MAP_HEIGHT_IN = 3.6  # the legend column needs about this much

Colour = Any  # anything matplotlib.colors.to_rgba accepts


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
    n_obs = len(scenario.world.obstacles)
    n_goals = sum(len(r.goals) for r in scenario.robots)
    robots = f"{len(scenario.robots)} robots · " if scenario.multi_robot else ""
    summary = (
        f"{robots}{n_obs} obstacle{'s' * (n_obs != 1)} · {n_goals} goal{'s' * (n_goals != 1)}"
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
