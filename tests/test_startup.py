"""Start-up work: the warm-up loads the families asked for, says when it compiles, and
skips numba's scipy BLAS probe."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from snamo.cli.main import COMMANDS
from snamo.sim.warmup import Step, warm_up

PROBE = """\
import json
from snamo.grid.kernels import polygon, search
from snamo.sim.warmup import warm_up, warmed
warm_up({families!r})
print(json.dumps([sorted(warmed()), [k for k in ("astar_kernel", "dijkstra_kernel")
      if getattr(search, k).signatures], [k for k in polygon.SIGNATURES
      if getattr(polygon, k).signatures]]))
"""


def _run(code: str, env: dict[str, str] | None = None) -> str:
    p = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=600, env=env
    )
    assert p.returncode == 0, p.stderr
    return p.stdout


def test_warm_up_loads_only_the_families_asked_for() -> None:
    fams, search, polygon = json.loads(_run(PROBE.format(families=["search"])))
    assert fams == ["search"] and search == ["astar_kernel", "dijkstra_kernel"] and not polygon
    fams, search, polygon = json.loads(_run(PROBE.format(families=["polygon", "bounds"])))
    assert fams == ["bounds", "polygon"] and not search
    assert "_polygon_in_sector_many" in polygon and "_inflated_polygon_mask" in polygon


def test_an_unknown_family_is_refused() -> None:
    with pytest.raises(ValueError, match="unknown kernel family 'gpu'"):
        warm_up(["gpu"])


COMPILE = """\
import json
from snamo.sim.warmup import warm_up
steps = []
warm_up(["bounds"], progress=steps.append)
print(json.dumps([[s.kernel, s.index, s.total, s.compiling] for s in steps]))
"""


def test_progress_says_compiling_on_an_empty_cache_only(tmp_path) -> None:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    cold = json.loads(_run(COMPILE, env))
    warm = json.loads(_run(COMPILE, env))
    names = ["window_min_at", "window_min_kernel", "action_bounds_kernel"]
    assert [s[0] for s in cold] == names and [s[1:3] for s in cold] == [[1, 3], [2, 3], [3, 3]]
    assert all(s[3] for s in cold)  # nothing cached: compiling, from the first kernel on
    assert not any(s[3] for s in warm)  # all loaded from the cache written by the first


def test_the_cli_progress_line_says_once_that_it_compiles(monkeypatch, capsys) -> None:
    from snamo.cli import run_cmd
    from snamo.sim import warmup

    def fake(families=(), progress=None):
        for i, c in enumerate((False, True, True), 1):
            progress(Step("search", f"k{i}", i, 3, c))

    monkeypatch.setattr(warmup, "warm_up", fake)
    run_cmd.warm_up_kernels(show_progress=True)
    err = capsys.readouterr().err
    assert err.count("compiling the grid kernels, once for this installation") == 1


def test_warm_up_skips_the_scipy_blas_probe_and_leaves_dot_working() -> None:
    code = (
        "import sys, numba, numpy as np\n"
        "from snamo.sim.warmup import warm_up\n"
        "warm_up()\n"
        "print('scipy.linalg' in sys.modules)\n"
        "f = numba.njit(lambda a, b: np.dot(a, b))\n"
        "print(f(np.ones(3), np.ones(3)))\n"
    )
    assert _run(code).split() == ["False", "3.0"]


def test_numba_and_its_first_load_skip_scipy_and_cffi_which_import_later_as_usual() -> None:
    code = (
        "import sys\n"
        "from snamo.grid.kernels import search\n"
        "print('scipy' in sys.modules)\n"
        "from snamo.sim.warmup import warm_up\n"
        "warm_up(['search'])\n"
        "print('scipy' in sys.modules, 'cffi' in sys.modules)\n"
        "import cffi, scipy.ndimage\n"
        "print(cffi.FFI().sizeof('int'), scipy.ndimage.__name__)\n"
    )
    assert _run(code).split() == ["False", "False", "False", "4", "scipy.ndimage"]


PROGRAM = """\
import json, sys
from snamo.cli import main
before = set(sys.modules)
app = main.program_app(sys.argv[1:])
names = [c.name or c.callback.__name__ for c in app.registered_commands]
cli = sorted(m for m in set(sys.modules) - before if m.startswith("snamo.cli."))
print(json.dumps([names, cli, main.PROGRAM_ENV]))
"""


@pytest.mark.parametrize(
    ("argv", "commands", "modules"),
    [
        (["validate", "x.yaml"], ["validate"], ["snamo.cli.validate_cmd"]),
        (["compare"], ["run", "compare"], ["snamo.cli.job_size", "snamo.cli.report_view",
                                            "snamo.cli.run_cmd", "snamo.cli.run_live"]),
        (["--help"], list(COMMANDS), None),
        (["valdate"], list(COMMANDS), None),
    ],
)  # fmt: skip
def test_the_program_builds_only_the_command_it_runs(argv, commands, modules) -> None:
    names, cli, env = json.loads(_run(PROGRAM.replace("sys.argv[1:]", repr(argv))))
    assert names == commands
    if modules is not None:
        assert cli == modules
    assert env == {"OPENBLAS_NUM_THREADS": "1"}


def test_a_command_alone_has_the_help_and_errors_of_the_whole_app() -> None:
    from typer.testing import CliRunner

    from snamo.cli.main import app, make_app

    runner = CliRunner()
    for args in (["run", "--help"], ["validate", "--help"], ["run", "--nope"], ["batch"]):
        whole = runner.invoke(app, args)
        alone = runner.invoke(make_app([args[0]]), args)
        assert (alone.exit_code, alone.output) == (whole.exit_code, whole.output), args


def test_the_program_sets_one_blas_thread_unless_told_otherwise(tmp_path) -> None:
    code = (
        "import atexit, os, sys\n"
        "sys.argv = ['snamo', '--version']\n"
        "atexit.register(lambda: print(os.environ['OPENBLAS_NUM_THREADS']))\n"
        "from snamo.cli.main import main\n"
        "main()\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    assert _run(code, env).split()[-1] == "1"
    assert _run(code, {**env, "OPENBLAS_NUM_THREADS": "3"}).split()[-1] == "3"


EXIT = """\
import atexit, os, sys, threading, time
from snamo.cli.main import exit_now

class Torn:
    def __del__(self):
        os.write(1, b"torn down\\n")

KEEP = Torn()  # a module global: freed only by Python's teardown
atexit.register(lambda: print("atexit ran"))
print("buffered", end="")  # flushed on the way out
if sys.argv[1] == "thread":
    def late():
        time.sleep(0.3)
        print("thread done")
    threading.Thread(target=late).start()
if sys.argv[1] == "profiled":
    real_exit = os._exit

    def fast(code):
        os.write(1, b"fast exit\\n")
        real_exit(code)

    os._exit = fast
    sys.setprofile(lambda *a: None)  # as python -m cProfile does, which reports at the end
exit_now(int(sys.argv[2]))
"""


@pytest.mark.parametrize("code", [0, 2])
def test_the_program_exits_without_tearing_python_down_but_runs_atexit(code) -> None:
    p = subprocess.run(
        [sys.executable, "-c", EXIT, "none", str(code)], capture_output=True, text=True, timeout=60
    )
    assert p.returncode == code and p.stdout == "buffered" + "atexit ran\n"


def test_the_program_waits_for_a_thread_and_then_exits_as_python_does() -> None:
    p = subprocess.run(
        [sys.executable, "-c", EXIT, "thread", "3"], capture_output=True, text=True, timeout=60
    )
    assert p.returncode == 3
    assert p.stdout.splitlines() == ["bufferedthread done", "atexit ran", "torn down"]


def test_snamo_exit_codes_and_messages_through_the_fast_exit(tmp_path) -> None:
    def snamo(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [sys.executable, "-m", "snamo", *args],
            capture_output=True, text=True, timeout=300, cwd=tmp_path,
        )  # fmt: skip

    ok = snamo("validate")
    assert ok.returncode == 0 and ok.stdout.startswith("valid scenario two-rooms")
    bad = snamo("validate", "missing.yaml")
    assert bad.returncode == 2 and "missing.yaml" in bad.stderr and not bad.stdout
    assert snamo("--version").stdout == "snamo 0.1.0\n"
    assert snamo("nope").returncode == 2


def test_the_program_exits_as_python_does_under_a_profiler() -> None:
    p = subprocess.run(
        [sys.executable, "-c", EXIT, "profiled", "0"], capture_output=True, text=True, timeout=60
    )
    assert p.returncode == 0 and p.stdout == "bufferedatexit ran\n"  # no "fast exit"
