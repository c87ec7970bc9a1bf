"""The benchmark suite in its quick mode: it runs and writes a complete report.

Marked slow (about a minute); no timing is asserted (speed claims live in
docs/benchmarks.md, made by the same command in full mode).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.slow
def test_quick_benchmark_report(tmp_path: Path) -> None:
    out = tmp_path / "docs" / "benchmarks.md"
    proc = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "run_all.py"), "--quick", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    text = out.read_text()
    for heading in (
        "## Grid search",
        "## One plan",
        "## Full runs",
        "## Batch on the process pool",
        "## NAMO vs S-NAMO",
    ):
        assert heading in text
    assert "two-room (paper)" in text and "200 obstacles" in text
    assert (tmp_path / "docs" / "img" / "bench_plan_vs_obstacles.png").stat().st_size > 1000
    assert out.with_suffix(".json").exists()
