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

from snamo.cli.common import (
    BadInput,
    ConvexifyOpt,
    GoalOpt,
    RepairStartOpt,
    command,
    console,
    err_console,
    escape,
    handle_errors,
    output_file,
    parse_goal_option,
)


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
    goal: GoalOpt = None,
    repair_start: RepairStartOpt = False,
    convexify: ConvexifyOpt = False,
    force: Annotated[
        bool, typer.Option("--force", "-f", help="Overwrite OUTPUT if it exists.")
    ] = False,
) -> None:
    """Convert a scenario to a snamo/1 file that loads to the same scenario."""
    from snamo.cli.validate_cmd import summary_table
    from snamo.importers import import_file, load_scenario
    from snamo.scenario.write import save_scenario, scenario_to_dict

    if output.suffix.lower() not in (".yaml", ".yml"):
        raise BadInput(f"{output}: the output must be a .yaml or .yml file")
    output_file(output, "--output")
    if output.exists() and not force:
        raise BadInput(f"{output} exists; use --force to overwrite it")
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
    command(app, "convert")(convert)
