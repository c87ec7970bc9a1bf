"""Compile (or load from numba's on-disk cache) every grid kernel, before any plan.

The first call of a numba kernel in a process compiles it or loads it from the cache.
Compiling all of them takes seconds of CPU, once per installation (numba keeps them
in ``__pycache__`` beside the sources, or in ``NUMBA_CACHE_DIR``); loading them costs
a fixed part (numba's typing and target contexts, about 0.25 s, paid by the first
kernel of the process) plus about a millisecond per kernel. Doing it here, for the one
type signature of each kernel (the ``SIGNATURES`` of each module of
:mod:`snamo.grid.kernels`), keeps it out of every plan's clock: no path of a run
(any planner, incremental re-planning, the social layer, sensors with or without
occlusion, several robots, batch workers) calls a kernel with other types
(``tests/test_kernel_signatures.py`` runs them all and checks that no signature is
added).

The warm-up sits above what it warms (it imports :mod:`snamo.grid` only), and runs
from :class:`~snamo.sim.simulator.Simulation`, the CLI (with a progress line) and the
batch workers' forkserver.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import sys
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import Any

from snamo.grid.kernels import FAMILIES

_done: set[str] = set()

#: numba imports this (scipy.linalg, ~0.15 s) at its first kernel call only to learn
#: whether BLAS is there; no snamo kernel uses BLAS.
_BLAS_PROBE = "scipy.linalg.cython_blas"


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
def _without_blas_probe() -> Iterator[None]:
    """Make numba's BLAS probe fail fast while its array support is first imported.

    numba then uses its own loops where it would call BLAS (``np.convolve`` and the
    like; ``np.dot`` still imports scipy when a kernel needs it). Undone on exit.
    """
    if _BLAS_PROBE in sys.modules:
        yield
        return
    sys.modules[_BLAS_PROBE] = None  # type: ignore[assignment]
    try:
        yield
    finally:
        if _BLAS_PROBE in sys.modules and sys.modules[_BLAS_PROBE] is None:
            del sys.modules[_BLAS_PROBE]


def _prime_numba() -> None:
    """numba's array support (imported by its first kernel call), without the BLAS probe."""
    if "numba.np.arraymath" not in sys.modules:
        with _without_blas_probe():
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


def warm_up(families: Iterable[str] = FAMILIES, progress: Progress | None = None) -> None:
    """Compile or load every kernel of ``families`` for its one signature (each family
    once per process). ``progress`` is called before each kernel."""
    todo = [f for f in dict.fromkeys(families) if f not in _done]
    steps = [(f, *k) for f in todo for k in kernels(f)]
    if not steps:
        return
    _prime_numba()
    compiling = False
    for i, (family, name, disp, sig) in enumerate(steps, 1):
        compiling = compiling or not _cached(disp)
        if progress is not None:
            progress(Step(family, name, i, len(steps), compiling))
        before = _misses(disp)
        disp.compile(sig)
        # closed while the module's callers compile: they take this one signature
        # even where numba types an argument as a literal
        disp.disable_compile()
        compiling = compiling or _misses(disp) > before
        if i == len(steps) or steps[i][0] != family:
            for _, d, _ in kernels(family):
                d.disable_compile(False)  # open again: an unusual call compiles, never fails
            _done.add(family)


def warmed() -> frozenset[str]:
    """The kernel families already compiled or loaded in this process."""
    return frozenset(_done)
