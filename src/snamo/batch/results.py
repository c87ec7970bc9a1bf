"""The results table of a batch: ``results.csv``, one row per (job, robot, goal).

Written as the batch goes: each job's rows are appended in one write, then
flushed and fsync'ed, so a batch killed at any moment loses at most the jobs in
flight. On resume :func:`prepare_results` drops what a kill may have left
behind (a torn last line, a job with fewer rows than its ``job_rows``) by
rewriting the file atomically (temporary file + rename), and returns the keys
of the complete jobs. A job that did not finish (``status`` other than ``ok``)
has exactly one row, with empty metrics and its ``error``. The rows are made by
:mod:`snamo.batch.rows`.

Columns (:data:`COLUMNS`): the job's identity, the planner settings, world
facts, the per-goal metrics of the report schema (``docs/report.md``), the run's
totals over its robots (makespan, waiting, deadlocks), and the run's status,
timings and host. A run with several robots has one row per (robot, goal),
robot after robot (``robot_id``); a run's conflicts are the sum of its rows'.
``path_cost`` is ``transit_length + push_cost * push_length``. Values are plain
CSV: booleans ``true``/``false``, missing values empty, floats in Python's
shortest round-trip form. Only the :data:`VOLATILE_COLUMNS` (timings, host)
differ between two runs of a job.
"""

from __future__ import annotations

import contextlib
import csv
import io
import os
import stat
import tempfile
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

RESULTS_CSV = "results.csv"

#: Job statuses: ran to its end / raised / exceeded --job-timeout / killed its worker.
STATUSES = ("ok", "error", "timeout", "crashed")

#: Planner switches recorded as their own columns (PlannerConfig's boolean fields).
SWITCH_COLUMNS = (
    "allow_moves",
    "social_movability",
    "social_placement",
    "opening_filter",
    "cost_bound",
    "obstacle_ordering",
)

#: (name, type) of every column, in file order.
COLUMNS: tuple[tuple[str, type], ...] = (
    # identity
    ("job_key", str),
    ("scenario_path", str),
    ("scenario_name", str),
    ("scenario_sha256", str),
    ("planner", str),
    ("seed", int),
    ("goal_index", int),
    ("robot_id", str),  # the robot whose goal the row is (robot_0 in one-robot runs)
    ("job_rows", int),
    ("status", str),
    ("error", str),
    # planner and run settings
    ("push_cost", float),
    ("push_step", float),
    ("time_budget_s", float),
    *((s, bool) for s in SWITCH_COLUMNS),
    ("planner_settings", str),
    ("overrides", str),
    ("occlusion", bool),
    ("executor", str),  # kinematic or physics (snamo.sim.executor)
    ("diagnose", bool),  # failure classes decided (false: --no-diagnose, the column empty)
    ("max_steps_per_goal", int),
    ("max_plans_per_goal", int),
    ("push_noise", float),  # the push model's scale the run used (0: exact pushes)
    ("drift_tolerance", float),
    ("job_timeout_s", float),
    # world facts
    ("obstacles", int),
    ("movable_obstacles", int),
    ("walls", int),
    ("taboo_zones", int),
    ("goals", int),  # over all robots
    ("robots", int),
    ("humans", int),  # people in the scenario (issue 22)
    ("world_width", float),
    ("world_height", float),
    ("world_area_m2", float),
    ("resolution", float),
    ("grid_cells", int),
    # per-goal metrics (docs/report.md)
    ("goal_x", float),
    ("goal_y", float),
    ("goal_yaw_deg", float),
    ("reached", bool),
    ("failure", str),
    ("failure_class", str),  # snamo.sim.report.FAILURE_CLASSES (needs_more_moves, ...)
    ("diagnosis", str),  # the checks behind failure_class, as JSON
    ("transit_length", float),
    ("push_length", float),
    ("push_rotation_deg", float),  # stilman: degrees turned holding an obstacle
    ("path_cost", float),
    ("pushes", int),
    ("failed_pushes", int),
    ("obstacles_moved", int),
    ("moved_ids", str),
    ("taboo_intrusions", int),
    ("taboo_intrusion_area", float),
    ("taboo_intruders", str),
    ("placement_cost", float),  # sum over the goal's moved obstacles (snamo.social)
    ("wall_clearance", float),  # sum over the goal's moved obstacles, metres
    ("observations", int),
    ("unidentifiable", str),  # ids, ";"-separated
    ("plans", int),
    ("replans", int),
    ("replan_reasons", str),
    ("planning_time_s", float),
    ("first_plan_time_s", float),
    ("plans_timed_out", int),
    ("expansions", int),  # grid cells the goal's plans expanded (what expansion_budget bounds)
    ("steps", int),
    ("sim_time_s", float),
    ("wait_steps", int),  # several robots: steps waited for others (0 for one robot)
    ("conflicts", int),  # conflicts this robot found during this goal, all kinds
    ("conflict_kinds", str),  # the same by kind, as JSON
    ("evasions", int),
    ("evasion_length", float),
    # people (issue 22, docs/report.md): empty min_human_distance without people
    ("min_human_distance", float),
    ("personal_space_intrusions", int),
    ("personal_space_intrusions_by_person", int),  # of them, entries the person made
    ("personal_space_time_s", float),
    ("human_wait_s", float),
    ("pass_requests", int),
    # pushes that can go wrong (issue 23, docs/report.md)
    ("push_slips", int),
    ("drift_corrections", int),
    ("drift_replans", int),
    ("max_drift", float),
    ("taboo_ends", int),  # moved obstacles ending the goal in a taboo zone (= taboo_intrusions)
    ("taboo_end_depth", float),  # the deepest of them, metres
    ("taboo_ends_foreseeable", int),  # of them, within the expected drift of their plan
    ("taboo_ends_detail", str),  # the report's taboo_ends, as JSON
    ("goal_wall_time_s", float),
    # the run's totals over all robots (docs/report.md), the same on each of its rows
    ("makespan_s", float),
    ("sum_of_times_s", float),
    ("wait_time_s", float),
    ("deadlocks_found", int),
    ("deadlocks_resolved", int),
    # provenance and timing
    ("job_wall_time_s", float),
    ("retries", int),  # times the job was run again because a worker died mid-job
    ("snamo_version", str),
    ("host", str),
    ("worker_pid", int),
    ("started_at", str),
)

COLUMN_NAMES: tuple[str, ...] = tuple(n for n, _ in COLUMNS)
#: The per-goal metric columns (empty in the row of a job that did not finish).
GOAL_COLUMNS: tuple[str, ...] = (
    "goal_index",
    *COLUMN_NAMES[COLUMN_NAMES.index("goal_x") : COLUMN_NAMES.index("goal_wall_time_s") + 1],
)
COLUMN_TYPES: dict[str, type] = dict(COLUMNS)

#: Columns that may differ between two runs of the same job (timings, where it ran).
VOLATILE_COLUMNS = frozenset(
    {
        "planning_time_s",
        "first_plan_time_s",
        "goal_wall_time_s",
        "job_wall_time_s",
        "host",
        "worker_pid",
        "started_at",
        "retries",
    }
)

#: Longest error message kept in the table (characters).
MAX_ERROR = 2000

Row = dict[str, Any]


# --------------------------------------------------------------------------- encoding


def _one_line(text: str) -> str:
    flat = " | ".join(part.strip() for part in str(text).splitlines() if part.strip())
    return flat if len(flat) <= MAX_ERROR else flat[: MAX_ERROR - 3] + "..."


def encode_value(value: Any) -> str:
    """A row value as CSV text (one physical line, always)."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, int):
        return str(value)
    return _one_line(str(value))


def decode_value(text: str, typ: type) -> Any:
    """The inverse of :func:`encode_value` for a column of type ``typ``."""
    if text == "":
        return None
    if typ is bool:
        if text in ("true", "True", "1"):
            return True
        if text in ("false", "False", "0"):
            return False
        raise ValueError(f"not a boolean: {text!r}")
    if typ is int:
        return int(text)
    if typ is float:
        return float(text)
    return text


def encode_rows(rows: Iterable[Row], columns: Sequence[str] = COLUMN_NAMES) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    for row in rows:
        w.writerow([encode_value(row.get(c)) for c in columns])
    return buf.getvalue()


def header_line(columns: Sequence[str] = COLUMN_NAMES) -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow(columns)
    return buf.getvalue()


# --------------------------------------------------------------------------- reading


@dataclass
class ResultsFile:
    """What :func:`read_results` found in a results file."""

    rows: list[Row] = field(default_factory=list)  # rows of complete jobs, file order
    header: list[str] = field(default_factory=list)
    #: Statuses of the complete jobs, by key.
    jobs: dict[str, str] = field(default_factory=dict)
    #: Rows dropped: torn or unparsable lines, incomplete or repeated jobs.
    dropped_rows: int = 0
    torn_tail: bool = False

    @property
    def clean(self) -> bool:
        return not self.dropped_rows and not self.torn_tail and self.header == list(COLUMN_NAMES)


def _decode_row(header: Sequence[str], fields: Sequence[str]) -> Row:
    if len(fields) != len(header):
        raise ValueError(f"{len(fields)} fields, expected {len(header)}")
    row: Row = dict.fromkeys(COLUMN_NAMES)
    for name, text in zip(header, fields, strict=True):
        typ = COLUMN_TYPES.get(name)
        if typ is not None:
            row[name] = decode_value(text, typ)
    if not row["job_key"] or row["status"] not in STATUSES or not row["job_rows"]:
        raise ValueError("missing job_key, status or job_rows")
    return row


def read_results(path: str | Path) -> ResultsFile:
    """Parse a results CSV, keeping only complete jobs (each job's rows once).

    A job is complete when it has exactly ``job_rows`` well-formed rows; a torn last
    line (no final newline) and any row that does not parse are dropped, and so are
    the other rows of a job they belonged to. A job repeated in the file is kept once
    (its first complete occurrence).
    """
    p = Path(path)
    res = ResultsFile()
    if not p.exists():
        return res
    data = p.read_bytes()
    end = data.rfind(b"\n") + 1
    if end < len(data):
        res.torn_tail = True
        data = data[:end]
    text = data.decode("utf-8", errors="replace")
    lines = text.splitlines(keepends=True)
    if not lines:
        return res
    res.header = next(csv.reader([lines[0]]))
    groups: dict[str, list[Row]] = {}
    order: list[str] = []
    bad_keys: set[str] = set()
    for line in lines[1:]:
        if not line.strip():
            continue
        try:
            fields = next(csv.reader([line]))
            row = _decode_row(res.header, fields)
        except (csv.Error, ValueError, StopIteration):
            res.dropped_rows += 1
            # the job this line belonged to is incomplete: drop it when we can tell which
            with contextlib.suppress(Exception):
                bad_keys.add(line.split(",", 1)[0].strip('"'))
            continue
        key = row["job_key"]
        if key not in groups:
            groups[key] = []
            order.append(key)
        groups[key].append(row)
    for key in order:
        g = groups[key]
        n = g[0]["job_rows"]
        complete = key not in bad_keys and len(g) >= n and all(r["job_rows"] == n for r in g[:n])
        if not complete:
            res.dropped_rows += len(g)
            continue
        res.dropped_rows += len(g) - n  # a repeated job: keep its first n rows
        res.rows.extend(g[:n])
        res.jobs[key] = g[0]["status"]
    return res


def load_rows(path: str | Path) -> list[Row]:
    """The rows of the complete jobs of a results file or a batch folder."""
    p = Path(path)
    if p.is_dir():
        p = p / RESULTS_CSV
    if not p.exists():
        raise FileNotFoundError(f"{p}: no results file")
    return read_results(p).rows


# --------------------------------------------------------------------------- writing


def _fsync_dir(folder: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def _umask() -> int:
    """This process's umask (read without changing it where the system tells it)."""
    with contextlib.suppress(OSError, ValueError):
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    mask = os.umask(0o022)  # elsewhere: set and restore
    os.umask(mask)
    return mask


def file_mode(path: Path) -> int:
    """The mode for a file written at ``path``: its current one, else 0666 minus the umask."""
    try:
        return stat.S_IMODE(path.stat().st_mode)
    except OSError:
        return 0o666 & ~_umask()


def write_atomic(path: Path, text: str) -> None:
    """Replace ``path`` with ``text`` (temporary file in the same folder, fsync, rename).

    The file gets the mode a plain ``open`` would give it (the user's umask; an
    existing file keeps its mode), not the temporary file's 0600.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = file_mode(path)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".part", dir=path.parent)
    try:
        with contextlib.suppress(OSError):
            os.fchmod(fd, mode)
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    _fsync_dir(path.parent)


def prepare_results(path: Path, drop_keys: Iterable[str] = ()) -> ResultsFile:
    """Make ``path`` a clean results file to append to; return its complete jobs.

    Creates the file (header only) when missing. Rewrites it atomically, keeping
    only complete jobs, when it has a torn tail, incomplete jobs, an older column set,
    or when jobs in ``drop_keys`` (to be run again) must go.
    """
    res = read_results(path)
    drop = set(drop_keys) & set(res.jobs)
    if path.exists() and res.clean and not drop:
        return res
    if drop:
        res.rows = [r for r in res.rows if r["job_key"] not in drop]
        for k in drop:
            del res.jobs[k]
    write_atomic(path, header_line() + encode_rows(res.rows))
    res.header = list(COLUMN_NAMES)
    return res


class ResultsWriter:
    """Appends each job's rows to a results CSV, durably (one write, flush, fsync)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._f: IO[bytes] | None = open(path, "ab")  # noqa: SIM115 (closed in close())
        self.rows_written = 0

    def write_job(self, rows: Sequence[Row]) -> None:
        assert self._f is not None, "writer is closed"
        self._f.write(encode_rows(rows).encode("utf-8"))
        self._f.flush()
        os.fsync(self._f.fileno())
        self.rows_written += len(rows)

    def close(self) -> None:
        if self._f is not None:
            self._f.close()
            self._f = None

    def __enter__(self) -> ResultsWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def write_parquet(csv_path: Path) -> Path | None:
    """Write ``results.parquet`` beside the CSV when pyarrow is installed (else None)."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return None
    rows = read_results(csv_path).rows
    types = {str: pa.string(), int: pa.int64(), float: pa.float64(), bool: pa.bool_()}
    schema = pa.schema([(n, types[t]) for n, t in COLUMNS])
    table = pa.Table.from_pylist(rows, schema=schema)
    out = csv_path.with_suffix(".parquet")
    tmp = out.with_name(out.name + ".part")
    pq.write_table(table, tmp)
    os.replace(tmp, out)
    return out


def iter_jobs(rows: Iterable[Row]) -> Iterator[tuple[str, list[Row]]]:
    """Rows grouped by job key, in first-seen order."""
    groups: dict[str, list[Row]] = {}
    for r in rows:
        groups.setdefault(r["job_key"], []).append(r)
    yield from groups.items()
