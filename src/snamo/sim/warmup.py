"""Compile (or load from numba's on-disk cache) the grid kernels, before any plan.

The first call of a numba kernel in a process compiles it or loads it from the cache.
Compiling all of them takes seconds of CPU, once per installation (numba keeps them
in ``__pycache__`` beside the sources, or in ``NUMBA_CACHE_DIR``); loading them costs
a fixed part (numba's typing and target contexts, about 0.15 s of CPU, paid by the
first kernel of the process) plus about 4 ms per kernel. Doing it here, for the one
type signature of each kernel (the ``SIGNATURES`` of each module of
:mod:`snamo.grid.kernels`), keeps it out of every plan's clock: no path of a run
(any planner, incremental re-planning, the social layer, sensors with or without
occlusion, several robots, batch workers) calls a kernel with other types
(``tests/test_kernel_signatures.py`` runs them all and checks that no signature is
added).

A family whose cache holds a fresh copy of every kernel is loaded in part: only the
kernels Python calls (:func:`entries`, 26 of 61), since a kernel's cached copy holds
the code of the kernels it calls. A family with a kernel missing from the cache or
stale (its source changed since) is compiled whole, callees first, as on a first run.

The warm-up sits above what it warms (it imports :mod:`snamo.grid` only), and runs
from :class:`~snamo.sim.simulator.Simulation`, the CLI (with a progress line) and the
batch workers' forkserver.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import pickle
import subprocess
import sys
import types
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import Any

from snamo.grid.kernels import FAMILIES

_done: set[str] = set()

#: Environment variable: ``0`` keeps the warm-up in one process, ``1`` always starts a
#: helper (two cores or more); unset: a helper when a core is idle.
HELPER_ENV = "SNAMO_WARMUP_HELPER"
#: Longest wait for the helper process (it compiles in about ten seconds).
HELPER_TIMEOUT_S = 600.0

#: What numba imports at its first kernel call (or compile) that no snamo kernel uses:
#: scipy's BLAS (numba imports scipy.linalg, ~0.15 s, only to learn whether BLAS is
#: there) and cffi (~30 ms with its C parser, to type cffi functions passed to kernels).
_UNUSED = ("scipy.linalg.cython_blas", "cffi")


@dataclass(frozen=True, slots=True)
class Step:
    """Where the warm-up is, for a progress line: about to compile or load ``kernel``
    of ``family``, the ``index``-th (from 1) of ``total``. ``compiling``: a kernel of
    this warm-up had no cached copy (so it compiles, once per installation)."""

    family: str
    kernel: str
    index: int
    total: int
    compiling: bool


Progress = Callable[[Step], None]


@contextlib.contextmanager
def _without_unused() -> Iterator[None]:
    """Make numba's imports of :data:`_UNUSED` fail fast while it first loads kernels.

    numba then uses its own loops where it would call BLAS (``np.convolve`` and the
    like; ``np.dot`` still imports scipy when a kernel needs it) and types no cffi
    function (no kernel takes one). Modules already imported are left alone; undone on
    exit, so that later imports of them work as usual.
    """
    blocked = [m for m in _UNUSED if m not in sys.modules]
    for m in blocked:
        sys.modules[m] = None  # type: ignore[assignment]
    try:
        yield
    finally:
        for m in blocked:
            if m in sys.modules and sys.modules[m] is None:
                del sys.modules[m]


def _prime_numba() -> None:
    """numba's array support (imported by its first kernel call), without its BLAS probe."""
    if "numba.np.arraymath" not in sys.modules:
        with _without_unused():
            import numba.np.arraymath  # noqa: F401


def kernel_module(family: str) -> Any:
    """The module :mod:`snamo.grid.kernels.<family>`."""
    if family not in FAMILIES:
        raise ValueError(f"unknown kernel family {family!r} (one of {', '.join(FAMILIES)})")
    return importlib.import_module(f"snamo.grid.kernels.{family}")


def kernels(family: str) -> list[tuple[str, Any, str]]:
    """``(name, dispatcher, signature)`` of every kernel of ``family``, in compile order."""
    mod = kernel_module(family)
    return [(name, getattr(mod, name), sig) for name, sig in mod.SIGNATURES.items()]


def _code_names(code: types.CodeType) -> set[str]:
    """The global names a function's code reads, nested code included."""
    out = set(code.co_names)
    for c in code.co_consts:
        if isinstance(c, types.CodeType):
            out |= _code_names(c)
    return out


def entries(family: str) -> list[tuple[str, Any, str]]:
    """The kernels of ``family`` that Python calls, in compile order: those no other
    kernel of the family calls, and those the module lists in ``CALLED_FROM_PYTHON``
    (called by its kernels and from Python). A kernel's cached copy holds the code of
    the kernels it calls, so from a fresh cache the others need not be loaded
    (``tests/test_kernel_signatures.py`` checks the list against every call from
    Python)."""
    ks = kernels(family)
    names = {name for name, _, _ in ks}
    called: set[str] = set()
    for name, disp, _ in ks:
        called |= (_code_names(disp.py_func.__code__) & names) - {name}
    extra = set(getattr(kernel_module(family), "CALLED_FROM_PYTHON", ()))
    return [k for k in ks if k[0] not in called or k[0] in extra]


def _fresh(family: str) -> bool:
    """Has every kernel of ``family`` a cached copy of the family's current source (and
    of this numba)? False when that cannot be told (numba's internals changed)."""
    try:
        return all(bool(d._cache._cache_file._load_index()) for _, d, _ in kernels(family))
    except (AttributeError, OSError, EOFError, ValueError, pickle.UnpicklingError):
        return False


def _cached(disp: Any) -> bool:
    """Has numba's cache an index for ``disp`` (it will likely load, not compile)?
    True when that cannot be told (numba's internals changed)."""
    try:
        return bool(os.path.exists(disp._cache._cache_file._index_path))
    except AttributeError:
        return True


def _misses(disp: Any) -> int:
    try:
        return sum(disp.stats.cache_misses.values())
    except AttributeError:
        return 0


def _cold(family: str) -> bool:
    """Will ``family`` compile (some kernel of it has no cached copy)?"""
    return not all(_cached(d) for _, d, _ in kernels(family))


def _split(cold: list[str]) -> list[str]:
    """The cold families a helper process compiles while this one compiles the others:
    about half the work (measured by source size), the helper's share a little smaller
    (it pays numba's start-up first)."""
    size = {f: os.path.getsize(kernel_module(f).__file__) for f in cold}
    mine: list[str] = []
    theirs: list[str] = []
    load = [0.0, 3000.0]  # the helper starts behind: its interpreter and numba (~1 s)
    for f in sorted(cold, key=lambda f: -size[f]):
        side = 0 if load[0] <= load[1] else 1
        (mine, theirs)[side].append(f)
        load[side] += size[f]
    return theirs


def _second_core() -> bool:
    """May a helper process compile meanwhile? ``SNAMO_WARMUP_HELPER=1``: yes (with two
    cores or more), ``0``: no; by default when a core is idle: the 1-minute load average
    (this process included) leaves one free. On a busy machine a second process only
    adds its start-up and numba's own first compilations to the CPU the others share."""
    cores = os.cpu_count() or 1
    mode = os.environ.get(HELPER_ENV, "")
    if cores < 2 or mode == "0":
        return False
    if mode == "1":
        return True
    try:
        return os.getloadavg()[0] <= cores - 1.0
    except (AttributeError, OSError):
        return True


def _helper(families: list[str]) -> subprocess.Popen[bytes] | None:
    """Start a process that compiles ``families`` into numba's cache (None if it cannot
    start: then this process compiles them, as it would alone)."""
    if not families or not _second_core():
        return None
    code = f"from snamo.sim.warmup import compile_families; compile_families({families!r})"
    try:
        return subprocess.Popen(
            [sys.executable, "-c", code],
            env={**os.environ, HELPER_ENV: "0"},  # the helper starts no helper
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    except OSError:
        return None


def compile_families(families: Iterable[str]) -> None:
    """Compile or load ``families`` here, with no helper process (the helper's job)."""
    warm_up(families, parallel=False)


def warm_up(
    families: Iterable[str] = FAMILIES,
    progress: Progress | None = None,
    parallel: bool = True,
) -> None:
    """Compile or load the kernels of ``families`` for their one signature (each family
    once per process): every kernel of a family that compiles, the kernels Python calls
    (:func:`entries`) of one whose cache is fresh. ``progress`` is called before each
    kernel.

    When at least two families have no cached copy (the first run of an installation)
    and a second core is idle (:func:`_second_core`; ``SNAMO_WARMUP_HELPER``), a helper
    process compiles about half of them into the cache meanwhile (``parallel``); this
    process then loads them from the cache, or compiles them itself if the helper
    failed or the cache is not writable. Either way, the same kernels.
    """
    todo = [f for f in dict.fromkeys(families) if f not in _done]
    if not todo:
        return
    for f in todo:
        kernel_module(f)  # unknown families are refused before anything starts
    _prime_numba()
    cold = [f for f in todo if _cold(f)]
    theirs = _split(cold) if parallel and len(cold) >= 2 else []
    helper = _helper(theirs)
    if helper is None:
        theirs = []
    order = [f for f in todo if f not in theirs] + theirs
    # a family with a fresh cached copy of every kernel: load only what Python calls
    whole = {f for f in order if f in cold or not _fresh(f)}
    steps = [(f, *k) for f in order for k in (kernels(f) if f in whole else entries(f))]
    compiling = bool(cold)
    try:
        with _without_unused():  # numba's first load imports them
            for i, (family, name, disp, sig) in enumerate(steps, 1):
                if progress is not None:
                    progress(Step(family, name, i, len(steps), compiling))
                if helper is not None and family in theirs:
                    _wait(helper)  # its families are then in the cache
                    helper = None
                before = _misses(disp)
                disp.compile(sig)
                compiling = compiling or _misses(disp) > before  # a stale cache compiles too
                # closed while the module's callers compile: they take this one signature
                # even where numba types an argument as a literal
                disp.disable_compile()
                if i == len(steps) or steps[i][0] != family:
                    _done.add(family)
    finally:
        for _, d, _ in (k for f in order for k in kernels(f)):
            d.disable_compile(False)  # open again: an unusual call compiles, never fails
        if helper is not None:
            _wait(helper)


def _wait(helper: subprocess.Popen[bytes]) -> None:
    """Wait for the helper (at most :data:`HELPER_TIMEOUT_S`; then it is stopped)."""
    try:
        helper.wait(timeout=HELPER_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        pass
    finally:
        if helper.poll() is None:
            helper.kill()
            helper.wait()


def warmed() -> frozenset[str]:
    """The kernel families already compiled or loaded in this process."""
    return frozenset(_done)
