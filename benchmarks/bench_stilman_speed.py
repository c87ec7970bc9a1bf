"""snamo's ``stilman`` planning time on namosim's single-robot files, without namosim
(issue 21, item 4: the speed half of ``bench_namosim_peer.py``, repeatable in seconds).

    python benchmarks/bench_stilman_speed.py [--repeat N] [--files a.svg,b.svg]
        [--peer docs/namosim_peer.json] [--json FILE]

Each file runs ``--repeat`` times (default 3) through ``load_any`` and ``run_scenario``
in this process, as ``bench_namosim_peer.py`` runs it once; the table gives the
planning time (the report's ``planning_time_s`` summed over the goals) of the first
run and the least over the runs, the least process CPU time of the plan calls (less
sensitive to a shared machine's load than the clock: the figure to compare two versions
of the code with, e.g. ``PYTHONPATH=COPY/src`` for a ``git archive`` copy of the one
before), the goals reached and the grid cells expanded (the same every run: the plans
do not depend on the clock). With ``--peer`` (default
``docs/namosim_peer.json`` when it exists) it adds namosim's planning time measured
by ``bench_namosim_peer.py`` and the ratio to the least time here (times measured at
different moments on a shared machine: the peer script's own ratio, both measured
one after the other, is the fairer one).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

from bench_namosim_peer import DATA, FILES, run_snamo, snamo_commit  # noqa: E402


def run_once(path: Path) -> dict[str, Any]:
    """One run of ``stilman`` on ``path``: the peer script's own measurement, plus the
    process CPU time of the plan calls (``plan_cpu_s``: what the machine's load changes
    least, for comparing two versions of the code on a shared machine)."""
    from snamo.planners.stilman import StilmanPlanner

    cpu = [0.0]
    make_plan = StilmanPlanner.make_plan

    def timed(self: Any, *a: Any, **k: Any) -> Any:
        t = time.process_time()
        try:
            return make_plan(self, *a, **k)
        finally:
            cpu[0] += time.process_time() - t

    StilmanPlanner.make_plan = timed  # type: ignore[method-assign]
    try:
        res = run_snamo(path)
    finally:
        StilmanPlanner.make_plan = make_plan  # type: ignore[method-assign]
    return {**res, "plan_cpu_s": cpu[0]}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--repeat", type=int, default=3, help="runs per file (default 3)")
    ap.add_argument("--files", default=",".join(FILES), help="comma-separated file names")
    ap.add_argument("--peer", type=Path, default=None, help="bench_namosim_peer.py's JSON")
    ap.add_argument("--json", type=Path, default=None, help="write the results here")
    args = ap.parse_args(argv)
    if args.repeat < 1:
        print(f"bench_stilman_speed.py: --repeat {args.repeat}: at least 1", file=sys.stderr)
        return 2
    names = [f.strip() for f in args.files.split(",") if f.strip()]
    missing = [n for n in names if not (DATA / n).is_file()]
    if missing:
        print(f"bench_stilman_speed.py: --files: not in {DATA}: {', '.join(missing)}",
              file=sys.stderr)  # fmt: skip
        return 2
    peer_path = args.peer
    if peer_path is None and (ROOT / "docs" / "namosim_peer.json").is_file():
        peer_path = ROOT / "docs" / "namosim_peer.json"
    peer: dict[str, float] = {}
    if peer_path is not None:
        try:
            data = json.loads(peer_path.read_text())
            peer = {
                r["file"]: float(r["namosim"]["planning_s"])
                for r in data["rows"]
                if r["namosim"].get("status") == "ok"
            }
        except (OSError, ValueError, KeyError, TypeError) as e:
            print(f"bench_stilman_speed.py: --peer {peer_path}: not a bench_namosim_peer.py "
                  f"result ({e})", file=sys.stderr)  # fmt: skip
            return 2

    runs: dict[str, list[dict[str, Any]]] = {n: [] for n in names}
    for _ in range(args.repeat):
        for n in names:
            runs[n].append(run_once(DATA / n))
    rows = []
    for n in names:
        rs = runs[n]
        times = [r["planning_s"] for r in rs]
        row = {
            "file": n,
            **{k: rs[0][k] for k in ("goals", "reached", "expansions", "transfers")},
            "first_s": times[0],
            "min_s": min(times),
            "median_s": statistics.median(times),
            "cpu_min_s": min(r["plan_cpu_s"] for r in rs),
            "same_every_run": all(
                (r["reached"], r["expansions"]) == (rs[0]["reached"], rs[0]["expansions"])
                for r in rs
            ),
            "namosim_s": peer.get(n),
        }
        row["ratio"] = row["namosim_s"] / row["min_s"] if peer.get(n) and row["min_s"] else None
        rows.append(row)
    head = ("| file | reached | cells expanded | planning s first / least | plan CPU ms least "
            "| namosim s | ratio |")  # fmt: skip
    print(head + "\n|---|---|---|---|---|---|---|")
    for r in rows:
        ns = "-" if r["namosim_s"] is None else f"{r['namosim_s']:.2f}"
        rat = "-" if r["ratio"] is None else f"{r['ratio']:.0f}x"
        print(f"| {r['file']} | {r['reached']}/{r['goals']} | {r['expansions']} | "
              f"{r['first_s']:.3f} / {r['min_s']:.3f} | {r['cpu_min_s'] * 1000:.1f} | {ns} | "
              f"{rat} |")  # fmt: skip
    tot = sum(r["min_s"] for r in rows)
    ptot = sum(r["namosim_s"] for r in rows if r["namosim_s"] is not None)
    print(f"\nleast planning time over the files: {tot:.3f} s"
          + (f" (namosim {ptot:.2f} s: {ptot / tot:.0f}x)" if peer and tot else ""))  # fmt: skip
    if args.json is not None:
        out = {
            "rows": rows,
            "repeat": args.repeat,
            "snamo_commit": snamo_commit(),
            "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
            "load_average": list(os.getloadavg()),
            "peer": str(peer_path) if peer_path else None,
        }
        args.json.write_text(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
