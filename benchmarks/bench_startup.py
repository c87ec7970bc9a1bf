"""Start-up time a user feels: ``snamo --help``, ``snamo validate``, ``snamo run`` (default world).

Run ``python benchmarks/bench_startup.py [--quick] [--n N] [--cold N] [--src DIR]
[--before DIR] [--no-pyc] [--json FILE]``.

Each command runs as a whole process (``python -m snamo ...``), N times, interleaved
(so that a busy machine slows every command alike), after one untimed run of each
that compiles the grid kernels if numba's cache is cold. Printed per command: the
median wall time, the median CPU time of the process (user + system: less sensitive
than wall time to other work on the machine) and the target. ``--src DIR`` runs
another source tree (e.g. an older checkout's ``src``) with this interpreter; ``--before
DIR`` runs each command on that tree too, in turns with this one, so that before and
after are measured in the same conditions (on a shared machine, the only fair way).

Python's own cache of compiled modules (``__pycache__/*.pyc``) is on, as on every
installation (pip compiles the bytecode at install; a checkout writes it at its first
import): the processes run without ``PYTHONDONTWRITEBYTECODE`` (which some sandboxes
set; with it and no cached bytecode, every process compiles snamo's ~100 modules from
source again: about 0.1 to 0.3 s more CPU per ``snamo run``), so that the untimed run
writes it; ``--no-pyc`` keeps the environment's setting instead (bytecode already
cached is read either way).

The first run of an installation (``--cold N``, default 3, none with ``--quick``):
``snamo run`` with ``NUMBA_CACHE_DIR`` pointed at a new empty folder each time, so
that every kernel compiles, as it does on a fresh install; in turns with a helper
process compiling half the kernels (``SNAMO_WARMUP_HELPER=1``) and in one process
(``SNAMO_WARMUP_HELPER=0``; the default picks the helper only when a core is idle).
Printed: wall and CPU time (the process and its helper; minus a warm run's CPU: the
compiling), the goals reached (the first run must reach as many as any later one:
compiling never counts against planning), the slowest first plan call and the
1-minute load average (other work on the machine inflates the wall time far more than
the CPU time).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

#: (label, arguments after ``snamo``, target wall seconds).
COMMANDS: list[tuple[str, list[str], float]] = [
    ("snamo --help", ["--help"], 0.5),
    ("snamo validate", ["validate"], 0.5),
    ("snamo run", ["run", "-q", "--no-trace", "-o", "{tmp}"], 1.5),
]


def _once(args: list[str], env: dict[str, str], cwd: str) -> tuple[float, float]:
    """(wall, cpu) seconds of one whole process."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [sys.executable, "-m", "snamo", *args],
        env=env,
        cwd=cwd,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    err = proc.stderr.read().decode(errors="replace") if proc.stderr else ""
    if proc.stderr:
        proc.stderr.close()
    if proc.returncode != 0:
        raise RuntimeError(f"snamo {' '.join(args)} exited {proc.returncode}: {err[-1000:]}")
    return wall, usage.ru_utime + usage.ru_stime


def _cold_once(env: dict[str, str], cwd: str, helper: bool) -> dict[str, Any]:
    """One ``snamo run`` on an empty kernel cache: times, goals reached, plan calls."""
    with tempfile.TemporaryDirectory(prefix="snamo-cold-") as cache:
        out = Path(cache) / "out"
        e = {**env, "NUMBA_CACHE_DIR": str(Path(cache) / "numba")}
        e["SNAMO_WARMUP_HELPER"] = "1" if helper else "0"
        load0 = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
        wall, cpu = _once(["run", "--no-trace", "-o", str(out)], e, cwd)
        report = json.loads((out / "report.json").read_text(encoding="utf-8"))
    goals = report["goals"]
    return {
        "helper": helper,
        "wall_s": wall,
        "cpu_s": cpu,
        "reached": report["totals"]["reached"],
        "goals": len(goals),
        "slowest_plan_s": max((g.get("first_plan_time_s") or 0.0) for g in goals),
        "planning_s": report["totals"]["planning_time_s"],
        "load_average_1min": load0,
    }


def run_cold(n: int, src: str | None = None, pyc: bool = True) -> dict[str, Any]:
    """``n`` cold ``snamo run`` of each kind (helper process or not), in turns."""
    env = _env(src, pyc)
    with tempfile.TemporaryDirectory(prefix="snamo-startup-") as tmp:
        warm_cpu = []
        rows: list[dict[str, Any]] = []
        for _ in range(n):
            for helper in (True, False):
                rows.append(_cold_once(env, tmp, helper))
        for _ in range(3):  # the same run on the usual (warm) cache: no compiling
            with tempfile.TemporaryDirectory(prefix="snamo-warm-") as d:
                warm_cpu.append(_once(["run", "--no-trace", "-o", d], env, tmp)[1])
    summary = []
    for helper in (True, False):
        rs = [r for r in rows if r["helper"] == helper]
        cpu = statistics.median(r["cpu_s"] for r in rs)
        summary.append(
            {
                "helper": helper,
                "runs": len(rs),
                "wall_median_s": statistics.median(r["wall_s"] for r in rs),
                "wall_min_s": min(r["wall_s"] for r in rs),
                "cpu_median_s": cpu,
                "compile_cpu_s": cpu - statistics.median(warm_cpu),
                "reached": [r["reached"] for r in rs],
                "goals": rs[0]["goals"],
                "slowest_plan_s": max(r["slowest_plan_s"] for r in rs),
                "load_average_1min": [r["load_average_1min"] for r in rs],
            }
        )
    return {
        "n": n,
        "warm_cpu_median_s": statistics.median(warm_cpu),
        "rows": summary,
        "runs": rows,
        "cores": os.cpu_count(),
    }


def _env(src: str | None, pyc: bool) -> dict[str, str]:
    """The environment of the measured processes: ``src`` first on the path; with
    ``pyc``, Python's bytecode cache on (no ``PYTHONDONTWRITEBYTECODE``)."""
    env = dict(os.environ)
    if pyc:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
    if src:
        env["PYTHONPATH"] = os.pathsep.join([src, env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


def _rows(n: int, samples: dict[str, list[tuple[float, float]]]) -> list[dict[str, Any]]:
    rows = []
    for label, _, target in COMMANDS:
        walls = [w for w, _ in samples[label]]
        cpus = [c for _, c in samples[label]]
        rows.append(
            {
                "command": label,
                "runs": n,
                "wall_median_s": statistics.median(walls),
                "wall_min_s": min(walls),
                "cpu_median_s": statistics.median(cpus),
                "target_s": target,
                "meets_target": statistics.median(walls) <= target,
            }
        )
    return rows


def run(
    n: int, src: str | None = None, pyc: bool = True, before: str | None = None
) -> dict[str, Any]:
    """``n`` runs of each command in turns; ``before``: another source tree, each command
    run on it too, in turns with this one (``before_rows``: its figures, measured in the
    same conditions)."""
    trees = {"this": _env(src, pyc)}
    if before:
        trees = {"before": _env(before, pyc), **trees}
    with tempfile.TemporaryDirectory(prefix="snamo-startup-") as tmp:
        cmds = [(label, [a.replace("{tmp}", tmp) for a in args], t) for label, args, t in COMMANDS]
        for env in trees.values():
            for _, args, _ in cmds:  # compile or load the caches; not timed
                _once(args, env, tmp)
        samples = {t: {label: [] for label, _, _ in cmds} for t in trees}
        for _ in range(n):
            for label, args, _ in cmds:
                for t, env in trees.items():
                    samples[t][label].append(_once(args, env, tmp))
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    out = {"n": n, "src": src, "load_average_1min": load, "rows": _rows(n, samples["this"])}
    out["pyc"] = pyc
    if before:
        out["before"] = before
        out["before_rows"] = _rows(n, samples["before"])
    return out


def cold_table(res: dict[str, Any]) -> str:
    lines = [
        "| warm-up | runs | wall median (s) | wall min (s) | CPU median (s) | compile CPU (s) "
        "| goals reached | slowest first plan (s) | load (1 min) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in res["rows"]:
        load = ", ".join(f"{x:.1f}" for x in r["load_average_1min"] if x is not None)
        reached = ", ".join(f"{x}/{r['goals']}" for x in r["reached"])
        lines.append(
            f"| {'helper process (=1)' if r['helper'] else 'one process (=0)'} | {r['runs']} | "
            f"{r['wall_median_s']:.1f} | {r['wall_min_s']:.1f} | {r['cpu_median_s']:.1f} | "
            f"{r['compile_cpu_s']:.1f} | {reached} "
            f"| {r['slowest_plan_s']:.3f} | {load} |"
        )
    return "\n".join(lines)


def table(res: dict[str, Any]) -> str:
    lines = [
        "| command | runs | wall median (s) | wall min (s) | CPU median (s) | target (s) |",
        "|---|---|---|---|---|---|",
    ]
    for r in res["rows"]:
        ok = "" if r["meets_target"] else " (over)"
        lines.append(
            f"| `{r['command']}` | {r['runs']} | {r['wall_median_s']:.3f}{ok} | "
            f"{r['wall_min_s']:.3f} | {r['cpu_median_s']:.3f} | {r['target_s']:g} |"
        )
    if res.get("load_average_1min") is not None:
        lines.append(f"\nload average (1 min) at the end: {res['load_average_1min']:.2f}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="3 runs of each command")
    ap.add_argument("--n", type=int, default=None, help="runs of each command (default 9)")
    ap.add_argument("--src", default=None, help="run this source tree (PYTHONPATH)")
    ap.add_argument("--json", type=Path, default=None, help="also write the results here")
    ap.add_argument(
        "--cold", type=int, default=None, help="cold runs of each kind (default 3, 0 quick)"
    )
    ap.add_argument(
        "--before",
        default=None,
        metavar="DIR",
        help="also run this source tree (e.g. an older checkout's src), in turns with this one",
    )
    ap.add_argument(
        "--no-pyc",
        action="store_true",
        help="keep the environment's PYTHONDONTWRITEBYTECODE (default: Python's bytecode "
        "cache on, as on an installation)",
    )
    args = ap.parse_args(argv)
    n = args.n if args.n is not None else (3 if args.quick else 9)
    if n < 1:
        ap.error("--n must be at least 1")
    cold = args.cold if args.cold is not None else (0 if args.quick else 3)
    res = run(n, args.src, not args.no_pyc, args.before)
    print(table(res))
    if args.before:
        print(f"before ({args.before}):")
        print(table({"rows": res["before_rows"]}))
    if cold > 0:
        res["cold"] = run_cold(cold, args.src, not args.no_pyc)
        print(cold_table(res["cold"]))
    if args.json is not None:
        args.json.write_text(json.dumps(res, indent=2) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
