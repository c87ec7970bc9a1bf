"""Shared CLI plumbing: consoles, error handling, exit codes, shared options, output paths.

Exit codes: 0 the command completed (a run whose goals failed still completed),
2 bad input (a clear one-paragraph message naming the file or option, no traceback;
also an output path that cannot be written), 3 ``snamo batch`` finished but some
jobs errored, timed out or crashed (their rows say why), 1 internal error.

Module imports stay light (typer and the standard library): ``snamo --help`` must
not pay for rich, numpy or shapely. Commands import what they use when they run.
"""

from __future__ import annotations

import functools
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, TypeVar

import typer
from typer.core import TyperCommand, TyperGroup, TyperOption

if TYPE_CHECKING:
    from rich.console import Console

    from snamo.scenario.model import Scenario

F = TypeVar("F", bound=Callable[..., Any])

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_BAD_INPUT = 2
#: ``snamo batch``: every job was run and summarised, but some errored or timed out.
EXIT_JOBS_FAILED = 3


class _LazyConsole:
    """A :class:`rich.console.Console` made on first use (rich costs ~50 ms to import)."""

    def __init__(self, **kwargs: Any) -> None:
        self._kwargs = kwargs
        self._console: Console | None = None

    def get(self) -> Console:
        if self._console is None:
            from rich.console import Console

            self._console = Console(**self._kwargs)
        return self._console

    def __getattr__(self, name: str) -> Any:
        return getattr(self.get(), name)


#: Set by the ``snamo`` program (:func:`snamo.cli.main.main`), not when the commands run
#: inside another program (a run's ``start_up`` is then the process's age).
as_program = [False]

console: Any = _LazyConsole()
err_console: Any = _LazyConsole(stderr=True)


def escape(text: str) -> str:
    """``rich.markup.escape``, imported when first needed."""
    from rich.markup import escape as _escape

    return _escape(text)


class BadInput(Exception):
    """Raised by commands for bad command-line input (not a scenario file problem)."""


# --------------------------------------------------------------------------- help


class _CleanHelp:
    """Help without type labels after flags (``<bool>``) and with our metavars."""

    def format_help(self, ctx: Any, formatter: Any) -> None:
        for p in self.get_params(ctx):  # type: ignore[attr-defined]
            p.display_type_rich = _display_type(p)  # type: ignore[method-assign]
        super().format_help(ctx, formatter)  # type: ignore[misc]


def _display_type(p: Any) -> Callable[[Any], str | None]:
    """The type label of a parameter in ``--help``: none for flags, the metavar of an
    option, ``<path>...`` rather than ``<list[Path]>``."""
    orig = getattr(p, "_snamo_display_type", None) or p.display_type_rich
    p._snamo_display_type = orig
    if isinstance(p, TyperOption) and p.is_flag:
        return lambda ctx: None
    if isinstance(p, TyperOption) and p.metavar:
        return lambda ctx: p.metavar

    def label(ctx: Any) -> str | None:
        text = orig(ctx)
        if text and text.startswith("<list[") and text.endswith("]>"):
            return f"<{text[6:-2].lower()}>..."
        return text

    return label


#: Options whose value may be left out (``snamo run --live [PORT]``), and the value then.
OPTIONAL_VALUES: dict[str, str] = {"--live": "8765"}


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


class Command(_CleanHelp, TyperCommand):
    """Every snamo command: clean metavars in ``--help``; an option of
    :data:`OPTIONAL_VALUES` given without a value (last, or before another option or an
    argument that is not a number) gets its default value."""

    def parse_args(self, ctx: Any, args: list[str]) -> list[str]:
        names = {o for p in self.params for o in getattr(p, "opts", ())}
        out: list[str] = []
        for i, a in enumerate(args):
            out.append(a)
            if a in OPTIONAL_VALUES and a in names:
                nxt = args[i + 1] if i + 1 < len(args) else None
                if nxt is None or not _is_number(nxt):
                    out.append(OPTIONAL_VALUES[a])
        return super().parse_args(ctx, out)


class Group(_CleanHelp, TyperGroup):
    """The ``snamo`` group: clean metavars in ``--help``."""


def command(app: typer.Typer, name: str | None = None) -> Callable[[F], F]:
    """``app.command(name)`` with snamo's help formatting."""
    return app.command(name, cls=Command)


# --------------------------------------------------------------------------- errors


def _scenario_message(e: Any) -> str:
    """A ScenarioError as one paragraph; a lone file-level problem as ``FILE: message``."""
    if len(e.problems) == 1 and not e.problems[0].path and e.problems[0].line is None:
        return f"{e.source}: {e.problems[0].message}"
    return e.format(limit=50)


def handle_errors(func: F) -> F:
    """Turn user-facing errors into a message and an exit code, never a traceback.

    Set ``SNAMO_DEBUG=1`` to get the traceback of an internal error.
    """

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        from snamo.errors import ScenarioError

        def fail(message: str, code: int, label: str = "error") -> typer.Exit:
            err_console.print(
                f"[bold red]{label}:[/] {escape(message)}", highlight=False, soft_wrap=True
            )
            return typer.Exit(code)

        try:
            return func(*args, **kwargs)
        except typer.Exit:
            raise
        except ScenarioError as e:
            raise fail(_scenario_message(e), EXIT_BAD_INPUT) from None
        except BadInput as e:
            raise fail(str(e), EXIT_BAD_INPUT) from None
        except KeyboardInterrupt:
            err_console.print("[yellow]interrupted[/]")
            raise typer.Exit(130) from None
        except OSError as e:
            if os.environ.get("SNAMO_DEBUG") or not e.filename:
                if os.environ.get("SNAMO_DEBUG"):
                    raise
                raise fail(_internal(e), EXIT_INTERNAL, "internal error") from None
            # an output (or input) path the system refused: the user's to fix
            raise fail(f"{e.filename}: {e.strerror or e}", EXIT_BAD_INPUT) from None
        except Exception as e:
            if os.environ.get("SNAMO_DEBUG"):
                raise
            raise fail(_internal(e), EXIT_INTERNAL, "internal error") from None

    return wrapper  # type: ignore[return-value]


def _internal(e: BaseException) -> str:
    return f"{type(e).__name__}: {e} (set SNAMO_DEBUG=1 for the traceback; please report it)"


# --------------------------------------------------------------------------- tables


def short_headers(names: list[str], limit: int = 12) -> tuple[list[str], list[str]]:
    """Column headers for names (planners) and the key lines for the ones numbered.

    A name longer than ``limit`` (an ablation's settings) is shown as ``#i``, with the
    key ``#i = name`` under the table: the part of the names that tells them apart is
    never cut.
    """
    headers, key = [], []
    for i, n in enumerate(names, 1):
        if len(n) <= limit:
            headers.append(n)
        else:
            headers.append(f"#{i}")
            key.append(f"#{i} = {n}")
    return headers, key


def print_wide_table(table: Any) -> None:
    """Print a metric-by-column table so that nothing is cut at the console's width.

    Long column headers are numbered with a key below; if the table is still wider
    than the console (many columns, wide cells), each column is printed as a block
    of ``metric: value`` lines instead.
    """
    from rich import box

    con = console.get()
    names = [str(c.header) for c in table.columns[1:]]
    headers, key = short_headers(names)
    for col, h in zip(table.columns[1:], headers, strict=True):
        col.header = h
    for col in table.columns:
        col.no_wrap = True
    table.box, table.show_edge, table.pad_edge = box.SIMPLE_HEAD, False, False
    natural = con.measure(table, options=con.options.update_width(10_000)).maximum
    if natural <= con.width:
        con.print(table)
        for line in key:
            con.print(escape(line), highlight=False)
        return
    labels = [str(c) for c in table.columns[0]._cells]
    if table.title:
        con.print(escape(str(table.title)), highlight=False)
    for name, col in zip(names, table.columns[1:], strict=True):
        con.print(escape(name), style="bold", highlight=False)
        for label, value in zip(labels, col._cells, strict=True):
            con.print(f"  {escape(label)}: {escape(str(value))}", highlight=False)


# --------------------------------------------------------------------------- output paths


def _probe(folder: Path, option: str, path: Path) -> None:
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as e:
        raise BadInput(f"{option} {path}: cannot write in {folder} ({e.strerror})") from None


def folder_option(raw: str | Path) -> Path:
    """Typer ``parser`` of an output-folder option: an empty value is refused (``Path("")``
    would be the current folder, silently)."""
    if isinstance(raw, Path):
        return raw
    if not raw.strip():
        raise typer.BadParameter(
            "must not be empty: give a folder (e.g. snamo-out; '.' for the current folder)"
        )
    return Path(raw)


def locked_output(param: str, option: str = "--out") -> Callable[[F], F]:
    """Decorator: the command holds the lock of its output folder (the value of its
    ``param`` argument, created first) while it runs, so that a second command writing
    the same folder is refused (exit 2) instead of silently replacing its files
    (:mod:`snamo.locks`, the lock ``snamo batch`` takes too)."""

    def deco(func: F) -> F:
        @functools.wraps(func)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            from snamo.locks import FolderLock

            folder = output_dir(Path(kwargs[param]), option)
            busy = (
                "another snamo command is writing its results here; wait for it to end, "
                f"or give another {option}"
            )
            with FolderLock(folder, busy, BadInput):
                return func(*args, **kwargs)

        return wrapper  # type: ignore[return-value]

    return deco


def output_dir(path: Path, option: str) -> Path:
    """Create the output folder ``path`` (with its parents) and check it is writable."""
    if path.exists() and not path.is_dir():
        raise BadInput(f"{option} {path}: exists and is not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise BadInput(f"{option} {path}: cannot create the folder ({e.strerror})") from None
    _probe(path, option, path)
    return path


def output_file(path: Path, option: str) -> Path:
    """Check that the file ``path`` can be written: not a folder, in a writable folder."""
    if path.is_dir():
        raise BadInput(f"{option} {path}: is a folder; give a file name")
    folder = path.parent
    if not folder.exists():
        raise BadInput(f"{option} {path}: the folder {folder} does not exist")
    if not folder.is_dir():
        raise BadInput(f"{option} {path}: {folder} is not a folder")
    _probe(folder, option, path)
    return path


# --------------------------------------------------------------------------- job size


def _count_option(raw: str | int) -> int:
    from snamo.cli.job_size import parse_count
    from snamo.grid.frame import MAX_CELLS

    if isinstance(raw, int):
        return raw
    try:
        n = parse_count(raw)
    except ValueError as e:
        raise typer.BadParameter(str(e)) from None
    if not 1 <= n <= MAX_CELLS:
        raise typer.BadParameter(f"must be within 1..{MAX_CELLS:,} (the grid limit), got {n:,}")
    return n


#: The limits on the size of a run (:mod:`snamo.cli.job_size`).
MaxCellsOpt = Annotated[
    int,
    typer.Option(
        "--max-cells",
        metavar="N",
        parser=_count_option,
        help="Refuse worlds of more grid cells than this (e.g. 4M, 250k; at most 25M); "
        "a long job prints its estimated memory and time first.",
    ),
]
MaxGoalsOpt = Annotated[
    int,
    typer.Option("--max-goals", metavar="N", min=1, help="Refuse files with more goals than this."),
]


def check_size(s: Scenario, max_cells: int, max_goals: int, quiet: bool) -> None:
    """Refuse a job above the limits (exit 2); print the estimate of a long one."""
    from snamo.cli.job_size import check_job_size

    _, line = check_job_size(s, max_cells, max_goals)
    if line is not None and not quiet:
        err_console.print(escape(line), highlight=False, soft_wrap=True)


# --------------------------------------------------------------------------- loading

#: The loading options every command that reads a scenario accepts.
GoalOpt = Annotated[
    list[str] | None,
    typer.Option(
        "--goal",
        metavar="X,Y[,YAW]",
        help="A goal x,y[,yaw_deg] in metres and degrees (repeatable, in order); replaces "
        "the file's goals. Needed for 2019 worlds without a <stem>.goals.yaml sidecar.",
        show_default=False,
    ),
]
RepairStartOpt = Annotated[
    bool,
    typer.Option(
        "--repair-start",
        help="If the robot starts in collision, move it to the nearest free position (and say so).",
    ),
]
ConvexifyOpt = Annotated[
    bool,
    typer.Option("--convexify", help="Replace concave SVG obstacles by their convex hulls."),
]
#: Simulation options shared by ``run`` and ``compare``.
SeedOpt = Annotated[
    int,
    typer.Option("--seed", help="Seed (runs are deterministic for a scenario and seed)."),
]
OcclusionOpt = Annotated[
    bool,
    typer.Option("--occlusion", help="Sensors: walls and obstacles hide what is behind them."),
]
PushNoiseOpt = Annotated[
    float | None,
    typer.Option(
        "--push-noise",
        metavar="F",
        min=0.0,
        max=10.0,
        help="Scale of the push model (pushes drift, turn and slip; docs/format.md, "
        "push_model): 0 exact pushes, 1 the scenario's push_model or the built-in one "
        "(default: 1 when the scenario has a push_model, else 0). Seeded by --seed.",
    ),
]
ExecutorOpt = Annotated[
    str,
    typer.Option(
        "--executor",
        metavar="NAME",
        help="How pushed obstacles respond: kinematic (exactly with the robot, or under "
        "--push-noise) or physics (a 2D rigid-body engine, pymunk: mass, floor friction, "
        "contact; needs the optional extra physics). docs/design.md, physics executor.",
    ),
]
DiagnoseOpt = Annotated[
    bool,
    typer.Option(
        "--diagnose/--no-diagnose",
        help="Give every goal not reached a failure class (a few planning calls in the "
        "true world, which can take minutes with a many-move planner); --no-diagnose: "
        "failure_class null (docs/report.md).",
    ),
]
DriftToleranceOpt = Annotated[
    float,
    typer.Option(
        "--drift-tolerance",
        metavar="M",
        min=0.001,
        help="Closed loop under --push-noise: re-plan when the pushed obstacle, as the robot "
        "senses it, is more than M metres from where its plan puts it.",
    ),
]

#: Map layers a picture can add under the world (``--layer``).
MAP_LAYERS = ("social",)

LayerOpt = Annotated[
    list[str] | None,
    typer.Option(
        "--layer",
        metavar="NAME",
        help="Add a map layer under the world (repeatable): social (the social occupation "
        "cost as a heat map).",
        show_default=False,
    ),
]


def check_layers(names: list[str] | None) -> tuple[str, ...]:
    """The ``--layer`` names, checked (unknown: exit 2)."""
    out = tuple(names or ())
    bad = [n for n in out if n not in MAP_LAYERS]
    if bad:
        raise BadInput(f"--layer {bad[0]}: unknown layer (known: {', '.join(MAP_LAYERS)})")
    return out


def load_or_default(path: Path | None) -> Scenario:
    """Load a scenario file (any supported format), or the embedded default when None."""
    from snamo.importers import load_scenario

    return load_scenario(path)


def load_for_cli(
    path: Path | None,
    goals: list[str] | None = None,
    repair_start: bool = False,
    convexify: bool = False,
) -> Scenario:
    """Load a scenario with the shared loading options (the embedded default when None).

    ``--goal`` replaces its goals (validated like the file's: a 2019 world needs them
    unless it has a sidecar goals file); ``--repair-start`` moves a robot that starts
    in collision to the nearest free position; ``--convexify`` makes concave SVG
    obstacles convex. The importers' warnings are printed on stderr.
    """
    extra = parse_goal_option(goals)
    if extra is None and not repair_start and not convexify:
        return load_or_default(path)
    from snamo.importers import import_file

    if path is None:
        from importlib.resources import as_file

        from snamo.scenario.load import default_scenario_path

        with as_file(default_scenario_path()) as p:
            result = import_file(p, extra, repair_start, convexify)
        result.scenario.source = None
    else:
        result = import_file(path, extra, repair_start, convexify)
    for w in result.warnings:
        err_console.print(f"[yellow]warning:[/] {escape(w)}", highlight=False, soft_wrap=True)
    return result.scenario


def parse_goal_option(values: list[str] | None) -> list[tuple[float, float, float]] | None:
    """``--goal x,y[,yaw_deg]`` values as ``(x, y, yaw_deg)``; None when none given."""
    if not values:
        return None
    goals = []
    for v in values:
        try:
            parts = [float(p) for p in v.split(",")]
        except ValueError:
            parts = []
        if len(parts) not in (2, 3) or not all(abs(p) < 1e9 for p in parts):
            raise BadInput(f"--goal {v!r}: expected x,y or x,y,yaw_deg in metres and degrees")
        goals.append((parts[0], parts[1], parts[2] if len(parts) == 3 else 0.0))
    return goals
