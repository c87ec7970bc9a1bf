"""``snamo show``: draw a scenario's initial state to a PNG."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from snamo.cli.common import (
    BadInput,
    ConvexifyOpt,
    GoalOpt,
    LayerOpt,
    RepairStartOpt,
    check_layers,
    command,
    handle_errors,
    load_for_cli,
    output_file,
)


@handle_errors
def show(
    file: Annotated[
        Path | None,
        typer.Argument(help="Scenario file; without it, the embedded two-room world."),
    ] = None,
    output: Annotated[Path, typer.Option("--output", "-o", help="PNG file to write.")] = Path(
        "world.png"
    ),
    dpi: Annotated[int, typer.Option("--dpi", help="Resolution, dots per inch.")] = 150,
    size: Annotated[
        float, typer.Option("--size", help="Longer side of the picture, inches.")
    ] = 8.0,
    goal: GoalOpt = None,
    repair_start: RepairStartOpt = False,
    convexify: ConvexifyOpt = False,
    layer: LayerOpt = None,
) -> None:
    """Draw a scenario's initial state to a PNG.

    Walls, obstacles by class and movability, taboo zones, the robot with its sensor
    cones, numbered goals, a scale bar and a legend. Prints the PNG's path and, for
    several robots, one line per robot (id, radius, start, goals).
    """
    if dpi <= 0 or not 0.5 <= size <= 100.0:
        raise BadInput(f"--dpi must be positive and --size within 0.5..100 in (got {dpi}, {size})")
    if not 100 <= dpi * size <= 20_000:
        raise BadInput(
            f"--dpi x --size gives a picture {dpi * size:g} px on its longer side: it must be "
            "100 to 20000 px (smaller leaves no room for text, larger is too big to draw)"
        )
    if output.suffix.lower() != ".png":
        raise BadInput(f"--output must be a .png file (got {output})")
    output_file(output, "--output")
    layers = check_layers(layer)
    scenario = load_for_cli(file, goal, repair_start, convexify)
    from snamo.outputs.render import render_scenario  # matplotlib only when drawing

    typer.echo(render_scenario(scenario, output, dpi=dpi, size=size, layers=layers))
    if scenario.multi_robot:
        from snamo.cli.validate_cmd import robot_lines

        typer.echo(f"{len(scenario.robots)} robots, in priority order:")
        for line in robot_lines(scenario):
            typer.echo(f"  {line}")


def register(app: typer.Typer) -> None:
    """Add this module's command to ``app``."""
    command(app, "show")(show)
