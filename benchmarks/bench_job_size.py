"""What a run costs as the grid grows: the figures behind ``snamo.cli.job_size``.

Run ``python benchmarks/bench_job_size.py [RES ...]`` (default 0.1 0.02 0.01 0.005).

The two-room world at each resolution, planner ``snamo`` with a time budget of
1,000 s (so that no plan is cut short), each in its own process after the kernels are
warmed up: the whole run's wall time, the growth of the peak resident memory per grid
cell, and what :func:`snamo.cli.job_size.estimate` says for it. Measured on the 2-core
development machine (loaded by other work) on 2026-12-23:

=========  =========  ========  =========  ============
res (m)    cells      run (s)   B / cell   estimate/plan
=========  =========  ========  =========  ============
0.1        3,996      0.30      (small)    20 ms
0.02       99,900     2.75      131        1.3 s
0.01       399,600    29.7      88         10 s
0.005      1,598,400  96.0      73         83 s
=========  =========  ========  =========  ============

(two plans per run: the estimate per plan is within a factor of two of half the run.)
"""

from __future__ import annotations

import json
import resource
import subprocess
import sys
import time

ROOT = __file__.rsplit("/benchmarks/", 1)[0]


def one(res: float) -> dict[str, float]:
    from snamo import load_scenario
    from snamo.cli.job_size import estimate
    from snamo.scenario.load import scenario_from_dict
    from snamo.scenario.write import scenario_to_dict
    from snamo.sim import run_scenario
    from snamo.sim.warmup import warm_up

    d = scenario_to_dict(load_scenario(f"{ROOT}/examples/two_rooms.yaml"))
    d["resolution"] = res
    d["planner"]["time_budget_s"] = 1000.0
    s = scenario_from_dict(d)
    warm_up()
    m0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t = time.perf_counter()
    run_scenario(s, "snamo")
    dt = time.perf_counter() - t
    m1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    est = estimate(s)
    return {
        "resolution": res,
        "cells": est.cells,
        "run_s": round(dt, 2),
        "bytes_per_cell": round((m1 - m0) * 1024 / est.cells),
        "estimate_per_plan_s": round(est.seconds_per_plan, 2),
        "estimate_bytes": est.bytes,
    }


def main() -> None:
    if len(sys.argv) == 3 and sys.argv[1] == "--one":
        print(json.dumps(one(float(sys.argv[2]))))
        return
    for res in [float(a) for a in sys.argv[1:]] or [0.1, 0.02, 0.01, 0.005]:
        r = subprocess.run(
            [sys.executable, __file__, "--one", str(res)], capture_output=True, text=True
        )
        print(r.stdout.strip() or r.stderr[-500:], flush=True)


if __name__ == "__main__":
    main()
