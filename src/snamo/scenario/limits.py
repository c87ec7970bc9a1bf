"""Limits that keep hostile or broken scenario files cheap to refuse (docs/format.md).

Every input file is read through :func:`read_limited`; the YAML loader
(:mod:`snamo.scenario.yamlpos`), the schema (:mod:`snamo.scenario.schema`), the
geometric checks and the importers enforce the rest. Each limit is far above any
real scenario and low enough that a file at the limit is parsed and refused in
well under two seconds, in bounded memory.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from snamo.errors import Problem, ScenarioError

#: Largest scenario file (YAML, SVG, map YAML, goals sidecar), bytes.
MAX_FILE_BYTES = 4 * 1024 * 1024
#: Deepest nesting of YAML collections (a scenario needs 8).
MAX_YAML_DEPTH = 32
#: Most robots in one scenario (``robots:``).
MAX_ROBOTS = 1_000
#: People (``humans:``): most people, their radius range (m: a child to a wheelchair),
#: fastest walk (m/s: a run indoors is absurd), longest wait or yield delay (s).
MAX_HUMANS = 1_000
MIN_HUMAN_RADIUS = 0.1
MAX_HUMAN_RADIUS = 1.0
MAX_HUMAN_SPEED = 3.0
MAX_HUMAN_WAIT_S = 3_600.0
#: Largest step count of a coordination setting (``horizon``, ``wait_max``, ``evade_wait``).
MAX_STEPS_SETTING = 1_000_000
#: Most YAML nodes in a document, counting every alias as the nodes it stands for.
MAX_YAML_NODES = 100_000
#: Longest YAML scalar (string, number or key), characters.
MAX_SCALAR_CHARS = 10_000
#: Longest id (of a wall, obstacle, taboo zone or robot; SVG ``id`` and ``agent_id``), characters.
MAX_ID_CHARS = 200
#: Largest absolute coordinate (points, poses, bounds, ranges, radius, steps), metres.
MAX_COORD = 1e6
#: Grid resolution range, metres per cell (the grid-cell budget is ``grid.frame.MAX_CELLS``).
MIN_RESOLUTION = 1e-4
MAX_RESOLUTION = 1e3
#: Finest push step, metres.
MIN_PUSH_STEP = 1e-4
#: Longest planning time budget, seconds.
MAX_TIME_BUDGET_S = 1e6
#: Most pairs of meeting (touching or overlapping) obstacles and walls the overlap check
#: examines, and most overlaps it reports.
MAX_OVERLAP_PAIRS = 200_000
MAX_OVERLAP_PROBLEMS = 20
#: SVG: deepest element nesting, most elements, most numbers in the shapes' geometry
#: (``d``, ``points``), most points after flattening curves (all per file).
MAX_SVG_DEPTH = 256
MAX_SVG_ELEMENTS = 5_000
MAX_SVG_NUMBERS = 200_000
MAX_SVG_POINTS = 200_000
#: ROS map: largest image file (PGM/PNG), bytes (a 5,000 x 5,000 8-bit PGM is 25 MB).
MAX_MAP_IMAGE_BYTES = 64 * 1024 * 1024
#: ROS map: most walls (merged occupied rectangles) a map may produce.
MAX_MAP_WALLS = 100_000


def _kind(mode: int) -> str:
    for test, name in (
        (stat.S_ISDIR, "a folder"),
        (stat.S_ISFIFO, "a FIFO (named pipe)"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return name
    return "not a regular file"


def read_limited(
    path: Path, source: str | None = None, what: str = "file", limit: int = MAX_FILE_BYTES
) -> bytes:
    """The bytes of ``path``, refused (:class:`ScenarioError`) beyond ``limit`` bytes.

    Only regular files are read: a folder, FIFO, device or socket is refused without
    reading from it (it is opened non-blocking, so a FIFO with no writer cannot hang),
    as is a path with a NUL byte. Reads at most one byte more than the limit, so a
    file growing while read is safe too. Missing or unreadable files raise
    :class:`ScenarioError` as well.
    """
    src = source if source is not None else str(path)
    shown = str(path).replace("\x00", "\\0")

    named = "" if src == str(path) else f" {shown}"  # the message's source names it already

    def refuse(msg: str) -> ScenarioError:
        return ScenarioError(src, [Problem("", msg)])

    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags)
    except ValueError:  # embedded null byte
        raise refuse(f"the {what} path {shown!r} contains a NUL byte") from None
    except FileNotFoundError:
        raise refuse(f"no such {what}" + (f": {shown}" if named else "")) from None
    except IsADirectoryError:
        raise refuse(f"the {what}{named} is a folder, not a file") from None
    except OSError as e:
        raise refuse(f"cannot read the {what}{named}: {e.strerror}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise refuse(f"the {what}{named} is {_kind(st.st_mode)}, not a regular file")
        if st.st_size > limit:
            raise refuse(_too_big(what, limit))
        try:
            os.set_blocking(fd, True)
            with os.fdopen(fd, "rb", closefd=False) as f:
                data = f.read(limit + 1)
        except OSError as e:
            raise refuse(f"cannot read the {what}{named}: {e.strerror}") from None
    finally:
        os.close(fd)
    if len(data) > limit:
        raise refuse(_too_big(what, limit))
    return data


def _too_big(what: str, limit: int) -> str:
    size = f"{limit // (1024 * 1024)} MiB" if limit >= 1024 * 1024 else f"{limit:,} bytes"
    if limit == MAX_FILE_BYTES:
        return (
            f"the {what} is larger than {size}, the limit for scenario files (a real "
            "scenario is a few hundred KiB at most)"
        )
    return f"the {what} is larger than {size}, the limit for this kind of file"


def read_text_limited(path: Path, source: str | None = None, what: str = "file") -> str:
    """:func:`read_limited`, decoded as UTF-8 (a decoding error is a :class:`ScenarioError`)."""
    data = read_limited(path, source, what)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        src = source if source is not None else str(path)
        raise ScenarioError(src, [Problem("", f"not a UTF-8 text file ({e.reason})")]) from None
