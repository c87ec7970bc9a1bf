"""Start-up work: the kernel groups a run warms up, without numba's scipy BLAS probe."""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import pytest

from snamo.grid.warmup import GROUPS, groups_for, warm_up
from snamo.importers import load_scenario

PROBE = """\
from snamo.grid import kernels
from snamo.grid.warmup import warm_up, warmed
warm_up({groups!r})
names = ("astar_kernel", "dijkstra_kernel", "_inflated_polygon_mask",
         "_points_polygon_distance", "_polygon_in_sector_many", "_bearing_span_many")
print(sorted(warmed()), *[n for n in names if getattr(kernels, n).signatures])
"""


def _loaded(groups: list[str]) -> list[str]:
    p = subprocess.run(
        [sys.executable, "-c", PROBE.format(groups=groups)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert p.returncode == 0, p.stderr
    return p.stdout.split()


def test_warm_up_loads_only_the_groups_asked_for() -> None:
    out = _loaded(["search", "raster"])
    assert "_inflated_polygon_mask" in out and "astar_kernel" in out
    assert "_polygon_in_sector_many" not in out and "_points_polygon_distance" not in out
    assert "_polygon_in_sector_many" in _loaded(["sensor"])


def test_groups_for_a_scenario() -> None:
    s = load_scenario()
    assert s.robot.knows == "walls" and groups_for(s) == GROUPS
    s.robots = (dataclasses.replace(s.robot, knows="everything"),)
    assert "sensor" not in groups_for(s) and {"search", "raster"} <= set(groups_for(s))
    with pytest.raises(ValueError, match="unknown kernel group 'gpu'"):
        warm_up(["gpu"])


def test_warm_up_skips_the_scipy_blas_probe_and_leaves_dot_working() -> None:
    code = (
        "import sys, numba, numpy as np\n"
        "from snamo.grid.warmup import warm_up\n"
        "warm_up()\n"
        "print('scipy.linalg' in sys.modules)\n"
        "f = numba.njit(lambda a, b: np.dot(a, b))\n"
        "print(f(np.ones(3), np.ones(3)))\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split() == ["False", "3.0"]
