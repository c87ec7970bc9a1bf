"""Colours and drawing styles of every snamo picture and animation, in one place.

Colour-blind-friendly throughout: the robot's knowledge states and the plan
components use the Okabe-Ito palette (Okabe & Ito, 2008); obstacle classes use
Paul Tol's "muted" qualitative scheme. Nothing here imports matplotlib: colours
are hex strings, so this module is cheap to import and easy to test.

Vocabulary (notes/algorithms.md):

- knowledge states of an obstacle in the robot's world ``w`` (section 6):
  ``unknown``, ``movable``, ``unmovable``, ``blacklisted``;
- plan components (section 1): ``observation`` (c0), ``transit`` (c1),
  ``push`` (c2), ``transit_after`` (c3);
- movability in the scenario's truth, for the robot: white-listed (movable for
  S-NAMO), not white-listed (socially unmovable), physically fixed
  (``movable: false``); push-only classes get a "P" tag.

Several robots: robot ``i`` gets its own disc colour (robot 0 keeps
``Palette.robot``, so one-robot pictures do not change; the others Paul Tol's
"light" scheme, made for fills under black text) and a darker line colour for
its plan, path and goals; :meth:`Palette.for_robot` is the palette a robot's
layers are drawn with.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from enum import Enum

from snamo.world.world import Obstacle

# Okabe-Ito (2008), the eight colours of "Color Universal Design".
OKABE_ITO: dict[str, str] = {
    "black": "#000000",
    "orange": "#E69F00",
    "sky_blue": "#56B4E9",
    "bluish_green": "#009E73",
    "yellow": "#F0E442",
    "blue": "#0072B2",
    "vermillion": "#D55E00",
    "reddish_purple": "#CC79A7",
    "grey": "#999999",
}

# Paul Tol's "muted" scheme, reordered so that the first class (often "box")
# gets the cardboard-like sand. Classes are assigned in sorted-name order.
CLASS_HUES: tuple[str, ...] = (
    "#DDCC77",  # sand
    "#CC6677",  # rose
    "#44AA99",  # teal
    "#88CCEE",  # cyan
    "#999933",  # olive
    "#AA4499",  # purple
    "#332288",  # indigo
    "#882255",  # wine
    "#117733",  # green
)

# Paul Tol's "light" scheme without its pale grey (too close to robot 0's disc):
# the disc colours of robots 1, 2, ... (robot 0 keeps ``Palette.robot``).
ROBOT_HUES: tuple[str, ...] = (
    "#77AADD",  # light blue
    "#EE8866",  # orange
    "#BBCC33",  # pear
    "#FFAABB",  # pink
    "#44BB99",  # mint
    "#EEDD88",  # light yellow
    "#99DDFF",  # light cyan
    "#AAAA00",  # olive
)


def hex_to_rgb(colour: str) -> tuple[int, int, int]:
    """``"#RRGGBB"`` -> ``(r, g, b)`` in 0..255."""
    c = colour.lstrip("#")
    if len(c) != 6:
        raise ValueError(f"not a #RRGGBB colour: {colour!r}")
    return (int(c[0:2], 16), int(c[2:4], 16), int(c[4:6], 16))


def rgb_to_hex(rgb: Iterable[float]) -> str:
    r, g, b = (max(0, min(255, round(v))) for v in rgb)
    return f"#{r:02X}{g:02X}{b:02X}"


def mix(colour: str, other: str, t: float) -> str:
    """Linear blend in sRGB: ``t = 0`` gives ``colour``, ``t = 1`` gives ``other``."""
    a, b = hex_to_rgb(colour), hex_to_rgb(other)
    return rgb_to_hex(x + (y - x) * t for x, y in zip(a, b, strict=True))


def lighten(colour: str, t: float) -> str:
    """Blend towards white by ``t`` in [0, 1]."""
    return mix(colour, "#FFFFFF", t)


def darken(colour: str, t: float) -> str:
    """Blend towards black by ``t`` in [0, 1]."""
    return mix(colour, "#000000", t)


@dataclass(frozen=True, slots=True)
class KnowledgeColours:
    """Fill colours of an obstacle by what the robot believes (notes §6).

    Pairwise sRGB distance >= 77 (0..255 scale), and >= 100 under simulated
    deuteranopia and protanopia (Machado et al., 2009); see tests/test_render.py.
    """

    # A light grey: Okabe-Ito's #999999 is too close to the green for deuteranopes.
    unknown: str = "#C8C8C8"
    movable: str = OKABE_ITO["bluish_green"]
    unmovable: str = OKABE_ITO["blue"]
    blacklisted: str = OKABE_ITO["vermillion"]

    def as_dict(self) -> dict[str, str]:
        return {
            "unknown": self.unknown,
            "movable": self.movable,
            "unmovable": self.unmovable,
            "blacklisted": self.blacklisted,
        }


@dataclass(frozen=True, slots=True)
class LineStyle:
    """A path style: colour, matplotlib linestyle, width in points (at scale 1)."""

    colour: str
    linestyle: str = "-"
    linewidth: float = 2.0


@dataclass(frozen=True, slots=True)
class PlanStyles:
    """Styles of the plan components c0..c3 (notes §1); colour and dash both differ."""

    observation: LineStyle = LineStyle(OKABE_ITO["reddish_purple"], ":", 2.2)  # c0
    transit: LineStyle = LineStyle(OKABE_ITO["sky_blue"], "-", 2.0)  # c1
    push: LineStyle = LineStyle(OKABE_ITO["orange"], "-", 3.2)  # c2
    transit_after: LineStyle = LineStyle(OKABE_ITO["bluish_green"], "--", 2.0)  # c3

    def as_dict(self) -> dict[str, LineStyle]:
        return {
            "observation": self.observation,
            "transit": self.transit,
            "push": self.push,
            "transit_after": self.transit_after,
        }


class Movability(Enum):
    """How the scenario's truth lets the robot treat an obstacle."""

    MOVABLE = "movable"  # physically movable and white-listed
    NOT_WHITELISTED = "not_whitelisted"  # physically movable, socially unmovable
    FIXED = "fixed"  # ``movable: false``: nothing can move it


def movability_of(obstacle: Obstacle, movable_classes: Iterable[str]) -> Movability:
    """The robot's-eye movability of ``obstacle`` in the scenario's truth."""
    if not obstacle.movable:
        return Movability.FIXED
    if obstacle.cls in frozenset(movable_classes):
        return Movability.MOVABLE
    return Movability.NOT_WHITELISTED


@dataclass(frozen=True, slots=True)
class PatchStyle:
    """Fill and outline of a polygon; ``hatch`` is a matplotlib hatch pattern or None."""

    face: str
    edge: str
    linewidth: float = 1.0
    linestyle: str = "-"
    hatch: str | None = None
    hatch_colour: str | None = None
    alpha: float = 1.0


def obstacle_style(hue: str, movability: Movability) -> PatchStyle:
    """Class ``hue`` gives the colour; ``movability`` the fill pattern and outline.

    movable: solid fill, thin solid outline; not white-listed: pale fill,
    diagonal hatch, dashed outline; fixed: dark fill, cross-hatch, thick outline.
    """
    edge = darken(hue, 0.55)
    if movability is Movability.MOVABLE:
        return PatchStyle(face=hue, edge=edge, linewidth=1.2)
    if movability is Movability.NOT_WHITELISTED:
        return PatchStyle(
            face=lighten(hue, 0.55),
            edge=edge,
            linewidth=1.2,
            linestyle="--",
            hatch="////",
            hatch_colour=darken(hue, 0.25),
        )
    return PatchStyle(
        face=darken(hue, 0.15),
        edge="#000000",
        linewidth=2.2,
        hatch="xx",
        hatch_colour=darken(hue, 0.6),
    )


@dataclass(frozen=True, slots=True)
class Palette:
    """Every colour of a snamo picture. Use :data:`PALETTE`; replace fields to restyle."""

    outside: str = "#E9E9E9"  # beyond the world bounds
    floor: str = "#FFFFFF"
    bounds: str = "#8C8C8C"
    wall: str = "#4D4D4D"
    wall_edge: str = "#262626"
    text: str = "#1A1A1A"
    label_box: str = "#FFFFFF"
    taboo: str = "#E3242B"  # a pure red, kept apart from the Okabe-Ito vermillion
    taboo_alpha: float = 0.16
    robot: str = "#F2F2F2"
    robot_edge: str = "#000000"
    heading: str = "#000000"
    geometric: str = OKABE_ITO["sky_blue"]
    semantic: str = OKABE_ITO["orange"]
    sensor_alpha: float = 0.22
    goal: str = OKABE_ITO["reddish_purple"]
    goal_reached_alpha: float = 0.35
    class_hues: tuple[str, ...] = CLASS_HUES
    knowledge: KnowledgeColours = field(default_factory=KnowledgeColours)
    plan: PlanStyles = field(default_factory=PlanStyles)
    # Run pictures (animations, final states):
    unseen: str = "#5A5A5A"  # dashed true outline of what the robot has not seen (yet)
    trail: str = "#8A8A8A"  # the robot's path so far
    goal_tick: str = "#117733"  # the tick beside a reached goal
    # Several robots: the disc colours of robots 1, 2, ... (cycled).
    robot_hues: tuple[str, ...] = ROBOT_HUES
    # People (issue 22): disc, outline and heading, past track, personal space, id.
    person: str = OKABE_ITO["yellow"]
    person_edge: str = "#000000"
    person_track: str = "#9A8A00"
    person_space: str = "#882255"  # Paul Tol's wine: apart from the goal's reddish purple
    person_label: str = "#000000"

    def class_colours(self, classes: Iterable[str]) -> dict[str, str]:
        """A hue per class, in sorted-name order (so independent of file order)."""
        names = sorted(set(classes))
        return {c: self.class_hues[i % len(self.class_hues)] for i, c in enumerate(names)}

    def robot_fill(self, i: int) -> str:
        """Disc colour of robot ``i`` (0-based priority order): robot 0 keeps ``robot``."""
        return self.robot if i == 0 else self.robot_hues[(i - 1) % len(self.robot_hues)]

    def robot_line(self, i: int) -> str:
        """Line colour of robot ``i`` (its plan, path, goals, label outline): robot 0's
        disc edge, the others their disc colour darkened to read on the white floor."""
        return self.robot_edge if i == 0 else darken(self.robot_fill(i), 0.3)

    def for_robot(self, i: int) -> Palette:
        """The palette robot ``i``'s layers are drawn with in a multi-robot picture: its
        disc colour, and its line colour for every plan component (the components keep
        their dashes and widths), its path and its goals. Robot 0 keeps its path colour."""
        line = self.robot_line(i)
        plan = PlanStyles(*(replace(st, colour=line) for st in self.plan.as_dict().values()))
        trail = self.trail if i == 0 else lighten(line, 0.3)
        return replace(self, robot=self.robot_fill(i), goal=line, plan=plan, trail=trail)


#: The default palette.
PALETTE = Palette()

#: z-order of each layer (background first). The static layers (bounds, taboo
#: zones, walls) lie under every moving one, so an animation can cache them once
#: and blit the moving layers over them in this same order.
ZORDER: dict[str, float] = {
    "bounds": 0.5,
    "taboo": 1.0,
    "walls": 2.0,
    "sensors": 3.0,
    "obstacles": 4.0,
    "labels": 4.5,
    "goals": 5.0,
    "plan": 6.0,
    "robot": 7.0,
}

#: Layers that never change during a run (draw once, cache, blit the rest).
STATIC_LAYERS: frozenset[str] = frozenset({"bounds", "taboo", "walls"})
