"""The final states of several planners on one scenario, side by side (paper, Fig. 3).

One panel per planner, in the order given: the world as the robot left it
(obstacles by their state in its knowledge, the true outline dashed where not
seen, taboo zones, the robot and the path it drove, goals ticked once reached),
titled with the planner and its key metrics (the report's totals): goals reached,
taboo intrusions, path length (transit + push) and push length. One legend for all panels.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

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
    area_h = max(map_h, _MIN_MAP_H * s)
    w = _LEFT * s + n * map_w + (n - 1) * _GAP * s + (_COLUMN_GAP + _COLUMN + _RIGHT_PAD) * s
    h = (_BOTTOM + _TOP + _HEAD) * s + area_h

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
            pad=17.0 * s,
        )
        draw_subtitle(ax, metrics_line(result), colour=palette.text)
    assert ax is not None
    draw_scale_bar(ax, palette=palette)
    if policies:
        policy = max(policies, key=lambda p: len(p.states))
        entries = run_legend_entries(scenario, policy, plan=False, palette=palette, scale=s)
    else:
        entries = multi_run_legend_entries(
            scenario, tuple(dict.fromkeys(states)), None, plan=False, palette=palette, scale=s
        )
    draw_legend(ax, entries)
    return fig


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
