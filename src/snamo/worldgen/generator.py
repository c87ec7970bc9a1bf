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
   obstacles that do not fit are left out and the description says so;
5. with ``robots=K`` > 1, robots ``robot_1..robot_{K-1}`` in the finished world, robot
   ``k`` from its own stream ``default_rng((seed, index, k))``: each start and goal
   clear of walls and obstacles, at least :func:`~snamo.worldgen.placement.robot_gap`
   from every pose of the robots before it, reachable from the first robot's start.
   So the world (walls, obstacles, robot_0) does not depend on K, and the robots of
   the K-robot world are the first K of any larger one: a sweep over K compares the
   same world with more robots. K = 1 writes today's ``robot:`` file, byte for byte.
6. with ``humans=H`` > 0, people ``h1..hH`` in the finished world, person ``k`` from
   its own stream (:mod:`snamo.worldgen.people`): the same world with more people.

The result goes through :func:`snamo.scenario.load.scenario_from_dict`, so every
generated world has passed the same validation as a file loaded from disk.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from shapely.geometry import Point, Polygon

from snamo.scenario.load import scenario_from_dict
from snamo.scenario.model import Scenario
from snamo.scenario.schema import FORMAT
from snamo.scenario.write import scenario_to_yaml
from snamo.worldgen.layout import (
    GenerationError,
    Layout,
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
)
from snamo.worldgen.params import (
    CLASS_GIVE_UP,
    DISC_MARGIN,
    MAX_SIZE,
    MIN_SIZE,
    POSE_MARGIN,
    REACH_MARGIN,
    REACH_MAX_CELLS,
    GeneratedWorld,
    Size,
    WorldOptions,
    _options,
    auto_resolution,
    check_request,
    parse_size,
    world_name,
)
from snamo.worldgen.people import add_humans
from snamo.worldgen.placement import (
    Placed,
    _carpets,
    _extra_robot,
    _place_blockers,
    _place_furniture,
    _poses,
    _reach_resolution,
    _taboo_rect,
)

__all__ = [
    "CLASS_GIVE_UP",
    "DISC_MARGIN",
    "MAX_SIZE",
    "MIN_SIZE",
    "POSE_MARGIN",
    "REACH_MARGIN",
    "REACH_MAX_CELLS",
    "GeneratedWorld",
    "Placed",
    "Size",
    "WorldOptions",
    "auto_resolution",
    "build_world",
    "check_request",
    "generate_files",
    "generate_world",
    "parse_size",
    "world_name",
    "write_atomic",
]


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
    name = world_name(rooms, obstacles, size, seed, index, o.robots, o.humans)
    description = _describe(
        layout, obstacles, placed_by_class, len(blocking), len(carpets), seed, index
    )
    fleet = [poses]
    if o.robots > 1:
        fleet += _more_robots(layout, o, door_polys, placer, poses, seed, index, name)
        description += (
            f" {o.robots} robots (robot_0 to robot_{o.robots - 1}, in priority order), "
            f"{o.goals} goal{'s' if o.goals != 1 else ''} each."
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
            "start": list(fleet[0][0]),
            "goals": [list(p) for p in fleet[0][1:]],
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
    if o.robots > 1:
        robot = data.pop("robot")
        planner = data.pop("planner")
        data["robots"] = [
            {"id": f"robot_{k}", **robot, "start": list(p[0]), "goals": [list(g) for g in p[1:]]}
            for k, p in enumerate(fleet)
        ]
        data["planner"] = planner
    if o.humans > 0:
        data["humans"] = add_humans(
            data, o.humans, seed, index, _reach_resolution(size, resolution)
        )
        data["description"] += (
            f" {o.humans} {'person' if o.humans == 1 else 'people'} (h1 to h{o.humans}) "
            "walking routes through the doors or standing."
        )
    scenario = scenario_from_dict(data, source="<generated>")
    return GeneratedWorld(
        scenario, layout, obstacles, placed_by_class, tuple(blocking), len(carpets)
    )


def _more_robots(
    layout: Layout,
    o: WorldOptions,
    doors: list[Polygon],
    placer: Placer,
    first: list[tuple[float, float, float]],
    seed: int,
    index: int,
    name: str,
) -> list[list[tuple[float, float, float]]]:
    """The poses (start, then goals) of robots 1..K-1; raises if one does not fit."""
    labels = placer.components()
    home = int(labels[placer.grid.cell((first[0][0], first[0][1]))])
    taken = [(p[0], p[1]) for p in first]
    out = []
    for k in range(1, o.robots):
        rng = np.random.default_rng((seed, index, k))
        poses = _extra_robot(
            layout, o.goals, o.robot_radius, doors, placer, labels, home, taken, rng, o.max_tries
        )
        if poses is None:
            raise GenerationError(
                f"{name}: robot {k + 1} of {o.robots} does not fit (no free start or goal "
                "clear of the obstacles and the other robots); use a larger --size, or fewer "
                "--robots, --goals or --obstacles"
            )
        out.append(poses)
        taken += [(p[0], p[1]) for p in poses]
    return out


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
    robots: int | Sequence[int] = 1,
    humans: int | Sequence[int] = 0,
    **options: Any,
) -> list[Path]:
    """Write ``count`` worlds (indices ``0..count-1``) as ``out_dir/<name>.yaml``.

    ``robots`` is a robot count, or several (``[1, 2, 4]``): then each world is written
    once per count, the same world with more robots (names end in ``-<K>robots``);
    ``humans`` likewise, people per world (names end in ``-<H>people`` when H > 0).
    ``on_world(path, world)`` is called after each file is written. Each file is written
    atomically. Raises :class:`GenerationError` for bad parameters (before writing).
    """
    if count < 1:
        raise GenerationError(f"count must be at least 1 (got {count})")
    counts = [robots] if isinstance(robots, int) else list(dict.fromkeys(robots))
    if not counts:
        raise GenerationError("robots: give at least one robot count")
    people = [humans] if isinstance(humans, int) else list(dict.fromkeys(humans))
    if not people:
        raise GenerationError("humans: give at least one count of people")
    for k in counts:
        for h in people:
            o = _options({**options, "robots": k, "humans": h})
            check_request(rooms, obstacles, (float(size[0]), float(size[1])), seed, o)
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise GenerationError(f"output {out} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for i in range(count):
        for k in counts:
            for h in people:
                world = build_world(rooms, obstacles, size, seed, i, robots=k, humans=h, **options)
                path = out / f"{world.scenario.name}.yaml"
                write_atomic(path, scenario_to_yaml(world.scenario))
                paths.append(path)
                if on_world is not None:
                    on_world(path, world)
    return paths
