"""Import the Inkscape SVG scenarios of namosim (Chroma-CITI/namosim, 2025) as ``snamo/1``.

The format, as namosim's ``World.load_from_svg`` reads it (and the shared README):

* the root ``viewBox`` is in centimetres, y pointing down. World coordinates are
  ``x = (x_svg - min_x) / 100`` and ``y = (min_y + height - y_svg) / 100`` (metres,
  y up), after the ``transform`` attributes of the element and its ancestors.
* shape elements (``<path>``, and also ``<rect>``, ``<circle>``, ``<ellipse>``,
  ``<polygon>``, ``<polyline>``) with ``type="wall"`` are static walls, with
  ``type="movable"`` movable obstacles of class ``movable``. A ``type`` attribute in
  a namespace whose URI contains ``namo`` (``namo:type="movable"``) counts too
  (namosim itself drops such attributes; ``1_robot_2_goals.svg`` uses one for its box).
* ``<namo_config cell_size_cm=..>`` -> ``resolution``; its one ``<agent agent_id=..>``
  names the robot's shape, its ``<goal goal_id=..>`` children the goals, in order.
  ``<parameters push_only="true">`` of the agent's behaviour makes ``movable`` push-only.
* the robot's start and each goal are the area centroids of their shapes; the robot
  radius is the shape's circumscribed radius about that centroid (namosim makes the
  robot a circle of that radius). An optional ``angle`` attribute on the robot or goal
  element is its yaw in degrees. **Angle convention:** namosim puts the attribute
  unchanged into its y-up world pose (it flips the geometry, not the angle), so the
  angle is read as a world yaw, counter-clockwise from +x, *not* negated. None of the
  shared files carries one; transforms do not rotate it.

Path data is parsed here (every command of SVG 1.1: M L H V Z C S Q T A, absolute and
relative, implicit repeats); curves are flattened to polylines within
:data:`FLATTEN_TOL_M` of the true curve; ``matrix``, ``translate``, ``scale``,
``rotate``, ``skewX`` and ``skewY`` transforms are applied. Anything else is refused
naming the element.

These files cannot express taboo zones, classes or sensors: the world is fully known
(``knows: everything``), sensors are the defaults, and every obstacle is of the one
white-listed class ``movable``. The planner stays the default ``snamo``; with no taboo
zones and everything white-listed it plans as NAMO does.

Movable obstacles must be convex in ``snamo/1``: a concave one is refused naming the
element, unless ``convexify=True`` replaces it by its convex hull (with a warning).
"""

from __future__ import annotations

import math
import re
import xml.parsers.expat
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import shapely
from shapely.geometry import Point, Polygon

from snamo.errors import Problem, ScenarioError
from snamo.importers._common import Converted, PathMap, fmt
from snamo.scenario.checks import polygon_problems

Pt = tuple[float, float]
#: Affine map ``(a, b, c, d, e, f)``: ``x' = a x + c y + e``, ``y' = b x + d y + f`` (SVG order).
Affine = tuple[float, float, float, float, float, float]
IDENTITY: Affine = (1.0, 0.0, 0.0, 1.0, 0.0, 0.0)

#: Largest distance (metres) between a curve and the polyline replacing it.
FLATTEN_TOL_M = 1e-3
#: Concavity (metres) below which an obstacle outline counts as convex (flattening noise).
CONVEX_TOL_M = 1e-6
_SVG_UNITS_PER_M = 100.0
_MAX_SEGMENTS = 4096
_SHAPES = ("path", "rect", "circle", "ellipse", "polygon", "polyline", "line")
_NOT_RENDERED = (
    "defs",
    "metadata",
    "namedview",
    "clipPath",
    "mask",
    "pattern",
    "symbol",
    "marker",
    "title",
    "desc",
    "style",
    "script",
)


class SvgError(ValueError):
    """Something in an SVG attribute cannot be read (message without the element)."""


# --------------------------------------------------------------------------- XML tree


@dataclass(eq=False)
class Element:
    """An XML element: local tag name, attributes (``{uri}name`` when namespaced), line."""

    tag: str
    attrs: dict[str, str]
    line: int
    parent: Element | None = None
    children: list[Element] = field(default_factory=list)

    def iter(self) -> Iterator[Element]:
        yield self
        for c in self.children:
            yield from c.iter()

    def label(self) -> str:
        ident = self.attrs.get("id")
        return f"{self.tag}#{ident}" if ident else f"<{self.tag}> (line {self.line})"


def _split_name(name: str) -> tuple[str, str]:
    uri, sep, local = name.rpartition(" ")
    return (uri, local) if sep else ("", name)


def parse_xml(data: bytes, source: str) -> Element:
    """Parse an XML document into :class:`Element` nodes (namespaces resolved)."""
    parser = xml.parsers.expat.ParserCreate(namespace_separator=" ")
    parser.SetParamEntityParsing(xml.parsers.expat.XML_PARAM_ENTITY_PARSING_NEVER)
    stack: list[Element] = []
    root: list[Element] = []

    def start(name: str, attrs: dict[str, str]) -> None:
        _, tag = _split_name(name)
        out = {}
        for k, v in attrs.items():
            uri, local = _split_name(k)
            out[f"{{{uri}}}{local}" if uri else local] = v
        el = Element(tag, out, parser.CurrentLineNumber, stack[-1] if stack else None)
        if stack:
            stack[-1].children.append(el)
        else:
            root.append(el)
        stack.append(el)

    def end(name: str) -> None:
        stack.pop()

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    try:
        parser.Parse(data, True)
    except xml.parsers.expat.ExpatError as e:
        msg = xml.parsers.expat.ErrorString(e.code)
        raise ScenarioError(
            source, [Problem("", f"not a well-formed XML (SVG) file: {msg}", e.lineno)]
        ) from None
    if not root:
        raise ScenarioError(source, [Problem("", "the file has no XML element")])
    return root[0]


# --------------------------------------------------------------------------- path data

_COMMANDS = "MmLlHhVvZzCcSsQqTtAa"
_NUM_RE = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_SEP = " \t\r\n\f,"


@dataclass(frozen=True)
class Subpath:
    """One subpath of path data, flattened: its points and whether it was closed (Z)."""

    points: tuple[Pt, ...]
    closed: bool


class _Scanner:
    def __init__(self, text: str) -> None:
        self.s = text
        self.i = 0

    def skip(self) -> None:
        while self.i < len(self.s) and self.s[self.i] in _SEP:
            self.i += 1

    def done(self) -> bool:
        self.skip()
        return self.i >= len(self.s)

    def where(self) -> str:
        if self.i >= len(self.s):
            return "at the end of the path data"
        return f"at character {self.i + 1} ({self.s[self.i : self.i + 12]!r})"

    def number(self) -> float:
        self.skip()
        m = _NUM_RE.match(self.s, self.i)
        if not m:
            raise SvgError(f"expected a number {self.where()}")
        self.i = m.end()
        return float(m.group(0))

    def flag(self) -> bool:
        self.skip()
        if self.i < len(self.s) and self.s[self.i] in "01":
            self.i += 1
            return self.s[self.i - 1] == "1"
        raise SvgError(f"expected an arc flag (0 or 1) {self.where()}")


def _segments(extent: float, tol: float) -> int:
    """Chord count for a curve whose second-derivative bound is ``extent`` (uniform steps)."""
    if extent <= 0.0:
        return 1
    return max(1, min(_MAX_SEGMENTS, math.ceil(math.sqrt(extent / (8.0 * tol)))))


def cubic_points(p0: Pt, p1: Pt, p2: Pt, p3: Pt, tol: float) -> list[Pt]:
    """Points of a cubic Bézier after ``p0``, within ``tol`` of the curve (ends exact)."""
    ax, ay = p0[0] - 2 * p1[0] + p2[0], p0[1] - 2 * p1[1] + p2[1]
    bx, by = p1[0] - 2 * p2[0] + p3[0], p1[1] - 2 * p2[1] + p3[1]
    n = _segments(6.0 * max(math.hypot(ax, ay), math.hypot(bx, by)), tol)
    out = []
    for k in range(1, n):
        t = k / n
        u = 1.0 - t
        w0, w1, w2, w3 = u * u * u, 3 * u * u * t, 3 * u * t * t, t * t * t
        out.append(
            (
                w0 * p0[0] + w1 * p1[0] + w2 * p2[0] + w3 * p3[0],
                w0 * p0[1] + w1 * p1[1] + w2 * p2[1] + w3 * p3[1],
            )
        )
    out.append(p3)
    return out


def quadratic_points(p0: Pt, p1: Pt, p2: Pt, tol: float) -> list[Pt]:
    """Points of a quadratic Bézier after ``p0``, within ``tol`` of the curve."""
    ax, ay = p0[0] - 2 * p1[0] + p2[0], p0[1] - 2 * p1[1] + p2[1]
    n = _segments(2.0 * math.hypot(ax, ay), tol)
    out = []
    for k in range(1, n):
        t = k / n
        u = 1.0 - t
        out.append(
            (
                u * u * p0[0] + 2 * u * t * p1[0] + t * t * p2[0],
                u * u * p0[1] + 2 * u * t * p1[1] + t * t * p2[1],
            )
        )
    out.append(p2)
    return out


def arc_points(
    p0: Pt, rx: float, ry: float, phi_deg: float, large: bool, sweep: bool, p1: Pt, tol: float
) -> list[Pt]:
    """Points of an SVG elliptical arc after ``p0`` (SVG 1.1 appendix F.6.5/F.6.6)."""
    if p0 == p1:
        return []
    rx, ry = abs(rx), abs(ry)
    if rx == 0.0 or ry == 0.0:
        return [p1]
    phi = math.radians(phi_deg)
    cp, sp = math.cos(phi), math.sin(phi)
    dx2, dy2 = (p0[0] - p1[0]) / 2.0, (p0[1] - p1[1]) / 2.0
    x1p = cp * dx2 + sp * dy2
    y1p = -sp * dx2 + cp * dy2
    lam = (x1p / rx) ** 2 + (y1p / ry) ** 2
    if lam > 1.0:
        s = math.sqrt(lam)
        rx, ry = rx * s, ry * s
    num = (rx * ry) ** 2 - (rx * y1p) ** 2 - (ry * x1p) ** 2
    den = (rx * y1p) ** 2 + (ry * x1p) ** 2
    coef = math.sqrt(max(0.0, num / den)) if den > 0.0 else 0.0
    if large == sweep:
        coef = -coef
    cxp, cyp = coef * rx * y1p / ry, -coef * ry * x1p / rx
    cx = cp * cxp - sp * cyp + (p0[0] + p1[0]) / 2.0
    cy = sp * cxp + cp * cyp + (p0[1] + p1[1]) / 2.0
    ux, uy = (x1p - cxp) / rx, (y1p - cyp) / ry
    vx, vy = (-x1p - cxp) / rx, (-y1p - cyp) / ry
    theta1 = math.atan2(uy, ux)
    dtheta = math.atan2(ux * vy - uy * vx, ux * vx + uy * vy)
    if not sweep and dtheta > 0.0:
        dtheta -= 2.0 * math.pi
    elif sweep and dtheta < 0.0:
        dtheta += 2.0 * math.pi
    r = max(rx, ry)
    step = 2.0 * math.acos(max(-1.0, 1.0 - tol / r)) if tol < r else math.pi / 2.0
    n = max(1, min(_MAX_SEGMENTS, math.ceil(abs(dtheta) / min(step, math.pi / 2.0))))
    out = []
    for k in range(1, n):
        a = theta1 + dtheta * k / n
        ca, sa = math.cos(a), math.sin(a)
        out.append((cx + rx * cp * ca - ry * sp * sa, cy + rx * sp * ca + ry * cp * sa))
    out.append(p1)
    return out


def parse_path(d: str, tol: float = 0.1) -> list[Subpath]:
    """Parse SVG path data into flattened subpaths (curves within ``tol``, same units).

    Raises :class:`SvgError` on malformed data. A subpath of a lone moveto is dropped.
    """
    sc = _Scanner(d)
    subs: list[Subpath] = []
    pts: list[Pt] | None = None
    cur: Pt = (0.0, 0.0)
    start: Pt = (0.0, 0.0)
    cmd: str | None = None
    moved = False
    last_c: Pt | None = None  # second control point of a previous C/S
    last_q: Pt | None = None  # control point of a previous Q/T

    def flush(closed: bool) -> None:
        nonlocal pts
        if pts is not None and len(pts) > 1:
            subs.append(Subpath(tuple(pts), closed))
        pts = None

    def draw(new: list[Pt]) -> None:
        nonlocal pts, cur
        if pts is None:  # drawing after Z without M starts at the subpath's start
            pts = [cur]
        pts.extend(new)
        if new:
            cur = new[-1]

    while not sc.done():
        ch = sc.s[sc.i]
        if ch in _COMMANDS:
            cmd = ch
            sc.i += 1
        elif cmd is None:
            raise SvgError(f"path data must start with a moveto command (M or m), {sc.where()}")
        elif cmd in "Zz":
            raise SvgError(f"unexpected {sc.where()} after a closepath command (Z)")
        assert cmd is not None
        up = cmd.upper()
        if not moved and up != "M":
            raise SvgError(f"path data must start with a moveto command (M or m), not {cmd!r}")
        moved = True
        rel = cmd.islower()
        ox, oy = cur if rel else (0.0, 0.0)
        was_c, was_q = last_c, last_q
        last_c = last_q = None
        if up == "Z":
            if pts is not None:
                flush(True)
            cur = start
            continue
        if up == "M":
            x, y = sc.number() + ox, sc.number() + oy
            flush(False)
            pts = [(x, y)]
            cur = start = (x, y)
            cmd = "l" if rel else "L"  # extra coordinate pairs are implicit lineto
        elif up == "L":
            draw([(sc.number() + ox, sc.number() + oy)])
        elif up == "H":
            draw([(sc.number() + ox, cur[1])])
        elif up == "V":
            draw([(cur[0], sc.number() + oy)])
        elif up == "C":
            c1 = (sc.number() + ox, sc.number() + oy)
            c2 = (sc.number() + ox, sc.number() + oy)
            end = (sc.number() + ox, sc.number() + oy)
            draw(cubic_points(cur, c1, c2, end, tol))
            last_c = c2
        elif up == "S":
            c1 = (2 * cur[0] - was_c[0], 2 * cur[1] - was_c[1]) if was_c else cur
            c2 = (sc.number() + ox, sc.number() + oy)
            end = (sc.number() + ox, sc.number() + oy)
            draw(cubic_points(cur, c1, c2, end, tol))
            last_c = c2
        elif up == "Q":
            c = (sc.number() + ox, sc.number() + oy)
            end = (sc.number() + ox, sc.number() + oy)
            draw(quadratic_points(cur, c, end, tol))
            last_q = c
        elif up == "T":
            c = (2 * cur[0] - was_q[0], 2 * cur[1] - was_q[1]) if was_q else cur
            end = (sc.number() + ox, sc.number() + oy)
            draw(quadratic_points(cur, c, end, tol))
            last_q = c
        elif up == "A":
            rx, ry, phi = sc.number(), sc.number(), sc.number()
            large, sweep = sc.flag(), sc.flag()
            end = (sc.number() + ox, sc.number() + oy)
            p0 = cur
            draw(arc_points(p0, rx, ry, phi, large, sweep, end, tol) or [end])
    flush(False)
    return subs


# --------------------------------------------------------------------------- transforms

_TF_RE = re.compile(r"\s*([A-Za-z]+)\s*\(([^()]*)\)\s*,?")


def compose(m1: Affine, m2: Affine) -> Affine:
    """``m1 @ m2``: apply ``m2`` first, then ``m1``."""
    a1, b1, c1, d1, e1, f1 = m1
    a2, b2, c2, d2, e2, f2 = m2
    return (
        a1 * a2 + c1 * b2,
        b1 * a2 + d1 * b2,
        a1 * c2 + c1 * d2,
        b1 * c2 + d1 * d2,
        a1 * e2 + c1 * f2 + e1,
        b1 * e2 + d1 * f2 + f1,
    )


def apply(m: Affine, pts: tuple[Pt, ...] | list[Pt]) -> list[Pt]:
    a, b, c, d, e, f = m
    return [(a * x + c * y + e, b * x + d * y + f) for x, y in pts]


def max_scale(m: Affine) -> float:
    """Largest singular value of the linear part of ``m``."""
    a, b, c, d = m[:4]
    fro = a * a + b * b + c * c + d * d
    det = a * d - b * c
    return math.sqrt(max(0.0, (fro + math.sqrt(max(0.0, fro * fro - 4 * det * det))) / 2.0))


def parse_transform(text: str) -> Affine:
    """An SVG ``transform`` attribute as one affine map. Raises :class:`SvgError`."""
    m = IDENTITY
    pos = 0
    while text[pos:].strip():
        mm = _TF_RE.match(text, pos)
        if not mm:
            raise SvgError(f"cannot read the transform {text[pos:].strip()!r}")
        name, raw = mm.group(1), mm.group(2)
        parts = [p for p in re.split(r"[\s,]+", raw.strip()) if p]
        if not all(_NUM_RE.fullmatch(p) for p in parts):
            raise SvgError(f"the transform {mm.group(0).strip()!r} has a non-numeric argument")
        v = [float(p) for p in parts]
        n = len(v)
        t: Affine
        if name == "matrix" and n == 6:
            t = (v[0], v[1], v[2], v[3], v[4], v[5])
        elif name == "translate" and n in (1, 2):
            t = (1.0, 0.0, 0.0, 1.0, v[0], v[1] if n == 2 else 0.0)
        elif name == "scale" and n in (1, 2):
            t = (v[0], 0.0, 0.0, v[1] if n == 2 else v[0], 0.0, 0.0)
        elif name == "rotate" and n in (1, 3):
            ca, sa = math.cos(math.radians(v[0])), math.sin(math.radians(v[0]))
            t = (ca, sa, -sa, ca, 0.0, 0.0)
            if n == 3:
                cx, cy = v[1], v[2]
                t = compose(compose((1.0, 0.0, 0.0, 1.0, cx, cy), t), (1, 0, 0, 1, -cx, -cy))
        elif name == "skewX" and n == 1:
            t = (1.0, 0.0, math.tan(math.radians(v[0])), 1.0, 0.0, 0.0)
        elif name == "skewY" and n == 1:
            t = (1.0, math.tan(math.radians(v[0])), 0.0, 1.0, 0.0, 0.0)
        else:
            known = name in ("matrix", "translate", "scale", "rotate", "skewX", "skewY")
            why = "wrong number of arguments in" if known else "unsupported transform"
            raise SvgError(
                f"{why} {mm.group(0).strip().rstrip(',')!r} (supported: matrix(a b c d e f), "
                "translate(x [y]), scale(x [y]), rotate(a [cx cy]), skewX(a), skewY(a))"
            )
        m = compose(m, t)
        pos = mm.end()
    return m


def element_ctm(el: Element) -> Affine:
    """The composed transform of ``el`` and its ancestors. Raises :class:`SvgError`
    naming the element whose ``transform`` cannot be read."""
    chain = []
    e: Element | None = el
    while e is not None:
        chain.append(e)
        e = e.parent
    m = IDENTITY
    for node in reversed(chain):
        text = node.attrs.get("transform")
        if text is None:
            continue
        try:
            m = compose(m, parse_transform(text))
        except SvgError as err:
            where = "" if node is el else f" of its ancestor {node.label()}"
            raise SvgError(f"transform{where}: {err}") from None
    if abs(m[0] * m[3] - m[1] * m[2]) < 1e-12:
        raise SvgError("its transform is degenerate (it flattens the shape)")
    return m


# --------------------------------------------------------------------------- shapes

_LENGTH_RE = re.compile(r"\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*(px)?\s*")


def _length(el: Element, name: str, default: float | None = None) -> float:
    raw = el.attrs.get(name)
    if raw is None:
        if default is None:
            raise SvgError(f"missing attribute {name!r}")
        return default
    m = _LENGTH_RE.fullmatch(raw)
    if not m:
        raise SvgError(f"attribute {name}={raw!r} is not a plain number (units are not supported)")
    return float(m.group(1))


def _points_attr(raw: str) -> list[Pt]:
    parts = [p for p in re.split(r"[\s,]+", raw.strip()) if p]
    if len(parts) % 2 or not all(_NUM_RE.fullmatch(p) for p in parts):
        raise SvgError(f"cannot read the points {raw[:40]!r}")
    v = [float(p) for p in parts]
    return list(zip(v[0::2], v[1::2], strict=True))


def shape_subpaths(el: Element, tol: float) -> list[Subpath]:
    """The element's outline in its own user units (before transforms)."""
    tag = el.tag
    if tag == "path":
        d = el.attrs.get("d")
        if d is None:
            raise SvgError("the path has no 'd' attribute")
        return parse_path(d, tol)
    if tag in ("polygon", "polyline"):
        pts = _points_attr(el.attrs.get("points", ""))
        return [Subpath(tuple(pts), tag == "polygon")] if len(pts) > 1 else []
    if tag == "line":
        a = (_length(el, "x1", 0.0), _length(el, "y1", 0.0))
        b = (_length(el, "x2", 0.0), _length(el, "y2", 0.0))
        return [Subpath((a, b), False)]
    if tag == "rect":
        x, y = _length(el, "x", 0.0), _length(el, "y", 0.0)
        w, h = _length(el, "width"), _length(el, "height")
        if w <= 0 or h <= 0:
            raise SvgError(f"the rectangle has no area (width {w:g}, height {h:g})")
        rx_raw, ry_raw = el.attrs.get("rx"), el.attrs.get("ry")
        rx = _length(el, "rx") if rx_raw is not None else None
        ry = _length(el, "ry") if ry_raw is not None else None
        rx = rx if rx is not None else ry
        ry = ry if ry is not None else rx
        if not rx or not ry or rx <= 0 or ry <= 0:
            return [Subpath(((x, y), (x + w, y), (x + w, y + h), (x, y + h)), True)]
        rx, ry = min(rx, w / 2), min(ry, h / 2)
        d = (
            f"M {x + rx},{y} H {x + w - rx} A {rx},{ry} 0 0 1 {x + w},{y + ry} "
            f"V {y + h - ry} A {rx},{ry} 0 0 1 {x + w - rx},{y + h} H {x + rx} "
            f"A {rx},{ry} 0 0 1 {x},{y + h - ry} V {y + ry} A {rx},{ry} 0 0 1 {x + rx},{y} Z"
        )
        return parse_path(d, tol)
    if tag in ("circle", "ellipse"):
        cx, cy = _length(el, "cx", 0.0), _length(el, "cy", 0.0)
        if tag == "circle":
            rx = ry = _length(el, "r")
        else:
            rx, ry = _length(el, "rx"), _length(el, "ry")
        if rx <= 0 or ry <= 0:
            raise SvgError(f"the {tag} has no area (radius {rx:g} x {ry:g})")
        d = (
            f"M {cx + rx},{cy} A {rx},{ry} 0 0 1 {cx},{cy + ry} A {rx},{ry} 0 0 1 {cx - rx},{cy} "
            f"A {rx},{ry} 0 0 1 {cx},{cy - ry} A {rx},{ry} 0 0 1 {cx + rx},{cy} Z"
        )
        return parse_path(d, tol)
    raise SvgError(f"<{tag}> is not a shape element (use a path)")


# --------------------------------------------------------------------------- the importer


def _namo_type(el: Element) -> str | None:
    t = el.attrs.get("type")
    if t is not None:
        return t
    for k, v in el.attrs.items():
        if k.startswith("{") and k.endswith("}type") and "namo" in k[1:-5].lower():
            return v
    return None


def _rendered(root: Element) -> Iterator[Element]:
    """Elements in document order, skipping subtrees that are never drawn."""
    stack = [root]
    while stack:
        el = stack.pop()
        if el.tag in _NOT_RENDERED or el.tag == "namo_config":
            continue
        yield el
        stack.extend(reversed(el.children))


def _clean(points: list[Pt]) -> list[Pt]:
    """Round to 1e-9 m and drop repeated consecutive points (and a closing repeat)."""
    out: list[Pt] = []
    for x, y in points:
        p = (round(x, 9) + 0.0, round(y, 9) + 0.0)
        if not out or math.dist(p, out[-1]) > 1e-9:
            out.append(p)
    while len(out) > 1 and math.dist(out[0], out[-1]) <= 1e-9:
        out.pop()
    return out


def _concavity(points: list[Pt]) -> tuple[float, Pt | None, list[Pt]]:
    """(deepest concavity in metres, where, the hull vertices in the outline's order)."""
    hull = shapely.convex_hull(shapely.MultiPoint(points))
    if not isinstance(hull, Polygon):
        return (0.0, None, points)
    ring = hull.exterior
    hull_set = {(float(x), float(y)) for x, y in ring.coords}
    depth, at = 0.0, None
    for p in points:
        if p not in hull_set:
            dd = float(ring.distance(Point(p)))
            if dd > depth:
                depth, at = dd, p
    return (depth, at, [p for p in points if p in hull_set])


@dataclass
class _Shape:
    el: Element
    parts: list[list[Pt]]  # world-coordinate rings (>= 3 points each)


class _Reader:
    def __init__(self, path: Path, root: Element) -> None:
        self.path = path
        self.root = root
        self.problems: list[Problem] = []
        self.warnings: list[str] = []
        self.to_world: Affine = IDENTITY

    def problem(self, el: Element | None, msg: str, where: str | None = None) -> None:
        path = where if where is not None else (el.label() if el is not None else "")
        self.problems.append(Problem(path, msg, el.line if el is not None else None))

    def world_rings(self, el: Element) -> list[list[Pt]] | None:
        """The element's subpaths in world metres, or None (problem recorded)."""
        try:
            ctm = compose(self.to_world, element_ctm(el))
            tol = FLATTEN_TOL_M / max(max_scale(ctm), 1e-300)
            subs = shape_subpaths(el, tol)
        except SvgError as e:
            self.problem(el, str(e))
            return None
        return [_clean(apply(ctm, s.points)) for s in subs]

    def area_parts(self, el: Element, what: str) -> list[list[Pt]] | None:
        rings = self.world_rings(el)
        if rings is None:
            return None
        parts = [r for r in rings if len(r) >= 3]
        if not parts:
            self.problem(el, f"the {what}'s outline has no area (fewer than 3 distinct points)")
            return None
        return parts


def _viewbox(reader: _Reader) -> tuple[float, float, float, float] | None:
    root = reader.root
    raw = root.attrs.get("viewBox")
    if raw is None:
        reader.problem(
            root, "the <svg> has no viewBox; namosim scenarios give it in centimetres", "svg"
        )
        return None
    parts = [p for p in re.split(r"[\s,]+", raw.strip()) if p]
    if len(parts) != 4 or not all(_NUM_RE.fullmatch(p) for p in parts):
        reader.problem(root, f"viewBox {raw!r} is not 4 numbers", "svg.viewBox")
        return None
    x, y, w, h = (float(p) for p in parts)
    if w <= 0 or h <= 0:
        reader.problem(root, f"viewBox {raw!r} has no area", "svg.viewBox")
        return None
    return (x, y, w, h)


def _float_attr(reader: _Reader, el: Element, name: str, where: str) -> float | None:
    raw = el.attrs.get(name)
    if raw is None:
        return None
    try:
        v = float(raw)
    except ValueError:
        v = math.nan
    if not math.isfinite(v):
        reader.problem(el, f"{name}={raw!r} is not a number", where)
        return None
    return v


def convert(path: Path, *, convexify: bool = False) -> Converted:
    """Read a namosim SVG scenario into an (unvalidated) ``snamo/1`` dict.

    Raises :class:`ScenarioError` listing every problem of the file it can see.
    """
    source = str(path)
    try:
        data = Path(path).read_bytes()
    except OSError as e:
        raise ScenarioError(source, [Problem("", f"cannot read the file: {e.strerror}")]) from None
    root = parse_xml(data, source)
    r = _Reader(Path(path), root)
    if root.tag != "svg":
        raise ScenarioError(source, [Problem("", f"the root element is <{root.tag}>, not <svg>")])
    vb = _viewbox(r)
    if vb is not None:
        mx, my, _, h = vb
        s = 1.0 / _SVG_UNITS_PER_M
        r.to_world = (s, 0.0, 0.0, -s, -mx * s, (my + h) * s)

    # -- namo_config
    configs = [e for e in root.iter() if e.tag == "namo_config"]
    resolution = None
    agent_id: str | None = None
    goal_ids: list[tuple[str, Element]] = []
    push_only = False
    if not configs:
        r.problem(
            None,
            "no <namo_config> element: a namosim scenario names its robot (agent_id), goals "
            "(goal_id) and cell_size_cm there",
            "namo_config",
        )
    else:
        cfg = configs[0]
        cell = _float_attr(r, cfg, "cell_size_cm", "namo_config.cell_size_cm")
        if cell is None and "cell_size_cm" not in cfg.attrs:
            r.problem(cfg, "missing attribute cell_size_cm (the grid cell size)", "namo_config")
        elif cell is not None and cell <= 0:
            r.problem(cfg, f"cell_size_cm must be positive (got {cell:g})", "namo_config")
        elif cell is not None:
            resolution = round(cell / _SVG_UNITS_PER_M, 12)
        agents = [e for e in cfg.children if e.tag == "agent"]
        if len(agents) != 1:
            ids = ", ".join(repr(a.attrs.get("agent_id")) for a in agents)
            r.problem(
                cfg,
                f"expected exactly one <agent>, found {len(agents)}"
                + (f" ({ids}); snamo simulates one robot" if agents else ""),
                "namo_config",
            )
        else:
            agent = agents[0]
            agent_id = agent.attrs.get("agent_id")
            if not agent_id:
                r.problem(agent, "the <agent> has no agent_id", "namo_config.agent")
            for g in (e for e in agent.children if e.tag == "goal"):
                gid = g.attrs.get("goal_id")
                if not gid:
                    r.problem(g, "a <goal> has no goal_id", "namo_config.agent.goal")
                else:
                    goal_ids.append((gid, g))
            if not goal_ids:
                r.problem(agent, "the agent has no <goal goal_id=...>", "namo_config.agent")
            for b in (e for e in agent.iter() if e.tag == "parameters"):
                push_only = push_only or b.attrs.get("push_only", "").lower() == "true"

    by_id: dict[str, Element] = {}
    for e in root.iter():
        ident = e.attrs.get("id")
        if ident and ident not in by_id:
            by_id[ident] = e

    # -- walls and movable obstacles
    paths = PathMap(keep_rest=False)
    walls: list[dict[str, Any]] = []
    obstacles: list[dict[str, Any]] = []
    special = {agent_id, *(g for g, _ in goal_ids)}
    for el in _rendered(root):
        kind = _namo_type(el)
        if kind not in ("wall", "movable"):
            continue
        if el.tag not in _SHAPES:
            r.problem(el, f'type="{kind}" on a <{el.tag}>, which is not a shape element')
            continue
        if el.attrs.get("id") in special:
            r.problem(el, f'the robot or a goal cannot also be type="{kind}"')
            continue
        parts = r.area_parts(el, kind if kind == "wall" else "movable obstacle")
        if parts is None:
            continue
        ident = el.attrs.get("id") or f"{kind}@line{el.line}"
        if kind == "wall":
            holes = [
                (i, j)
                for i, a in enumerate(parts)
                for j, b in enumerate(parts)
                if i != j and Polygon(a).is_valid and Polygon(a).contains(Polygon(b))
            ]
            if holes:
                i, j = holes[0]
                r.problem(
                    el,
                    f"subpath {j + 1} lies inside subpath {i + 1} (a wall with a hole); "
                    "draw the wall as separate paths without holes",
                )
                continue
            for k, ring in enumerate(parts):
                wid = ident if len(parts) == 1 else f"{ident}#{k + 1}"
                paths.add(f"world.walls[{len(walls)}]", el.label(), el.line)
                walls.append({"id": wid, "polygon": [list(p) for p in ring]})
            continue
        if len(parts) != 1:
            r.problem(el, f"a movable obstacle must be one polygon, this path has {len(parts)}")
            continue
        ring = parts[0]
        reasons = polygon_problems(ring, convex=False)
        if reasons:
            r.problem(el, "; ".join(reasons))
            continue
        depth, at, hull = _concavity(ring)
        if depth > CONVEX_TOL_M:
            if not convexify:
                assert at is not None
                r.problem(
                    el,
                    f"movable obstacles must be convex; this one is concave by {fmt(depth)} m "
                    f"at ({fmt(at[0])}, {fmt(at[1])}) (split it into convex paths, or import "
                    "with convexify=True / --convexify to use its convex hull)",
                )
                continue
            r.warnings.append(
                f"convexify: obstacle {ident!r} was concave by {fmt(depth)} m; replaced by its "
                "convex hull"
            )
        paths.add(f"world.obstacles[{len(obstacles)}]", el.label(), el.line)
        obstacles.append(
            {"id": ident, "class": "movable", "polygon": [list(p) for p in hull], "movable": True}
        )

    # -- robot and goals
    def element_for(ident: str | None, what: str, ref: Element | None) -> Element | None:
        if not ident:
            return None
        el = by_id.get(ident)
        if el is None:
            r.problem(ref, f"{what} {ident!r} named in <namo_config> is not in the file")
            return None
        return el

    def shape_of(el: Element, what: str) -> tuple[Polygon, float] | None:
        shapes = [el]
        if el.tag not in _SHAPES:  # a group: its type="shape" child, else its shapes
            inner = [e for e in el.iter() if e is not el and e.tag in _SHAPES]
            shapes = [e for e in inner if e.attrs.get("type") == "shape"] or inner
            if not shapes:
                r.problem(el, f"the {what} element has no shape (path) inside it")
                return None
        pts: list[Pt] = []
        for e in shapes:
            parts = r.area_parts(e, what)
            if parts is None:
                return None
            pts.extend(p for ring in parts for p in ring)
        poly = shapely.convex_hull(shapely.MultiPoint(pts))
        if not isinstance(poly, Polygon) or poly.area <= 0.0:
            r.problem(el, f"the {what}'s shape has no area")
            return None
        shape = Polygon(pts) if len(shapes) == 1 and Polygon(pts).is_valid else poly
        angle = 0.0
        if "angle" in el.attrs:
            a = _float_attr(r, el, "angle", el.label())
            if a is None:
                return None
            angle = a
        return shape, angle

    robot: dict[str, Any] = {}
    cfg_el = configs[0] if configs else None
    rob_el = element_for(agent_id, "the robot", cfg_el)
    if rob_el is not None:
        got = shape_of(rob_el, "robot")
        if got is not None:
            shape, angle = got
            c = shape.centroid
            cx, cy = float(c.x), float(c.y)
            radius = max(math.dist((cx, cy), p) for p in shape.exterior.coords)
            inscribed = float(shape.exterior.distance(c))
            if inscribed < 0.9 * radius:
                r.warnings.append(
                    f"the robot shape {rob_el.label()} is not round: its radius is taken as the "
                    f"circumscribed radius {fmt(radius)} m (inscribed {fmt(inscribed)} m)"
                )
            robot["radius"] = round(radius, 9)
            robot["start"] = [round(cx, 9) + 0.0, round(cy, 9) + 0.0, angle]
            for key in ("robot.start", "robot.radius", "robot"):
                paths.add(key, rob_el.label(), rob_el.line)
    goals = []
    for gid, gref in goal_ids:
        gel = element_for(gid, "the goal", gref)
        if gel is None:
            continue
        got = shape_of(gel, "goal")
        if got is None:
            continue
        shape, angle = got
        c = shape.centroid
        paths.add(f"robot.goals[{len(goals)}]", gel.label(), gel.line)
        goals.append([round(float(c.x), 9) + 0.0, round(float(c.y), 9) + 0.0, angle])
    if r.problems:
        raise ScenarioError(source, r.problems)

    assert vb is not None and resolution is not None
    vb_m = (0.0, 0.0, vb[2] / _SVG_UNITS_PER_M, vb[3] / _SVG_UNITS_PER_M)
    xs = [p[0] for e in (*walls, *obstacles) for p in e["polygon"]]
    ys = [p[1] for e in (*walls, *obstacles) for p in e["polygon"]]
    bounds = [
        round(min([vb_m[0], *xs]), 9) + 0.0,
        round(min([vb_m[1], *ys]), 9) + 0.0,
        round(max([vb_m[2], *xs]), 9) + 0.0,
        round(max([vb_m[3], *ys]), 9) + 0.0,
    ]
    paths.add("world.bounds", "svg.viewBox", root.line)
    paths.add("resolution", "namo_config.cell_size_cm", cfg_el.line if cfg_el else None)
    robot.update(
        {
            "goals": goals,
            "movable_classes": ["movable"],
            "push_only_classes": ["movable"] if push_only else [],
            "knows": "everything",
        }
    )
    description = (
        f"Imported from the namosim SVG scenario {Path(path).name} ({_n(len(walls), 'wall')}, "
        f"{_n(len(obstacles), 'movable obstacle')}, {_n(len(goals), 'goal')}). Fully known "
        "world; every "
        "obstacle is of the white-listed class 'movable' and there are no taboo zones, so "
        "the S-NAMO planner plans as NAMO."
    )
    out = {
        "format": "snamo/1",
        "name": Path(path).stem,
        "description": description,
        "resolution": resolution,
        "world": {"bounds": bounds, "walls": walls, "obstacles": obstacles, "taboo_zones": []},
        "robot": robot,
    }
    return Converted(out, source, paths, r.warnings, Path(path).parent)


def _n(k: int, what: str) -> str:
    return f"{k} {what}{'' if k == 1 else 's'}"


def looks_like_svg(path: Path, text: str) -> bool:
    """Detector: an ``.svg`` file, or XML whose root element is ``svg``."""
    if path.suffix.lower() == ".svg":
        return True
    head = text[:2048].lstrip()
    return head.startswith("<") and re.search(r"<(?:\w+:)?svg[\s>]", head) is not None
