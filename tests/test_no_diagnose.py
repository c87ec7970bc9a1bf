"""``--no-diagnose`` (``snamo run``, ``compare``, ``batch``): a goal not reached keeps a
null failure class and no check in the true world runs; the default still classifies."""

from __future__ import annotations

import csv
import json
from pathlib import Path

from typer.testing import CliRunner

from snamo.batch.jobs import JobSettings
from snamo.cli.main import app
from snamo.geometry import Pose
from snamo.scenario.write import save_scenario
from snamo.world.world import Wall
from worlds import make_scenario, rect

runner = CliRunner()


def _walled(tmp_path: Path) -> Path:
    """A goal behind a wall: diagnosed ``unreachable``."""
    walls = [Wall("split", rect(5.0, 0.0, 5.2, 6.0))]
    s = make_scenario((12.0, 6.0), walls, start=Pose(2.0, 3.0, 0.0), goals=(Pose(9.0, 3.0, 0.0),))
    path = tmp_path / "walled.yaml"
    save_scenario(s, path)
    return path


def _goal(out: Path) -> dict[str, object]:
    report = json.loads((out / "report.json").read_text())
    return report["goals"][0]


def test_run_without_diagnosis_leaves_the_failure_class_null(tmp_path: Path) -> None:
    world = _walled(tmp_path)
    for flag, cls in (("--diagnose", "unreachable"), ("--no-diagnose", None)):
        out = tmp_path / flag
        r = runner.invoke(app, ["run", str(world), "-p", "snamo", "-o", str(out), "-q", flag])
        assert r.exit_code == 0, r.output
        g = _goal(out)
        assert g["reached"] is False
        assert g["failure_class"] == cls
        assert (g["diagnosis"] is None) == (cls is None)
        options = json.loads((out / "report.json").read_text())["options"]
        assert options.get("diagnose", True) is (cls is not None)


def test_batch_without_diagnosis_has_its_own_column_and_key(tmp_path: Path) -> None:
    world = _walled(tmp_path)
    rows = {}
    for flag in ("--diagnose", "--no-diagnose"):
        out = tmp_path / flag
        r = runner.invoke(app, ["batch", str(world), "-p", "namo", "-o", str(out), "-q", flag])
        assert r.exit_code == 0, r.output
        with (out / "results.csv").open() as f:
            rows[flag] = [row for row in csv.DictReader(f) if row["goal_index"]]
    assert [r["failure_class"] for r in rows["--diagnose"]] == ["unreachable"]
    assert [r["failure_class"] for r in rows["--no-diagnose"]] == [""]
    assert rows["--diagnose"][0]["diagnose"] == "true"
    assert rows["--no-diagnose"][0]["diagnose"] == "false"
    assert rows["--diagnose"][0]["job_key"] != rows["--no-diagnose"][0]["job_key"]
    # the default keeps the keys of batches run before the option existed
    assert "diagnose" not in JobSettings.make().as_dict()


def test_summary_groups_undiagnosed_rows_apart() -> None:
    from snamo.batch.summary import group_label

    assert group_label({"planner": "snamo", "diagnose": False}) == "snamo +no-diagnose"
    assert group_label({"planner": "snamo", "diagnose": True}) == "snamo"
    assert group_label({"planner": "snamo"}) == "snamo"  # rows of older batches
