"""Pictures of a run: animation frames, GIF, MP4 and the final state as PNG.

A frame shows the run at one step of its trace, as the robot saw it (notes,
sections 3 and 6):

- obstacles filled by their state in the robot's knowledge ``w`` under the
  planner's policy (unknown, movable, unmovable, blacklisted; in a ``namo`` run
  everything not blacklisted is movable), the true outline dashed where the
  robot has not seen the obstacle (not in ``w``, or not complete);
- walls, hatched taboo zones, the robot with its geometric and semantic cones
  and the path it drove so far;
- the plan being executed, one colour per component (c0 observation, c1
  transit, c2 push, c3 transit after) and the pushed obstacle's target outline;
- numbered goals, ticked once reached; a caption (goal i/n, step, planner,
  plan cost) and a legend.

The static background (bounds, taboo zones, walls, axes, legend) is drawn
once; each frame redraws only the moving artists over it
(:class:`~snamo.outputs.render.BackgroundCache`). GIFs are encoded with Pillow
(one adaptive palette for the whole animation), MP4s with the optional
``imageio-ffmpeg``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.collections import Collection, PatchCollection
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, PathPatch
from matplotlib.path import Path as MplPath
from matplotlib.text import Text
from PIL import Image

from snamo.outputs.render import (
    BackgroundCache,
    LegendEntry,
    draw_bounds,
    draw_goals,
    draw_legend,
    draw_robot,
    draw_scale_bar,
    draw_subtitle,
    draw_taboo_zones,
    draw_walls,
    goal_handle,
    new_figure,
    plan_legend_entries,
    polygon_path,
    robot_handle,
    scale_of,
    sensor_handle,
)
from snamo.outputs.replay import KnowledgePolicy, Replay
from snamo.outputs.style import PALETTE, ZORDER, Palette, darken, hex_to_rgb
from snamo.planners.plan import Kind, Plan
from snamo.world.knowledge import Movability

if TYPE_CHECKING:
    from matplotlib.figure import Figure
    from shapely.geometry import Polygon

    from snamo.scenario.model import Scenario
    from snamo.sim.simulator import RunResult
    from snamo.sim.trace import PlanRecord, Step

#: A GIF gets at most about this many frames unless ``every`` is given.
MAX_GIF_FRAMES = 300

#: How long the last frame is held (seconds), so the final state can be read.
HOLD_LAST_S = 2.0

#: Largest GIF accepted, bytes of palette frames held in memory while encoding.
MAX_GIF_BYTES = 512 * 2**20


class AnimationTooLarge(ValueError):
    """The requested GIF would not fit the memory budget (:data:`MAX_GIF_BYTES`)."""


_KIND_STYLE = {
    Kind.OBSERVATION: "observation",
    Kind.TRANSIT: "transit",
    Kind.PUSH: "push",
    Kind.TRANSIT_AFTER: "transit_after",
}

_STATE_LABELS = {
    Movability.UNKNOWN: "unknown (seen, not identified)",
    Movability.MOVABLE: "movable",
    Movability.UNMOVABLE: "unmovable (not white-listed)",
    Movability.BLACKLISTED: "blacklisted (a push failed)",
}


# ---------------------------------------------------------------------------
# Frame selection


def default_every(n_steps: int, max_frames: int = MAX_GIF_FRAMES) -> int:
    """The smallest ``k`` such that every k-th step gives at most ``max_frames`` frames
    (the last step, always shown, may add one)."""
    if n_steps <= 1:
        return 1
    return max(1, math.ceil((n_steps - 1) / max(1, max_frames - 1)))


def frame_indices(n_steps: int, every: int | None = None) -> list[int]:
    """Trace step indices of the frames: ``0, k, 2k, ...`` and always the last step."""
    if n_steps <= 0:
        return []
    k = default_every(n_steps) if every is None else every
    if k < 1:
        raise ValueError(f"every must be >= 1, got {k}")
    idx = list(range(0, n_steps, k))
    if idx[-1] != n_steps - 1:
        idx.append(n_steps - 1)
    return idx


def state_colour(state: Movability, palette: Palette = PALETTE) -> str:
    return palette.knowledge.as_dict()[state.value]


# ---------------------------------------------------------------------------
# One run drawn on one axes


def _segments(parts: Iterable[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Polylines joined by NaN breaks, as one Line2D's data."""
    chunks: list[np.ndarray] = []
    for p in parts:
        if chunks:
            chunks.append(np.full((1, 2), np.nan))
        chunks.append(np.asarray(p, dtype=float))
    if not chunks:
        return np.zeros(0), np.zeros(0)
    xy = np.concatenate(chunks)
    return xy[:, 0], xy[:, 1]


class _PathCollection(Collection):
    """Filled paths in data coordinates whose paths can be replaced in place."""

    def __init__(self, paths: Sequence[MplPath] = (), **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._paths = list(paths)

    def set_paths(self, paths: Sequence[MplPath]) -> None:  # type: ignore[override]
        self._paths = list(paths)
        self.stale = True

    def get_paths(self) -> list[MplPath]:
        return self._paths


class RunView:
    """A run's state at any step of its trace, drawn on ``ax``.

    The constructor draws the static layers (bounds, taboo zones, walls) and
    creates every moving artist once; :meth:`show` updates them in place to a
    step. With ``animated`` the moving artists are marked so that a
    :class:`~snamo.outputs.render.BackgroundCache` can blit them.
    """

    def __init__(
        self,
        ax: Axes,
        scenario: Scenario,
        result: RunResult,
        *,
        animated: bool = False,
        caption: bool = True,
        labels: bool = False,
        trail: bool = True,
        plan: bool = True,
        palette: Palette = PALETTE,
    ) -> None:
        self.replay = replay = Replay(scenario, result)
        self.ax = ax
        self.scenario = scenario
        self.trace = replay.trace
        self.palette = palette
        self.policy = replay.policy
        self.planner = replay.planner
        world, robot = scenario.world, scenario.robot
        s = scale_of(ax)
        self._paths: dict[int, tuple[Polygon, MplPath]] = {}
        self._xy = np.array([(st.pose.x, st.pose.y) for st in replay.steps], dtype=float)
        self._last_known: object = None
        self._last_plan: object = None
        self._last_reached: object = None

        draw_bounds(ax, world.bounds, palette=palette)
        draw_taboo_zones(ax, world.taboo_zones, palette=palette)
        draw_walls(ax, world.walls, palette=palette)

        zo = ZORDER["obstacles"]
        self._known = _PathCollection(linewidths=1.2 * s, zorder=zo)
        self._unseen = _PathCollection(
            facecolors="none",
            edgecolors=[(*_unit_rgb(palette.unseen), 0.8)],
            linewidths=1.1 * s,
            linestyles=(0, (3.0, 2.0)),
            zorder=zo + 0.2,
        )
        for coll in (self._known, self._unseen):
            ax.add_collection(coll, autolim=False)
        self._labels: dict[str, Text] = {}
        if labels:
            for oid in world.obstacles:
                self._labels[oid] = ax.text(
                    0.0,
                    0.0,
                    oid,
                    fontsize=6.0 * s,
                    ha="center",
                    va="center",
                    color=palette.text,
                    zorder=ZORDER["labels"],
                    clip_on=True,
                    visible=False,
                    bbox={
                        "boxstyle": "round,pad=0.15",
                        "facecolor": palette.label_box,
                        "edgecolor": "none",
                        "alpha": 0.75,
                    },
                )
        push = palette.plan.push
        self._target = PathPatch(
            MplPath(np.zeros((1, 2))),
            fill=False,
            edgecolor=darken(push.colour, 0.15),
            linewidth=1.7 * s,
            linestyle=(0, (4.0, 2.0)),
            zorder=ZORDER["plan"] - 0.1,
            visible=False,
        )
        self._plan: dict[Kind, Line2D] = {}
        self._with_plan = plan
        if plan:
            ax.add_patch(self._target)
        for kind, name in _KIND_STYLE.items() if plan else ():
            st = palette.plan.as_dict()[name]
            (line,) = ax.plot(
                [],
                [],
                color=st.colour,
                linestyle=st.linestyle,
                linewidth=st.linewidth * s,
                solid_capstyle="round",
                zorder=ZORDER["plan"],
            )
            self._plan[kind] = line
        self._trail: Line2D | None = None
        if trail:
            (self._trail,) = ax.plot(
                [],
                [],
                color=palette.trail,
                linewidth=1.3 * s,
                alpha=0.9,
                solid_joinstyle="round",
                zorder=ZORDER["plan"] - 0.2,
            )
        # Goals are static (drawn once, numbers included: text is the slowest artist);
        # only the fill and tick of reached goals move.
        draw_goals(ax, robot.goals, robot.radius, palette=palette)
        self._reached_fill = PatchCollection(
            [Circle(g.xy, robot.radius) for g in robot.goals],
            facecolors=[(0.0, 0.0, 0.0, 0.0)] * len(robot.goals),
            edgecolors="none",
            zorder=ZORDER["goals"] + 0.05,
        )
        ax.add_collection(self._reached_fill, autolim=False)
        (self._ticks,) = ax.plot(
            [],
            [],
            color=palette.goal_tick,
            linewidth=2.4 * s,
            solid_capstyle="round",
            solid_joinstyle="round",
            zorder=ZORDER["goals"] + 0.2,
        )
        self._robot = draw_robot(
            ax, robot.start, robot.radius, robot.geometric, robot.semantic, palette=palette
        )
        self._caption: Text | None = draw_subtitle(ax, "", colour=palette.text) if caption else None

        self.artists: list[Artist] = [self._known, self._unseen]
        self.artists += [self._target] if plan else []
        self.artists += list(self._labels.values())
        self.artists += list(self._plan.values())
        self.artists += [a for a in (self._trail, self._ticks, self._caption) if a is not None]
        self.artists += [self._reached_fill, *self._robot]
        if animated:
            for a in self.artists:
                a.set_animated(True)

    # -- lookups --------------------------------------------------------------------------
    def _path(self, poly: Polygon) -> MplPath:
        hit = self._paths.get(id(poly))
        if hit is not None and hit[0] is poly:
            return hit[1]
        path = polygon_path(poly)
        self._paths[id(poly)] = (poly, path)
        return path

    def plan_record(self, k: int) -> PlanRecord | None:
        """The plan executed at trace step ``k`` (see :meth:`Replay.plan_record`)."""
        return self.replay.plan_record(k)

    def reached(self, k: int) -> tuple[int, ...]:
        """Goals reached at trace step ``k``."""
        return self.replay.reached(k)

    # -- per step -------------------------------------------------------------------------
    def show(self, k: int) -> None:
        """Update every moving artist to trace step ``k``."""
        st = self.trace.steps[k]
        pal = self.palette
        if st.known is not self._last_known or st.pushed is not None:
            self._show_obstacles(st)
            self._last_known = st.known
        record = self.plan_record(k)
        if record is not self._last_plan and self._with_plan:
            self._show_plan(record)
            self._last_plan = record
        reached_now = self.reached(k)
        if reached_now != self._last_reached:
            reached = set(reached_now)
            n = len(self.scenario.robot.goals)
            goal_rgb = _unit_rgb(pal.goal)
            self._reached_fill.set_facecolor(
                [(*goal_rgb, pal.goal_reached_alpha if i in reached else 0.0) for i in range(n)]
            )
            r = self.scenario.robot.radius
            ticks = []
            for i in sorted(reached):
                g = self.scenario.robot.goals[i]
                ticks.append(
                    np.array(
                        [
                            (g.x + 0.75 * r, g.y + 1.05 * r),
                            (g.x + 1.0 * r, g.y + 0.8 * r),
                            (g.x + 1.45 * r, g.y + 1.45 * r),
                        ]
                    )
                )
            self._ticks.set_data(*_segments(ticks))
            self._last_reached = reached_now
        if self._trail is not None:
            self._trail.set_data(self._xy[: k + 1, 0], self._xy[: k + 1, 1])
        self._robot.update(st.pose)
        if self._caption is not None:
            self._caption.set_text(self.caption(k, record))

    def _show_obstacles(self, st: Step) -> None:
        pal = self.palette
        paths, faces, edges = [], [], []
        for o in st.known.values():
            c = state_colour(self.replay.state(o), pal)
            paths.append(self._path(o.polygon))
            faces.append(c)
            edges.append(darken(c, 0.55))
        self._known.set_paths(paths)
        self._known.set_facecolor(faces)
        self._known.set_edgecolor(edges)
        unseen = []
        for oid, poly in st.truth.items():
            o = st.known.get(oid)
            if o is None or not o.complete:
                unseen.append(self._path(poly))
        self._unseen.set_paths(unseen)
        for oid, text in self._labels.items():
            o = st.known.get(oid)
            if o is None:
                text.set_visible(False)
                continue
            c = o.polygon.centroid
            if not o.polygon.contains(c):
                c = o.polygon.representative_point()
            text.set_position((c.x, c.y))
            text.set_visible(True)

    def _show_plan(self, record: PlanRecord | None) -> None:
        plan = record.plan if record is not None else Plan()
        for kind, line in self._plan.items():
            comp = plan.component(kind)
            if comp is None or len(comp.points) == 0:
                line.set_data([], [])
            else:
                line.set_data(comp.points[:, 0], comp.points[:, 1])
        target = self.replay.target_polygon(record) if record is not None else None
        if target is None:
            self._target.set_visible(False)
        else:
            self._target.set_path(self._path(target))
            self._target.set_visible(True)

    def caption(self, k: int, record: PlanRecord | None = None) -> str:
        """``goal i/n · step s (t) · planner · plan cost · what the robot does``."""
        st = self.trace.steps[k]
        n = len(self.scenario.robot.goals)
        parts = [f"goal {st.goal + 1}/{n}", f"step {st.index} (t {st.t:.1f} s)", self.planner]
        if record is None:
            record = self.plan_record(k)
        if record is None:
            parts.append("planning")
        elif record.plan.found:
            parts.append(f"plan cost {record.plan.cost:.2f}")
        else:
            parts.append(f"no plan: {record.plan.reason}")
        if st.goal in self.reached(k):
            parts.append("goal reached")
        elif st.action in ("push", "pull") and st.pushed:
            parts.append(f"{st.action}ing {st.pushed}")
        elif st.action == "failed-push":
            parts.append("push failed")
        return " · ".join(parts)


def _unit_rgb(colour: str) -> tuple[float, float, float]:
    r, g, b = hex_to_rgb(colour)
    return (r / 255.0, g / 255.0, b / 255.0)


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
) -> tuple[Figure, RunView]:
    """A figure with one run view, its legend and scale bar (not yet shown at a step).

    ``plan`` / ``trail``: draw the plan being executed / the path driven so far.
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
) -> Path:
    """The run's final state (or trace step ``step``) as a PNG."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig, view = run_figure(scenario, result, size=size, labels=labels, palette=palette)
    view.show(len(result.trace.steps) - 1 if step is None else step)
    fig.savefig(out, format="png", dpi=size.dpi, metadata={"Software": None})
    return out


# ---------------------------------------------------------------------------
# Encoding


@dataclass
class AnimationStats:
    """What writing an animation cost. Times in seconds."""

    frames: int = 0
    width: int = 0
    height: int = 0
    draw_s: float = 0.0  # drawing the frames (matplotlib)
    gif_s: float = 0.0  # palette + quantisation + writing the GIF
    mp4_s: float = 0.0  # piping frames to ffmpeg and closing it
    every: int = 1
    outputs: dict[str, Path] = field(default_factory=dict)

    @property
    def draw_fps(self) -> float:
        return self.frames / self.draw_s if self.draw_s > 0 else math.inf

    def summary(self) -> str:
        parts = [
            f"{self.frames} frames of {self.width}×{self.height} px (every {self.every})",
            f"drawn at {self.draw_fps:.0f} frames/s",
        ]
        if "gif" in self.outputs:
            parts.append(f"GIF encoded in {self.gif_s:.2f} s")
        if "mp4" in self.outputs:
            parts.append(f"MP4 encoded in {self.mp4_s:.2f} s")
        return ", ".join(parts)


def _key_colours(palette: Palette) -> list[str]:
    """Colours kept exact in a GIF's palette (the legend's meaning depends on them)."""
    cols = [*palette.knowledge.as_dict().values()]
    cols += [st.colour for st in palette.plan.as_dict().values()]
    cols += [palette.wall, palette.floor, palette.robot, palette.text, palette.goal_tick]
    return list(dict.fromkeys(c.upper() for c in cols))


def gif_palette(samples: Sequence[np.ndarray], palette: Palette = PALETTE) -> Image.Image:
    """One adaptive palette for a whole animation: median cut over sample frames,
    plus the key colours exactly."""
    fixed = _key_colours(palette)
    n_adaptive = 256 - len(fixed)
    montage = Image.fromarray(np.concatenate([np.asarray(f) for f in samples], axis=0))
    q = montage.quantize(n_adaptive, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    pal = (q.getpalette() or [])[: 3 * n_adaptive]
    pal += [0] * (3 * n_adaptive - len(pal))
    for c in fixed:
        pal += list(hex_to_rgb(c))
    img = Image.new("P", (1, 1))
    img.putpalette(pal)
    return img


def _ffmpeg() -> Any:
    try:
        import imageio_ffmpeg
    except ImportError as e:
        raise RuntimeError(
            "MP4 output needs the optional extra imageio-ffmpeg: pip install 'snamo[mp4]'"
        ) from e
    return imageio_ffmpeg


def mp4_available() -> bool:
    import importlib.util

    return importlib.util.find_spec("imageio_ffmpeg") is not None


def write_animation(
    scenario: Scenario,
    result: RunResult,
    *,
    gif: str | Path | None = None,
    mp4: str | Path | None = None,
    every: int | None = None,
    fps: float = 10.0,
    size: FrameSize = FrameSize(),
    labels: bool = False,
    palette: Palette = PALETTE,
) -> AnimationStats:
    """Draw the run's frames once and write them as a GIF and/or an MP4.

    Frames are the trace steps ``0, every, 2*every, ...`` and the last step
    (default ``every``: at most :data:`MAX_GIF_FRAMES` frames); the last frame
    is held :data:`HOLD_LAST_S` seconds. The GIF uses one adaptive palette
    (from sample frames, key colours exact) and Pillow's frame-difference
    cropping; the MP4 is H.264, yuv420p.
    """
    if gif is None and mp4 is None:
        raise ValueError("nothing to write: give gif and/or mp4")
    if fps <= 0:
        raise ValueError(f"fps must be positive, got {fps}")
    n = len(result.trace.steps)
    k = default_every(n) if every is None else every
    indices = frame_indices(n, k)
    stats = AnimationStats(frames=len(indices), every=k)
    ffmpeg = _ffmpeg() if mp4 is not None else None

    t0 = time.perf_counter()
    anim = Animator(scenario, result, size=size, labels=labels, palette=palette)
    first = anim.frame(indices[0])
    stats.height, stats.width = first.shape[:2]
    stats.draw_s += time.perf_counter() - t0
    if gif is not None and len(indices) * stats.width * stats.height > MAX_GIF_BYTES:
        # Pillow holds every frame (one byte a pixel) until the file is written.
        raise AnimationTooLarge(
            f"a GIF of {len(indices)} frames of {stats.width}×{stats.height} px would need "
            f"{len(indices) * stats.width * stats.height / 2**20:.0f} MiB; "
            "animate fewer steps (a larger --every), lower --dpi, or write an MP4"
        )

    pal_img: Image.Image | None = None
    gif_frames: list[Image.Image] = []
    if gif is not None:
        t0 = time.perf_counter()
        picks = sorted({indices[0], indices[len(indices) // 3], indices[2 * len(indices) // 3]})
        samples = [anim.frame(i) for i in picks] + [anim.frame(indices[-1])]
        stats.draw_s += time.perf_counter() - t0
        t0 = time.perf_counter()
        pal_img = gif_palette(samples, palette)
        stats.gif_s += time.perf_counter() - t0

    writer = None
    if mp4 is not None:
        assert ffmpeg is not None
        Path(mp4).parent.mkdir(parents=True, exist_ok=True)
        writer = ffmpeg.write_frames(
            str(mp4),
            (stats.width, stats.height),
            fps=fps,
            codec="libx264",
            pix_fmt_in="rgb24",
            pix_fmt_out="yuv420p",
            macro_block_size=2,
            quality=7,
            ffmpeg_log_level="error",
            output_params=["-movflags", "+faststart"],
        )
        writer.send(None)
    try:
        for j, idx in enumerate(indices):
            if j == 0:
                rgb = first
            else:
                t0 = time.perf_counter()
                rgb = anim.frame(idx)
                stats.draw_s += time.perf_counter() - t0
            if pal_img is not None:
                t0 = time.perf_counter()
                gif_frames.append(
                    Image.fromarray(rgb).quantize(palette=pal_img, dither=Image.Dither.NONE)
                )
                stats.gif_s += time.perf_counter() - t0
            if writer is not None:
                t0 = time.perf_counter()
                data = np.ascontiguousarray(rgb)
                reps = 1 if j < len(indices) - 1 else max(1, round(HOLD_LAST_S * fps))
                for _ in range(reps):
                    writer.send(data)
                stats.mp4_s += time.perf_counter() - t0
    finally:
        if writer is not None:
            t0 = time.perf_counter()
            writer.close()
            stats.mp4_s += time.perf_counter() - t0
    if mp4 is not None:
        stats.outputs["mp4"] = Path(mp4)
    if gif is not None:
        t0 = time.perf_counter()
        out = Path(gif)
        out.parent.mkdir(parents=True, exist_ok=True)
        frame_ms = max(20, 10 * round(100.0 / fps))  # GIF delays are in centiseconds
        durations = [frame_ms] * len(gif_frames)
        durations[-1] = max(frame_ms, int(HOLD_LAST_S * 1000))
        gif_frames[0].save(
            out,
            format="GIF",
            save_all=True,
            append_images=gif_frames[1:],
            duration=durations,
            loop=0,
            optimize=True,
            disposal=1,
        )
        stats.gif_s += time.perf_counter() - t0
        stats.outputs["gif"] = out
    return stats
