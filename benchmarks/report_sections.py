"""Section writers of ``docs/benchmarks.md`` (``benchmarks/run_all.py``).

Each writer takes the figures of one benchmark (the JSON it writes, or what
``run_all`` computed) and returns the Markdown lines of its section. A benchmark
that did not run is given ``{"skipped": reason}`` and writes one line saying so.
"""

from __future__ import annotations

import time
from typing import Any

from snamo.sim.report import FAILURE_CLASSES

#: Planners of the NAMO vs S-NAMO study: the two of the paper, and S-NAMO with two-move plans.
STUDY_PLANNERS = ["namo", "snamo", "snamo:max_moves=2"]


def md_table(header: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def skipped(data: dict[str, Any] | None) -> str | None:
    """The one-line note of a benchmark that did not run, or None when it ran."""
    if data is None:
        return "Not measured."
    if "skipped" in data:
        return f"_Skipped in quick mode: {data['skipped']}._"
    if "error" in data:
        return f"_Not measured: {data['error']}_"
    return None


#: How a section is re-run on its own (``run_all.py --only``; the stage names it takes).
ONLY_NOTE = (
    "One section is re-run into this report with `python benchmarks/run_all.py --only "
    "STAGE`: `study`, `startup`, `budget`, `scaling`, `many_moves`, and the several-robot "
    'sections `fleets` ("Several robots"), `authors` ("The authors\' multi-robot '
    'files"), `generated` ("Deadlocks on generated multi-robot worlds") or `multi` '
    "(all three); a section re-run so says when and at which commit."
)


def header(info: dict[str, Any], quick: bool, wall_s: float) -> list[str]:
    mode = "quick mode (CI)" if quick else "full mode"
    return [
        "# Benchmarks",
        "",
        f"Made by `python benchmarks/run_all.py{' --quick' if quick else ''}` ({mode}) "
        f"on {time.strftime('%Y-%m-%d')}, in {wall_s:.0f} s. "
        "Medians; times after numba compilation (the on-disk cache is warm). " + ONLY_NOTE,
        "",
        md_table(["machine", ""], [[k, str(v)] for k, v in info.items()]),
        "",
    ]


def search_section(search: dict[str, Any]) -> list[str]:
    return [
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
    ]


def kernels_section(kc: dict[str, Any] | None) -> list[str]:
    """Search kernels before and after issue 13, and pyastar2d (bench_search's "kernels")."""
    lines = ["## Search kernels: before and after, and pyastar2d", ""]
    if not kc:
        return [*lines, "Not measured (`bench_search.py` wrote no kernel comparison).", ""]
    from bench_search import kernel_rows

    have = bool(kc["pyastar2d"]["available"])
    head, rows = kernel_rows(kc)
    r = kc["rate_cells_per_s"]
    lines += [
        "CPU time per query (medians, the kernels in turns on the same queries and grid as "
        "above; `benchmarks/bench_search.py`, frozen kernels of before issue 13 in "
        "`benchmarks/_kernels_before.py`, results checked identical). The flood is A* to a "
        f"cell outside the start's component: it expands exactly that component "
        f"({kc['flood_cells']} cells) in both libraries, so the rates are exact counts; "
        f"corner to corner snamo expands {kc['long_expansions']} cells "
        f"({r['before_long'] / 1e6:.2f} M cells / s before, {r['after_long'] / 1e6:.2f} M "
        "after).",
        "",
        md_table(head, rows),
        "",
        (
            "pyastar2d solves an easier problem (4-connected; snamo is 8-connected without "
            "corner cutting) and reports no expansion count; its C call is timed on a "
            "prepared float32 grid. The last column of the rate row is the rate ratio "
            "snamo / pyastar2d (target >= 0.5)."
            if have
            else f"pyastar2d: not measured ({kc['pyastar2d'].get('note', 'not installed')})."
        ),
        "",
    ]
    return lines


def planner_section(
    two: list[dict[str, Any]],
    gen: list[dict[str, Any]],
    fits: dict[str, dict[str, float]],
    pics: list[str],
) -> list[str]:
    return [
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
    ]


def sim_section(sim: dict[str, Any]) -> list[str]:
    return [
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
    ]


def batch_section(
    n_files: int,
    configs: list[tuple[int, int, str]],
    planners: list[str],
    b1: dict[str, Any],
    b2: dict[str, Any],
) -> list[str]:
    return [
        "## Batch on the process pool",
        "",
        f"{n_files} generated worlds ({', '.join(f'{n} obstacles' for _, n, _ in configs)}), "
        f"{' and '.join(planners)}, one seed, `snamo.batch.run_batch`.",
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
    ]


def two_moves_line(findings: dict[str, Any]) -> list[str]:
    """The sentence on two-move plans, when the study ran them (full mode)."""
    two, one = findings.get("snamo:max_moves=2"), findings.get("snamo")
    if not two or not one:
        return []
    same = findings.get("two_moves_same_worlds")
    if same and same["worlds"] < findings["worlds"]:
        # a stopped run: the two-move planner finished fewer worlds than one-move S-NAMO
        return [
            f"With two-move plans (`snamo:max_moves=2`), on the {same['worlds']} worlds it "
            f"finished, S-NAMO reaches {same['two_reached']} of their {same['goals']} goals "
            f"({same['two_reached'] - same['snamo_reached']:+d} on one-move S-NAMO there).",
            "",
        ]
    return [
        f"With two-move plans (`snamo:max_moves=2`, same worlds) S-NAMO reaches "
        f"{100 * two['success_rate']:.2f} % of the goals ({two['reached']}, "
        f"{two['reached'] - one['reached']:+d} on one-move S-NAMO).",
        "",
    ]


def study_worlds(findings: dict[str, Any]) -> str:
    """The study's worlds: all of them, or (a stopped re-run) how many were finished."""
    by = findings.get("worlds_by_planner") or {}
    done = max(by.values(), default=findings["worlds"])
    if done >= findings["worlds"]:
        return f"{findings['worlds']} generated worlds"
    return (
        f"{done} of {findings['worlds']} generated worlds (in the order world 0 of each size, "
        "then world 1, ...; per planner as the note says)"
    )


def study_note(findings: dict[str, Any]) -> list[str]:
    """When, how and on what the study section was re-run on its own (``--only study``,
    from the data ``run_study`` records), or nothing."""
    rerun = findings.get("rerun")
    if not rerun or "wall_s" not in findings:
        return []
    budget = findings.get("expansion_budget")
    how = (
        f"plan calls bounded by search work (`SNAMO_EXPANSION_BUDGET={budget}` expansions), "
        "not seconds, so that what they find does not depend on the load"
        if budget
        else "plan calls bounded by the files' time budgets (what they find depends on the load)"
    )
    by = findings.get("worlds_by_planner") or {}
    workers = int(findings.get("workers", 2))
    done = ", ".join(f"`{p}` {n}" for p, n in by.items())
    short = [p for p, n in by.items() if n < findings["worlds"]]
    tail = (
        f" ({', '.join(f'`{p}`' for p in short)} stopped there: the rest did not fit in the time)"
        if short
        else ""
    )
    return [
        f"*Re-run on its own on {rerun['date']} at commit {rerun['commit']} "
        f"(`{findings.get('command', 'python benchmarks/run_all.py --only study')}`), "
        f"{workers} worker process{'es' if workers != 1 else ''}, the planners one after "
        f"the other; {how}. About {findings['wall_s']:.0f} s of wall time (the jobs' time "
        f"{'shared by the workers' if workers != 1 else 'on the worker'}) "
        f"at a 1-minute load average of {findings.get('load', '?')} (at the chunks' starts) "
        f"on a machine shared with other jobs: wall times are 3 to 5 times a quiet "
        f"machine's. Worlds finished per planner: "
        f"{done}{tail}.*",
        "",
    ]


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
            [
                [p, *(str(findings[p]["failure_classes"].get(c, 0)) for c in classes)]
                for p in planners
            ],
        ),
        "",
    ]


def study_section(findings: dict[str, Any]) -> list[str]:
    return [
        "## NAMO vs S-NAMO on generated worlds",
        "",
        *study_note(findings),
        f"{study_worlds(findings)}, one seed, every goal "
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
        *(
            [
                f"On the {findings['both_reached']} goals both planners reached, S-NAMO's "
                f"path cost (transit + push cost x push length) exceeds NAMO's by "
                f"{findings['extra_cost_mean']:.2f} m on average (median "
                f"{findings['extra_cost_median']:.2f} m; higher on "
                f"{findings['extra_cost_positive']} goals).",
                "",
            ]
            if findings.get("both_reached")
            else []
        ),
    ]


def startup_section(st: dict[str, Any]) -> list[str]:
    """Whole-process start-up times (bench_startup.py, issue 10)."""
    lines = ["## Start-up", ""]
    note = skipped(st)
    if note:
        return [*lines, note, ""]
    rerun = st.get("rerun")
    if rerun:
        lines += [
            f"*This section was re-run on its own on {rerun['date']}, commit "
            f"{rerun['commit']} (`python benchmarks/run_all.py --only startup`): the "
            "other sections are from the full run of the header.*",
            "",
        ]
    lines += [
        f"Whole processes (`python -m snamo ...`), {st['n']} runs of each command in turns "
        "after one untimed run (`benchmarks/bench_startup.py`); `snamo run` is the default "
        "world without trace. CPU is user + system time of the process, less sensitive "
        "than wall time to other work on the machine "
        f"(1-minute load average at the end: {st['load_average_1min']:.2f})."
        + (
            " Python's bytecode cache is on, as on an installation (the untimed run writes "
            "it; `bench_startup.py --no-pyc`: the environment's `PYTHONDONTWRITEBYTECODE`)."
            if st.get("pyc")
            else ""
        ),
        "",
        md_table(
            ["command", "runs", "wall median s", "wall min s", "CPU median s", "target s"],
            [
                [
                    f"`{r['command']}`",
                    str(r["runs"]),
                    f"{r['wall_median_s']:.3f}",
                    f"{r['wall_min_s']:.3f}",
                    f"{r['cpu_median_s']:.3f}",
                    f"{r['target_s']:g} ({'met' if r['meets_target'] else 'MISSED'})",
                ]
                for r in st["rows"]
            ],
        ),
        "",
    ]
    if st.get("before_rows"):
        label = st.get("before_label") or st.get("before")
        after = {r["command"]: r for r in st["rows"]}
        lines += [
            f"Before and after, measured in turns in the same conditions (each command run "
            f"on the code before, {label}, then on this code, {st['n']} times; "
            "`bench_startup.py --before DIR`):",
            "",
            md_table(
                ["command", "wall median s, before", "after", "CPU median s, before", "after"],
                [
                    [
                        f"`{b['command']}`",
                        f"{b['wall_median_s']:.3f}",
                        f"{after[b['command']]['wall_median_s']:.3f}",
                        f"{b['cpu_median_s']:.3f}",
                        f"{after[b['command']]['cpu_median_s']:.3f}",
                    ]
                    for b in st["before_rows"]
                ],
            ),
            "",
        ]
    return lines + cold_start_lines(st.get("cold"))


def cold_start_lines(cold: dict[str, Any] | None) -> list[str]:
    """The first run of an installation: ``snamo run`` on an empty kernel cache."""
    if not cold:
        return ["The first run on an empty kernel cache: not measured in this run.", ""]
    loads = [x for r in cold["rows"] for x in r["load_average_1min"] if x is not None]
    rows = []
    for r in cold["rows"]:
        rows.append(
            [
                "helper process (`=1`)" if r["helper"] else "one process (`=0`)",
                str(r["runs"]),
                f"{r['wall_median_s']:.1f}",
                f"{r['wall_min_s']:.1f}",
                f"{r['cpu_median_s']:.1f}",
                f"{r['compile_cpu_s']:.1f}",
                ", ".join(f"{x}/{r['goals']}" for x in r["reached"]),
                f"{r['slowest_plan_s']:.3f}",
            ]
        )
    return [
        "### The first run: an empty kernel cache",
        "",
        f"`NUMBA_CACHE_DIR=$(mktemp -d) snamo run --no-trace`, {cold['n']} runs of each kind "
        "in turns, each on a new empty cache, so that every kernel compiles as on a fresh "
        "install (`benchmarks/bench_startup.py --cold`). The warm-up compiles every kernel "
        "for its one signature before the first plan, in one process "
        "(`SNAMO_WARMUP_HELPER=0`) or with a helper process compiling about half of them "
        "meanwhile (`SNAMO_WARMUP_HELPER=1`); by default, the helper only when a core is "
        "idle (1-minute load average at most the cores less one): on a busy machine it "
        "adds its start-up and numba's own first compilations to the shared CPU. CPU is the "
        "process and its helper; compile CPU is that less the CPU of the same run on a warm "
        f"cache ({cold['warm_cpu_median_s']:.2f} s). Slowest first plan: the longest first "
        "plan call of a goal (it used to include compiling). The machine has "
        f"{cold['cores']} cores; the 1-minute load average during these runs was "
        f"{min(loads, default=0):.1f} to {max(loads, default=0):.1f} (other jobs share the "
        "cores: they inflate the wall times, far less the CPU times).",
        "",
        md_table(
            [
                "warm-up",
                "runs",
                "wall median s",
                "wall min s",
                "CPU median s",
                "compile CPU s",
                "goals reached",
                "slowest first plan s",
            ],
            rows,
        ),
        "",
    ]


def social_section(so: dict[str, Any]) -> list[str]:
    """The social occupation cost layer (bench_social.py, issue 11)."""
    lines = ["## Social cost layer", ""]
    note = skipped(so)
    if note:
        return [*lines, note, ""]
    rows = []
    for key, label in (("layer_400", "400 x 400"), ("layer_1000", "1000 x 1000")):
        t = so.get(key)
        rows.append(
            [label, "-", "-", "not measured in quick mode"]
            if t is None
            else [
                label,
                f"{t['cpu_s'] * 1e3:.1f}",
                f"{t['wall_s'] * 1e3:.1f}",
                f"{t['noop_update_s'] * 1e6:.0f}",
            ]
        )
    pl = so["placements"]
    stages = ", ".join(f"{k} {v * 1e3:.1f}" for k, v in so["stages_400_cpu_s"].items())
    lines += [
        "The whole layer (clearance, thinning, spur pruning, spreading) on an office map of "
        "rooms joined by doorways at 0.05 m (`benchmarks/bench_social.py`; CPU time, "
        "medians after a warm-up; target 50 ms at 400 x 400).",
        "",
        md_table(["grid", "layer CPU ms", "layer wall ms", "no-op update µs"], rows),
        "",
        f"Stages at 400 x 400 (CPU ms): {stages}.",
        "",
        f"Placement cost of {pl['n']} translated 0.5 m boxes: "
        f"{pl['generic_per_s'] / 1e6:.2f} M placements / s through shapely polygons "
        f"({pl['generic_s'] * 1e3:.2f} ms), {pl['translated_per_s'] / 1e6:.2f} M / s through "
        f"the translated fast path ({pl['translated_s'] * 1e3:.2f} ms); `wall_clearance` of "
        f"the same boxes {pl['wall_clearance_s'] * 1e3:.2f} ms.",
        "",
    ]
    return lines


def social_study_section(ss: dict[str, Any]) -> list[str]:
    """Social placement on generated worlds, taboo zones removed or kept (issue 11)."""
    lines = ["## Social placement on generated worlds", ""]
    note = skipped(ss)
    if note:
        return [*lines, note, ""]
    lines += [
        f"{ss['worlds']} generated worlds (`benchmarks/bench_social_study.py --worlds "
        f"{ss['worlds_per_size']}`), each run with its taboo zones removed (only the social "
        "cost can keep obstacles out of doorways) and kept. Placement cost: mean over the "
        "moved obstacles' final footprints, on one layer of the true static map; "
        "in marked zones: moved obstacles ending in a zone the original file marked.",
        "",
        md_table(
            ["run", "reached", "moved", "mean placement cost", "in marked zones",
             "mean path m", "planning s"],
            [
                [
                    s["run"],
                    f"{s['reached']}/{s['goals']}",
                    str(s["moved"]),
                    f"{s['mean_placement_cost']:.3f}",
                    str(s["in_marked_zones"]),
                    f"{s['mean_path_m']:.2f}",
                    f"{s['planning_s']:.1f}",
                ]
                for s in ss["summary"]
            ],
        ),
        "",
    ]  # fmt: skip
    return lines


def budget_section(bu: dict[str, Any]) -> list[str]:
    """Time budget and memory per cell (bench_budget.py --quick, issue 14)."""
    lines = ["## Time budget and memory", ""]
    note = skipped(bu)
    if note:
        return [*lines, note, ""]
    rerun = bu.get("rerun")
    if rerun:
        load = bu.get("load_average")
        lines += [
            f"*This section was re-run on its own on {rerun['date']}, commit "
            f"{rerun['commit']} (`python benchmarks/run_all.py --only budget`"
            + (f"; 1-minute load average {load:.1f} on this machine's cores" if load else "")
            + "): the other sections are from the full run of the header.*",
            "",
        ]
    rows = [
        [
            r["world"],
            f"{r['cells'] / 1e6:.2f} M",
            f"{r['budget_s']:g}",
            str(r["calls"]),
            f"{r['longest_s']:.3f}",
            f"{r['margin_s'] * 1e3:+.0f}",
            f"{'met' if r['meets_target'] else 'MISSED'} (<= {r['target_margin_s'] * 1e3:.0f})",
            f"{r['longest_cpu_s']:.3f}" if "longest_cpu_s" in r else "-",
            f"{r['over']} / {r['over_flagged']}",
        ]
        for r in bu["budget"]
    ]
    lines += [
        "`benchmarks/bench_budget.py --quick`: these are bench_budget's quick case list "
        "(its full mode adds a 25 M-cell 60 x 60 m world, gives the 0.002 m grid 10 s "
        "instead of 1 s and runs every world whole). Every case runs in a fresh process; "
        "plan calls are `make_planner(\"snamo\", s, time_budget_s=b).make_plan(...)` "
        "from the start to each goal, every obstacle known (the hardest case), each budget "
        "with a fresh planner, so that its first call builds the grid inside the call (and "
        "its clock). Target: the longest call within budget + max(50 ms, 5 %). Over / "
        "flagged: calls longer than the budget, and how many of them say `timed_out`. "
        "Longest CPU: the process CPU time of the longest call (what the call itself "
        "spent: on a machine shared with other work, the wall time also counts the time "
        "the process waited for a core).",
        "",
        md_table(
            ["world", "cells", "budget s", "calls", "longest s", "margin ms", "target ms",
             "longest CPU s", "over / flagged"],
            rows,
        ),
        "",
    ]  # fmt: skip
    runs = [(c["world"], c["run"]) for c in bu["cases"] if c.get("run")]
    if runs:
        lines += [
            "Whole runs (`run_scenario(s, \"snamo\", time_budget_s=b)`):",
            "",
            md_table(
                ["world", "budget s", "plans", "longest plan s", "over / flagged",
                 "reached", "wall s"],
                [
                    [
                        w,
                        f"{r['budget_s']:g}",
                        str(r["plans"]),
                        f"{r['longest_s']:.3f}",
                        f"{r['over']} / {r['over_flagged']}",
                        f"{r['reached']} / {r['goals']}",
                        f"{r['wall_s']:.1f}",
                    ]
                    for w, r in runs
                ],
            ),
            "",
        ]  # fmt: skip

    def mb(v: float | None) -> str:
        return "-" if v is None else f"{v / 1e6:.0f}"

    procs = bu.get("processes") or []
    if procs:
        lines += [
            "Whole processes (issue 19): `snamo run FILE -o TMP -q` in a child process, its "
            "wall and CPU time (user + system), peak resident memory (`ru_maxrss`), and "
            "`report.json`'s `timings_s`, which name every part of the run and add up to its "
            "`wall_time_s` (the process up to the report; docs/report.md). Targets: under "
            "15 s and 1 GB. Three runs; the one with the least wall time is shown (all "
            "walls in brackets), and the largest peak. Before issue 19 the same command "
            "peaked at 13.6 GB and ran 113 s (78 s building the sensors).",
            "",
            md_table(
                ["file", "wall s", "CPU s", "peak MB", "report wall s", "timings_s (s)",
                 "reached"],
                [
                    [
                        f"`{r['file']}`",
                        f"{r['wall_s']:.1f}"
                        + (" (" + ", ".join(f"{w:.1f}" for w in r["walls_s"]) + ")"
                           if r.get("walls_s") else ""),
                        f"{r.get('cpu_s', float('nan')):.1f}",
                        f"{r['peak_bytes'] / 1e6:.0f}",
                        f"{r['report_wall_s']:.1f}",
                        ", ".join(f"{k} {v:.2f}" for k, v in r["timings_s"].items() if v >= 0.005),
                        f"{r['reached']} / {r['goals']}",
                    ]
                    for r in procs
                ],
            ),
            "",
        ]  # fmt: skip

    lines += [
        "Memory: peak resident memory of the case's process minus its idle resident memory "
        "(after imports and the kernels' warm-up), per grid cell, and what the grid holds.",
        "",
        md_table(
            ["world", "cells", "bytes / cell", "peak - idle MB", "occupancy MB", "masks MB",
             "search MB"],
            [
                [
                    c["world"],
                    f"{c['cells'] / 1e6:.2f} M",
                    f"{c['memory']['bytes_per_cell']:.1f}",
                    mb(c["memory"]["peak_bytes"] - c["memory"]["idle_bytes"]),
                    mb(c["grid_bytes"]["occupancy"]),
                    mb(c["grid_bytes"]["masks"]),
                    mb(c["grid_bytes"]["search"]),
                ]
                for c in bu["cases"]
            ],
        ),
        "",
    ]  # fmt: skip
    return lines


#: The columns of the several-robots table, and one row's cells (console and report).
FLEET_COLUMNS = (
    "robots", "ticks", "robot steps", "wall s", "ticks / s", "robot steps / s",
    "planning s", "planning share", "plans", "ms / plan", "goals reached",
    "conflicts", "deadlocks resolved / found",
)  # fmt: skip


def fleet_cells(r: dict[str, Any]) -> list[str]:
    """One row of :data:`FLEET_COLUMNS` from a bench_multi fleet row."""
    return [
        str(r["robots"]),
        f"{r['ticks']:.0f}",
        f"{r['robot_steps']:.0f}",
        f"{r['wall_s']:.2f}",
        f"{r['ticks_per_s']:.0f}",
        f"{r['robot_steps_per_s']:.0f}",
        f"{r['planning_s']:.2f}",
        f"{100 * r['planning_share']:.0f} %",
        f"{r['plans']:.0f}",
        f"{r['planning_ms_per_plan']:.1f}",
        f"{r['reached']}/{r['goals']}",
        f"{r['conflicts']:.0f}",
        f"{r['deadlocks_resolved']}/{r['deadlocks_found']}",
    ]


def multi_section(mu: dict[str, Any]) -> list[str]:
    """Several robots in lock-step (bench_multi.py, issue 12): speed and planning time."""
    lines = ["## Several robots", ""]
    note = skipped(mu)
    if note:
        return [*lines, note, ""]
    lines += multi_rerun_note(mu, "fleets")
    fl = mu["fleets"]
    w = fl["world"]
    size = "x".join(f"{v:g}" for v in w["size"])
    rows = [fleet_cells(r) for r in fl["rows"]]
    lines += [
        f"One generated {size} m world (`generate_world({w['rooms']}, {w['obstacles']}, "
        f"({w['size'][0]:g}, {w['size'][1]:g}), seed, robots=K)`: the same walls and "
        "obstacles for every K, robots added), seeds "
        f"{', '.join(str(s) for s in fl['seeds'])}, {fl['goals_per_robot']} goal(s) per "
        f"robot, at most {fl['max_steps_per_goal']} steps per goal, every robot in one "
        "`MultiSimulation` (`benchmarks/bench_multi.py`). A tick is one step of every "
        "active robot; medians over seeds (reached and deadlocks: sums).",
        "",
        md_table(list(FLEET_COLUMNS), rows),
        "",
        "Growth with the number of robots K (least-squares log-log slope over the rows): "
        f"planning time ∝ K^{fl['planning_slope']:.2f}, wall time ∝ K^{fl['wall_slope']:.2f}.",
        "",
    ]  # fmt: skip
    return lines


def multi_authors_section(mu: dict[str, Any]) -> list[str]:
    """The authors' multi-robot scenario files, each run to the end (bench_multi.py)."""
    lines = ["## The authors' multi-robot files", ""]
    note = skipped(mu)
    if note:
        return [*lines, note, ""]
    lines += multi_rerun_note(mu, "authors")
    au = mu["authors"]
    if not au["rows"]:
        return [*lines, f"No files in `{au['folder']}`.", ""]
    rows = []
    for r in au["rows"]:
        if "error" in r:
            rows.append([f"`{r['file']}`", str(r.get("robots", "-")), "-", "-", "-", "-",
                         "-", "-", r["error"]])  # fmt: skip
            continue
        kinds = ", ".join(f"{k} {n}" for k, n in sorted(r["conflicts"].items())) or "none"
        rows.append(
            [
                f"`{r['file']}`",
                str(r["robots"]),
                f"{r['reached']}/{r['goals']}",
                str(r["ticks"]),
                str(r["robot_steps"]),
                kinds,
                f"{r['deadlocks_resolved']}/{r['deadlocks_found']}",
                f"{r['planning_s']:.2f}" if "planning_s" in r else "-",
                f"{r['evasions']} evasion(s)"
                + (f"; planner {', '.join(r['planners'])}" if r.get("planners") else ""),
            ]
        )
    ok = [r for r in au["rows"] if "error" not in r]
    lines += [
        f"The namosim scenario files with several robots (`{au['folder']}`, from "
        "Chroma-CITI/namosim, MIT licence), each loaded as imported (`load_scenario`) and "
        f"run to the end, seed 0, at most {au['max_steps_per_goal']} steps per goal: "
        f"{len(ok)} of {len(au['rows'])} run, "
        f"{sum(r['reached'] for r in ok)} of {sum(r['goals'] for r in ok)} goals reached.",
        "",
        md_table(
            ["file", "robots", "goals reached", "ticks", "robot steps", "conflicts",
             "deadlocks resolved / found", "planning s", "notes"],
            rows,
        ),
        "",
    ]  # fmt: skip
    return lines


def multi_rerun_note(mu: dict[str, Any], part: str) -> list[str]:
    """The note of a several-robot section re-run on its own (``run_all.py --only``)."""
    rr = (mu.get("rerun") or {}).get(part)
    if not rr:
        return []
    load = rr.get("load_average")
    where = f"1-minute load average {load:.1f} on {rr.get('cores')} cores" if load else ""
    return [
        f"*This section was re-run on its own on {rr['date']}, commit {rr['commit']} "
        f"(`{rr['command']}`{'; ' + where if where else ''}; wall times are inflated by "
        "that load, the goals and deadlocks do not depend on it): the other sections are "
        "from the full run of the header.*",
        "",
    ]


def multi_generated_section(mu: dict[str, Any]) -> list[str]:
    """Generated multi-robot worlds, 2, 4 and 8 robots (bench_multi.py, issue 20)."""
    lines = ["## Deadlocks on generated multi-robot worlds", ""]
    note = skipped(mu)
    if note or "generated" not in mu:
        return [*lines, note or "Not run.", ""]
    lines += multi_rerun_note(mu, "generated")
    ge = mu["generated"]
    w = ge["world"]
    rows = [
        [
            str(r["robots"]),
            str(r["worlds"]),
            f"{r['reached']}/{r['goals']}",
            f"{r['deadlocks_resolved']}/{r['deadlocks_found']}",
            str(r["deadlock_failures"]),
            str(r["limit_failures"]),
            f"{r['makespan_s']:.1f}",
            f"{r['sum_of_times_s']:.1f}",
            f"{r['planning_s_per_robot']:.2f}",
            f"{r['ticks']:.0f}",
            ", ".join(f"{k} {n}" for k, n in r.get("failure_classes", {}).items()) or "-",
        ]
        for r in ge["rows"]
    ]
    lines += [
        f"Generated worlds (`generate_world({w['rooms']}, {w['obstacles']}, "
        f"({w['size'][0]:g}, {w['size'][1]:g}), seed, robots=K, goals=1)`, seeds "
        f"{ge['seeds'][0]}-{ge['seeds'][1]} for every K), each robot one goal, at most "
        f"{ge['max_steps_per_goal']} steps per goal, run to the end "
        "(`benchmarks/bench_multi.py --only generated`). Goals and deadlocks are totals; "
        "makespan, sum of times (simulated s), planning time per robot (wall s) and ticks "
        "are medians over the worlds. \"ended deadlock\": goals ended with failure class "
        "`deadlock`; \"ended on a limit\": goals ended on their step or plan limit; "
        "\"unreached by class\": the failure classes of the unreached goals "
        "(docs/report.md), decided on the true world when the goal ended. "
        f"The worlds ran on {ge.get('workers', 1)} worker process(es); their wall times sum "
        f"to {sum(r.get('total_wall_s', 0.0) for r in ge['rows']) / 60:.0f} min, the "
        f"slowest took {max(r.get('max_wall_s', 0.0) for r in ge['rows']):.0f} s.",
        "",
        md_table(
            ["robots", "worlds", "goals reached", "deadlocks resolved / found",
             "ended deadlock", "ended on a limit", "makespan s", "sum of times s",
             "planning s / robot", "ticks", "unreached by class"],
            rows,
        ),
        "",
    ]  # fmt: skip
    return lines


def scaling_section(sc: dict[str, Any]) -> list[str]:
    """Big unknown buildings, before and after incremental re-planning (bench_scaling.py,
    issue 13)."""
    lines = ["## Big unknown buildings: incremental re-planning", ""]
    note = skipped(sc)
    if note:
        return [*lines, note, ""]
    rerun = sc.get("rerun")
    if rerun:
        lines += [
            f"*This section was re-run on its own on {rerun['date']}, commit "
            f"{rerun['commit']} (`python benchmarks/run_all.py --only scaling`): the "
            "other sections are from the full run of the header.*",
            "",
        ]

    def reasons(r: dict[str, Any]) -> str:
        return ", ".join(f"{k} {n}" for k, n in r["replan_reasons"].items()) or "-"

    rows = [
        [
            r["world"],
            r["planner"],
            r["mode"],
            f"{r['planning_cpu_s']:.2f}",
            f"{r['planning_time_s']:.2f}",
            str(r["replans"]),
            reasons(r),
            f"{1e3 * r['cpu_per_plan_s']:.0f}",
            f"{r['reached']}/{r['goals']}",
            f"{r['checks_kept']} / {r['checks_kept'] + r['checks_replan']}",
            "yes" if r["same"] else "no",
        ]
        for r in sc["rows"]
    ]
    lines += [
        "`benchmarks/bench_scaling.py`: generated worlds (the rows' rooms, obstacles, size "
        "and seed, e.g. `snamo generate --rooms 16 --obstacles 200 --size 50x40 --seed 0 -o w/`), "
        "the robot knowing only the walls, whole runs "
        "(every goal). *before*: `incremental=False` (every planning call from scratch); "
        "*after*: the default (goal cost fields repaired across calls or derived from the "
        "nearest kept one, list E's keys tightened from kept fields, push step checks "
        "kept while nothing near them changed), same world, same process. Both modes key "
        "list E by the cost-field bounds (docs/design.md), so *before* is faster than "
        "before that change: the issue's figures were 40 s (NAMO) and 47 s (S-NAMO) for "
        "200 obstacles, 3.5 s for 70. Planning CPU s: "
        "process CPU time summed over the `make_plan` calls (the machine is shared); wall "
        "s: the report's `planning_time_s`. ms / plan: CPU per planning call. Kept: "
        "knowledge changes during execution after which the plan was still valid (not "
        "re-planned: the observation did not touch what is left of it), of all re-checks. "
        "Same: both runs planned the same costs, call by call (within 1 mm). "
        + (
            f"Each case ran {sc['repeat']} times (deterministic runs); the least planning "
            "CPU is kept, as one run on this shared machine varies by about 10 %."
            if sc.get("repeat", 1) > 1
            else "Each case ran once."
        ),
        "",
        md_table(
            ["world", "planner", "mode", "planning CPU s", "wall s", "re-plans",
             "re-plans by reason", "ms / plan", "reached", "kept", "same"],
            rows,
        ),
        "",
    ]  # fmt: skip
    return lines


#: The planners of the many-move study, in table order (bench_many_moves.py's PLANNERS).
MANY_PLANNERS = ["namo", "snamo", "stilman", "snamo:max_moves=0"]


def many_moves_section(mm: dict[str, Any]) -> list[str]:
    """Plans of many moves: the study's worlds and namosim's files (bench_many_moves.py,
    issue 21)."""
    lines = ["## Plans of many moves: Stilman 2005 and many-move S-NAMO", ""]
    note = skipped(mm)
    if note:
        return [*lines, note, ""]
    rerun = mm.get("rerun")
    if rerun:
        quick = " --quick" if rerun.get("quick") else ""
        lines += [
            f"*This section was run on its own on {rerun['date']}, commit {rerun['commit']} "
            f"(`python benchmarks/run_all.py --only many_moves{quick}`"
            + (f", {rerun['worlds']} worlds per size" if rerun.get("worlds") else "")
            + "): the other sections are from the full run of the header."
            + (f" {rerun['note']}" if rerun.get("note") else "")
            + "*",
            "",
        ]
    st = mm["study"]
    classes = sorted({c for p in MANY_PLANNERS for c in st[p]["failure_classes"]})
    rows = []
    for p in MANY_PLANNERS:
        d = st[p]
        lost = next((v for k, v in d.items() if k.startswith("lost_vs_")), None)
        rows.append(
            [f"`{p}`", str(d["goals"]), str(d["reached"]),
             *[str(d["failure_classes"].get(c, 0)) for c in classes],
             str(d["pushes"]), f"{d['planning_s']:.1f}", "-" if lost is None else str(lost)]
        )  # fmt: skip
    planned = int(st.get("worlds_planned", st["worlds"]))
    if st["worlds"] < planned:
        why = st.get("partial") or (  # a run made otherwise says why it is partial
            "the run was cut short by `--max-wall`; the worlds go in rounds of one per "
            "size, so they are the first of each size): the same command with the same "
            "`--dir` resumes it, the batch skipping the jobs done."
        )
        lines += [
            f"Only {st['worlds']} of the {planned} worlds were run by every planner ({why}"
            + (
                " Worlds per size: "
                + ", ".join(f"{k} {v}" for k, v in st["worlds_by_size"].items())
                + "."
                if st.get("worlds_by_size")
                else ""
            ),
            "",
        ]
    lines += [
        f"`benchmarks/bench_many_moves.py`: {st['worlds']} generated worlds of the NAMO vs "
        "S-NAMO study's sizes (the robot knowing the walls, one seed, every goal, "
        + (
            st.get("run")
            or f"{st.get('workers', 2)} worker processes, {st['wall_s']:.0f} s of this run"
        )
        + "), "
        "four planners: the paper's one-move planners "
        "`namo` and `snamo`, `stilman` (Stilman & Kuffner 2005: NAMO's rules, as namosim's "
        "agent) and many-move S-NAMO `snamo:max_moves=0` (as many moves as needed, S-NAMO's "
        "rules on every move: the one-move search, then select-connect). Failure classes "
        "as docs/report.md; *lost*: goals the one-move planner with the same rules reached "
        "(`namo` for `stilman`, `snamo` for many-move S-NAMO) that this one did not.",
        "",
        md_table(["planner", "goals", "reached", *classes, "pushes", "planning s", "lost"], rows),
        "",
    ]
    one_move = {"stilman": "namo", "snamo:max_moves=0": "snamo"}
    by_rule = no_plan_by_rule(mm)
    for p, one in one_move.items():
        # A planner of unbounded moves has no needs_more_moves of its own: its goals that
        # no search of it solves are no_plan (docs/report.md); the target counts both.
        # So do its budget goals that nothing decided: no plan found, none proven
        # impossible (a bigger search can turn a no_plan into one of these).
        nmm = st[p]["failure_classes"].get("needs_more_moves", 0)
        nop = st[p]["failure_classes"].get("no_plan", 0)
        und = int(st[p].get("budget_undecided") or 0)
        bnp = int(st[p].get("budget_no_plan") or 0)
        a = nmm + nop + und + bnp
        b = st[one]["failure_classes"].get("needs_more_moves", 0)
        lines += [
            f"`{p}`: {nmm} `needs_more_moves` + {nop} `no_plan` (no plan of its moves, "
            f"its search ending within budget) + {und} undecided + {bnp} without a plan "
            f"(of its {st[p]['failure_classes'].get('budget', 0)} `budget` goals, those "
            "whose checks in the true world found no plan: undecided, a check running out "
            "of budget too, none proven impossible; without a plan, the search from where "
            "the robot gave up ending without one, as a `no_plan` goal) "
            f"= {a} against {b} `needs_more_moves` for `{one}` "
            f"(the issue's target: at most a fifth, {b / 5:.1f}: "
            f"{'met' if a <= b / 5 else 'not met'}).",
            "",
        ]
        lines += target_without_no_plan_by_rule(st, p, one, a, b, by_rule)
    if by_rule:
        lines += [
            "Goals with no plan under the file's rules (`docs/many_moves_no_plan.json`, each "
            "looked at by hand in the true world from where the goal starts; a push-only box "
            "moves only along a push, neither pulled nor turned, and tables and cabinets are "
            "fixed, so no number of moves reaches them):",
            "",
            *(f"- `{g}`: {why}." for g, why in sorted(by_rule["goals"].items())),
            "",
        ]
    for p in ("stilman", "snamo:max_moves=0"):
        goals = st[p].get("lost_goals") or []
        if goals:
            lines += [f"Goals `{p}` lost: " + ", ".join(f"`{g}`" for g in goals) + ".", ""]
    cases = mm.get("cases") or []  # the run's goals looked at one by one (kept in the JSON)
    if cases:
        lines += [
            "The goals not reached by a many-move planner, looked at one by one:",
            "",
            *(f"- {c}" for c in cases),
            "",
        ]
    ns = mm["namosim"]
    rows = [
        [r["file"], f"{r['reached']}/{r['goals']}", str(r["pushes"]), f"{r['rotation_deg']:.0f}",
         str(r["plans"]), f"{r['first_plan_s']:.2f}", f"{r['planning_s']:.2f}"]
        for r in ns["rows"]
    ]  # fmt: skip
    lines += [
        "`stilman` on namosim's single-robot files (`robot_starts_in_collision.svg` is "
        "refused by the importer, see the README): goals reached, transfers, degrees turned "
        "holding an obstacle, plans, the longest first plan and the whole planning time (s).",
        "",
        md_table(
            ["file", "reached", "pushes", "turned deg", "plans", "first plan s", "planning s"],
            rows,
        ),
        "",
    ]
    lines += namosim_peer_lines(ns)
    return lines


def no_plan_by_rule(mm: dict[str, Any]) -> dict[str, Any]:
    """The goals of the study with no plan under the file's rules, with why
    (``docs/many_moves_no_plan.json``, looked at by hand; ``mm["no_plan_by_rule"]``
    overrides it): ``{"goals": {name: why}}``, empty without the file."""
    import json
    from pathlib import Path

    if "no_plan_by_rule" in mm:
        return mm["no_plan_by_rule"] or {}
    f = Path(__file__).resolve().parent.parent / "docs" / "many_moves_no_plan.json"
    return json.loads(f.read_text(encoding="utf-8")) if f.is_file() else {}


def target_without_no_plan_by_rule(
    st: dict[str, Any], p: str, one: str, a: int, b: int, by_rule: dict[str, Any]
) -> list[str]:
    """Issue 21's target for the many-move planner ``p`` with the goals that no plan
    reaches under the file's rules set aside on both sides: those the run classed both
    ``no_plan`` for ``p`` (counted in ``a``) and ``needs_more_moves`` for ``one`` (in
    ``b``). A listed goal the run classed otherwise is set aside from neither side, and
    named."""
    goals = set((by_rule or {}).get("goals") or {})
    if not goals:
        return []
    named_p = set((st[p].get("goals_by_class") or {}).get("no_plan") or [])
    named_one = set((st[one].get("goals_by_class") or {}).get("needs_more_moves") or [])
    out = goals & named_p & named_one  # on both sides, or on neither
    a2, b2 = a - len(out), b - len(out)
    other = sorted(goals - out)
    return [
        f"`{p}` without the goals no plan reaches under the file's rules (below): "
        f"{len(out)} goal{'' if len(out) == 1 else 's'} `no_plan` for it and "
        f"`needs_more_moves` for `{one}` set aside on both sides, {a2} against {b2} "
        f"(at most a fifth, {b2 / 5:.1f}: {'met' if a2 <= b2 / 5 else 'not met'})"
        + (
            f"; listed but not `no_plan` for it and `needs_more_moves` for `{one}` in "
            "this run, so not set aside: " + ", ".join(f"`{g}`" for g in other)
            if other
            else ""
        )
        + ".",
        "",
    ]


def namosim_peer_lines(ns: dict[str, Any]) -> list[str]:
    """namosim's own Stilman agent against ``stilman``: the results of
    ``bench_namosim_peer.py`` kept in ``docs/namosim_peer.json`` (namosim is not on this
    machine's package index: the run needs its source, see that script), or, without
    them, why no comparison was made."""
    import json
    import sys
    from pathlib import Path

    here = Path(__file__).resolve().parent
    peer = here.parent / "docs" / "namosim_peer.json"
    if not peer.is_file():
        return [f"namosim's own Stilman agent: {ns['namosim_agent']['why']}.", ""]
    sys.path.insert(0, str(here))
    from bench_namosim_peer import docs_lines

    return docs_lines(json.loads(peer.read_text()))


def uncertainty_section(u: dict[str, Any]) -> list[str]:
    """Pushes that can go wrong (bench_uncertainty.py, issue 23): success rate, taboo
    ends and time to goal against the push noise, per planner."""
    lines = ["## Pushes that can go wrong: planners against push noise", ""]
    note = skipped(u)
    if note:
        return [*lines, note, ""]
    rerun = u.get("rerun", {})
    load = u.get("load")
    lines += [
        f"*Run on its own on {rerun.get('date', '?')}, commit {rerun.get('commit', '?')}, "
        f"with `python benchmarks/run_all.py --only uncertainty` "
        f"(`SNAMO_UNCERTAINTY_WORLDS={u['worlds_per_size']}`: {u['worlds']} of the study's "
        f"200 worlds, the first {u['worlds_per_size']} seeds of each size), "
        f"{u['jobs']} jobs in {u['wall_s']:.0f} s on 2 worker processes"
        + (f", load average {load} on the machine's 2 cores (shared by several "
           "engineers: times are inflated 3 to 5 fold)" if load else "")
        + ".*",
        "",
    ]  # fmt: skip
    if not u.get("robust_available"):
        lines += [
            "Uncertainty-aware S-NAMO (`snamo:robust=true`) was not in this snamo when "
            "the section was made: its rows come when `--only uncertainty` is run again "
            "with it.",
            "",
        ]
    lines += [
        "Push noise: the scale of the push model (`--push-noise`, docs/format.md): 0 exact "
        "pushes, 1 the built-in model (the default drift: bins 0.02 m/m, boxes 0.03 m/m, "
        "chairs 0.2 m/m), 3 three times it. *Taboo ends*: moved obstacles ending a job's "
        "last goal in a taboo zone (jobs with one in brackets), *foreseeable*: of them, "
        "those whose planned placement was within the expected drift of a zone "
        "(docs/report.md, `taboo_ends`); time to goal: simulated seconds per reached goal.",
        "",
    ]
    rows = []
    for planner, levels in u["by_push_noise"].items():
        for d in levels:
            r = d["success_rate"]
            rows.append(
                [f"`{planner}`", f"{d['push_noise']:g}",
                 f"{100 * r:.1f} % ({d['reached']}/{d['goals']})" if r is not None else "-",
                 f"{d['taboo_ends']} ({d['jobs_with_taboo_ends']})",
                 str(d["taboo_ends_foreseeable"]), f"{d['taboo_end_depth_max']:.3f}",
                 f"{d['time_to_goal_s']['mean']:.1f}" if d["time_to_goal_s"]["mean"] else "-",
                 str(d["push_slips"]), str(d["drift_replans"]), str(d["drift_corrections"])]
            )  # fmt: skip
    lines += [
        md_table(
            [
                "planner",
                "push noise",
                "success rate",
                "taboo ends (jobs)",
                "foreseeable",
                "deepest (m)",
                "time to goal (s)",
                "slips",
                "drift re-plans",
                "corrections",
            ],
            rows,
        ),
        "",
    ]
    if u.get("plot"):
        lines += [f"![against push noise]({u['plot']})", ""]
    if u.get("findings"):
        lines += [u["findings"], ""]
    return lines
