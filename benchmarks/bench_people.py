"""Benchmark: people in the room (issue 22, item 7).

Run ``python benchmarks/bench_people.py [--quick] [--worlds N] [--json FILE] [--md FILE]``;
``--seeds 0,3,5 --people 5 --planners snamo`` runs only those worlds and rows (one world
reproduced at a time), ``--resume`` keeps the jobs already in ``--json FILE`` and runs
the rest (a run cut short goes on where it stopped); with ``--redo`` as well, the jobs
selected are run again and replace theirs in the file (one row re-run after a change:
every job keeps the commit it was run at, and the tables say which).

Every plan call is bounded by search work, not seconds: ``--expansion-budget N``
(default: ``SNAMO_EXPANSION_BUDGET`` when set, else 5,000,000 expansions, as the
NAMO vs S-NAMO study; 0: the scenario's 10 s time budget), so that the outcomes do not
depend on the machine's load; only the planning times do.

Generated worlds (``snamo generate``'s generator, ``humans=K``: K people per world
walking routes or standing) with 0, 2 and 5 people; five planners on each:

* ``NAMO`` (``namo:humans=false``): Wu & Levihn, people ignored by the planner;
* ``S-NAMO`` (``snamo:humans=false``): the paper's S-NAMO, people ignored by the planner;
* ``S-NAMO + people`` (``snamo``): people-aware planning and acting (issue 22);
* ``S-NAMO + people, asking``: the same with ``ask_to_pass: true`` (level 3);
* ``S-NAMO + people, never passing`` (``snamo:human_pass=false``): people-aware, passing
  someone standing in the way for good only by a plan that keeps out of their personal
  space (else it waits on).

With ``humans=false`` the robot still never touches a person (the executor's stop is a
wait). Reported per (people, planner): goals reached, median time to goal (simulated s,
reached goals), personal-space intrusions (entries, of which the entries the person
made: ``personal_space_intrusions_by_person``; and seconds inside), the least
surface distance to a person, seconds waited for people, requests to pass, and the
planning time per call (median over calls' ``planning_time_s``, wall time on this
machine), and the unreached goals by failure class (``lost``; docs/report.md: ``people``,
a goal that ended on its limit while the robot waited for people). Every job is one
process-local run, in a fixed order; errors are counted.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import statistics
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

from snamo.planners.config import EXPANSION_BUDGET_ENV, default_expansion_budget
from snamo.sim.simulator import SimOptions, Simulation
from snamo.worldgen import generate_world

PLANNERS = (
    ("NAMO", "namo:humans=false"),
    ("S-NAMO", "snamo:humans=false"),
    ("S-NAMO + people", "snamo"),
    ("S-NAMO + people, asking", "snamo+ask"),
    ("S-NAMO + people, never passing", "snamo:human_pass=false"),
)
#: Steps per goal (0.1 s each: 300 s of simulated time).
MAX_STEPS = 3000
#: Search expansions per plan call unless ``--expansion-budget`` or the environment
#: say otherwise (the NAMO vs S-NAMO study's bound).
EXPANSION_BUDGET = 5_000_000
PEOPLE = (0, 2, 5)


def world(seed: int, humans: int) -> Any:
    return generate_world(4, 10, (12.0, 10.0), seed, humans=humans)


def run_job(seed: int, humans: int, spec: str) -> dict[str, Any]:
    s = world(seed, humans)
    if spec.endswith("+ask"):  # the robot's ask_to_pass (snamo run --ask-to-pass)
        spec = spec.removesuffix("+ask")
        s = dataclasses.replace(
            s, robots=tuple(dataclasses.replace(r, ask_to_pass=True) for r in s.robots)
        )
    t0 = time.perf_counter()
    try:
        opts = SimOptions(record_trace=False, max_steps_per_goal=MAX_STEPS)
        sim = Simulation(s, spec, 0, opts)
        res = sim.run()
    except Exception as e:  # a broken promise or a bug: counted, never hidden
        return {"error": f"{type(e).__name__}: {e}"[:300], "wall_s": time.perf_counter() - t0}
    goals = res.report.goals
    calls = [p.plan.stats.planning_time_s for p in res.trace.plans] if res.trace.plans else []
    return {
        "wall_s": time.perf_counter() - t0,
        "goals": len(goals),
        "reached": sum(g.reached for g in goals),
        "time_to_goal_s": [g.sim_time_s for g in goals if g.reached],
        "intrusions": sum(g.personal_space_intrusions for g in goals),
        "intrusions_by_person": sum(g.personal_space_intrusions_by_person for g in goals),
        "intrusion_s": sum(g.personal_space_time_s for g in goals),
        "min_distance": min(
            (g.min_human_distance for g in goals if g.min_human_distance is not None),
            default=None,
        ),
        "wait_s": sum(g.human_wait_s for g in goals),
        "pass_requests": sum(g.pass_requests for g in goals),
        "plans": sum(g.plans for g in goals),
        "plans_timed_out": sum(g.plans_timed_out for g in goals),
        "planning_s": sum(g.planning_time_s for g in goals),
        "call_s": calls,
        "lost": dict(Counter(g.failure_class or "unclassified" for g in goals if not g.reached)),
    }


def summarise(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    out = []
    for k in PEOPLE:
        for label, spec in PLANNERS:
            mine = [r for r in rows if r["humans"] == k and r["planner"] == spec]
            if not mine:
                continue  # a subset run (--people, --planners)
            ok = [r for r in mine if "error" not in r]
            times = [t for r in ok for t in r["time_to_goal_s"]]
            calls = [c for r in ok for c in r["call_s"]]
            dists = [r["min_distance"] for r in ok if r["min_distance"] is not None]
            out.append(
                {
                    "people": k,
                    "planner": label,
                    "spec": spec,
                    "worlds": len(mine),
                    "errors": len(mine) - len(ok),
                    "goals": sum(r["goals"] for r in ok),
                    "reached": sum(r["reached"] for r in ok),
                    "median_time_to_goal_s": statistics.median(times) if times else None,
                    "intrusions": sum(r["intrusions"] for r in ok),
                    "intrusions_by_person": sum(r.get("intrusions_by_person", 0) for r in ok),
                    "intrusion_s": sum(r["intrusion_s"] for r in ok),
                    "min_distance_m": min(dists) if dists else None,
                    "wait_s": sum(r["wait_s"] for r in ok),
                    "pass_requests": sum(r["pass_requests"] for r in ok),
                    "plans": sum(r["plans"] for r in ok),
                    "plans_timed_out": sum(r.get("plans_timed_out", 0) for r in ok),
                    "median_call_ms": 1e3 * statistics.median(calls) if calls else None,
                    "p95_call_ms": 1e3 * sorted(calls)[int(0.95 * (len(calls) - 1))]
                    if calls
                    else None,
                    "run": sorted({_label(r) for r in mine}),
                    "lost": _lost(ok),
                }
            )
    return out


def _lost(rows: list[dict[str, Any]]) -> dict[str, int] | None:
    """Unreached goals by failure class over ``rows``; None when a row predates the
    field (a results file of before it)."""
    if any("lost" not in r for r in rows):
        return None
    total: Counter[str] = Counter()
    for r in rows:
        total.update(r["lost"])
    return dict(sorted(total.items()))


def _label(row: dict[str, Any]) -> str:
    """The commit a job was run at and its plan calls' bound."""
    b = row.get("expansion_budget")
    bound = f"{b / 1e6:g}M expansions" if b else "10 s"
    return f"{row.get('commit') or '?'}, {bound}"


def load_results(path: Path) -> dict[str, Any]:
    """A ``--json`` file; the rows of a file of before the per-job labels get its run's
    commit."""
    data = json.loads(path.read_text())
    for r in data["rows"]:
        r.setdefault("commit", data.get("meta", {}).get("commit"))
    return data


def _f(v: Any, fmt: str) -> str:
    return "–" if v is None else format(v, fmt)


def _seeds(meta: dict[str, Any]) -> str:
    seeds = meta.get("seeds") or list(range(meta["worlds"]))
    if seeds == list(range(seeds[0], seeds[0] + len(seeds))):
        return f"{seeds[0]}-{seeds[-1]}"
    return ", ".join(str(x) for x in seeds)


def markdown(summary: list[dict[str, Any]], meta: dict[str, Any]) -> str:
    lines = [
        f"{meta['worlds']} generated worlds per row (4 rooms, 10 obstacles, 12 x 10 m, "
        f"seeds {_seeds(meta)}), one run each; `{meta['command']}`, "
        f"{meta['date']}, commit {meta['commit']}, {meta['wall_s']:.0f} s.",
        "",
        "| people | planner | reached | median time to goal (s) | intrusions (by the person) | "
        "time in personal space (s) | least distance (m) | waited (s) | asked | "
        "planning ms/call (median, p95) | errors | commit, plan bound |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in summary:
        lines.append(
            f"| {r['people']} | {r['planner']} (`{r['spec']}`) | {r['reached']}/{r['goals']} | "
            f"{_f(r['median_time_to_goal_s'], '.1f')} | {r['intrusions']} "
            f"({r['intrusions_by_person']}) | "
            f"{r['intrusion_s']:.1f} | {_f(r['min_distance_m'], '.2f')} | {r['wait_s']:.1f} | "
            f"{r['pass_requests']} | {_f(r['median_call_ms'], '.1f')}, "
            f"{_f(r['p95_call_ms'], '.1f')} | {r['errors']} | {'; '.join(r.get('run', []))} |"
        )
    lost = [
        f"{r['people']} people, {r['planner']}: "
        + ", ".join(f"{c} {n}" for c, n in r["lost"].items())
        for r in summary
        if r.get("lost")
    ]
    if lost:
        lines += ["", "Unreached goals by failure class (docs/report.md): " + "; ".join(lost) + "."]
    calls = sum(r["plans"] for r in summary)
    out = sum(r["plans_timed_out"] for r in summary)
    lines += [
        "",
        f"Plan calls: {calls}, of which {out} ran out of their budget. Rows bounded by "
        "search expansions (`SNAMO_EXPANSION_BUDGET`, docs/format.md) do not depend on the "
        "machine's load, only their planning times do; in rows bounded by the scenario's "
        "10 s `time_budget_s` the calls out of budget do.",
    ]
    return "\n".join(lines) + "\n"


def per_world(rows: list[dict[str, Any]]) -> str:
    """World by world, with people: goals reached and intrusions (of which by the
    person) of plain S-NAMO, people-aware S-NAMO, with asking and never passing (the
    analysis's data)."""
    shown = PLANNERS[1:]  # every row but NAMO's
    specs = [spec for _, spec in shown]
    heads = [f"{shown[0][0]}: reached, intrusions (by the person)"] + [lb for lb, _ in shown[1:]]
    lines = [
        "| seed | people | " + " | ".join(heads) + " |",
        "|---|---|" + "---|" * len(heads),
    ]
    for seed in sorted({r["seed"] for r in rows}):
        for k in PEOPLE[1:]:
            cells = []
            for spec in specs:
                r = next(
                    (x for x in rows if (x["seed"], x["humans"], x["planner"]) == (seed, k, spec)),
                    None,
                )
                if r is None or "error" in r:
                    cells.append("–" if r is None else "error")
                    continue
                cells.append(
                    f"{r['reached']}/{r['goals']}, {r['intrusions']} "
                    f"({r.get('intrusions_by_person', 0)})"
                )
            lines.append(f"| {seed} | {k} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="2 worlds (a smoke test)")
    ap.add_argument("--worlds", type=int, default=None, help="worlds per row (default 8)")
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("--md", type=Path, default=None)
    ap.add_argument("--seeds", default=None, help="comma-separated world seeds (default 0..N-1)")
    ap.add_argument("--people", default=None, help="comma-separated people counts (0,2,5)")
    ap.add_argument("--planners", default=None, help="comma-separated planner specs")
    ap.add_argument("--resume", action="store_true", help="keep the jobs already in --json")
    ap.add_argument(
        "--redo", action="store_true",
        help="with --resume: run the selected jobs again, replacing theirs in --json",
    )  # fmt: skip
    ap.add_argument(
        "--expansion-budget", type=int, default=None,
        help="search expansions per plan call (default: SNAMO_EXPANSION_BUDGET, else "
        f"{EXPANSION_BUDGET:,}; 0: the scenario's time budget)",
    )  # fmt: skip
    ap.add_argument(
        "--commit", default=None,
        help="the commit to record (default: git rev-parse HEAD; a frozen copy has no git)",
    )  # fmt: skip
    ap.add_argument(
        "--report", type=Path, default=None,
        help="print the tables of a --json FILE written earlier (no runs)",
    )  # fmt: skip
    a = ap.parse_args(argv)
    if a.report is not None:
        data = load_results(a.report)
        print(markdown(summarise(data["rows"]), data["meta"]))
        print(per_world(data["rows"]))
        return 0
    n = a.worlds if a.worlds is not None else (2 if a.quick else 8)
    seeds = [int(x) for x in a.seeds.split(",")] if a.seeds else list(range(n))
    people = [int(x) for x in a.people.split(",")] if a.people else list(PEOPLE)
    specs = a.planners.split(",") if a.planners else [spec for _, spec in PLANNERS]
    budget = a.expansion_budget
    if budget is None:
        budget = default_expansion_budget() or EXPANSION_BUDGET
    if budget > 0:  # every planner this process builds (docs/format.md)
        os.environ[EXPANSION_BUDGET_ENV] = str(budget)
    else:
        os.environ.pop(EXPANSION_BUDGET_ENV, None)
    from snamo.sim.warmup import warm_up

    warm_up()
    t0 = time.perf_counter()
    rows: list[dict[str, Any]] = []
    if a.resume and a.json is not None and a.json.exists():
        rows = load_results(a.json)["rows"]
    if a.redo:
        chosen = {(s, k, p) for s in seeds for k in people for p in specs}
        rows = [r for r in rows if (r["seed"], r["humans"], r["planner"]) not in chosen]
    done = {(r["seed"], r["humans"], r["planner"]) for r in rows}
    commit = (
        a.commit
        or subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=False
        ).stdout.strip()
    )
    md = ""
    for seed in seeds:
        for k in people:
            for spec in specs:
                if (seed, k, spec) in done:
                    continue
                r = run_job(seed, k, spec)
                r.update(
                    seed=seed, humans=k, planner=spec, commit=commit,
                    expansion_budget=budget or None,
                )  # fmt: skip
                rows.append(r)
                state = r.get("error") or f"{r['reached']}/{r['goals']}, {r['intrusions']} intr."
                print(f"seed {seed} people {k} {spec}: {state} ({r['wall_s']:.1f} s)", flush=True)
        # after each world, what is done so far (a run cut short still has its worlds)
        meta = {
            "worlds": len({r["seed"] for r in rows}),
            "seeds": sorted({r["seed"] for r in rows}),
            "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
            "commit": commit,
            "command": "python benchmarks/bench_people.py"
            + (f" --worlds {n}" if a.worlds else "")
            + (" --quick" if a.quick else "")
            + (f" --seeds {a.seeds}" if a.seeds else "")
            + (f" --people {a.people}" if a.people else "")
            + (f" --planners {a.planners}" if a.planners else "")
            + ("" if a.expansion_budget is None else f" --expansion-budget {a.expansion_budget}")
            + (" --resume" if a.resume else "")
            + (" --redo" if a.redo else ""),
            "expansion_budget": budget or None,
            "wall_s": time.perf_counter() - t0,
        }
        md = markdown(summarise(rows), meta)
        if a.json is not None:
            a.json.write_text(json.dumps({"meta": meta, "summary": summarise(rows), "rows": rows}))
        if a.md is not None:
            a.md.write_text(md)
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
