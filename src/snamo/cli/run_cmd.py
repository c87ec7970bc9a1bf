"""``snamo run`` and ``snamo compare``: simulate a scenario end to end.

Tables fit 80 columns (a terminal's default, and what rich falls back to when the
output is piped): short headers with a legend line under the table, the reasons of
failed goals on their own lines, and long planner names numbered with a key.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

from snamo.cli.common import (
    BadInput,
    ConvexifyOpt,
    DiagnoseOpt,
    DriftToleranceOpt,
    ExecutorOpt,
    GoalOpt,
    LayerOpt,
    MaxCellsOpt,
    MaxGoalsOpt,
    OcclusionOpt,
    PushNoiseOpt,
    RepairStartOpt,
    SeedOpt,
    as_program,
    check_layers,
    check_size,
    command,
    console,
    err_console,
    escape,
    folder_option,
    handle_errors,
    load_for_cli,
    locked_output,
    output_dir,
    output_file,
)
from snamo.cli.job_size import DEFAULT_MAX_CELLS, DEFAULT_MAX_GOALS
from snamo.cli.report_view import GOAL_LEGEND, compare_lines, print_all, report_lines
from snamo.cli.report_view import goal_notes as report_goal_notes
from snamo.cli.report_view import goal_table as report_goal_table
from snamo.cli.run_live import check_live, serve, write_scenario

if TYPE_CHECKING:
    from rich.table import Table

    from snamo.scenario.model import Scenario
    from snamo.sim.multi import MultiRunResult
    from snamo.sim.simulator import RunResult, SimOptions

PLANNERS = ("navigation", "namo", "snamo", "stilman")


def check_planner(spec: str) -> None:
    """A planner name, or ``name:field=value:...`` for an ablation (exit 2 if bad)."""
    from snamo.planners import parse_planner_spec

    try:
        parse_planner_spec(spec)
    except ValueError as e:
        raise BadInput(str(e)) from None


def check_executor(name: str) -> None:
    """An executor of :data:`~snamo.sim.executor.EXECUTORS` that can run here (exit 2
    if unknown, or ``physics`` without pymunk)."""
    from snamo.sim.executor import EXECUTORS, ExecutorUnavailable, make_executor

    if name not in EXECUTORS:
        raise BadInput(f"--executor {name!r}: choose one of {', '.join(EXECUTORS)}")
    try:
        make_executor(name)
    except ExecutorUnavailable as e:
        raise BadInput(f"--executor {name}: {e}") from None


def prepare(
    scenario_path: Path | None,
    goals: list[str] | None,
    repair_start: bool = False,
    convexify: bool = False,
    quiet: bool = True,
) -> Scenario:
    """The scenario with the shared loading options (:func:`snamo.cli.common.load_for_cli`);
    unless ``quiet``, a status line says what is being read while it is."""
    if quiet or scenario_path is None:
        return load_for_cli(scenario_path, goals, repair_start, convexify)
    with err_console.status(f"reading {escape(str(scenario_path))}"):
        return load_for_cli(scenario_path, goals, repair_start, convexify)


def warm_up_kernels(show_progress: bool) -> None:
    """Compile or load the grid kernels (:mod:`snamo.sim.warmup`) before any plan; with
    ``show_progress``, a progress line that says what compiles, once per installation."""
    from snamo.sim.warmup import Step, warm_up

    if not show_progress:
        warm_up()
        return
    con = err_console.get()
    told = False
    with con.status("loading the grid kernels") as status:

        def progress(st: Step) -> None:
            nonlocal told
            if not st.compiling:
                return
            status.update(
                f"compiling the grid kernels, once for this installation (numba caches "
                f"them on disk): {st.family}.{st.kernel} ({st.index}/{st.total})"
            )
            if not told and not con.is_terminal:  # no live line in a log: say it once
                con.print(
                    "compiling the grid kernels, once for this installation "
                    "(numba caches them on disk; later runs load them in a fraction of a second)",
                    highlight=False,
                )
            told = True

        warm_up(progress=progress)


def with_ask_to_pass(s: Scenario) -> Scenario:
    """``s`` with every robot's ``ask_to_pass`` on (``snamo run --ask-to-pass``)."""
    import dataclasses

    robots = tuple(dataclasses.replace(r, ask_to_pass=True) for r in s.robots)
    return dataclasses.replace(s, robots=robots)


def simulate(
    s: Scenario,
    planner: str | None,
    seed: int,
    occlusion: bool,
    show_progress: bool,
    push_noise: float | None = None,
    drift_tolerance: float | None = None,
    executor: str = "kinematic",
    diagnose: bool = True,
) -> RunResult | MultiRunResult:
    """Run ``s`` (a :class:`MultiRunResult` when it has several robots); ``planner``
    None: the file's (each robot's own settings in a multi-robot file); ``push_noise``
    and ``drift_tolerance``: :class:`SimOptions` (None: their defaults); ``executor``:
    how pushed obstacles respond (:mod:`snamo.sim.executor`); ``diagnose``: give each
    goal not reached a failure class (:mod:`snamo.sim.diagnose`)."""
    from snamo.sim.diagnose import DIAGNOSING
    from snamo.sim.simulator import SimOptions, Simulation

    t = time.perf_counter()
    warm_up_kernels(show_progress)
    cli_warm_up_s[0] = time.perf_counter() - t
    extra: dict[str, float] = {}
    if drift_tolerance is not None:
        extra["drift_tolerance"] = drift_tolerance
    options = SimOptions(
        occlusion=occlusion,
        push_noise=push_noise,
        executor=executor,
        diagnose=diagnose,
        **extra,
    )
    if s.multi_robot:
        return simulate_multi(s, planner, seed, options, show_progress)
    planner = planner or s.planner.algorithm
    sim = Simulation(s, planner, seed, options)
    if not show_progress:
        return sim.run()
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    n_goals = len(s.robot.goals)
    with Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("{task.fields[info]}"),
        TimeElapsedColumn(),
        console=err_console.get(),
        transient=True,
    ) as bar:
        task = bar.add_task(f"{s.name} · {planner}", total=n_goals, info="")

        def progress(goal: int, steps: int) -> None:
            if steps == DIAGNOSING:  # the checks of why it was not reached may take a while
                info = f"goal {goal + 1}/{n_goals} not reached: diagnosing why"
                bar.update(task, completed=goal, info=info)
            elif steps % 10 == 0:
                bar.update(task, completed=goal, info=f"goal {goal + 1}/{n_goals}, step {steps}")

        result = sim.run(progress)
        bar.update(task, completed=n_goals)
    return result


def simulate_multi(
    s: Scenario, planner: str | None, seed: int, options: SimOptions, show_progress: bool
) -> MultiRunResult:
    """Several robots in lock-step (:mod:`snamo.sim.multi`); the bar counts ticks."""
    from snamo.sim.multi import MultiSimulation

    sim = MultiSimulation(s, planner, seed, options)
    if not show_progress:
        return sim.run()
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    with Progress(
        SpinnerColumn(),
        TextColumn("[bold]{task.description}"),
        TextColumn("{task.fields[info]}"),
        TimeElapsedColumn(),
        console=err_console.get(),
        transient=True,
    ) as bar:
        names = planner or "/".join(sorted({s.planner_of(r).algorithm for r in s.robots}))
        label = f"{s.name} · {names} · {len(s.robots)} robots"
        task = bar.add_task(label, total=None, info="")

        def progress(tick: int) -> None:
            if tick % 10 == 0:
                bar.update(task, info=f"tick {tick}")

        return sim.run(progress)


#: The warm-up the command did before the run (under its progress line), in seconds.
cli_warm_up_s = [0.0]


def process_age_s() -> float:
    """Seconds since this process started (interpreter and imports), from /proc, when it
    is the ``snamo`` program; 0 inside another program or when /proc cannot be read."""
    if not as_program[0]:
        return 0.0
    try:
        start = float(Path("/proc/self/stat").read_text().rsplit(")", 1)[1].split()[19])
        uptime = float(Path("/proc/uptime").read_text().split()[0])
        return max(0.0, uptime - start / os.sysconf("SC_CLK_TCK"))
    except (OSError, ValueError, IndexError):
        return 0.0


def whole_process(report: dict[str, Any], start_up: float, load: float, outputs: float) -> None:
    """Make ``report``'s ``timings_s`` cover the whole process, each part named (the CLI's
    ``start_up``, ``load`` and ``outputs``, and the warm-up it did before the run), and
    ``wall_time_s`` the whole process up to the report (docs/report.md)."""
    tm = dict(report.get("timings_s") or {})
    tm.pop("other", None)
    run_wall = float(report.get("wall_time_s") or 0.0)
    run_parts = sum(tm.values())
    tm["warm_up"] = tm.get("warm_up", 0.0) + cli_warm_up_s[0]
    parts = {"start_up": start_up, "load": load, **tm, "outputs": outputs}
    parts["other"] = max(0.0, run_wall - run_parts)
    report["timings_s"] = parts
    report["wall_time_s"] = sum(parts.values())


def goal_table(result: RunResult, title: str) -> Table:
    """One row per goal and a totals row; fits 80 columns (see :func:`goal_notes`)."""
    return report_goal_table(result.report.to_dict(), title)


def goal_notes(result: RunResult) -> list[str]:
    """The lines under the run table: the legend, then why goals failed and what moved."""
    return [*GOAL_LEGEND, *report_goal_notes(result.report.to_dict())]


def write_json(path: Path, data: object) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".part")
    tmp.write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    tmp.replace(path)


_SUFFIXES = {"gif": ".gif", "mp4": ".mp4", "png": ".png", "mcap": ".mcap", "html": ".html"}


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
    for opt, path in paths.items():
        if path is not None:
            output_file(path, f"--{opt}")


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
    layers: tuple[str, ...] = (),
    html: Path | None = None,
) -> list[str]:
    """Write the requested viewer, animations, final picture and ROS 2 bag; one line each."""
    lines: list[str] = []
    if html is not None:
        from snamo.outputs.viewer import ViewerTooLarge, write_run_viewer

        try:
            vs = write_run_viewer(s, result, html)
        except ViewerTooLarge as e:
            raise BadInput(f"--html: {e} (report.json was written)") from None
        lines.append(f"wrote {vs.path}: {vs.summary()}")
    if gif is not None or mp4 is not None:
        from snamo.outputs.animate import AnimationTooLarge, FrameSize, write_animation

        try:
            stats = write_animation(
                s,
                result,
                gif=gif,
                mp4=mp4,
                every=every,
                fps=fps,
                size=FrameSize(8.0, dpi),
                layers=layers,
            )
        except AnimationTooLarge as e:
            raise BadInput(f"--gif: {e} (report.json was written)") from None
        names = " and ".join(str(p) for p in stats.outputs.values())
        lines.append(
            f"wrote {names}: {stats.frames} frames of {stats.width}×{stats.height} px "
            f"(every {stats.every} steps)"
        )
    if png is not None:
        from snamo.outputs.animate import render_final_png

        lines.append(f"wrote {render_final_png(s, result, png, layers=layers)}")
    if mcap is not None:
        from snamo.outputs.mcap_log import write_mcap

        st = write_mcap(s, result, mcap)
        lines.append(f"wrote {st.path}: {st.summary()}")
    return lines


def compare_table(title: str, names: list[str], totals: dict[str, dict]) -> tuple[Table, list[str]]:
    """The planners side by side (one column each) from their run totals, and the key of
    numbered names."""
    from snamo.cli.report_view import compare_reports

    return compare_reports(title, names, {p: {"totals": totals[p]} for p in names})


def write_traces(result: RunResult | MultiRunResult, out: Path) -> list[Path]:
    """``trace.jsonl`` of a one-robot run; of several robots, ``trace-<id>.jsonl`` per
    robot and ``events.jsonl`` (the coordination events, one JSON object a line)."""
    from snamo.sim.simulator import RunResult

    if isinstance(result, RunResult):
        result.trace.write_jsonl(out / "trace.jsonl")
        return [out / "trace.jsonl"]
    paths = []
    for rid, run in result.runs.items():
        path = out / f"trace-{rid}.jsonl"
        run.trace.write_jsonl(path)
        paths.append(path)
    events = out / "events.jsonl"
    tmp = events.with_suffix(".jsonl.part")
    with tmp.open("w", encoding="utf-8") as f:
        for e in result.events:
            rec = {"tick": e.tick, "kind": e.kind, "robots": list(e.robots), "detail": e.detail}
            f.write(json.dumps(rec) + "\n")
    tmp.replace(events)
    return [*paths, events]


def _print_lines(lines: list[str]) -> None:
    for line in lines:
        console.print(escape(line), highlight=False)


def register(app: typer.Typer) -> None:
    @command(app)
    @handle_errors
    @locked_output("out")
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
            metavar="PLANNER",
            help="navigation | namo | snamo | stilman (default: the file's planner.algorithm); "
            "settings may follow, e.g. snamo:opening_filter=false:push_cost=2.",
        ),
        out: Path = typer.Option(
            Path("snamo-out"),
            "--out",
            "-o",
            metavar="DIR",
            parser=folder_option,
            help="Folder for report.json and trace.jsonl (created; one run at a time).",
        ),
        seed: SeedOpt = 0,
        goal: GoalOpt = None,
        repair_start: RepairStartOpt = False,
        convexify: ConvexifyOpt = False,
        occlusion: OcclusionOpt = False,
        ask_to_pass: bool = typer.Option(
            False,
            "--ask-to-pass",
            help="People: the robot asks a person who blocks the only way (or stands "
            "where it must push) to let it pass (the robots' ask_to_pass: true).",
        ),
        push_noise: PushNoiseOpt = None,
        drift_tolerance: DriftToleranceOpt = 0.15,
        executor: ExecutorOpt = "kinematic",
        diagnose: DiagnoseOpt = True,
        trace: bool = typer.Option(
            True, "--trace/--no-trace", help="Write trace.jsonl and scenario.yaml."
        ),
        quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar or table."),
        gif: Path | None = typer.Option(
            None,
            "--gif",
            metavar="FILE.gif",
            help="Write an animated GIF of the run (see docs/outputs.md).",
        ),
        mp4: Path | None = typer.Option(
            None,
            "--mp4",
            metavar="FILE.mp4",
            help="Write an MP4 video of the run (needs the optional extra mp4: imageio-ffmpeg).",
        ),
        png: Path | None = typer.Option(
            None, "--png", metavar="FILE.png", help="Write a PNG of the final state (150 dpi)."
        ),
        mcap: Path | None = typer.Option(
            None,
            "--mcap",
            metavar="FILE.mcap",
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
        layer: LayerOpt = None,
        html: Path | None = typer.Option(
            None,
            "--html",
            metavar="FILE.html",
            help="Write the run as one HTML file that opens offline in a browser: "
            "timeline, knowledge vs truth, plans, the goal table (docs/outputs.md).",
        ),
        live: int | None = typer.Option(
            None,
            "--live",
            metavar="[PORT]",
            help="After the run, serve it to Foxglove on ws://127.0.0.1:PORT (default "
            "8765; 0: any free port) with the MCAP log's topics, until Ctrl-C. "
            "Needs the optional extra live (foxglove-sdk).",
        ),
        live_speed: float = typer.Option(
            1.0,
            "--live-speed",
            metavar="X",
            help="Pace of --live: X times real time (0: as fast as possible).",
        ),
        max_cells: MaxCellsOpt = DEFAULT_MAX_CELLS,
        max_goals: MaxGoalsOpt = DEFAULT_MAX_GOALS,
    ) -> None:
        """Simulate a scenario: sense, plan, execute, re-plan, goal after goal."""
        start_up = process_age_s()
        t_load = time.perf_counter()
        check_outputs(
            {"gif": gif, "mp4": mp4, "png": png, "mcap": mcap, "html": html}, every, fps, dpi
        )
        check_live(live, live_speed)
        layers = check_layers(layer)
        output_dir(out, "--out")
        s = prepare(scenario, goal, repair_start, convexify, quiet)
        if ask_to_pass:
            s = with_ask_to_pass(s)
        check_size(s, max_cells, max_goals, quiet)
        name = planner or (None if s.multi_robot else s.planner.algorithm)
        if name is not None:
            check_planner(name)
        check_executor(executor)
        load_s = time.perf_counter() - t_load
        cli_warm_up_s[0] = 0.0
        result = simulate(
            s, name, seed, occlusion, not quiet, push_noise, drift_tolerance, executor, diagnose
        )
        t_out = time.perf_counter()
        report = result.report.to_dict()
        whole_process(report, start_up, load_s, 0.0)
        write_json(out / "report.json", report)
        traces = [*write_traces(result, out), write_scenario(s, out)] if trace else []
        lines = write_pictures(
            s,
            result,
            gif=gif,
            mp4=mp4,
            png=png,
            mcap=mcap,
            every=every,
            fps=fps,
            dpi=dpi,
            layers=layers,
            html=html,
        )
        report = result.report.to_dict()
        whole_process(report, start_up, load_s, time.perf_counter() - t_out)
        write_json(out / "report.json", report)  # again, with the outputs' time
        if not quiet:
            if s.multi_robot:
                print_all(report_lines(report))
            else:
                console.print(report_goal_table(report, f"{s.name} · {name} · seed {seed}"))
                _print_lines([*GOAL_LEGEND, *report_goal_notes(report)])
            wrote = f"wrote {out / 'report.json'}"
            if len(traces) == 2:
                wrote += f", {traces[0]} and {traces[1].name}"
            elif traces:  # several robots: a trace each and the coordination events
                wrote += (
                    f", {len(traces) - 2} traces trace-<robot id>.jsonl, events.jsonl "
                    "and scenario.yaml"
                )
            _print_lines([wrote, *lines])
        if live is not None:
            serve(s, result, live, live_speed)

    @command(app)
    @handle_errors
    @locked_output("out")
    def compare(
        scenario: Path | None = typer.Argument(
            None, help="Scenario file. Default: the two-room experiment."
        ),
        planners: str = typer.Option(
            "namo,snamo",
            "--planners",
            metavar="LIST",
            help="Comma-separated planners; settings may follow, e.g. snamo:max_moves=2.",
        ),
        out: Path = typer.Option(
            Path("snamo-out"),
            "--out",
            "-o",
            metavar="DIR",
            parser=folder_option,
            help="Folder for compare.json (created; one command at a time).",
        ),
        seed: SeedOpt = 0,
        goal: GoalOpt = None,
        repair_start: RepairStartOpt = False,
        convexify: ConvexifyOpt = False,
        occlusion: OcclusionOpt = False,
        push_noise: PushNoiseOpt = None,
        drift_tolerance: DriftToleranceOpt = 0.15,
        executor: ExecutorOpt = "kinematic",
        diagnose: DiagnoseOpt = True,
        quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar or table."),
        png: Path | None = typer.Option(
            None,
            "--png",
            metavar="FILE.png",
            help="Write the planners' final states side by side, with their key metrics.",
        ),
        max_cells: MaxCellsOpt = DEFAULT_MAX_CELLS,
        max_goals: MaxGoalsOpt = DEFAULT_MAX_GOALS,
    ) -> None:
        """Run several planners on one scenario and print their metrics side by side."""
        check_outputs({"png": png})
        output_dir(out, "--out")
        s = prepare(scenario, goal, repair_start, convexify, quiet)
        check_size(s, max_cells, max_goals, quiet)
        names = [p.strip() for p in planners.split(",") if p.strip()]
        if not names:
            raise BadInput(f"--planners {planners!r}: choose among {', '.join(PLANNERS)}")
        if len(set(names)) != len(names):
            raise BadInput(f"--planners {planners!r}: a planner is listed twice")
        for p in names:
            check_planner(p)
        check_executor(executor)
        results = {
            p: simulate(
                s, p, seed, occlusion, not quiet, push_noise, drift_tolerance, executor, diagnose
            )
            for p in names
        }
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
            print_all(compare_lines(data))
            _print_lines([f"wrote {out / 'compare.json'}" + (f" and {png}" if png else "")])
