"""Run every benchmark and write the report ``docs/benchmarks.md``.

Run ``python benchmarks/run_all.py [--quick] [--out FILE.md] [--only STAGE]``
(``--only scaling|budget|startup|study|many_moves|uncertainty|fleets|authors|generated|multi``:
re-run one stage into the existing report, see :func:`rerun_only`; ``fleets``,
``authors`` and ``generated`` are the three several-robot sections of ``bench_multi.py``
(its ``--only`` parts, the generated worlds on two workers; the environment variables
``SNAMO_MULTI_WORLDS`` and ``SNAMO_MULTI_RUNS`` give its ``--worlds`` and ``--runs``),
``multi`` all three;
``many_moves``, plans of several moves on the
study's 200 worlds and namosim's files (``bench_many_moves.py``), runs only that
way: four planners on 200 worlds take longer than the rest of the report; with
``--from-json FILE`` the stage is not run: its figures come from that JSON, a
report's made elsewhere, e.g. by a frozen copy of the code).

1. grid search: the numba A* and Dijkstra against the plain-Python reference
   (``bench_search.py``);
2. one plan: the two-room world and generated worlds with 10, 30, 70 and 200
   obstacles, with and without the opening filter (``bench_planner.py``);
3. full runs: the two-room experiment, time shares (``bench_sim.py``);
4. a batch of generated worlds on the process pool with 1 and 2 workers
   (speed-up);
5. NAMO vs S-NAMO (and S-NAMO with two-move plans, full mode) on generated worlds:
   success rate, taboo intrusions, failure classes, and the extra path cost that
   social placement costs;
6. start-up of whole ``snamo`` processes (``bench_startup.py``: ``--n 9``; ``--quick``);
7. the social cost layer and placement-cost throughput (``bench_social.py``);
8. social placement on generated worlds, taboo zones removed and kept
   (``bench_social_study.py --worlds 10``; skipped in quick mode);
9. the time budget and memory per cell (``bench_budget.py --quick`` in a subprocess:
   its quick case list, minutes; skipped in quick mode);
10. several robots: steps per second and planning time with 1, 2, 4, 8 robots in a
    generated 20 x 20 m world, and the authors' multi-robot files run to the end
    (``bench_multi.py``; ``--quick``: 1, 2, 4 robots, one seed). It runs after the nine
    timed stages; its wall time is in its own figures (``multi.wall_s``).
11. big unknown buildings: whole runs on generated worlds of 10 to 400 obstacles, the
    robot knowing the walls, both planners, from scratch and incremental
    (``bench_scaling.py``, each case three times, the least CPU kept; ``--quick``: two
    small worlds, once). Also after the timed stages (``scaling.wall_s``).

The grid-search section also reports ``bench_search.py``'s kernel comparison (before and
after issue 13, and pyastar2d when installed). Section writers: ``report_sections.py``.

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
import re
import statistics
import subprocess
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
import report_sections as R  # noqa: E402
from report_sections import STUDY_PLANNERS  # noqa: E402

#: Generated worlds of the NAMO vs S-NAMO study: (rooms, obstacles, size).
STUDY = [(3, 10, "8x8"), (4, 20, "10x10"), (6, 30, "12x12"), (8, 50, "15x15")]
#: The quick mode's worlds (2 of them): small, so that every job takes about a second at most.
STUDY_QUICK = [(2, 4, "6x6")]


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


#: Why a push stopped before its end (re-plan reasons, docs/report.md); the first one a
#: goal ending with an intrusion has names how its box came to stay in a zone.
PUSH_STOPS = ("push blocked", "failed push", "taboo placement", "unobserved placement")


def intrusion_stop(row: dict[str, Any]) -> str:
    """How a goal ending with a moved box in a taboo zone came to it: the push stop among
    its re-plan reasons (``PUSH_STOPS``), else ``planned`` (a push that ended there as
    planned: plain NAMO)."""
    try:
        reasons = json.loads(row.get("replan_reasons") or "{}")
    except (TypeError, ValueError):
        reasons = {}
    for why in PUSH_STOPS:
        if reasons.get(why):
            return why
    return "planned"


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
        if int(r["taboo_intrusions"] or 0) > 0:
            by[p]["stops"].append(intrusion_stop(r))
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
            "intrusion_stops": dict(sorted(Counter(d["stops"]).items())),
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


def run_startup(
    tmp: Path, quick: bool, cold: int | None = None, before: str | None = None
) -> dict[str, Any]:
    """``bench_startup.py`` (whole processes): ``--n 9``, or ``--quick`` (3 runs);
    ``cold``: the runs on an empty kernel cache of each kind (None: its default);
    ``before``: an older source tree measured in turns with this one."""
    import bench_startup

    out = tmp / "startup.json"
    args = (["--quick"] if quick else ["--n", "9"]) + ["--json", str(out)]
    args += [] if cold is None else ["--cold", str(cold)]
    bench_startup.main(args + ([] if before is None else ["--before", before]))
    return json.loads(out.read_text())


#: ``--only startup`` with ``SNAMO_STARTUP_COLD=0``: the first-run part is not re-run
#: (it takes minutes, and a loaded machine makes it meaningless); its text is kept.
KEPT_FIRST_RUN = "*Not re-run with the table above (`SNAMO_STARTUP_COLD=0`): measured {when}.*"


def keep_first_run(section: list[str], old: list[str]) -> list[str]:
    """``section`` (the start-up section without its first-run part) with the first-run
    subsection of ``old`` (the report's lines) kept as it was, said so (with the date
    and commit of the run that measured it)."""
    head = "### The first run: an empty kernel cache"
    if head not in old:
        return section
    i = old.index(head)
    j = next((k for k in range(i + 1, len(old)) if old[k].startswith("## ")), len(old))
    kept = old[i + 1 : j]
    while kept and not kept[0].strip():
        kept = kept[1:]
    if kept and kept[0].startswith(KEPT_FIRST_RUN.split("{")[0]):
        note, kept = kept[0], kept[1:]  # kept before: its note stands
    else:
        start = next(k for k in range(i, -1, -1) if old[k] == "## Start-up")
        m = next(
            (re.search(r"re-run on its own on ([\d-]+), commit (\w+)", ln) for ln in old[start:i]
             if "re-run on its own" in ln),
            None,
        )  # fmt: skip
        when = f"on {m.group(1)} at commit {m.group(2)}" if m else "in an earlier run"
        note = KEPT_FIRST_RUN.format(when=when)
    while kept and not kept[0].strip():
        kept = kept[1:]
    body = [ln for ln in section if not ln.startswith("The first run on an empty kernel cache")]
    while body and not body[-1].strip():
        body = body[:-1]
    return [*body, "", head, "", note, "", *kept]


def run_multi(tmp: Path, quick: bool, only: str | None = None) -> dict[str, Any]:
    """``bench_multi.py`` (its default, or ``--quick``; ``only``: one of its parts, the
    generated worlds on two workers): its figures and its wall time.

    In full mode a failure is reported in the sections (``{"error": ...}``) rather than
    losing the rest of a long run; in quick mode (CI) it fails the run."""
    import bench_multi

    out = tmp / "multi.json"
    t0 = time.perf_counter()
    argv = ["--quick"] if quick else []
    if only is not None:
        argv += ["--only", only, "--workers", "2"]
    # the generated worlds: worlds per K, and a JSON-lines file of finished worlds to go on
    # from (bench_multi.py --worlds, --runs)
    for var, flag in (("SNAMO_MULTI_WORLDS", "--worlds"), ("SNAMO_MULTI_RUNS", "--runs")):
        if os.environ.get(var):
            argv += [flag, os.environ[var]]
    try:
        bench_multi.main(argv + ["--json", str(out)])
        res = json.loads(out.read_text())
    except Exception as e:
        if quick:
            raise
        return {"error": f"bench_multi.py failed: {type(e).__name__}: {e}"}
    res["wall_s"] = time.perf_counter() - t0
    return res


def run_scaling(quick: bool) -> dict[str, Any]:
    """``bench_scaling.py`` (its five worlds, or ``--quick``): its figures and wall time."""
    import bench_scaling

    t0 = time.perf_counter()
    # full mode: each case three times, the least planning CPU kept (the runs are
    # deterministic; one run on this shared 2-core machine varies by about 10 %)
    res = bench_scaling.run(quick, repeat=1 if quick else 3)
    res["wall_s"] = time.perf_counter() - t0
    return res


def run_social(tmp: Path, quick: bool) -> dict[str, Any]:
    """``bench_social.py``: its default, or ``--quick`` (no 1000 x 1000 grid)."""
    import bench_social

    out = tmp / "social.json"
    bench_social.main((["--quick"] if quick else []) + ["--json", str(out)])
    return json.loads(out.read_text())


#: Worlds per size (4 sizes) of the social placement study in full mode.
SOCIAL_STUDY_WORLDS = 10


def run_social_study(tmp: Path, quick: bool) -> dict[str, Any]:
    """``bench_social_study.py --worlds 10`` (full mode only): its summary."""
    if quick:
        return {"skipped": "bench_social_study.py takes minutes (full mode: --worlds 10)"}
    import bench_social_study

    out = tmp / "social_study.json"
    bench_social_study.main(["--worlds", str(SOCIAL_STUDY_WORLDS), "--out", str(out)])
    res = json.loads(out.read_text())
    return {
        "worlds_per_size": SOCIAL_STUDY_WORLDS,
        "worlds": len({r["world"] for r in res["rows"]}),
        "summary": res["summary"],
    }


def run_budget(tmp: Path, quick: bool) -> dict[str, Any]:
    """``bench_budget.py --quick --json F`` in a subprocess (full mode only).

    A failure is reported in the section (``{"error": ...}``) rather than losing the
    rest of a long full run.
    """
    if quick:
        return {"skipped": "even bench_budget.py --quick takes minutes (full mode runs it)"}
    out = tmp / "budget.json"
    proc = subprocess.run(
        [sys.executable, str(HERE / "bench_budget.py"), "--quick", "--json", str(out)],
        stderr=subprocess.PIPE,  # its tables go to this process's stdout as they come
        text=True,
    )
    if proc.returncode != 0 or not out.is_file():
        tail = " ".join(proc.stderr.strip().splitlines()[-3:])
        return {"error": f"bench_budget.py exited with {proc.returncode}: {tail}"}
    return json.loads(out.read_text())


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


#: The study's environment variables a run records in its command.
STUDY_ENV = (
    "SNAMO_EXPANSION_BUDGET",
    "SNAMO_STUDY_WORLDS",
    "SNAMO_STUDY_PLANNERS",
    "SNAMO_STUDY_WORKERS",
)


def batch_span(rows: list[dict[str, Any]], workers: int = 2) -> float:
    """Wall time of the jobs of a results table: the rows' worker time, summed over the
    jobs (one per world and planner) and shared by the ``workers`` (seconds)."""
    per_job = {r["job_key"]: float(r.get("job_wall_time_s") or 0.0) for r in rows}
    return sum(per_job.values()) / max(1, workers)


def run_study(tmp: Path, quick: bool) -> dict[str, Any]:
    """Stage 5 alone (``--only study``): NAMO vs S-NAMO (and two-move S-NAMO) on the
    200 generated worlds (quick: the 2 small ones), two workers, its findings.

    Environment: ``SNAMO_STUDY_WORLDS`` worlds per size (default 50: the 200; quick: 2),
    ``SNAMO_STUDY_PLANNERS`` the planners, comma-separated, run one after the other on
    all the worlds in chunks of 10 (default ``namo,snamo,snamo:max_moves=2``),
    ``SNAMO_STUDY_RESULTS`` a results folder to resume (a run stopped part-way keeps its
    finished jobs; the findings count each planner's finished worlds),
    ``SNAMO_STUDY_STOP_AT`` a time (Unix seconds) after which no new chunk starts (the
    findings are then of the worlds finished), ``SNAMO_STUDY_FIRST`` world names
    (file stems, comma-separated) every planner runs first, before the others (a run
    that may not finish does the worlds a change affects first), ``SNAMO_STUDY_WORKERS`` the worker
    processes (default 2). ``SNAMO_EXPANSION_BUDGET`` (the planners' budget in search
    work instead of seconds) is recorded with them."""
    configs = STUDY_QUICK if quick else STUDY
    per = int(os.environ.get("SNAMO_STUDY_WORLDS", "2" if quick else "50"))
    names = [p for p in os.environ.get("SNAMO_STUDY_PLANNERS", "").split(",") if p.strip()]
    planners = [p.strip() for p in names] or STUDY_PLANNERS
    given = os.environ.get("SNAMO_STUDY_RESULTS")
    out = Path(given) if given else tmp / "study_results"
    files = generate(out / "worlds" if given else tmp / "study", per, configs)
    # Seed-major (each size's world 0, then each size's world 1, ...): a run stopped
    # part-way has the same number of worlds of every size.
    files = sorted(files, key=lambda f: (int(f.stem.rsplit("-", 1)[1]), f.name))
    stop_at = float(os.environ.get("SNAMO_STUDY_STOP_AT", "inf"))
    workers = max(1, int(os.environ.get("SNAMO_STUDY_WORKERS", "2")))
    out.mkdir(parents=True, exist_ok=True)
    loads = out / "load.jsonl"  # the load at each chunk's start, kept across sittings
    first = {w.strip() for w in os.environ.get("SNAMO_STUDY_FIRST", "").split(",") if w.strip()}
    phases = [[f for f in files if f.stem in first], [f for f in files if f.stem not in first]]
    for part in phases if first else [files]:
        for p in planners:  # one planner after the other, in chunks of 10 worlds
            for i in range(0, len(part), 10):
                if time.time() >= stop_at:
                    break
                with loads.open("a") as fh:
                    fh.write(json.dumps({"t": time.time(), "load1": os.getloadavg()[0]}) + "\n")
                batch(part[i : i + 10], out, workers, [p])
    from snamo.batch.results import load_rows

    rows = [r for r in load_rows(out) if r["planner"] in planners]
    findings = study(rows)
    findings["worlds"] = len(files)
    findings["worlds_by_planner"] = {
        p: len({r["scenario_path"] for r in rows if r["planner"] == p}) for p in planners
    }
    two = [r for r in rows if r["planner"] == "snamo:max_moves=2" and r.get("status") == "ok"]
    if two:
        worlds = {r["scenario_path"] for r in two}
        one = [
            r for r in rows
            if r["planner"] == "snamo" and r.get("status") == "ok" and r["scenario_path"] in worlds
        ]  # fmt: skip
        findings["two_moves_same_worlds"] = {
            "worlds": len(worlds),
            "goals": len(two),
            "two_reached": sum(1 for r in two if r["reached"]),
            "snamo_reached": sum(1 for r in one if r["reached"]),
        }
    findings["wall_s"] = batch_span(rows, workers)
    findings["workers"] = workers
    lines = loads.read_text().splitlines() if loads.is_file() else []
    samples = [json.loads(x)["load1"] for x in lines if x.strip()]
    samples.append(os.getloadavg()[0])
    findings["load"] = f"{min(samples):.1f} to {max(samples):.1f}"
    findings["expansion_budget"] = os.environ.get("SNAMO_EXPANSION_BUDGET") or None
    env = " ".join(f"{k}={os.environ[k]}" for k in STUDY_ENV if os.environ.get(k))
    findings["command"] = (env + " " if env else "") + "python benchmarks/run_all.py --only study"
    return findings


def rerun_only(stage: str, quick: bool, out: Path, from_json: Path | None = None) -> int:
    """``--only scaling`` (or ``budget``, ``startup``, ``study``, ``many_moves``): re-run
    that stage, replace its section of ``out`` (from its heading to the next ``## ``) and
    its key of the JSON beside it, noting the date and commit."""
    js = out.with_suffix(".json")
    if not out.is_file() or not js.is_file():
        print(f"run_all.py: --only needs an existing report: {out} or {js} is missing")
        return 2
    data = json.loads(js.read_text())
    if from_json is not None:
        # The stage's figures from a run made elsewhere (e.g. from a frozen copy of the
        # code while it changed): put into the report as they are.
        res = json.loads(from_json.read_text())
        res = res.get(stage, res)
        res.setdefault("rerun", {"date": time.strftime("%Y-%m-%d"), "commit": git_commit()})
        res["rerun"].setdefault("quick", quick)
    elif stage == "budget":
        res = run_budget(Path(tempfile.mkdtemp(prefix="snamo-bench-")), False)
    elif stage == "study":
        res = run_study(Path(tempfile.mkdtemp(prefix="snamo-bench-")), quick)
    elif stage == "startup":
        cold = os.environ.get("SNAMO_STARTUP_COLD")
        before = os.environ.get("SNAMO_STARTUP_BEFORE")  # a source tree, e.g. git archive's
        with tempfile.TemporaryDirectory(prefix="snamo-bench-") as tmp:
            res = run_startup(Path(tmp), quick, None if cold is None else int(cold), before)
        if before:
            res["before_label"] = os.environ.get("SNAMO_STARTUP_BEFORE_LABEL", before)
    elif stage == "many_moves":
        res = run_many_moves(quick)
    elif stage == "uncertainty":
        res = run_uncertainty(quick, out.parent)
    elif stage in MULTI_STAGES:
        return rerun_multi(stage, quick, out, data)
    else:
        res = run_scaling(quick)
    if from_json is None:
        res["rerun"] = {"date": time.strftime("%Y-%m-%d"), "commit": git_commit(), "quick": quick}
    if stage == "startup" and not res.get("cold"):
        old_cold = data.get("startup", {}).get("cold") or data.get("startup", {}).get("cold_kept")
        if old_cold:  # not re-run: the figures of the run before, as they were
            res["cold_kept"] = old_cold
    if res.get("worlds_per_size"):
        res["rerun"]["worlds"] = res["worlds_per_size"]
    data[stage] = res
    sections = {
        "budget": R.budget_section,
        "startup": R.startup_section,
        "study": R.study_section,
        "many_moves": R.many_moves_section,
        "uncertainty": R.uncertainty_section,
    }
    section = sections.get(stage, R.scaling_section)(res)
    text = out.read_text(encoding="utf-8").split("\n")
    if stage == "startup" and not res.get("cold") and from_json is None:
        section = keep_first_run(section, text)
    body = replace_section(text, section, append=stage in ("many_moves", "uncertainty"))
    if body is None:
        print(f"run_all.py: {out} has no section {section[0]!r} to replace")
        return 2
    out.write_text("\n".join(body).rstrip("\n") + "\n", encoding="utf-8")
    js.write_text(json.dumps(data, indent=2, default=str) + "\n")
    print(f"wrote the {stage} section of {out}")
    return 0


#: The several-robot parts ``--only`` re-runs (``bench_multi.py``'s parts, ``multi``: all
#: three), and the report sections they write.
MULTI_STAGES: dict[str, tuple[str, ...]] = {
    "fleets": ("fleets",),
    "authors": ("authors",),
    "generated": ("generated",),
    "multi": ("fleets", "authors", "generated"),
}
#: Stages ``--only`` re-runs on their own.
ONLY_STAGES = (
    "scaling",
    "budget",
    "startup",
    "study",
    "many_moves",
    "uncertainty",
    *MULTI_STAGES,
)


def replace_section(text: list[str], section: list[str], append: bool = False) -> list[str] | None:
    """``text`` with the section of ``section``'s heading (to the next ``## ``) replaced by
    ``section`` (None: no such heading, unless ``append``: then added at the end)."""
    head = section[0]
    if head not in text:
        if not append:
            return None
        text = [*text, "", head, ""]
    i = text.index(head)
    j = next((k for k in range(i + 1, len(text)) if text[k].startswith("## ")), len(text))
    return [*text[:i], *section, *text[j:]]


def rerun_multi(stage: str, quick: bool, out: Path, data: dict[str, Any]) -> int:
    """``--only fleets|authors|generated|multi``: re-run those parts of ``bench_multi.py``
    (the generated worlds on two workers) and replace their sections and their keys of
    ``data["multi"]``, noting the date, commit, command and load."""
    parts = MULTI_STAGES[stage]
    with tempfile.TemporaryDirectory(prefix="snamo-bench-") as tmp:
        res = run_multi(Path(tmp), quick, None if stage == "multi" else stage)
    if "error" in res:
        print(f"run_all.py: {res['error']}")
        return 1
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    mu = data.setdefault("multi", {})
    mu.pop("error", None)
    reruns = mu.setdefault("rerun", {})
    env = "".join(f"{v}={os.environ[v]} " for v in ("SNAMO_MULTI_WORLDS", "SNAMO_MULTI_RUNS")
                  if os.environ.get(v))  # fmt: skip
    command = f"{env}python benchmarks/run_all.py --only {stage}" + (" --quick" if quick else "")
    for part in parts:
        mu[part] = res[part]
        reruns[part] = {"date": time.strftime("%Y-%m-%d"), "commit": git_commit(),
                        "quick": quick, "command": command, "load_average": load,
                        "cores": os.cpu_count()}  # fmt: skip
    writers = {
        "fleets": R.multi_section,
        "authors": R.multi_authors_section,
        "generated": R.multi_generated_section,
    }
    text: list[str] | None = out.read_text(encoding="utf-8").split("\n")
    for part in parts:
        assert text is not None
        section = writers[part](mu)
        text = replace_section(text, section)
        if text is None:
            print(f"run_all.py: {out} has no section {section[0]!r} to replace")
            return 2
    assert text is not None
    out.write_text("\n".join(text).rstrip("\n") + "\n", encoding="utf-8")
    out.with_suffix(".json").write_text(json.dumps(data, indent=2, default=str) + "\n")
    print(f"wrote the {', '.join(parts)} section(s) of {out}")
    return 0


def run_uncertainty(quick: bool, docs: Path) -> dict[str, Any]:
    """``bench_uncertainty.py``: NAMO, S-NAMO (and uncertainty-aware S-NAMO when it
    exists) at push noise 0, 1 and 3 on the study's worlds (``SNAMO_UNCERTAINTY_WORLDS``
    per size, default 50: the 200; quick: 1), its plot into ``docs/img``;
    ``SNAMO_UNCERTAINTY_RESULTS``: a results folder to resume."""
    import bench_uncertainty

    per = int(os.environ.get("SNAMO_UNCERTAINTY_WORLDS", "1" if quick else "50"))
    folder = os.environ.get("SNAMO_UNCERTAINTY_RESULTS")
    names = bench_uncertainty.planners()
    # world by world, plain and robust S-NAMO at the noisy levels first (the target)
    first = [(n, lv) for lv in (1.0, 3.0) for n in names if n != "namo"]
    res = bench_uncertainty.run(
        per, bench_uncertainty.LEVELS, names, 2, Path(folder) if folder else None, first
    )
    plot = docs / "img" / "uncertainty_vs_push_noise.png"
    from snamo.batch.summary import uncertainty_figure

    uncertainty_figure(res["by_push_noise"]).savefig(plot)
    res["plot"] = "img/uncertainty_vs_push_noise.png"
    res["load"] = " / ".join(f"{x:.1f}" for x in os.getloadavg())
    res["worlds_per_size"] = per
    return res


def run_many_moves(quick: bool) -> dict[str, Any]:
    """``bench_many_moves.py`` (its 200 worlds and namosim's files, or ``--quick``; the
    environment variable ``SNAMO_MANY_MOVES_WORLDS`` sets the worlds per size, and
    ``SNAMO_MANY_MOVES_ARGS`` adds its options, e.g. ``--dir DIR --max-wall 3600``: a
    results folder kept, so that the same command resumes a run cut short)."""
    import shlex

    import bench_many_moves

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "many_moves.json"
        per = os.environ.get("SNAMO_MANY_MOVES_WORLDS")
        argv = (["--quick"] if quick else []) + (["--worlds", per] if per else [])
        argv += shlex.split(os.environ.get("SNAMO_MANY_MOVES_ARGS", ""))
        bench_many_moves.main(argv + ["--json", str(out)])
        res = json.loads(out.read_text())
    if per:
        res["worlds_per_size"] = int(per)
    return res


def git_commit() -> str:
    """The checked-out commit (short), or "unknown" outside a git checkout."""
    try:
        r = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=HERE, capture_output=True, text=True
        )
    except OSError:
        return "unknown"
    return r.stdout.strip() or "unknown"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="CI mode: seconds per benchmark")
    ap.add_argument(
        "--out",
        type=Path,
        default=None,
        help="report to write (default: docs/benchmarks.md; with --quick, a temporary folder)",
    )
    ap.add_argument(
        "--only",
        choices=list(ONLY_STAGES),
        help="re-run one stage and put its section and figures into the existing report"
        " (its other sections, from their own run, are kept as they are)",
    )
    ap.add_argument(
        "--from-json",
        type=Path,
        default=None,
        help="with --only: take the stage's figures from this JSON (a report's, or the"
        " stage's own) instead of running it",
    )
    args = ap.parse_args(argv)
    quick = args.quick
    if args.only:
        out = args.out or HERE.parent / "docs" / "benchmarks.md"
        return rerun_only(args.only, quick, out, args.from_json)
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

    stage("1/9 grid search")
    bench_search.main((["--quick"] if quick else []) + ["--json", str(tmp / "search.json")])
    search = json.loads((tmp / "search.json").read_text())
    stage("2/9 one plan")
    planner = bench_planner.run(quick)
    # Attach world sizes (obstacles, cells) to the planner rows for the fits and plots.
    for r in planner["rows"]:
        r["obstacles"] = 2 if r["world"].startswith("two-room") else int(r["world"].split()[0])
        r["grid_cells"] = r.get("grid_cells")
    stage("3/9 full runs")
    sim = bench_sim.run(quick)

    stage("4/9 batch speed-up")
    configs = STUDY_QUICK if quick else STUDY
    files = generate(tmp / "worlds", 2 if quick else 25, configs)  # 2 or 100 worlds
    # Quick mode: one batch of both planners serves the speed-up and the study.
    batch_planners = ["namo", "snamo"] if quick else ["snamo"]
    b1 = batch(files, tmp / "b1", 1, batch_planners)
    b2 = batch(files, tmp / "b2", 2, batch_planners)
    stage("5/9 NAMO vs S-NAMO")
    if quick:
        study_files, bs = files, b2
    else:
        study_files = generate(tmp / "study", 50)  # 200 worlds
        bs = batch(study_files, tmp / "study_results", 2, STUDY_PLANNERS)
    findings = study(bs["rows"])
    findings["worlds"] = len(study_files)
    stage("6/9 start-up")
    startup = run_startup(tmp, quick)
    stage("7/9 social cost layer")
    social = run_social(tmp, quick)
    stage("8/9 social placement study")
    social_study = run_social_study(tmp, quick)
    stage("9/9 time budget and memory")
    budget = run_budget(tmp, quick)
    stage("")
    print("several robots", flush=True)  # after the timed stages (docstring, item 10)
    multi = run_multi(tmp, quick)
    print("big unknown buildings", flush=True)  # after the timed stages (item 11)
    scaling = run_scaling(quick)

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

    lines = [
        *R.header(info, quick, time.perf_counter() - t_start),
        *R.search_section(search),
        *R.kernels_section(search.get("kernels")),
        *R.planner_section(two, gen, fits, pics),
        *R.sim_section(sim),
        *R.batch_section(len(files), configs, batch_planners, b1, b2),
        *R.study_section(findings),
        *R.startup_section(startup),
        *R.social_section(social),
        *R.social_study_section(social_study),
        *R.budget_section(budget),
        *R.multi_section(multi),
        *R.multi_authors_section(multi),
        *R.multi_generated_section(multi),
        *R.scaling_section(scaling),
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
                "startup": startup,
                "social": social,
                "social_study": social_study,
                "budget": budget,
                "multi": multi,
                "scaling": scaling,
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
