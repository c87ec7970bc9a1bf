"""Chain pushes of unidentified bodies under S-NAMO's rules (issue 21): a body a chain
push pushes ahead must be identified first, through the observation detour that sees it
whole (tests/test_stilman_chain.py); a transfer through a body no detour from the SC node
can see is never found (:class:`snamo.planners.stilman.moves.Identify`,
:data:`snamo.planners.stilman.chain.IDENTIFIABLE_FILTER`): found, it would be dropped
after SC's recursion from its release, and crowd out the plans that need no such body."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np
import pytest

import snamo.planners.stilman.chain as chain
from snamo import load_scenario
from snamo.planners import make_planner
from snamo.planners.actions import ccw_vertices
from snamo.planners.context import ExactIndex
from snamo.planners.social import get_qL
from snamo.planners.stilman import StilmanPlanner
from snamo.planners.stilman.moves import Identify
from snamo.planners.transit import attach
from snamo.scenario.model import SensorSpec
from snamo.sim import run_scenario
from snamo.sim.simulator import SimOptions
from test_many_moves_budget import KEYHOLE, STUDY_BUDGET
from test_stilman_chain import _two_boxes_unseen
from worlds import truth_of

SPEC = "snamo:max_moves=0"


def _spied_run(monkeypatch: pytest.MonkeyPatch) -> tuple[Any, list[str]]:
    """The KEYHOLE world by many-move S-NAMO, every transfer its manipulation searches
    return spied on: the ones pushing an unidentified body ahead that have no move (no
    detour sees that body from the node), by obstacle and chain."""
    real = StilmanPlanner._manip
    dropped: list[str] = []

    def spy(self, s, k, index, q, o, field, *rest):  # type: ignore[no-untyped-def]
        out = real(self, s, k, index, q, o, field, *rest)
        for t in out:  # the grid holds the node here, as when the move is made
            ahead = [c for c in t.chained_ids if k.obstacles[c].cls is None]
            if ahead and self._move(index, k, q, o, t, field) is None:
                dropped.append(f"{o.id}>{','.join(t.chained_ids)}")
        return out

    monkeypatch.setattr(StilmanPlanner, "_manip", spy)
    opts = SimOptions(diagnose=False)
    return run_scenario(load_scenario(KEYHOLE), SPEC, options=opts,
                        expansion_budget=STUDY_BUDGET), dropped  # fmt: skip


def test_no_transfer_through_a_body_no_detour_sees_in_the_keyhole_world(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """gen-r4-o20-10x10-s0-10.yaml (tests/test_many_moves_budget.py): goal 1 is reached
    by select-connect's plan (box_1, then box_8), and no transfer of any call pushes
    ahead an unidentified body that no observation detour can see from its node. With
    the filter off (the commit 44ac370, reverted for it), the run's manipulation searches
    returned 30 such transfers (box_1 pushing box_8 ahead, which no detour sees whole):
    SC recursed on them, dropped them, and they crowded the plan out: goal 1 lost."""
    res, dropped = _spied_run(monkeypatch)
    goals = res.report.goals
    assert [g.reached for g in goals] == [True, True], [g.failure for g in goals]
    assert {"box_1", "box_8"} <= {m.id for m in goals[1].moved}
    assert dropped == []
    assert all(g.taboo_intrusions == 0 for g in goals)


def test_without_the_filter_the_keyhole_goal_is_crowded_out(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The test above's point: with :data:`~snamo.planners.stilman.chain.
    IDENTIFIABLE_FILTER` off, transfers through bodies no detour sees are found and
    dropped, and goal 1 is not reached."""
    monkeypatch.setattr(chain, "IDENTIFIABLE_FILTER", False)
    res, dropped = _spied_run(monkeypatch)
    assert dropped, "no transfer dropped without the filter: the test lost its point"
    assert not res.report.goals[1].reached


def _identify(sensor: SensorSpec) -> tuple[Identify, Any]:
    """:class:`Identify` from the start of the two-box corridor (box_b unidentified)."""
    s = _two_boxes_unseen()
    k = truth_of(s)
    k.obstacles["box_b"] = replace(k.obstacles["box_b"], cls=None)
    p = make_planner("stilman:social_movability=true", s)
    assert isinstance(p, StilmanPlanner)
    gw, q = p.gw, s.robot.start
    gw.sync(k)
    index = ExactIndex(k, p.robot.radius)
    start = attach(gw.grid, q.x, q.y, index.segment_clear)
    assert start is not None
    field = gw.search.cost_field(gw.grid.occ, start)
    return Identify(gw, sensor, q, field), k


def test_identify_answers_whether_a_configuration_the_robot_reaches_sees_the_body() -> None:
    """box_b (1 m square, past box_a in the closed corridor) is seen whole by a 3 m
    semantic sensor from near box_a's grasp; by a 2 m one only from past it, east of
    box_b, where the robot does not reach (such configurations exist: no detour)."""
    ident, k = _identify(SensorSpec(0.0, 3.0, math.radians(180)))
    assert ident(k.obstacles["box_b"])
    near, k = _identify(SensorSpec(0.0, 2.0, math.radians(180)))
    verts = ccw_vertices(k.obstacles["box_b"].polygon)
    cells, _ = get_qL(near.gw.grid, verts, near.sensor)
    assert cells.shape[0] > 0  # configurations that see it exist...
    assert not near(k.obstacles["box_b"])  # ...none the robot reaches
    assert np.isfinite(near.field).sum() > 100  # (it reaches the west room)
