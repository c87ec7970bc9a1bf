"""Whole run pictures: the figure of a run view with its legend, frames, final PNG.

The static background (bounds, taboo zones, walls, axes, legend) is drawn
once; each frame redraws only the moving artists over it
(:class:`~snamo.outputs.figure.BackgroundCache`).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.axes import Axes
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from snamo.outputs.render import (
    BackgroundCache,
    LegendEntry,
    draw_legend,
    draw_map_layers,
    draw_scale_bar,
    goal_handle,
    new_figure,
    plan_legend_entries,
    robot_handle,
    scale_of,
    sensor_handle,
)
from snamo.outputs.replay import KnowledgePolicy, Replay
from snamo.outputs.run_view import _STATE_LABELS, RunView, _unit_rgb, state_colour
from snamo.outputs.style import PALETTE, Palette, darken

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from snamo.scenario.model import Scenario
    from snamo.sim.simulator import RunResult

# ---------------------------------------------------------------------------
# Legend


def run_legend_entries(
    scenario: Scenario,
    policy: KnowledgePolicy,
    *,
    plan: bool = True,
    palette: Palette = PALETTE,
    scale: float = 1.0,
) -> list[LegendEntry]:
    """Legend of a run picture: the knowledge states the policy can give, unseen
    outlines, taboo zones, plan components, push target, path, robot, goals."""
    s = scale
    out: list[LegendEntry] = []
    for state in policy.states:
        c = state_colour(state, palette)
        swatch = Patch(facecolor=c, edgecolor=darken(c, 0.55), linewidth=1.2 * s)
        out.append((swatch, _STATE_LABELS[state]))
    out.append(
        (
            Patch(
                facecolor="none",
                edgecolor=palette.unseen,
                linewidth=1.1 * s,
                linestyle=(0, (3.0, 2.0)),
            ),
            "true outline, not (fully) seen",
        )
    )
    if scenario.world.taboo_zones:
        taboo = Patch(
            facecolor=(*_unit_rgb(palette.taboo), palette.taboo_alpha),
            edgecolor=(*_unit_rgb(palette.taboo), 0.9),
            linewidth=1.1 * s,
            linestyle=(0, (4.0, 2.5)),
            hatch="\\\\\\",
        )
        out.append((taboo, "taboo zone"))
    if plan:
        out += plan_legend_entries(palette=palette, scale=s)
        target = Patch(
            facecolor="none",
            edgecolor=darken(palette.plan.push.colour, 0.15),
            linewidth=1.7 * s,
            linestyle=(0, (4.0, 2.0)),
        )
        out.append((target, "push target of the obstacle"))
    out.append((Line2D([], [], color=palette.trail, linewidth=1.3 * s), "robot's path so far"))
    out.append((robot_handle(palette, s), "robot"))
    out.append((sensor_handle(palette, s, semantic=False), "geometric sensor"))
    out.append((sensor_handle(palette, s, semantic=True), "semantic sensor"))
    goal = goal_handle(palette, s)
    tick = Line2D([], [], color=palette.goal_tick, linewidth=2.4 * s)
    out.append((goal, "goal, numbered"))
    out.append((tick, "goal reached"))
    return out


# ---------------------------------------------------------------------------
# Whole pictures


@dataclass(frozen=True)
class FrameSize:
    """Picture size: longer side (inches) and resolution (dots per inch)."""

    size_in: float = 8.0
    dpi: float = 80.0


def run_figure(
    scenario: Scenario,
    result: RunResult,
    *,
    size: FrameSize = FrameSize(),
    animated: bool = False,
    labels: bool = False,
    plan: bool = True,
    trail: bool = True,
    palette: Palette = PALETTE,
    layers: Sequence[str] = (),
) -> tuple[Figure, RunView]:
    """A figure with one run view, its legend and scale bar (not yet shown at a step).

    ``plan`` / ``trail``: draw the plan being executed / the path driven so far;
    ``layers``: static map layers under the world (``"social"``, see
    :func:`~snamo.outputs.render.draw_map_layers`).
    """
    fig, ax = new_figure(
        scenario,
        size.size_in,
        size.dpi,
        title=f"{scenario.name} · {result.trace.planner}",
        subtitle="",
    )
    view = RunView(
        ax,
        scenario,
        result,
        animated=animated,
        labels=labels,
        plan=plan,
        trail=trail,
        palette=palette,
    )
    draw_map_layers(ax, scenario, layers)
    draw_scale_bar(ax, palette=palette)
    s = scale_of(ax)
    entries = run_legend_entries(scenario, view.policy, plan=plan, palette=palette, scale=s)
    draw_legend(ax, entries)
    return fig, view


class Animator:
    """Frames of a run: the background drawn once, the moving artists per frame."""

    def __init__(
        self,
        scenario: Scenario,
        result: RunResult,
        *,
        size: FrameSize = FrameSize(),
        labels: bool = False,
        plan: bool = True,
        trail: bool = True,
        palette: Palette = PALETTE,
        layers: Sequence[str] = (),
    ) -> None:
        self.fig, self.view = run_figure(
            scenario,
            result,
            size=size,
            animated=True,
            labels=labels,
            plan=plan,
            trail=trail,
            palette=palette,
            layers=layers,
        )
        self.cache = BackgroundCache(self.fig)
        self.n_steps = len(result.trace.steps)

    @property
    def ax(self) -> Axes:
        return self.view.ax

    def frame(self, k: int) -> np.ndarray:
        """Trace step ``k`` as pixels, ``(h, w, 3)`` uint8."""
        self.view.show(k)
        return self.cache.frame(self.view.artists)

    def frames(self, indices: Iterable[int]) -> Iterator[np.ndarray]:
        for k in indices:
            yield self.frame(k)

    def pixel_of(self, x: float, y: float) -> tuple[int, int]:
        """Image ``(row, col)`` of a world point (row 0 at the top)."""
        cx, cy = self.ax.transData.transform((x, y))
        return int(self.fig.bbox.height - cy), int(cx)


def render_final_png(
    scenario: Scenario,
    result: RunResult,
    path: str | Path,
    *,
    size: FrameSize = FrameSize(8.0, 150.0),
    labels: bool = True,
    step: int | None = None,
    palette: Palette = PALETTE,
    layers: Sequence[str] = (),
) -> Path:
    """The run's final state (or trace step ``step``) as a PNG.

    The plan and its legend entries are drawn only if a plan is being executed at
    that step (:meth:`Replay.executing`): never in the final state.
    """
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    k = len(result.trace.steps) - 1 if step is None else step
    plan = Replay(scenario, result).executing(k) is not None
    fig, view = run_figure(
        scenario, result, size=size, labels=labels, plan=plan, palette=palette, layers=layers
    )
    view.show(k)
    fig.savefig(out, format="png", dpi=size.dpi, metadata={"Software": None})
    return out
