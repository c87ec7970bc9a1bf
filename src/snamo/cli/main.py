"""The ``snamo`` command line. Each group of commands lives in its own module
and adds itself to the app through a ``register(app)`` function.

The command modules import only typer and the standard library at module level
(their work imports the rest), so that ``snamo --help`` starts in a blink.
"""

from __future__ import annotations

import typer

from snamo.cli import (
    batch_cmd,
    convert_cmd,
    generate_cmd,
    run_cmd,
    show_cmd,
    validate_cmd,
    view_cmd,
)
from snamo.cli.common import Group

app = typer.Typer(
    name="snamo",
    help="Socially-aware Navigation Among Movable Obstacles: plan, simulate, inspect.",
    cls=Group,
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

for _module in (validate_cmd, show_cmd, convert_cmd, run_cmd, view_cmd, generate_cmd, batch_cmd):
    _module.register(app)


def _print_version(value: bool) -> None:
    if value:
        from snamo import __version__

        typer.echo(f"snamo {__version__}")
        raise typer.Exit(0)


@app.callback()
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


def main() -> None:
    run_cmd.as_program[0] = True  # a process of its own: its start-up is the run's
    app()


if __name__ == "__main__":
    main()
