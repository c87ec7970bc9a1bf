"""Running a batch: jobs out to a ``concurrent.futures`` executor, rows into the table.

Executors: a local :class:`~concurrent.futures.ProcessPoolExecutor` (``forkserver``
context where the platform has it, else ``spawn``: never ``fork``, which is unsafe
with numba's and the executor's threads), or a Dask cluster's executor
(``distributed.Client(address).get_executor()``; ``"local"`` starts a
``LocalCluster`` of processes). The parent keeps at most one job per worker
thread in flight (so that a job's time since submission is its run time, which the
failure attribution below relies on; more in flight would hide Dask's per-task
latency for jobs of a few milliseconds, nothing more) and writes each job's rows as
soon as it completes.

Failures (the job-side limits are in :mod:`snamo.batch.worker`):

* a job that raises returns an ``error`` row from the worker;
* a job past ``--job-timeout`` stops itself and returns a ``timeout`` row;
* a worker that dies (``os._exit``, segfault, out of memory, killed from outside, or
  the watchdog's kill at the hard limit ``2 T + grace``) breaks a process pool:
  every job in flight fails with ``BrokenProcessPool``. The parent recreates the
  pool and finds the culprit: jobs in flight for longer than the hard limit are
  (recorded ``timeout``) and the others are resubmitted; else every job that was in
  flight is re-run *in isolation* (one job in flight), and a job that breaks the
  pool again alone is recorded ``crashed`` (or ``timeout`` past the hard limit). A
  job whose worker was killed once by something else so runs again and completes.
  Innocent jobs are run again, never recorded twice. Every re-run is on
  record: the job's rows have ``retries`` (how many times it was submitted again),
  and :class:`BatchStats` counts the worker deaths and the jobs re-run.
* On Dask (where the watchdog kills the Dask worker process, which its nanny
  restarts) the scheduler reschedules the tasks of a dead worker itself and fails the
  culprit with ``KilledWorker`` (``--dask local`` sets ``allowed-failures`` to 0,
  so that a crash is not retried); the parent also abandons (records ``timeout``
  and cancels) a job still unfinished a slack past the hard limit.

Interrupted (Ctrl-C, SIGTERM, kill -9), a batch loses at most the jobs in flight:
rerun the same command to resume (see :mod:`snamo.batch.results`). Pool workers die
with the batch (see :func:`snamo.batch.worker.die_with_parent`), and a batch that ends
leaves no process behind (its pool and forkserver are stopped).
"""

from __future__ import annotations

import contextlib
import logging
import os
import time
from collections import Counter, deque
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, CancelledError, Future, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from snamo.batch.backends import DaskBackend, PoolBackend, check_dask
from snamo.batch.jobs import BatchError, Job
from snamo.batch.results import (
    RESULTS_CSV,
    ResultsWriter,
    Row,
    prepare_results,
    write_parquet,
)
from snamo.batch.rows import make_rows, scenario_facts, settings_values
from snamo.batch.worker import (
    JobOutcome,
    JobSpec,
    hooks_from_env,
    run_job,
)
from snamo.locks import FolderLock

#: Seconds added to ``2 * --job-timeout`` for the hard limit (the watchdog's kill).
HARD_GRACE_S = 5.0
#: Extra seconds the parent waits past the hard limit before abandoning a Dask job, or
#: (last resort, should the watchdog not fire) killing a process pool's workers.
PARENT_SLACK_S = 10.0
POLL_S = 0.1

log = logging.getLogger(__name__)


def hard_limit(job_timeout: float | None, grace: float = HARD_GRACE_S) -> float | None:
    """Wall time after which a job that ignored its deadline is killed."""
    return None if job_timeout is None else 2.0 * job_timeout + grace


# --------------------------------------------------------------------------- progress


@dataclass
class BatchStats:
    """Counts for the progress display and the final summary line."""

    total: int  # jobs in the batch
    skipped: int  # already in the results table
    to_run: int
    done: int = 0
    by_status: Counter[str] = field(default_factory=Counter)
    started: float = field(default_factory=time.perf_counter)
    resubmitted: int = 0  # submissions of jobs run again after a worker died
    worker_deaths: int = 0  # times a worker died mid-job (the pool was replaced)
    retried: int = 0  # distinct jobs run again after a worker died
    previously_failed: int = 0  # skipped jobs recorded error/timeout/crashed earlier

    @property
    def failed(self) -> int:
        return self.done - self.by_status["ok"]

    @property
    def any_failed(self) -> bool:
        """Some job of the batch (run now or recorded earlier) did not finish ``ok``."""
        return self.failed > 0 or self.previously_failed > 0

    @property
    def elapsed(self) -> float:
        return time.perf_counter() - self.started

    @property
    def rate(self) -> float:
        """Jobs per second so far."""
        e = self.elapsed
        return self.done / e if e > 0 else 0.0

    @property
    def eta(self) -> float | None:
        """Seconds left at the current rate (None before the first job)."""
        return (self.to_run - self.done) / self.rate if self.done else None


ProgressHook = Callable[[BatchStats, JobOutcome | None], None]


@dataclass
class BatchResult:
    results_csv: Path
    parquet: Path | None
    stats: BatchStats


# --------------------------------------------------------------------------- the batch


@dataclass
class _Flight:
    job: Job
    t_submit: float
    isolated: bool = False


class _Batch:
    def __init__(
        self,
        backend: PoolBackend | DaskBackend,
        writer: ResultsWriter,
        stats: BatchStats,
        job_timeout: float | None,
        grace: float,
        hooks: tuple[tuple[str, str], ...],
        progress: ProgressHook | None,
    ) -> None:
        self.backend = backend
        self.writer = writer
        self.stats = stats
        self.timeout = job_timeout
        self.grace = grace
        self.hard = hard_limit(job_timeout, grace)
        self.hooks = hooks
        self._scenarios: dict[str, Any] = {}  # sha -> Scenario | None, for parent-made rows
        self.progress = progress
        self.pending: deque[Job] = deque()
        self.suspects: deque[Job] = deque()
        self.inflight: dict[Future[JobOutcome], _Flight] = {}
        self._bytes: dict[str, bytes] = {}
        #: Times each job was submitted again after a worker died (job key -> count).
        self.retries: Counter[str] = Counter()

    # -- submission -------------------------------------------------------------------
    def _spec(self, job: Job) -> JobSpec:
        data = self._bytes.get(job.scenario_path)
        if data is None:
            data = Path(job.scenario_path).read_bytes()
            if len(self._bytes) > 64:
                self._bytes.clear()
            self._bytes[job.scenario_path] = data
        return JobSpec(job, data, self.timeout, self.hard, True, self.hooks)

    def _submit(self, job: Job, isolated: bool) -> bool:
        """Submit one job; False when the pool turned out to be broken (job re-queued)."""
        try:
            spec = self._spec(job)
        except OSError as e:
            self._record_parent(job, "error", f"cannot read the scenario file: {e.strerror}")
            return True
        try:
            fut = self.backend.executor().submit(run_job, spec)
        except BrokenProcessPool:
            (self.suspects if isolated else self.pending).appendleft(job)
            self._on_break([])
            return False
        self.inflight[fut] = _Flight(job, time.perf_counter(), isolated)
        return True

    def _fill(self) -> None:
        if self.suspects:
            if not self.inflight:
                self._submit(self.suspects.popleft(), isolated=True)
            return
        while self.pending and len(self.inflight) < self.backend.capacity():
            if not self._submit(self.pending.popleft(), isolated=False):
                return

    # -- results ----------------------------------------------------------------------
    def _record(self, outcome: JobOutcome) -> None:
        n = self.retries.get(outcome.key, 0)
        for row in outcome.rows:
            row["retries"] = n
        self.writer.write_job(outcome.rows)
        self.stats.done += 1
        self.stats.by_status[outcome.status] += 1
        if self.progress is not None:
            self.progress(self.stats, outcome)

    def _record_parent(
        self, job: Job, status: str, message: str, wall: float | None = None
    ) -> None:
        """Rows for a job without an outcome of its own (its worker died); ``wall`` is
        the time since its submission."""
        facts, settings = self._facts_for(job)
        rows = make_rows(
            job,
            status,
            error=message,
            facts=facts,
            settings=settings,
            job_timeout_s=self.timeout,
            wall_time_s=wall,
            host=self.backend.host,
        )
        self._record(JobOutcome(job.key, status, rows, message, wall or 0.0))

    def _facts_for(self, job: Job) -> tuple[Row | None, Row | None]:
        """World facts and planner settings, loading the scenario here (never planning)."""
        from dataclasses import asdict

        from snamo.importers import load_scenario
        from snamo.planners.config import config_for

        if job.scenario_sha256 not in self._scenarios:
            s = None
            with contextlib.suppress(Exception):
                s = load_scenario(job.scenario_path)
            self._scenarios[job.scenario_sha256] = s
        s = self._scenarios[job.scenario_sha256]
        if s is None:
            return None, None
        settings = None
        with contextlib.suppress(Exception):
            cfg = config_for(job.planner, s, **dict(job.settings.overrides))
            settings = settings_values(asdict(cfg))
        return scenario_facts(s), settings

    def _culprit(self, fl: _Flight, now: float, why: str) -> None:
        elapsed = now - fl.t_submit
        if self.hard is not None and elapsed >= self.hard:
            self._record_parent(
                fl.job,
                "timeout",
                f"killed at the hard limit of {self.hard:g} s (2 x --job-timeout "
                f"{self.timeout:g} s + {self.grace:g} s): the job did not stop at its deadline",
                elapsed,
            )
        else:
            self._record_parent(
                fl.job,
                "crashed",
                f"the worker process died while running this job ({why}: a segfault, "
                "os._exit, out of memory, ...)",
                elapsed,
            )

    def _on_break(self, items: list[_Flight]) -> None:
        """A process pool broke: every job in flight failed. Find the culprit."""
        now = time.perf_counter()
        for fut in list(self.inflight):  # the rest of the flight failed with it
            items.append(self.inflight.pop(fut))
            fut.cancel()
        self.backend.reset()
        if not items:
            return
        self.stats.worker_deaths += 1
        hung = [it for it in items if self.hard is not None and now - it.t_submit >= self.hard]
        rest = [it for it in items if it not in hung]
        for it in hung:
            self._culprit(it, now, "BrokenProcessPool")
        if len(rest) == 1 and rest[0].isolated:  # broke the pool twice, the second time alone
            self._culprit(rest[0], now, "BrokenProcessPool")
            return
        self.stats.resubmitted += len(rest)
        for it in rest:
            if not self.retries[it.job.key]:
                self.stats.retried += 1
            self.retries[it.job.key] += 1
        if hung:  # the hung job explains the break: the others run again as before
            self.pending.extendleft(reversed([it.job for it in rest]))
        else:  # no way to tell (a worker may also be killed from outside): each alone
            self.suspects.extend(it.job for it in rest)

    def _collect(self) -> None:
        done, _ = wait(list(self.inflight), timeout=POLL_S, return_when=FIRST_COMPLETED)
        broken: list[_Flight] = []
        now = time.perf_counter()
        for fut in done:
            fl = self.inflight.pop(fut, None)
            if fl is None:
                continue
            try:
                outcome = fut.result()
            except CancelledError:
                continue
            except BrokenProcessPool:
                broken.append(fl)
                continue
            except KeyboardInterrupt:
                raise
            except BaseException as e:
                if type(e).__name__ == "KilledWorker":  # Dask: the worker died with it
                    self._culprit(fl, now, "KilledWorker")
                    continue
                raise BatchError(f"the executor failed: {type(e).__name__}: {e}") from e
            self._record(outcome)
        if broken:
            self._on_break(broken)
        self._overdue(now)

    def _overdue(self, now: float) -> None:
        if self.hard is None:
            return
        late = [
            (f, fl)
            for f, fl in self.inflight.items()
            if now - fl.t_submit > self.hard + PARENT_SLACK_S
        ]
        if not late:
            return
        if self.backend.kind == "dask":
            for f, fl in late:
                f.cancel()
                del self.inflight[f]
                self._record_parent(
                    fl.job,
                    "timeout",
                    f"no result {self.hard + PARENT_SLACK_S:g} s after submission "
                    f"(hard limit {self.hard:g} s): abandoned on the Dask worker",
                    now - fl.t_submit,
                )
        else:  # the watchdog should have killed it: kill the pool, the break handles it
            log.warning("job(s) past the hard limit: killing the pool's workers")
            self.backend.kill_workers()

    def run(self, jobs: Sequence[Job]) -> None:
        self.pending.extend(jobs)
        if self.progress is not None:
            self.progress(self.stats, None)
        while self.pending or self.suspects or self.inflight:
            self._fill()
            if self.inflight:
                self._collect()


def run_batch(
    jobs: Sequence[Job],
    out: str | Path,
    *,
    workers: int | None = None,
    dask: str | None = None,
    job_timeout: float | None = None,
    retry_failed: bool = False,
    hard_grace_s: float = HARD_GRACE_S,
    progress: ProgressHook | None = None,
    hooks: tuple[tuple[str, str], ...] | None = None,
) -> BatchResult:
    """Run every job not yet in ``out/results.csv``, appending their rows as they finish.

    ``workers`` defaults to ``os.cpu_count()``. ``dask`` is a scheduler address, or
    ``"local"`` for a LocalCluster of ``workers`` processes. ``retry_failed`` runs the
    jobs recorded ``error``/``timeout``/``crashed`` again (replacing their rows).
    ``hooks`` are the test-only hooks (default: from the environment, see
    :data:`snamo.batch.worker.TEST_HOOK_VARS`).
    """
    if job_timeout is not None and not job_timeout > 0:
        raise BatchError(f"--job-timeout must be positive (got {job_timeout:g})")
    n_workers = workers if workers is not None else (os.cpu_count() or 1)
    if n_workers < 1:
        raise BatchError(f"--workers must be at least 1 (got {n_workers})")
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    csv_path = folder / RESULTS_CSV
    with FolderLock(folder, "another snamo command is writing its results here", BatchError):
        existing = prepare_results(csv_path)
        keys = {j.key for j in jobs}
        redo = (
            {k for k, st in existing.jobs.items() if st != "ok" and k in keys}
            if retry_failed
            else set()
        )
        if redo:
            existing = prepare_results(csv_path, redo)
        todo = [j for j in jobs if j.key not in existing.jobs]
        stats = BatchStats(len(jobs), len(jobs) - len(todo), len(todo))
        stats.previously_failed = sum(existing.jobs.get(k, "ok") != "ok" for k in keys)
        if not todo and dask:
            check_dask(dask)  # a wrong address is a mistake even with nothing to run
        if todo:
            backend: PoolBackend | DaskBackend
            if dask:
                backend = DaskBackend(dask, n_workers)
            else:
                backend = PoolBackend(min(n_workers, len(todo)))
            hooks = hooks_from_env() if hooks is None else hooks
            try:
                with ResultsWriter(csv_path) as writer:
                    _Batch(backend, writer, stats, job_timeout, hard_grace_s, hooks, progress).run(
                        todo
                    )
            except BaseException:
                backend.abort()  # interrupted or failed: the jobs in flight are lost
                raise
            backend.close()
        parquet = write_parquet(csv_path)
    return BatchResult(csv_path, parquet, stats)
