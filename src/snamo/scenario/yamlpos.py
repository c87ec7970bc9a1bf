"""YAML loading that remembers where each value was written, with limits.

:func:`load_yaml` parses a document once (libyaml's event parser when available),
composes its node tree in Python to build a :class:`LineMap` from field paths
(``world.obstacles[1].polygon``) to 1-based line numbers, and refuses, naming the
field and line, what would make the rest of the pipeline slow or crash: nesting
deeper than :data:`~snamo.scenario.limits.MAX_YAML_DEPTH`, more than
:data:`~snamo.scenario.limits.MAX_YAML_NODES` nodes once aliases are expanded (alias
bombs), recursive aliases, scalars longer than
:data:`~snamo.scenario.limits.MAX_SCALAR_CHARS`, values no constructor can read.

Floats are resolved as YAML 1.2 (core schema) does: ``1e3``, ``1E3``, ``.5``,
``5.``, ``-0.5e-3``, ``+1.0``, ``.inf``, ``-.inf``, ``.nan``; other scalars as
PyYAML's safe loader (YAML 1.1) does.
"""

from __future__ import annotations

import gc
import re
from typing import Any

import yaml
from yaml.composer import Composer
from yaml.constructor import ConstructorError, SafeConstructor
from yaml.events import (
    AliasEvent,
    DocumentEndEvent,
    DocumentStartEvent,
    MappingEndEvent,
    MappingStartEvent,
    ScalarEvent,
    SequenceEndEvent,
    SequenceStartEvent,
    StreamEndEvent,
    StreamStartEvent,
)
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode
from yaml.resolver import Resolver

from snamo.errors import Problem, ScenarioError
from snamo.scenario.limits import MAX_SCALAR_CHARS, MAX_YAML_DEPTH, MAX_YAML_NODES

try:
    from yaml._yaml import CParser as _EventParser
except ImportError:  # pragma: no cover - PyYAML without libyaml
    from yaml.parser import Parser
    from yaml.reader import Reader
    from yaml.scanner import Scanner

    class _EventParser(Reader, Scanner, Parser):  # type: ignore[no-redef]
        def __init__(self, stream: str) -> None:
            Reader.__init__(self, stream)
            Scanner.__init__(self)
            Parser.__init__(self)


FLOAT_TAG = "tag:yaml.org,2002:float"
STR_TAG = "tag:yaml.org,2002:str"
#: The scalar tags :meth:`SnamoYamlLoader.build_plain` constructs itself (with the
#: safe constructor's own functions); any other tag sends a document to the full path.
_NODE_EVENTS = (ScalarEvent, SequenceStartEvent, MappingStartEvent)
#: Plain scalars that resolve to a float (YAML 1.2) or an int (PyYAML) and that
#: ``float()`` / ``int()`` read exactly as the safe constructor does.
_DECIMAL = re.compile(r"-?(?:0|[1-9][0-9]*)\.[0-9]+\Z")
_INTEGER = re.compile(r"-?(?:0|[1-9][0-9]{0,17})\Z")  # (int() limits digits)
PLAIN_TAGS = frozenset(f"tag:yaml.org,2002:{t}" for t in ("str", "int", "float", "bool", "null"))

#: A YAML 1.2 core-schema float that is not an integer (integers resolve as ints).
YAML12_FLOAT = re.compile(
    r"""^(?:[-+]?(?:(?:\.[0-9]+|[0-9]+\.[0-9]*)(?:[eE][-+]?[0-9]+)?|[0-9]+[eE][-+]?[0-9]+)
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""",
    re.X,
)


class LineMap(dict[str, int]):
    """Field path -> 1-based line. A mapping entry maps to its key's line, a list item to its own.

    The root path is ``""``. ``quoted`` holds the paths of quoted scalars (``"0.1"``).
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        src = args[0] if args else None
        self.quoted: set[str] = set(src.quoted) if isinstance(src, LineMap) else set()

    def find(self, path: str) -> int | None:
        """Line of ``path``, or of its closest ancestor that has one (e.g. for a missing key)."""
        p = path
        while True:
            if p in self:
                return self[p]
            if not p:
                return None
            p = parent_path(p)


_TAIL = re.compile(r"(\[[^\]]*\]|\.[^.\[\]]*)$")


def parent_path(path: str) -> str:
    """``world.obstacles[1].polygon`` -> ``world.obstacles[1]`` -> ``world.obstacles`` -> ..."""
    m = _TAIL.search(path)
    return path[: m.start()] if m else ""


def join_path(parent: str, key: object) -> str:
    """Append a mapping key or a list index to a field path."""
    if isinstance(key, int) and not isinstance(key, bool):
        return f"{parent}[{key}]"
    return f"{parent}.{key}" if parent else str(key)


class _NotPlain(Exception):
    """The document needs the full composer (see :meth:`SnamoYamlLoader.build_plain`)."""


class _Refused(Exception):
    """A broken limit: one problem at ``path``, ``line``."""

    def __init__(self, path: str, message: str, line: int | None) -> None:
        super().__init__(message)
        self.problem = Problem(path, message, line)


def _scalar_key(node: Node) -> str:
    if isinstance(node, ScalarNode):
        v = str(node.value)
        return v if len(v) <= 40 else v[:40] + "..."
    return f"<{node.tag}>"


class SnamoYamlLoader(Composer, _EventParser, SafeConstructor, Resolver):  # type: ignore[misc]
    """Safe loader: libyaml events, a Python composer with limits, YAML 1.2 floats."""

    def __init__(self, stream: str) -> None:
        _EventParser.__init__(self, stream)
        Composer.__init__(self)
        SafeConstructor.__init__(self)
        Resolver.__init__(self)
        self.lines = LineMap()
        self.problems: list[Problem] = []
        self.composed = 0
        self.aliases = 0
        self.node_paths: dict[int, str] = {}  # id(node) -> the first path it was composed at
        self._paths: list[str] = []

    # -- composing, with paths, lines and limits
    def compose_node(self, parent: Node | None, index: Any) -> Node:
        if parent is None:
            path = ""
        else:
            base = self._paths[-1]
            if index is None:  # a mapping key
                path = join_path(base, "<key>")
            else:
                path = join_path(base, index if isinstance(index, int) else _scalar_key(index))
        event = self.peek_event()
        if isinstance(event, AliasEvent):
            self.aliases += 1
        line = event.start_mark.line + 1
        if index is not None and not isinstance(index, int):
            line = index.start_mark.line + 1  # a mapping entry: its key's line
        if index is not None:
            self.lines.setdefault(path, line)
        if len(self._paths) >= MAX_YAML_DEPTH:
            msg = f"nested deeper than {MAX_YAML_DEPTH} levels (a scenario needs 8)"
            raise _Refused(path, msg, line)
        self.composed += 1
        if self.composed > MAX_YAML_NODES:
            raise _Refused(path, f"the document has more than {MAX_YAML_NODES:,} values", line)
        self._paths.append(path)
        try:
            node = super().compose_node(parent, index)
        finally:
            self._paths.pop()
        self.node_paths.setdefault(id(node), path)
        if isinstance(node, ScalarNode):
            if len(node.value) > MAX_SCALAR_CHARS:
                what = "key" if index is None else "value"
                n = len(node.value)
                msg = (
                    f"a {what} of {n:,} characters is longer than the limit of {MAX_SCALAR_CHARS:,}"
                )
                raise _Refused(path, msg, line)
            if node.style in ('"', "'") and index is not None:
                self.lines.quoted.add(path)
        elif isinstance(node, MappingNode):
            self._duplicates(node, path)
        return node

    def _duplicates(self, node: MappingNode, path: str) -> None:
        keys = []
        for key_node, _ in node.value:
            key = _scalar_key(key_node)
            full = str(key_node.value) if isinstance(key_node, ScalarNode) else key
            keys.append((key, full, key_node.start_mark.line + 1))
        self._keys(path, keys)

    def _keys(self, path: str, keys: list[tuple[str, str, int]]) -> None:
        """Duplicate keys of the mapping at ``path`` as problems, and the line of each key
        (the last one of a repeated key: YAML keeps the last value, so do we). ``keys``:
        (label in paths, raw key, line), in the document's order."""
        seen: dict[str, int] = {}
        for key, full, kline in keys:
            if full in seen and key != "<<":
                self.problems.append(
                    Problem(
                        join_path(path, key),
                        f"duplicate key {key!r} (first on line {seen[full]}); "
                        "YAML would silently keep only the last one",
                        kline,
                    )
                )
            seen[full] = kline
            self.lines[join_path(path, key)] = kline

    # -- the plain path: data, lines and limits straight from the events
    def build_plain(self) -> tuple[Any, int | None]:
        """(data, root line) of a *plain* document, built straight from libyaml's events.

        A plain document has no anchor, alias, explicit tag, merge key or non-scalar
        key, one document at most, and scalars of the tags in :data:`PLAIN_TAGS`: what
        every scenario file is. For it this gives exactly what composing and then
        constructing gives (the same data, :attr:`lines` and :attr:`problems`; a
        document of too many values refused at the value, with the words, of the
        prescan), some three times faster, because no node tree is built. Raises
        :class:`_NotPlain` as soon as the document is not plain, too deep, has a
        scalar over the limit or a syntax error, so that the caller runs the full path
        from the start, which reports it as it always did.
        """
        get, check = self.get_event, self.check_event
        lines = self.lines
        resolve, constructors = self.resolve, self.yaml_constructors
        try:
            if not isinstance(get(), StreamStartEvent):
                raise _NotPlain
            if check(StreamEndEvent):
                get()
                return None, None
            if not isinstance(get(), DocumentStartEvent):
                raise _NotPlain
            # per open collection: [is_map, container, path, expecting a key, key value,
            # key label, key line, [(label, raw key, line), ...] of a mapping]
            stack: list[list[Any]] = []
            root: Any = None
            root_line: int | None = None
            count = 0
            while True:
                e = get()
                t = type(e)
                if t is SequenceEndEvent or t is MappingEndEvent:
                    f = stack.pop()
                    if f[0]:
                        self._keys(f[2], f[7])
                    if not stack:
                        break
                    continue
                if t not in _NODE_EVENTS:
                    raise _NotPlain  # an alias, or a second document's events
                if e.anchor is not None or e.tag is not None:
                    raise _NotPlain
                line = e.start_mark.line + 1
                has_index = True
                if not stack:
                    path, has_index, root_line = "", False, line
                else:
                    f = stack[-1]
                    base = f[2]  # join_path, inlined: this loop runs once a value
                    if not f[0]:
                        path = f"{base}[{len(f[1])}]"
                    elif f[3]:
                        if t is not ScalarEvent:
                            raise _NotPlain  # a collection as a mapping key
                        path, has_index = (f"{base}.<key>" if base else "<key>"), False
                    else:
                        path, line = (f"{base}.{f[5]}" if base else f[5]), f[6]
                    if has_index:
                        lines.setdefault(path, line)
                if len(stack) >= MAX_YAML_DEPTH:
                    raise _NotPlain  # refused by the full path, after its prescan
                count += 1
                if count > MAX_YAML_NODES:  # what the prescan says, at the same value
                    msg = f"the document has more than {MAX_YAML_NODES:,} values"
                    raise _Refused(path, msg, e.start_mark.line + 1)
                if t is ScalarEvent:
                    v = e.value
                    if len(v) > MAX_SCALAR_CHARS:
                        raise _NotPlain  # refused by the full path, after its prescan
                    if e.style in ('"', "'") and has_index:
                        lines.quoted.add(path)
                    plain_scalar = e.implicit[0]
                    value: Any
                    if plain_scalar and _DECIMAL.match(v):  # what resolving + constructing
                        value = float(v)  # a float gives, without a node (most values)
                    elif plain_scalar and _INTEGER.match(v):
                        value = int(v)
                    elif (tag := resolve(ScalarNode, v, e.implicit)) == STR_TAG:
                        value = v
                    elif tag in PLAIN_TAGS:
                        node = ScalarNode(tag, v, e.start_mark, e.end_mark, e.style)
                        try:
                            value = constructors[tag](self, node)
                        except Exception:
                            raise _NotPlain from None
                    else:
                        raise _NotPlain  # a merge key, a timestamp, ...
                    if not stack:
                        root = value
                        break
                    f = stack[-1]
                    if f[0] and f[3]:
                        label = v if len(v) <= 40 else v[:40] + "..."
                        f[3], f[4], f[5], f[6] = False, value, label, e.start_mark.line + 1
                        f[7].append((label, v, f[6]))
                    elif f[0]:
                        f[1][f[4]] = value
                        f[3] = True
                    else:
                        f[1].append(value)
                    continue
                is_map = t is MappingStartEvent
                container: Any = {} if is_map else []
                if stack:
                    f = stack[-1]
                    if f[0]:
                        f[1][f[4]] = container
                        f[3] = True
                    else:
                        f[1].append(container)
                else:
                    root = container
                stack.append([is_map, container, path, True, None, None, None, []])
            if not isinstance(get(), DocumentEndEvent) or not check(StreamEndEvent):
                raise _NotPlain  # several documents: the full path says so
            get()
        except yaml.YAMLError:
            raise _NotPlain from None
        return root, root_line

    # -- constructing: any failure is a YAML error at the node's line
    def construct_object(self, node: Node, deep: bool = False) -> Any:
        try:
            return super().construct_object(node, deep)
        except yaml.YAMLError:
            raise
        except Exception as e:
            where = self.node_paths.get(id(node), "")
            msg = f"cannot read the value {_scalar_key(node)!r} ({e})"
            raise _Refused(where, msg, node.start_mark.line + 1) from None


# YAML 1.2 floats instead of YAML 1.1's (which need a dot, and a sign in the exponent)
SnamoYamlLoader.yaml_implicit_resolvers = {
    k: [(tag, rx) for tag, rx in v if tag != FLOAT_TAG]
    for k, v in Resolver.yaml_implicit_resolvers.items()
}
SnamoYamlLoader.add_implicit_resolver(FLOAT_TAG, YAML12_FLOAT, list("-+0123456789."))


def _children(node: Node) -> list[Node]:
    if isinstance(node, SequenceNode):
        return list(node.value)
    if isinstance(node, MappingNode):
        return [n for kv in node.value for n in kv]
    return []


def check_expansion(root: Node, paths: dict[int, str] | None = None) -> None:
    """Refuse recursive aliases and documents that aliases expand beyond the limits.

    Counts every node as many times as aliases repeat it (what a traversal of the loaded
    data visits) without expanding anything: linear in the composed nodes.
    """
    paths = paths if paths is not None else {}
    size: dict[int, int] = {}
    depth: dict[int, int] = {}
    open_: set[int] = set()
    stack: list[tuple[Node, bool]] = [(root, False)]
    while stack:
        node, done = stack.pop()
        k = id(node)
        if done:
            open_.discard(k)
            kids = _children(node)
            size[k] = 1 + sum(size[id(c)] for c in kids)
            depth[k] = 1 + max((depth[id(c)] for c in kids), default=0)
            line = node.start_mark.line + 1
            if size[k] > MAX_YAML_NODES:
                msg = f"aliases expand the document to more than {MAX_YAML_NODES:,} values"
                raise _Refused(paths.get(k, ""), msg + " (an alias bomb?)", line)
            if depth[k] > MAX_YAML_DEPTH:
                msg = f"aliases nest the document deeper than {MAX_YAML_DEPTH} levels"
                raise _Refused(paths.get(k, ""), msg, line)
            continue
        if k in size:
            continue
        if k in open_:
            line = node.start_mark.line + 1
            msg = "an alias refers to a collection that contains it (a recursive structure)"
            raise _Refused(paths.get(k, ""), msg, line)
        open_.add(k)
        stack.append((node, True))
        stack.extend((c, False) for c in _children(node) if id(c) not in size)


def yaml_error_problem(e: yaml.YAMLError) -> Problem:
    """One :class:`Problem` describing a PyYAML error, with the line of its mark."""
    kind = "YAML error" if isinstance(e, ConstructorError) else "YAML syntax error"
    if isinstance(e, yaml.MarkedYAMLError):
        mark = e.problem_mark or e.context_mark
        what = e.problem or e.context or str(e)
        if mark is not None:
            what += f" (column {mark.column + 1})"
        if e.context and e.problem:
            ctx = e.context
            cm = e.context_mark
            if cm is not None and (mark is None or cm.line != mark.line):
                ctx += f" started on line {cm.line + 1}"
            what += f", {ctx}"
        return Problem("", f"{kind}: {what}", mark.line + 1 if mark else None)
    return Problem("", f"YAML error: {e}")


def prescan(text: str) -> None:
    """Refuse a document of more than :data:`MAX_YAML_NODES` nodes (aliases not
    expanded) from libyaml's events alone, before any node is composed.

    Composing costs some 15 µs a node in Python; this pass costs about 1 µs an event,
    so a 4 MiB file of 700,000 values is refused in a fraction of a second, naming the
    field and line where the limit is crossed. A syntax error ends the pass silently:
    the real parse reports it.
    """
    parser = _EventParser(text)
    get = parser.get_event
    stack: list[list[Any]] = []  # per open collection: [is_map, children seen, label, key]
    n = 0
    try:
        while parser.check_event():
            e = get()
            t = type(e)
            if t is SequenceEndEvent or t is MappingEndEvent:
                stack.pop()
                continue
            if (
                t is not ScalarEvent
                and t is not SequenceStartEvent
                and (t is not MappingStartEvent and t is not AliasEvent)
            ):
                continue
            if stack:
                top = stack[-1]
                if top[0]:  # a mapping: keys and values alternate
                    if top[1] % 2 == 0:
                        top[2] = "<key>"
                        top[3] = e.value if t is ScalarEvent else "<key>"
                    else:
                        top[2] = top[3]
                else:
                    top[2] = top[1]
                top[1] += 1
            n += 1
            if n > MAX_YAML_NODES:
                path = ""
                for level in stack:
                    label = level[2]
                    if isinstance(label, str) and len(label) > 40:
                        label = label[:40] + "..."
                    path = join_path(path, label)
                line = e.start_mark.line + 1
                raise _Refused(path, f"the document has more than {MAX_YAML_NODES:,} values", line)
            if t is SequenceStartEvent:
                stack.append([False, 0, None, None])
            elif t is MappingStartEvent:
                stack.append([True, 0, None, None])
    except yaml.YAMLError:
        return
    finally:
        parser.dispose()


def load_yaml(text: str, source: str) -> tuple[Any, LineMap, list[Problem]]:
    """Parse one YAML document.

    Returns the data, the line map and non-fatal problems (duplicate keys).
    Raises :class:`ScenarioError` on a syntax error or a broken limit.
    """
    was_enabled = gc.isenabled()
    gc.disable()  # no cycles are built here; collections only cost time
    plain = SnamoYamlLoader(text)
    try:
        data, root_line = plain.build_plain()
    except _NotPlain:
        pass
    except _Refused as e:
        raise ScenarioError(source, [e.problem]) from None
    else:
        if root_line is not None:
            plain.lines[""] = root_line
        return data, plain.lines, plain.problems
    finally:
        if was_enabled:
            gc.enable()
        plain.dispose()
    return load_yaml_full(text, source)


def load_yaml_full(text: str, source: str) -> tuple[Any, LineMap, list[Problem]]:
    """:func:`load_yaml` through the node tree: the prescan, the composer with paths and
    limits, the alias checks, the safe constructor. Any document, plain or not."""
    try:
        prescan(text)
    except _Refused as e:
        raise ScenarioError(source, [e.problem]) from None
    loader = SnamoYamlLoader(text)
    was_enabled = gc.isenabled()
    gc.disable()  # the tree is acyclic until constructed; collections only cost time here
    try:
        root = loader.get_single_node()
        if root is None:
            return None, loader.lines, loader.problems
        if loader.aliases:  # otherwise the composed count and depth are the expanded ones
            check_expansion(root, loader.node_paths)
        data = loader.construct_document(root)
    except _Refused as e:
        raise ScenarioError(source, [e.problem]) from None
    except yaml.YAMLError as e:
        raise ScenarioError(source, [yaml_error_problem(e)]) from None
    finally:
        if was_enabled:
            gc.enable()
        loader.dispose()
    loader.lines[""] = root.start_mark.line + 1
    return data, loader.lines, loader.problems
