"""Test-wide settings: hypothesis profiles.

- ``ci`` (the default): derandomized, no example database, no deadline, failing
  examples printed as reproduction blobs. Every run tries the same examples, so
  CI passes or fails for the code, never by chance.
- ``quick``: ``ci`` with 20 examples a test, for a second pass of the same tests
  (CI's ``NUMBA_BOUNDSCHECK=1`` job, ``.ci/run``).
- ``explore``: many more random examples, for local bug hunting::

      SNAMO_HYPOTHESIS=explore .venv/bin/python -m pytest tests/test_reference_oracle.py

  Every failure it finds becomes an ``@example(...)`` on the test (the printed
  arguments), so that the ``ci`` profile keeps checking it.

A test that needs fewer examples than the profile scales from it
(``settings.default.max_examples``) rather than fixing a number, so ``explore``
still multiplies it; the profile supplies everything a test does not set.
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

# Every planner of the tests (in this process and in the snamo processes and batch
# workers the tests start) is bounded by search work, not seconds, unless a test asks
# for a time budget: no test's outcome depends on the machine's speed or on a warm
# kernel cache (docs/format.md, expansion_budget). 20 M expansions: 5 to 20 s of
# searches, more than any test's plan needs.
os.environ.setdefault("SNAMO_EXPANSION_BUDGET", "20000000")

settings.register_profile(
    "ci",
    derandomize=True,
    database=None,
    deadline=None,
    print_blob=True,
    max_examples=100,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "explore",
    derandomize=False,
    database=None,
    deadline=None,
    print_blob=True,
    max_examples=2000,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("quick", parent=settings.get_profile("ci"), max_examples=20)
settings.load_profile(os.environ.get("SNAMO_HYPOTHESIS", "ci"))


def pytest_sessionstart(session: object) -> None:
    """Each process of the suite (``-n 2``) compiles its own share of the kernel families
    first, then loads or compiles the rest: on an empty kernel cache (a fresh clone) the
    processes split the compilation instead of both compiling everything at once
    (about 35 s of CPU each on a 2-core machine). Alone (no ``-n``), nothing is done here:
    the first simulation warms the kernels up, as in any run."""
    worker = os.environ.get("PYTEST_XDIST_WORKER", "")
    count = int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1"))
    if not worker.startswith("gw") or count < 2:
        return
    from snamo.grid.kernels import FAMILIES
    from snamo.sim.warmup import kernel_module, warm_up

    size = {f: os.path.getsize(kernel_module(f).__file__) for f in FAMILIES}
    load, share = [0] * count, [[] for _ in range(count)]  # type: ignore[var-annotated]
    for f in sorted(FAMILIES, key=lambda f: (-size[f], f)):
        i = load.index(min(load))
        share[i].append(f)
        load[i] += size[f]
    mine = share[int(worker[2:]) % count]
    warm_up([*mine, *(f for f in FAMILIES if f not in mine)], parallel=False)
