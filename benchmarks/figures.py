"""Fill the README's benchmark figures from ``docs/benchmarks.json``.

Run ``python benchmarks/figures.py [--check] [--json docs/benchmarks.json] [--readme
README.md]`` after ``benchmarks/run_all.py`` (full mode). The README holds the figures
between two markers::

    <!-- figures:begin ... -->
    ...
    <!-- figures:end -->

and this script rewrites what is between them from the JSON, so that the README and
``docs/benchmarks.md`` (made from the same JSON) cannot disagree. ``--check`` changes
nothing and exits 1 when the block is not what the script would write (a test does the
same). A figure that no benchmark measured is not written: the two-move sentence appears
only when the study ran ``snamo:max_moves=2``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
BEGIN = "<!-- figures:begin (written by benchmarks/figures.py from docs/benchmarks.json) -->"
END = "<!-- figures:end -->"


class FiguresError(ValueError):
    """The README has no (or a broken) figures block, or the JSON lacks a figure."""


def _misses(snamo: dict[str, Any]) -> list[str]:
    """Why S-NAMO misses goals, from the study's failure classes (docs/report.md)."""
    fc = snamo.get("failure_classes") or {}
    if not fc:
        return []
    missed = snamo["goals"] - snamo["reached"]
    parts = ", ".join(f"{n} {c}" for c, n in sorted(fc.items(), key=lambda x: -x[1]))
    return [
        f"Of the {missed} goals S-NAMO misses (`failure_class`, checked on the true world",
        f"after the run): {parts};",
        "`social`: a NAMO plan exists that S-NAMO's rules forbid,",
        "`needs_more_moves`: no plan moves a single obstacle even under NAMO's rules,",
        "`knowledge`: a plan exists in the true world but not in what the robot knew.",
    ]


def _intrusions(snamo: dict[str, Any]) -> list[str]:
    """Where S-NAMO's intrusions come from, from the study's data (none: says so)."""
    n = snamo["goals_ending_with_intrusion"]
    rule = [
        "(no push of S-NAMO ends an obstacle in a taboo zone unless stopped short:",
        "checked at every step",
    ]
    if n == 0:
        return [
            "No goal of S-NAMO ends with a moved box in a doorway or on a carpet",
            *rule[:1],
            rule[1] + "; a push that would carry a box into a zone over space not seen by",
            "then is not planned: docs/design.md).",
        ]
    stops = snamo.get("intrusion_stops")
    if not stops:
        return [f"S-NAMO's {n} goals with an intrusion end after a push stopped short", *rule[:1],
                rule[1] + ")."]  # fmt: skip
    parts = ", ".join(f"{v} {k}" for k, v in sorted(stops.items(), key=lambda x: -x[1]))
    return [
        f"S-NAMO's {n} goals with an intrusion end after a push stopped short",
        f"(why it stopped: {parts}; no push of S-NAMO ends an obstacle in a taboo",
        "zone unless stopped short: checked at every step).",
    ]


def _big_building(sc: dict[str, Any]) -> list[str]:
    """The 200-obstacle building discovered as the robot goes (issue 13), if measured."""
    rows = [r for r in sc.get("rows", []) if r.get("obstacles") == 200]
    try:
        cells = {(r["planner"], r["mode"]): r for r in rows}
        namo, snamo = cells[("namo", "after")], cells[("snamo", "after")]
        namo0, snamo0 = cells[("namo", "before")], cells[("snamo", "before")]
    except KeyError:
        return []
    return [
        f"- a whole run through a {namo['size'].replace('x', ' x ')} m building of 200 "
        "obstacles that the robot discovers as it goes",
        f"  (knowing only the walls): {namo['planning_cpu_s']:.1f} s of planning (NAMO), "
        f"{snamo['planning_cpu_s']:.1f} s (S-NAMO), for",
        f"  {namo['replans']} and {snamo['replans']} re-plans ({namo0['planning_cpu_s']:.2f} s "
        f"and {snamo0['planning_cpu_s']:.2f} s planning every call from scratch).",
    ]


def _row(rows: list[dict[str, Any]], **match: str) -> dict[str, Any]:
    for r in rows:
        if all(r.get(k) == v for k, v in match.items()):
            return r
    raise FiguresError(f"benchmarks.json: no row with {match}")


def _study(
    st: dict[str, Any], namo: dict[str, Any] | None, snamo: dict[str, Any], worlds: int | None
) -> list[str]:
    """The study's paragraph: NAMO vs S-NAMO, or S-NAMO alone when a stopped re-run
    (``run_all.py --only study``) measured it alone, on the worlds it finished."""
    by = st.get("worlds_by_planner") or {}
    done = by.get("snamo", worlds)
    if namo is None or (by and by.get("namo", 0) < (done or 0)):
        rerun = st.get("rerun") or {}
        when = f" of {rerun['date']}" if rerun.get("date") else ""
        return [
            f"**S-NAMO on {done} of the {worlds} generated worlds** of docs/benchmarks.md's"
            f" study (its re-run{when}, stopped there; {snamo['goals']} goals, push cost 2.0,",
            "the robot knowing only the walls at the start): S-NAMO reaches "
            f"{100 * snamo['success_rate']:.1f} % of the",
            f"goals ({snamo['reached']}) and ends {snamo['goals_ending_with_intrusion']} "
            "goals with a moved box in a doorway or on a carpet.",
            *_misses(snamo),
            *_intrusions(snamo),
        ]
    median = st["extra_cost_median"]
    return [
        "**NAMO vs S-NAMO on "
        + (f"{worlds} generated worlds" if worlds else "generated worlds")
        + f"** ({namo['goals']} goals, push cost 2.0, the",
        "robot knowing only the walls at the start): plain NAMO reaches "
        f"{100 * namo['success_rate']:.1f} % of the",
        f"goals, S-NAMO {100 * snamo['success_rate']:.1f} %; NAMO ends "
        f"{namo['goals_ending_with_intrusion']} goals with a moved box in a",
        f"doorway or on a carpet, S-NAMO {snamo['goals_ending_with_intrusion']}. "
        "Social placement costs little where both",
        f"succeed: on the {st['both_reached']} goals both reached, S-NAMO's path is "
        f"{st['extra_cost_mean']:.2f} m longer",
        f"on average (median {median:.2f} m"
        + (": at least half of them at no extra cost)." if abs(median) < 5e-3 else ")."),
        *_misses(snamo),
        *_intrusions(snamo),
    ]


def render(data: dict[str, Any]) -> str:
    """The block's Markdown (between the markers) for the benchmark figures ``data``."""
    if data.get("quick"):
        raise FiguresError("benchmarks.json was made in quick mode: run the full mode")
    s = data["search"]
    cold, cached = s["compile"]["cold"], s["compile"]["cached"]
    prows = data["planner"]["rows"]
    two = _row(prows, world="two-room (paper)", config="snamo")
    sizes = [r for r in prows if r["config"] == "snamo" and r["world"] != "two-room (paper)"]
    sim = _row(data["sim"]["rows"], world="two-room (paper)", planner="snamo")
    w = sim["wall_s"]
    share = {k: f"{100 * sim[k + '_s'] / w:.0f} %" for k in ("planning", "sensing", "safety")}
    b = data["batch"]
    st = data["study"]
    namo, snamo = st.get("namo"), st["snamo"]
    worlds = st.get("worlds")
    machine = data.get("machine", {})
    when = f" on {data['date']}" if data.get("date") else ""
    cores = machine.get("cores")
    lines = [
        "`python benchmarks/run_all.py` runs the grid-search, single-plan, full-run and",
        "batch benchmarks and writes [docs/benchmarks.md](docs/benchmarks.md) and",
        "`docs/benchmarks.json` (machine, versions, tables, plots; several minutes);",
        "`python benchmarks/figures.py` then copies the figures below from the JSON.",
        "`--quick` is the CI mode: seconds per benchmark, written to a temporary folder",
        "(or `--out FILE.md`), never over the committed report.",
        f"Figures from its full run{when}" + (f" on a {cores}-core machine:" if cores else ":"),
        "",
        f"- grid search: A* on a {s['grid']['n']} x {s['grid']['n']} grid is "
        f"{s['long']['ratio']:.0f}x faster than a plain-Python A*",
        f"  on a corner-to-corner query ({1e3 * s['long']['numba_median_s']:.1f} ms) and "
        f"takes {1e6 * s['short']['numba_median_s']:.1f} µs per short query;",
    ]
    if cold is not None and cached is not None:
        lines.append(
            f"  the kernels compile once in {cold['total_s']:.1f} s and load from numba's "
            f"cache in {cached['total_s']:.2f} s;"
        )
    lines += [
        f"- one S-NAMO plan: {two['median_time_ms']:.1f} ms in the two-room world; median "
        + ", ".join(f"{r['median_time_ms']:.1f}" for r in sizes[:-1])
        + f" and {sizes[-1]['median_time_ms']:.1f} ms",
        "  in generated worlds with "
        + ", ".join(r["world"].split()[0] for r in sizes[:-1])
        + f" and {sizes[-1]['world']} (every obstacle known);",
        f"- the whole two-goal two-room run: {1e3 * w:.1f} ms (S-NAMO), of which "
        f"{share['planning']} planning,",
        f"  {share['sensing']} sensing ({sim['sensing_us_per_step']:.0f} µs per step) and "
        f"{share['safety']} the safety invariant ({sim['safety_us_per_step']:.0f} µs per step);",
        f"- a batch of {b['jobs']} generated worlds: {b['1'] / b['2']:.2f}x faster on 2 workers "
        "than on 1.",
        *_big_building(data.get("scaling") or {}),
        "",
        *_study(st, namo, snamo, worlds),
    ]
    moves = st.get("snamo:max_moves=2")
    if moves and not st.get("two_moves_same_worlds"):
        lines += [
            "With two-move plans (`snamo:max_moves=2`, same worlds) S-NAMO reaches "
            f"{100 * moves['success_rate']:.2f} %",
            f"({moves['reached']} goals, {moves['reached'] - snamo['reached']:+d} on one-move "
            "S-NAMO).",
        ]
    return "\n".join(lines) + "\n"


def block_span(text: str) -> tuple[int, int]:
    """Start and end offsets of the block's content (between the marker lines)."""
    i, j = text.find(BEGIN), text.find(END)
    if i < 0 or j < 0 or j < i or text.count(BEGIN) != 1 or text.count(END) != 1:
        raise FiguresError(f"README: expected one {BEGIN!r} ... {END!r} block")
    return i + len(BEGIN) + 1, j


def update(text: str, data: dict[str, Any]) -> str:
    """``text`` (the README) with its figures block rewritten from ``data``."""
    a, b = block_span(text)
    return text[:a] + render(data) + text[b:]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", type=Path, default=ROOT / "docs" / "benchmarks.json")
    ap.add_argument("--readme", type=Path, default=ROOT / "README.md")
    ap.add_argument("--check", action="store_true", help="exit 1 if the block is stale")
    args = ap.parse_args(argv)
    try:
        data = json.loads(args.json.read_text(encoding="utf-8"))
        text = args.readme.read_text(encoding="utf-8")
        new = update(text, data)
    except (OSError, ValueError, KeyError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if new == text:
        print(f"{args.readme}: figures up to date")
        return 0
    if args.check:
        print(f"{args.readme}: figures differ from {args.json}; run benchmarks/figures.py")
        return 1
    args.readme.write_text(new, encoding="utf-8")
    print(f"wrote the figures of {args.readme}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
