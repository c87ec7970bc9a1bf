"""The generator's parameters: limits, options, the result type, and request checks."""

from __future__ import annotations

import re
from dataclasses import dataclass, fields, replace
from typing import Any

from snamo.grid.frame import MAX_CELLS, GridFrame
from snamo.scenario.checks import nice_resolution
from snamo.scenario.model import Scenario
from snamo.worldgen.layout import (
    GenerationError,
    Layout,
    Sizing,
    max_rooms,
)

MIN_SIZE = 3.0  #: smallest world side (m)
MAX_SIZE = 1000.0  #: largest world side (m)
REACH_MAX_CELLS = 1_000_000  #: cells of the reachability grid, at most
POSE_MARGIN = 0.25  #: robot disc clearance from walls at the start and goals (m)
DISC_MARGIN = 0.1  #: robot disc clearance from obstacles at the start and goals (m)
REACH_MARGIN = 0.03  #: extra inflation of the reachability grid (m)
CLASS_GIVE_UP = 3  #: obstacles of a class failing in a row before the class is given up
MAX_ROBOTS = 32  #: most robots in one generated world
MAX_HUMANS = 100  #: most people in one generated world

Size = tuple[float, float]


@dataclass(frozen=True)
class WorldOptions:
    """Options of :func:`generate_world` (keyword arguments of the same names).

    ``resolution`` None picks 0.05 m up to 15 m worlds, 0.1 m above (coarser still if
    the grid would be too large). ``corridor`` None adds one when there are at least 4
    rooms and it fits. ``carpets`` None means ``ceil(rooms / 2)``, at most 8.
    ``blocking_fraction`` of the obstacles block doorways and the corridor. ``robots``
    above 1 adds robots ``robot_1..`` to the finished world (a ``robots:`` file; see
    :mod:`snamo.worldgen.generator`).
    """

    goals: int = 2
    resolution: float | None = None
    robot_radius: float = 0.3
    blocking_fraction: float = 0.15
    corridor: bool | None = None
    carpets: int | None = None
    second_doorway_p: float = 0.3
    max_tries: int = 40
    push_cost: float = 2.0
    time_budget_s: float = 10.0
    robots: int = 1
    #: People per world (issue 22; :mod:`snamo.worldgen.people`).
    humans: int = 0


@dataclass
class GeneratedWorld:
    """A generated scenario with what went into it."""

    scenario: Scenario
    layout: Layout
    requested: int  # obstacles asked for
    placed: dict[str, int]  # obstacles placed, by class
    blocking: tuple[str, ...]  # ids of the obstacles placed in doorways or the corridor
    carpets: int  # carpet taboo zones

    @property
    def unplaced(self) -> int:
        return self.requested - sum(self.placed.values())


# --------------------------------------------------------------------------- parameters


def _g(v: float) -> str:
    return f"{v:g}"


def parse_size(text: str) -> Size:
    """``"20x15"`` (also ``20X15``, ``12.5x8``) -> ``(20.0, 15.0)`` metres."""
    m = re.fullmatch(r"\s*(\d+(?:\.\d*)?)\s*[xX×]\s*(\d+(?:\.\d*)?)\s*", text)
    if not m:
        raise GenerationError(f"size must be WIDTHxHEIGHT in metres, e.g. 20x15 (got {text!r})")
    return (float(m.group(1)), float(m.group(2)))


def world_name(
    rooms: int,
    obstacles: int,
    size: Size,
    seed: int,
    index: int,
    robots: int = 1,
    humans: int = 0,
) -> str:
    """The world's name (and file stem); ``-<K>robots`` at the end when ``robots`` > 1,
    then ``-<H>people`` when ``humans`` > 0."""
    name = f"gen-r{rooms}-o{obstacles}-{_g(size[0])}x{_g(size[1])}-s{seed}-{index}"
    name = name if robots == 1 else f"{name}-{robots}robots"
    return name if humans <= 0 else f"{name}-{humans}people"


def auto_resolution(size: Size) -> float:
    """0.05 m up to 15 m, 0.1 m above; coarser if the grid would exceed the cell limit."""
    res = 0.05 if max(size) <= 15.0 else 0.1
    bounds = (0.0, 0.0, size[0], size[1])
    return res if GridFrame.cells_for(bounds, res) <= MAX_CELLS else nice_resolution(bounds)


def _options(kw: dict[str, Any]) -> WorldOptions:
    names = {f.name for f in fields(WorldOptions)}
    unknown = sorted(set(kw) - names)
    if unknown:
        raise TypeError(
            f"unknown option(s) {', '.join(unknown)}; valid: {', '.join(sorted(names))}"
        )
    return replace(WorldOptions(), **kw)


def _cm(v: float, what: str) -> int:
    c = round(v * 100)
    if abs(v * 100 - c) > 1e-6:
        raise GenerationError(f"{what} must be a whole number of centimetres (got {v!r})")
    return c


def check_request(rooms: int, obstacles: int, size: Size, seed: int, o: WorldOptions) -> None:
    """Raise :class:`GenerationError` (one clear sentence) if the request cannot be met."""
    w, h = size
    if not (MIN_SIZE <= w <= MAX_SIZE and MIN_SIZE <= h <= MAX_SIZE):
        raise GenerationError(
            f"size must be between {_g(MIN_SIZE)} and {_g(MAX_SIZE)} m on each side "
            f"(got {_g(w)}x{_g(h)})"
        )
    _cm(w, "the width")
    _cm(h, "the height")
    if rooms < 1:
        raise GenerationError(f"rooms must be at least 1 (got {rooms})")
    if obstacles < 0:
        raise GenerationError(f"obstacles must not be negative (got {obstacles})")
    if seed < 0:
        raise GenerationError(f"seed must not be negative (got {seed})")
    if not 0 <= o.humans <= MAX_HUMANS:
        raise GenerationError(f"humans must be within 0..{MAX_HUMANS} (got {o.humans})")
    if not 1 <= o.robots <= MAX_ROBOTS:
        raise GenerationError(f"robots must be within 1..{MAX_ROBOTS} (got {o.robots})")
    if not 1 <= o.goals <= 3:
        raise GenerationError(f"goals must be 1, 2 or 3 (got {o.goals})")
    if not 0.1 <= o.robot_radius <= 1.0:
        raise GenerationError(f"robot radius must be within 0.1..1 m (got {_g(o.robot_radius)})")
    if not 0.0 <= o.blocking_fraction <= 1.0:
        raise GenerationError(
            f"blocking fraction must be within 0..1 (got {_g(o.blocking_fraction)})"
        )
    if o.carpets is not None and o.carpets < 0:
        raise GenerationError(f"carpets must not be negative (got {o.carpets})")
    if o.max_tries < 1:
        raise GenerationError(f"max_tries must be at least 1 (got {o.max_tries})")
    z = Sizing.for_radius(o.robot_radius)
    most = max_rooms(_cm(w, "the width"), _cm(h, "the height"), z)
    if rooms > most:
        side = _g(z.min_side / 100)
        raise GenerationError(
            f"{rooms} rooms cannot fit in a {_g(w)}x{_g(h)} m world: at most {most} rooms of "
            f"at least {side} m x {side} m fit"
        )
    if o.corridor:
        with_c = max_rooms(_cm(w, "the width"), _cm(h, "the height"), z, corridor=True)
        if rooms > with_c:
            raise GenerationError(
                f"{rooms} rooms and a corridor cannot fit in a {_g(w)}x{_g(h)} m world "
                f"(at most {with_c} rooms with a corridor)"
            )
    if o.resolution is not None:
        if not o.resolution > 0:
            raise GenerationError(f"resolution must be positive (got {o.resolution!r})")
        bounds = (0.0, 0.0, w, h)
        cells = GridFrame.cells_for(bounds, o.resolution)
        if cells > MAX_CELLS:
            raise GenerationError(
                f"a {_g(w)}x{_g(h)} m world at resolution {_g(o.resolution)} needs {cells:,} "
                f"grid cells, more than {MAX_CELLS:,}; use {_g(nice_resolution(bounds))} or coarser"
            )
