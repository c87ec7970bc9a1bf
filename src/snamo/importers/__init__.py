"""Importers for the community's scenario formats, plus one entry point for all formats.

* namosim's Inkscape SVG scenarios (:mod:`.namosim_svg`) and its YAML form, a ROS map
  with an SVG of movables, goals and robots (:mod:`.namosim_yaml`);
* the paper's 2019 simulator worlds (:mod:`.snamo2019`), goals from the caller or a
  sidecar ``<stem>.goals.yaml``;
* ROS ``map_server`` maps, referenced from a ``snamo/1`` file as ``world.map``
  (:mod:`.rosmap`, used by :mod:`snamo.scenario.load`).

Importing this package registers the first three with
:func:`snamo.scenario.load.register_importer`, so that ``load_scenario(path)`` reads
them (:mod:`snamo.scenario.load` imports it on first need). Each importer builds a
``snamo/1`` dict validated by :func:`~snamo.scenario.load.scenario_from_dict`; its
problems are reported in the imported file's terms (``objects[9].polygon``,
``path#box_1``), with lines.

:func:`load_any` / :func:`import_file` add what ``load_scenario`` cannot take:
replacement goals and the explicit start repair.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from snamo.errors import ScenarioError
from snamo.importers._common import Converted, GoalsArg, PathMap, replace_goals
from snamo.importers._common import repair_start as _repair
from snamo.scenario.limits import read_text_limited
from snamo.scenario.load import register_importer
from snamo.scenario.model import Scenario

__all__ = ["ImportResult", "detect_format", "import_file", "load_any"]


@dataclass
class ImportResult:
    """A loaded scenario and what the import did that the user should know about."""

    scenario: Scenario
    warnings: list[str] = field(default_factory=list)
    format: str = "snamo/1"


def detect_format(path: Path, text: str | None = None) -> str:
    """``"namosim-svg"``, ``"namosim-yaml"``, ``"snamo-sim-2019"``, ``"snamo/1"`` or
    ``"other"``."""
    from snamo.importers.namosim_svg import looks_like_svg
    from snamo.importers.namosim_yaml import looks_like_namosim_yaml
    from snamo.importers.snamo2019 import looks_like_2019

    p = Path(path)
    if text is None:
        try:
            text = read_text_limited(p)
        except ScenarioError:
            return "other"  # load_scenario then says why
    if looks_like_svg(p, text):
        return "namosim-svg"
    if looks_like_namosim_yaml(p, text):
        return "namosim-yaml"
    if looks_like_2019(p, text):
        return "snamo-sim-2019"
    if p.suffix.lower() in (".yaml", ".yml") and re.search(r"^format\s*:", text, re.M):
        return "snamo/1"
    return "other"


def _convert(
    p: Path, fmt: str, goals: GoalsArg | None, convexify: bool, repair: bool
) -> tuple[Converted, Any]:
    """(converted dict, line map or None) for a file of a known format."""
    if fmt == "namosim-svg":
        from snamo.importers import namosim_svg

        return namosim_svg.convert(p, convexify=convexify), None
    if fmt == "namosim-yaml":
        from snamo.importers import namosim_yaml

        return namosim_yaml.convert(p), None
    if fmt == "snamo-sim-2019":
        from snamo.importers import snamo2019

        return snamo2019.convert(p, goals=goals), None
    from snamo.scenario.load import expand_map
    from snamo.scenario.yamlpos import load_yaml

    source = str(p)
    data, lines, problems = load_yaml(read_text_limited(p), source)
    if problems:
        raise ScenarioError(source, problems)
    if repair and isinstance(data, dict):  # the start repair must see the map's walls
        data, lines, map_problems = expand_map(data, p.parent, lines)
        if map_problems:
            raise ScenarioError(source, map_problems)
    return Converted(data, source, PathMap(), [], p.parent), lines


def import_file(
    path: str | Path,
    goals: GoalsArg | None = None,
    repair_start: bool = False,
    convexify: bool = False,
) -> ImportResult:
    """Load any supported scenario file, with the importers' options.

    ``goals`` (``(x, y, yaw_deg)`` each, metres and degrees) replace the file's goals
    (a 2019 world needs them unless it has a sidecar file). ``repair_start`` moves a
    robot that starts in collision to the nearest free position (reported in
    ``warnings`` and appended to the description). ``convexify`` replaces concave
    movable obstacles of an SVG by their convex hulls. Raises :class:`ScenarioError`.
    """
    from snamo.scenario.load import load_scenario, scenario_from_dict

    p = Path(path).expanduser()
    fmt = detect_format(p) if p.is_file() else "other"
    if fmt == "other":  # not ours: load_scenario gives the right message
        s = load_scenario(p)
        if goals is None and not repair_start:
            return ImportResult(s, [], fmt)
        from snamo.scenario.write import scenario_to_dict

        conv, lines = Converted(scenario_to_dict(s), str(p), PathMap(), [], p.parent), None
    else:
        conv, lines = _convert(p, fmt, goals, convexify, repair_start)
    if goals is not None and fmt != "snamo-sim-2019":
        if not isinstance(conv.data, dict):
            raise ScenarioError(conv.source, [])  # pragma: no cover - reported below
        replace_goals(conv.data, goals, conv.source)
        for i in range(len(goals)):
            conv.paths.add(f"robot.goals[{i}]", f"goal {i + 1} (given)")
    warnings = list(conv.warnings)
    if repair_start and isinstance(conv.data, dict):
        msg = _repair(conv.data, conv.source)
        if msg:
            warnings.append(msg)
    try:
        s = scenario_from_dict(conv.data, source=conv.source, lines=lines, base_dir=conv.base_dir)
    except ScenarioError as e:
        raise conv.paths.error(e, conv.source) from None
    s.source = p
    return ImportResult(s, warnings, fmt)


def load_any(
    path: str | Path,
    goals: GoalsArg | None = None,
    repair_start: bool = False,
    convexify: bool = False,
) -> Scenario:
    """:func:`import_file` without the warnings: just the scenario."""
    return import_file(path, goals, repair_start, convexify).scenario


# --------------------------------------------------------------------------- registration


def _detect_svg(path: Path, text: str) -> bool:
    from snamo.importers.namosim_svg import looks_like_svg

    return looks_like_svg(path, text)


def _detect_namosim_yaml(path: Path, text: str) -> bool:
    from snamo.importers.namosim_yaml import looks_like_namosim_yaml

    return looks_like_namosim_yaml(path, text)


def _detect_2019(path: Path, text: str) -> bool:
    from snamo.importers.snamo2019 import looks_like_2019

    return looks_like_2019(path, text)


def _validated_dict(path: Path, fmt: str) -> dict[str, Any]:
    """Convert and validate (so that problems come in the file's terms); the dict."""
    from snamo.scenario.load import scenario_from_dict

    conv, _ = _convert(path, fmt, None, False, False)
    try:
        scenario_from_dict(conv.data, source=conv.source, base_dir=conv.base_dir)
    except ScenarioError as e:
        raise conv.paths.error(e, conv.source) from None
    return conv.data


def _convert_svg(path: Path) -> dict[str, Any]:
    return _validated_dict(path, "namosim-svg")


def _convert_namosim_yaml(path: Path) -> dict[str, Any]:
    return _validated_dict(path, "namosim-yaml")


def _convert_2019(path: Path) -> dict[str, Any]:
    return _validated_dict(path, "snamo-sim-2019")


register_importer(_detect_svg, _convert_svg)
register_importer(_detect_namosim_yaml, _convert_namosim_yaml)
register_importer(_detect_2019, _convert_2019)
