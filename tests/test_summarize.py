"""``snamo summarize``: statistics of a hand-made results table, summary.json and plots."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import typer
from PIL import Image
from typer.testing import CliRunner

from snamo.batch.results import RESULTS_CSV, load_rows, read_results
from snamo.batch.summary import PLOTS, plot_figures, plot_kind, summarize, write_plots
from snamo.cli import batch_cmd

# A hand-made table with a subset of the columns (the others read as missing).
# namo: a1 ok (2 goals, both reached), a2 ok (1 goal, not reached), a3 timeout (2 goals);
# snamo: b1 ok (2 reached), b2 crashed (goal count unknown), b3 ok (1 reached).
HEADER = (
    "job_key,scenario_path,planner,seed,goal_index,job_rows,status,error,push_cost,"
    "obstacles,goals,world_area_m2,reached,transit_length,push_length,taboo_intrusions,"
    "planning_time_s"
)
ROWS = """\
a1,s/one.yaml,namo,0,0,2,ok,,2.0,2,2,10.0,true,2.0,1.0,1,0.1
a1,s/one.yaml,namo,0,1,2,ok,,2.0,2,2,10.0,true,3.0,0.0,1,0.2
a2,s/two.yaml,namo,0,0,1,ok,,2.0,4,1,20.0,false,1.0,0.5,0,0.5
a3,s/three.yaml,namo,0,,1,timeout,exceeded --job-timeout 1 s,2.0,4,2,20.0,,,,,
b1,s/one.yaml,snamo,0,0,2,ok,,2.0,2,2,10.0,true,2.0,1.0,0,1.0
b1,s/one.yaml,snamo,0,1,2,ok,,2.0,2,2,10.0,true,1.0,2.0,0,1.0
b2,s/four.yaml,snamo,0,,1,crashed,the worker process died,,,,,,,,,
b3,s/two.yaml,snamo,0,0,1,ok,,2.0,4,1,20.0,true,6.0,0.0,0,4.0
"""


@pytest.fixture
def results(tmp_path: Path) -> Path:
    d = tmp_path / "res"
    d.mkdir()
    (d / RESULTS_CSV).write_text(HEADER + "\n" + ROWS, encoding="utf-8")
    return d


def test_statistics_of_a_hand_made_table(results: Path) -> None:
    s = summarize(load_rows(results))
    assert list(s["planners"]) == ["namo", "snamo"] and s["jobs"] == 6
    a, b = s["planners"]["namo"], s["planners"]["snamo"]

    assert a["jobs"] == 3 and a["status"] == {"ok": 2, "error": 0, "timeout": 1, "crashed": 0}
    assert (a["goals"], a["reached"]) == (5, 2)  # the timed-out job's 2 goals count
    assert a["success_rate"] == pytest.approx(0.4)
    assert a["path_cost"] == pytest.approx({"mean": 3.5, "median": 3.5})  # 2+2*1, 3+0
    assert a["push_length"] == pytest.approx({"mean": 0.5, "median": 0.5})
    # a1 ends both goals with the same box in a taboo zone: one intrusion (its last goal's)
    assert a["taboo_intrusions"]["total"] == 1
    assert a["taboo_intrusions"]["per_job"] == pytest.approx(0.5)
    # per-job planning time: a1 = 0.1 + 0.2, a2 = 0.5
    assert a["planning_time_s"] == pytest.approx({"p50": 0.4, "p90": 0.48, "p99": 0.498})

    assert b["status"] == {"ok": 2, "error": 0, "timeout": 0, "crashed": 1}
    assert (b["goals"], b["reached"], b["jobs_with_unknown_goal_count"]) == (3, 3, 1)
    assert b["success_rate"] == pytest.approx(1.0)
    assert b["path_cost"] == pytest.approx({"mean": 5.0, "median": 5.0})  # 4, 5, 6
    assert b["push_length"] == pytest.approx({"mean": 1.0, "median": 1.0})
    assert b["taboo_intrusions"]["total"] == 0
    assert b["planning_time_s"] == pytest.approx({"p50": 3.0, "p90": 3.8, "p99": 3.98})

    by = {p: {d["obstacles"]: d["success_rate"] for d in v} for p, v in s["by_obstacles"].items()}
    assert by == {"namo": {2: 1.0, 4: 0.0}, "snamo": {2: 1.0, 4: 1.0}}


def test_row_order_does_not_matter(results: Path, tmp_path: Path) -> None:
    other = tmp_path / "reversed.csv"
    other.write_text(HEADER + "\n" + "".join(reversed(ROWS.splitlines(True))), encoding="utf-8")
    assert summarize(load_rows(other)) == summarize(load_rows(results))


def test_torn_and_incomplete_jobs_are_ignored(results: Path) -> None:
    path = results / RESULTS_CSV
    # b1 loses a row (killed between its two rows) and a torn half line follows
    text = path.read_text().replace(
        "b1,s/one.yaml,snamo,0,1,2,ok,,2.0,2,2,10.0,true,1.0,2.0,0,1.0\n", ""
    )
    path.write_text(text + "b9,s/x.yaml,snamo,0,0,1,o")
    res = read_results(path)
    assert res.torn_tail and set(res.jobs) == {"a1", "a2", "a3", "b2", "b3"}
    assert summarize(res.rows)["planners"]["snamo"]["jobs"] == 2


def test_older_column_set_is_rewritten_on_resume(results: Path) -> None:
    from snamo.batch.results import COLUMN_NAMES, prepare_results

    path = results / RESULTS_CSV
    before = read_results(path)
    assert not before.clean  # a subset of the columns
    after = prepare_results(path)
    assert path.read_text().splitlines()[0].split(",") == list(COLUMN_NAMES)
    assert after.jobs == before.jobs and read_results(path).rows == before.rows


def _ink(path: Path) -> tuple[float, int]:
    """Share of non-white pixels, and pixels of matplotlib's first colour (C0 blue)."""
    a = np.asarray(Image.open(path).convert("RGB")).astype(int)
    ink = float((a.sum(axis=2) < 740).mean())
    c0 = np.abs(a - np.array([31, 119, 180])).sum(axis=2) < 40
    return ink, int(c0.sum())


def test_plots_exist_and_are_not_blank(results: Path, tmp_path: Path) -> None:
    paths = write_plots(load_rows(results), tmp_path / "plots")
    assert [p.name for p in paths] == list(PLOTS)
    for p in paths:
        with Image.open(p) as im:
            assert im.format == "PNG" and im.size[0] >= 400
        ink, c0 = _ink(p)
        assert ink > 0.02, p.name  # axes, labels and data
        assert c0 > 30, p.name  # the first planner's markers or line


def test_cli_summarize_prints_and_writes(results: Path, tmp_path: Path) -> None:
    app = typer.Typer()
    batch_cmd.register(app)
    out = tmp_path / "summary"
    r = CliRunner().invoke(app, ["summarize", str(results), "--out", str(out)])
    assert r.exit_code == 0, r.output
    text = " ".join(r.stdout.split())
    for frag in ("40.0% (2/5)", "100.0% (3/3)", "3.50 / 3.50", "5.00 / 5.00", "1 / 0.50"):
        assert frag in text, frag
    assert "0.400 / 0.480 / 0.498" in text
    data = json.loads((out / "summary.json").read_text())
    assert data["schema"] == "snamo-batch-summary/1"
    assert data["planners"]["namo"]["success_rate"] == pytest.approx(0.4)
    assert data["plots"] == list(PLOTS) and all((out / p).is_file() for p in PLOTS)
    assert "path_cost" in data["definitions"]


# One world size: every job has 6 obstacles and 36 m² (namo: two jobs, snamo: one).
ONE_SIZE = """\
c1,s/a.yaml,namo,0,0,1,ok,,2.0,6,1,36.0,true,2.0,1.0,0,0.2
c2,s/b.yaml,namo,0,0,1,ok,,2.0,6,1,36.0,false,1.0,0.0,0,0.3
d1,s/a.yaml,snamo,0,0,1,ok,,2.0,6,1,36.0,true,2.0,1.0,0,0.25
"""


def _table(tmp_path: Path, body: str) -> list:
    path = tmp_path / "one.csv"
    path.write_text(HEADER + "\n" + body, encoding="utf-8")
    return load_rows(path)


def _drawn_labels(ax) -> list[str]:
    """Labels of the lines that show at least one point."""
    return [
        ln.get_label()
        for ln in ax.get_lines()
        if not ln.get_label().startswith("_") and np.isfinite(np.asarray(ln.get_ydata())).any()
    ]


def test_one_world_size_gives_bars_and_strips(tmp_path: Path) -> None:
    from snamo.batch.summary import _group_jobs

    rows = _table(tmp_path, ONE_SIZE)
    assert plot_kind(_group_jobs(rows), "obstacles") == "bars"
    figs = plot_figures(rows)
    assert list(figs) == list(PLOTS)
    success = figs[PLOTS[0]].axes[0]
    bars = [b for c in success.containers for b in c]
    assert [round(b.get_height(), 3) for b in bars] == [0.5, 1.0]  # namo 1/2, snamo 1/1
    assert [t.get_text() for t in success.get_xticklabels()] == ["namo", "snamo"]
    assert "6 obstacles" in success.get_title()
    for name in PLOTS[1:]:
        ax = figs[name].axes[0]
        assert ax.get_xscale() == "linear" and ax.get_yscale() == "linear"  # 0.2..0.3 s
        assert [t.get_text() for t in ax.get_xticklabels()] == ["namo", "snamo"]
        legend = ax.get_legend()
        assert legend is not None
        assert [t.get_text() for t in legend.get_texts()] == _drawn_labels(ax) == ["median"]
        assert "line" not in ax.get_title()


def test_one_job_has_no_log_axis_and_no_undrawn_line(tmp_path: Path) -> None:
    rows = _table(tmp_path, ONE_SIZE.splitlines(True)[2])
    for fig in plot_figures(rows).values():
        ax = fig.axes[0]
        assert ax.get_xscale() == "linear" and ax.get_yscale() == "linear"
        legend = ax.get_legend()
        texts = [t.get_text() for t in legend.get_texts()] if legend else []
        assert texts == _drawn_labels(ax)


def test_several_sizes_give_lines_over_size(results: Path) -> None:
    from snamo.batch.summary import _group_jobs

    rows = load_rows(results)
    assert plot_kind(_group_jobs(rows), "obstacles") == "lines"
    figs = plot_figures(rows)
    success = figs[PLOTS[0]].axes[0]
    assert not success.containers and _drawn_labels(success) == ["namo", "snamo"]
    xs = sorted({x for ln in success.get_lines() for x in ln.get_xdata()})
    assert xs == [2, 4]
    t = figs[PLOTS[1]].axes[0]
    assert "(line: median)" in t.get_title()
    # namo's per-job times 0.3 and 0.5 s, snamo's 2 and 4 s: more than a decade, a log axis
    assert t.get_yscale() == "log"
    labels = [x.get_text() for x in t.get_legend().get_texts()]
    assert labels == _drawn_labels(t) == ["namo: median", "snamo: median"]
    size = figs[PLOTS[2]].axes[0]
    assert size.get_xscale() == "linear"  # 10 and 20 m²: not a decade
