"""Imported by multiprocessing's forkserver when a batch starts it (its preload).

Gives the forkserver the kernel's parent-death signal, so that it dies with the
batch process; the pool workers it forks have the same signal for its death (see
:func:`snamo.batch.worker.die_with_parent`). Never imported anywhere else: the
signal must not be set in the batch process itself.

Then runs the workers' warm-up (:func:`snamo.batch.worker.warm_up`) once, here: the
grid kernels are compiled (or loaded from numba's cache) by this one process, and
every worker forked from it starts with them in memory, instead of each worker
compiling them again on a cold cache.
"""

from __future__ import annotations

import os

from snamo.batch import worker

if worker.set_parent_death_signal() and os.getppid() == 1:  # the batch already died
    os._exit(1)

worker.warm_up()
