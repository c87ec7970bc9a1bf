"""``snamo batch``: job expansion, the results table, executors, failures and resuming.

The scenarios are tiny hand-written snamo/1 files (a 3 m x 2 m room, at most one box),
so that a job takes a few tens of milliseconds; most of the time goes into starting
worker processes. Crashes, hangs and slow jobs come from the test-only hooks of
:mod:`snamo.batch.worker` (``SNAMO_TEST_CRASH_ON`` ...), never from real bugs.
"""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from snamo.batch.jobs import (
    BatchError,
    Job,
    JobSettings,
    collect_scenarios,
    expand_jobs,
    parse_planners,
    parse_seeds,
)
from snamo.batch.results import (
    COLUMN_NAMES,
    GOAL_COLUMNS,
    RESULTS_CSV,
    VOLATILE_COLUMNS,
    read_results,
)
from snamo.batch.runner import run_batch
from snamo.batch.summary import sort_rows
from snamo.sim.report import GOAL_KEYS

WALLS = """\
    - {id: s, polygon: [[-0.2, -0.2], [3.2, -0.2], [3.2, 0.0], [-0.2, 0.0]]}
    - {id: n, polygon: [[-0.2, 2.0], [3.2, 2.0], [3.2, 2.2], [-0.2, 2.2]]}
    - {id: w, polygon: [[-0.2, 0.0], [0.0, 0.0], [0.0, 2.0], [-0.2, 2.0]]}
    - {id: e, polygon: [[3.0, 0.0], [3.2, 0.0], [3.2, 2.0], [3.0, 2.0]]}
"""
DOOR = """\
    - {id: d1, polygon: [[1.4, 0.0], [1.6, 0.0], [1.6, 0.6], [1.4, 0.6]]}
    - {id: d2, polygon: [[1.4, 1.4], [1.6, 1.4], [1.6, 2.0], [1.4, 2.0]]}
"""


def scenario_text(name: str, box: str | None, goals: str, door: bool = True) -> str:
    """A 3 m x 2 m room, optionally split by a wall with a doorway a box may block."""
    obstacles = f"\n    - {{id: box1, class: box, polygon: {box}, movable: true}}" if box else " []"
    return f"""\
format: snamo/1
name: {name}
resolution: 0.1
world:
  walls:
{WALLS}{DOOR if door else ""}  obstacles:{obstacles}
  taboo_zones: []
robot:
  radius: 0.3
  start: [0.5, 1.0, 0.0]
  goals: {goals}
  movable_classes: [box]
  push_only_classes: [box]
  sensors:
    geometric: {{min_range: 0.0, max_range: 3.0, fov_deg: 360.0}}
    semantic: {{min_range: 0.0, max_range: 3.0, fov_deg: 360.0}}
  knows: everything
planner:
  algorithm: snamo
  push_cost: 1.0
  time_budget_s: 5.0
"""


#: name -> (text, goals); tiny-a needs a push (a box in the doorway), tiny-c is empty.
SCENARIOS = {
    "a.yaml": scenario_text(
        "tiny-a", "[[1.3, 0.75], [1.7, 0.75], [1.7, 1.25], [1.3, 1.25]]",
        "[[2.5, 1.6, 0.0], [0.5, 0.4, 0.0]]",
    ),
    "b.yaml": scenario_text(
        "tiny-b", "[[1.3, 0.8], [1.7, 0.8], [1.7, 1.2], [1.3, 1.2]]", "[[2.5, 1.6, 0.0]]"
    ),
    "c.yaml": scenario_text("tiny-c", None, "[[2.5, 1.0, 0.0]]", door=False),
}  # fmt: skip
GOALS = {"tiny-a": 2, "tiny-b": 1, "tiny-c": 1}
BAD = "format: snamo/1\nname: broken\nresolution: -0.1\n"


@pytest.fixture
def scen(tmp_path: Path) -> Path:
    d = tmp_path / "scenarios"
    d.mkdir()
    for name, text in SCENARIOS.items():
        (d / name).write_text(text, encoding="utf-8")
    return d


def jobs_for(folder: Path, planners: str = "namo,snamo", seeds: str = "0-1"):
    files = collect_scenarios([folder])
    return expand_jobs(files, parse_planners(planners), parse_seeds(seeds)).jobs


def stable(rows: list[dict]) -> list[dict]:
    """Rows without the columns that may differ between runs, in canonical order."""
    return [{k: v for k, v in r.items() if k not in VOLATILE_COLUMNS} for r in sort_rows(rows)]


def by_job(rows: list[dict]) -> dict[str, list[dict]]:
    out: dict[str, list[dict]] = {}
    for r in rows:
        out.setdefault(r["job_key"], []).append(r)
    return out


# --------------------------------------------------------------------------- jobs


def test_parse_seeds_and_planners() -> None:
    assert parse_seeds("0-4") == [0, 1, 2, 3, 4]
    assert parse_seeds("0,3,7-9,3") == [0, 3, 7, 8, 9]
    for bad in ("4-1", "a", "-1", "", "1-"):
        with pytest.raises(BatchError):
            parse_seeds(bad)
    assert parse_planners("namo, snamo,namo") == ["namo", "snamo"]
    with pytest.raises(BatchError, match="unknown planner 'nope'"):
        parse_planners("namo,nope")


def test_collect_and_keys(scen: Path, tmp_path: Path) -> None:
    (scen / "x.goals.yaml").write_text("goals: []\n")  # a sidecar, not a scenario
    (scen / "notes.txt").write_text("not a scenario\n")
    files = collect_scenarios([scen])
    assert [f.name for f in files] == ["a.yaml", "b.yaml", "c.yaml"]
    with pytest.raises(BatchError, match="no such file"):
        collect_scenarios([tmp_path / "missing"])
    jobs = expand_jobs(files, ["namo", "snamo"], [0, 1]).jobs
    assert len(jobs) == 12 and len({j.key for j in jobs}) == 12
    assert [(Path(j.scenario_path).name, j.planner, j.seed) for j in jobs[:3]] == [
        ("a.yaml", "namo", 0),
        ("a.yaml", "namo", 1),
        ("a.yaml", "snamo", 0),
    ]
    # the key follows the content, not the path; settings are part of it
    moved = tmp_path / "elsewhere.yaml"
    moved.write_bytes((scen / "a.yaml").read_bytes())
    same = expand_jobs([moved], ["namo"], [0]).jobs[0]
    assert same.key == jobs[0].key
    occl = expand_jobs([moved], ["namo"], [0], JobSettings.make(occlusion=True)).jobs[0]
    assert occl.key != same.key
    dup = expand_jobs([scen / "a.yaml", moved], ["namo"], [0])
    assert len(dup.jobs) == 1 and dup.duplicates == 1


# --------------------------------------------------------------------------- executors


@pytest.fixture(scope="module")
def shared(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, list[Job]]:
    """The module's reference batch: 3 tiny scenarios + 1 invalid file x 2 planners x
    2 seeds, on a pool of 2 workers. Returns (scenario folder, results csv, jobs)."""
    root = tmp_path_factory.mktemp("shared")
    d = root / "scenarios"
    d.mkdir()
    for name, text in SCENARIOS.items():
        (d / name).write_text(text, encoding="utf-8")
    (root / "z_bad.yaml").write_text(BAD, encoding="utf-8")
    files = collect_scenarios([d, root / "z_bad.yaml"])
    jobs = expand_jobs(files, ["namo", "snamo"], [0, 1]).jobs
    res = run_batch(jobs, root / "pool", workers=2, hooks=())
    assert res.stats.by_status == {"ok": 12, "error": 4}
    return d, res.results_csv, jobs


def test_rows_of_a_batch(shared: tuple[Path, Path, list[Job]]) -> None:
    rows_p = read_results(shared[1]).rows
    # one row per goal of each finished job, one row per failed job
    assert len(rows_p) == 2 * 2 * (2 + 1 + 1) + 4
    assert set(rows_p[0]) == set(COLUMN_NAMES)
    assert set(GOAL_KEYS) <= set(COLUMN_NAMES)
    assert set(by_job(rows_p)) == {j.key for j in shared[2]}
    for rows in by_job(rows_p).values():
        r0 = rows[0]
        assert r0["job_rows"] == len(rows)
        if r0["status"] == "error":
            assert r0["scenario_path"].endswith("z_bad.yaml") and len(rows) == 1
            assert "resolution" in r0["error"] and r0["goal_index"] is None
            continue
        assert r0["status"] == "ok" and r0["error"] is None
        assert len(rows) == GOALS[r0["scenario_name"]]
        assert [r["goal_index"] for r in rows] == list(range(len(rows)))
        for r in rows:
            assert r["reached"] is True and r["failure"] is None
            assert r["path_cost"] == pytest.approx(
                r["transit_length"] + r["push_cost"] * r["push_length"]
            )
            assert r["push_cost"] == 1.0 and r["time_budget_s"] == 5.0
            assert r["social_placement"] is (r["planner"] == "snamo")
            assert r["world_area_m2"] == pytest.approx(3.4 * 2.4)
            assert r["grid_cells"] == 34 * 24 and r["snamo_version"]
            assert r["host"] and r["job_wall_time_s"] > 0
        assert r0["obstacles"] == (0 if r0["scenario_name"] == "tiny-c" else 1)
    a = [r for r in rows_p if r["scenario_name"] == "tiny-a" and r["goal_index"] == 0]
    assert all(r["pushes"] >= 1 and r["push_length"] > 0 for r in a)  # the box was pushed


def test_dask_gives_the_same_rows(shared: tuple[Path, Path, list[Job]], tmp_path: Path) -> None:
    pytest.importorskip("distributed")
    _, csv_pool, jobs = shared
    dask = run_batch(jobs, tmp_path / "dask", workers=2, dask="local", hooks=())
    assert dask.stats.by_status == {"ok": 12, "error": 4}
    assert stable(read_results(dask.results_csv).rows) == stable(read_results(csv_pool).rows)


def test_crash_is_recorded_and_the_rest_completes(
    scen: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("SNAMO_TEST_CRASH_ON", "tiny-b")
    jobs = jobs_for(scen, seeds="0")
    res = run_batch(jobs, tmp_path / "out", workers=2)
    assert res.stats.by_status == {"ok": 4, "crashed": 2}
    rows = read_results(res.results_csv).rows
    jobs_rows = by_job(rows)
    assert set(jobs_rows) == {j.key for j in jobs}  # every job exactly once
    for rs in jobs_rows.values():
        name = rs[0]["scenario_name"]
        assert rs[0]["status"] == ("crashed" if name == "tiny-b" else "ok")
    crashed = [r for r in rows if r["status"] == "crashed"]
    assert all("worker process died" in r["error"] for r in crashed)
    assert all(r["obstacles"] == 1 and r["goals"] == 1 for r in crashed)  # facts known

    # --retry-failed runs them again (no hook now) and replaces their rows
    monkeypatch.delenv("SNAMO_TEST_CRASH_ON")
    again = run_batch(jobs, tmp_path / "out", workers=1, retry_failed=True)
    assert again.stats.skipped == 4 and again.stats.by_status == {"ok": 2}
    final = by_job(read_results(res.results_csv).rows)
    assert set(final) == {j.key for j in jobs}
    assert all(rs[0]["status"] == "ok" for rs in final.values())


def test_job_timeout_cooperative_and_hard(scen: Path, tmp_path: Path) -> None:
    """Whatever the machine's speed. The parent measures a job's time from its
    submission, which includes a fresh worker's warm-up (seconds on a loaded machine):
    so each case runs in a batch of its own, with limits that do not depend on it. A job
    slowed by a hook (20 ms a step) stops itself past its 0.3 s limit (the parent's
    last-resort kill is 40 s away); a hung one is killed at its hard limit (the watchdog
    counts from the job's own start); a plain job under a limit no machine comes near
    runs to its end (a plain job beside them under 0.3 s depended on the machine)."""
    jobs = {Path(j.scenario_path).name: j for j in jobs_for(scen, planners="snamo", seeds="0")}
    hooks = (("slow", "tiny-a"), ("hang", "tiny-b"))

    def one(name: str, timeout: float, grace: float) -> dict:
        res = run_batch(
            [jobs[name]], tmp_path / name, workers=1, job_timeout=timeout, hard_grace_s=grace,
            hooks=hooks,
        )  # fmt: skip
        (row,) = read_results(res.results_csv).rows
        return row

    slow = one("a.yaml", 0.3, 30.0)
    assert slow["status"] == "timeout" and "exceeded --job-timeout 0.3 s" in slow["error"]
    assert slow["job_wall_time_s"] >= 0.3  # it ran until its limit, then stopped by itself
    hung = one("b.yaml", 0.3, 0.3)
    assert hung["status"] == "timeout" and "hard limit of 0.9 s" in hung["error"]
    assert slow["job_rows"] == hung["job_rows"] == 1
    fine = one("c.yaml", 600.0, 5.0)
    assert fine["status"] == "ok" and fine["job_timeout_s"] == 600.0


# --------------------------------------------------------------------------- resuming


def test_resume_after_partial_run_and_torn_line(
    shared: tuple[Path, Path, list[Job]], tmp_path: Path
) -> None:
    jobs = jobs_for(shared[0])
    out = tmp_path / "out"
    first = run_batch(jobs[:5], out, workers=1, hooks=())
    assert first.stats.done == 5
    csv_path = out / RESULTS_CSV
    lines = csv_path.read_bytes().splitlines(keepends=True)
    # jobs[0] is tiny-a (2 goals): keep one of its rows only, then a torn half line
    key0 = jobs[0].key
    kept = [ln for ln in lines if not ln.startswith(key0.encode())]
    one = next(ln for ln in lines if ln.startswith(key0.encode()))
    torn = lines[-1][: len(lines[-1]) // 2]
    csv_path.write_bytes(b"".join([*kept, one, torn]))
    before = read_results(csv_path)
    assert before.torn_tail and key0 not in before.jobs and len(before.jobs) == 4

    second = run_batch(jobs, out, workers=1, hooks=())
    assert second.stats.skipped == 4 and second.stats.done == len(jobs) - 4
    after = read_results(csv_path)
    assert after.clean and set(after.jobs) == {j.key for j in jobs}
    assert len(after.rows) == sum(len(rs) for rs in by_job(after.rows).values())
    assert sum(1 for r in after.rows if r["job_key"] == key0) == 2
    # every physical line is a whole row; a third run has nothing to do
    with csv_path.open(newline="") as f:
        assert all(len(r) == len(COLUMN_NAMES) for r in csv.reader(f))
    third = run_batch(jobs, out, workers=1, hooks=())
    assert third.stats.to_run == 0 and third.stats.skipped == len(jobs)
    # resumed, on one worker, in another order: the same rows as the 2-worker batch
    ref = [r for r in read_results(shared[1]).rows if r["status"] == "ok"]
    assert stable(after.rows) == stable(ref)


CLI_SCRIPT = """\
import typer
from snamo.cli import batch_cmd

app = typer.Typer(add_completion=False)
batch_cmd.register(app)
if __name__ == "__main__":
    app()
"""


def test_killed_batch_resumes_with_every_job_once(scen: Path, tmp_path: Path) -> None:
    script = tmp_path / "cli.py"
    script.write_text(CLI_SCRIPT)
    out = tmp_path / "out"
    env = dict(os.environ, SNAMO_TEST_SLOW_ON="tiny-b,tiny-c")  # the tiny-a jobs come first
    cmd = [sys.executable, str(script), "batch", str(scen), "--seeds", "0-1", "-o", str(out)]
    proc = subprocess.Popen(
        [*cmd, "-j", "1", "-q"],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,  # its own process group: the kill takes its workers too
    )
    csv_path = out / RESULTS_CSV
    try:
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and proc.poll() is None:
            if csv_path.exists() and len(read_results(csv_path).jobs) >= 2:
                break
            time.sleep(0.05)
        assert proc.poll() is None, "the batch ended before it could be killed"
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    done_before = len(read_results(csv_path).jobs)
    assert 2 <= done_before < 12
    jobs = jobs_for(scen)
    res = run_batch(jobs, out, workers=1, hooks=())
    assert res.stats.skipped == done_before
    final = read_results(csv_path)
    assert final.clean and set(final.jobs) == {j.key for j in jobs}
    assert all(len(rs) == rs[0]["job_rows"] for rs in by_job(final.rows).values())
    assert len(final.rows) == 2 * 2 * (2 + 1 + 1)


# --------------------------------------------------------------------------- CLI


def test_cli_batch_and_summarize(scen: Path, tmp_path: Path) -> None:
    import typer

    from snamo.cli import batch_cmd

    app = typer.Typer()
    batch_cmd.register(app)
    runner = CliRunner()
    out = tmp_path / "res"
    r = runner.invoke(
        app, ["batch", str(scen), "--planners", "navigation", "-o", str(out), "-j", "1", "-q"]
    )
    assert r.exit_code == 0, r.output
    assert "3 jobs: 0 already done, ran 3 (3 ok)" in " ".join(r.stdout.split())
    r = runner.invoke(app, ["batch", str(scen), "--planners", "navigation", "-o", str(out), "-q"])
    assert r.exit_code == 0 and "3 already done, ran 0" in " ".join(r.stdout.split())
    r = runner.invoke(app, ["summarize", str(out)])
    assert r.exit_code == 0, r.output
    assert (out / "summary.json").is_file() and (out / "success_vs_obstacles.png").is_file()
    for args, msg in (
        (["batch", str(tmp_path / "nope"), "-o", str(out)], "no such file or folder"),
        (["batch", str(scen), "--seeds", "5-2", "-o", str(out)], "range 5-2 is empty"),
        (["batch", str(scen), "--job-timeout", "0", "-o", str(out)], "must be positive"),
        (["summarize", str(tmp_path)], "no results table"),
    ):
        r = runner.invoke(app, args)
        assert r.exit_code == 2, (args, r.output)
        assert msg in " ".join(r.stderr.split()), r.stderr


def test_dask_missing_is_a_clear_error(
    scen: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "distributed", None)  # import fails as if not installed
    with pytest.raises(BatchError, match=r"pip install 'snamo\[dask\]'"):
        run_batch(jobs_for(scen, seeds="0"), tmp_path / "out", dask="local", hooks=())


def test_parquet_only_with_pyarrow(
    scen: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from snamo.batch.results import ResultsWriter, prepare_results, write_parquet
    from snamo.batch.rows import make_rows

    job = jobs_for(scen, planners="navigation", seeds="0")[0]
    path = tmp_path / RESULTS_CSV
    prepare_results(path)
    with ResultsWriter(path) as w:
        w.write_job(make_rows(job, "error", error="boom", job_timeout_s=1.0))
    try:
        import pyarrow.parquet as pq
    except ImportError:
        assert write_parquet(path) is None
    else:
        table = pq.read_table(write_parquet(path))
        assert table.num_rows == 1 and table.column("error").to_pylist() == ["boom"]
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    assert write_parquet(path) is None


def test_goal_columns_cover_the_report_schema() -> None:
    from snamo.sim.report import GoalReport

    report_keys = set(GoalReport(0, [0.0, 0.0, 0.0]).to_dict())
    # every per-goal key of the report is a column (lists flattened to *_ids / strings)
    mapped = {"index": "goal_index", "goal": "goal_x", "moved": "moved_ids"}
    mapped |= {"wall_time_s": "goal_wall_time_s"}
    assert {mapped.get(k, k) for k in report_keys} <= set(GOAL_COLUMNS)


def test_planner_specs_run_in_workers(scen: Path, tmp_path: Path) -> None:
    """An ablation named on the command line reaches the workers' planners."""
    assert parse_planners("snamo:max_moves=2,namo:opening_filter=false") == [
        "snamo:max_moves=2",
        "namo:opening_filter=false",
    ]
    with pytest.raises(BatchError, match="nope"):
        parse_planners("snamo:nope=1")
    jobs = [
        j
        for j in jobs_for(scen, "snamo:opening_filter=false", "0")
        if not Path(j.scenario_path).name.startswith("z_")
    ]
    rows = read_results(run_batch(jobs, tmp_path / "out", workers=1, hooks=()).results_csv).rows
    assert rows and all(r["status"] == "ok" for r in rows)
    assert {r["planner"] for r in rows} == {"snamo:opening_filter=false"}
    assert all(r["opening_filter"] is False for r in rows)


# --------------------------------------------------------------------------- faults on record


def test_worker_killed_mid_job_is_rerun_and_recorded(scen: Path, tmp_path: Path) -> None:
    """A worker that dies mid-job (once): its job runs again, alone, and finishes ok;
    its row and the stats say so (the other job too, if it was in flight then)."""
    (scen / "c.yaml").unlink()
    a, b = jobs_for(scen, planners="snamo", seeds="0")
    marks = tmp_path / "marks"
    marks.mkdir()
    hooks = (("slow", "tiny-a"), ("crash_once", "tiny-b"), ("marker_dir", str(marks)))
    res = run_batch([a, b], tmp_path / "out", workers=2, hooks=hooks)
    assert res.stats.by_status == {"ok": 2}
    rows = by_job(read_results(res.results_csv).rows)
    retries = {k: rs[0]["retries"] for k, rs in rows.items()}
    assert retries[b.key] == 1 and retries[a.key] in (0, 1)  # a: in flight then, or done
    assert res.stats.worker_deaths == 1 and res.stats.retried == sum(retries.values())
    assert len(list(marks.iterdir())) == 1  # the tiny-b job crashed exactly once

    # a batch without faults records 0 retries
    clean = run_batch([a], tmp_path / "clean", workers=1, hooks=())
    assert [r["retries"] for r in read_results(clean.results_csv).rows] == [0, 0]
    assert clean.stats.worker_deaths == 0 and clean.stats.retried == 0


def test_cli_batch_summary_says_a_worker_died(scen: Path, tmp_path: Path) -> None:
    import typer

    from snamo.cli import batch_cmd

    app = typer.Typer()
    batch_cmd.register(app)
    (scen / "c.yaml").unlink()
    env = {
        "SNAMO_TEST_SLOW_ON": "tiny-a",
        "SNAMO_TEST_CRASH_ONCE_ON": "tiny-b",
        "SNAMO_TEST_MARKER_DIR": str(tmp_path),
    }
    out = tmp_path / "res"
    r = CliRunner().invoke(
        app, ["batch", str(scen), "-p", "snamo", "-o", str(out), "-j", "2", "-q"], env=env
    )
    assert r.exit_code == 0, r.output
    text = " ".join(r.stdout.split())
    assert "1 time(s) a worker process died mid-job and was replaced" in text
    assert "job(s) were run again (column 'retries' of their rows)" in text


@pytest.mark.parametrize("umask", [0o022, 0o027])
def test_results_csv_mode_follows_the_umask(scen: Path, tmp_path: Path, umask: int) -> None:
    old = os.umask(umask)
    try:
        res = run_batch(jobs_for(scen, "navigation", "0")[:1], tmp_path / "out", hooks=())
    finally:
        os.umask(old)
    assert res.results_csv.stat().st_mode & 0o777 == 0o666 & ~umask
    # a rewrite on resume keeps the file's own mode
    res.results_csv.chmod(0o600)
    with res.results_csv.open("a") as f:
        f.write("torn")  # forces prepare_results to rewrite the file
    run_batch(jobs_for(scen, "navigation", "0")[:1], tmp_path / "out", hooks=())
    assert res.results_csv.stat().st_mode & 0o777 == 0o600


def test_cli_batch_exits_3_when_a_job_failed(scen: Path, tmp_path: Path) -> None:
    import typer

    from snamo.cli import batch_cmd

    app = typer.Typer()
    batch_cmd.register(app)
    (scen / "z_bad.yaml").write_text(BAD, encoding="utf-8")
    out = tmp_path / "res"
    args = ["batch", str(scen), "-p", "navigation", "-o", str(out), "-j", "1", "-q"]
    r = CliRunner().invoke(app, args)
    assert r.exit_code == 3, r.output
    text = " ".join(r.stdout.split())
    assert "ran 4 (1 error, 3 ok)" in text and "exit code 3" in text
    assert len(read_results(out / RESULTS_CSV).jobs) == 4  # the rest ran and is recorded
    # resumed with nothing left to run, the recorded failure still counts
    r = CliRunner().invoke(app, args)
    assert r.exit_code == 3 and "1 job(s) recorded error/timeout/crashed" in " ".join(
        r.stdout.split()
    )
    (scen / "z_bad.yaml").unlink()
    r = CliRunner().invoke(app, args)
    assert r.exit_code == 0, r.output


def test_dask_address_checked_when_every_job_is_done(
    scen: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    pytest.importorskip("distributed")
    from snamo.batch import backends

    jobs = jobs_for(scen, "navigation", "0")[:1]
    run_batch(jobs, tmp_path / "out", workers=1, hooks=())
    monkeypatch.setattr(backends, "DASK_CONNECT_TIMEOUT", "1s")
    with pytest.raises(BatchError, match=r"--dask tcp://127\.0\.0\.1:9: cannot reach"):
        run_batch(jobs, tmp_path / "out", dask="tcp://127.0.0.1:9", hooks=())


# --------------------------------------------------------------------------- no process left


def _marked(marker: str) -> list[int]:
    """Pids of the live processes whose environment holds ``SNAMO_TEST_PROC=marker``."""
    needle = f"SNAMO_TEST_PROC={marker}".encode()
    pids = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            env = (d / "environ").read_bytes()
            state = (d / "stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if needle in env.split(b"\0") and state != "Z":
            pids.append(int(d.name))
    return pids


def _wait_none_left(marker: str, seconds: float = 30.0) -> list[int]:
    deadline = time.monotonic() + seconds
    left = _marked(marker)
    while left and time.monotonic() < deadline:
        time.sleep(0.1)
        left = _marked(marker)
    return left


@pytest.mark.skipif(not Path("/proc/self/environ").exists(), reason="needs /proc")
def test_sigkilled_batch_leaves_no_worker_and_normal_exit_no_process(
    scen: Path, tmp_path: Path
) -> None:
    script = tmp_path / "cli.py"
    script.write_text(CLI_SCRIPT)
    marker = f"{os.getpid()}-{time.monotonic_ns()}"
    env = dict(os.environ, SNAMO_TEST_SLOW_ON="tiny-a,tiny-b,tiny-c", SNAMO_TEST_PROC=marker)
    out = tmp_path / "out"
    cmd = [sys.executable, str(script), "batch", str(scen), "-s", "0-3", "-o", str(out), "-j", "2"]
    proc = subprocess.Popen(
        [*cmd, "-q"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    try:
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and len(_marked(marker)) < 4:  # batch, server, 2
            time.sleep(0.05)
        assert len(_marked(marker)) >= 4, "the workers did not start"
    finally:
        proc.kill()  # SIGKILL the batch process alone (not its process group)
        proc.wait()
    assert _wait_none_left(marker) == []

    # a batch that ends normally leaves nothing either (the forkserver included)
    env2 = dict(os.environ, SNAMO_TEST_PROC=marker + "-2")
    done = subprocess.run(
        [
            sys.executable,
            str(script),
            "batch",
            str(scen / "c.yaml"),
            "-o",
            str(tmp_path / "o2"),
            "-q",
        ],
        env=env2,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert _wait_none_left(marker + "-2", 10.0) == []
