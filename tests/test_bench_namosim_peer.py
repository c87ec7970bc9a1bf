"""benchmarks/bench_namosim_peer.py's argument handling (namosim itself is never needed):
without namosim's source it says what is needed and exits 2, and the one rewrite it
makes of a file it hands to namosim (a navigation-only agent made a Stilman agent) is
right. The comparison itself is a benchmark (docs/benchmarks.md), not a test."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "benchmarks" / "bench_namosim_peer.py"


def _module():
    spec = importlib.util.spec_from_file_location("bench_namosim_peer", SCRIPT)
    assert spec and spec.loader
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_without_namosim_source_it_says_what_is_needed_and_exits_2() -> None:
    proc = subprocess.run([sys.executable, str(SCRIPT)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert "--namosim-src" in proc.stderr and "Traceback" not in proc.stderr
    assert proc.stdout == ""


def test_a_folder_without_namosim_is_refused_with_exit_2(tmp_path: Path, capsys) -> None:
    assert _module().main(["--namosim-src", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert str(tmp_path) in err and "namosim/simulator.py" in err


def test_an_unknown_file_is_refused_with_exit_2(tmp_path: Path, capsys) -> None:
    (tmp_path / "namosim").mkdir()
    (tmp_path / "namosim" / "simulator.py").write_text("")
    code = _module().main(["--namosim-src", str(tmp_path), "--files", "nope.svg"])
    assert code == 2
    assert "nope.svg" in capsys.readouterr().err


def test_a_navigation_only_agent_is_handed_to_namosim_as_a_stilman_agent(
    tmp_path: Path,
) -> None:
    mod = _module()
    nav = ROOT / "tests" / "data" / "namosim" / "minimal_nav_only.svg"
    out = tmp_path / "copy.svg"
    assert mod.stilman_copy(nav, out) is True
    text = out.read_text()
    assert "navigation_only_behavior" not in text
    assert 'type="stilman_2005_behavior"><parameters /></behavior>' in text
    # a file whose agent already is a Stilman agent is handed over unchanged
    stil = ROOT / "tests" / "data" / "namosim" / "minimal_stilman_2005.svg"
    assert mod.stilman_copy(stil, out) is False
    assert out.read_text() == stil.read_text()


def test_the_report_lines_show_each_file_and_the_ratio() -> None:
    mod = _module()
    ok = {"status": "ok", "forced": True, "goals": 1, "reached": 1, "planning_s": 30.0,
          "first_plan_s": 20.0, "transfers": 1.0}  # fmt: skip
    rows = [
        {"file": "a.svg", "snamo": {"goals": 1, "reached": 1, "planning_s": 0.3,
                                    "first_plan_s": 0.2, "transfers": 1},
         "namosim": ok, "ratio": 100.0},
        {"file": "b.svg", "snamo": {"goals": 2, "reached": 1, "planning_s": 0.1,
                                    "first_plan_s": 0.1, "transfers": 0},
         "namosim": {"status": "timeout", "forced": False, "wall_s": 900.0}, "ratio": None},
    ]  # fmt: skip
    res = {
        "rows": rows,
        "summary": {"files": 2, "namosim_ran": 1, "reached_snamo": 2, "reached_namosim": 1,
                    "goals": 3, "planning_s_snamo": 0.3, "planning_s_namosim": 30.0,
                    "ratio": 100.0},
        "date": "2026-12-23 23:00 UTC", "namosim_src": "/x", "load_average": [9.0, 9.0, 9.0],
    }  # fmt: skip
    text = "\n".join(mod.docs_lines(res))
    assert "| a.svg * | 1/1 / 1/1 | 0.300 / 30.00 | 0.200 / 20.00 | 100x |" in text
    assert "| b.svg | 1/2 / timeout after 900 s | 0.100 / - | 0.100 / - | - |" in text
    assert "snamo 2/3, namosim 1/3 (1 of 2 files run by namosim)" in text
    assert "`*`" in text
    assert "planning time at least 100x less: met over the files (100x), and on every file" in text
    assert "moved a different number" not in text  # same transfers on the file both ran
    # the target is per file too: a file below 100x is named, whatever the total
    rows[0]["ratio"] = 50.0
    text = "\n".join(mod.docs_lines(res))
    assert "met over the files (100x), on 0 of 1 files, not on a.svg (50x)" in text
