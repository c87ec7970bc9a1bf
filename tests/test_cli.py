"""The command line as a user meets it: --version, help, output-path mistakes, the shared
loading options, messages, and what a command imports."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from typer.main import get_command
from typer.testing import CliRunner

from snamo import __version__
from snamo.cli.main import app

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
runner = CliRunner()


def _env(**extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "SNAMO_DEBUG"}
    env.update(extra)
    return env


def _snamo(*args: str, **env: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "snamo", *args],
        capture_output=True,
        text=True,
        timeout=300,
        env=_env(**env),
    )


# --------------------------------------------------------------------------- version, help


def test_version_prints_the_version() -> None:
    p = _snamo("--version")
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == f"snamo {__version__}"


def _commands() -> dict[str, object]:
    group = get_command(app)
    return dict(group.commands)  # type: ignore[attr-defined]


def test_every_option_of_every_command_has_help() -> None:
    missing = [
        f"{name} {p.opts[0]}"
        for name, cmd in _commands().items()
        for p in cmd.params  # type: ignore[attr-defined]
        if getattr(p, "opts", None) and p.opts[0].startswith("--") and not (p.help or "").strip()
    ]
    assert missing == []


@pytest.mark.parametrize("name", sorted(_commands()))
def test_help_has_clean_metavars(name: str) -> None:
    r = runner.invoke(app, [name, "--help"], env={"COLUMNS": "100"}, terminal_width=100)
    assert r.exit_code == 0, r.output
    assert "<bool>" not in r.output and "<list[" not in r.output
    assert "--help" in r.output


def test_root_help_and_loading_options_are_shared() -> None:
    r = runner.invoke(app, ["--help"])
    assert r.exit_code == 0 and "<bool>" not in r.output and "--version" in r.output
    loaders = ("validate", "show", "convert", "run", "compare")
    for name in loaders:
        opts = {o for p in _commands()[name].params for o in p.opts}  # type: ignore[attr-defined]
        assert {"--goal", "--repair-start", "--convexify"} <= opts, name


# --------------------------------------------------------------------------- loading options


def test_validate_takes_goal_for_a_2019_world_and_repair_start() -> None:
    world = DATA / "snamo-sim-2019" / "03.yaml"
    r = runner.invoke(app, ["validate", str(world)])
    assert r.exit_code == 2 and "--goal" in r.stderr
    r = runner.invoke(app, ["validate", str(world), "--goal", "2,0,0", "--goal", "2,2"])
    assert r.exit_code == 0, r.output
    assert "2: (2.000, 0.000, 0.0°) -> (2.000, 2.000, 0.0°)" in " ".join(r.stdout.split())

    svg = DATA / "namosim" / "robot_starts_in_collision.svg"
    assert runner.invoke(app, ["validate", str(svg)]).exit_code == 2
    r = runner.invoke(app, ["validate", str(svg), "--repair-start"])
    assert r.exit_code == 0, r.output
    assert "repair_start" in r.stderr and "valid" in r.stdout


def test_default_scenario_with_goal_option() -> None:
    r = runner.invoke(app, ["validate", "--goal", "1,-2.5"])
    assert r.exit_code == 0, r.output
    out = " ".join(r.stdout.split())
    assert "goals 1: (1.000, -2.500, 0.0°)" in out and "source (in memory)" in out
    r = runner.invoke(app, ["validate", "--goal", "1;2"])
    assert r.exit_code == 2 and "--goal '1;2'" in r.stderr


def test_missing_file_message(tmp_path: Path) -> None:
    r = runner.invoke(app, ["validate", str(tmp_path / "nope.yaml")])
    assert r.exit_code == 2
    assert f"error: {tmp_path / 'nope.yaml'}: no such file" in " ".join(r.stderr.split())
    assert "problem found" not in r.stderr


# --------------------------------------------------------------------------- output paths


def _read_only_dir(tmp_path: Path) -> Path:
    """A folder this process cannot write in (chmod, or /sys when running as root)."""
    d = tmp_path / "ro"
    d.mkdir()
    d.chmod(0o555)
    for cand in (d, Path("/sys")):
        try:
            (cand / "probe").touch()
        except OSError:
            return cand
        (cand / "probe").unlink()
    pytest.skip("no read-only folder available")


def _cases(tmp_path: Path) -> list[tuple[list[str], str]]:
    """(arguments, path the message must name) for output-path mistakes of every writer."""
    a_file = tmp_path / "a_file.txt"
    a_file.write_text("x")
    missing = tmp_path / "missing"
    (tmp_path / "d.png").mkdir()
    (tmp_path / "d.gif").mkdir()
    (tmp_path / "d.yaml").mkdir()
    scen = ROOT / "examples" / "two_rooms.yaml"
    res = tmp_path / "res"
    res.mkdir()
    (res / "results.csv").write_text("job_key\n")
    ro = _read_only_dir(tmp_path)
    return [
        (["show", "-o", str(missing / "w.png")], str(missing / "w.png")),
        (["show", "-o", str(tmp_path / "d.png")], str(tmp_path / "d.png")),
        (["show", "-o", str(ro / "w.png")], str(ro / "w.png")),
        (["run", "-q", "-o", str(a_file)], str(a_file)),
        (["run", "-q", "-o", str(ro / "out")], str(ro / "out")),
        (["run", "-q", "-o", str(tmp_path / "o"), "--png", str(missing / "f.png")], "missing"),
        (["run", "-q", "-o", str(tmp_path / "o"), "--gif", str(tmp_path / "d.gif")], "d.gif"),
        (["run", "-q", "-o", str(tmp_path / "o"), "--mcap", str(ro / "r.mcap")], "r.mcap"),
        (["compare", "-q", "-o", str(a_file)], str(a_file)),
        (["compare", "-q", "-o", str(tmp_path / "o"), "--png", str(missing / "c.png")], "c.png"),
        (["convert", str(scen), "-o", str(missing / "x.yaml")], str(missing / "x.yaml")),
        (["convert", str(scen), "-o", str(tmp_path / "d.yaml")], str(tmp_path / "d.yaml")),
        (["generate", "-o", str(a_file)], str(a_file)),
        (["generate", "-o", str(ro / "worlds")], str(ro / "worlds")),
        (["batch", str(scen), "-o", str(a_file), "-q"], str(a_file)),
        (["summarize", str(res), "-o", str(a_file)], str(a_file)),
    ]


def test_output_path_mistakes_exit_2_naming_the_path(tmp_path: Path) -> None:
    for args, named in _cases(tmp_path):
        r = runner.invoke(app, args)
        err = " ".join(r.stderr.split())
        assert r.exit_code == 2, (args, r.output)
        assert named in err and "internal error" not in err, (args, err)


def test_report_path_taken_by_a_folder_exits_2(tmp_path: Path) -> None:
    """A mistake found only when writing (report.json is a folder) is exit 2 too."""
    out = tmp_path / "out"
    (out / "report.json").mkdir(parents=True)
    r = runner.invoke(app, ["run", "-q", "-o", str(out)])
    assert r.exit_code == 2, r.output
    assert "report.json" in r.stderr and "internal error" not in r.stderr


# --------------------------------------------------------------------------- imports


PROBE = """\
import atexit, sys
HEAVY = ("numpy", "shapely", "pydantic", "numba", "scipy.ndimage", "matplotlib",
         "rosbags", "rich", "yaml")
atexit.register(lambda: print("LOADED", *[m for m in HEAVY if m in sys.modules], file=sys.stderr))
sys.argv = ["snamo", *sys.argv[1:]]
from snamo.cli.main import main
main()
"""


def _loaded(tmp_path: Path, *args: str) -> set[str]:
    script = tmp_path / "probe.py"
    script.write_text(PROBE)
    p = subprocess.run(
        [sys.executable, str(script), *args],
        capture_output=True,
        text=True,
        timeout=300,
        env=_env(),
        cwd=tmp_path,
    )
    assert p.returncode == 0, p.stderr
    line = [ln for ln in p.stderr.splitlines() if ln.startswith("LOADED")][-1]
    return set(line.split()[1:])


def test_commands_import_only_what_they_use(tmp_path: Path) -> None:
    assert _loaded(tmp_path, "--version") == set()
    assert _loaded(tmp_path, "--help") <= {"rich"}
    validate = _loaded(tmp_path, "validate")
    assert not validate & {"numba", "scipy.ndimage", "matplotlib", "rosbags"}
    run = _loaded(tmp_path, "run", "-q", "-o", str(tmp_path / "out"))
    assert "numba" in run
    assert not run & {"scipy.ndimage", "matplotlib", "rosbags", "rich"}


def test_import_snamo_is_light() -> None:
    code = (
        "import sys, snamo; print(sorted(m for m in ('numpy', 'shapely', 'pydantic') "
        "if m in sys.modules)); print(snamo.Pose.__name__, snamo.load_scenario.__name__)"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split("\n")[:2] == ["[]", "Pose load_scenario"]
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        import snamo

        _ = snamo.nope  # type: ignore[attr-defined]


def test_the_report_times_the_whole_run_each_part_named(tmp_path: Path) -> None:
    """report.json's timings_s name every part of the process and add up to wall_time_s
    (docs/report.md); a run from Python names its own parts the same way."""
    import json

    from snamo import load_scenario
    from snamo.sim import run_scenario

    r = runner.invoke(app, ["run", "-q", "-o", str(tmp_path / "o")])
    assert r.exit_code == 0, r.output
    rep = json.loads((tmp_path / "o" / "report.json").read_text())
    parts = rep["timings_s"]
    named = ("start_up", "load", "warm_up", "sensors", "planning", "sensing", "safety",
             "validity", "diagnosis", "outputs", "other")  # fmt: skip
    assert tuple(parts) == named and all(v >= 0.0 for v in parts.values())
    assert abs(sum(parts.values()) - rep["wall_time_s"]) < 1e-6
    assert parts["planning"] > 0.0 and parts["load"] > 0.0
    assert parts["start_up"] == 0.0  # in-process (CliRunner): no start-up of its own
    r = _snamo("run", "-q", "-o", str(tmp_path / "p"))
    assert r.returncode == 0, r.stderr
    rep = json.loads((tmp_path / "p" / "report.json").read_text())
    assert rep["timings_s"]["start_up"] > 0.0  # the snamo program: interpreter and imports
    assert abs(sum(rep["timings_s"].values()) - rep["wall_time_s"]) < 1e-6
    py = run_scenario(load_scenario(), "snamo").report
    assert set(py.timings) == set(named) - {"start_up", "load", "outputs"}
    assert abs(sum(py.timings.values()) - py.wall_time_s) < 1e-6
