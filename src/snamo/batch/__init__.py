"""Batch experiments: many (scenario, planner, seed) runs, a results table, statistics.

* :mod:`.jobs`: the job model (:class:`Job`, :class:`JobSettings`) and its expansion;
* :mod:`.worker`: one job in a worker process (time limits, test-only hooks);
* :mod:`.runner`: :func:`run_batch` on a process pool or a Dask cluster;
* :mod:`.results`: the ``results.csv`` table (columns, durable appends, resume);
* :mod:`.summary`: per-planner statistics, ``summary.json`` and plots.

Nothing is imported until used (``from snamo.batch import run_batch`` loads the runner).
"""

from __future__ import annotations

from snamo._lazy import lazy_exports

_EXPORTS = {
    "Job": "snamo.batch.jobs",
    "JobSettings": "snamo.batch.jobs",
    "BatchError": "snamo.batch.jobs",
    "collect_scenarios": "snamo.batch.jobs",
    "expand_jobs": "snamo.batch.jobs",
    "parse_planners": "snamo.batch.jobs",
    "parse_seeds": "snamo.batch.jobs",
    "run_batch": "snamo.batch.runner",
    "BatchResult": "snamo.batch.runner",
    "BatchStats": "snamo.batch.runner",
    "load_rows": "snamo.batch.results",
    "summarize": "snamo.batch.summary",
    "write_plots": "snamo.batch.summary",
}

__getattr__, __all__ = lazy_exports("snamo.batch", _EXPORTS)
