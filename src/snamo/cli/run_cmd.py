"""``snamo run`` and ``snamo compare``: simulate a scenario end to end."""

from __future__ import annotations

import json
from importlib.resources import as_file
from pathlib import Path
from typing import TYPE_CHECKING

import typer
from rich.markup import escape
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from snamo.cli.common import (
    BadInput,
    console,
    err_console,
    handle_errors,
    load_or_default,
    parse_goal_option,
)

if TYPE_CHECKING:
    from snamo.scenario.model import Scenario
    from snamo.sim.simulator import RunResult

PLANNERS = ("navigation", "namo", "snamo")


def check_planner(spec: str) -> None:
    """A planner name, or ``name:field=value:...`` for an ablation (exit 2 if bad)."""
    from snamo.planners import parse_planner_spec

    try:
        parse_planner_spec(spec)
    except ValueError as e:
        raise BadInput(str(e)) from None


def prepare(
    scenario_path: Path | None, goals: list[str] | None, repair_start: bool = False
) -> Scenario:
    """Load the scenario (any supported format; the embedded default when None).

    ``--goal`` replaces its goals (validated like the file's: a 2019 world needs
    them unless it has a sidecar goals file); ``--repair-start`` moves a robot
    that starts in collision to the nearest free position, and says so.
    """
    extra = parse_goal_option(goals) or []
    if scenario_path is None:
        s = load_or_default(None)
        if not extra and not repair_start:
            return s
        from snamo.importers import import_file
        from snamo.scenario.load import default_scenario_path

        with as_file(default_scenario_path()) as path:
            result = import_file(path, extra or None, repair_start)
        result.scenario.source = None
    else:
        from snamo.importers import import_file

        result = import_file(scenario_path, extra or None, repair_start)
    for w in result.warnings:
        err_console.print(f"[yellow]warning:[/] {escape(w)}", highlight=False)
    return result.scenario


def simulate(
    s: Scenario, planner: str, seed: int, occlusion: bool, show_progress: bool
) -> RunResult:
    from snamo.grid.warmup import warm_up
    from snamo.sim.simulator import SimOptions, Simulation

    if show_progress:
        with err_console.status("loading the grid kernels (compiled once, on the first run)"):
            warm_up()
    sim = Simulation(s, planner, seed, SimOptions(occlusion=occlusion))
    if not show_progress:
        return sim.run()
    n_goals = len(s.robot.goals)
    with Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("{task.fields[info]}"),
        TimeElapsedColumn(),
        console=err_console,
        transient=True,
    ) as bar:
        task = bar.add_task(f"{s.name} · {planner}", total=n_goals, info="")

        def progress(goal: int, steps: int) -> None:
            if steps % 10 == 0:
                bar.update(task, completed=goal, info=f"goal {goal + 1}/{n_goals}, step {steps}")

        result = sim.run(progress)
        bar.update(task, completed=n_goals)
    return result


def goal_table(result: RunResult, title: str) -> Table:
    """One row per goal and a totals row (lengths in metres, times in seconds)."""
    rep = result.report
    t = Table(title=title, title_justify="left")
    for col in ("goal", "reached", "transit", "push", "pushes", "moved", "taboo", "obs",
                "replans", "plan s", "steps"):  # fmt: skip
        t.add_column(col, justify="left" if col in ("reached", "moved") else "right")
    for g in rep.goals:
        t.add_row(
            str(g.index + 1),
            "[green]yes[/]" if g.reached else f"[red]no[/]: {escape(g.failure or '')}",
            f"{g.transit_length:.2f}",
            f"{g.push_length:.2f}",
            str(g.pushes),
            ", ".join(m.id for m in g.moved) or "-",
            str(g.taboo_intrusions),
            str(g.observations),
            str(g.replans),
            f"{g.planning_time_s:.3f}",
            str(g.steps),
        )
    tot = rep.totals()
    t.add_row(
        "all",
        f"{tot['reached']}/{tot['goals']}",
        f"{tot['transit_length']:.2f}",
        f"{tot['push_length']:.2f}",
        str(tot["pushes"]),
        str(tot["obstacles_moved"]),
        str(tot["taboo_intrusions"]),
        str(tot["observations"]),
        str(tot["replans"]),
        f"{tot['planning_time_s']:.3f}",
        str(tot["steps"]),
        style="bold",
    )
    t.caption = (
        "lengths in m; taboo: moved obstacles in a taboo zone at the end of the goal; "
        "obs: observation detours (c0) executed"
    )
    return t


def write_json(path: Path, data: object) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".part")
    tmp.write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    tmp.replace(path)


_SUFFIXES = {"gif": ".gif", "mp4": ".mp4", "png": ".png", "mcap": ".mcap"}


def check_outputs(
    paths: dict[str, Path | None], every: int | None = None, fps: float = 10.0, dpi: float = 80.0
) -> None:
    """Validate picture/bag options before simulating (so a bad option fails fast)."""
    for opt, path in paths.items():
        if path is not None and path.suffix.lower() != _SUFFIXES[opt]:
            raise BadInput(f"--{opt} must be a {_SUFFIXES[opt]} file (got {path})")
    if every is not None and every < 1:
        raise BadInput(f"--every must be at least 1 (got {every})")
    if not 0.1 <= fps <= 100.0:
        raise BadInput(f"--fps must be within 0.1..100 (got {fps})")
    if not 10.0 <= dpi <= 600.0:
        raise BadInput(f"--dpi must be within 10..600 (got {dpi})")
    if paths.get("mp4") is not None:
        import importlib.util

        if importlib.util.find_spec("imageio_ffmpeg") is None:
            raise BadInput(
                "--mp4 needs the optional extra imageio-ffmpeg (it bundles ffmpeg): "
                "pip install 'snamo[mp4]', or use --gif"
            )


def write_pictures(
    s: Scenario,
    result: RunResult,
    *,
    gif: Path | None,
    mp4: Path | None,
    png: Path | None,
    mcap: Path | None,
    every: int | None,
    fps: float,
    dpi: float,
) -> list[str]:
    """Write the requested animations, final picture and ROS 2 bag; one line each."""
    lines: list[str] = []
    if gif is not None or mp4 is not None:
        from snamo.outputs.animate import AnimationTooLarge, FrameSize, write_animation

        try:
            stats = write_animation(
                s, result, gif=gif, mp4=mp4, every=every, fps=fps, size=FrameSize(8.0, dpi)
            )
        except AnimationTooLarge as e:
            raise BadInput(f"--gif: {e} (report.json was written)") from None
        names = " and ".join(str(p) for p in stats.outputs.values())
        lines.append(f"wrote {names}: {stats.summary()}")
    if png is not None:
        from snamo.outputs.animate import render_final_png

        lines.append(f"wrote {render_final_png(s, result, png)}")
    if mcap is not None:
        from snamo.outputs.mcap_log import write_mcap

        st = write_mcap(s, result, mcap)
        lines.append(f"wrote {st.path}: {st.summary()}")
    return lines


def register(app: typer.Typer) -> None:
    @app.command()
    @handle_errors
    def run(
        scenario: Path | None = typer.Argument(
            None,
            help="Scenario file (snamo/1 YAML or an importable format). "
            "Default: the paper's two-room experiment.",
        ),
        planner: str | None = typer.Option(
            None,
            "--planner",
            "-p",
            help="navigation | namo | snamo (default: the file's planner.algorithm); "
            "settings may follow, e.g. snamo:opening_filter=false:push_cost=2.",
        ),
        out: Path = typer.Option(
            Path("snamo-out"), "--out", "-o", help="Folder for report.json and trace.jsonl."
        ),
        seed: int = typer.Option(
            0, "--seed", help="Seed (runs are deterministic for a scenario and seed)."
        ),
        goal: list[str] | None = typer.Option(
            None,
            "--goal",
            help="x,y[,yaw_deg]: replaces the scenario's goals (repeatable, in order).",
        ),
        occlusion: bool = typer.Option(
            False, "--occlusion", help="Sensors: walls and obstacles hide what is behind them."
        ),
        repair_start: bool = typer.Option(
            False, "--repair-start", help="Move a robot that starts in collision to free space."
        ),
        trace: bool = typer.Option(True, "--trace/--no-trace", help="Write trace.jsonl."),
        quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar or table."),
        gif: Path | None = typer.Option(
            None, "--gif", help="Write an animated GIF of the run (see docs/outputs.md)."
        ),
        mp4: Path | None = typer.Option(
            None,
            "--mp4",
            help="Write an MP4 video of the run (needs the optional extra mp4: imageio-ffmpeg).",
        ),
        png: Path | None = typer.Option(
            None, "--png", help="Write a PNG of the final state (150 dpi)."
        ),
        mcap: Path | None = typer.Option(
            None,
            "--mcap",
            help="Write a ROS 2 bag (MCAP storage) for Foxglove, RViz or ros2 bag play.",
        ),
        every: int | None = typer.Option(
            None,
            "--every",
            help="Animate every k-th step (default: the smallest k giving at most ~300 frames).",
        ),
        fps: float = typer.Option(10.0, "--fps", help="Animation frames per second."),
        dpi: float = typer.Option(
            80.0, "--dpi", help="Animation resolution; the longer side is 8 in (80 dpi: 640 px)."
        ),
    ) -> None:
        """Simulate a scenario: sense, plan, execute, re-plan, goal after goal."""
        check_outputs({"gif": gif, "mp4": mp4, "png": png, "mcap": mcap}, every, fps, dpi)
        s = prepare(scenario, goal, repair_start)
        name = planner or s.planner.algorithm
        check_planner(name)
        result = simulate(s, name, seed, occlusion, not quiet)
        out.mkdir(parents=True, exist_ok=True)
        write_json(out / "report.json", result.report.to_dict())
        if trace:
            result.trace.write_jsonl(out / "trace.jsonl")
        lines = write_pictures(
            s, result, gif=gif, mp4=mp4, png=png, mcap=mcap, every=every, fps=fps, dpi=dpi
        )
        if not quiet:
            console.print(goal_table(result, f"{s.name} · {name} · seed {seed}"))
            console.print(
                f"wrote {out / 'report.json'}" + (f" and {out / 'trace.jsonl'}" if trace else "")
            )
            for line in lines:
                console.print(line, highlight=False)

    @app.command()
    @handle_errors
    def compare(
        scenario: Path | None = typer.Argument(
            None, help="Scenario file. Default: the two-room experiment."
        ),
        planners: str = typer.Option(
            "namo,snamo",
            "--planners",
            help="Comma-separated planners; settings may follow, e.g. snamo:max_moves=2.",
        ),
        out: Path = typer.Option(Path("snamo-out"), "--out", "-o", help="Folder for compare.json."),
        seed: int = typer.Option(0, "--seed"),
        goal: list[str] | None = typer.Option(None, "--goal", help="x,y[,yaw_deg], repeatable."),
        occlusion: bool = typer.Option(False, "--occlusion"),
        repair_start: bool = typer.Option(False, "--repair-start"),
        quiet: bool = typer.Option(False, "--quiet", "-q"),
        png: Path | None = typer.Option(
            None,
            "--png",
            help="Write the planners' final states side by side, with their key metrics.",
        ),
    ) -> None:
        """Run several planners on one scenario and print their metrics side by side."""
        check_outputs({"png": png})
        s = prepare(scenario, goal, repair_start)
        names = [p.strip() for p in planners.split(",") if p.strip()]
        if not names:
            raise BadInput(f"--planners {planners!r}: choose among {', '.join(PLANNERS)}")
        for p in names:
            check_planner(p)
        results = {p: simulate(s, p, seed, occlusion, not quiet) for p in names}
        table = Table(title=f"{s.name} · seed {seed}", title_justify="left")
        table.add_column("metric")
        for p in names:
            table.add_column(p, justify="right")
        totals = {p: r.report.totals() for p, r in results.items()}
        rows = [
            ("goals reached", lambda t: f"{t['reached']}/{t['goals']}"),
            ("transit length (m)", lambda t: f"{t['transit_length']:.2f}"),
            ("push length (m)", lambda t: f"{t['push_length']:.2f}"),
            ("pushes", lambda t: str(t["pushes"])),
            ("failed pushes", lambda t: str(t["failed_pushes"])),
            ("obstacles moved", lambda t: str(t["obstacles_moved"])),
            ("taboo intrusions", lambda t: str(t["taboo_intrusions"])),
            ("taboo area (m²)", lambda t: f"{t['taboo_intrusion_area']:.2f}"),
            ("observations", lambda t: str(t["observations"])),
            ("plans / replans", lambda t: f"{t['plans']} / {t['replans']}"),
            ("planning time (s)", lambda t: f"{t['planning_time_s']:.3f}"),
            ("steps", lambda t: str(t["steps"])),
        ]
        for label, fmt in rows:
            table.add_row(label, *(fmt(totals[p]) for p in names))
        data = {
            "scenario": s.name,
            "seed": seed,
            "planners": {p: r.report.to_dict() for p, r in results.items()},
        }
        write_json(out / "compare.json", data)
        if png is not None:
            from snamo.outputs.compare_png import render_compare_png

            render_compare_png(s, results, png)
        if not quiet:
            console.print(table)
            console.print(f"wrote {out / 'compare.json'}" + (f" and {png}" if png else ""))
