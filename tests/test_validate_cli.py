"""``snamo validate``: summary on success, one-paragraph error and exit 2 on bad input."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from typer.testing import CliRunner

from snamo.cli.main import app

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
BAD = """\
format: snamo/1
name: bad
resolution: -0.1
world:
  walls: []
  obstacles:
    - {id: b, class: box, polygn: [[0, 0], [1, 0], [1, 1]]}
robot:
  radius: 0.5
  start: [5, 5, 0]
  goals: [[6, 6, 0]]
"""

runner = CliRunner()


def test_validate_default() -> None:
    r = runner.invoke(app, ["validate"])
    assert r.exit_code == 0, r.output
    out = " ".join(r.stdout.split())  # the table wraps long rows
    for frag in (
        "two-rooms",
        "two_rooms.yaml",
        "5.4 m x 7.4 m",
        "54 x 74 cells at 0.1 m",
        "(box: 2)",
        "white-listed movable 2",
        "push-only 2",
        "physically unmovable 0",
        "taboo zones 3",
        "radius 0.5 m",
        "geometric 0–2.4 m, 100°",
        "(2.000, 0.000, 0.0°) -> (2.000, 2.000, 0.0°)",
        "push_cost 1",
    ):
        assert frag in out, (frag, out)


def test_validate_observation_example() -> None:
    r = runner.invoke(app, ["validate", str(EXAMPLES / "observation.yaml")])
    assert r.exit_code == 0, r.output
    out = " ".join(r.stdout.split())
    assert "cardboard_box: 1, concrete_box: 1" in out
    assert "physically unmovable 1" in out
    assert "semantic 0.7–2 m, 100°" in out
    assert "movable classes [cardboard_box]" in out


def test_validate_bad_file(tmp_path: Path) -> None:
    f = tmp_path / "bad.yaml"
    f.write_text(BAD)
    r = runner.invoke(app, ["validate", str(f)])
    assert r.exit_code == 2
    assert r.stdout == ""
    err = " ".join(r.stderr.split())
    assert "bad.yaml: 3 problems found" in err
    assert "line 3, resolution: resolution must be positive" in err
    assert "line 7, world.obstacles[0].polygn: unknown key 'polygn'" in err
    assert "did you mean 'polygon'" in err
    assert "Traceback" not in r.output


def test_validate_missing_file(tmp_path: Path) -> None:
    r = runner.invoke(app, ["validate", str(tmp_path / "nope.yaml")])
    assert r.exit_code == 2
    assert "nope.yaml: no such file" in " ".join(r.stderr.split())


def test_validate_subprocess_exit_code(tmp_path: Path) -> None:
    f = tmp_path / "bad.yaml"
    f.write_text(BAD)
    env = {k: v for k, v in os.environ.items() if k != "SNAMO_DEBUG"}
    p = subprocess.run(
        [sys.executable, "-m", "snamo", "validate", str(f)],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stdout + p.stderr
    assert "bad.yaml" in p.stderr and "problems found" in p.stderr
