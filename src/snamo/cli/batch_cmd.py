"""``snamo batch`` and ``snamo summarize``: batch experiments and their statistics.

``snamo batch SCENARIOS... --planners namo,snamo --seeds 0-4 --out results/`` runs every
(scenario, planner, seed) job on a local process pool (or a Dask cluster with
``--dask``), appending one row per (job, goal) to ``results/results.csv`` as jobs
finish; rerunning the same command resumes. ``snamo summarize results/`` prints the
per-planner statistics and writes ``summary.json`` and plots. See :mod:`snamo.batch`.

``snamo batch`` exits 0 when every job of the batch finished ``ok``, and 3
(:data:`~snamo.cli.common.EXIT_JOBS_FAILED`) when some job errored, timed out or
crashed (now or in an earlier run of the same batch), after running and recording
all the others.
"""

from __future__ import annotations

import signal
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from snamo.cli.common import (
    EXIT_JOBS_FAILED,
    BadInput,
    command,
    console,
    err_console,
    escape,
    folder_option,
    handle_errors,
    output_dir,
    print_wide_table,
)

if TYPE_CHECKING:
    from snamo.batch.runner import BatchStats
    from snamo.batch.worker import JobOutcome


def _fmt_time(s: float | None) -> str:
    if s is None:
        return "?"
    n = round(s)
    h, rem = divmod(n, 3600)
    m, sec = divmod(rem, 60)
    return f"{h}:{m:02d}:{sec:02d}" if h else f"{m}:{sec:02d}"


class _Bar:
    """A rich progress bar: done / total, ok and failed, rate, elapsed and time left."""

    def __init__(self, quiet: bool) -> None:
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

        self.quiet = quiet
        self.progress = Progress(
            TextColumn("[bold]batch"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("[green]{task.fields[ok]} ok[/] · [red]{task.fields[failed]} failed[/]"),
            TextColumn("· {task.fields[rate]} jobs/s · {task.fields[elapsed]} elapsed"),
            TextColumn("· {task.fields[left]} left"),
            console=err_console.get(),
            transient=False,
            disable=quiet,
        )
        self.task: Any = None

    def __call__(self, st: BatchStats, outcome: JobOutcome | None) -> None:
        fields = {
            "ok": st.by_status["ok"],
            "failed": st.failed,
            "rate": f"{st.rate:.2f}",
            "elapsed": _fmt_time(st.elapsed),
            "left": _fmt_time(st.eta) if st.done < st.to_run else "0:00",
        }
        if self.task is None:
            self.progress.start()
            self.task = self.progress.add_task("batch", total=st.to_run, **fields)
        self.progress.update(self.task, completed=st.done, **fields)
        if outcome is not None and outcome.status != "ok" and not self.quiet:
            row = outcome.rows[0]
            self.progress.console.print(
                f"[yellow]{outcome.status}[/]: {escape(Path(row['scenario_path']).name)} · "
                f"{row['planner']} · seed {row['seed']}: {escape(outcome.error or '')}",
                highlight=False,
                soft_wrap=True,
            )

    def stop(self) -> None:
        if self.task is not None:
            self.progress.stop()


def _raise_interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def summary_lines(result: Any) -> list[str]:
    """The lines ``snamo batch`` prints at its end (counts, faults, where the rows are)."""
    st = result.stats
    counts = ", ".join(f"{n} {s}" for s, n in sorted(st.by_status.items())) or "nothing run"
    msg = (
        f"{st.total} jobs: {st.skipped} already done, ran {st.done} ({counts}) "
        f"in {_fmt_time(st.elapsed)}; results in {result.results_csv}"
    )
    if result.parquet is not None:
        msg += f" and {result.parquet}"
    lines = [msg]
    if st.worker_deaths:
        lines.append(
            f"{st.worker_deaths} time(s) a worker process died mid-job and was replaced; "
            f"{st.retried} job(s) were run again (column 'retries' of their rows)"
        )
    if st.previously_failed:
        lines.append(
            f"{st.previously_failed} job(s) recorded error/timeout/crashed by an earlier run "
            "(--retry-failed runs them again)"
        )
    if st.any_failed:
        lines.append(f"some jobs did not finish ok: exit code {EXIT_JOBS_FAILED}")
    return lines


def _report_file(path: Path, results_csv: str) -> Path | None:
    """The run report ``snamo summarize`` was given: a ``.json`` file, or a folder with a
    report.json or compare.json and no results table; None for a batch."""
    if path.is_file():
        return path if path.suffix.lower() == ".json" else None
    if path.is_dir() and not (path / results_csv).is_file():
        for name in ("report.json", "compare.json"):
            if (path / name).is_file():
                return path / name
    return None


def register(app: typer.Typer) -> None:
    @command(app)
    @handle_errors
    def batch(
        scenarios: Annotated[
            list[Path],
            typer.Argument(
                help="Scenario files, or folders (every *.yaml, *.yml, *.svg directly inside, "
                "sorted by name).",
                show_default=False,
            ),
        ],
        planners: Annotated[
            str,
            typer.Option(
                "--planners",
                "-p",
                help="Comma-separated planners; settings may follow, e.g. snamo:max_moves=2.",
            ),
        ] = "namo,snamo",
        seeds: Annotated[
            str, typer.Option("--seeds", "-s", help="Seeds: 0-4, or a list like 0,3,7-9.")
        ] = "0",
        out: Annotated[
            Path,
            typer.Option(
                "--out",
                "-o",
                metavar="DIR",
                parser=folder_option,
                help="Folder of results.csv (created).",
            ),
        ] = Path("results"),
        workers: Annotated[
            int | None,
            typer.Option(
                "--workers",
                "-j",
                help="Worker processes of the local pool or of --dask local "
                "(default: the number of CPUs).",
                show_default=False,
            ),
        ] = None,
        dask: Annotated[
            str | None,
            typer.Option(
                "--dask",
                help="Run on a Dask cluster: a scheduler address (tcp://host:8786), or "
                "'local' for a LocalCluster of --workers processes. Needs snamo\\[dask].",
                show_default=False,
            ),
        ] = None,
        job_timeout: Annotated[
            float | None,
            typer.Option(
                "--job-timeout",
                help="Seconds per job: a job past it stops and is recorded 'timeout' (and "
                "is killed at 2x + 5 s if it does not stop).",
                show_default=False,
            ),
        ] = None,
        occlusion: Annotated[
            bool,
            typer.Option("--occlusion", help="Sensors: walls and obstacles hide what is behind."),
        ] = False,
        push_noise: Annotated[
            float | None,
            typer.Option(
                "--push-noise",
                metavar="F",
                min=0.0,
                max=10.0,
                help="Scale of the push model, as snamo run's (a column of the results): 0 "
                "exact pushes, 1 the scenario's push_model or the built-in one (default: 1 "
                "for a scenario with a push_model, else 0).",
                show_default=False,
            ),
        ] = None,
        drift_tolerance: Annotated[
            float,
            typer.Option(
                "--drift-tolerance",
                metavar="M",
                min=0.001,
                help="Closed loop: re-plan when a pushed obstacle is more than M metres "
                "from where its plan puts it.",
            ),
        ] = 0.15,
        executor: Annotated[
            str,
            typer.Option(
                "--executor",
                metavar="NAME",
                help="How pushed obstacles respond: kinematic or physics (pymunk; the "
                "optional extra physics). A column of the results.",
            ),
        ] = "kinematic",
        diagnose: Annotated[
            bool,
            typer.Option(
                "--diagnose/--no-diagnose",
                help="Give every goal not reached a failure class (planning calls in the "
                "true world: minutes per goal with a many-move planner); --no-diagnose: the "
                "failure_class column empty (a column of the results, part of the job key).",
            ),
        ] = True,
        retry_failed: Annotated[
            bool,
            typer.Option(
                "--retry-failed",
                help="Run the jobs recorded error/timeout/crashed again (their rows replaced).",
            ),
        ] = False,
        quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")] = False,
    ) -> None:
        """Run every (scenario, planner, seed) job and write a results table as it goes.

        Rerunning the same command skips the jobs already in OUT/results.csv (keyed by
        the scenario file's content, planner, seed and settings): an interrupted batch
        resumes where it stopped. Exit code 3 when some job errored, timed out or
        crashed (after running and recording all the others; the rows say why).
        """
        from snamo.batch.jobs import (
            BatchError,
            JobSettings,
            collect_scenarios,
            expand_jobs,
            parse_planners,
            parse_seeds,
        )
        from snamo.batch.runner import run_batch

        try:
            names = parse_planners(planners)
            seed_list = parse_seeds(seeds)
            files = collect_scenarios(scenarios)
            settings = JobSettings.make(
                occlusion=occlusion,
                push_noise=push_noise,
                drift_tolerance=drift_tolerance,
                executor=executor,
                diagnose=diagnose,
            )
            jobs = expand_jobs(files, names, seed_list, settings)
        except BatchError as e:
            raise BadInput(str(e)) from None
        from snamo.cli.run_cmd import check_executor

        check_executor(executor)
        output_dir(out, "--out")
        if jobs.duplicates and not quiet:
            err_console.print(
                f"[yellow]note:[/] {jobs.duplicates} job(s) dropped: files with identical "
                "content give identical jobs"
            )
        if not quiet and dask is None:
            from snamo.cli.run_cmd import warm_up_kernels

            # here, with a progress line when it compiles (the first batch of an
            # installation); the workers' forkserver then loads them from the cache
            warm_up_kernels(show_progress=True)
        bar = _Bar(quiet)
        previous = signal.getsignal(signal.SIGTERM)
        try:
            signal.signal(signal.SIGTERM, _raise_interrupt)
        except ValueError:  # not the main thread
            previous = None
        try:
            result = run_batch(
                jobs.jobs,
                out,
                workers=workers,
                dask=dask,
                job_timeout=job_timeout,
                retry_failed=retry_failed,
                progress=bar,
            )
        except BatchError as e:
            raise BadInput(str(e)) from None
        except KeyboardInterrupt:
            bar.stop()
            err_console.print(
                f"[yellow]interrupted[/]: the finished jobs are in {escape(str(out))}; "
                "run the same command again to resume"
            )
            raise typer.Exit(130) from None
        finally:
            bar.stop()
            if previous is not None:
                signal.signal(signal.SIGTERM, previous)
        for line in summary_lines(result):
            console.print(escape(line), highlight=False, soft_wrap=True)
        if result.stats.any_failed:
            raise typer.Exit(EXIT_JOBS_FAILED)

    @command(app)
    @handle_errors
    def summarize(
        results: Annotated[
            Path,
            typer.Argument(
                help="A batch's folder (or its results.csv); or a run's report.json or "
                "compare.json (or the folder holding it).",
                show_default=False,
            ),
        ],
        out: Annotated[
            Path | None,
            typer.Option(
                "--out",
                "-o",
                parser=folder_option,
                help="Folder for summary.json and the plots (default: the results folder).",
                show_default=False,
            ),
        ] = None,
        plots: Annotated[bool, typer.Option("--plots/--no-plots", help="Write the plots.")] = True,
    ) -> None:
        """Per-planner statistics of a results table; writes summary.json and PNG plots.

        Success rate = goals reached / goals (unfinished jobs' goals count as not
        reached); path cost = transit_length + push_cost * push_length, over reached
        goals; planning time per job (sum over its goals), percentiles p50/p90/p99.
        Given a run's report.json (or compare.json), prints its tables instead: per
        goal, or per robot with the fleet's totals for a multi-robot run.
        """
        from snamo.batch.results import RESULTS_CSV, load_rows
        from snamo.batch.summary import summarize as make_summary
        from snamo.batch.summary import (
            summary_table,
            uncertainty_table,
            write_plots,
            write_summary,
        )

        report = _report_file(results, RESULTS_CSV)
        if report is not None:
            from snamo.cli.report_view import compare_lines, print_all, read_report, report_lines

            data = read_report(report)
            print_all(compare_lines(data) if "planners" in data else report_lines(data))
            return
        src = results / RESULTS_CSV if results.is_dir() else results
        if not src.is_file():
            raise BadInput(f"{results}: no results table (expected {src})")
        folder = output_dir(out if out is not None else src.parent, "--out")
        rows = load_rows(src)
        if not rows:
            raise BadInput(f"{src}: the results table has no complete job")
        summary = make_summary(rows, str(src))
        written = []
        if plots:
            summary["plots"] = [p.name for p in write_plots(rows, folder)]
            written = summary["plots"]
        path = write_summary(summary, folder / "summary.json")
        print_wide_table(summary_table(summary))
        unc = uncertainty_table(summary)
        if unc is not None:
            print_wide_table(unc)
        console.print(
            escape(f"wrote {path}" + (f" and {', '.join(written)}" if written else "")),
            highlight=False,
            soft_wrap=True,
        )
