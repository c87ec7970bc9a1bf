"""A select-connect node connects through one obstacle towards one target once (issue 21).

On ``gen-r6-o30-12x12-s0-12.yaml`` (goal 0, from the start, in the true world) a node
of ``stilman``'s select-connect named the same obstacle with the same target cell twice
(once as an access move, once by the RCH after the obstacle before it went on the avoid
list) and searched its transfers and their subtrees again: two such repeats had cost 5.0
of a 20 million expansion budget, answering nothing new.
:data:`~snamo.planners.stilman.CONNECT_MEMO` skips a repeat of a connect that found no
plan. Checked at the planner: no repeat with it, a repeat without it (the same world
and budget).
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

import pytest

import snamo.planners.stilman as stilman
from snamo.importers import load_any
from snamo.planners import make_planner
from worlds import truth_of

WORLD = Path(__file__).parent / "data" / "study" / "gen-r6-o30-12x12-s0-12.yaml"
BUDGET = 3_500_000  # expansions: past the first repeat of the old planner


def _connects(monkeypatch: pytest.MonkeyPatch, memo: bool) -> Counter[tuple[int, str, Any]]:
    monkeypatch.setattr(stilman, "CONNECT_MEMO", memo)
    seen: Counter[tuple[int, str, Any]] = Counter()
    nodes: list[object] = []  # the nodes' indexes kept alive: their ids stay theirs
    connect = stilman.StilmanPlanner._connect

    def counted(self: Any, s: Any, k: Any, index: Any, q: Any, o: Any, *rest: Any) -> Any:
        nodes.append(index)
        seen[(id(index), o.id, rest[2].target)] += 1  # rest: field, offset, hit, ...
        return connect(self, s, k, index, q, o, *rest)

    monkeypatch.setattr(stilman.StilmanPlanner, "_connect", counted)
    s = load_any(WORLD)
    p = make_planner("stilman", s, expansion_budget=BUDGET)
    p.make_plan(truth_of(s), s.robot.start, s.robot.goals[0])
    return seen


def test_a_node_does_not_search_a_connect_twice(monkeypatch: pytest.MonkeyPatch) -> None:
    seen = _connects(monkeypatch, True)
    assert seen and max(seen.values()) == 1


def test_without_the_memo_a_node_searches_one_twice(monkeypatch: pytest.MonkeyPatch) -> None:
    seen = _connects(monkeypatch, False)
    assert max(seen.values()) >= 2
