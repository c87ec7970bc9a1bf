"""Compile (or load from numba's on-disk cache) the grid kernels a run needs, up front.

The first call of a numba kernel in a process compiles it (about 7 s for all of
them on a fresh install) or loads it from the cache. Loading costs one fixed part
(numba's typing and target contexts, about 0.25 s, paid by the first kernel of the
process) plus a few milliseconds per kernel. Doing it here, with the argument types
the planner and the sensors use, keeps that one-off cost out of the planning times
a run reports; loading only the groups a run needs keeps it small.

Groups (:data:`GROUPS`): ``search`` (A*, multi-goal A*, Dijkstra: every planner),
``raster`` (inflated polygon masks: every occupancy grid), ``geometry``
(point-polygon distances: the planner's end points), ``sensor`` (the sector test and
the centring yaw: sensing and observation detours, needed only when the robot does
not know everything from the start), ``social`` (the social cost layer: every run
measures where moved obstacles end, and the planner's social term uses it).
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterable, Iterator
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from snamo.scenario.model import Scenario

GROUPS: tuple[str, ...] = ("search", "raster", "geometry", "sensor", "social")

_done: set[str] = set()

#: numba imports this (scipy.linalg, ~0.15 s) at its first kernel call only to learn
#: whether BLAS is there; no snamo kernel uses BLAS.
_BLAS_PROBE = "scipy.linalg.cython_blas"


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


def prime_numba() -> None:
    """numba's array support (imported by its first kernel call), without the BLAS probe."""
    if "numba.np.arraymath" not in sys.modules:
        with _without_blas_probe():
            import numba.np.arraymath  # noqa: F401


def _search() -> None:
    from snamo.grid.frame import GridFrame
    from snamo.grid.search import GridSearch

    frame = GridFrame(0.0, 0.0, 1.0, 4, 4)
    gs = GridSearch(frame)
    occ = np.zeros(frame.shape, dtype=np.int16)
    field = gs.cost_field(occ, (0, 0))
    gs.astar(occ, (0, 0), (3, 3))
    gs.astar(occ, (3, 3), (0, 0), heuristic=field)
    gs.astar_multi(occ, (0, 0), np.array([[3, 3], [2, 3]]))
    from snamo.grid.search import WindowMin, inf_field

    WindowMin(field)[0, 0]
    WindowMin(inf_field(frame.shape))[np.array([0]), np.array([1])]


_SQUARE = np.array([[1.0, 1.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0]])
_PX, _PY = np.array([0.0, 3.0]), np.array([0.0, 3.0])


def _raster() -> None:
    from snamo.grid import kernels

    kernels.inflated_polygon_mask(_SQUARE, 0.0, 0.0, 1.0, 0, 0, 4, 4, 0.5)


def _geometry() -> None:
    from snamo.grid import kernels

    kernels.points_polygon_distance(_PX, _PY, _SQUARE)


def _sensor() -> None:
    from snamo.grid import kernels

    yaw = kernels.centring_yaw_many(_PX, _PY, _SQUARE)
    kernels.polygon_in_sector_many(_PX, _PY, yaw, _SQUARE, 0.0, 3.0, 2.0)


def _social() -> None:
    from snamo.social.layer import warm_up as warm_social

    warm_social()


_WARMERS: dict[str, Callable[[], None]] = {
    "search": _search,
    "raster": _raster,
    "geometry": _geometry,
    "sensor": _sensor,
    "social": _social,
}


def groups_for(scenario: Scenario) -> tuple[str, ...]:
    """The kernel groups a run of ``scenario`` calls (``sensor`` unless it knows everything)."""
    needed = ["search", "raster", "geometry"]
    if scenario.robot.knows != "everything":
        needed.append("sensor")
    needed.append("social")
    return tuple(needed)


def warm_up(groups: Iterable[str] = GROUPS) -> None:
    """Run the kernels of ``groups`` once on tiny inputs (each group once per process)."""
    groups = tuple(groups)
    if any(g not in _done for g in groups):
        prime_numba()
    for g in groups:
        if g not in _WARMERS:
            raise ValueError(f"unknown kernel group {g!r} (one of {', '.join(GROUPS)})")
        if g not in _done:
            _WARMERS[g]()
            _done.add(g)


def warmed() -> frozenset[str]:
    """The groups already loaded in this process."""
    return frozenset(_done)
