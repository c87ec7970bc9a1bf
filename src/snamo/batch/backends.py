"""The executors a batch runs its jobs on (:mod:`snamo.batch.runner`): a local process
pool (``forkserver`` context where the platform has it, else ``spawn``), recreated when a
worker dies, or a Dask cluster's executor (an address, or ``"local"`` for a
``LocalCluster`` of processes)."""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import os
import signal
import socket
import time
from concurrent.futures import Executor
from concurrent.futures.process import BrokenProcessPool, ProcessPoolExecutor
from typing import Any

from snamo.batch.jobs import BatchError
from snamo.batch.worker import die_with_parent, ping

#: Imported by the forkserver when it starts (makes it die with the batch process).
FORKSERVER_PRELOAD = "snamo.batch._forkserver"
#: How long ``--dask ADDRESS`` may take to answer.
DASK_CONNECT_TIMEOUT = "20s"


# --------------------------------------------------------------------------- executors


class PoolBackend:
    """A local process pool, recreated when a worker dies."""

    kind = "process"

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self.host = socket.gethostname()
        self._ex: ProcessPoolExecutor | None = None

    @staticmethod
    def _context() -> multiprocessing.context.BaseContext:
        if "forkserver" in multiprocessing.get_all_start_methods():
            ctx = multiprocessing.get_context("forkserver")
            # workers fork from a server that has imported the job code once, and that
            # dies with this process (then its workers die with it)
            ctx.set_forkserver_preload([FORKSERVER_PRELOAD])
            return ctx
        return multiprocessing.get_context("spawn")

    def executor(self) -> Executor:
        if self._ex is None:
            ex = ProcessPoolExecutor(
                max_workers=self.workers,
                mp_context=self._context(),
                initializer=die_with_parent,
                initargs=(os.getpid(),),
            )
            try:  # a worker that cannot even start is a setup problem, not a job crash
                ex.submit(ping).result(timeout=300)
            except (BrokenProcessPool, TimeoutError):
                ex.shutdown(wait=False, cancel_futures=True)
                raise BatchError(
                    "the worker processes could not start: they failed to import snamo "
                    "(see the traceback the workers printed above), or a script that "
                    "calls run_batch does not guard its code with "
                    "`if __name__ == '__main__':`"
                ) from None
            self._ex = ex
        return self._ex

    def capacity(self) -> int:
        return self.workers

    def reset(self) -> None:
        """Drop a broken pool (its processes are already gone); the next submit makes one."""
        if self._ex is not None:
            with contextlib.suppress(Exception):
                self._ex.shutdown(wait=False, cancel_futures=True)
            self._ex = None

    def kill_workers(self) -> None:
        """Last resort against a job the watchdog did not stop: kill the pool's processes."""
        procs = getattr(self._ex, "_processes", None) or {}
        for p in list(procs.values()):
            with contextlib.suppress(Exception):
                p.kill()

    def close(self) -> None:
        if self._ex is not None:
            self._ex.shutdown(wait=True, cancel_futures=True)
            self._ex = None
        stop_forkserver()

    def abort(self) -> None:
        """Stop now: kill the workers (their jobs are lost) and drop the pool."""
        self.kill_workers()
        self.reset()
        stop_forkserver()


def stop_forkserver() -> None:
    """Stop multiprocessing's forkserver, if one runs (it would outlive the batch).

    Called once the pool's workers are joined or killed: the forkserver is idle, so it
    is killed (a worker of an earlier, broken pool still alive dies with it: it has
    the forkserver's death signal), then reaped by the stdlib's own stop.
    """
    with contextlib.suppress(Exception):
        from multiprocessing import forkserver

        server = forkserver._forkserver  # the stdlib's singleton (private API)
        pid = getattr(server, "_forkserver_pid", None)
        if pid is None:
            return
        with contextlib.suppress(OSError):
            os.kill(pid, signal.SIGKILL)
        server._stop()


def _need_distributed() -> None:
    """BatchError unless Dask's distributed scheduler is installed."""
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise BatchError(
            "--dask needs Dask's distributed scheduler, an optional dependency: "
            "pip install 'snamo[dask]'"
        ) from None


def connect_dask(address: str) -> Any:
    """A ``distributed.Client`` of the scheduler at ``address`` (BatchError if unreachable)."""
    _need_distributed()
    from distributed import Client

    try:
        return Client(address, timeout=DASK_CONNECT_TIMEOUT)
    except (OSError, TimeoutError, ValueError) as e:
        raise BatchError(f"--dask {address}: cannot reach the scheduler ({e})") from None


def check_dask(address: str) -> None:
    """Check ``--dask`` when there is nothing to run: installed, and the scheduler answers."""
    if address == "local":
        _need_distributed()
        return
    connect_dask(address).close()


class DaskBackend:
    """A Dask distributed cluster (address, or ``"local"`` for a LocalCluster)."""

    kind = "dask"

    def __init__(self, address: str, workers: int) -> None:
        try:
            import dask
            from distributed import Client, LocalCluster
        except ImportError:
            raise BatchError(
                "--dask needs Dask's distributed scheduler, an optional dependency: "
                "pip install 'snamo[dask]'"
            ) from None
        self.host = ""
        self._cluster: Any = None
        if address == "local":
            # a worker that dies is the culprit (one thread per worker): do not retry it
            with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
                self._cluster = LocalCluster(
                    n_workers=workers,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                    silence_logs=logging.CRITICAL,
                )
            self.client = Client(self._cluster)
        else:
            self.client = connect_dask(address)
        self._ex = self.client.get_executor(pure=False)
        self._cap = 1
        self._cap_at = -1e9

    def executor(self) -> Executor:
        return self._ex

    def capacity(self) -> int:
        now = time.monotonic()
        if now - self._cap_at > 5.0:  # clusters may scale: look again now and then
            with contextlib.suppress(Exception):
                self._cap = max(1, sum(self.client.nthreads().values()))
            self._cap_at = now
        return self._cap

    def reset(self) -> None:
        pass

    def kill_workers(self) -> None:
        pass

    def abort(self) -> None:
        with contextlib.suppress(Exception):
            self._ex.shutdown(wait=False)  # cancels the futures not yet done
        self.close()

    def close(self) -> None:
        with contextlib.suppress(Exception):
            self.client.close()
        if self._cluster is not None:
            with contextlib.suppress(Exception):
                self._cluster.close()
