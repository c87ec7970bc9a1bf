"""``snamo generate``: write random ``snamo/1`` worlds (rooms, doorways, furniture).

Deterministic: the same arguments give byte-identical files. Prints the path of each
file written (one a line) on stdout; bad arguments exit 2 with a one-line message.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer

from snamo.cli.common import (
    BadInput,
    command,
    err_console,
    escape,
    folder_option,
    handle_errors,
    output_dir,
)

#: Show a progress bar from this many files on.
PROGRESS_FROM = 5


def _resolution(text: str) -> float | None:
    if text.strip().lower() == "auto":
        return None
    try:
        value = float(text)
    except ValueError:
        raise BadInput(
            f"--resolution must be a number of metres or 'auto' (got {text!r})"
        ) from None
    if not value > 0 or value != value or value == float("inf"):
        raise BadInput(f"--resolution must be positive (got {text!r})")
    return value


def _robots(
    text: str, flag: str = "--robots", what: str = "robots", eg: str = "1,2,4"
) -> list[int]:
    """``--robots``: a count (``3``) or several (``1,2,4``); also ``--humans``."""
    try:
        counts = [int(p) for p in text.split(",") if p.strip()]
    except ValueError:
        counts = []
    if not counts:
        raise BadInput(f"{flag} must be a number of {what}, or several like {eg} (got {text!r})")
    return counts


@handle_errors
def generate(
    output: Annotated[
        Path,
        typer.Option(
            "--output",
            "-o",
            metavar="DIR",
            parser=folder_option,
            help="Folder to write the files to (created).",
        ),
    ],
    rooms: Annotated[int, typer.Option("--rooms", "-r", help="Number of rooms.")] = 4,
    obstacles: Annotated[
        int, typer.Option("--obstacles", "-n", help="Number of obstacles to place.")
    ] = 10,
    size: Annotated[
        str, typer.Option("--size", help="World size WIDTHxHEIGHT in metres, e.g. 20x15.")
    ] = "10x10",
    seed: Annotated[int, typer.Option("--seed", "-s", help="Random seed (>= 0).")] = 0,
    count: Annotated[int, typer.Option("--count", "-k", help="Number of worlds to write.")] = 1,
    goals: Annotated[int, typer.Option("--goals", help="Goals per world, 1 to 3.")] = 2,
    resolution: Annotated[
        str,
        typer.Option(
            "--resolution", help="Grid resolution in metres, or 'auto' (0.05 up to 15 m, else 0.1)."
        ),
    ] = "auto",
    radius: Annotated[float, typer.Option("--radius", help="Robot radius in metres.")] = 0.3,
    blocking: Annotated[
        float,
        typer.Option(
            "--blocking", help="Fraction of the obstacles placed in doorways and the corridor."
        ),
    ] = 0.15,
    corridor: Annotated[
        bool | None,
        typer.Option(
            "--corridor/--no-corridor",
            help="Force or forbid a corridor (default: one from 4 rooms on, when it fits).",
            show_default=False,
        ),
    ] = None,
    carpets: Annotated[
        int | None,
        typer.Option("--carpets", help="Carpet taboo zones (default: rooms/2, at most 8)."),
    ] = None,
    robots: Annotated[
        str,
        typer.Option(
            "--robots",
            metavar="K[,K...]",
            help="Robots per world (a robots: file when more than 1); several counts, e.g. "
            "1,2,4, write each world once per count: the same world with more robots.",
        ),
    ] = "1",
    humans: Annotated[
        str,
        typer.Option(
            "--humans",
            metavar="H[,H...]",
            help="People per world (a humans: list: routes through the doors, or standing); "
            "several counts, e.g. 0,2,5, write each world once per count: the same world "
            "with more people.",
        ),
    ] = "0",
) -> None:
    """Write COUNT random worlds of ROOMS rooms and OBSTACLES obstacles to OUTPUT/<name>.yaml."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeRemainingColumn,
    )

    from snamo.worldgen.generator import GeneratedWorld, generate_files, parse_size
    from snamo.worldgen.layout import GenerationError

    if count < 1:
        raise BadInput(f"--count must be at least 1 (got {count})")
    counts = _robots(robots)
    people = _robots(humans, "--humans", "people", "0,2,5")
    files = count * len(dict.fromkeys(counts)) * len(dict.fromkeys(people))
    options = {
        "goals": goals,
        "resolution": _resolution(resolution),
        "robot_radius": radius,
        "blocking_fraction": blocking,
        "corridor": corridor,
        "carpets": carpets,
    }
    progress = Progress(
        TextColumn("generating"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeRemainingColumn(),
        console=err_console.get(),
        transient=True,
        disable=files < PROGRESS_FROM,
    )
    task = progress.add_task("generate", total=files)
    short: list[str] = []

    def done(path: Path, world: GeneratedWorld) -> None:
        typer.echo(str(path))
        if world.unplaced:
            short.append(f"{path.name}: {world.unplaced} of {world.requested}")
        progress.advance(task)

    t0 = time.perf_counter()
    try:
        dims = parse_size(size)
        output_dir(output, "--output")
        with progress:
            generate_files(
                rooms,
                obstacles,
                dims,
                seed,
                output,
                count,
                on_world=done,
                robots=counts,
                humans=people,
                **options,
            )
    except GenerationError as e:
        raise BadInput(str(e)) from None
    if short:
        err_console.print(
            f"[yellow]note:[/] not every obstacle fitted (left out): {escape('; '.join(short))}",
            highlight=False,
            soft_wrap=True,
        )
    err_console.print(
        f"wrote {files} scenario file{'s' if files != 1 else ''} to {escape(str(output))} "
        f"in {time.perf_counter() - t0:.2f} s",
        highlight=False,
    )


def register(app: typer.Typer) -> None:
    """Add this module's command to ``app``."""
    command(app, "generate")(generate)
