"""The ``snamo`` command line. Each group of commands lives in its own module
and adds itself to an app through a ``register(app)`` function.

The command modules import only typer and the standard library at module level
(their work imports the rest), so that ``snamo --help`` starts in a blink. The
``snamo`` program (:func:`main`) goes further: ``snamo CMD ...`` imports and builds
only the module of ``CMD`` (typer reads the signature of every command it builds),
the same command as in the whole app; anything else (``--help``, ``--version``, an
unknown command) gets the whole app, :data:`app`, which is built on first use.
"""

from __future__ import annotations

import importlib
import os
import sys
from typing import Any

import typer

from snamo.cli.common import Group, as_program

#: Each command and the module (of :mod:`snamo.cli`) that registers it, in the order
#: ``snamo --help`` lists them.
COMMANDS: dict[str, str] = {
    "validate": "validate_cmd",
    "show": "show_cmd",
    "convert": "convert_cmd",
    "run": "run_cmd",
    "compare": "run_cmd",
    "view": "view_cmd",
    "generate": "generate_cmd",
    "batch": "batch_cmd",
    "summarize": "batch_cmd",
}

HELP = "Socially-aware Navigation Among Movable Obstacles: plan, simulate, inspect."

#: Environment defaults of the ``snamo`` program, set unless the user set them.
#: numpy's BLAS starts one thread per core at import and spins them; snamo does no
#: BLAS work that a second thread would speed up (a run's arrays are small, the batch
#: runs one process per job), so one thread (~50 ms of CPU less at every start, and
#: no thread competing with the process on a busy machine).
PROGRAM_ENV: dict[str, str] = {"OPENBLAS_NUM_THREADS": "1"}


def _print_version(value: bool) -> None:
    if value:
        from snamo import __version__

        typer.echo(f"snamo {__version__}")
        raise typer.Exit(0)


def _root(
    version: bool = typer.Option(
        False,
        "--version",
        help="Print the version and exit.",
        callback=_print_version,
        is_eager=True,
    ),
) -> None:
    """Socially-aware Navigation Among Movable Obstacles: plan, simulate, inspect."""


def make_app(commands: list[str] | None = None) -> typer.Typer:
    """The ``snamo`` app with the modules of ``commands`` (None: every command)."""
    names = list(COMMANDS) if commands is None else commands
    new = typer.Typer(
        name="snamo",
        help=HELP,
        cls=Group,
        no_args_is_help=True,
        add_completion=False,
        pretty_exceptions_enable=False,
    )
    for module in dict.fromkeys(COMMANDS[n] for n in names):
        importlib.import_module(f"snamo.cli.{module}").register(new)
    new.callback()(_root)
    return new


_app: list[typer.Typer] = []


def __getattr__(name: str) -> Any:
    """``app``: the whole app (every command), built on first use."""
    if name == "app":
        if not _app:
            _app.append(make_app())
        return _app[0]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def program_app(argv: list[str]) -> typer.Typer:
    """The app ``snamo`` runs for ``argv`` (the arguments after ``snamo``): the invoked
    command's module alone when ``argv`` starts with a command, else the whole app."""
    if argv and argv[0] in COMMANDS:
        return make_app([argv[0]])
    return __getattr__("app")


def _exit_code(e: SystemExit) -> int:
    """The process exit code of ``e``, as Python's own exit gives it (a message: printed
    on stderr, exit code 1)."""
    if e.code is None:
        return 0
    if isinstance(e.code, int):
        return e.code
    print(e.code, file=sys.stderr)
    return 1


def _alone() -> bool:
    """Is the main thread all that is left (no other thread that Python's exit would
    wait for, no child process that it would join), and nothing watching the process (a
    profiler or tracer such as ``python -m cProfile``, which reports after the program
    returns)?"""
    import threading

    if sys.getprofile() is not None or sys.gettrace() is not None:
        return False
    if any(
        t.is_alive() and not t.daemon
        for t in threading.enumerate()
        if t is not threading.main_thread()
    ):
        return False
    mp = sys.modules.get("multiprocessing")
    return mp is None or not mp.active_children()


def exit_now(code: int) -> None:
    """End the ``snamo`` program with ``code`` without Python's teardown of every module
    and object (numba's and llvmlite's alone cost 0.1 to 0.4 s of CPU at every exit, more
    than a whole default run): the ``atexit`` functions run and the standard streams are
    flushed as at a normal exit, the files snamo writes are closed when written. When
    another thread or a child process is still there, or a profiler watches, the normal
    exit instead."""
    import atexit

    if not _alone():
        sys.exit(code)
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            code = code or 1  # as Python does when it cannot flush stdout
    os._exit(code)


def main() -> None:
    for key, value in PROGRAM_ENV.items():
        os.environ.setdefault(key, value)
    as_program[0] = True  # a process of its own: its start-up is the run's
    try:
        program_app(sys.argv[1:])()
    except SystemExit as e:
        exit_now(_exit_code(e))
    exit_now(0)


if __name__ == "__main__":
    main()
