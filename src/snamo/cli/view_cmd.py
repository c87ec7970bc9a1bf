"""``snamo view``: the HTML viewer of a run folder that ``snamo run`` wrote."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from snamo.cli.common import BadInput, command, console, escape, handle_errors, output_file


@handle_errors
def view(
    folder: Annotated[
        Path,
        typer.Argument(
            help="The --out folder of a snamo run: report.json, trace.jsonl (or "
            "trace-<id>.jsonl and events.jsonl) and scenario.yaml."
        ),
    ],
    output: Annotated[
        Path, typer.Option("--output", "-o", metavar="FILE.html", help="HTML file to write.")
    ] = Path("run.html"),
    scenario: Annotated[
        Path | None,
        typer.Option(
            "--scenario",
            metavar="FILE",
            help="The scenario the run was made on, for a folder without scenario.yaml "
            "(written by an older snamo).",
        ),
    ] = None,
) -> None:
    """Write a run as one HTML file that opens offline in any browser.

    The world, taboo zones and the social cost layer, each robot's knowledge against
    the truth, plans and pushes, a timeline with play/pause and speed, and the goal
    table of report.json (docs/outputs.md). The same file as snamo run --html.
    """
    if output.suffix.lower() != ".html":
        raise BadInput(f"--output must be a .html file (got {output})")
    output_file(output, "--output")
    from snamo.outputs.viewer import (
        RunFolderError,
        ViewerTooLarge,
        read_run_folder,
        write_viewer,
    )

    try:
        s, report, traces, events = read_run_folder(folder, scenario)
        stats = write_viewer(s, report, traces, output, events=events)
    except (RunFolderError, ViewerTooLarge) as e:
        raise BadInput(str(e)) from None
    except ValueError as e:  # records that do not fit the scenario
        raise BadInput(f"{folder}: the traces do not match the scenario ({e})") from None
    console.print(escape(f"wrote {stats.path}: {stats.summary()}"), highlight=False)


def register(app: typer.Typer) -> None:
    command(app)(view)
