"""The CLI's tables at 80 columns (a terminal's default, and rich's width when piped):
no header or number cut, reasons and planner names in full."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest
from rich.console import Console

from snamo.cli.run_cmd import compare_table, goal_notes, goal_table
from snamo.sim.report import GoalReport, MovedObstacle, RunReport

REASON = "no plan found (the last obstacle on the way is blacklisted)"


def _render(*renderables: object, width: int = 80) -> list[str]:
    con = Console(width=width, record=True, color_system=None, force_terminal=False)
    for r in renderables:
        con.print(r)
    return [ln.rstrip() for ln in con.export_text().splitlines()]


def _result(big: bool) -> SimpleNamespace:
    """A run result with wide numbers (or small ones), a moved obstacle and a failed goal."""
    k = 1000.0 if big else 1.0
    ok = GoalReport(
        0,
        [2.0, 0.0, 0.0],
        reached=True,
        transit_length=12.345 * k,
        push_length=1.5 * k,
        pushes=3,
        moved=[MovedObstacle("a_rather_long_obstacle_name", 1.5, 1.5, 0.0)],
        obstacles_moved=1,
        observations=2,
        replans=12,
        planning_time_s=1.234 * k,
        steps=int(987 * k),
    )
    failed = GoalReport(1, [2.0, 2.0, 0.0], reached=False, failure=REASON, steps=5)
    report = RunReport({"name": "snamo"}, {"name": "w"}, 0, [ok, failed])
    return SimpleNamespace(report=report)


def test_run_table_fits_80_columns_with_nothing_cut() -> None:
    for big in (False, True):
        res = _result(big)
        tot = res.report.totals()
        lines = _render(goal_table(res, "world · snamo · seed 0"), *goal_notes(res))  # type: ignore[arg-type]
        text = "\n".join(lines)
        assert max(len(ln) for ln in lines) <= 80
        assert "…" not in text
        header = next(ln for ln in lines if ln.lstrip().startswith("goal"))
        assert header.split() == [
            "goal", "reached", "transit", "push", "pushes", "taboo", "obs", "replans",
            "plan", "s", "steps",
        ]  # fmt: skip
        total = next(ln for ln in lines if ln.lstrip().startswith("all"))
        for value in (f"{tot['transit_length']:.2f}", f"{tot['planning_time_s']:.3f}"):
            assert value in total.split()
        assert f"goal 2 not reached: {REASON}" in lines  # one line, in full
        assert "goal 1 moved a_rather_long_obstacle_name by 1.50 m" in lines


def test_compare_table_tells_ablations_apart_at_80_columns() -> None:
    names = ["snamo", "snamo:social_placement=false", "snamo:opening_filter=false", "namo"]
    totals = {n: _result(False).report.totals() for n in names}
    table, key = compare_table("w · seed 0", names, totals)
    lines = _render(table, *key)
    assert max(len(ln) for ln in lines) <= 80 and "…" not in "\n".join(lines)
    header = next(ln for ln in lines if ln.startswith("metric"))
    assert header.split() == ["metric", "snamo", "#2", "#3", "namo"]
    assert "#2 = snamo:social_placement=false" in lines
    assert "#3 = snamo:opening_filter=false" in lines


def test_piped_run_output_at_80_columns(tmp_path: Path) -> None:
    """The real command, piped (rich falls back to 80 columns): a failed goal's reason
    on one line, every header whole."""
    env = {k: v for k, v in os.environ.items() if k not in ("SNAMO_DEBUG", "COLUMNS")}
    p = subprocess.run(
        [sys.executable, "-m", "snamo", "run", "-p", "namo", "--no-trace", "-o", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert max(len(ln) for ln in lines) <= 80 and "…" not in p.stdout
    assert "goal 2 not reached: no plan found" in lines
    assert any(ln.split()[:3] == ["goal", "reached", "transit"] for ln in lines)


def _metric_table(names: list[str], value: str) -> object:
    from rich.table import Table

    t = Table(title="Batch summary")
    t.add_column("metric")
    for n in names:
        t.add_column(n, justify="right")
    for label in ("success rate (goals)", "plan time s p50/p90/p99"):
        t.add_row(label, *(value for _ in names))
    return t


def test_wide_tables_become_blocks_at_80_columns(monkeypatch: pytest.MonkeyPatch) -> None:
    from snamo.cli import common

    names = ["namo", "snamo", "snamo:social_placement=false"]
    for value, table_layout in (("1/2", True), ("0.032 / 0.034 / 0.045", False)):
        con = Console(width=80, record=True, color_system=None, force_terminal=False)
        monkeypatch.setattr(common.console, "_console", con)
        common.print_wide_table(_metric_table(names, value))
        lines = [ln.rstrip() for ln in con.export_text().splitlines()]
        assert max(len(ln) for ln in lines) <= 80 and "…" not in "\n".join(lines)
        if table_layout:
            assert lines[1].split() == ["metric", "namo", "snamo", "#3"]
            assert "#3 = snamo:social_placement=false" in lines
        else:
            assert "snamo:social_placement=false" in lines
            assert lines.count(f"  plan time s p50/p90/p99: {value}") == 3
