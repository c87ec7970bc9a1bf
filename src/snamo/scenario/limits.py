"""Limits that keep hostile or broken scenario files cheap to refuse (docs/format.md).

Every input file is read through :func:`read_limited`; the YAML loader
(:mod:`snamo.scenario.yamlpos`), the schema (:mod:`snamo.scenario.schema`), the
geometric checks and the importers enforce the rest. Each limit is far above any
real scenario and low enough that a file at the limit is parsed and refused in
well under two seconds, in bounded memory.
"""

from __future__ import annotations

from pathlib import Path

from snamo.errors import Problem, ScenarioError

#: Largest scenario file (YAML, SVG, map YAML, goals sidecar), bytes.
MAX_FILE_BYTES = 4 * 1024 * 1024
#: Deepest nesting of YAML collections (a scenario needs 8).
MAX_YAML_DEPTH = 32
#: Most robots in one scenario (``robots:``).
MAX_ROBOTS = 1_000
#: Largest step count of a coordination setting (``horizon``, ``wait_max``, ``evade_wait``).
MAX_STEPS_SETTING = 1_000_000
#: Most YAML nodes in a document, counting every alias as the nodes it stands for.
MAX_YAML_NODES = 100_000
#: Longest YAML scalar (string, number or key), characters.
MAX_SCALAR_CHARS = 10_000
#: Largest absolute coordinate (points, poses, bounds, ranges, radius, steps), metres.
MAX_COORD = 1e6
#: Grid resolution range, metres per cell (the grid-cell budget is ``grid.frame.MAX_CELLS``).
MIN_RESOLUTION = 1e-4
MAX_RESOLUTION = 1e3
#: Finest push step, metres.
MIN_PUSH_STEP = 1e-4
#: Longest planning time budget, seconds.
MAX_TIME_BUDGET_S = 1e6
#: Most yaw or field-of-view degrees (any finite angle is wrapped; this bounds the input).
MAX_DEGREES = 1e6
#: Most candidate obstacle pairs (bounding boxes that meet) the overlap check examines.
MAX_OVERLAP_PAIRS = 1_000_000
#: SVG: deepest element nesting, most elements, most numbers in the shapes' geometry
#: (``d``, ``points``), most points after flattening curves (all per file).
MAX_SVG_DEPTH = 256
MAX_SVG_ELEMENTS = 5_000
MAX_SVG_NUMBERS = 200_000
MAX_SVG_POINTS = 200_000
#: ROS map: most walls (merged occupied rectangles) a map may produce.
MAX_MAP_WALLS = 100_000


def read_limited(path: Path, source: str | None = None, what: str = "file") -> bytes:
    """The bytes of ``path``, refused (:class:`ScenarioError`) beyond :data:`MAX_FILE_BYTES`.

    Reads at most one byte more than the limit, so a file growing while read is safe too.
    Missing or unreadable files raise :class:`ScenarioError` as well.
    """
    src = source if source is not None else str(path)
    try:
        with Path(path).open("rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise ScenarioError(src, [Problem("", f"{what} not found: {path}")]) from None
    except OSError as e:
        raise ScenarioError(src, [Problem("", f"cannot read the {what}: {e.strerror}")]) from None
    if len(data) > MAX_FILE_BYTES:
        raise ScenarioError(
            src,
            [
                Problem(
                    "",
                    f"the {what} is larger than {MAX_FILE_BYTES // (1024 * 1024)} MiB, the limit "
                    "for scenario files (a real scenario is a few hundred KiB at most)",
                )
            ],
        )
    return data


def read_text_limited(path: Path, source: str | None = None, what: str = "file") -> str:
    """:func:`read_limited`, decoded as UTF-8 (a decoding error is a :class:`ScenarioError`)."""
    data = read_limited(path, source, what)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        src = source if source is not None else str(path)
        raise ScenarioError(src, [Problem("", f"not a UTF-8 text file ({e.reason})")]) from None
