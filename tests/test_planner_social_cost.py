"""The social placement cost in the planner: ``snamo:social_weight=W`` (or
``planner.social_cost.weight``) adds ``W x placement cost`` of the moved obstacle's
final footprint to a plan's cost (issue 11; beyond the paper)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.affinity import translate

import reference_social
from random_worlds import random_scenario
from snamo.geometry import Pose
from snamo.planners import make_planner
from snamo.scenario.load import scenario_from_dict
from snamo.scenario.write import scenario_to_dict
from snamo.world.knowledge import Knowledge
from snamo.world.world import Obstacle, Wall
from worlds import knowledge_of, make_scenario, rect

EXHAUSTIVE = {"opening_filter": False, "cost_bound": False, "obstacle_ordering": False}


def cross_world():
    """A box in a cross junction: the robot comes from the south corridor, the goal is
    down the east corridor, the north arm is a 1.2 m dead-end alcove. Pushing the box
    north 0.5 m clears the junction; 1.4 m puts it at the alcove's end, where the
    social cost is lower (further from the junction's medial lines)."""
    walls = [
        Wall("sw", rect(0, 0, 4.5, 2)),
        Wall("se", rect(5.7, 0, 10, 2)),
        Wall("nw", rect(0, 3.2, 4.5, 6)),
        Wall("ne", rect(5.7, 3.2, 10, 6)),
        Wall("cap", rect(4.5, 4.4, 5.7, 6)),
    ]
    box = Obstacle("box_1", "box", rect(4.7, 2.2, 5.5, 3.0))
    return make_scenario(
        (10.0, 6.0), walls, [box], start=Pose(5.1, 0.8, 0.0), goals=(Pose(9.0, 2.6, 0.0),),
        radius=0.3, push_cost=2.0,
    )  # fmt: skip


def plan(s, spec, k=None):
    k = k or knowledge_of(s)
    return make_planner(spec, s).make_plan(k, s.robot.start, s.robot.goals[0]), k


def independent_cost(s, k, polygon) -> float:
    """The placement cost by the plain-Python reference (tests/reference_social.py,
    which imports nothing from snamo) on the scenario's grid: the walls (every obstacle
    here is movable), the default parameters, area x mean cost of the cells inside."""
    assert all(o.movable and o.cls in s.robot.movable_classes for o in s.world.obstacles.values())
    x0, y0, x1, y1 = s.world.bounds
    res = s.resolution
    nx, ny = math.ceil((x1 - x0) / res - 1e-9), math.ceil((y1 - y0) / res - 1e-9)
    key = (id(s), nx, ny)
    if key not in _REF_COST:
        walls = [w.polygon for w in s.world.walls]
        _REF_COST[key] = reference_social.layer_fast(walls, x0, y0, res, nx, ny)
    return reference_social.placement(_REF_COST[key], x0, y0, res, polygon)


_REF_COST: dict[tuple[int, int, int], np.ndarray] = {}


def test_weight_trades_push_length_for_a_better_place() -> None:
    s = cross_world()
    short, k = plan(s, "namo")
    assert short.obstacle_id == "box_1" and short.push_distance == pytest.approx(0.5)
    assert short.social_cost == 0.0
    same, _ = plan(s, "snamo:social_weight=20")  # not worth 0.9 m more of pushing
    assert same.push_distance == pytest.approx(0.5)
    deep, _ = plan(s, "snamo:social_weight=60")
    assert deep.push_distance == pytest.approx(1.4)  # to the alcove's end
    box = k.obstacles["box_1"].polygon
    at = {d: independent_cost(s, k, translate(box, 0.0, d)) for d in (0.5, 1.4)}
    assert at[1.4] < at[0.5]
    # The plan pays exactly W x the placement cost of where the box ends.
    assert same.social_cost == pytest.approx(20 * at[0.5], rel=1e-6)
    assert deep.social_cost == pytest.approx(60 * at[1.4], rel=1e-6)
    # The weight decides by the placement cost alone: the deep push's path is longer.
    assert deep.cost - deep.social_cost > same.cost - same.social_cost


@settings(max_examples=max(1, settings.default.max_examples // 4))
@given(seed=st.integers(0, 10**6), weight=st.sampled_from([5.0, 20.0, 80.0]))
def test_pruning_stays_exact_with_the_social_term(seed: int, weight: float) -> None:
    """The term is >= 0, so C_est and the field bounds stay lower bounds: the pruned
    search finds the exhaustive search's cost (opening filter off in both)."""
    s = random_scenario(seed)
    k = Knowledge.seeded(s.world, "everything", s.robot.movable_classes, s.robot.push_only_classes)
    spec = f"snamo:social_weight={weight}:opening_filter=false"
    fast = make_planner(spec, s).make_plan(k, s.robot.start, s.robot.goals[0])
    ref = make_planner(spec, s, **EXHAUSTIVE).make_plan(k, s.robot.start, s.robot.goals[0])
    assert fast.found == ref.found
    if ref.found:
        assert fast.cost == pytest.approx(ref.cost, abs=1e-6), (str(fast), str(ref))
        zero = make_planner("snamo:opening_filter=false", s).make_plan(
            k, s.robot.start, s.robot.goals[0]
        )
        assert fast.cost >= zero.cost - 1e-9  # a non-negative term never makes plans cheaper


def test_scenario_files_carry_the_social_cost() -> None:
    doc = scenario_to_dict(cross_world())
    doc["planner"]["social_cost"] = {"weight": 60, "decay": 0.9, "table": [[0, 1.0], [1.5, 0.5]]}
    s = scenario_from_dict(doc, "cross.yaml")
    assert s.planner.social_cost.weight == 60
    assert dict(s.planner.social_cost.layer)["decay"] == 0.9
    assert make_planner("snamo", s).config.social_weight == 60
    assert scenario_to_dict(s)["planner"]["social_cost"]["decay"] == 0.9  # round trip
    with_table, _ = plan(s, "snamo")
    assert with_table.social_cost > 0.0


def test_with_no_taboo_zone_drawn_the_social_cost_keeps_boxes_out_of_the_doorways() -> None:
    """The paper's two-room world with its taboo zones removed: nothing drawn tells the
    planner where people pass. NAMO pushes the bottom box up the corridor into the top
    doorway (and then has no plan for goal 2); with the social cost no box ends in
    either doorway (the gaps of the middle walls) and both goals are reached."""
    from dataclasses import replace

    from shapely.geometry import box as rect_

    from snamo import load_scenario
    from snamo.sim import run_scenario
    from snamo.sim.simulator import SimOptions

    s = load_scenario()
    bare = replace(s, world=replace(s.world, taboo_zones=()))
    walls = {w.id: w.polygon.bounds for w in s.world.walls}
    doorways = [
        rect_(walls[f"wall_mid_{row}_left"][2], walls[f"wall_mid_{row}_left"][1],
              walls[f"wall_mid_{row}_right"][0], walls[f"wall_mid_{row}_left"][3])
        for row in ("top", "bottom")
    ]  # fmt: skip
    options = SimOptions(record_trace=False, diagnose=False)

    def in_doorways(res) -> list[str]:
        return [
            i for i, o in res.truth.obstacles.items()
            if any(o.polygon.intersection(d).area > 1e-6 for d in doorways)
        ]  # fmt: skip

    namo = run_scenario(bare, "namo", options=options)
    assert in_doorways(namo) == ["movable_box"]
    social = run_scenario(bare, "snamo:social_weight=20", options=options)
    assert [g.reached for g in social.report.goals] == [True, True]
    assert {m.id for g in social.report.goals for m in g.moved} == {
        "movable_box", "second_movable_box"
    }  # fmt: skip
    assert in_doorways(social) == []
