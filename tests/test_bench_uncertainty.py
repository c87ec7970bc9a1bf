"""benchmarks/bench_uncertainty.py's bookkeeping (issue 23): jobs world by world with
the sizes in turn, the target's cells first, and a report of a run cut short on the
worlds every compared cell finished."""

from __future__ import annotations

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))

import bench_uncertainty as B

R = B.ROBUST


def test_worlds_are_taken_in_turn_from_each_size_and_cells_put_first_first() -> None:
    files = [Path(f"{size}-{i}") for size in ("8x8", "10x10", "12x12") for i in range(2)]
    assert [p.name for p in B.interleave(files, 2)] == [
        "8x8-0", "10x10-0", "12x12-0", "8x8-1", "10x10-1", "12x12-1",
    ]  # fmt: skip
    order = B.cells(["namo", "snamo", R], (0.0, 1.0), [(R, 1.0), ("snamo", 1.0)])
    assert order[:2] == [(R, 1.0), ("snamo", 1.0)]
    assert sorted(order) == sorted((n, lv) for n in ("namo", "snamo", R) for lv in (0.0, 1.0))


def _row(world: str, planner: str, noise: float, goal: int, reached: bool, ends=()) -> dict:
    detail = [
        {"id": b, "zones": ["door_1"], "depth": 0.2, "cause": "execution",
         "planned_clearance": 0.01, "expected_drift": 0.05}
        for b in ends
    ]  # fmt: skip
    return {
        "scenario_name": world, "planner": planner, "push_noise": noise, "goal_index": goal,
        "reached": reached, "taboo_ends_detail": json.dumps(detail), "failure_class":
        None if reached else "budget",
    }  # fmt: skip


def test_only_worlds_with_every_compared_cell_count_and_the_findings_say_what_differs() -> None:
    need = [("snamo", 1.0), (R, 1.0)]
    rows = [
        _row("w1", "snamo", 1.0, 0, True, ends=["box_9"]),  # not its last goal: not counted
        _row("w1", "snamo", 1.0, 1, True, ends=["box_2"]),
        _row("w1", R, 1.0, 0, True),
        _row("w1", R, 1.0, 1, False),
        _row("w2", "snamo", 1.0, 0, True),  # robust never ran here: left out
    ]
    assert B.complete_worlds(rows, need) == {"w1"}
    text = B.findings([r for r in rows if r["scenario_name"] == "w1"], need)
    assert "plain S-NAMO ends 1 box(es) in a taboo zone (1 jobs)" in text
    assert "uncertainty-aware S-NAMO 0 (0 jobs)" in text
    assert "`box_2` in `door_1`" in text and "box_9" not in text
    assert "Goals reached: plain 2, robust 1 of 2" in text
    assert "Robust misses 1 goal(s) plain S-NAMO reaches (1 budget): `w1` goal 1" in text
