"""The social cost layer within a plan call's budget (issue 19, item 2).

The layer is built in stages, the largest in chunks (snamo.social.layer, "Divisible"):
a call asks its budget before each stage or chunk and counts their cells as search
work, so a call with a tiny expansion budget goes over it by at most one chunk
(``STAGE_CHUNK`` cells and a row), says it ran out, and the next call goes on from
the point reached; the simulator builds the layer before
each call (``prepare``), outside the call's budget. Measured by expansions, never by
time.
"""

from __future__ import annotations

import numpy as np

from snamo.geometry import Pose
from snamo.planners import make_planner
from snamo.sim import run_scenario
from snamo.sim.simulator import SimOptions
from snamo.social import SocialCostLayer
from snamo.social.layer import STAGE_CHUNK
from snamo.world.world import Obstacle, Wall
from worlds import knowledge_of, make_scenario, rect

BUDGET = 2_000


def mid_world():
    """A 20 x 20 m two-room world at 0.05 m (160 000 cells; the layer's stages are
    each about as many cells, far above :data:`BUDGET`), a box in the doorway."""
    walls = [Wall("mid_a", rect(9.9, 0.0, 10.1, 9.0)), Wall("mid_b", rect(9.9, 11.0, 10.1, 20.0))]
    box = Obstacle("b", "box", rect(9.6, 9.4, 10.4, 10.6))
    return make_scenario(
        (20.0, 20.0), walls, [box], start=Pose(5.0, 10.0, 0.0), goals=(Pose(15.0, 10.0, 0.0),),
        radius=0.3, resolution=0.05,
    )  # fmt: skip


def test_a_call_with_a_tiny_budget_goes_over_by_at_most_one_chunk_and_the_next_goes_on() -> None:
    s = mid_world()
    k = knowledge_of(s)
    spec = f"snamo:social_weight=20:expansion_budget={BUDGET}"
    planner = make_planner(spec, s)
    cells = (planner.gw.frame.nx + 2) * (planner.gw.frame.ny + 2)  # padded: one pass
    chunk = STAGE_CHUNK + planner.gw.frame.nx + 2  # a chunk, and a row of the first scan
    assert chunk < cells / 2  # chunks, not passes over the grid
    calls = []
    for _ in range(80):
        plan = planner.make_plan(k, s.robot.start, s.robot.goals[0])
        calls.append(plan)
        assert plan.stats.expansions <= BUDGET + chunk, plan.stats.expansions
        layer = planner._social
        assert layer is not None
        if layer.ready:
            break
        assert not plan.found and plan.timed_out
        assert "expansion budget exhausted" in plan.reason
    assert layer.ready and layer.computations == 1  # built once, across the calls
    assert len(calls) >= 8  # it did take many calls: divided, not one undivided pass
    # the values are those of a layer built in one go
    whole = SocialCostLayer(planner.gw.frame, layer.params)
    from snamo.social import static_polygons

    whole.update(static_polygons(k, lambda o: planner.movability(k, o)))
    assert np.array_equal(whole.cost, layer.cost)
    # prepared outside the call (as the simulator does), a call pays nothing for it
    fresh = make_planner(spec, s)
    fresh.prepare(k)
    plan = fresh.make_plan(k, s.robot.start, s.robot.goals[0])
    assert fresh._social is not None and fresh._social.ready
    assert plan.stats.expansions <= BUDGET + 4096  # the searches' own slack only


def test_the_simulator_builds_the_layer_outside_the_plan_calls() -> None:
    """The layer's work counts in a call that builds it, and not in the simulator's
    calls: the run's first plan costs the expansions of a prepared call, an unprepared
    call those plus the layer's cells; both find the same plan."""
    s = mid_world()
    spec = "snamo:social_weight=20:expansion_budget=5000000"
    k = knowledge_of(s)
    prepared = make_planner(spec, s)
    prepared.prepare(k)
    a = prepared.make_plan(k, s.robot.start, s.robot.goals[0])
    b = make_planner(spec, s).make_plan(k, s.robot.start, s.robot.goals[0])
    assert a.found and b.found and abs(a.cost - b.cost) < 1e-9
    assert b.stats.expansions > a.stats.expansions + 3 * 402 * 402  # stages of the layer
    res = run_scenario(s, spec, options=SimOptions(diagnose=False, max_steps_per_goal=3))
    first = res.trace.plans[0].plan
    assert first.found and first.stats.expansions == a.stats.expansions
