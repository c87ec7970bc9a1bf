"""Random ``snamo/1`` worlds: rooms, doorways, furniture, taboo zones, a robot and goals.

A world is built in this order, every random draw from one
``numpy.random.default_rng((seed, index))`` stream, so that the same arguments always
give the same file, byte for byte:

1. rooms, walls and doorways (:mod:`snamo.worldgen.layout`);
2. taboo zones (paper, section on social placement; notes, section 7): one rectangle over
   each doorway reaching 0.5-1 m into both rooms, and a few "carpets" inside rooms;
3. the robot's start and 1-3 goals, in free space clear of the doorways, the goals in
   other rooms than the start when there are any;
4. obstacles (:mod:`snamo.worldgen.objects`): first white-listed boxes blocking doorways
   and the corridor (a fraction of all, so that moving obstacles is needed), then
   ordinary furniture by class quota. Rejection sampling with a bounded number of tries;
   obstacles that do not fit are left out and the description says so.

The result goes through :func:`snamo.scenario.load.scenario_from_dict`, so every
generated world has passed the same validation as a file loaded from disk.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Callable
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from shapely.geometry import Point, Polygon

from snamo.grid.frame import MAX_CELLS, GridFrame
from snamo.scenario.checks import nice_resolution
from snamo.scenario.load import scenario_from_dict
from snamo.scenario.model import Scenario
from snamo.scenario.schema import FORMAT
from snamo.scenario.write import scenario_to_yaml
from snamo.worldgen.layout import (
    GenerationError,
    Layout,
    Rect,
    Sizing,
    build_layout,
    max_rooms,
)
from snamo.worldgen.objects import (
    CLASSES,
    FIXED_CLASSES,
    MOVABLE_CLASSES,
    PUSH_ONLY_CLASSES,
    Placer,
    ReachGrid,
    class_quota,
    finish,
    rect_points,
    rotate,
    shape,
)

MIN_SIZE = 3.0  #: smallest world side (m)
MAX_SIZE = 1000.0  #: largest world side (m)
REACH_MAX_CELLS = 1_000_000  #: cells of the reachability grid, at most
POSE_MARGIN = 0.25  #: robot disc clearance from walls at the start and goals (m)
DISC_MARGIN = 0.1  #: robot disc clearance from obstacles at the start and goals (m)
REACH_MARGIN = 0.03  #: extra inflation of the reachability grid (m)
CLASS_GIVE_UP = 3  #: obstacles of a class failing in a row before the class is given up

Size = tuple[float, float]


@dataclass(frozen=True)
class WorldOptions:
    """Options of :func:`generate_world` (keyword arguments of the same names).

    ``resolution`` None picks 0.05 m up to 15 m worlds, 0.1 m above (coarser still if
    the grid would be too large). ``corridor`` None adds one when there are at least 4
    rooms and it fits. ``carpets`` None means ``ceil(rooms / 2)``, at most 8.
    ``blocking_fraction`` of the obstacles block doorways and the corridor.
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


def world_name(rooms: int, obstacles: int, size: Size, seed: int, index: int) -> str:
    return f"gen-r{rooms}-o{obstacles}-{_g(size[0])}x{_g(size[1])}-s{seed}-{index}"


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


# --------------------------------------------------------------------------- building


def _taboo_rect(layout: Layout, door_gap: Rect, axis: str, depth: int) -> Rect:
    """The doorway, 0.2 m wider on each side, reaching ``depth`` cm into both rooms."""
    g = door_gap
    if axis == "x":
        r = Rect(g.x0 - depth, g.y0 - 20, g.x1 + depth, g.y1 + 20)
    else:
        r = Rect(g.x0 - 20, g.y0 - depth, g.x1 + 20, g.y1 + depth)
    return r.clip(layout.interior)


def _overlaps(a: Rect, b: Rect) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def _carpets(
    layout: Layout, taken: list[Rect], count: int, rng: np.random.Generator, tries: int
) -> list[Rect]:
    out: list[Rect] = []
    for _ in range(count):
        for _ in range(tries):
            room = layout.rooms[int(rng.integers(len(layout.rooms)))]
            if room.w < 160 or room.h < 160:
                continue
            cw = int(rng.integers(100, min(250, room.w - 60) + 1))
            ch = int(rng.integers(100, min(200, room.h - 60) + 1))
            x0 = int(rng.integers(room.x0 + 30, room.x1 - 30 - cw + 1))
            y0 = int(rng.integers(room.y0 + 30, room.y1 - 30 - ch + 1))
            r = Rect(x0, y0, x0 + cw, y0 + ch)
            if not any(_overlaps(r, t) for t in (*taken, *out)):
                out.append(r)
                break
    return out


def _poses(
    layout: Layout,
    goals: int,
    radius: float,
    doors: list[Polygon],
    rng: np.random.Generator,
    tries: int,
) -> list[tuple[float, float, float]]:
    """Start then goals, (x, y, yaw_deg): clear of walls and doorways, 1 m apart."""
    rooms = layout.rooms
    start_room = int(rng.integers(len(rooms)))
    others = [int(i) for i in rng.permutation(len(rooms)) if i != start_room]
    order = [start_room] + [(others or [start_room])[j % max(1, len(others))] for j in range(goals)]
    keep_out = shapely.union_all([shapely.buffer(d, radius) for d in doors]) if doors else None
    poses: list[tuple[float, float, float]] = []
    for ri in order:
        x0, y0, x1, y1 = rooms[ri].metres()
        m = radius + POSE_MARGIN
        spot: tuple[float, float] | None = None
        for strict in (True, False):
            for _ in range(tries):
                x = round(float(rng.uniform(x0 + m, x1 - m)), 2)
                y = round(float(rng.uniform(y0 + m, y1 - m)), 2)
                if strict and keep_out is not None and keep_out.contains(Point(x, y)):
                    continue
                if any(math.hypot(x - p[0], y - p[1]) < 1.0 for p in poses):
                    continue
                spot = (x, y)
                break
            if spot is not None:
                break
        if spot is None:  # a small, crowded room: its centre is always clear of walls
            spot = (round((x0 + x1) / 2, 2), round((y0 + y1) / 2, 2))
        yaw = float(rng.integers(-179, 181))
        poses.append((spot[0], spot[1], yaw))
    return poses


def _poly(pts: np.ndarray) -> Polygon:
    return Polygon(finish(pts))


def _door_blocker(door_gap: Rect, axis: str, radius: float, rng: np.random.Generator) -> Polygon:
    """A box that leaves less than a robot width of the doorway free."""
    x0, y0, x1, y1 = door_gap.metres()
    d = (y1 - y0) if axis == "x" else (x1 - x0)
    hi = min(1.2, d - 0.06)
    lo = min(hi, max(0.3, d - 2 * radius + 0.1))
    wb, depth = float(rng.uniform(lo, hi)), float(rng.uniform(0.4, 0.9))
    j = max(0.0, (d - wb) / 2 - 0.03)
    cross = float(rng.uniform(-0.1, 0.1))
    along = float(rng.uniform(-j, j))
    if axis == "x":
        pts = rect_points(depth, wb)
        c = ((x0 + x1) / 2 + cross, (y0 + y1) / 2 + along)
    else:
        pts = rect_points(wb, depth)
        c = ((x0 + x1) / 2 + along, (y0 + y1) / 2 + cross)
    return _poly(pts + np.array(c))


def _corridor_blocker(corridor: Rect, radius: float, rng: np.random.Generator) -> Polygon:
    """A box across the corridor leaving (where the sizes allow) less than a robot width."""
    x0, y0, x1, y1 = corridor.metres()
    along_x = corridor.w >= corridor.h
    cw = (y1 - y0) if along_x else (x1 - x0)
    hi = min(1.2, cw - 0.06)
    lo = min(hi, max(0.3, cw - 2 * radius + 0.1))
    across, depth = float(rng.uniform(lo, hi)), float(rng.uniform(0.4, 0.9))
    j = max(0.0, (cw - across) / 2 - 0.03)
    if along_x:
        c = (
            float(rng.uniform(x0 + depth / 2 + 0.05, x1 - depth / 2 - 0.05)),
            (y0 + y1) / 2 + float(rng.uniform(-j, j)),
        )
        pts = rect_points(depth, across)
    else:
        c = (
            (x0 + x1) / 2 + float(rng.uniform(-j, j)),
            float(rng.uniform(y0 + depth / 2 + 0.05, y1 - depth / 2 - 0.05)),
        )
        pts = rect_points(across, depth)
    return _poly(pts + np.array(c))


def _furniture(cls: str, layout: Layout, rng: np.random.Generator) -> Polygon | None:
    """A candidate of class ``cls`` wholly inside a room (chosen by area); None if the
    drawn shape does not fit the drawn room."""
    areas = np.array([r.area for r in layout.rooms], dtype=float)
    room = layout.rooms[int(rng.choice(len(areas), p=areas / areas.sum()))]
    x0, y0, x1, y1 = room.metres()
    pts, yaw = shape(cls, rng)
    gap = 0.03
    if cls == "cabinet":  # against one of the room's walls, long side along it
        side = int(rng.integers(4))
        if side % 2:
            pts = pts[:, ::-1].copy()
    pts = rotate(pts, yaw)
    ex, ey = np.max(np.abs(pts), axis=0)
    if x1 - x0 < 2 * (ex + gap) or y1 - y0 < 2 * (ey + gap):
        return None
    cx = float(rng.uniform(x0 + ex + gap, x1 - ex - gap))
    cy = float(rng.uniform(y0 + ey + gap, y1 - ey - gap))
    if cls == "cabinet":
        if side == 0:
            cy = y0 + ey + gap
        elif side == 1:
            cx = x1 - ex - gap
        elif side == 2:
            cy = y1 - ey - gap
        else:
            cx = x0 + ex + gap
    return _poly(pts + np.array([cx, cy]))


def _reach_resolution(size: Size, resolution: float) -> float:
    res = max(0.05, resolution)
    cells = size[0] * size[1] / (res * res)
    return res if cells <= REACH_MAX_CELLS else math.sqrt(size[0] * size[1] / REACH_MAX_CELLS)


Placed = list[tuple[str, Polygon, bool]]  # class, polygon, blocks a doorway/the corridor


def _place_blockers(
    layout: Layout, placer: Placer, obstacles: int, o: WorldOptions, rng: np.random.Generator
) -> Placed:
    """White-listed boxes in doorways (one each) and across the corridor, about
    ``blocking_fraction`` of all obstacles (at least one when the fraction is positive)."""
    r = o.robot_radius
    n_block = round(o.blocking_fraction * obstacles)
    if o.blocking_fraction > 0 and obstacles > 0 and (layout.doorways or layout.corridor):
        n_block = max(1, n_block)
    n_corr = n_block // 2 if layout.corridor is not None else 0
    n_door = min(n_block - n_corr, len(layout.doorways))
    n_corr = n_block - n_door if layout.corridor is not None else 0
    placed: Placed = []
    for i in rng.permutation(len(layout.doorways)):
        if len(placed) >= n_door:
            break
        d = layout.doorways[int(i)]
        for _ in range(o.max_tries):
            poly = _door_blocker(d.gap, d.axis, r, rng)
            if placer.try_place(poly, doors=False, corridor=False, fixed=False):
                placed.append(("box", poly, True))
                break
    if layout.corridor is not None:
        for _ in range(n_corr):
            for _ in range(o.max_tries):
                poly = _corridor_blocker(layout.corridor, r, rng)
                if placer.try_place(poly, doors=True, corridor=False, fixed=False):
                    placed.append(("box", poly, True))
                    break
    return placed


def _place_furniture(
    layout: Layout, placer: Placer, n: int, o: WorldOptions, rng: np.random.Generator
) -> Placed:
    """``n`` ordinary obstacles by :func:`class_quota`, largest classes first; a class
    is given up after :data:`CLASS_GIVE_UP` obstacles in a row found no place."""
    quota = class_quota(n)
    placed: Placed = []
    for cls in CLASSES:
        fixed = cls not in MOVABLE_CLASSES
        failures = 0
        for _ in range(quota[cls]):
            if failures >= CLASS_GIVE_UP:
                break
            for _ in range(o.max_tries):
                poly = _furniture(cls, layout, rng)
                if poly is not None and placer.try_place(
                    poly, doors=True, corridor=True, fixed=fixed
                ):
                    placed.append((cls, poly, False))
                    failures = 0
                    break
            else:
                failures += 1
    return placed


def build_world(
    rooms: int, obstacles: int, size: Size, seed: int, index: int = 0, **options: Any
) -> GeneratedWorld:
    """Generate world number ``index`` of ``seed``; see the module docstring and
    :class:`WorldOptions` for ``options``. Raises :class:`GenerationError`."""
    o = _options(options)
    size = (float(size[0]), float(size[1]))
    check_request(rooms, obstacles, size, seed, o)
    if index < 0:
        raise GenerationError(f"index must not be negative (got {index})")
    rng = np.random.default_rng((seed, index))
    z = Sizing.for_radius(o.robot_radius)
    wcm, hcm = round(size[0] * 100), round(size[1] * 100)
    corridor = o.corridor
    if corridor is None:
        corridor = rooms >= 4 and rooms <= max_rooms(wcm, hcm, z, corridor=True)
    layout = build_layout(wcm, hcm, rooms, z, rng, corridor, o.second_doorway_p)
    r = o.robot_radius
    resolution = o.resolution if o.resolution is not None else auto_resolution(size)

    # taboo zones
    door_zones = [
        _taboo_rect(layout, d.gap, d.axis, int(rng.integers(50, 101))) for d in layout.doorways
    ]
    n_carpets = o.carpets if o.carpets is not None else min(8, -(-rooms // 2))
    carpets = _carpets(layout, door_zones, n_carpets, rng, o.max_tries)
    door_polys = [Polygon(t.points()) for t in door_zones]

    # robot
    poses = _poses(layout, o.goals, r, door_polys, rng, o.max_tries)
    anchors = [(p[0], p[1]) for p in poses]

    # obstacles
    wall_polys = [Polygon(w.points()) for _, w in layout.walls]
    grid = ReachGrid.build(
        (0.0, 0.0, size[0], size[1]),
        wall_polys,
        _reach_resolution(size, resolution),
        r + REACH_MARGIN,
    )
    discs = [Point(a).buffer(r + DISC_MARGIN, quad_segs=8) for a in anchors]
    corridor_poly = Polygon(layout.corridor.points()) if layout.corridor else None
    placer = Placer(wall_polys, discs, door_polys, corridor_poly, grid, anchors)
    placed = _place_blockers(layout, placer, obstacles, o, rng)
    placed += _place_furniture(layout, placer, obstacles - len(placed), o, rng)

    # ids and the file
    counters: dict[str, int] = {}
    obstacle_entries = []
    blocking: list[str] = []
    for cls, poly, blocks in placed:
        counters[cls] = counters.get(cls, 0) + 1
        oid = f"{cls}_{counters[cls]}"
        if blocks:
            blocking.append(oid)
        pts = [[float(x), float(y)] for x, y in list(poly.exterior.coords)[:-1]]
        obstacle_entries.append(
            {"id": oid, "class": cls, "polygon": pts, "movable": cls not in FIXED_CLASSES}
        )
    placed_by_class = {c: counters.get(c, 0) for c in CLASSES}
    taboo = [{"id": f"door_{i + 1}", "polygon": t.points()} for i, t in enumerate(door_zones)]
    taboo += [{"id": f"carpet_{i + 1}", "polygon": t.points()} for i, t in enumerate(carpets)]
    name = world_name(rooms, obstacles, size, seed, index)
    description = _describe(
        layout, obstacles, placed_by_class, len(blocking), len(carpets), seed, index
    )
    data = {
        "format": FORMAT,
        "name": name,
        "description": description,
        "resolution": resolution,
        "world": {
            "bounds": [0.0, 0.0, size[0], size[1]],
            "walls": [{"id": wid, "polygon": w.points()} for wid, w in layout.walls],
            "obstacles": obstacle_entries,
            "taboo_zones": taboo,
        },
        "robot": {
            "radius": r,
            "start": list(poses[0]),
            "goals": [list(p) for p in poses[1:]],
            "movable_classes": list(MOVABLE_CLASSES),
            "push_only_classes": list(PUSH_ONLY_CLASSES),
            "sensors": {
                "geometric": {"min_range": 0.0, "max_range": 3.0, "fov_deg": 180.0},
                "semantic": {"min_range": 0.0, "max_range": 2.5, "fov_deg": 100.0},
            },
            "knows": "walls",
        },
        "planner": {
            "algorithm": "snamo",
            "push_cost": o.push_cost,
            "time_budget_s": o.time_budget_s,
        },
    }
    scenario = scenario_from_dict(data, source="<generated>")
    return GeneratedWorld(
        scenario, layout, obstacles, placed_by_class, tuple(blocking), len(carpets)
    )


def _describe(
    layout: Layout,
    requested: int,
    placed: dict[str, int],
    n_blocking: int,
    n_carpets: int,
    seed: int,
    index: int,
) -> str:
    n = sum(placed.values())
    by_class = ", ".join(f"{c}: {placed[c]}" for c in CLASSES if placed[c])
    doors = len(layout.doorways)
    text = (
        f"Generated by snamo generate (seed {seed}, world {index}): "
        f"{len(layout.rooms)} room{'s' if len(layout.rooms) != 1 else ''}"
        f"{' and a corridor' if layout.corridor else ''} joined by {doors} "
        f"doorway{'s' if doors != 1 else ''}; {n} obstacle{'s' if n != 1 else ''}"
        f"{f' ({by_class})' if by_class else ''}, {n_blocking} of them blocking doorways or "
        f"the corridor; taboo zones on every doorway and {n_carpets} "
        f"carpet{'s' if n_carpets != 1 else ''}. Boxes and bins may be moved (boxes pushed "
        "only), chairs may not, tables and cabinets are fixed."
    )
    if n < requested:
        text += f" Only {n} of the {requested} requested obstacles could be placed."
    return text


# --------------------------------------------------------------------------- public API


def generate_world(
    rooms: int, obstacles: int, size: Size, seed: int, index: int = 0, **options: Any
) -> Scenario:
    """A validated random scenario; the same arguments give the same scenario.

    ``size`` is ``(width, height)`` in metres (the outer walls are inside it); ``options``
    are the fields of :class:`WorldOptions`. Raises :class:`GenerationError`.
    """
    return build_world(rooms, obstacles, size, seed, index, **options).scenario


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to a temporary file beside ``path``, then rename it over ``path``."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def generate_files(
    rooms: int,
    obstacles: int,
    size: Size,
    seed: int,
    out_dir: str | Path,
    count: int = 1,
    on_world: Callable[[Path, GeneratedWorld], None] | None = None,
    **options: Any,
) -> list[Path]:
    """Write ``count`` worlds (indices ``0..count-1``) as ``out_dir/<name>.yaml``.

    ``on_world(path, world)`` is called after each file is written. Each file is written
    atomically. Raises :class:`GenerationError` for bad parameters (before writing).
    """
    if count < 1:
        raise GenerationError(f"count must be at least 1 (got {count})")
    check_request(rooms, obstacles, (float(size[0]), float(size[1])), seed, _options(options))
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise GenerationError(f"output {out} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for k in range(count):
        world = build_world(rooms, obstacles, size, seed, k, **options)
        path = out / f"{world.scenario.name}.yaml"
        write_atomic(path, scenario_to_yaml(world.scenario))
        paths.append(path)
        if on_world is not None:
            on_world(path, world)
    return paths
