"""Run every path of a run after the warm-up; print the kernel signatures they added.

``python tests/signature_probe.py [--drop FAMILY.KERNEL] [--not-from-python FAMILY.KERNEL]``
(in a fresh process, so that nothing compiled before the warm-up hides a signature):
warms up every kernel family (``--drop``: all but that kernel, to show the check notices
a gap; ``--not-from-python``: that kernel left out of what a fresh cache loads), snapshots the
signatures of every numba dispatcher of :mod:`snamo.grid.kernels`, then runs each
planner and variant, incremental re-planning, a look when stuck, the social cost layer,
sensors with and without occlusion, a timed-out plan, several robots and a batch worker's warm-up on
small worlds, and prints a JSON object: ``{"added": {kernel: [signature, ...]},
"runs": n, "whole": [family, ...]}`` (``whole``: the families the warm-up loaded whole,
for want of a fresh cached copy, rather than just the kernels Python calls). Used by
``tests/test_kernel_signatures.py``.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import json
import sys
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))


def dispatchers() -> dict[str, Any]:
    """Every numba dispatcher of the kernel modules, by ``family.name``."""
    from numba.core.registry import CPUDispatcher

    from snamo.grid.kernels import FAMILIES

    out = {}
    for fam in FAMILIES:
        mod = importlib.import_module(f"snamo.grid.kernels.{fam}")
        for name, v in vars(mod).items():
            if isinstance(v, CPUDispatcher):
                out[f"{fam}.{name}"] = v
    return out


def paths(first_only: bool = False) -> int:
    """Run every path (``first_only``: just S-NAMO on the default world); returns the
    number of runs."""
    from random_worlds import small_world
    from snamo.batch import worker
    from snamo.importers import load_scenario
    from snamo.people.state import HumanSpec
    from snamo.sim.multi import MultiSimulation
    from snamo.sim.simulator import SimOptions, Simulation

    examples = HERE.parent / "examples"
    two_rooms = load_scenario()
    everything = dataclasses.replace(
        two_rooms, robots=(dataclasses.replace(two_rooms.robot, knows="everything"),)
    )
    plain = SimOptions(record_trace=False)
    occluded = SimOptions(record_trace=False, occlusion=True)
    runs: list[tuple[Any, str, dict[str, Any], SimOptions]] = [
        (two_rooms, "snamo", {}, plain),
        (two_rooms, "snamo", {}, occluded),
        (two_rooms, "namo", {}, plain),
        (two_rooms, "navigation", {}, plain),
        (two_rooms, "snamo", {"incremental": False, "obstacle_ordering": False}, plain),
        (two_rooms, "snamo", {"social_weight": 1.0, "auto_taboo": 0.6}, plain),
        (two_rooms, "snamo", {"max_moves": 2, "opening_filter": False}, plain),
        (two_rooms, "namo", {"time_budget_s": 0.0001}, plain),  # timed out: inf fields
        (two_rooms, "snamo", {"expansion_budget": 3000}, plain),  # out of expansions
        (two_rooms, "stilman", {}, plain),
        (small_world(11, 5), "stilman", {}, occluded),
        (small_world(11, 5), "snamo", {"max_moves": 3}, plain),
        (everything, "snamo", {}, plain),
        (load_scenario(examples / "observation.yaml"), "snamo", {}, occluded),
        (small_world(3, 4), "snamo", {"cost_bound": False}, plain),
        (small_world(781, 4, radius=0.15), "namo", {"opening_filter": False}, plain),
        # a look when stuck (snamo.planners.stuck_look): the doorway box seen in part
        (load_scenario(HERE / "data" / "study" / "gen-r2-o6-10x8-s0-0.yaml"), "snamo", {}, plain),
    ]
    # people in the room (issue 22): the people-aware planner's layer and weighted search
    people = dataclasses.replace(
        two_rooms,
        humans=(
            HumanSpec("h1", 0.25, (1.5, -2.8)),
            HumanSpec("h2", 0.25, (-1.5, 2.6), ((-1.5, 1.4),), speed=0.5),
        ),
    )
    runs.append((people, "snamo", {}, plain))
    if first_only:
        runs = runs[:1]
    for s, name, overrides, options in runs:
        Simulation(s, name, 0, options, **overrides).run()
    if first_only:
        return 1
    multi = load_scenario(examples / "corridor_swap.yaml")
    MultiSimulation(multi, "snamo", 0, plain).run()
    worker.warm_up()  # the batch workers' own warm-up run
    return len(runs) + 2


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--drop", default=None, help="FAMILY.KERNEL left out of the warm-up")
    ap.add_argument(
        "--not-from-python",
        default=None,
        help="FAMILY.KERNEL taken out of its module's CALLED_FROM_PYTHON (a fresh cache "
        "then does not load it)",
    )
    ap.add_argument("--first", action="store_true", help="only the first path")
    args = ap.parse_args()
    from snamo.grid.kernels import FAMILIES
    from snamo.sim.warmup import _cold, _fresh, kernel_module, warm_up

    if args.drop:
        fam, name = args.drop.split(".")
        del kernel_module(fam).SIGNATURES[name]
    if args.not_from_python:
        fam, name = args.not_from_python.split(".")
        mod = kernel_module(fam)
        mod.CALLED_FROM_PYTHON = tuple(k for k in mod.CALLED_FROM_PYTHON if k != name)
    # the families the warm-up loads whole (no fresh cached copy: it compiles them),
    # not just the kernels Python calls
    whole = [f for f in FAMILIES if _cold(f) or not _fresh(f)]
    warm_up()
    before = {k: list(d.signatures) for k, d in dispatchers().items()}
    runs = paths(args.first)
    added = {}
    for k, d in dispatchers().items():
        new = [str(s) for s in d.signatures if s not in before.get(k, [])]
        if new:
            added[k] = new
    print(json.dumps({"added": added, "runs": runs, "whole": whole}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
