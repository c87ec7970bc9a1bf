"""snamo's ``stilman`` against namosim's own Stilman 2005 agent on namosim's
single-robot files (issue 21, item 4): goals reached and planning time, per file.

    python benchmarks/bench_namosim_peer.py --namosim-src DIR [--namosim-python PY]
        [--shims DIR] [--files a.svg,b.svg] [--timeout S] [--json FILE] [--markdown FILE]

namosim (Chroma-CITI/namosim, MIT) is not a dependency of snamo and never enters this
repository. ``--namosim-src DIR`` names a folder holding its ``namosim`` package (the
folder that contains ``namosim/simulator.py``); ``--namosim-python`` the interpreter of
an environment with its pure-Python dependencies (default: ``DIR/../.venv/bin/python``
if it exists, else this interpreter); ``--shims DIR`` a folder put on its ``PYTHONPATH``
before ``DIR`` with stand-ins for ROS 2 modules (default: ``DIR/../shims`` if it
exists). namosim runs in a subprocess per file through its own scenario runner
(``namosim.simulator.create_sim_from_file(...).run()``, what its ``namosim run`` command
does) with its display and RViz off (``NAMO_DEACTIVATE_TKINTER``,
``NAMO_DEACTIVATE_RVIZ``); its planning time is its own timer (the report's
``planning_time`` per goal: the time of the agent's ``think`` calls, summed over the
steps of the goal). A file whose agent is not a Stilman agent (``minimal_nav_only.svg``:
``navigation_only_behavior``) is given to namosim with the behaviour changed to
``stilman_2005_behavior`` and its default parameters (say so in the table: ``*``).
snamo's ``stilman`` runs in this process on the same files (``load_any`` then
``run_scenario``), its planning time the report's ``planning_time_s`` per goal. Ratio:
namosim's planning time over snamo's.

Without ``--namosim-src`` it says what is needed and exits 2.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
DATA = ROOT / "tests" / "data" / "namosim"

#: namosim's single-robot files that both namosim's importer and snamo's accept
#: (robot_starts_in_collision.svg is refused by snamo's importer, citi_lab_base.svg has
#: two robots).
FILES = [
    "1_robot_2_obstacles.svg",
    "1_robot_2_goals.svg",
    "minimal_stilman_2005.svg",
    "minimal_nav_only.svg",
    "obstacle_on_goal.svg",
]

NEEDS = (
    "bench_namosim_peer.py: needs --namosim-src DIR, a folder holding namosim's "
    "'namosim' package (Chroma-CITI/namosim, MIT; not on this machine's package index, "
    "and never a dependency of snamo: keep it outside this repository), with "
    "--namosim-python PY, the interpreter of an environment with namosim's pure-Python "
    "dependencies (numpy, shapely, pydantic, pydantic-xml, pyyaml, matplotlib, "
    "svgpath2mpl, triangle, opencv-python-headless, bidict, cairosvg, pillow, "
    "jsonpickle, typer, scipy, scikit-image), and --shims DIR if ROS 2 (rclpy) is not "
    "installed; see docs/benchmarks.md, 'snamo's stilman against namosim's Stilman agent'."
)

#: Run in namosim's interpreter: its own scenario runner, then its own report.
DRIVER = r"""
import json, sys, time
from namosim.simulator import create_sim_from_file
sim = create_sim_from_file(simulation_file_path=sys.argv[1], logs_dir=sys.argv[2])
goals = sum(len(a._navigation_goals) for a in sim.ref_world.agents.values())
t0 = time.perf_counter()
sim.run()
wall = time.perf_counter() - t0
rows = []
for agent_id, st in sim.report.agent_stats.items():
    for gs in st.goal_stats.values():
        rows.append({
            "agent": agent_id,
            "goal": list(gs.goal_pose),
            "succeeded": bool(gs.succeeded),
            "planning_s": gs.planning_time,
            "first_plan_s": gs.initial_planning_time,
            "transfers": gs.n_transfers,
            "steps": gs.n_steps,
            "timeouts": gs.n_planning_timeouts,
        })
print("NAMOSIM_RESULT " + json.dumps({"goals": goals, "wall_s": wall, "rows": rows}))
"""

_BEHAVIOR_RE = re.compile(r'type="navigation_only_behavior"\s*/>')


def stilman_copy(src: Path, dst: Path) -> bool:
    """Copy ``src`` to ``dst`` with a navigation-only agent turned into a Stilman agent
    (default parameters); True when the behaviour was changed."""
    text = src.read_text()
    new = _BEHAVIOR_RE.sub('type="stilman_2005_behavior"><parameters /></behavior>', text)
    dst.write_text(new)
    return new != text


def run_namosim(
    path: Path, src: Path, python: str, shims: Path | None, timeout: float, work: Path
) -> dict[str, Any]:
    """namosim's Stilman agent on one file, in a subprocess."""
    copy = work / path.name
    forced = stilman_copy(path, copy)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [str(p) for p in ([shims] if shims else []) + [src]]
        + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else [])
    )
    env.update(NAMO_DEACTIVATE_TKINTER="1", NAMO_DEACTIVATE_RVIZ="1", MPLBACKEND="Agg")
    env.pop("ROS_DISTRO", None)
    logs = work / f"logs_{path.stem}"
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(
            [python, "-c", DRIVER, str(copy), str(logs)],
            env=env,
            cwd=str(work),
            capture_output=True,
            text=True,
            timeout=timeout,
        )
    except subprocess.TimeoutExpired:
        return {"status": "timeout", "forced": forced, "wall_s": time.perf_counter() - t0}
    wall = time.perf_counter() - t0
    for line in proc.stdout.splitlines():
        if line.startswith("NAMOSIM_RESULT "):
            res = json.loads(line[len("NAMOSIM_RESULT ") :])
            rows = res["rows"]
            return {
                "status": "ok",
                "forced": forced,
                "goals": res["goals"],
                "reached": sum(r["succeeded"] for r in rows),
                "planning_s": sum(r["planning_s"] for r in rows),
                "first_plan_s": max((r["first_plan_s"] for r in rows), default=0.0),
                "transfers": sum(r["transfers"] for r in rows),
                "run_wall_s": res["wall_s"],
                "wall_s": wall,
                "goal_rows": rows,
            }
    tail = (proc.stderr or proc.stdout).strip().splitlines()[-3:]
    return {"status": "error", "forced": forced, "wall_s": wall, "error": " | ".join(tail)}


def run_snamo(path: Path) -> dict[str, Any]:
    """snamo's ``stilman`` on one file, in this process."""
    from snamo.importers import load_any
    from snamo.sim import run_scenario

    t0 = time.perf_counter()
    res = run_scenario(load_any(path), "stilman")
    goals = res.report.goals
    return {
        "goals": len(goals),
        "reached": sum(g.reached for g in goals),
        "planning_s": sum(g.planning_time_s for g in goals),
        "first_plan_s": max((g.first_plan_time_s for g in goals), default=0.0),
        "expansions": sum(g.expansions for g in goals),
        "transfers": sum(g.pushes for g in goals),
        "wall_s": time.perf_counter() - t0,
    }


def snamo_commit() -> str:
    try:
        out = subprocess.run(
            ["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return out.stdout.strip() or "unknown"


def ratio(a: float | None, b: float | None) -> float | None:
    if a is None or b is None or b <= 0:
        return None
    return a / b


def table(rows: list[dict[str, Any]]) -> str:
    head = [
        "file",
        "reached snamo / namosim",
        "planning s snamo / namosim",
        "first plan s snamo / namosim",
        "ratio",
    ]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        s, n = r["snamo"], r["namosim"]
        name = r["file"] + (" *" if n.get("forced") else "")
        if n["status"] == "ok":
            reached = f"{s['reached']}/{s['goals']} / {n['reached']}/{n['goals']}"
            plan = f"{s['planning_s']:.3f} / {n['planning_s']:.2f}"
            first = f"{s['first_plan_s']:.3f} / {n['first_plan_s']:.2f}"
        else:
            why = n["status"] + (f" after {n['wall_s']:.0f} s" if n["status"] == "timeout" else "")
            reached = f"{s['reached']}/{s['goals']} / {why}"
            plan = f"{s['planning_s']:.3f} / -"
            first = f"{s['first_plan_s']:.3f} / -"
        rat = r["ratio"]
        out.append(
            f"| {name} | {reached} | {plan} | {first} | "
            + ("-" if rat is None else f"{rat:.0f}x")
            + " |"
        )
    return "\n".join(out)


def docs_lines(res: dict[str, Any]) -> list[str]:
    """The report's lines for these results (``docs/benchmarks.md``, "Plans of many
    moves"; ``report_sections.py`` writes them from ``docs/namosim_peer.json``)."""
    sm = res["summary"]
    load = ", ".join(f"{x:.1f}" for x in res.get("load_average", []))
    forced = any(r["namosim"].get("forced") for r in res["rows"])
    lines = [
        "`stilman` against namosim's own Stilman 2005 agent (`benchmarks/bench_namosim_peer.py`"
        f", {res['date']}, snamo commit {res.get('snamo_commit', '?')}, "
        f"{res.get('machine', '')}, load average at the end {load}; namosim: "
        f"{res.get('namosim_version') or res['namosim_src']}). namosim runs through its own "
        "scenario runner (`create_sim_from_file(...).run()`, display and RViz off) in a "
        "subprocess per file; its planning time is its own report's (`planning_time` per "
        "goal: the agent's `think` calls summed over the goal's steps), snamo's the "
        "report's `planning_time_s`; both ran on the same loaded machine, one after the "
        "other, so the ratio is the fairer figure than either time.",
        "",
        table(res["rows"]),
        "",
    ]
    if forced:
        lines += [
            "`*`: the file's agent is namosim's navigation-only agent; namosim was given it "
            "as a Stilman agent with default parameters (snamo's `stilman` plans it as it "
            "plans every file).",
            "",
        ]
    lines += [
        "To reproduce: put namosim's source in a folder outside this repository "
        "(`DIR/namosim/...`, with its LICENSE), its pure-Python dependencies in a virtual "
        "environment `DIR/../.venv`, a stand-in for ROS 2's `rclpy` in `DIR/../shims` (its "
        "`utils.py` imports `rclpy.impl.rcutils_logger` at module level; with RViz off no "
        "other ROS module is imported), then `python benchmarks/bench_namosim_peer.py "
        "--namosim-src DIR --namosim-version TEXT --json docs/namosim_peer.json` and "
        "`python benchmarks/run_all.py --only many_moves --from-json docs/benchmarks.json` "
        "(re-writes this section from the figures kept, with these lines). Without "
        "`--namosim-src` the script says what it needs and exits 2.",
        "",
    ]
    ran = [x for x in res["rows"] if x["namosim"]["status"] == "ok"]
    fewer = [x["file"] for x in ran if x["snamo"]["reached"] < x["namosim"]["reached"]]
    per = [x["ratio"] for x in ran if x["ratio"] is not None]
    differ = [
        f"{x['file']} (snamo {x['snamo']['transfers']}, namosim {int(x['namosim']['transfers'])})"
        for x in ran
        if x["snamo"]["transfers"] != x["namosim"]["transfers"]
    ]
    r = sm["ratio"]
    below = [f"{x['file']} ({x['ratio']:.0f}x)" for x in ran if x["ratio"] is not None
             and x["ratio"] < 100]  # fmt: skip
    verdict = [
        "Issue 21's targets on these files: goals reached at least namosim's: "
        + ("met on every file" if not fewer else "not met on " + ", ".join(fewer))
        + "; planning time at least 100x less: "
        + (
            "not measured"
            if r is None
            else ("met" if r >= 100 else "not met")
            + f" over the files ({r:.0f}x), "
            + (
                "and on every file"
                if not below
                else f"on {len(per) - len(below)} of {len(per)} files, not on " + ", ".join(below)
            )
            + f" ({min(per):.0f}x to {max(per):.0f}x per file)"
        )
        + "."
    ]
    if differ:
        verdict[0] += (
            " The two planners moved a different number of obstacles on "
            + ", ".join(differ)
            + ": their times there compare different plans."
        )
    lines += [*verdict, "", *[f"- {n}" for n in res.get("notes", [])]]
    if res.get("notes"):
        lines.append("")
    lines += [
        f"Goals reached: snamo {sm['reached_snamo']}/{sm['goals']}, namosim "
        f"{sm['reached_namosim']}/{sm['goals']} ({sm['namosim_ran']} of {sm['files']} files "
        f"run by namosim); planning time over the files namosim ran: snamo "
        f"{sm['planning_s_snamo']:.2f} s, namosim {sm['planning_s_namosim']:.2f} s"
        + ("" if r is None else f" ({r:.0f}x)")
        + ".",
        "",
    ]
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--namosim-src", type=Path, default=None, help="folder holding namosim/")
    ap.add_argument("--namosim-python", default=None, help="interpreter for namosim")
    ap.add_argument("--shims", type=Path, default=None, help="ROS 2 stand-ins (PYTHONPATH)")
    ap.add_argument("--files", default=",".join(FILES), help="comma-separated file names")
    ap.add_argument("--timeout", type=float, default=1200.0, help="seconds per namosim run")
    ap.add_argument("--json", type=Path, default=None, help="write the results here")
    ap.add_argument("--markdown", type=Path, default=None, help="write the table here")
    ap.add_argument(
        "--namosim-version",
        default="",
        help="what namosim source this is (recorded in the JSON and the report)",
    )
    args = ap.parse_args(argv)

    if args.namosim_src is None:
        print(NEEDS, file=sys.stderr)
        return 2
    src = args.namosim_src.resolve()
    if not (src / "namosim" / "simulator.py").is_file():
        print(
            f"bench_namosim_peer.py: --namosim-src {args.namosim_src}: no "
            f"namosim/simulator.py there. {NEEDS}",
            file=sys.stderr,
        )
        return 2
    python = args.namosim_python
    if python is None:
        venv = src.parent / ".venv" / "bin" / "python"
        python = str(venv) if venv.exists() else sys.executable
    shims = args.shims
    if shims is None and (src.parent / "shims").is_dir():
        shims = src.parent / "shims"
    names = [f.strip() for f in args.files.split(",") if f.strip()]
    missing = [n for n in names if not (DATA / n).is_file()]
    if missing:
        print(f"bench_namosim_peer.py: --files: not in {DATA}: {', '.join(missing)}",
              file=sys.stderr)  # fmt: skip
        return 2

    t0 = time.perf_counter()
    rows = []
    with tempfile.TemporaryDirectory(prefix="namosim-peer-") as tmp:
        for name in names:
            path = DATA / name
            s = run_snamo(path)
            n = run_namosim(path, src, python, shims, args.timeout, Path(tmp))
            rows.append(
                {
                    "file": name,
                    "snamo": s,
                    "namosim": n,
                    "ratio": ratio(n.get("planning_s"), s["planning_s"]),
                }
            )
            print(f"{name}: snamo {s['reached']}/{s['goals']} in {s['planning_s']:.3f} s, "
                  f"namosim {n['status']} {n.get('reached', '-')}/{n.get('goals', '-')} "
                  f"in {n.get('planning_s', float('nan')):.2f} s", file=sys.stderr)  # fmt: skip
    ok = [r for r in rows if r["namosim"]["status"] == "ok"]
    summary = {
        "files": len(rows),
        "namosim_ran": len(ok),
        "reached_snamo": sum(r["snamo"]["reached"] for r in rows),
        "reached_namosim": sum(r["namosim"].get("reached", 0) for r in rows),
        "goals": sum(r["snamo"]["goals"] for r in rows),
        "planning_s_snamo": sum(r["snamo"]["planning_s"] for r in ok),
        "planning_s_namosim": sum(r["namosim"]["planning_s"] for r in ok),
    }
    summary["ratio"] = ratio(summary["planning_s_namosim"], summary["planning_s_snamo"])
    res = {
        "rows": rows,
        "summary": summary,
        "namosim_src": str(src),
        "namosim_python": python,
        "namosim_version": args.namosim_version,
        "snamo_commit": snamo_commit(),
        "shims": str(shims) if shims else None,
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "load_average": list(os.getloadavg()),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "wall_s": time.perf_counter() - t0,
    }
    md = table(rows)
    if args.json is not None:
        args.json.write_text(json.dumps(res, indent=2) + "\n")
    if args.markdown is not None:
        args.markdown.write_text(md + "\n")
    print(md)
    r = summary["ratio"]
    print(
        f"\nall files namosim ran: snamo {summary['planning_s_snamo']:.3f} s, namosim "
        f"{summary['planning_s_namosim']:.2f} s" + ("" if r is None else f" ({r:.0f}x)")
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
