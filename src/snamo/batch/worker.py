"""What runs in a worker process: one batch job, start to end, never raising.

:func:`run_job` loads the scenario (from its path when the file there still has
the job's content hash, else from the bytes shipped with the job, so that remote
Dask workers need no shared file system), runs it, and returns a
:class:`JobOutcome` with the job's result rows. A job that raises is an
``error``; a job past its deadline is a ``timeout``.

Time limits (``--job-timeout T``), in three layers:

1. the planner's time budget is capped at ``T``, so no single planning call
   outlives the job by more than about ``T`` (the planner stops cooperatively
   and returns its best plan so far);
2. the deadline ``start + T`` is checked before each goal and after every
   simulation step; past it the run stops and the job is recorded ``timeout``
   (and a run that ends past it is a ``timeout`` too: its result depended on it);
3. a watchdog (:mod:`faulthandler`'s C thread, which needs no GIL and so also
   fires inside a long numba kernel) kills the worker process at the *hard limit*
   ``2 T + grace``, for jobs stuck where layers 1-2 never get control. The
   parent sees the worker die and records the job ``timeout`` (see the runner).

A worker dies with the batch (:func:`die_with_parent`, the pool's initializer): a
``snamo batch`` killed with SIGKILL leaves no worker computing on.
"""

from __future__ import annotations

import contextlib
import faulthandler
import functools
import os
import signal
import socket
import sys
import tempfile
import threading
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

from snamo.batch.jobs import Job, sha256_bytes
from snamo.batch.results import Row
from snamo.batch.rows import make_rows, scenario_facts, settings_values

if TYPE_CHECKING:
    from snamo.geometry import Pose
    from snamo.scenario.model import Scenario
    from snamo.sim.report import GoalReport

#: Test-only hooks (names of scenarios, comma-separated), read by the *parent* from its
#: environment and shipped with each job (worker environments may be stale or remote):
#: ``crash`` makes the worker ``os._exit(1)``, ``crash_once`` too but only the first
#: time a job runs (a marker file per job in the folder ``marker_dir``, default the
#: temporary folder), ``hang`` makes the job sleep forever ignoring its deadline,
#: ``slow`` makes every simulation step sleep 20 ms.
TEST_HOOK_VARS = {
    "crash": "SNAMO_TEST_CRASH_ON",
    "crash_once": "SNAMO_TEST_CRASH_ONCE_ON",
    "marker_dir": "SNAMO_TEST_MARKER_DIR",
    "hang": "SNAMO_TEST_HANG_ON",
    "slow": "SNAMO_TEST_SLOW_ON",
}
SLOW_STEP_S = 0.02


@dataclass(frozen=True)
class JobSpec:
    """Everything a worker needs for one job (picklable, self-contained)."""

    job: Job
    scenario_bytes: bytes
    timeout_s: float | None = None
    hard_limit_s: float | None = None
    watchdog: bool = True
    hooks: tuple[tuple[str, str], ...] = ()


@dataclass
class JobOutcome:
    key: str
    status: str
    rows: list[Row]
    error: str | None = None
    wall_time_s: float = 0.0


class JobTimeout(Exception):
    """The job went past its ``--job-timeout`` deadline."""


def hooks_from_env(env: dict[str, str] | None = None) -> tuple[tuple[str, str], ...]:
    """The test-only hooks set in ``env`` (default: this process's environment)."""
    env = dict(os.environ) if env is None else env
    return tuple((hook, env[var]) for hook, var in TEST_HOOK_VARS.items() if env.get(var))


def _hooked(hooks: dict[str, str], hook: str, name: str) -> bool:
    return name in {n.strip() for n in hooks.get(hook, "").split(",")}


# --------------------------------------------------------------------------- parent death

#: ``prctl`` option: the signal this process gets when its parent dies (Linux).
PR_SET_PDEATHSIG = 1
#: Seconds between two looks at the batch process (the portable fallback).
PARENT_POLL_S = 1.0


def set_parent_death_signal(sig: int = signal.SIGKILL) -> bool:
    """Have the kernel send ``sig`` to this process when its parent dies (Linux only).

    The parent is the process (thread) that forked this one: for pool workers the
    forkserver or, with ``spawn``, the batch itself. Returns False where unavailable.
    """
    if not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(PR_SET_PDEATHSIG, int(sig), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by someone else (a reused pid): gone for us
        return False
    return True


def die_with_parent(batch_pid: int) -> None:
    """Pool initializer: end this worker when the batch process ``batch_pid`` ends.

    Two layers: the kernel's parent-death signal (immediate, even inside a numba
    kernel; the forkserver has it too, see :mod:`snamo.batch._forkserver`), and a
    daemon thread that looks at ``batch_pid`` every :data:`PARENT_POLL_S` seconds
    (other platforms, and the moment between fork and ``prctl``).
    """
    set_parent_death_signal()
    if not _alive(batch_pid) or os.getppid() == 1:  # the parent died before prctl
        os._exit(1)

    def watch() -> None:
        while _alive(batch_pid):
            time.sleep(PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, name="snamo-parent-watch", daemon=True).start()


# --------------------------------------------------------------------------- watchdog


class _Watchdog:
    """Kill this process at the earliest armed deadline (thread-safe; one C timer)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._deadlines: dict[int, float] = {}
        self._next = 0
        self._file: IO[str] | None = None

    def _out(self) -> IO[str]:
        for f in (sys.__stderr__, sys.stderr):
            with contextlib.suppress(Exception):
                if f is not None:
                    f.fileno()
                    return f
        if self._file is None:
            self._file = open(os.devnull, "w")  # noqa: SIM115 (kept for the process)
        return self._file

    def arm(self, seconds: float) -> int:
        with self._lock:
            token = self._next
            self._next += 1
            self._deadlines[token] = time.monotonic() + seconds
            self._reset()
            return token

    def disarm(self, token: int) -> None:
        with self._lock:
            self._deadlines.pop(token, None)
            self._reset()

    def _reset(self) -> None:
        faulthandler.cancel_dump_traceback_later()
        if self._deadlines:
            left = max(min(self._deadlines.values()) - time.monotonic(), 1e-3)
            faulthandler.dump_traceback_later(left, repeat=False, file=self._out(), exit=True)


_WATCHDOG = _Watchdog()


# --------------------------------------------------------------------------- scenarios

_CACHE: OrderedDict[str, Scenario] = OrderedDict()
_CACHE_SIZE = 8
_WARM = False


def _load(job: Job, data: bytes) -> Scenario:
    """The job's scenario, from its path if the file there is unchanged, else from bytes."""
    from snamo.importers import load_scenario

    hit = _CACHE.get(job.scenario_sha256)
    if hit is not None:
        _CACHE.move_to_end(job.scenario_sha256)
        return hit
    if sha256_bytes(data) != job.scenario_sha256:
        raise RuntimeError(
            "the scenario file changed since the batch started (its content no longer "
            "matches the job's hash); run the batch again to pick up the new content"
        )
    p = Path(job.scenario_path)
    try:
        same = p.is_file() and sha256_bytes(p.read_bytes()) == job.scenario_sha256
    except OSError:
        same = False
    if same:
        s = load_scenario(p)
    else:  # remote worker, or the file changed since the batch started: use the bytes
        with tempfile.TemporaryDirectory(prefix="snamo-job-") as d:
            tmp = Path(d) / p.name
            tmp.write_bytes(data)
            s = load_scenario(tmp)
        s.source = p
    _CACHE[job.scenario_sha256] = s
    while len(_CACHE) > _CACHE_SIZE:
        _CACHE.popitem(last=False)
    return s


#: A 3 m x 2 m room, a doorway, a box to push: loads (or compiles) the kernels a run needs.
_WARMUP: dict[str, Any] = {
    "format": "snamo/1",
    "name": "warm-up",
    "resolution": 0.1,
    "world": {
        "walls": [
            {"id": "s", "polygon": [[-0.2, -0.2], [3.2, -0.2], [3.2, 0.0], [-0.2, 0.0]]},
            {"id": "n", "polygon": [[-0.2, 2.0], [3.2, 2.0], [3.2, 2.2], [-0.2, 2.2]]},
            {"id": "w", "polygon": [[-0.2, 0.0], [0.0, 0.0], [0.0, 2.0], [-0.2, 2.0]]},
            {"id": "e", "polygon": [[3.0, 0.0], [3.2, 0.0], [3.2, 2.0], [3.0, 2.0]]},
            {"id": "d1", "polygon": [[1.4, 0.0], [1.6, 0.0], [1.6, 0.6], [1.4, 0.6]]},
            {"id": "d2", "polygon": [[1.4, 1.4], [1.6, 1.4], [1.6, 2.0], [1.4, 2.0]]},
        ],
        "obstacles": [
            {
                "id": "box",
                "class": "box",
                "polygon": [[1.3, 0.75], [1.7, 0.75], [1.7, 1.25], [1.3, 1.25]],
            }
        ],
        "taboo_zones": [{"id": "t", "polygon": [[2.2, 0.2], [2.8, 0.2], [2.8, 0.6], [2.2, 0.6]]}],
    },
    "robot": {
        "radius": 0.3,
        "start": [0.5, 1.0, 0.0],
        "goals": [[2.5, 1.6, 0.0]],
        "movable_classes": ["box"],
        "push_only_classes": ["box"],
        "sensors": {
            "geometric": {"min_range": 0.0, "max_range": 3.0, "fov_deg": 120.0},
            "semantic": {"min_range": 0.0, "max_range": 3.0, "fov_deg": 120.0},
        },
        "knows": "walls",
    },
    "planner": {"algorithm": "snamo", "push_cost": 1.0, "time_budget_s": 5.0},
}


def warm_up() -> None:
    """Run a tiny scenario once per process, so that loading numba's compiled kernels
    is not charged to the first job's timings and deadline. Never raises."""
    global _WARM
    if _WARM:
        return
    _WARM = True
    with contextlib.suppress(Exception):
        from snamo.scenario.load import scenario_from_dict
        from snamo.sim.simulator import SimOptions, Simulation

        s = scenario_from_dict(_WARMUP, source="<warm-up>")
        Simulation(s, "snamo", 0, SimOptions(record_trace=False)).run()


# --------------------------------------------------------------------------- the job


@functools.cache
def _simulation_class() -> type:
    from snamo.sim.diagnose import DIAGNOSING
    from snamo.sim.simulator import Simulation

    class DeadlineSimulation(Simulation):
        """A simulation that stops at a deadline (checked before each goal, and by
        :meth:`check` from the step callback)."""

        deadline: float | None = None
        timeout_s: float | None = None

        def check(self, gi: int, steps: int) -> None:
            if self.deadline is not None and time.perf_counter() > self.deadline:
                at = "before its diagnosis" if steps == DIAGNOSING else f"step {steps}"
                raise JobTimeout(
                    f"exceeded --job-timeout {self.timeout_s:g} s (stopped at goal {gi + 1}, {at})"
                )

        def run_goal(
            self, gi: int, goal: Pose, progress: Callable[[int, int], None] | None
        ) -> GoalReport:
            self.check(gi, 0)
            return super().run_goal(gi, goal, progress)

    return DeadlineSimulation


def ping() -> int:
    """A no-op job: the worker is up (and has imported the job code). Returns its pid."""
    return os.getpid()


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="milliseconds").replace("+00:00", "Z")


def run_job(spec: JobSpec) -> JobOutcome:
    """Run one job; every failure that leaves the process alive becomes a result row."""
    from snamo.errors import ScenarioError

    job = spec.job
    hooks = dict(spec.hooks)
    host, pid = socket.gethostname(), os.getpid()
    warm_up()
    started_at = _now()
    t0 = time.perf_counter()
    token = (
        _WATCHDOG.arm(spec.hard_limit_s)
        if spec.watchdog and spec.hard_limit_s is not None
        else None
    )
    status, error = "ok", None
    report = None
    facts: Row | None = None
    settings: Row | None = None
    try:
        scenario = _load(job, spec.scenario_bytes)
        facts = scenario_facts(scenario)
        settings = _settings(job, scenario)
        if _hooked(hooks, "crash", scenario.name):
            os._exit(1)
        if _hooked(hooks, "crash_once", scenario.name):
            marker = Path(hooks.get("marker_dir") or tempfile.gettempdir()) / f"crashed-{job.key}"
            if not marker.exists():
                marker.touch()
                os._exit(1)
        if _hooked(hooks, "hang", scenario.name):
            while True:
                time.sleep(0.05)
        report = _run(job, scenario, spec.timeout_s, t0, _hooked(hooks, "slow", scenario.name))
    except JobTimeout as e:
        status, error = "timeout", str(e)
    except ScenarioError as e:
        status, error = "error", e.format(limit=10)
    except (Exception, SystemExit) as e:
        status, error = "error", f"{type(e).__name__}: {e}"
    finally:
        if token is not None:
            _WATCHDOG.disarm(token)
    wall = time.perf_counter() - t0
    rows = make_rows(
        job,
        status,
        error=error,
        report=report,
        facts=facts,
        settings=settings,
        job_timeout_s=spec.timeout_s,
        wall_time_s=wall,
        host=host,
        worker_pid=pid,
        started_at=started_at,
    )
    return JobOutcome(job.key, rows[0]["status"], rows, rows[0]["error"], wall)


def _settings(job: Job, scenario: Scenario) -> Row:
    """The planner settings the job ran with (without the --job-timeout budget cap)."""
    from dataclasses import asdict

    from snamo.planners.config import config_for

    cfg = config_for(job.planner, scenario, **dict(job.settings.overrides))
    return settings_values(asdict(cfg))


def _run(job: Job, scenario: Scenario, timeout_s: float | None, t0: float, slow: bool) -> Any:
    from snamo.planners.config import config_for
    from snamo.sim.simulator import SimOptions

    st = job.settings
    overrides: dict[str, Any] = dict(st.overrides)
    if timeout_s is not None:
        cfg = config_for(job.planner, scenario, **overrides)
        if cfg.expansion_budget is None:  # a plan bounded by expansions stays so
            overrides["time_budget_s"] = min(cfg.time_budget_s, timeout_s)
    options = SimOptions(
        occlusion=st.occlusion,
        executor=st.executor,
        diagnose=st.diagnose,
        max_steps_per_goal=st.max_steps_per_goal,
        max_plans_per_goal=st.max_plans_per_goal,
        record_trace=False,
        push_noise=st.push_noise,
        drift_tolerance=st.drift_tolerance,
    )
    if scenario.multi_robot:
        return _run_multi(job, scenario, options, overrides, timeout_s, t0, slow)
    sim = _simulation_class()(scenario, job.planner, job.seed, options, **overrides)
    if timeout_s is not None:
        sim.deadline, sim.timeout_s = t0 + timeout_s, timeout_s

    def progress(gi: int, steps: int) -> None:
        if slow:
            time.sleep(SLOW_STEP_S)
        sim.check(gi, steps)

    result = sim.run(progress)
    if timeout_s is not None and time.perf_counter() > t0 + timeout_s:
        n = len(scenario.robot.goals)
        raise JobTimeout(f"exceeded --job-timeout {timeout_s:g} s (finished all {n} goals late)")
    return result.report


def _run_multi(
    job: Job,
    scenario: Scenario,
    options: Any,
    overrides: dict[str, Any],
    timeout_s: float | None,
    t0: float,
    slow: bool,
) -> Any:
    """A job of several robots (:mod:`snamo.sim.multi`): the deadline checked every tick."""
    from snamo.sim.multi import MultiSimulation

    sim = MultiSimulation(scenario, job.planner, job.seed, options, **overrides)
    deadline = None if timeout_s is None else t0 + timeout_s

    def progress(tick: int) -> None:
        if slow:
            time.sleep(SLOW_STEP_S)
        if deadline is not None and time.perf_counter() > deadline:
            raise JobTimeout(f"exceeded --job-timeout {timeout_s:g} s (stopped at tick {tick})")

    result = sim.run(progress)
    if deadline is not None and time.perf_counter() > deadline:
        n = len(scenario.robots)
        raise JobTimeout(f"exceeded --job-timeout {timeout_s:g} s (all {n} robots finished late)")
    return result.report
