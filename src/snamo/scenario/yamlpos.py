"""YAML loading that remembers where each value was written.

:func:`load_yaml` parses a document and composes its node tree to build a
:class:`LineMap` from field paths (``world.obstacles[1].polygon``) to 1-based
line numbers, so that validation errors can point at the line.
"""

from __future__ import annotations

import re
from typing import Any

import yaml

from snamo.errors import Problem, ScenarioError


class LineMap(dict[str, int]):
    """Field path -> 1-based line. A mapping entry maps to its key's line, a list item to its own.

    The root path is ``""``.
    """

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


class SnamoYamlLoader(yaml.SafeLoader):
    """SafeLoader that also reads ``1e-3`` (no dot) as a float, as YAML 1.2 does."""


SnamoYamlLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def _scalar_key(node: yaml.Node) -> str:
    return str(node.value) if isinstance(node, yaml.ScalarNode) else f"<{node.tag}>"


def _walk(node: yaml.Node, path: str, lines: LineMap, problems: list[Problem], depth: int) -> None:
    if depth > 64:  # recursive aliases
        return
    if isinstance(node, yaml.MappingNode):
        seen: dict[str, int] = {}
        for key_node, value_node in node.value:
            key = _scalar_key(key_node)
            sub = join_path(path, key)
            line = key_node.start_mark.line + 1
            if key in seen and key != "<<":
                problems.append(
                    Problem(
                        sub,
                        f"duplicate key {key!r} (first on line {seen[key]}); "
                        "YAML would silently keep only the last one",
                        line,
                    )
                )
            seen[key] = line
            lines[sub] = line  # YAML keeps the last of duplicate keys: so do we
            _walk(value_node, sub, lines, problems, depth + 1)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            sub = join_path(path, i)
            lines.setdefault(sub, item.start_mark.line + 1)
            _walk(item, sub, lines, problems, depth + 1)


def yaml_error_problem(e: yaml.YAMLError) -> Problem:
    """One :class:`Problem` describing a PyYAML error, with the line of its mark."""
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
        return Problem("", f"YAML syntax error: {what}", mark.line + 1 if mark else None)
    return Problem("", f"YAML error: {e}")


def load_yaml(text: str, source: str) -> tuple[Any, LineMap, list[Problem]]:
    """Parse one YAML document.

    Returns the data, the line map and non-fatal problems (duplicate keys).
    Raises :class:`ScenarioError` on a syntax error.
    """
    try:
        data = yaml.load(text, Loader=SnamoYamlLoader)  # a SafeLoader subclass
        root = yaml.compose(text, Loader=SnamoYamlLoader)
    except yaml.YAMLError as e:
        raise ScenarioError(source, [yaml_error_problem(e)]) from None
    lines = LineMap()
    problems: list[Problem] = []
    if root is not None:
        lines[""] = root.start_mark.line + 1
        _walk(root, "", lines, problems, 0)
    return data, lines, problems
