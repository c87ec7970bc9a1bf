"""Reading SVG files: the XML tree, path data, transforms, shapes, flattened outlines.

Geometry is svgelements' (path data of SVG 1.1, arcs, curves, basic shapes,
``matrix``/``translate``/``scale``/``rotate``/``skewX``/``skewY`` transforms). This
module checks the syntax first (svgelements reads what it can of bad data silently),
so that a bad attribute is refused with the character where it goes wrong, and
flattens curves to polylines within a tolerance. Hostile files are refused
(docs/format.md): nesting beyond :data:`~snamo.scenario.limits.MAX_SVG_DEPTH`, more than
:data:`~snamo.scenario.limits.MAX_SVG_ELEMENTS` elements or
:data:`~snamo.scenario.limits.MAX_SVG_POINTS` flattened points, coordinates beyond
:data:`~snamo.scenario.limits.MAX_COORD` or not finite after the transforms.
"""

from __future__ import annotations

import math
import re
import xml.parsers.expat
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np
import svgelements as se

from snamo.errors import Problem, ScenarioError
from snamo.scenario.limits import (
    MAX_COORD,
    MAX_ID_CHARS,
    MAX_SVG_DEPTH,
    MAX_SVG_ELEMENTS,
    MAX_SVG_POINTS,
)

Pt = tuple[float, float]
#: Affine map ``(a, b, c, d, e, f)``: ``x' = a x + c y + e``, ``y' = b x + d y + f`` (SVG order).
Affine = tuple[float, float, float, float, float, float]
IDENTITY: Affine = (1.0, 0.0, 0.0, 1.0, 0.0, 0.0)

#: Largest distance (metres) between a curve and the polyline replacing it.
FLATTEN_TOL_M = 1e-3
_MAX_SEGMENTS = 4096  # chords per curve
SHAPES = ("path", "rect", "circle", "ellipse", "polygon", "polyline", "line")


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
    #: Cached map from this element's user units to the root's (set by :func:`element_ctm`).
    ctm: Affine | None = None

    def iter(self) -> Iterator[Element]:
        """This element and its descendants, in document order."""
        stack = [self]
        while stack:
            el = stack.pop()
            yield el
            stack.extend(reversed(el.children))

    def label(self) -> str:
        ident = self.attrs.get("id")
        if ident and len(ident) > 60:
            ident = ident[:60] + "..."
        return f"{self.tag}#{ident}" if ident else f"<{self.tag}> (line {self.line})"


class _BadId(Exception):
    """An id attribute beyond :data:`MAX_ID_CHARS`."""


class _TooBig(Exception):
    pass


def _split_name(name: str) -> tuple[str, str]:
    uri, sep, local = name.rpartition(" ")
    return (uri, local) if sep else ("", name)


#: Attributes that become ids of walls, obstacles, robots or goals (length-limited).
_ID_ATTRS = frozenset({"id", "agent_id", "robot_id", "goal_id"})


def parse_xml(data: bytes, source: str) -> Element:
    """Parse an XML document into :class:`Element` nodes (namespaces resolved), refusing
    nesting deeper than :data:`MAX_SVG_DEPTH` and more than :data:`MAX_SVG_ELEMENTS`."""
    parser = xml.parsers.expat.ParserCreate(namespace_separator=" ")
    parser.SetParamEntityParsing(xml.parsers.expat.XML_PARAM_ENTITY_PARSING_NEVER)
    stack: list[Element] = []
    root: list[Element] = []
    count = 0

    def start(name: str, attrs: dict[str, str]) -> None:
        nonlocal count
        count += 1
        if len(stack) >= MAX_SVG_DEPTH:
            raise _TooBig(f"elements nested deeper than {MAX_SVG_DEPTH} levels")
        if count > MAX_SVG_ELEMENTS:
            raise _TooBig(f"more than {MAX_SVG_ELEMENTS:,} elements")
        _, tag = _split_name(name)
        out = {}
        for k, v in attrs.items():
            uri, local = _split_name(k)
            if local in _ID_ATTRS and len(v) > MAX_ID_CHARS:
                raise _BadId(
                    f"the {local} of a <{tag}> has {len(v):,} characters, more than the limit "
                    f"of {MAX_ID_CHARS} ({v[:20]!r}...)"
                )
            out[f"{{{uri}}}{local}" if uri else local] = v
        el = Element(tag, out, parser.CurrentLineNumber, stack[-1] if stack else None)
        (stack[-1].children if stack else root).append(el)
        stack.append(el)

    parser.StartElementHandler = start
    parser.EndElementHandler = lambda name: stack.pop()
    try:
        parser.Parse(data, True)
    except _TooBig as e:
        line = parser.CurrentLineNumber
        raise ScenarioError(source, [Problem("", f"{e}: not a scenario", line)]) from None
    except _BadId as e:
        raise ScenarioError(source, [Problem("", str(e), parser.CurrentLineNumber)]) from None
    except LookupError as e:  # e.g. <?xml encoding="UTF-1e300"?>
        raise ScenarioError(source, [Problem("", f"cannot read the XML: {e}", 1)]) from None
    except xml.parsers.expat.ExpatError as e:
        msg = xml.parsers.expat.ErrorString(e.code)
        raise ScenarioError(
            source, [Problem("", f"not a well-formed XML (SVG) file: {msg}", e.lineno)]
        ) from None
    if not root:
        raise ScenarioError(source, [Problem("", "the file has no XML element")])
    return root[0]


# --------------------------------------------------------------------------- path data

NUM_RE = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_ARGS = {"M": "nn", "L": "nn", "T": "nn", "H": "n", "V": "n", "C": "nnnnnn", "S": "nnnn",
         "Q": "nnnn", "A": "nnnffnn", "Z": ""}  # fmt: skip
_SEP = re.compile(r"[ \t\r\n\f,]*")


@dataclass(frozen=True)
class Subpath:
    """One subpath of path data, flattened: its points and whether it was closed (Z)."""

    points: tuple[Pt, ...]
    closed: bool


def check_path_data(d: str) -> None:
    """Raise :class:`SvgError` saying where ``d`` is not SVG 1.1 path data (svgelements
    reads what it can of bad data silently)."""
    i, n, cmd = 0, len(d), ""

    def where(j: int) -> str:
        return (
            "at the end of the path data" if j >= n else f"at character {j + 1} ({d[j : j + 12]!r})"
        )

    i = _SEP.match(d, i).end()  # type: ignore[union-attr]
    while i < n:
        ch = d[i]
        if ch.upper() in _ARGS:
            if not cmd and ch not in "Mm":
                raise SvgError(f"path data must start with a moveto command (M or m), not {ch!r}")
            cmd, i = ch.upper(), i + 1
        elif not cmd:
            raise SvgError(f"path data must start with a moveto command (M or m), {where(i)}")
        elif cmd == "Z":
            raise SvgError(f"unexpected {where(i)} after a closepath command (Z)")
        for kind in _ARGS[cmd]:
            i = _SEP.match(d, i).end()  # type: ignore[union-attr]
            if kind == "f":
                if i >= n or d[i] not in "01":
                    raise SvgError(f"expected an arc flag (0 or 1) {where(i)}")
                i += 1
                continue
            m = NUM_RE.match(d, i)
            if not m:
                raise SvgError(f"expected a number {where(i)}")
            i = m.end()
        cmd = "L" if cmd == "M" else cmd  # extra pairs after a moveto are linetos
        i = _SEP.match(d, i).end()  # type: ignore[union-attr]


def _chords(extent: float) -> int:
    """Chord count for a curve whose second-derivative bound is ``extent`` (uniform steps)."""
    if not math.isfinite(extent):
        raise SvgError("a curve's control points are out of range")
    if not extent > 0.0:
        return 1
    return min(_MAX_SEGMENTS, math.ceil(math.sqrt(extent / 8.0)))


def _segment_points(seg: se.PathSegment, tol: float) -> np.ndarray:
    """Points of one drawing segment after its start, within ``tol`` of it (end exact)."""
    end = np.array([[seg.end.x, seg.end.y]], dtype=float)
    if isinstance(seg, se.Arc):
        r = max(abs(seg.rx), abs(seg.ry))
        if seg.start == seg.end or r == 0:
            return end
        if not (math.isfinite(r) and math.isfinite(seg.sweep)):
            raise SvgError("an arc's radius or end points are out of range")
        x = tol / r  # the chord angle keeping the sagitta within tol, small-x safe
        step = min(math.pi / 2.0, 2.0 * math.acos(1.0 - x) if x > 1e-8 else 2.0 * math.sqrt(2 * x))
        n = min(_MAX_SEGMENTS, math.ceil(abs(seg.sweep) / step)) if step > 0 else _MAX_SEGMENTS
    elif isinstance(seg, se.CubicBezier):
        p = [np.array([q.x, q.y]) for q in (seg.start, seg.control1, seg.control2, seg.end)]
        a, b = p[0] - 2 * p[1] + p[2], p[1] - 2 * p[2] + p[3]
        n = _chords(6.0 * max(math.hypot(*a), math.hypot(*b)) / tol)
    elif isinstance(seg, se.QuadraticBezier):
        p = [np.array([q.x, q.y]) for q in (seg.start, seg.control, seg.end)]
        n = _chords(2.0 * math.hypot(*(p[0] - 2 * p[1] + p[2])) / tol)
    else:  # Line
        return end
    if n <= 1:
        return end
    return np.vstack([np.asarray(seg.npoint(np.arange(1, n) / n), dtype=float), end])


def flatten(path: se.Path, tol: float, budget: int = MAX_SVG_POINTS) -> list[Subpath]:
    """An svgelements path as flattened subpaths; lone movetos are dropped. Raises
    :class:`SvgError` if a point is not finite or more than ``budget`` points are needed."""
    subs: list[Subpath] = []
    pts: list[np.ndarray] = []
    total = 0

    def flush(closed: bool) -> None:
        nonlocal pts
        if sum(len(a) for a in pts) > 1:
            arr = np.vstack(pts)
            if not np.isfinite(arr).all():
                raise SvgError("its geometry is not finite (a coordinate, radius or transform "
                               "is out of range)")  # fmt: skip
            subs.append(Subpath(tuple((float(x), float(y)) for x, y in arr), closed))
        pts = []

    for seg in path:
        if isinstance(seg, se.Move):
            flush(False)
            pts = [np.array([[seg.end.x, seg.end.y]], dtype=float)]
            continue
        if isinstance(seg, se.Close):
            flush(True)
            continue
        if not pts:  # drawing after Z without M starts at the subpath's start
            pts = [np.array([[seg.start.x, seg.start.y]], dtype=float)]
        new = _segment_points(seg, tol)
        total += len(new)
        if total > budget:
            raise SvgError(f"its curves need more than {MAX_SVG_POINTS:,} points in all, flattened")
        pts.append(new)
    flush(False)
    return subs


def parse_path(d: str, tol: float = 0.1, m: Affine = IDENTITY) -> list[Subpath]:
    """SVG path data as flattened subpaths (after the affine ``m``; ``tol`` in its units).

    Raises :class:`SvgError` on malformed data.
    """
    check_path_data(d)
    return _flatten_mapped(se.Path(d), m, tol)


def _flatten_mapped(
    path: se.Path, m: Affine, tol: float, budget: int = MAX_SVG_POINTS
) -> list[Subpath]:
    if m != IDENTITY:
        path = path * se.Matrix(*m)
        path.reify()
    return flatten(path, tol, budget)


def cubic_points(p0: Pt, p1: Pt, p2: Pt, p3: Pt, tol: float) -> list[Pt]:
    """Points of a cubic Bézier after ``p0``, within ``tol`` of the curve (ends exact)."""
    pts = _segment_points(se.CubicBezier(p0, p1, p2, p3), tol)
    return [(float(x), float(y)) for x, y in pts]


# --------------------------------------------------------------------------- transforms

_TF_RE = re.compile(r"\s*([A-Za-z]+)\s*\(([^()]*)\)\s*,?")
_TF_ARGS = {"matrix": (6,), "translate": (1, 2), "scale": (1, 2), "rotate": (1, 3),
            "skewX": (1,), "skewY": (1,)}  # fmt: skip


def apply(m: Affine, pts: tuple[Pt, ...] | list[Pt]) -> list[Pt]:
    a, b, c, d, e, f = m
    return [(a * x + c * y + e, b * x + d * y + f) for x, y in pts]


def _affine(mx: se.Matrix) -> Affine:
    return (mx.a, mx.b, mx.c, mx.d, mx.e, mx.f)


def parse_transform(text: str) -> Affine:
    """An SVG ``transform`` attribute as one affine map (svgelements computes it once this
    checked the syntax). Raises :class:`SvgError`."""
    pos = 0
    while text[pos:].strip():
        mm = _TF_RE.match(text, pos)
        if not mm:
            raise SvgError(f"cannot read the transform {text[pos:].strip()!r}")
        name, raw = mm.group(1), mm.group(2)
        parts = [p for p in re.split(r"[\s,]+", raw.strip()) if p]
        if not all(NUM_RE.fullmatch(p) for p in parts):
            raise SvgError(f"the transform {mm.group(0).strip()!r} has a non-numeric argument")
        if len(parts) not in _TF_ARGS.get(name, ()):
            why = "wrong number of arguments in" if name in _TF_ARGS else "unsupported transform"
            raise SvgError(
                f"{why} {mm.group(0).strip().rstrip(',')!r} (supported: matrix(a b c d e f), "
                "translate(x [y]), scale(x [y]), rotate(a [cx cy]), skewX(a), skewY(a))"
            )
        pos = mm.end()
    return _affine(se.Matrix(text))


def element_ctm(el: Element, outer: Affine = IDENTITY) -> Affine:
    """``outer`` after the transforms of ``el``'s ancestors and of ``el``. Raises
    :class:`SvgError` naming the element whose ``transform`` cannot be read."""
    chain: list[Element] = []
    e: Element | None = el
    while e is not None and e.ctm is None:  # up to the nearest ancestor already computed
        chain.append(e)
        e = e.parent
    m = se.Matrix(*e.ctm) if e is not None and e.ctm is not None else se.Matrix()
    for node in reversed(chain):
        text = node.attrs.get("transform")
        if text is not None:
            try:
                m = se.Matrix(*parse_transform(text)) * m  # svgelements: left applies first
            except SvgError as err:
                where = "" if node is el else f" of its ancestor {node.label()}"
                raise SvgError(f"transform{where}: {err}") from None
        node.ctm = _affine(m)
    out = _affine(m * se.Matrix(*outer))
    det = out[0] * out[3] - out[1] * out[2]
    if not all(math.isfinite(v) for v in out):
        raise SvgError("its transform is out of range (not finite)")
    if det == 0 or abs(det) < 1e-12 * abs(outer[0] * outer[3] - outer[1] * outer[2]):
        raise SvgError("its transform is degenerate (it flattens the shape)")
    return out


# --------------------------------------------------------------------------- shapes

_LENGTH_RE = re.compile(r"\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*(px)?\s*")


def _length(el: Element, name: str, default: float | None = None) -> float:
    raw = el.attrs.get(name)
    if raw is None:
        if default is None:
            raise SvgError(f"missing attribute {name!r}")
        return default
    m = _LENGTH_RE.fullmatch(raw)
    if not m or not math.isfinite(float(m.group(1))):
        raise SvgError(
            f"attribute {name}={raw[:40]!r} is not a plain number (units are not supported)"
        )
    return float(m.group(1))


def _points_attr(raw: str) -> list[Pt]:
    parts = [p for p in re.split(r"[\s,]+", raw.strip()) if p]
    if len(parts) % 2 or not all(NUM_RE.fullmatch(p) for p in parts):
        raise SvgError(f"cannot read the points {raw[:40]!r}")
    v = [float(p) for p in parts]
    return list(zip(v[0::2], v[1::2], strict=True))


def shape_path(el: Element) -> se.Path:
    """The element's outline as an svgelements path, in its own user units."""
    tag = el.tag
    if tag == "path":
        d = el.attrs.get("d")
        if d is None:
            raise SvgError("the path has no 'd' attribute")
        check_path_data(d)
        return se.Path(d)
    path = se.Path()
    if tag in ("polygon", "polyline", "line"):
        if tag == "line":
            pts = [(_length(el, "x1", 0.0), _length(el, "y1", 0.0)),
                   (_length(el, "x2", 0.0), _length(el, "y2", 0.0))]  # fmt: skip
        else:
            pts = _points_attr(el.attrs.get("points", ""))
        if len(pts) > 1:
            path.move(pts[0])
            path.line(*pts[1:])
            if tag == "polygon":
                path.closed()
        return path
    if tag == "rect":
        x, y = _length(el, "x", 0.0), _length(el, "y", 0.0)
        w, h = _length(el, "width"), _length(el, "height")
        if w <= 0 or h <= 0:
            raise SvgError(f"the rectangle has no area (width {w:g}, height {h:g})")
        rx = _length(el, "rx") if "rx" in el.attrs else None
        ry = _length(el, "ry") if "ry" in el.attrs else None
        rx, ry = (rx if rx is not None else ry), (ry if ry is not None else rx)
        rx, ry = (0.0, 0.0) if not rx or not ry or rx <= 0 or ry <= 0 else (rx, ry)
        return se.Path(se.Rect(x=x, y=y, width=w, height=h, rx=rx, ry=ry))
    if tag in ("circle", "ellipse"):
        cx, cy = _length(el, "cx", 0.0), _length(el, "cy", 0.0)
        if tag == "circle":
            rx = ry = _length(el, "r")
        else:
            rx, ry = _length(el, "rx"), _length(el, "ry")
        if rx <= 0 or ry <= 0:
            raise SvgError(f"the {tag} has no area (radius {rx:g} x {ry:g})")
        return se.Path(se.Ellipse(cx=cx, cy=cy, rx=rx, ry=ry))
    raise SvgError(f"<{tag}> is not a shape element (use a path)")


def world_subpaths(el: Element, to_world: Affine, budget: int = MAX_SVG_POINTS) -> list[Subpath]:
    """The element's subpaths in world metres, within :data:`FLATTEN_TOL_M` and
    :data:`~snamo.scenario.limits.MAX_COORD`. Raises :class:`SvgError`."""
    try:
        with np.errstate(all="ignore"):  # non-finite results are refused below, by name
            subs = _flatten_mapped(shape_path(el), element_ctm(el, to_world), FLATTEN_TOL_M, budget)
    except SvgError:
        raise
    except (ArithmeticError, ValueError) as e:  # svgelements' arithmetic on extreme values
        raise SvgError(f"its geometry is out of range ({e})") from None
    far = max((abs(c) for s in subs for p in s.points for c in p), default=0.0)
    if far > MAX_COORD:
        raise SvgError(
            f"its coordinates reach {far:.3g} m after the transforms, beyond the "
            f"±{MAX_COORD:g} m a scenario may use"
        )
    return subs
