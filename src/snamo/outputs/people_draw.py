"""People in run pictures (PNG, GIF, MP4): each person's disc with a heading tick,
their past track, and their personal space (the outline of
:func:`snamo.people.proxemics.personal_space_polygon`, the one definition the metrics
use), tinted where the robot is inside it."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection, PatchCollection
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch
from matplotlib.patches import Polygon as MplPolygon

from snamo.outputs.style import PALETTE, Palette
from snamo.people.proxemics import personal_space_polygon
from snamo.people.state import HumanState
from snamo.scenario.model import PeopleSettings

LegendEntry = tuple[object, str]

Z_SPACE = 2.6  # under obstacles' labels and the robot, over the floor and taboo zones
Z_TRACK = 2.7
Z_PERSON = 5.5


def people_tracks(steps: Sequence[Sequence[HumanState]]) -> dict[str, np.ndarray]:
    """Each person's centres over ``steps`` (the people of each trace step): ``(n, 2)``."""
    out: dict[str, list[tuple[float, float]]] = {}
    for humans in steps:
        for h in humans:
            out.setdefault(h.id, []).append(h.position)
    return {i: np.asarray(p, dtype=np.float64) for i, p in out.items()}


class PeopleOverlay:
    """The people's moving artists on ``ax``; :meth:`show` updates them in place."""

    def __init__(
        self,
        ax: Axes,
        settings: PeopleSettings,
        *,
        palette: Palette = PALETTE,
        labels: bool = True,
    ) -> None:
        self.ax = ax
        self.settings = settings
        self.palette = palette
        self.space = PatchCollection(
            [],
            facecolor=(*_rgb(palette.person_space), 0.22),
            edgecolor=(*_rgb(palette.person_space), 0.75),
            linewidth=0.8,
            linestyle=(0, (3.0, 1.5)),
            zorder=Z_SPACE,
        )
        self.discs = PatchCollection(
            [], facecolor=palette.person, edgecolor=palette.person_edge, linewidth=1.1,
            zorder=Z_PERSON,
        )  # fmt: skip
        self.ticks = LineCollection([], colors=palette.person_edge, linewidths=1.3, zorder=Z_PERSON)
        self.tracks = LineCollection(
            [], colors=palette.person_track, linewidths=1.0, linestyles=(0, (1.0, 1.5)),
            zorder=Z_TRACK,
        )  # fmt: skip
        for c in (self.space, self.tracks, self.discs, self.ticks):
            ax.add_collection(c)
        self.labels = labels
        self._texts: dict[str, object] = {}
        self.artists: list[object] = [self.space, self.tracks, self.discs, self.ticks]

    def show(
        self,
        humans: Sequence[HumanState],
        tracks: dict[str, np.ndarray] | None = None,
        intruded: set[str] | None = None,
    ) -> None:
        """Draw ``humans`` (their past centres ``tracks``; ``intruded``: the ids whose
        personal space the robot is in, drawn stronger)."""
        s = self.settings
        intruded = intruded or set()
        spaces, faces = [], []
        for h in humans:
            poly = personal_space_polygon(h, s.personal_space_m, s.front_time_s)
            spaces.append(MplPolygon(np.asarray(poly.exterior.coords), closed=True))
            alpha = 0.45 if h.id in intruded else 0.18
            faces.append((*_rgb(self.palette.person_space), alpha))
        self.space.set_paths(spaces)
        self.space.set_facecolor(faces)
        self.discs.set_paths([Circle(h.position, h.radius) for h in humans])
        self.ticks.set_segments(
            [
                [
                    h.position,
                    (h.x + h.radius * math.cos(h.heading), h.y + h.radius * math.sin(h.heading)),
                ]
                for h in humans
            ]
        )
        self.tracks.set_segments([t for t in (tracks or {}).values() if len(t) > 1])
        if self.labels:
            for h in humans:
                txt = self._texts.get(h.id)
                if txt is None:
                    txt = self.ax.text(
                        h.x, h.y, h.id, fontsize=6.5, ha="center", va="center",
                        color=self.palette.person_label, zorder=Z_PERSON + 0.1,
                    )  # fmt: skip
                    self._texts[h.id] = txt
                    self.artists.append(txt)
                txt.set_position(h.position)  # type: ignore[attr-defined]


def draw_people(ax: Axes, scenario: Any, *, palette: Palette = PALETTE) -> Any:
    """A scenario's people at their start (``snamo show``): disc, heading, id and
    personal space as :class:`PeopleOverlay` draws them, and each route as a dotted
    line through its waypoints (small rings). Returns the layer."""
    from snamo.outputs.layers import Layer
    from snamo.people.state import Activity

    humans = [
        HumanState(h.id, h.start, (0.0, 0.0), h.radius, h.initial_heading, Activity.STANDING)
        for h in scenario.humans
    ]
    overlay = PeopleOverlay(ax, scenario.people, palette=palette)
    routes = [np.asarray([h.start, *h.route]) for h in scenario.humans if h.route]
    overlay.show(humans, {str(i): r for i, r in enumerate(routes)})
    layer = Layer("people", list(overlay.artists))  # type: ignore[arg-type]
    for r in routes:
        (m,) = ax.plot(
            r[1:, 0], r[1:, 1], linestyle="none", marker="o", markersize=3.5,
            markerfacecolor="none", markeredgecolor=palette.person_track, zorder=Z_TRACK,
        )  # fmt: skip
        layer.artists.append(m)
    return layer


def people_legend_entries(
    palette: Palette = PALETTE, scale: float = 1.0, *, route: bool = False
) -> list[LegendEntry]:
    """Legend rows of the people: person (heading tick), personal space, past track."""
    s = scale
    person = Line2D(
        [], [], marker="o", linestyle="none", markersize=9 * s,
        markerfacecolor=palette.person, markeredgecolor=palette.person_edge,
        markeredgewidth=1.1 * s,
    )  # fmt: skip
    space = Patch(
        facecolor=(*_rgb(palette.person_space), 0.22),
        edgecolor=(*_rgb(palette.person_space), 0.75),
        linewidth=0.8 * s,
        linestyle=(0, (3.0, 1.5)),
    )
    track = Line2D([], [], color=palette.person_track, linewidth=1.0 * s, linestyle=(0, (1.0, 1.5)))
    return [
        (person, "person (tick: heading)"),
        (space, "personal space (darker: the robot is in it)"),
        (track, "person's path so far" if not route else "person's route (rings: waypoints)"),
    ]


def _rgb(colour: str) -> tuple[float, float, float]:
    c = colour.lstrip("#")
    return (int(c[0:2], 16) / 255.0, int(c[2:4], 16) / 255.0, int(c[4:6], 16) / 255.0)
