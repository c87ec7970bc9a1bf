"""benchmarks/bench_stilman_speed.py: bad arguments are refused with exit 2 and one line,
and a run writes per file what was reached, the work done and namosim's time from a
peer result. The times themselves are a benchmark (docs/benchmarks.md), never asserted."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "benchmarks" / "bench_stilman_speed.py"


def _module():
    sys.path.insert(0, str(SCRIPT.parent))
    spec = importlib.util.spec_from_file_location("bench_stilman_speed", SCRIPT)
    assert spec and spec.loader
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_bad_arguments_exit_2_with_one_line(tmp_path: Path, capsys) -> None:
    mod = _module()
    assert mod.main(["--repeat", "0"]) == 2
    assert "--repeat 0" in capsys.readouterr().err
    assert mod.main(["--files", "nope.svg"]) == 2
    assert "nope.svg" in capsys.readouterr().err
    bad = tmp_path / "peer.json"
    bad.write_text("{}")
    assert mod.main(["--peer", str(bad), "--files", "minimal_nav_only.svg"]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "Traceback" not in err


def test_a_run_reports_goals_work_and_the_peer_ratio(tmp_path: Path) -> None:
    peer = tmp_path / "peer.json"
    rows = [{"file": "minimal_nav_only.svg", "namosim": {"status": "ok", "planning_s": 5.0}}]
    peer.write_text(json.dumps({"rows": rows}))
    out = tmp_path / "out.json"
    args = ["--repeat", "2", "--files", "minimal_nav_only.svg", "--peer", str(peer)]
    assert _module().main([*args, "--json", str(out)]) == 0
    res = json.loads(out.read_text())
    (row,) = res["rows"]
    assert row["file"] == "minimal_nav_only.svg" and res["repeat"] == 2
    assert (row["reached"], row["goals"]) == (1, 1)
    assert row["expansions"] > 0 and row["same_every_run"]
    assert row["min_s"] <= row["first_s"] and row["namosim_s"] == 5.0
    assert abs(row["ratio"] - 5.0 / row["min_s"]) < 1e-9
