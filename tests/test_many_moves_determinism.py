"""Many-move S-NAMO is deterministic within a process (issue 21; the brief: runs are
deterministic for a given scenario and seed).

Its search kept two caches keyed by ``id()`` of a leg and of an action (the observation
detour found per leg, the robust margin per action and length). An object freed during
the search may hand its id to a new one, which then read the old one's entry: the same
call expanded 1,350,418, 1,353,339 and 1,352,173 cells in three runs in one process on
this world (generated, ``snamo generate --rooms 3 --obstacles 10 --size 8x8``, world
27). The search now holds every object its keys name.

The run uses the nested search (``select_connect=false``) with ``move_again=false``:
the search in which the ids were seen reused (with the default ``move_again`` the same
run takes three times as long and no longer shows the bug with the fix undone; the
caches are the same code either way).
``tests/test_move_again.py`` runs the default search twice as well."""

from __future__ import annotations

from pathlib import Path

from snamo import load_scenario
from snamo.sim import run_scenario
from snamo.sim.simulator import SimOptions

WORLD = Path(__file__).parent / "data" / "study" / "gen-r3-o10-8x8-s0-27.yaml"


def test_the_same_many_move_run_twice_expands_the_same_cells() -> None:
    s = load_scenario(WORLD)
    spec = "snamo:max_moves=0:select_connect=false:move_again=false:expansion_budget=2000000"
    opts = SimOptions(diagnose=False, max_steps_per_goal=40)
    runs = [run_scenario(s, spec, options=opts) for _ in range(2)]
    counts = [[p.plan.stats.expansions for p in r.trace.plans] for r in runs]
    assert len(counts[0]) >= 4 and counts[0][3] > 1_000_000  # the many-move call ran
    assert counts[0] == counts[1]
    assert [p.plan.reason for p in runs[0].trace.plans] == [
        p.plan.reason for p in runs[1].trace.plans
    ]
