"""Whole run pictures: the figure of a run view with its legend, frames, final PNG.

The static background (bounds, taboo zones, walls, axes, legend) is drawn
once; each frame redraws only the moving artists over it
(:class:`~snamo.outputs.figure.BackgroundCache`). Every entry point takes a
one-robot ``RunResult`` or a multi-robot result (frames are then ticks).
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
from snamo.outputs.replay import KnowledgePolicy, MultiReplay, MultiResult, Replay, is_multi
from snamo.outputs.run_view import (
    _STATE_LABELS,
    MultiRunView,
    RunView,
    _unit_rgb,
    make_view,
    state_colour,
)
from snamo.outputs.style import PALETTE, Palette, darken

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from snamo.scenario.model import Scenario
    from snamo.sim.simulator import RunResult
    from snamo.world.knowledge import Movability

# ---------------------------------------------------------------------------
# Legend


def _world_entries(
    scenario: Scenario, states: Sequence[Movability], palette: Palette, s: float
) -> list[LegendEntry]:
    out: list[LegendEntry] = []
    for state in states:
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
    return out


def _plan_entries(palette: Palette, s: float) -> list[LegendEntry]:
    out = plan_legend_entries(palette=palette, scale=s)
    target = Patch(
        facecolor="none",
        edgecolor=darken(palette.plan.push.colour, 0.15),
        linewidth=1.7 * s,
        linestyle=(0, (4.0, 2.0)),
    )
    out.append((target, "push target of the obstacle"))
    return out


def _sensor_goal_entries(
    palette: Palette, s: float, goal_label: str = "goal, numbered"
) -> list[LegendEntry]:
    goal = goal_handle(palette, s)
    tick = Line2D([], [], color=palette.goal_tick, linewidth=2.4 * s)
    return [
        (sensor_handle(palette, s, semantic=False), "geometric sensor"),
        (sensor_handle(palette, s, semantic=True), "semantic sensor"),
        (goal, goal_label),
        (tick, "goal reached"),
    ]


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
    out = _world_entries(scenario, policy.states, palette, s)
    if plan:
        out += _plan_entries(palette, s)
    out.append((Line2D([], [], color=palette.trail, linewidth=1.3 * s), "robot's path so far"))
    out.append((robot_handle(palette, s), "robot"))
    out += _people_entries(scenario, palette, s)
    return out + _sensor_goal_entries(palette, s)


def _people_entries(scenario: Scenario, palette: Palette, s: float) -> list[LegendEntry]:
    if not scenario.humans:
        return []
    from snamo.outputs.people_draw import people_legend_entries

    return people_legend_entries(palette, s)  # type: ignore[return-value]


def multi_run_legend_entries(
    scenario: Scenario,
    states: Sequence[Movability],
    planners: Sequence[str] | None,
    *,
    plan: bool = True,
    palette: Palette = PALETTE,
    scale: float = 1.0,
) -> list[LegendEntry]:
    """Legend of a multi-robot picture: as :func:`run_legend_entries`, the plan
    components by their dashes only, and one entry per robot (its disc and line
    colour, id and planner, if given): its plan, path, goals and label are in its
    colours."""
    s = scale
    out = _world_entries(scenario, states, palette, s)
    if plan:
        out += _plan_entries(palette.for_robot(0), s)
    for i, robot in enumerate(scenario.robots):
        pal = palette.for_robot(i)
        line = Line2D([], [], color=pal.goal, linewidth=2.0 * s)
        label = robot.id if planners is None else f"{robot.id} ({planners[i]})"
        out.append(((line, robot_handle(pal, s)), label))
    out += _people_entries(scenario, palette, s)
    return out + _sensor_goal_entries(
        palette.for_robot(0), s, "goal, numbered, in its robot's colour"
    )


# ---------------------------------------------------------------------------
# Whole pictures


@dataclass(frozen=True)
class FrameSize:
    """Picture size: longer side (inches) and resolution (dots per inch)."""

    size_in: float = 8.0
    dpi: float = 80.0


def run_figure(
    scenario: Scenario,
    result: RunResult | MultiResult,
    *,
    size: FrameSize = FrameSize(),
    animated: bool = False,
    labels: bool = False,
    plan: bool = True,
    trail: bool = True,
    palette: Palette = PALETTE,
    layers: Sequence[str] = (),
) -> tuple[Figure, RunView | MultiRunView]:
    """A figure with one run view, its legend and scale bar (not yet shown at a step).

    ``plan`` / ``trail``: draw the plan being executed / the path driven so far;
    ``layers``: static map layers under the world (``"social"``, see
    :func:`~snamo.outputs.render.draw_map_layers`). A multi-robot result gives a
    :class:`~snamo.outputs.run_view.MultiRunView` (every robot, one colour each).
    """
    fig, ax = new_figure(
        scenario,
        size.size_in,
        size.dpi,
        title=f"{scenario.name} · {planner_name(result)}",
        subtitle="",
    )
    view = make_view(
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
    if isinstance(view, MultiRunView):
        entries = multi_run_legend_entries(
            scenario,
            view.replay.states,
            view.planners,
            plan=plan,
            palette=palette,
            scale=s,
        )
    else:
        entries = run_legend_entries(scenario, view.policy, plan=plan, palette=palette, scale=s)
    draw_legend(ax, entries)
    return fig, view


def planner_name(result: RunResult | MultiResult) -> str:
    """The run's planner; the robots' planners (distinct, in the order of ``runs``) joined by
    ``/`` for a multi-robot run."""
    if is_multi(result):
        return " / ".join(dict.fromkeys(r.trace.planner for r in result.runs.values()))
    return result.trace.planner  # type: ignore[union-attr]


def frame_count(scenario: Scenario, result: RunResult | MultiResult) -> int:
    """Number of frames a run can show: its trace steps, or its ticks (several robots)."""
    if is_multi(result):
        return len(MultiReplay(scenario, result))
    return len(result.trace.steps)  # type: ignore[union-attr]


def _executing(scenario: Scenario, result: RunResult | MultiResult, k: int) -> bool:
    if is_multi(result):
        return any(r is not None for r in MultiReplay(scenario, result).executing(k))
    return Replay(scenario, result).executing(k) is not None  # type: ignore[arg-type]


class Animator:
    """Frames of a run: the background drawn once, the moving artists per frame."""

    def __init__(
        self,
        scenario: Scenario,
        result: RunResult | MultiResult,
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
        self.n_steps = len(self.view)

    @property
    def ax(self) -> Axes:
        return self.view.ax

    def frame(self, k: int) -> np.ndarray:
        """Trace step (or tick, several robots) ``k`` as pixels, ``(h, w, 3)`` uint8."""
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
    result: RunResult | MultiResult,
    path: str | Path,
    *,
    size: FrameSize = FrameSize(8.0, 150.0),
    labels: bool = True,
    step: int | None = None,
    palette: Palette = PALETTE,
    layers: Sequence[str] = (),
) -> Path:
    """The run's final state (or trace step ``step``; a tick's frame index for several
    robots) as a PNG.

    The plan and its legend entries are drawn only if a plan is being executed at
    that step (:meth:`Replay.executing`; by some robot): never in the final state.
    """
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    k = frame_count(scenario, result) - 1 if step is None else step
    plan = _executing(scenario, result, k)
    fig, view = run_figure(
        scenario, result, size=size, labels=labels, plan=plan, palette=palette, layers=layers
    )
    view.show(k)
    fig.savefig(out, format="png", dpi=size.dpi, metadata={"Software": None})
    return out
