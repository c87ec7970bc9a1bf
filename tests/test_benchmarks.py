"""The benchmark suite in its quick mode: it runs, writes a complete report, and leaves the
committed one alone.

Marked slow (seconds per benchmark); no timing is asserted (speed claims live in
docs/benchmarks.md, made by the same command in full mode).
"""

from __future__ import annotations

import hashlib
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
COMMITTED = [ROOT / "docs" / "benchmarks.md", ROOT / "docs" / "benchmarks.json"]
COMMITTED += sorted((ROOT / "docs" / "img").glob("bench_*.png"))


def _digests() -> dict[Path, str]:
    return {p: hashlib.sha256(p.read_bytes()).hexdigest() for p in COMMITTED if p.exists()}


@pytest.mark.slow
def test_quick_benchmark_report_goes_to_a_temporary_folder() -> None:
    before = _digests()
    proc = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "run_all.py"), "--quick"],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert _digests() == before  # the committed report and plots are untouched
    written = re.findall(r"^wrote (.*benchmarks\.md)$", proc.stdout, re.M)
    assert len(written) == 1
    out = Path(written[0])
    assert out.parent != ROOT / "docs" and out.is_file()
    text = out.read_text()
    for heading in (
        "## Grid search",
        "## One plan",
        "## Full runs",
        "## Batch on the process pool",
        "## NAMO vs S-NAMO",
        "## Search kernels: before and after, and pyastar2d",
        "## Start-up",
        "## Social cost layer",
        "## Social placement on generated worlds",
        "## Time budget and memory",
    ):
        assert heading in text
    sections = {s.split("\n", 1)[0]: s for s in text.split("\n## ")[1:]}
    for title in ("Social placement on generated worlds", "Time budget and memory"):
        assert "Skipped in quick mode" in sections[title]  # the slow benchmarks, one line
    for title in (
        "Start-up",
        "Social cost layer",
        "Search kernels: before and after, and pyastar2d",
    ):
        assert "Skipped" not in sections[title] and "|---|" in sections[title]
    assert (
        "`snamo validate`" in sections["Start-up"] and "400 x 400" in sections["Social cost layer"]
    )
    assert (
        "cells expanded / s (flood)" in sections["Search kernels: before and after, and pyastar2d"]
    )
    assert "quick mode" in text and "two-room (paper)" in text and "30 obstacles" in text
    assert (out.parent / "img" / "bench_plan_vs_obstacles.png").stat().st_size > 1000
    data = json.loads(out.with_suffix(".json").read_text())
    assert data["quick"] is True
    assert [k.split()[0] for k in data["stages_s"]] == [f"{i}/9" for i in range(1, 10)]
    assert {"namo", "snamo"} <= set(data["study"]) and data["study"]["worlds"] >= 1
    assert set(data["social_study"]) == {"skipped"} and set(data["budget"]) == {"skipped"}
    assert [r["command"] for r in data["startup"]["rows"]] == [
        "snamo --help",
        "snamo validate",
        "snamo run",
    ]
    assert "layer_400" in data["social"] and "layer_1000" not in data["social"]
    assert "rate_cells_per_s" in data["search"]["kernels"]


@pytest.mark.slow
@pytest.mark.parametrize("stage", ["generated"])
def test_only_reruns_one_multi_robot_section_into_the_report(tmp_path: Path, stage: str) -> None:
    """``run_all.py --only generated`` (the names of bench_multi.py's parts) replaces that
    section and its figures, noting the command, and leaves the other sections alone."""
    out = tmp_path / "benchmarks.md"
    out.write_text((ROOT / "docs" / "benchmarks.md").read_text())
    out.with_suffix(".json").write_text((ROOT / "docs" / "benchmarks.json").read_text())
    before = out.read_text().split("\n## ")
    proc = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "run_all.py"), "--only", stage, "--quick",
         "--out", str(out)],
        capture_output=True, text=True, timeout=600, cwd=ROOT,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-2000:]
    after = out.read_text().split("\n## ")
    changed = [a.split("\n", 1)[0] for a, b in zip(after, before, strict=True) if a != b]
    assert changed == ["Deadlocks on generated multi-robot worlds"]
    section = next(a for a in after if a.startswith("Deadlocks on generated"))
    assert f"`python benchmarks/run_all.py --only {stage} --quick`" in section
    assert "| 2 | 1 |" in section  # the quick mode's one world of two robots
    data = json.loads(out.with_suffix(".json").read_text())
    assert data["multi"]["generated"]["rows"][0]["worlds"] == 1
    assert data["multi"]["rerun"]["generated"]["command"].endswith(f"--only {stage} --quick")


def test_startup_rerun_without_the_first_run_keeps_it_and_says_when_it_was_measured() -> None:
    """``SNAMO_STARTUP_COLD=0 run_all.py --only startup``: the table is new, the first-run
    part (minutes of compiling, not re-run) stays as it was, with the date and commit of
    the run that measured it; doing it twice changes nothing more."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        import report_sections as R
        import run_all
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    row = {"command": "snamo run", "runs": 3, "wall_median_s": 1.0, "wall_min_s": 0.9,
           "cpu_median_s": 1.0, "target_s": 1.5, "meets_target": True}  # fmt: skip
    st = {"n": 3, "src": None, "load_average_1min": 0.5, "pyc": True, "rows": [row],
          "rerun": {"date": "2026-12-24", "commit": "abc1234", "quick": True}}  # fmt: skip
    old = [
        "## Start-up", "", "*This section was re-run on its own on 2026-12-23, commit 81ccc7d "
        "(`python benchmarks/run_all.py --only startup`): ...*", "", "| old table |", "",
        "### The first run: an empty kernel cache", "", "cold text", "", "| cold table |", "",
        "## Social cost layer", "", "social",
    ]  # fmt: skip
    section = run_all.keep_first_run(R.startup_section(st), old)
    body = run_all.replace_section(old, section)
    assert body is not None and "| old table |" not in body and body[-3:] == old[-3:]
    i = body.index("### The first run: an empty kernel cache")
    assert body[i + 2] == (
        "*Not re-run with the table above (`SNAMO_STARTUP_COLD=0`): measured on 2026-12-23 "
        "at commit 81ccc7d.*"
    )
    assert body[i + 4 : i + 7] == ["cold text", "", "| cold table |"]
    assert "bytecode cache is on" in "\n".join(body[:i]) and "1.000" in "\n".join(body[:i])
    again = run_all.replace_section(body, run_all.keep_first_run(R.startup_section(st), body))
    assert again == body
