"""The numba kernels of snamo, one module per family (notes §6 and §8).

* :mod:`~snamo.grid.kernels.search`: A* (single and multi-goal) and Dijkstra on the
  occupancy grid (:class:`snamo.grid.search.GridSearch` drives them);
* :mod:`~snamo.grid.kernels.bounds`: window minima of cost fields and the lower bounds
  of list E (the planner's keys and push-step pruning);
* :mod:`~snamo.grid.kernels.repair`: cost field repair (incremental re-planning);
* :mod:`~snamo.grid.kernels.polygon`: inflated polygon masks, point-polygon distances,
  the sensors' sector test;
* :mod:`~snamo.grid.kernels.social`: the social occupation cost layer;
* :mod:`~snamo.grid.kernels.footprint`: a cost grid's sum, maximum and count under
  polygons (the social layer's placement cost of footprints);
* :mod:`~snamo.grid.kernels.rch`: the reachable-configuration heuristic's weighted A*
  (the ``stilman`` planner);
* :mod:`~snamo.grid.kernels.reach`: reachability with one entity moved, a flood (the
  ``stilman`` planner's release test);
* :mod:`~snamo.grid.kernels.sweep`: the sweep rule's tests against convex pieces, decided
  with a margin (the ``stilman`` planner's transitions; the rest go to GEOS);
* :mod:`~snamo.grid.kernels.proxemics`: people's personal-space cost layer and the
  transit search that pays it (people-aware planning).

Three rules, which :mod:`snamo.sim.warmup` and ``tests/test_kernel_signatures.py`` rely
on and check:

1. **Self-contained modules.** numba's on-disk cache of a kernel is checked against
   the source file of the kernel's own module only. A kernel that called a kernel of
   another module, or read a constant imported from one, would keep the old callee
   compiled into its cached copy after the other file changed: a stale cache. So the
   compiled code of a module reads nothing but its own module's names (its kernels
   and constants) and ``numpy``/``math``; the few helpers and constants two families
   both need are repeated in each (a tolerance, the neighbour table), and a module
   imports nothing from snamo. The test checks every global name each kernel reads.
2. **One type signature per kernel**, listed in the module's ``SIGNATURES`` (callees
   first). The warm-up compiles exactly those, or loads them from the cache, before
   any plan's clock starts; while it compiles a module, each kernel is closed to new
   signatures once compiled, so a caller passing a constant (which numba types as a
   literal) reuses it instead of compiling a copy for the literal. The Python
   wrappers and callers pass exactly those types (contiguous arrays of the listed
   dtypes, Python floats and ints).
3. **What Python calls is known.** From a fresh cache the warm-up loads only the
   kernels Python calls (a kernel's cached copy holds the code of its callees): those
   no kernel of the module calls, and those the module lists in ``CALLED_FROM_PYTHON``
   (a kernel called by its kernels and from Python too). The test reads every call
   from Python in snamo's sources and checks the lists.

numba is imported here, before any family, without its check of scipy's version
(:func:`_import_numba`).
"""

from __future__ import annotations

import sys


def _import_numba() -> None:
    """Import numba with ``scipy`` unimportable meanwhile: numba's import imports scipy
    (15 to 35 ms at every start) only to refuse a scipy older than 1.0; no kernel uses
    scipy, and nothing of numba's import remembers it missing (numba's BLAS support
    looks for scipy at a kernel's first call: :mod:`snamo.sim.warmup`). Nothing is
    changed when numba or scipy is already imported."""
    if "numba" in sys.modules or "scipy" in sys.modules:
        return
    sys.modules["scipy"] = None  # type: ignore[assignment]
    try:
        import numba  # noqa: F401
    finally:
        if sys.modules.get("scipy", 0) is None:
            del sys.modules["scipy"]


_import_numba()

#: The kernel modules (families), in the order the warm-up compiles them.
FAMILIES: tuple[str, ...] = (
    "search",
    "bounds",
    "repair",
    "polygon",
    "social",
    "footprint",
    "rch",
    "reach",
    "sweep",
    "proxemics",
)
