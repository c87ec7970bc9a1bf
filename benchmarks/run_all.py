"""Run every benchmark and write the report ``docs/benchmarks.md``.

Run ``python benchmarks/run_all.py [--quick] [--out FILE.md]``.

1. grid search: the numba A* and Dijkstra against the plain-Python reference
   (``bench_search.py``);
2. one plan: the two-room world and generated worlds with 10, 30, 70 and 200
   obstacles, with and without the opening filter (``bench_planner.py``);
3. full runs: the two-room experiment, time shares (``bench_sim.py``);
4. a batch of generated worlds on the process pool with 1 and 2 workers
   (speed-up);
5. NAMO vs S-NAMO (and S-NAMO with two-move plans, full mode) on generated worlds:
   success rate, taboo intrusions, and the extra path cost that social placement costs.

It also fits how planning time grows with obstacles and with grid cells
(log-log slope) and draws the plots next to the report (``img/bench_*.png`` beside
``--out``), and writes the figures as JSON beside it (``benchmarks.json``), from which
``benchmarks/figures.py`` fills the README's figures.

The full mode (the default ``--out`` is ``docs/benchmarks.md``: the figures in the
repository) takes several minutes. ``--quick`` (CI) takes seconds per benchmark: fewer
and smaller worlds, fewer repetitions, no compile-time subprocesses; it writes into a
new temporary folder unless ``--out`` is given, never over the committed report.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import sys
import tempfile
import time
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import bench_planner  # noqa: E402
import bench_search  # noqa: E402
import bench_sim  # noqa: E402

#: Generated worlds of the NAMO vs S-NAMO study: (rooms, obstacles, size).
STUDY = [(3, 10, "8x8"), (4, 20, "10x10"), (6, 30, "12x12"), (8, 50, "15x15")]
#: The quick mode's worlds (2 of them): small, so that every job takes about a second at most.
STUDY_QUICK = [(2, 4, "6x6")]
#: Planners of the study: the two of the paper, and S-NAMO with two-move plans (full mode).
STUDY_PLANNERS = ["namo", "snamo", "snamo:max_moves=2"]


def machine() -> dict[str, Any]:
    import numba
    import numpy
    import scipy
    import shapely

    import snamo

    mem = ""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal"):
                mem = f"{int(line.split()[1]) / 2**20:.0f} GiB"
    except OSError:
        pass
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "memory": mem,
        "os": platform.platform(),
        "python": platform.python_version(),
        "snamo": snamo.__version__,
        "numpy": numpy.__version__,
        "numba": numba.__version__,
        "shapely": shapely.__version__,
        "scipy": scipy.__version__,
    }


def generate(
    folder: Path, per_config: int, configs: list[tuple[int, int, str]] = STUDY
) -> list[Path]:
    from snamo.worldgen import generate_files
    from snamo.worldgen.generator import parse_size

    files: list[Path] = []
    for rooms, n, size in configs:
        files += generate_files(rooms, n, parse_size(size), 0, folder, count=per_config)
    return sorted(files)


def batch(files: list[Path], out: Path, workers: int, planners: list[str]) -> dict[str, Any]:
    from snamo.batch.jobs import expand_jobs
    from snamo.batch.results import load_rows
    from snamo.batch.runner import run_batch

    jobs = expand_jobs(files, planners, [0]).jobs
    t0 = time.perf_counter()
    run_batch(jobs, out, workers=workers, progress=None)
    wall = time.perf_counter() - t0
    return {"wall_s": wall, "jobs": len(jobs), "rows": load_rows(out)}


def study(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """NAMO vs S-NAMO from batch rows (one row per job and goal)."""
    by: dict[str, dict[str, Any]] = defaultdict(lambda: defaultdict(list))
    per_goal: dict[tuple[str, int], dict[str, dict[str, Any]]] = defaultdict(dict)
    for r in rows:
        p = r["planner"]
        if r.get("status") != "ok":
            by[p]["failed_jobs"].append(r["job_key"])
            continue
        by[p]["reached"].append(bool(r["reached"]))
        by[p]["taboo"].append(int(r["taboo_intrusions"] or 0))
        by[p]["pushes"].append(int(r["pushes"] or 0))
        if not r["reached"]:
            by[p]["classes"].append(str(r.get("failure_class") or "unclassified"))
        per_goal[(r["scenario_path"], int(r["goal_index"]))][p] = r
    out: dict[str, Any] = {}
    for p, d in by.items():
        n = len(d["reached"])
        out[p] = {
            "goals": n,
            "reached": sum(d["reached"]),
            "success_rate": sum(d["reached"]) / n if n else math.nan,
            "goals_ending_with_intrusion": sum(1 for t in d["taboo"] if t > 0),
            "pushes": sum(d["pushes"]),
            "failed_jobs": len(d["failed_jobs"]),
            "failure_classes": dict(sorted(Counter(d["classes"]).items())),
        }
    # Extra path cost of social placement: goals both planners reached.
    extra = []
    for pair in per_goal.values():
        if "namo" in pair and "snamo" in pair:
            a, b = pair["namo"], pair["snamo"]
            if a["reached"] and b["reached"]:
                extra.append(float(b["path_cost"]) - float(a["path_cost"]))
    out["both_reached"] = len(extra)
    out["extra_cost_mean"] = statistics.fmean(extra) if extra else math.nan
    out["extra_cost_median"] = statistics.median(extra) if extra else math.nan
    out["extra_cost_positive"] = sum(1 for e in extra if e > 1e-6)
    return out


def two_moves_line(findings: dict[str, Any]) -> list[str]:
    """The sentence on two-move plans, when the study ran them (full mode)."""
    two, one = findings.get("snamo:max_moves=2"), findings.get("snamo")
    if not two or not one:
        return []
    return [
        f"With two-move plans (`snamo:max_moves=2`, same worlds) S-NAMO reaches "
        f"{100 * two['success_rate']:.2f} % of the goals ({two['reached']}, "
        f"{two['reached'] - one['reached']:+d} on one-move S-NAMO).",
        "",
    ]


#: Failure classes of the run report (docs/report.md), in the order of their checks.
FAILURE_CLASSES = ("unreachable", "needs_more_moves", "social", "knowledge", "budget")


def failure_lines(findings: dict[str, Any]) -> list[str]:
    """Why goals are not reached: the failure classes of the unreached goals."""
    planners = [p for p in STUDY_PLANNERS if p in findings]
    seen = {c for p in planners for c in findings[p].get("failure_classes", {})}
    classes = [c for c in FAILURE_CLASSES if c in seen] + sorted(seen - set(FAILURE_CLASSES))
    if not classes:
        return []
    return [
        "Why goals are not reached (`failure_class` of every unreached goal, decided "
        "after the run by independent checks on the true world: docs/report.md):",
        "",
        md_table(
            ["planner", *classes],
            [[p, *(str(findings[p]["failure_classes"].get(c, 0)) for c in classes)]
             for p in planners],
        ),
        "",
    ]


def slope(xs: list[float], ys: list[float]) -> float:
    """Least-squares slope of log(y) against log(x)."""
    lx, ly = np.log(np.asarray(xs, float)), np.log(np.asarray(ys, float))
    if len(lx) < 2 or np.ptp(lx) == 0:
        return math.nan
    return float(np.polyfit(lx, ly, 1)[0])


def plots(planner_rows: list[dict[str, Any]], folder: Path) -> list[str]:
    from matplotlib.figure import Figure

    folder.mkdir(parents=True, exist_ok=True)
    names = []
    for x_key, label, fname in (
        ("obstacles", "obstacles in the world", "bench_plan_vs_obstacles.png"),
        ("grid_cells", "grid cells", "bench_plan_vs_cells.png"),
    ):
        fig = Figure(figsize=(6, 4), dpi=100)
        ax = fig.add_subplot()
        for cfg in ("snamo", "namo", "snamo, no opening filter"):
            pts = [r for r in planner_rows if r["config"] == cfg and r.get(x_key)]
            if pts:
                ax.plot(
                    [r[x_key] for r in pts],
                    [r["median_time_ms"] for r in pts],
                    marker="o",
                    label=cfg,
                )
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(label)
        ax.set_ylabel("median planning time (ms)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(folder / fname)
        names.append(fname)
    return names


def md_table(header: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="CI mode: seconds per benchmark")
    ap.add_argument(
        "--out",
        type=Path,
        default=None,
        help="report to write (default: docs/benchmarks.md; with --quick, a temporary folder)",
    )
    args = ap.parse_args(argv)
    quick = args.quick
    if args.out is None:
        args.out = (
            Path(tempfile.mkdtemp(prefix="snamo-bench-quick-")) / "benchmarks.md"
            if quick
            else HERE.parent / "docs" / "benchmarks.md"
        )
    t_start = time.perf_counter()
    stages: dict[str, float] = {}
    last: list[Any] = [t_start, ""]  # start time and name of the running stage

    def stage(name: str) -> None:
        """Print the next stage's name, record how long the previous one took."""
        now = time.perf_counter()
        if last[1]:
            stages[last[1]] = now - last[0]
            print(f"    {now - last[0]:.1f} s", flush=True)
        last[:] = [now, name]
        if name:
            print(name, flush=True)

    info = machine()
    tmp = Path(tempfile.mkdtemp(prefix="snamo-bench-"))

    stage("1/5 grid search")
    bench_search.main((["--quick"] if quick else []) + ["--json", str(tmp / "search.json")])
    search = json.loads((tmp / "search.json").read_text())
    stage("2/5 one plan")
    planner = bench_planner.run(quick)
    # Attach world sizes (obstacles, cells) to the planner rows for the fits and plots.
    for r in planner["rows"]:
        r["obstacles"] = 2 if r["world"].startswith("two-room") else int(r["world"].split()[0])
        r["grid_cells"] = r.get("grid_cells")
    stage("3/5 full runs")
    sim = bench_sim.run(quick)

    stage("4/5 batch speed-up")
    configs = STUDY_QUICK if quick else STUDY
    files = generate(tmp / "worlds", 2 if quick else 25, configs)  # 2 or 100 worlds
    # Quick mode: one batch of both planners serves the speed-up and the study.
    batch_planners = ["namo", "snamo"] if quick else ["snamo"]
    b1 = batch(files, tmp / "b1", 1, batch_planners)
    b2 = batch(files, tmp / "b2", 2, batch_planners)
    stage("5/5 NAMO vs S-NAMO")
    if quick:
        study_files, bs = files, b2
    else:
        study_files = generate(tmp / "study", 50)  # 200 worlds
        bs = batch(study_files, tmp / "study_results", 2, STUDY_PLANNERS)
    findings = study(bs["rows"])
    findings["worlds"] = len(study_files)
    stage("")

    img = args.out.parent / "img"
    pics = plots(planner["rows"], img)
    two = [r for r in planner["rows"] if r["world"].startswith("two-room")]
    gen = [r for r in planner["rows"] if not r["world"].startswith("two-room")]
    fits = {}
    for cfg in ("snamo", "namo"):
        pts = [r for r in gen if r["config"] == cfg]
        fits[cfg] = {
            "obstacles": slope([r["obstacles"] for r in pts], [r["median_time_ms"] for r in pts]),
            "cells": slope([r["grid_cells"] for r in pts], [r["median_time_ms"] for r in pts]),
        }

    lines: list[str] = []
    mode = "quick mode (CI)" if quick else "full mode"
    lines += [
        "# Benchmarks",
        "",
        f"Made by `python benchmarks/run_all.py{' --quick' if quick else ''}` ({mode}) "
        f"on {time.strftime('%Y-%m-%d')}, in {time.perf_counter() - t_start:.0f} s. "
        "Medians; times after numba compilation (the on-disk cache is warm).",
        "",
        md_table(["machine", ""], [[k, str(v)] for k, v in info.items()]),
        "",
        "## Grid search (numba vs plain Python)",
        "",
        "400 x 400 random grid, 27 % blocked (`benchmarks/bench_search.py`).",
        "",
        md_table(
            ["query", "numba", "Python reference", "ratio"],
            [
                [
                    "A* corner to corner",
                    f"{1e3 * search['long']['numba_median_s']:.1f} ms",
                    f"{1e3 * search['long']['ref_median_s']:.0f} ms",
                    f"{search['long']['ratio']:.0f}x",
                ],
                [
                    f"A* short (median of {search['short']['queries'][0]})",
                    f"{1e6 * search['short']['numba_median_s']:.1f} µs",
                    f"{1e6 * search['short']['ref_median_s']:.0f} µs",
                    f"{search['short']['ratio']:.0f}x",
                ],
                [
                    "cost field, full grid",
                    f"{1e3 * search['cost_field']['numba_median_s']:.1f} ms",
                    f"{1e3 * search['cost_field']['ref_median_s']:.0f} ms",
                    f"{search['cost_field']['ratio']:.0f}x",
                ],
            ],
        ),
        "",
        (
            f"One-off compilation in a fresh process with an empty cache: "
            f"{search['compile']['cold']['total_s']:.1f} s; a second process loads the "
            f"cache in {search['compile']['cached']['total_s']:.2f} s."
            if search["compile"]["cold"] is not None
            else "Compilation and cache load: not measured in quick mode."
        ),
        "",
        "## One plan",
        "",
        "Start to first goal, every obstacle known and identified "
        "(`benchmarks/bench_planner.py`; generated worlds: median over seeds).",
        "",
        md_table(
            [
                "world",
                "planner",
                "grid cells",
                "median ms",
                "max ms",
                "A* calls",
                "obstacles evaluated",
            ],
            [
                [
                    r["world"],
                    r["config"],
                    f"{r['grid_cells']:.0f}",
                    f"{r['median_time_ms']:.1f}",
                    f"{r['max_time_ms']:.1f}",
                    f"{r['median_astar_calls']:.0f}",
                    f"{r['median_obstacles_evaluated']:.0f}",
                ]
                for r in two + gen
            ],
        ),
        "",
        "Growth (least-squares log-log slope of the median planning time over the "
        "generated worlds; the generator's automatic resolution is 0.05 m up to 15 m "
        "and 0.1 m above, so the 70-obstacle worlds have fewer cells than the "
        "30-obstacle ones and the two fits are not interchangeable): "
        + "; ".join(
            f"{cfg}: time ∝ obstacles^{f['obstacles']:.2f}, time ∝ cells^{f['cells']:.2f}"
            for cfg, f in fits.items()
        )
        + ".",
        "",
        *(f"![{p}](img/{p})" for p in pics),
        "",
        "## Full runs",
        "",
        "Every goal in order, sensing, re-planning (`benchmarks/bench_sim.py`).",
        "",
        md_table(
            [
                "world",
                "planner",
                "reached",
                "steps",
                "wall ms",
                "planning",
                "sensing",
                "safety",
                "validity",
                "sensing µs/step",
                "safety µs/step",
            ],
            [
                [
                    r["world"],
                    r["planner"],
                    f"{r['reached']:.0f}/{r['goals']:.0f}",
                    f"{r['steps']:.0f}",
                    f"{1e3 * r['wall_s']:.1f}",
                    *(
                        f"{100 * r[k + '_s'] / r['wall_s']:.0f} %"
                        for k in ("planning", "sensing", "safety", "validity")
                    ),
                    f"{r['sensing_us_per_step']:.0f}",
                    f"{r['safety_us_per_step']:.0f}",
                ]
                for r in sim["rows"]
            ],
        ),
        "",
        "## Batch on the process pool",
        "",
        f"{len(files)} generated worlds ({', '.join(f'{n} obstacles' for _, n, _ in configs)}), "
        f"{' and '.join(batch_planners)}, one seed, `snamo.batch.run_batch`.",
        "",
        md_table(
            ["workers", "jobs", "wall s", "jobs/s", "speed-up"],
            [
                [
                    "1",
                    str(b1["jobs"]),
                    f"{b1['wall_s']:.1f}",
                    f"{b1['jobs'] / b1['wall_s']:.1f}",
                    "1.00",
                ],
                [
                    "2",
                    str(b2["jobs"]),
                    f"{b2['wall_s']:.1f}",
                    f"{b2['jobs'] / b2['wall_s']:.1f}",
                    f"{b1['wall_s'] / b2['wall_s']:.2f}",
                ],
            ],
        ),
        "",
        "## NAMO vs S-NAMO on generated worlds",
        "",
        f"{len(study_files)} generated worlds, one seed, every goal "
        "(`snamo generate` defaults: push cost 2.0, robot knows the walls).",
        "",
        md_table(
            [
                "planner",
                "goals",
                "reached",
                "success rate",
                "goals ending with a taboo intrusion",
                "pushes",
                "failed jobs",
            ],
            [
                [
                    p,
                    str(findings[p]["goals"]),
                    str(findings[p]["reached"]),
                    f"{100 * findings[p]['success_rate']:.1f} %",
                    str(findings[p]["goals_ending_with_intrusion"]),
                    str(findings[p]["pushes"]),
                    str(findings[p]["failed_jobs"]),
                ]
                for p in STUDY_PLANNERS
                if p in findings
            ],
        ),
        "",
        *two_moves_line(findings),
        *failure_lines(findings),
        f"On the {findings['both_reached']} goals both planners reached, S-NAMO's path "
        f"cost (transit + push cost x push length) exceeds NAMO's by "
        f"{findings['extra_cost_mean']:.2f} m on average (median "
        f"{findings['extra_cost_median']:.2f} m; higher on "
        f"{findings['extra_cost_positive']} goals).",
        "",
    ]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines) + "\n", encoding="utf-8")
    (args.out.with_suffix(".json")).write_text(
        json.dumps(
            {
                "machine": info,
                "search": search,
                "planner": planner,
                "sim": sim,
                "batch": {"1": b1["wall_s"], "2": b2["wall_s"], "jobs": b1["jobs"]},
                "study": findings,
                "fits": fits,
                "quick": quick,
                "date": time.strftime("%Y-%m-%d"),
                "wall_s": time.perf_counter() - t_start,
                "stages_s": stages,
            },
            indent=2,
            default=str,
        )
        + "\n"
    )
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
