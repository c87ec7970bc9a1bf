"""Valid but huge jobs: say what they will cost before starting, refuse them above a limit.

A scenario may pass validation and still be far too big to run on a laptop: the
two-room world at ``resolution: 0.0013`` has 23.6 M grid cells, a file may list
10,000 goals. ``snamo run`` and ``snamo compare`` estimate the job right after
loading it (:func:`estimate`), print a line with the estimate when the job is long
(:data:`LONG_PLAN_S`), and refuse it (exit 2, with a suggestion) above the limits the
user can raise: ``--max-cells`` (default :data:`DEFAULT_MAX_CELLS`) and ``--max-goals``
(default :data:`DEFAULT_MAX_GOALS`). docs/format.md, "Limits", documents them.

The estimate is rough by design (a factor of two either way) and comes from
measurements of the two-room world at several resolutions
(``benchmarks/bench_job_size.py``, figures in its docstring): about
:data:`BYTES_PER_CELL` bytes of memory per cell, and a
plan's time proportional to the cells times the push steps across the world (the
push step defaults to the resolution, so a plan grows faster than the cell count).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import TYPE_CHECKING

# no module-level import of numpy (snamo --version/--help must stay light): grid.frame
# is imported where it is used

if TYPE_CHECKING:
    from snamo.scenario.model import Scenario

#: Resident memory per grid cell of a run (grids, fields, search buffers), bytes.
BYTES_PER_CELL = 100
#: Resident memory of a run apart from the grid (Python, numpy, shapely, numba), bytes.
BASE_BYTES = 170 * 1024**2
#: Seconds per (cell x push step across the world) of one plan (two-room world, 2 cores).
SECONDS_PER_CELL_STEP = 3.5e-8
#: A plan's least time in the estimate, seconds (small worlds: overheads dominate).
MIN_PLAN_S = 0.02
#: From this estimated time per plan (or in all), the estimate is printed before the run.
LONG_PLAN_S = 10.0
#: Default limits of ``--max-cells`` and ``--max-goals``.
DEFAULT_MAX_CELLS = 4_000_000
DEFAULT_MAX_GOALS = 1_000


@dataclass(frozen=True)
class JobSize:
    """What a run of a scenario will roughly cost."""

    cells: int
    goals: int
    bytes: int
    seconds_per_plan: float
    time_budget_s: float = math.inf  # the least time budget of a plan call

    @property
    def seconds(self) -> float:
        """The whole run, one plan per goal (re-plans come on top)."""
        return self.seconds_per_plan * self.goals

    def text(self) -> str:
        """``23.6 M cells: about 2.5 GB and 6,700 s per plan; 2 goals``."""
        goals = f"{self.goals:,} goal{'s' if self.goals != 1 else ''}"
        if self.goals > 1:
            goals += f", about {_duration(self.seconds)} in all"
        cut = (
            f" (a plan's time budget of {self.time_budget_s:g} s will cut it short)"
            if self.seconds_per_plan > self.time_budget_s
            else ""
        )
        return (
            f"{_count(self.cells)} cells: about {_size(self.bytes)} and "
            f"{_duration(self.seconds_per_plan)} per plan{cut}; {goals}"
        )


def estimate(s: Scenario) -> JobSize:
    """The rough cost of running ``s`` (see the module docstring)."""
    from snamo.grid.frame import GridFrame

    b = s.world.bounds
    cells = GridFrame.cells_for(b, s.resolution)
    extent = max(b[2] - b[0], b[3] - b[1])
    settings = [s.planner_of(r) for r in s.robots]
    step = min(p.push_step if p.push_step is not None else s.resolution for p in settings)
    budget = min(p.time_budget_s for p in settings)
    steps = max(1.0, extent / max(step, 1e-9))
    goals = sum(len(r.goals) for r in s.robots)
    per_plan = max(MIN_PLAN_S, SECONDS_PER_CELL_STEP * cells * steps)
    return JobSize(cells, goals, BASE_BYTES + BYTES_PER_CELL * cells, per_plan, budget)


def check_job_size(s: Scenario, max_cells: int, max_goals: int) -> tuple[JobSize, str | None]:
    """The estimate and, when the job is long, the line to print before it starts.

    Raises :class:`~snamo.cli.common.BadInput` (exit 2) above ``max_cells`` or
    ``max_goals``, with what to do instead.
    """
    from snamo.cli.common import BadInput
    from snamo.grid.frame import MAX_CELLS, GridFrame

    size = estimate(s)
    if size.cells > max_cells:
        w, h = s.world.bounds[2] - s.world.bounds[0], s.world.bounds[3] - s.world.bounds[1]
        coarser = _resolution_for(s, max_cells)
        raise BadInput(
            f"{_source(s)}: a {w:g} m x {h:g} m world at resolution {s.resolution:g} m has "
            f"{size.text()}: above the limit of --max-cells {_count(max_cells, exact=True)}. "
            f"Use a coarser resolution (resolution: {coarser:g} gives "
            f"{_count(GridFrame.cells_for(s.world.bounds, coarser))} cells), or raise the "
            f"limit: --max-cells {_count(size.cells, up=True)} (at most "
            f"{_count(MAX_CELLS, exact=True)})"
        )
    if size.goals > max_goals:
        raise BadInput(
            f"{_source(s)}: {size.goals:,} goals, about {_duration(size.seconds)} in all "
            f"({_count(size.cells)} cells, about {_duration(size.seconds_per_plan)} per plan): "
            f"above the limit of --max-goals {max_goals:,}. Split the goals into several "
            f"files, or raise the limit: --max-goals {size.goals}"
        )
    long = size.seconds_per_plan >= LONG_PLAN_S or size.seconds >= LONG_PLAN_S
    return size, (f"a long job: {size.text()} (a rough estimate)" if long else None)


def parse_count(text: str) -> int:
    """``4M``, ``250k``, ``4_000_000`` or ``4000000`` -> 4000000 (ValueError if not)."""
    m = re.fullmatch(r"\s*([0-9][0-9_]*(?:\.[0-9]+)?)\s*([kKmM]?)\s*", text)
    if not m:
        raise ValueError(f"expected a count such as 4000000, 250k or 4M, got {text!r}")
    scale = {"": 1, "k": 1_000, "m": 1_000_000}[m.group(2).lower()]
    return int(float(m.group(1).replace("_", "")) * scale)


def _resolution_for(s: Scenario, max_cells: int) -> float:
    from snamo.scenario.checks import nice_resolution

    return max(nice_resolution(s.world.bounds, max_cells), s.resolution)


def _source(s: Scenario) -> str:
    return str(s.source) if s.source is not None else s.name


def _count(n: int, exact: bool = False, up: bool = False) -> str:
    if n >= 1_000_000:
        v = n / 1_000_000
        if up:
            return f"{math.ceil(v)}M"
        return f"{v:g}M" if exact else f"{v:.1f} M"
    if n >= 10_000 and not exact:
        return f"{n / 1000:.0f} k"
    return f"{n:,}"


def _size(b: float) -> str:
    if b >= 1024**3:
        return f"{b / 1024**3:.1f} GB"
    return f"{b / 1024**2:.0f} MB"


def _duration(s: float) -> str:
    if s >= 3600:
        return f"{s / 3600:.1f} h"
    if s >= 100:
        return f"{s:,.0f} s"
    if s >= 1:
        return f"{s:.1f} s"
    return f"{s * 1000:.0f} ms"
