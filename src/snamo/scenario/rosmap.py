"""ROS ``map_server`` occupancy maps (map YAML + PGM/PNG image) as static walls.

Part of the ``snamo/1`` format (the ``world.map`` key): :func:`expand_map` replaces
it by walls before validation. The map YAML and its image are read like every input
file (:func:`snamo.scenario.limits.read_limited`: regular files only, size limits),
and any decoding error of the image is a :class:`~snamo.errors.ScenarioError`.

A ``snamo/1`` file may say ``world.map: path/to/map.yaml`` (relative to the scenario
file's folder); its occupied cells become walls ``map_0``, ``map_1``, ... added to the
file's own, and the world bounds default to the map's extent.

The map YAML (``map_server`` format): ``image``, ``resolution`` (m/cell), ``origin``
``[x, y, yaw]`` (the pose of the lower-left pixel; a non-zero yaw is refused),
``negate``, ``occupied_thresh``, ``free_thresh`` and optionally ``mode`` (``trinary``,
the default, ``scale`` or ``raw``).

Cells are classified by ``map_server``'s rule. A pixel's value ``v`` is the mean of its
colour channels (integer division, alpha ignored); its occupancy probability is
``p = (255 - v) / 255``, or ``v / 255`` with ``negate``; the cell is occupied when
``p > occupied_thresh``, free when ``p < free_thresh`` and unknown otherwise (``scale``
mode classifies the same way). In ``raw`` mode (after ``negate``) ``v`` is the
occupancy in percent: ``p = v / 100`` for ``v <= 100`` and unknown above.

**Unknown cells are walls by default** (``world.map_unknown: occupied``): a robot must
not plan through space nobody has seen. ``map_unknown: free`` treats them as free.

Image row 0 is the northern edge. Occupied cells are merged into axis-aligned
rectangles to keep the wall count small: each image row's runs of occupied cells, and
runs identical in consecutive rows, merge into one rectangle. Every wall covers its
cells exactly (cell edges at ``origin + k * resolution``).
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from snamo.errors import Problem, ScenarioError
from snamo.grid.frame import MAX_CELLS
from snamo.scenario.limits import (
    MAX_MAP_IMAGE_BYTES,
    MAX_MAP_WALLS,
    read_limited,
    read_text_limited,
)
from snamo.scenario.yamlpos import LineMap, load_yaml

Unknown = Literal["occupied", "free"]
_MODES = ("trinary", "scale", "raw")


@dataclass(frozen=True)
class RosMap:
    """A map read from disk: cell classes indexed ``[row, col]``, row 0 the northern edge."""

    yaml_path: Path
    image_path: Path
    resolution: float
    origin: tuple[float, float]
    occupied: np.ndarray  # bool
    unknown: np.ndarray  # bool

    @property
    def height(self) -> int:
        return int(self.occupied.shape[0])

    @property
    def width(self) -> int:
        return int(self.occupied.shape[1])

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        ox, oy = self.origin
        r = self.resolution
        return (ox, oy, _r(ox + self.width * r), _r(oy + self.height * r))

    def wall_mask(self, unknown: Unknown = "occupied") -> np.ndarray:
        return self.occupied | self.unknown if unknown == "occupied" else self.occupied.copy()


def _r(v: float) -> float:
    return round(float(v), 9) + 0.0


def _number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def pixel_values(img: Any, source: str) -> np.ndarray:
    """The ``map_server`` value of each pixel (mean of the colour channels), uint8-range ints."""
    mode = img.mode
    if mode == "P":
        img = img.convert("RGBA")
        mode = "RGBA"
    if mode == "1":
        img = img.convert("L")
        mode = "L"
    a = np.asarray(img)
    if mode == "L":
        return a.astype(np.int64)
    if mode == "LA":
        return a[..., 0].astype(np.int64)
    if mode in ("RGB", "RGBA"):
        return a[..., :3].astype(np.int64).sum(axis=2) // 3
    raise ScenarioError(
        source,
        [
            Problem(
                "image",
                f"unsupported image mode {mode!r}: map_server maps are 8-bit grey or colour "
                "images; save it as an 8-bit PGM or PNG",
            )
        ],
    )


def _image_error(e: Exception) -> str:
    """What went wrong reading a map image, in one line."""
    text = " ".join(str(e).split()) or type(e).__name__
    if "cannot identify image file" in text:
        return "not a PGM, PNG or other image file PIL can read (corrupt header?)"
    return text[:200]


def read_map(path: str | Path) -> RosMap:
    """Read and check a map YAML and its image. Raises :class:`ScenarioError` naming the
    map YAML (or the image) with the line of the bad key."""
    p = Path(path)
    source = str(p)
    text = read_text_limited(p, source, "map file")
    data, lines, problems = load_yaml(text, source)
    if not isinstance(data, dict):
        raise ScenarioError(source, [Problem("", "expected a map_server map YAML (a mapping)")])

    def bad(key: str, msg: str) -> None:
        problems.append(Problem(key, msg, lines.find(key)))

    for key in ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh"):
        if key not in data:
            bad(key, f"missing required key {key!r}")
    image = data.get("image")
    if "image" in data and (not isinstance(image, str) or not image):
        bad("image", f"expected the image file name, got {image!r}")
    res = data.get("resolution")
    if "resolution" in data and not (_number(res) and res > 0):
        bad("resolution", f"resolution must be a positive number of metres per cell, got {res!r}")
    origin = data.get("origin")
    if "origin" in data:
        if not (isinstance(origin, list) and len(origin) in (2, 3) and all(map(_number, origin))):
            bad("origin", f"expected [x, y, yaw], got {origin!r}")
        elif len(origin) == 3 and abs(origin[2]) > 1e-9:
            bad(
                "origin",
                f"origin yaw is {origin[2]!r}: rotated maps are not supported "
                "(rotate the image instead, or give yaw 0)",
            )
    negate = data.get("negate")
    if "negate" in data and negate not in (0, 1):  # also accepts true/false
        bad("negate", f"negate must be 0 or 1, got {negate!r}")
    th: dict[str, float] = {}
    for key in ("occupied_thresh", "free_thresh"):
        v = data.get(key)
        if key in data:
            if _number(v) and 0.0 <= v <= 1.0:
                th[key] = float(v)
            else:
                bad(key, f"{key} must be a number in [0, 1], got {v!r}")
    if len(th) == 2 and th["free_thresh"] > th["occupied_thresh"]:
        bad(
            "free_thresh",
            f"free_thresh ({th['free_thresh']:g}) must not exceed occupied_thresh "
            f"({th['occupied_thresh']:g})",
        )
    mode = data.get("mode", "trinary")
    if mode not in _MODES:
        bad("mode", f"unknown mode {mode!r}; expected one of: {', '.join(_MODES)}")
    if problems:
        raise ScenarioError(source, problems)

    img_path = Path(str(image)).expanduser()
    if not img_path.is_absolute():
        img_path = p.parent / img_path
    from PIL import Image

    try:
        raw = read_limited(img_path, source, "image file", MAX_MAP_IMAGE_BYTES)
    except ScenarioError as e:
        bad("image", e.problems[0].message)
        raise ScenarioError(source, problems) from None
    try:
        with Image.open(io.BytesIO(raw)) as img:
            w, h = img.size
            if w * h > MAX_CELLS:
                bad(
                    "image",
                    f"the image {img_path.name} has {w} x {h} = {w * h:,} pixels, more than the "
                    f"grid-cell budget of {MAX_CELLS:,}",
                )
                raise ScenarioError(source, problems)
            img.load()
            v = pixel_values(img, str(img_path))
    except ScenarioError:
        raise
    except Exception as e:  # PIL decoders raise many types (ValueError, SyntaxError...)
        bad("image", f"cannot read the image {img_path}: {_image_error(e)}")
        raise ScenarioError(source, problems) from None
    if negate:
        v = 255 - v
    occ_t, free_t = th["occupied_thresh"], th["free_thresh"]
    if mode == "raw":
        known = v <= 100
        prob = np.where(known, v / 100.0, 0.0)
    else:
        known = np.ones(v.shape, dtype=bool)
        prob = (255 - v) / 255.0
    occupied = known & (prob > occ_t)
    free = known & (prob < free_t)
    assert isinstance(origin, list) and isinstance(res, int | float)
    return RosMap(
        yaml_path=p,
        image_path=img_path,
        resolution=float(res),
        origin=(float(origin[0]), float(origin[1])),
        occupied=occupied,
        unknown=~(occupied | free),
    )


def rectangles(mask: np.ndarray) -> list[tuple[int, int, int, int]]:
    """Cover the True cells of ``mask`` with disjoint rectangles ``(row0, row1, col0, col1)``
    (half-open): each row's runs, merged with identical runs of the rows below.
    Sorted by (row0, col0)."""
    m = np.asarray(mask, dtype=bool)
    rows = m.shape[0]
    out: list[tuple[int, int, int, int]] = []
    active: dict[tuple[int, int], int] = {}
    pad = np.zeros((rows, 1), dtype=bool)
    edges = np.diff(np.hstack([pad, m, pad]).astype(np.int8), axis=1)
    for r in range(rows):
        starts = np.flatnonzero(edges[r] == 1)
        ends = np.flatnonzero(edges[r] == -1)
        runs = set(zip(starts.tolist(), ends.tolist(), strict=True))
        for key in [k for k in active if k not in runs]:
            out.append((active.pop(key), r, *key))
        for key in runs:
            active.setdefault(key, r)
    out.extend((r0, rows, *key) for key, r0 in active.items())
    out.sort()
    return out


def map_walls(
    m: RosMap, unknown: Unknown = "occupied", prefix: str = "map_"
) -> list[dict[str, Any]]:
    """The map's wall cells as ``snamo/1`` wall entries ``{id, polygon}``."""
    ox, oy = m.origin
    res = m.resolution
    h = m.height
    rects = rectangles(m.wall_mask(unknown))
    if len(rects) > MAX_MAP_WALLS:
        raise ScenarioError(
            str(m.yaml_path),
            [
                Problem(
                    "image",
                    f"the map's occupied cells make {len(rects):,} wall rectangles, more than "
                    f"the limit of {MAX_MAP_WALLS:,} (a noisy map? clean it or raise "
                    "occupied_thresh)",
                )
            ],
        )
    walls = []
    for k, (r0, r1, c0, c1) in enumerate(rects):
        x0, x1 = _r(ox + c0 * res), _r(ox + c1 * res)
        y0, y1 = _r(oy + (h - r1) * res), _r(oy + (h - r0) * res)
        walls.append({"id": f"{prefix}{k}", "polygon": [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]})
    return walls


def expand_map(
    data: Any, base_dir: Path | None, lines: LineMap | None = None
) -> tuple[Any, LineMap, list[Problem]]:
    """Replace ``world.map`` (a ROS map YAML) by the walls of its occupied cells.

    Returns the new data (the input is not modified), its line map (the new walls map
    to the line of ``world.map``) and the problems of the map file, which leave ``data``
    unexpanded. Values of the wrong type are left for the schema to report.
    """
    lines = lines if lines is not None else LineMap()
    world = data.get("world") if isinstance(data, dict) else None
    if not isinstance(world, dict) or world.get("map") is None:
        return data, lines, []
    ref, unknown = world["map"], world.get("map_unknown", "occupied")
    walls = world.get("walls", [])
    walls = [] if walls is None else walls
    if not isinstance(ref, str) or not ref or unknown not in ("occupied", "free"):
        return data, lines, []
    if not isinstance(walls, list):
        return data, lines, []
    p = Path(ref).expanduser()
    if not p.is_absolute():
        p = (base_dir if base_dir is not None else Path.cwd()) / p
    try:
        m = read_map(p)
        new = map_walls(m, unknown)
    except ScenarioError as e:
        world = {**world, "walls": walls}
        text = "; ".join(q.message if not q.path and q.line is None else str(q) for q in e.problems)
        shown = e.source.replace("\x00", "\\0")
        return (
            {**data, "world": world},
            lines,
            [Problem("world.map", f"in the map file {shown}: {text}")],
        )
    out = {k: v for k, v in world.items() if k not in ("map", "map_unknown")}
    out["walls"] = [*walls, *new]
    if world.get("bounds") is None:
        x0, y0, x1, y1 = m.bounds
        for w in walls:
            pts = w.get("polygon") if isinstance(w, dict) else None
            for pt in pts if isinstance(pts, list) else []:
                if (
                    isinstance(pt, list)
                    and len(pt) == 2
                    and all(isinstance(c, int | float) and math.isfinite(c) for c in pt)
                ):
                    x0, y0 = min(x0, pt[0]), min(y0, pt[1])
                    x1, y1 = max(x1, pt[0]), max(y1, pt[1])
        out["bounds"] = [x0, y0, x1, y1]
    lines = LineMap(lines)
    at = lines.get("world.map")
    if at is not None:
        for i in range(len(walls), len(walls) + len(new)):
            lines[f"world.walls[{i}]"] = at
        lines.setdefault("world.bounds", at)
    return {**data, "world": out}, lines, []
