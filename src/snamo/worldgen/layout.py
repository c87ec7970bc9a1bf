"""Room layout of a generated world: rooms, walls and doorways, in integer centimetres.

The interior of a ``W x H`` world (inside 0.2 m outer walls) is cut by a recursive
binary space partition into the requested number of rectangular rooms; each cut is a
wall strip 0.10-0.20 m thick spanning the rectangle it cuts. Optionally the first cut
is a corridor strip (two walls with free space between) along the longer side.
Doorways are opened after the partition, on the parts of each wall that no later wall
abuts, so no wall ever ends inside a doorway. Each cut gets at least one doorway, so
the rooms form a connected graph (every cut connects its two, internally connected,
halves); corridor walls get one doorway per room along them.

Working in whole centimetres keeps the geometry exact and the files short.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

Axis = Literal["x", "y"]

OUTER = 20  #: outer wall thickness (cm)
WALL_MIN = 10  #: interior wall thickness range (cm)
WALL_MAX = 20
CLEAR = 15  #: doorway clearance from wall ends and abutting walls (cm)
SECOND_DOOR_GAP = 100  #: least distance between two doorways of one wall (cm)


class GenerationError(ValueError):
    """The generation request cannot be met (bad parameters, rooms that do not fit)."""


@dataclass(frozen=True, slots=True)
class Rect:
    """Axis-aligned rectangle ``[x0, x1] x [y0, y1]`` in centimetres."""

    x0: int
    y0: int
    x1: int
    y1: int

    @property
    def w(self) -> int:
        return self.x1 - self.x0

    @property
    def h(self) -> int:
        return self.y1 - self.y0

    @property
    def area(self) -> int:
        return self.w * self.h

    def metres(self) -> tuple[float, float, float, float]:
        return (self.x0 / 100, self.y0 / 100, self.x1 / 100, self.y1 / 100)

    def points(self) -> list[list[float]]:
        """Counter-clockwise corners in metres, from the south-west one."""
        x0, y0, x1, y1 = self.metres()
        return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]

    def clip(self, other: Rect) -> Rect:
        return Rect(
            max(self.x0, other.x0),
            max(self.y0, other.y0),
            min(self.x1, other.x1),
            min(self.y1, other.y1),
        )


@dataclass(frozen=True, slots=True)
class Strip:
    """A cut: axis ``x`` is a vertical wall over ``x in [s, s+t]``, ``y in [a, b]``;
    axis ``y`` a horizontal wall over ``y in [s, s+t]``, ``x in [a, b]``."""

    axis: Axis
    s: int
    t: int
    a: int
    b: int
    corridor: bool = False

    def part(self, lo: int, hi: int) -> Rect:
        """The piece of the strip spanning ``[lo, hi]`` along it."""
        if self.axis == "x":
            return Rect(self.s, lo, self.s + self.t, hi)
        return Rect(lo, self.s, hi, self.s + self.t)


@dataclass(frozen=True, slots=True)
class Doorway:
    """A gap of ``width`` cm in strip ``strip``; ``gap`` is the opening in the wall."""

    strip: int
    axis: Axis
    gap: Rect

    @property
    def width(self) -> int:
        return self.gap.h if self.axis == "x" else self.gap.w


@dataclass(frozen=True, slots=True)
class Sizing:
    """Room, doorway and corridor sizes (cm) for a robot of a given radius."""

    min_side: int
    door_min: int
    door_max: int
    corridor_min: int
    corridor_max: int

    @classmethod
    def for_radius(cls, radius: float) -> Sizing:
        d = math.ceil(200 * radius)  # robot diameter, cm
        door_min = max(90, d + 20)
        door_max = max(150, door_min + 40)
        min_side = max(200, door_min + 2 * CLEAR + 60, d + 100)
        corridor_min = max(120, d + 50)
        return cls(min_side, door_min, door_max, corridor_min, max(160, corridor_min + 40))


@dataclass
class Layout:
    """Rooms (excluding the corridor), the corridor, wall strips, doorways and walls."""

    width: int
    height: int
    interior: Rect
    rooms: list[Rect]
    corridor: Rect | None
    strips: list[Strip]
    doorways: list[Doorway] = field(default_factory=list)
    walls: list[tuple[str, Rect]] = field(default_factory=list)


# --------------------------------------------------------------------------- capacity


def _fit(length: int, m: int) -> int:
    """How many rooms of side >= m fit side by side in ``length`` (walls of WALL_MAX)."""
    return max(0, (length + WALL_MAX) // (m + WALL_MAX))


def capacity(w: int, h: int, m: int) -> int:
    """Rooms a ``w x h`` rectangle surely holds (a grid of rooms of side >= m)."""
    return _fit(w, m) * _fit(h, m)


def _need(k: int, other: int, m: int) -> int | None:
    """Least length along the cut axis holding ``k`` rooms, given the other side."""
    rows = _fit(other, m)
    if rows == 0:
        return None
    cols = -(-k // rows)
    return cols * (m + WALL_MAX) - WALL_MAX


def _corridor_split(w: int, h: int, z: Sizing) -> tuple[int, int] | None:
    """Rooms on each side of a corridor along the longer side: the best (n_low, n_high)."""
    long, short = max(w, h), min(w, h)
    cols = _fit(long, z.min_side)
    rest = short - z.corridor_min - 2 * WALL_MAX
    best: tuple[int, int] | None = None
    rows = 1
    while True:
        low = rows * (z.min_side + WALL_MAX) - WALL_MAX
        high_rows = _fit(rest - low, z.min_side)
        if high_rows < 1:
            break
        cand = (cols * rows, cols * high_rows)
        if cols > 0 and (best is None or sum(cand) > sum(best)):
            best = cand
        rows += 1
    return best


def max_rooms(width: int, height: int, z: Sizing, corridor: bool = False) -> int:
    """The most rooms this generator can place in a ``width x height`` cm world."""
    iw, ih = width - 2 * OUTER, height - 2 * OUTER
    if not corridor:
        return capacity(iw, ih, z.min_side)
    split = _corridor_split(iw, ih, z)
    return 0 if split is None else sum(split)


# --------------------------------------------------------------------------- partition


def _split_choices(n: int, rng: np.random.Generator) -> list[int]:
    """Room counts for the first half, the balanced ones first (ties in random order)."""
    cands = [int(c) for c in rng.permutation(np.arange(1, n))]
    return sorted(cands, key=lambda c: abs(2 * c - n))


def _cut(
    rect: Rect, n: int, z: Sizing, rng: np.random.Generator
) -> tuple[Strip, Rect, Rect, int] | None:
    """One BSP cut of ``rect`` holding ``n >= 2`` rooms: (strip, low, high, n_low)."""
    m = z.min_side
    t = int(rng.integers(WALL_MIN, WALL_MAX + 1))
    longer: Axis = "x" if rect.w >= rect.h else "y"
    other: Axis = "y" if longer == "x" else "x"
    axes = [longer, other] if rng.random() < 0.85 else [other, longer]
    for axis in axes:
        start, end = (rect.x0, rect.x1) if axis == "x" else (rect.y0, rect.y1)
        across = rect.h if axis == "x" else rect.w
        length = end - start
        for n1 in _split_choices(n, rng):
            need_lo, need_hi = _need(n1, across, m), _need(n - n1, across, m)
            if need_lo is None or need_hi is None:
                continue
            lo, hi = start + need_lo, end - t - need_hi
            if lo > hi:
                continue
            target = start + round((length - t) * n1 / n)
            jitter = round(0.15 * length)
            wlo, whi = max(lo, target - jitter), min(hi, target + jitter)
            if wlo > whi:
                wlo, whi = lo, hi
            s = int(rng.integers(wlo, whi + 1))
            if axis == "x":
                strip = Strip("x", s, t, rect.y0, rect.y1)
                low, high = (
                    Rect(rect.x0, rect.y0, s, rect.y1),
                    Rect(s + t, rect.y0, rect.x1, rect.y1),
                )
            else:
                strip = Strip("y", s, t, rect.x0, rect.x1)
                low, high = (
                    Rect(rect.x0, rect.y0, rect.x1, s),
                    Rect(rect.x0, s + t, rect.x1, rect.y1),
                )
            return strip, low, high, n1
    return None


def _partition(
    rect: Rect, n: int, z: Sizing, rng: np.random.Generator, strips: list[Strip]
) -> list[Rect]:
    """Cut ``rect`` into ``n`` rooms (iteratively, depth-first); appends the cuts."""
    rooms: list[Rect] = []
    stack = [(rect, n)]
    while stack:
        r, k = stack.pop()
        if k == 1:
            rooms.append(r)
            continue
        cut = _cut(r, k, z, rng)
        if cut is None:  # cannot happen when capacity(r) >= k; see module docstring
            raise GenerationError(
                f"cannot cut a {r.w / 100:g} x {r.h / 100:g} m area into {k} rooms"
            )
        strip, low, high, k1 = cut
        strips.append(strip)
        stack.append((high, k - k1))
        stack.append((low, k1))
    return rooms


def _corridor(
    inner: Rect, rooms: int, z: Sizing, rng: np.random.Generator
) -> tuple[Rect, Strip, Strip, Rect, Rect, int] | None:
    """The first cut as a corridor along the longer side: (corridor, two strips, the
    low and high areas, rooms in the low area); None if it does not fit."""
    m = z.min_side
    horizontal = inner.w >= inner.h  # corridor runs along x
    long_len = inner.w if horizontal else inner.h
    start, end = (inner.y0, inner.y1) if horizontal else (inner.x0, inner.x1)
    t1, t2 = (int(v) for v in rng.integers(WALL_MIN, WALL_MAX + 1, size=2))
    cw = int(rng.integers(z.corridor_min, z.corridor_max + 1))
    for width in (cw, z.corridor_min):
        for n1 in _split_choices(rooms, rng):
            need_lo, need_hi = _need(n1, long_len, m), _need(rooms - n1, long_len, m)
            if need_lo is None or need_hi is None:
                continue
            band = t1 + width + t2
            lo, hi = start + need_lo, end - band - need_hi
            if lo > hi:
                continue
            target = start + round((end - start - band) * n1 / rooms)
            s = int(np.clip(target + rng.integers(-50, 51), lo, hi))
            c0, c1 = s + t1, s + t1 + width
            if horizontal:
                corridor = Rect(inner.x0, c0, inner.x1, c1)
                w1, w2 = (
                    Strip("y", s, t1, inner.x0, inner.x1, True),
                    Strip("y", c1, t2, inner.x0, inner.x1, True),
                )
                low = Rect(inner.x0, inner.y0, inner.x1, s)
                high = Rect(inner.x0, c1 + t2, inner.x1, inner.y1)
            else:
                corridor = Rect(c0, inner.y0, c1, inner.y1)
                w1, w2 = (
                    Strip("x", s, t1, inner.y0, inner.y1, True),
                    Strip("x", c1, t2, inner.y0, inner.y1, True),
                )
                low = Rect(inner.x0, inner.y0, s, inner.y1)
                high = Rect(c1 + t2, inner.y0, inner.x1, inner.y1)
            return corridor, w1, w2, low, high, n1
    return None


# --------------------------------------------------------------------------- doorways


def _subtract(intervals: list[tuple[int, int]], cut: tuple[int, int]) -> list[tuple[int, int]]:
    out = []
    for lo, hi in intervals:
        if cut[1] <= lo or cut[0] >= hi:
            out.append((lo, hi))
            continue
        if cut[0] > lo:
            out.append((lo, cut[0]))
        if cut[1] < hi:
            out.append((cut[1], hi))
    return out


def _free_intervals(i: int, strips: list[Strip]) -> list[tuple[int, int]]:
    """Where along strip ``i`` a doorway may go: away from its ends and from the walls
    abutting either face (with :data:`CLEAR` clearance)."""
    w = strips[i]
    free = [(w.a + CLEAR, w.b - CLEAR)]
    for v in strips:
        if v.axis == w.axis or not (w.a < v.s < w.b):
            continue
        if v.b == w.s or v.a == w.s + w.t:
            free = _subtract(free, (v.s - CLEAR, v.s + v.t + CLEAR))
    return [(lo, hi) for lo, hi in free if hi > lo]


def _door_in(
    interval: tuple[int, int], z: Sizing, rng: np.random.Generator
) -> tuple[int, int] | None:
    lo, hi = interval
    if hi - lo < z.door_min:
        return None
    width = int(rng.integers(z.door_min, min(z.door_max, hi - lo) + 1))
    p = int(rng.integers(lo, hi - width + 1))
    return p, p + width


def _place_doorways(
    strips: list[Strip], z: Sizing, rng: np.random.Generator, second_p: float
) -> list[Doorway]:
    doors: list[Doorway] = []
    for i, w in enumerate(strips):
        free = _free_intervals(i, strips)
        spans: list[tuple[int, int]] = []
        if w.corridor:  # a doorway for every room along the corridor
            for iv in free:
                d = _door_in(iv, z, rng)
                if d is not None:
                    spans.append(d)
        else:
            ok = [iv for iv in free if iv[1] - iv[0] >= z.door_min]
            if not ok:  # cannot happen: see the module docstring
                raise GenerationError("no room for a doorway in a wall")
            weights = np.array([hi - lo for lo, hi in ok], dtype=float)
            iv = ok[int(rng.choice(len(ok), p=weights / weights.sum()))]
            d = _door_in(iv, z, rng)
            assert d is not None
            spans.append(d)
            if rng.random() < second_p:
                rest = _subtract(free, (d[0] - SECOND_DOOR_GAP, d[1] + SECOND_DOOR_GAP))
                rest = [r for r in rest if r[1] - r[0] >= z.door_min]
                if rest:
                    d2 = _door_in(rest[int(rng.integers(len(rest)))], z, rng)
                    if d2 is not None:
                        spans.append(d2)
        for lo, hi in sorted(spans):
            doors.append(Doorway(i, w.axis, w.part(lo, hi)))
    return doors


def _walls(layout: Layout) -> list[tuple[str, Rect]]:
    """Outer walls, then every strip cut into pieces at its doorways."""
    w, h = layout.width, layout.height
    walls = [
        ("wall_south", Rect(0, 0, w, OUTER)),
        ("wall_north", Rect(0, h - OUTER, w, h)),
        ("wall_west", Rect(0, OUTER, OUTER, h - OUTER)),
        ("wall_east", Rect(w - OUTER, OUTER, w, h - OUTER)),
    ]
    for i, strip in enumerate(layout.strips):
        pieces = [(strip.a, strip.b)]
        for d in layout.doorways:
            if d.strip == i:
                g = d.gap
                pieces = _subtract(pieces, (g.y0, g.y1) if strip.axis == "x" else (g.x0, g.x1))
        names = (
            [f"wall_{i + 1}"]
            if len(pieces) == 1
            else [f"wall_{i + 1}{chr(ord('a') + j)}" for j in range(len(pieces))]
        )
        walls.extend(
            (name, strip.part(lo, hi)) for name, (lo, hi) in zip(names, pieces, strict=True)
        )
    return walls


def build_layout(
    width: int,
    height: int,
    rooms: int,
    z: Sizing,
    rng: np.random.Generator,
    corridor: bool,
    second_doorway_p: float = 0.3,
) -> Layout:
    """Partition a ``width x height`` cm world into ``rooms`` rooms (plus a corridor)."""
    inner = Rect(OUTER, OUTER, width - OUTER, height - OUTER)
    strips: list[Strip] = []
    corridor_rect: Rect | None = None
    room_rects: list[Rect]
    if corridor:
        cut = _corridor(inner, rooms, z, rng)
        if cut is None:
            raise GenerationError(
                f"{rooms} rooms and a corridor do not fit in a "
                f"{width / 100:g} x {height / 100:g} m world"
            )
        corridor_rect, w1, w2, low, high, n1 = cut
        strips += [w1, w2]
        room_rects = _partition(low, n1, z, rng, strips)
        room_rects += _partition(high, rooms - n1, z, rng, strips)
    else:
        room_rects = _partition(inner, rooms, z, rng, strips)
    layout = Layout(width, height, inner, room_rects, corridor_rect, strips)
    layout.doorways = _place_doorways(strips, z, rng, second_doorway_p)
    layout.walls = _walls(layout)
    return layout
