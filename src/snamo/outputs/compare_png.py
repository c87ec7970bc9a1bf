"""The final states of several planners on one scenario, side by side (paper, Fig. 3).

One panel per planner, in the order given: the world as the robot left it
(obstacles by their state in its knowledge, the true outline dashed where not
seen, taboo zones, the robot and the path it drove, goals ticked once reached),
titled with the planner and its key metrics (the report's totals): goals reached,
taboo intrusions, path length (transit + push) and push length, and in a scenario with
people a second line of the people metrics (personal-space entries, seconds in someone's
personal space, the least distance to a person). People are drawn as the run's pictures
draw them (:mod:`snamo.outputs.people_draw`: each person where the run left them, their
track and their personal space, darker where the robot ended in it). One legend for all
panels (with the people's rows).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.legend import Legend

from snamo.outputs.animate import RunView, multi_run_legend_entries, run_legend_entries
from snamo.outputs.render import (
    draw_legend,
    draw_scale_bar,
    draw_subtitle,
    padded_bounds,
    set_figure_scale,
    style_map_axes,
)
from snamo.outputs.replay import KnowledgePolicy, MultiResult
from snamo.outputs.run_view import make_view
from snamo.outputs.style import PALETTE, Palette

if TYPE_CHECKING:
    from snamo.scenario.model import Scenario
    from snamo.sim.simulator import RunResult
    from snamo.world.knowledge import Movability

# Layout at scale 1, inches.
_LEFT, _GAP, _BOTTOM, _TOP, _HEAD = 0.62, 0.45, 0.55, 0.62, 0.42
_COLUMN_GAP, _COLUMN, _RIGHT_PAD = 0.22, 2.55, 0.1
_MIN_MAP_H = 4.2  # the legend column needs about this much
_PEOPLE_ROWS_H = 0.6  # ... and this much more for the people's rows
_LINE_H = 0.15  # a second subtitle line (inches at scale 1)
_BAR_H = 0.38  # the scale bar with its label, and a gap above it


def metrics_line(result: RunResult | MultiResult) -> str:
    """``reached 2/2 · taboo intrusions 0 · path 12.33 m · push 2.00 m``.

    Every number is the report's ``totals`` (docs/report.md): taboo intrusions are
    the obstacles moved by the robot that end the run in a taboo zone, the number
    the ``snamo compare`` table and ``compare.json`` show (over all robots for a
    multi-robot run).
    """
    t = result.report.totals()
    path = t["transit_length"] + t["push_length"]
    return (
        f"reached {t['reached']}/{t['goals']} · taboo intrusions {t['taboo_intrusions']}"
        f" · path {path:.2f} m · push {t['push_length']:.2f} m"
    )


def people_line(result: RunResult | MultiResult) -> str | None:
    """``personal-space entries 2 · 14.7 s in personal space · closest 0.02 m`` (the
    report's totals, :data:`snamo.sim.report.HUMAN_KEYS`), or None for a run without
    people (no least distance)."""
    t = result.report.totals()
    d = t.get("min_human_distance")
    if d is None:
        return None
    return (
        f"personal-space entries {t['personal_space_intrusions']}"
        f" · {t['personal_space_time_s']:.1f} s in personal space · closest {d:.2f} m"
    )


def compare_figure(
    scenario: Scenario,
    results: Mapping[str, RunResult | MultiResult],
    *,
    panel_in: float = 5.0,
    dpi: float = 150.0,
    labels: bool = True,
    palette: Palette = PALETTE,
) -> Figure:
    """A figure with one final-state panel per planner (``panel_in``: a map's longer side);
    multi-robot results show every robot in its colours."""
    if not results:
        raise ValueError("nothing to compare: no results")
    if panel_in <= 0 or dpi <= 0:
        raise ValueError(f"panel size and dpi must be positive, got {panel_in} in, {dpi} dpi")
    s = panel_in / 5.0
    xmin, ymin, xmax, ymax = padded_bounds(scenario.world.bounds)
    aspect = (ymax - ymin) / (xmax - xmin)
    map_w, map_h = (panel_in, panel_in * aspect) if aspect <= 1 else (panel_in / aspect, panel_in)
    n = len(results)
    people = bool(scenario.humans)
    lines = {name: people_line(r) for name, r in results.items()}
    second = any(v is not None for v in lines.values())
    area_h = max(map_h, (_MIN_MAP_H + (_PEOPLE_ROWS_H if people else 0.0)) * s)
    w = _LEFT * s + n * map_w + (n - 1) * _GAP * s + (_COLUMN_GAP + _COLUMN + _RIGHT_PAD) * s
    h = (_BOTTOM + _TOP + _HEAD + (_LINE_H if second else 0.0)) * s + area_h

    def even(v: float) -> float:
        return max(2, 2 * round(v * dpi / 2.0)) / dpi

    w, h = even(w), even(h)
    fig = Figure(figsize=(w, h), dpi=dpi, facecolor="white")
    FigureCanvasAgg(fig)
    set_figure_scale(fig, s)
    fig.text(
        _LEFT * s / w,
        1.0 - 0.2 * s / h,
        f"{scenario.name}: final states",
        ha="left",
        va="top",
        fontsize=12.0 * s,
        fontweight="bold",
        color=palette.text,
    )
    policies: list[KnowledgePolicy] = []
    states: list[Movability] = []
    ax = None
    for i, (name, result) in enumerate(results.items()):
        x0 = _LEFT * s + i * (map_w + _GAP * s)
        ax = fig.add_axes((x0 / w, _BOTTOM * s / h, map_w / w, area_h / h))
        style_map_axes(ax, scenario.world.bounds, s, ylabel=i == 0)
        view = make_view(
            ax, scenario, result, caption=False, labels=labels, plan=False, palette=palette
        )
        view.show(len(view) - 1)
        if isinstance(view, RunView):
            policies.append(view.policy)
        else:
            states += view.replay.states
        ax.set_title(
            name,
            loc="left",
            fontsize=11.0 * s,
            fontweight="bold",
            color=palette.text,
            pad=(17.0 + (10.5 if second else 0.0)) * s,
        )
        sub = metrics_line(result)
        if second:
            sub += "\n" + (lines[name] or "no people seen")
        draw_subtitle(ax, sub, colour=palette.text)
    assert ax is not None
    if policies:
        policy = max(policies, key=lambda p: len(p.states))
        entries = run_legend_entries(scenario, policy, plan=False, palette=palette, scale=s)
    else:
        entries = multi_run_legend_entries(
            scenario, tuple(dict.fromkeys(states)), None, plan=False, palette=palette, scale=s
        )
    leg = draw_legend(ax, entries)
    draw_scale_bar(ax, anchor=_below(fig, ax, leg, s), palette=palette)
    return fig


def _below(fig: Figure, ax: Axes, leg: Legend, s: float) -> tuple[float, float]:
    """Where the scale bar goes (axes coordinates of its lower-left corner): at the
    foot of the right-hand column, or below the legend when the legend reaches further
    down (a wide map, a long legend: people's rows)."""
    ax.apply_aspect()
    box = leg.get_window_extent(fig.canvas.get_renderer())
    pos = ax.get_position()
    w_in, h_in = fig.get_size_inches()
    x = 1.0 + _COLUMN_GAP * s / (pos.width * w_in)
    bottom = float(ax.transAxes.inverted().transform((box.x0, box.y0))[1])
    bar = _BAR_H * s / (pos.height * h_in)  # the bar and its label, in axes height
    return (x, min(0.0, bottom - bar))


def render_compare_png(
    scenario: Scenario,
    results: Mapping[str, RunResult | MultiResult],
    path: str | Path,
    *,
    panel_in: float = 5.0,
    dpi: float = 150.0,
    labels: bool = True,
    palette: Palette = PALETTE,
) -> Path:
    """Write :func:`compare_figure` as a PNG and return its path."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig = compare_figure(
        scenario, results, panel_in=panel_in, dpi=dpi, labels=labels, palette=palette
    )
    fig.savefig(out, format="png", dpi=dpi, metadata={"Software": None})
    return out
