"""Importers for the community's scenario formats, and the one loader for every format.

* namosim's Inkscape SVG scenarios (:mod:`.namosim_svg`) and its YAML form, a ROS map
  with an SVG of movables, goals and robots (:mod:`.namosim_yaml`);
* the paper's 2019 simulator worlds (:mod:`.snamo2019`), goals from the caller or a
  sidecar ``<stem>.goals.yaml``;
* (ROS ``map_server`` maps are part of ``snamo/1`` itself, ``world.map``:
  :mod:`snamo.scenario.rosmap`.)

This package sits above :mod:`snamo.scenario` (which knows only ``snamo/1``): each
importer builds a ``snamo/1`` dict validated by
:func:`~snamo.scenario.load.scenario_from_dict`, its problems reported in the imported
file's terms (``objects[9].polygon``, ``path#box_1``), with lines.

:func:`load_scenario` (``snamo.load_scenario``) reads any supported file: it looks at
the file once (:func:`detect_format`) and hands it to the reader of its format.
:func:`import_file` / :func:`load_any` add replacement goals, the explicit start repair
and convexification. More formats plug in with :func:`register_importer`.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from snamo.errors import Problem, ScenarioError
from snamo.importers._common import Converted, GoalsArg, PathMap, replace_goals
from snamo.importers._common import repair_start as _repair
from snamo.scenario.limits import read_text_limited
from snamo.scenario.load import load_snamo_file, scenario_from_dict
from snamo.scenario.model import Scenario
from snamo.scenario.rosmap import expand_map
from snamo.scenario.yamlpos import load_yaml

__all__ = [
    "IMPORTERS",
    "ImportResult",
    "detect_format",
    "import_file",
    "load_any",
    "load_scenario",
    "register_importer",
]

Detector = Callable[[Path, str], bool]
Converter = Callable[[Path], dict[str, Any]]

#: Importers of further formats ``(detector(path, text) -> bool, converter(path) -> snamo/1
#: dict)``, consulted in order after the built-in formats.
IMPORTERS: list[tuple[Detector, Converter]] = []

_YAML_SUFFIXES = (".yaml", ".yml")


def register_importer(detector: Detector, converter: Converter) -> None:
    """Add an importer (idempotent: the same pair is registered once)."""
    if (detector, converter) not in IMPORTERS:
        IMPORTERS.append((detector, converter))


@dataclass
class ImportResult:
    """A loaded scenario and what the import did that the user should know about."""

    scenario: Scenario
    warnings: list[str] = field(default_factory=list)
    format: str = "snamo/1"


def detect_format(path: Path, text: str | None = None) -> str:
    """``"namosim-svg"``, ``"namosim-yaml"``, ``"snamo-sim-2019"``, ``"snamo/1"`` or
    ``"other"`` (maybe a format of :data:`IMPORTERS`)."""
    from snamo.importers.namosim_svg import looks_like_svg
    from snamo.importers.namosim_yaml import looks_like_namosim_yaml
    from snamo.importers.snamo2019 import looks_like_2019

    p = Path(path)
    if text is None:
        try:
            text = read_text_limited(p)
        except ScenarioError:
            return "other"  # load_scenario then says why
    is_yaml = p.suffix.lower() in _YAML_SUFFIXES
    if is_yaml and re.search(r"^format\s*:", text, re.M):
        return "snamo/1"
    if looks_like_svg(p, text):
        return "namosim-svg"
    if looks_like_namosim_yaml(p, text):
        return "namosim-yaml"
    if looks_like_2019(p, text):
        return "snamo-sim-2019"
    return "other"


def load_scenario(path: str | Path | None = None) -> Scenario:
    """Load and validate a scenario file of any supported format; None loads the
    embedded default (the paper's two-room experiment). Raises :class:`ScenarioError`.

    ``snamo/1`` YAML is read by :mod:`snamo.scenario.load`; namosim SVG, the 2019
    simulator's YAML and registered formats are converted to ``snamo/1`` first.
    """
    if path is None:
        return load_snamo_file(None)
    return _import(Path(path).expanduser(), None, False, False, direct=True).scenario


def _unsupported(p: Path) -> ScenarioError:
    return ScenarioError(
        str(p),
        [
            Problem(
                "",
                f"unsupported scenario file type {p.suffix or '(no suffix)'!r}: expected a "
                f"'snamo/1' YAML file (.yaml or .yml), a namosim SVG (.svg) or a 2019 "
                "S-NAMO simulator YAML file",
            )
        ],
    )


def _convert(
    p: Path, text: str, fmt: str, goals: GoalsArg | None, convexify: bool, repair: bool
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
    source = str(p)
    data, lines, problems = load_yaml(text, source)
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
    return _import(Path(path).expanduser(), goals, repair_start, convexify, direct=False)


def _import(
    p: Path, goals: GoalsArg | None, repair_start: bool, convexify: bool, direct: bool
) -> ImportResult:
    """:func:`import_file`; ``direct``: a ``snamo/1`` file goes straight to
    :func:`load_snamo_file` (every problem at once, no importer hints)."""
    text = read_text_limited(p)  # refuses a missing, special (FIFO, device) or huge file
    fmt = detect_format(p, text)
    conv: Converted | None = None
    if fmt == "other":
        convert = next((conv for detect, conv in IMPORTERS if detect(p, text)), None)
        if convert is not None:
            fmt, conv, lines = (
                "registered",
                Converted(convert(p), str(p), PathMap(), [], p.parent),
                None,
            )
        elif p.suffix.lower() not in _YAML_SUFFIXES:
            raise _unsupported(p)
        else:
            fmt = "snamo/1"  # a YAML file of no other format: its problems as snamo/1
    if fmt == "snamo/1" and direct:
        return ImportResult(load_snamo_file(p, text), [], fmt)
    if conv is None:
        conv, lines = _convert(p, text, fmt, goals, convexify, repair_start)
    if goals is not None and fmt != "snamo-sim-2019" and isinstance(conv.data, dict):
        replace_goals(conv.data, goals, conv.source)  # (not a mapping: reported below)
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
