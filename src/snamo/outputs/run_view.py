"""One run drawn on one axes, at any step of its trace (:class:`RunView`).

A view shows the run at one step, as the robot saw it (notes, sections 3 and 6):

- obstacles filled by their state in the robot's knowledge ``w`` under the
  planner's policy (unknown, movable, unmovable, blacklisted; in a ``namo`` run
  everything not blacklisted is movable), the true outline dashed where the
  robot has not seen the obstacle (not in ``w``, or not complete);
- walls, hatched taboo zones, the robot with its geometric and semantic cones
  and the path it drove so far;
- the plan being executed, one colour per component (c0 observation, c1
  transit, c2 push, c3 transit after) and the pushed obstacle's target outline;
- numbered goals, ticked once reached; a caption (goal i/n, step, planner,
  plan cost).

A run of several robots (:class:`MultiRunView`) shows every robot at one tick,
each in its own colours with its id, and the obstacles as the robots know them
together. :func:`make_view` picks the view for a result.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.collections import Collection, PatchCollection
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, PathPatch
from matplotlib.path import Path as MplPath
from matplotlib.text import Text

from snamo.outputs.render import (
    draw_bounds,
    draw_goals,
    draw_robot,
    draw_robot_label,
    draw_subtitle,
    draw_taboo_zones,
    draw_walls,
    place_robot_label,
    polygon_path,
    scale_of,
)
from snamo.outputs.replay import MultiReplay, MultiResult, Replay, drawn_state, is_multi
from snamo.outputs.style import PALETTE, ZORDER, Palette, darken, hex_to_rgb
from snamo.planners.plan import Kind, Plan
from snamo.world.knowledge import Movability

if TYPE_CHECKING:
    from shapely.geometry import Polygon

    from snamo.scenario.model import Scenario
    from snamo.sim.simulator import RunResult
    from snamo.sim.trace import PlanRecord
    from snamo.world.knowledge import KnownObstacle
    from snamo.world.world import World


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


def state_colour(state: Movability, palette: Palette = PALETTE) -> str:
    return palette.knowledge.as_dict()[drawn_state(state).value]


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


class _ObstacleView:
    """Obstacles as known (filled by state) and the true outlines not (fully) seen."""

    def __init__(self, ax: Axes, world: World, labels: bool, palette: Palette) -> None:
        s = scale_of(ax)
        self.palette = palette
        self._paths: dict[int, tuple[Polygon, MplPath]] = {}
        zo = ZORDER["obstacles"]
        self.known = _PathCollection(linewidths=1.2 * s, zorder=zo)
        self.unseen = _PathCollection(
            facecolors="none",
            edgecolors=[(*_unit_rgb(palette.unseen), 0.8)],
            linewidths=1.1 * s,
            linestyles=(0, (3.0, 2.0)),
            zorder=zo + 0.2,
        )
        for coll in (self.known, self.unseen):
            ax.add_collection(coll, autolim=False)
        self.labels: dict[str, Text] = {}
        if labels:
            for oid in world.obstacles:
                self.labels[oid] = ax.text(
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

    def path(self, poly: Polygon) -> MplPath:
        """The matplotlib path of ``poly``, cached (snapshots share polygons)."""
        hit = self._paths.get(id(poly))
        if hit is not None and hit[0] is poly:
            return hit[1]
        path = polygon_path(poly)
        self._paths[id(poly)] = (poly, path)
        return path

    def show(
        self, known: Mapping[str, tuple[KnownObstacle, Movability]], unseen: Iterable[Polygon]
    ) -> None:
        """Fill each known obstacle by its state; dash the ``unseen`` true outlines."""
        paths, faces, edges = [], [], []
        for o, state in known.values():
            c = state_colour(state, self.palette)
            paths.append(self.path(o.polygon))
            faces.append(c)
            edges.append(darken(c, 0.55))
        self.known.set_paths(paths)
        self.known.set_facecolor(faces)
        self.known.set_edgecolor(edges)
        self.unseen.set_paths([self.path(p) for p in unseen])
        for oid, text in self.labels.items():
            hit = known.get(oid)
            if hit is None:
                text.set_visible(False)
                continue
            c = hit[0].polygon.centroid
            if not hit[0].polygon.contains(c):
                c = hit[0].polygon.representative_point()
            text.set_position((c.x, c.y))
            text.set_visible(True)


class _RobotOverlay:
    """One robot's moving layers: its plan and push target, its path so far, its goals
    (ticked once reached), its disc with sensor cones, and (optionally) its id label."""

    def __init__(
        self,
        ax: Axes,
        replay: Replay,
        obstacles: _ObstacleView,
        *,
        plan: bool,
        trail: bool,
        palette: Palette,
        label: str | None = None,
    ) -> None:
        self.replay = replay
        self.robot = robot = replay.scenario.robot
        self.palette = palette
        self._obstacles = obstacles
        s = scale_of(ax)
        self._xy = np.array([(st.pose.x, st.pose.y) for st in replay.steps], dtype=float)
        self._last_plan: object = None
        self._last_reached: object = None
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
        self._label: Text | None = None
        if label is not None:
            self._label = draw_robot_label(ax, robot.start, robot.radius, label, palette=palette)
        self.artists: list[Artist] = [self._target] if plan else []
        self.artists += list(self._plan.values())
        self.artists += [a for a in (self._trail, self._ticks) if a is not None]
        self.artists += [self._reached_fill, *self._robot]
        self.artists += [self._label] if self._label is not None else []

    def show(self, k: int) -> None:
        """Update this robot's artists to its trace step ``k``."""
        st = self.replay.steps[k]
        executing = self.replay.executing(k)  # no plan overlay once the plan is over
        if executing is not self._last_plan and self._with_plan:
            self._show_plan(executing)
            self._last_plan = executing
        reached_now = self.replay.reached(k)
        if reached_now != self._last_reached:
            self._show_reached(reached_now)
            self._last_reached = reached_now
        if self._trail is not None:
            self._trail.set_data(self._xy[: k + 1, 0], self._xy[: k + 1, 1])
        self._robot.update(st.pose)
        if self._label is not None:
            place_robot_label(self._label, st.pose, self.robot.radius)

    def _show_reached(self, reached_now: tuple[int, ...]) -> None:
        pal, robot = self.palette, self.robot
        reached = set(reached_now)
        goal_rgb = _unit_rgb(pal.goal)
        self._reached_fill.set_facecolor(
            [
                (*goal_rgb, pal.goal_reached_alpha if i in reached else 0.0)
                for i in range(len(robot.goals))
            ]
        )
        r = robot.radius
        ticks = []
        for i in sorted(reached):
            g = robot.goals[i]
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
            self._target.set_path(self._obstacles.path(target))
            self._target.set_visible(True)

    def status(self, k: int, record: PlanRecord | None = None) -> list[str]:
        """What the robot does at its trace step ``k``: plan cost, goal reached, push."""
        st = self.replay.steps[k]
        parts = []
        if record is None:
            record = self.replay.plan_record(k)
        if record is None:
            parts.append("planning")
        elif record.plan.found:
            parts.append(f"plan cost {record.plan.cost:.2f}")
        else:
            parts.append(f"no plan: {record.plan.reason}")
        if st.goal in self.replay.reached(k):
            parts.append("goal reached")
        elif st.action in ("push", "pull") and st.pushed:
            parts.append(f"{st.action}ing {st.pushed}")
        elif st.action == "failed-push":
            parts.append("push failed")
        return parts


def _intruded(scenario: Scenario, x: float, y: float, r: float, humans: Any) -> set[str]:
    from snamo.people.proxemics import personal_space_intrusion

    ps = scenario.people
    return {
        h.id
        for h in humans
        if personal_space_intrusion((x, y), r, h, ps.personal_space_m, ps.front_time_s)
    }


def _people_overlay(ax: Axes, scenario: Scenario, palette: Palette) -> Any:
    from snamo.outputs.people_draw import PeopleOverlay

    return PeopleOverlay(ax, scenario.people, palette=palette) if scenario.humans else None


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
        self._last_known: object = None
        world = scenario.world
        draw_bounds(ax, world.bounds, palette=palette)
        draw_taboo_zones(ax, world.taboo_zones, palette=palette)
        draw_walls(ax, world.walls, palette=palette)
        self._obstacles = _ObstacleView(ax, world, labels, palette)
        self._robot = _RobotOverlay(
            ax, replay, self._obstacles, plan=plan, trail=trail, palette=palette
        )
        self._caption: Text | None = draw_subtitle(ax, "", colour=palette.text) if caption else None
        self._people = _people_overlay(ax, scenario, palette)
        if self._people is not None:
            from snamo.outputs.people_draw import people_tracks

            self._tracks = people_tracks([st.humans for st in self.trace.steps])
            self._people.show(self.trace.steps[0].humans if self.trace.steps else ())
        obs = self._obstacles
        self.artists: list[Artist] = [obs.known, obs.unseen, *obs.labels.values()]
        self.artists += self._robot.artists
        if self._people is not None:
            self.artists += self._people.artists
        self.artists += [self._caption] if self._caption is not None else []
        if animated:
            for a in self.artists:
                a.set_animated(True)

    @property
    def _known(self) -> Collection:
        """The collection of the known obstacles' fills."""
        return self._obstacles.known

    def __len__(self) -> int:
        """Number of steps that can be shown."""
        return len(self.trace.steps)

    def plan_record(self, k: int) -> PlanRecord | None:
        """The plan executed at trace step ``k`` (see :meth:`Replay.plan_record`)."""
        return self.replay.plan_record(k)

    def reached(self, k: int) -> tuple[int, ...]:
        """Goals reached at trace step ``k``."""
        return self.replay.reached(k)

    def executing(self, k: int) -> bool:
        """Whether a plan is being executed at step ``k`` (see :meth:`Replay.executing`)."""
        return self.replay.executing(k) is not None

    def show(self, k: int) -> None:
        """Update every moving artist to trace step ``k``."""
        st = self.trace.steps[k]
        if st.known is not self._last_known or st.pushed is not None:
            known = {oid: (o, self.replay.state(o)) for oid, o in st.known.items()}
            unseen = [
                poly
                for oid, poly in st.truth.items()
                if (o := st.known.get(oid)) is None or not o.complete
            ]
            self._obstacles.show(known, unseen)
            self._last_known = st.known
        self._robot.show(k)
        if self._people is not None:
            r = self.scenario.robot.radius
            self._people.show(
                st.humans,
                {i: t[: k + 1] for i, t in self._tracks.items()},
                _intruded(self.scenario, st.pose.x, st.pose.y, r, st.humans),
            )
        if self._caption is not None:
            self._caption.set_text(self.caption(k))

    def caption(self, k: int, record: PlanRecord | None = None) -> str:
        """``goal i/n · step s (t) · planner · plan cost · what the robot does``."""
        st = self.trace.steps[k]
        n = len(self.scenario.robot.goals)
        parts = [f"goal {st.goal + 1}/{n}", f"step {st.index} (t {st.t:.1f} s)", self.planner]
        return " · ".join(parts + self._robot.status(k, record))


class MultiRunView:
    """A run of several robots at any tick, drawn on ``ax`` (same interface as
    :class:`RunView`; frame ``k`` is :class:`MultiReplay` tick ``k``).

    Obstacles are filled by what the robots know, merged (see
    :meth:`MultiReplay.known`); each robot is drawn in its own colours
    (:meth:`Palette.for_robot`) with its id, plan, path, goals and sensor cones.
    """

    def __init__(
        self,
        ax: Axes,
        scenario: Scenario,
        result: MultiResult,
        *,
        animated: bool = False,
        caption: bool = True,
        labels: bool = False,
        trail: bool = True,
        plan: bool = True,
        palette: Palette = PALETTE,
    ) -> None:
        self.replay = replay = MultiReplay(scenario, result)
        self.ax = ax
        self.scenario = scenario
        self.palette = palette
        self.planners = tuple(rp.planner for rp in replay.replays)
        self.planner = " / ".join(dict.fromkeys(self.planners))
        self._last_known: tuple[object, ...] | None = None
        world = scenario.world
        draw_bounds(ax, world.bounds, palette=palette)
        draw_taboo_zones(ax, world.taboo_zones, palette=palette)
        draw_walls(ax, world.walls, palette=palette)
        self._obstacles = _ObstacleView(ax, world, labels, palette)
        self._robots = [
            _RobotOverlay(
                ax,
                rp,
                self._obstacles,
                plan=plan,
                trail=trail,
                palette=palette.for_robot(i),
                label=rid,
            )
            for i, (rid, rp) in enumerate(zip(replay.ids, replay.replays, strict=True))
        ]
        self._caption: Text | None = draw_subtitle(ax, "", colour=palette.text) if caption else None
        self._people = _people_overlay(ax, scenario, palette)
        obs = self._obstacles
        self.artists: list[Artist] = [obs.known, obs.unseen, *obs.labels.values()]
        for overlay in self._robots:
            self.artists += overlay.artists
        if self._people is not None:
            self._people.show(())
            self.artists += self._people.artists
        self.artists += [self._caption] if self._caption is not None else []
        if animated:
            for a in self.artists:
                a.set_animated(True)

    def __len__(self) -> int:
        """Number of ticks that can be shown."""
        return len(self.replay)

    def executing(self, k: int) -> bool:
        """Whether some robot is executing a plan at frame ``k``."""
        return any(r is not None for r in self.replay.executing(k))

    def show(self, k: int) -> None:
        """Update every moving artist to tick ``k`` (the ``k``-th of :attr:`MultiReplay.ticks`)."""
        steps = self.replay.steps(k)
        key = (*(st.known for st in steps), self.replay.truth(k))
        last = self._last_known
        if last is None or any(a is not b for a, b in zip(key, last, strict=True)):
            known = self.replay.known(k)
            seen = self.replay.seen_completely(k)
            self._obstacles.show(
                known, [p for oid, p in self.replay.truth(k).items() if oid not in seen]
            )
            self._last_known = key
        for overlay, pos in zip(self._robots, self.replay.positions(k), strict=True):
            overlay.show(pos)
        if self._people is not None:
            self._show_people(k)
        if self._caption is not None:
            self._caption.set_text(self.caption(k))

    def _show_people(self, k: int) -> None:
        """The people at tick ``k``: as the robot whose trace is the furthest along then
        recorded them (every robot records the one crowd); tracks from that trace."""
        from snamo.outputs.people_draw import people_tracks

        steps = self.replay.steps(k)
        i = max(range(len(steps)), key=lambda j: steps[j].index)
        pos = self.replay.positions(k)[i]
        trace = self.replay.replays[i].steps
        humans = steps[i].humans
        intruded: set[str] = set()
        for rp, st in zip(self.replay.replays, steps, strict=True):
            r = rp.scenario.robot.radius
            intruded |= _intruded(self.scenario, st.pose.x, st.pose.y, r, humans)
        tracks = people_tracks([s.humans for s in trace[: pos + 1]])
        self._people.show(humans, tracks, intruded)

    def caption(self, k: int) -> str:
        """``step s (t) · planner(s) · each robot: goal i/n and what it does``."""
        t = self.replay.ticks[k]
        parts = [f"step {t} (t {t * self.replay.dt:.1f} s)", self.planner]
        for rid, rp, pos in zip(
            self.replay.ids, self.replay.replays, self.replay.positions(k), strict=True
        ):
            st = rp.steps[pos]
            reached = rp.reached(pos)
            n = len(rp.scenario.robot.goals)
            if pos == len(rp.steps) - 1 and t > st.index:
                doing = "done" if len(reached) == n else "stopped"
            elif st.goal in reached:
                doing = "reached"
            elif st.action in ("push", "pull") and st.pushed:
                doing = f"{st.action}ing {st.pushed}"
            else:
                doing = _DOING.get(st.component if st.component == "evade" else st.action, "")
            parts.append(f"{rid} goal {st.goal + 1}/{n}" + (f" {doing}" if doing else ""))
        return " · ".join(parts)


#: What the caption says a robot does, by its step's action (or component "evade").
_DOING = {"failed-push": "push failed", "wait": "waiting", "evade": "stepping aside"}


def make_view(
    ax: Axes, scenario: Scenario, result: RunResult | MultiResult, **kwargs: Any
) -> RunView | MultiRunView:
    """The view of a one-robot (:class:`RunView`) or multi-robot run (:class:`MultiRunView`)."""
    if is_multi(result):
        return MultiRunView(ax, scenario, result, **kwargs)
    return RunView(ax, scenario, result, **kwargs)  # type: ignore[arg-type]


def _unit_rgb(colour: str) -> tuple[float, float, float]:
    r, g, b = hex_to_rgb(colour)
    return (r / 255.0, g / 255.0, b / 255.0)
