"""``snamo convert IN -o OUT.yaml``: write any supported scenario as a ``snamo/1`` file.

Reads namosim SVGs, 2019 simulator worlds and ``snamo/1`` files (see
:mod:`snamo.importers`), writes the scenario with
:func:`snamo.scenario.write.save_scenario`, checks that the written file loads back to
the same scenario, and prints a summary and what the import changed.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape

from snamo.cli.common import BadInput, console, err_console, handle_errors, parse_goal_option


@handle_errors
def convert(
    file: Annotated[
        Path,
        typer.Argument(
            help="Input scenario: a namosim SVG, a 2019 simulator world (YAML) or a snamo/1 file.",
            show_default=False,
        ),
    ],
    output: Annotated[
        Path,
        typer.Option("--output", "-o", help="The snamo/1 YAML file to write.", show_default=False),
    ],
    goal: Annotated[
        list[str] | None,
        typer.Option(
            "--goal",
            help="A goal x,y[,yaw_deg] (repeatable, in order); replaces the file's goals. "
            "Needed for 2019 worlds without a <stem>.goals.yaml sidecar.",
            show_default=False,
        ),
    ] = None,
    repair_start: Annotated[
        bool,
        typer.Option(
            "--repair-start",
            help="If the robot starts in collision, move it to the nearest free position "
            "(reported).",
        ),
    ] = False,
    convexify: Annotated[
        bool,
        typer.Option("--convexify", help="Replace concave SVG obstacles by their convex hulls."),
    ] = False,
    force: Annotated[
        bool, typer.Option("--force", "-f", help="Overwrite OUTPUT if it exists.")
    ] = False,
) -> None:
    """Convert a scenario to a snamo/1 file that loads to the same scenario."""
    from snamo.cli.validate_cmd import summary_table
    from snamo.importers import import_file
    from snamo.scenario.load import load_scenario
    from snamo.scenario.write import save_scenario, scenario_to_dict

    if output.exists() and not force:
        raise BadInput(f"{output} exists; use --force to overwrite it")
    if output.suffix.lower() not in (".yaml", ".yml"):
        raise BadInput(f"{output}: the output must be a .yaml or .yml file")
    if output.resolve() == file.expanduser().resolve():
        raise BadInput("the output would overwrite the input")
    result = import_file(file, parse_goal_option(goal), repair_start, convexify)
    s = result.scenario
    save_scenario(s, output)
    back = load_scenario(output)
    back.source = s.source
    if scenario_to_dict(back) != scenario_to_dict(s):  # pragma: no cover - writer invariant
        raise RuntimeError(f"{output} does not load back to the converted scenario")
    for w in result.warnings:
        err_console.print(f"[bold yellow]warning:[/] {escape(w)}", highlight=False, soft_wrap=True)
    console.print(
        f"[bold green]converted[/] {escape(str(file))} ({escape(result.format)}) -> "
        f"{escape(str(output))}",
        highlight=False,
    )
    console.print(summary_table(s))


def register(app: typer.Typer) -> None:
    """Add this module's command to ``app``."""
    app.command("convert")(convert)
