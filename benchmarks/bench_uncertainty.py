"""Pushes that can go wrong (issue 23): success rate, taboo ends and time to goal
against the push noise, for NAMO, S-NAMO and, when the planner has it, uncertainty-
aware S-NAMO (``snamo:robust=true``), on the generated worlds of the NAMO vs S-NAMO
study (``benchmarks/run_all.py``'s ``STUDY`` sizes, one seed, every goal).

Each world is run by each planner at each push noise level (``--push-noise``: 0 exact
pushes, 1 the built-in push model, the default drift, 3 three times it), through the
batch runner (2 worker processes); the figures are ``snamo summarize``'s
(:func:`snamo.batch.summary.by_push_noise`), and so is the plot.

Jobs run world by world, the worlds taken in turn from each size (seed 0 of every
size, then seed 1, ...), and within a world in the order of ``--first`` (planner@level
cells; default: every planner at every level): a run cut short has whole worlds of
every size. Bound the plans by search work for figures that do not depend on the
machine's load (``SNAMO_EXPANSION_BUDGET=N``, docs/format.md).

    python benchmarks/bench_uncertainty.py [--worlds N] [--levels 0,1,3] [--json F] [--plot F]
        [--first snamo@1,snamo:robust=true@1] [--out DIR]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

#: Push noise levels: exact, the default drift (the built-in model), high.
LEVELS = (0.0, 1.0, 3.0)
ROBUST = "snamo:robust=true"


def planners() -> list[str]:
    """NAMO, S-NAMO and, when this snamo has it, uncertainty-aware S-NAMO."""
    from snamo.planners import parse_planner_spec

    out = ["namo", "snamo"]
    try:
        parse_planner_spec(ROBUST)
    except ValueError:
        return out
    return [*out, ROBUST]


def interleave(files: list[Path], per_size: int) -> list[Path]:
    """``files`` (``per_size`` of each size, size by size) taken in turn from each size."""
    sizes = [files[i : i + per_size] for i in range(0, len(files), per_size)]
    return [f for group in zip(*sizes, strict=False) for f in group]


def cells(
    names: list[str], levels: tuple[float, ...], first: Sequence[tuple[str, float]] = ()
) -> list[tuple[str, float]]:
    """The (planner, level) runs of each world, in order: ``first``, then the others."""
    rest = [(n, lv) for lv in levels for n in names if (n, lv) not in first]
    return [*first, *rest]


def run(
    per_size: int,
    levels: tuple[float, ...],
    names: list[str],
    workers: int,
    folder: Path | None = None,
    first: Sequence[tuple[str, float]] = (),
) -> dict[str, Any]:
    """Run the jobs (``folder``: where the worlds and results go; a results table there
    already is resumed: its jobs are not run again) and summarize them."""
    from run_all import STUDY, generate

    from snamo.batch.jobs import JobSettings, expand_jobs
    from snamo.batch.results import load_rows
    from snamo.batch.runner import run_batch
    from snamo.batch.summary import by_push_noise

    tmp = folder if folder is not None else Path(tempfile.mkdtemp(prefix="snamo-uncertainty-"))
    files = interleave(generate(tmp / "worlds", per_size, STUDY), per_size)
    order = cells(names, levels, list(first))
    jobs = []
    for f in files:
        for name, level in order:
            jobs += expand_jobs([f], [name], [0], JobSettings.make(push_noise=level)).jobs
    t0 = time.perf_counter()
    run_batch(jobs, tmp / "results", workers=workers, progress=None)
    wall = time.perf_counter() - t0
    rows = load_rows(tmp / "results")
    failed = sum(1 for r in rows if r.get("status") != "ok")
    return {
        "worlds": len(files),
        "worlds_per_size": per_size,
        "levels": list(levels),
        "planners": names,
        "robust_available": ROBUST in names,
        "jobs": len(jobs),
        "failed_rows": failed,
        "wall_s": wall,
        "results": str(tmp / "results"),
        "by_push_noise": by_push_noise(rows),
    }


def _cell(r: dict[str, Any]) -> tuple[str, float]:
    return str(r["planner"]), float(r.get("push_noise") or 0.0)


def complete_worlds(rows: list[dict[str, Any]], need: Sequence[tuple[str, float]]) -> set[str]:
    """The worlds (scenario names) with a finished job for every cell of ``need``."""
    have: dict[str, set[tuple[str, float]]] = {}
    for r in rows:
        have.setdefault(str(r["scenario_name"]), set()).add(_cell(r))
    return {w for w, c in have.items() if set(need) <= c}


def start_depth(row: dict[str, Any], oid: str, zones: list[str]) -> float | None:
    """How deep obstacle ``oid`` stood in ``zones`` where the job's world file puts it
    (before the robot moved it; None: the file or the obstacle is not there)."""
    from snamo import load_scenario
    from snamo.sim.taboo_ends import penetration_depth

    if not row.get("scenario_path"):
        return None
    try:
        s = load_scenario(Path(str(row["scenario_path"])))
    except (OSError, ValueError):
        return None
    o = s.world.obstacles.get(oid)
    if o is None:
        return None
    zs = [z.polygon for z in s.world.taboo_zones if z.id in zones]
    return max((penetration_depth(o.polygon, z) for z in zs), default=0.0)


def findings(rows: list[dict[str, Any]], cells_: Sequence[tuple[str, float]]) -> str:
    """What the table shows, computed from the rows (of worlds complete for ``cells_``):
    per noise level, plain against robust S-NAMO's taboo ends, where and why, and the
    goals one reaches and the other does not, with their failure classes."""
    by: dict[tuple[str, float], dict[tuple[str, int], dict[str, Any]]] = {}
    for r in rows:
        by.setdefault(_cell(r), {})[(str(r["scenario_name"]), int(r["goal_index"]))] = r
    out: list[str] = []
    levels = sorted({lv for _, lv in cells_ if lv > 0.0})
    for lv in levels:
        plain, robust = by.get(("snamo", lv), {}), by.get((ROBUST, lv), {})
        if not plain or not robust:
            continue
        worlds = {w for w, _ in plain}

        def ends(cell: dict[tuple[str, int], dict[str, Any]]) -> dict[str, list[dict[str, Any]]]:
            res: dict[str, list[dict[str, Any]]] = {}
            for w in sorted({ww for ww, _ in cell}):
                goals = [r for (ww, _), r in cell.items() if ww == w]
                if not goals:
                    continue
                last = max(goals, key=lambda r: int(r["goal_index"]))
                detail = json.loads(last.get("taboo_ends_detail") or "[]")
                for d in detail:
                    d["start_depth"] = start_depth(last, d["id"], d.get("zones", []))
                if detail:
                    res[w] = detail
            return res

        ep, er = ends(plain), ends(robust)
        n_p, n_r = sum(len(v) for v in ep.values()), sum(len(v) for v in er.values())
        text = (
            f"**Noise {lv:g}** ({len(worlds)} worlds): plain S-NAMO ends {n_p} box(es) in a "
            f"taboo zone ({len(ep)} jobs), uncertainty-aware S-NAMO {n_r} ({len(er)} jobs)."
        )
        for w in sorted(set(ep) | set(er)):
            for who, e in (("plain", ep.get(w, [])), ("robust", er.get(w, []))):
                for d in e:
                    zones = ",".join(d.get("zones", []))
                    text += (
                        f" {who} `{w}`: `{d['id']}` in `{zones}`, {d['depth']:.3f} m deep, cause"
                        f" `{d.get('cause')}`, planned clearance {d['planned_clearance']:.3f} m"
                        f" (expected drift {d['expected_drift']:.3f} m)"
                    )
                    sd = d.get("start_depth")
                    if sd:
                        text += f"; it stood {sd:.3f} m deep in that zone before it was moved"
                    text += "."
        lost = [k for k, r in plain.items() if r.get("reached") and k in robust]
        lost = [k for k in lost if not robust[k].get("reached")]
        won = [k for k, r in robust.items() if r.get("reached") and k in plain]
        won = [k for k in won if not plain[k].get("reached")]
        reached_p = sum(1 for r in plain.values() if r.get("reached"))
        reached_r = sum(1 for r in robust.values() if r.get("reached"))
        text += f" Goals reached: plain {reached_p}, robust {reached_r} of {len(plain)}."
        pairs = (
            ("robust misses", "plain S-NAMO reaches", lost, robust),
            ("robust reaches", "plain S-NAMO misses", won, plain),
        )
        for what, other, ks, cell in pairs:
            if ks:
                classes: dict[str, int] = {}
                for k in ks:
                    c = str(cell[k].get("failure_class") or "?")
                    classes[c] = classes.get(c, 0) + 1
                cls = ", ".join(f"{n} {c}" for c, n in sorted(classes.items()))
                names = ", ".join(f"`{w}` goal {g}" for w, g in sorted(ks))
                text += f" {what.capitalize()} {len(ks)} goal(s) {other} ({cls}): {names}."
        budget = {
            who: sum(1 for r in cell.values() if r.get("failure_class") == "budget")
            for who, cell in (("plain", plain), ("robust", robust))
        }
        text += f" Budget failures: plain {budget['plain']}, robust {budget['robust']}."
        ptime = {
            who: sum(float(r.get("planning_time_s") or 0.0) for r in cell.values()) / len(cell)
            for who, cell in (("plain", plain), ("robust", robust))
        }
        text += (
            f" Planning time per goal (mean, CPU-bound, under the load): plain"
            f" {ptime['plain']:.1f} s, robust {ptime['robust']:.1f} s."
        )
        out.append(text)
    return "\n\n".join(out)


def report(folder: Path, need: Sequence[tuple[str, float]]) -> dict[str, Any]:
    """The summary of a results folder (a run, whole or cut short), on the worlds with
    every cell of ``need`` finished: the table of every cell run there, and the
    findings."""
    from snamo.batch.results import load_rows
    from snamo.batch.summary import by_push_noise

    rows = [r for r in load_rows(folder / "results") if r.get("status") == "ok"]
    keep = complete_worlds(rows, need)
    rows = [r for r in rows if str(r["scenario_name"]) in keep]
    jobs = {(str(r["scenario_name"]), *_cell(r)) for r in rows}
    return {
        "worlds": len(keep),
        "cells": [list(c) for c in need],
        "jobs": len(jobs),
        "robust_available": True,
        "by_push_noise": by_push_noise(rows),
        "findings": findings(rows, need),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--worlds", type=int, default=50, help="worlds per size (4 sizes)")
    ap.add_argument("--levels", default=",".join(f"{x:g}" for x in LEVELS))
    ap.add_argument("--planners", default=None, help="default: namo, snamo (+ robust)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("--plot", type=Path, default=None)
    ap.add_argument("--out", type=Path, default=None, help="worlds and results (resumed)")
    ap.add_argument(
        "--first", default="", help="planner@level cells each world runs first, comma-separated"
    )
    ap.add_argument(
        "--report",
        action="store_true",
        help="run nothing: summarize --out's results on the worlds with every --first cell",
    )
    a = ap.parse_args(argv)
    levels = tuple(float(x) for x in a.levels.split(","))
    names = a.planners.split(",") if a.planners else planners()
    first = [(c.rsplit("@", 1)[0], float(c.rsplit("@", 1)[1])) for c in a.first.split(",") if c]
    if a.report:
        if a.out is None or not first:
            ap.error("--report needs --out and --first")
        res = report(a.out, first)
    else:
        res = run(a.worlds, levels, names, a.workers, a.out, first)
    if a.plot is not None:
        from snamo.batch.summary import uncertainty_figure

        uncertainty_figure(res["by_push_noise"]).savefig(a.plot)
        res["plot"] = str(a.plot)
    text = json.dumps(res, indent=2, default=str)
    if a.json is not None:
        a.json.write_text(text + "\n")
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
