"""Planning that knows pushes can go wrong (issue 23, ``robust=true``): the expected
cost of a push, the preference for reliable classes, the drift margin from taboo
zones, and nothing changed without a push model (docs/design.md, "Robust planning").

The margin and the expected cost are recomputed here from their definitions in
docs/design.md (the push model's numbers, the obstacle's geometry), not read from
:mod:`snamo.planners.robust`."""

from __future__ import annotations

import math

import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from snamo.geometry import Pose
from snamo.planners import make_planner
from snamo.planners.plan import Plan
from snamo.sim.simulator import SimOptions, Simulation
from snamo.sim.warmup import warm_up
from snamo.world.push_model import PushModel
from snamo.world.world import Obstacle, TabooZone, Wall
from worlds import corridor_world, knowledge_of, make_scenario, rect

K = 2.0  # robust_k's default
DRIFTY = PushModel.from_entries({"box": {"drift": 0.05, "turn_deg": 3.0, "slip": 0.0}})


@pytest.fixture(scope="module", autouse=True)
def _kernels() -> None:
    warm_up()  # compile outside the planners' budgets


def _plan(s, spec: str, model: PushModel | None) -> tuple[Plan, object]:
    p = make_planner(spec, s)
    p.use_push_model(model)  # type: ignore[attr-defined]
    k = knowledge_of(s)
    return p.make_plan(k, s.robot.start, s.robot.goals[0]), k


def _end(plan: Plan, k) -> shapely.Polygon:
    assert plan.action is not None and plan.obstacle_id is not None
    ux, uy = plan.action.direction
    d = plan.push_distance
    return shapely.transform(k.obstacles[plan.obstacle_id].polygon, lambda c: c + (ux * d, uy * d))


def _margin(poly: shapely.Polygon, d: float, drift: float, turn_deg: float, k: float = K) -> float:
    """k sigma of the footprint's drift after d metres (docs/design.md): lateral drift and
    the rotation about the contact, a vertex being at most the obstacle's diameter away."""
    pts = list(poly.exterior.coords)
    diam = max(math.dist(a, b) for a in pts for b in pts)
    return k * d * math.hypot(drift, diam * math.radians(turn_deg))


def two_corridors(south: str, north: str, taboo: tuple[TabooZone, ...] = ()):
    """Two 1.4 m corridors through a wall, each blocked by a 1 m obstacle; the start and
    the goal are nearer the south one (its plan is cheaper when pushes are exact)."""
    walls = [
        Wall("b0", rect(5.0, 0.0, 7.0, 0.6)),
        Wall("b1", rect(5.0, 2.0, 7.0, 4.0)),
        Wall("b2", rect(5.0, 5.4, 7.0, 6.0)),
    ]
    obs = [
        Obstacle("south", south, rect(5.5, 0.8, 6.5, 1.8)),
        Obstacle("north", north, rect(5.5, 4.2, 6.5, 5.2)),
    ]
    return make_scenario(
        (12.0, 6.0), walls, obs, taboo, start=Pose(2.0, 2.6, 0.0), goals=(Pose(10.0, 2.6, 0.0),),
        movable=("box", "chair"), push_only=("box", "chair"),
    )  # fmt: skip


@pytest.mark.parametrize("variant", ["snamo", "namo"])
def test_robust_prefers_the_reliable_class(variant: str) -> None:
    """A chair that slips (30 % per metre) in the cheaper corridor, a box that never
    slips in the other: plain planning pushes the chair, robust planning the box, and
    the chair's plan costs its expected recovery on top."""
    s = two_corridors("chair", "box")
    model = PushModel.from_entries(
        {"chair": {"slip": 0.3, "drift": 0.0, "turn_deg": 0.0}, "box": {"slip": 0.0}}
    )
    plain, _ = _plan(s, variant, model)
    robust, _ = _plan(s, f"{variant}:robust=true", model)
    assert plain.obstacle_id == "south" and robust.obstacle_id == "north"
    assert robust.cost > plain.cost
    assert "uncertainty" not in robust.breakdown  # the box never slips
    # the same world with a reliable chair: robust planning pushes it too
    model2 = PushModel.from_entries({"chair": {"slip": 0.0}, "box": {"slip": 0.0}})
    again, _ = _plan(s, f"{variant}:robust=true", model2)
    assert again.obstacle_id == "south" and again.cost == pytest.approx(plain.cost)


@pytest.mark.parametrize("slip", [0.05, 0.2, 0.6])
def test_the_expected_cost_is_the_slip_probability_times_the_recovery(slip: float) -> None:
    """``cost = success + P(fail) x recovery``, ``P(fail) = 1 - (1 - slip) ** d``, the
    recovery bound half the perimeter of the obstacle grown by ``r + clearance`` plus the
    weighted clearance (docs/design.md): on the corridor's box, and it grows with slip."""
    s = corridor_world()
    model = PushModel.from_entries({"box": {"slip": slip, "drift": 0.0, "turn_deg": 0.0}})
    plain, _ = _plan(s, "snamo", None)
    robust, _ = _plan(s, "snamo:robust=true", model)
    assert robust.obstacle_id == plain.obstacle_id == "box_1"
    d = robust.push_distance
    r, clearance, push_cost = 0.4, 0.01, 1.0
    recovery = 0.5 * (4.0 + 2 * math.pi * (r + clearance)) + push_cost * clearance
    expected = (1.0 - (1.0 - slip) ** d) * recovery
    assert robust.uncertainty_cost == pytest.approx(expected, rel=1e-9)
    assert robust.breakdown["uncertainty"] == pytest.approx(expected, rel=1e-9)
    assert robust.cost == pytest.approx(plain.cost + expected, rel=1e-9)


def _sweep_clear(
    poly: shapely.Polygon, ux: float, uy: float, d: float, zone: shapely.Polygon, need: float
) -> bool:
    """Independent check of the sweep margin (docs/design.md): unless the exact sweep of
    the push crosses ``zone`` (or the obstacle meets it where it stands), the footprint
    after every ``s`` of the ``d`` metres, grown by ``s / d`` of ``need``, misses it."""
    moved = [shapely.transform(poly, lambda c, t=t: c + (ux * t, uy * t)) for t in (0.0, d)]
    exact = shapely.convex_hull(shapely.union_all(moved)).buffer(-1e-6)
    if exact.intersects(zone) or poly.buffer(-1e-6).intersects(zone) or d <= 0.0:
        return True
    for t in [d * i / 40 for i in range(41)]:
        at = shapely.transform(poly, lambda c, t=t: c + (ux * t, uy * t)).buffer(-1e-6)
        if at.distance(zone) < need * t / d - 1e-3:
            return False
    return True


@pytest.mark.parametrize(
    "zone",
    [
        (8.0, 3.6, 9.2, 4.5),  # just north of the corridor's axis, 0.1 m from the box's path
        (8.0, 1.2, 9.5, 2.4),  # just south of it
        (7.2, 3.6, 8.0, 6.0),  # beside the corridor's exit
    ],
)
def test_a_zone_beside_the_only_path_costs_the_margin_and_the_plan_says_so(
    zone: tuple[float, ...],
) -> None:
    """A zone 0.1 m beside the box's only way out of the corridor: any push long enough
    to free the corridor passes it closer than the drift accumulated there (2 sigma is
    0.2 m after 1.2 m), so no plan keeps a margin along its sweep. Robust S-NAMO still
    reaches the goal (the margin ladder: it keeps none and says so) instead of losing
    it; the end placement is still out of the zone."""
    z = TabooZone("z", rect(*zone))
    s = corridor_world(taboo=[z])
    plain, k = _plan(s, "snamo", DRIFTY)
    robust, _ = _plan(s, "snamo:robust=true", DRIFTY)
    assert plain.found and robust.found and robust.obstacle_id == "box_1"
    assert plain.margin_k is None and robust.margin_k == 0.0
    assert "drift margin 0 sigma: no plan keeps 2" in robust.reason
    assert robust.breakdown["margin"] == pytest.approx(1000.0)
    assert _end(robust, k).distance(z.polygon) > 0.0


def test_robust_keeps_the_drift_margin_from_a_zone_ahead() -> None:
    """A zone ahead of the push, beyond the margin already: the plain plan keeps it."""
    z = TabooZone("z", rect(9.6, 2.0, 10.0, 4.0))
    s = corridor_world(taboo=[z])
    plain, k = _plan(s, "snamo", DRIFTY)
    robust, _ = _plan(s, "snamo:robust=true", DRIFTY)
    assert robust.margin_k == K and robust.cost == pytest.approx(plain.cost)
    need = _margin(k.obstacles["box_1"].polygon, robust.push_distance, 0.05, 3.0)
    assert _end(robust, k).distance(z.polygon) >= need - 1e-3 - 1e-9


def test_robust_takes_the_path_whose_sweep_keeps_its_margin() -> None:
    """Two corridors, a box in each; a zone 0.1 m beside the south box's way out, which
    plain S-NAMO pushes (it is cheaper) and whose end alone could keep any margin (it
    ends past the zone). Robust S-NAMO pushes the north box, whose sweep keeps 2 sigma
    of the drift from every zone all along (an end margin alone would not see it)."""
    z = TabooZone("z", rect(6.8, 1.9, 9.0, 2.3))
    s = two_corridors("box", "box", (z,))
    plain, k = _plan(s, "snamo", DRIFTY)
    robust, _ = _plan(s, "snamo:robust=true", DRIFTY)
    assert plain.obstacle_id == "south" and robust.obstacle_id == "north"
    assert robust.margin_k == K
    for p in (plain, robust):
        poly = k.obstacles[p.obstacle_id].polygon
        ux, uy = p.action.direction
        need = _margin(poly, p.push_distance, 0.05, 3.0)
        clear = _sweep_clear(poly, ux, uy, p.push_distance, z.polygon, need)
        assert clear == (p is robust)


@settings(max_examples=max(4, settings.default.max_examples // 10))
@given(
    x=st.floats(7.2, 10.5),
    y=st.floats(0.2, 5.0),
    w=st.floats(0.3, 1.5),
    h=st.floats(0.3, 1.5),
    drift=st.floats(0.0, 0.1),
    turn=st.floats(0.0, 6.0),
)
def test_robust_never_plans_an_end_or_a_sweep_whose_margin_enters_a_zone(
    x: float, y: float, w: float, h: float, drift: float, turn: float
) -> None:
    """Any zone in the east room, any drift: a robust plan's end placement, grown by
    ``k sigma`` of the model's drift over its push, meets no zone, and neither does its
    sweep grown by the drift accumulated along it (a zone it crosses aside) (``k`` the margin the
    plan says it kept: ``robust_k``, or less on the margin ladder when no plan keeps it)."""
    z = TabooZone("z", rect(x, y, min(x + w, 11.9), min(y + h, 5.9)))
    s = corridor_world(taboo=[z])
    model = PushModel.from_entries({"box": {"drift": drift, "turn_deg": turn, "slip": 0.0}})
    robust, k = _plan(s, "snamo:robust=true", model)
    if robust.obstacle_id is None:
        return  # a transit plan or none: nothing placed
    assert robust.margin_k in (K, K / 2, K / 4, 0.0)
    box = k.obstacles["box_1"].polygon
    need = _margin(box, robust.push_distance, drift, turn, robust.margin_k)
    assert _end(robust, k).distance(z.polygon) >= need - 1e-3 - 1e-9
    ux, uy = robust.action.direction
    assert _sweep_clear(box, ux, uy, robust.push_distance, z.polygon, need)


def test_the_margin_ladder_keeps_a_goal_a_full_margin_would_lose() -> None:
    """The east room taboo from x = 9 on: the box must leave the corridor by about 2.4 m
    for the robot to pass, which ends it 0.1 m from the zone, less than 2 sigma of the
    drift (0.144 m) but more than 1 sigma: the plan keeps 1 sigma and says so, rather
    than losing the goal (or keeping none)."""
    z = TabooZone("z", rect(9.0, 0.0, 12.0, 6.0))
    s = corridor_world(taboo=[z])
    model = PushModel.from_entries({"box": {"drift": 0.03, "turn_deg": 0.0, "slip": 0.0}})
    robust, k = _plan(s, "snamo:robust=true", model)
    assert robust.found and robust.obstacle_id == "box_1"
    assert robust.margin_k == K / 2
    assert "drift margin 1 sigma: no plan keeps 2" in robust.reason
    need = _margin(k.obstacles["box_1"].polygon, robust.push_distance, 0.03, 0.0, K / 2)
    assert _end(robust, k).distance(z.polygon) >= need - 1e-3 - 1e-9
    assert _end(robust, k).distance(z.polygon) < 2 * need  # 2 sigma: not kept


def test_without_a_push_model_robust_plans_as_plain() -> None:
    """No model (exact pushes): robust=true changes nothing, plan for plan; and a run
    with --push-noise 0 (the default without a push_model) is the plain run."""
    for s in (corridor_world(), two_corridors("box", "box")):
        plain, _ = _plan(s, "snamo", None)
        robust, _ = _plan(s, "snamo:robust=true", None)
        assert plain.cost == robust.cost and plain.reason == robust.reason
        assert robust.uncertainty_cost == 0.0
    s = corridor_world(taboo=[TabooZone("z", rect(8.0, 3.6, 9.2, 4.5))])
    runs = [
        Simulation(s, spec, 0, SimOptions(diagnose=False, push_noise=0.0)).run()
        for spec in ("snamo", "snamo:robust=true")
    ]
    a, b = (r.trace.steps for r in runs)
    assert [(t.pose, t.action) for t in a] == [(t.pose, t.action) for t in b]


def test_a_run_hands_its_push_model_to_a_robust_planner() -> None:
    """The simulator gives the planner the model pushes are executed with: the
    scenario's, scaled by --push-noise (0: none)."""
    s = corridor_world()
    from dataclasses import replace

    s = replace(s, push_model=DRIFTY)
    for noise, has in ((0.0, False), (1.0, True), (2.0, True)):
        sim = Simulation(s, "snamo:robust=true", 0, SimOptions(push_noise=noise))
        model = sim.planner.push_model  # type: ignore[attr-defined]
        assert (model is not None) == has
        if has:
            assert model.for_class("box").drift == pytest.approx(0.05 * noise)


def test_in_the_two_room_world_robust_plans_keep_their_margin_where_plain_plans_are_flush() -> None:
    """The paper's two-room world under the built-in push model (--push-noise 1): plain
    S-NAMO's second goal ends its box flush with the top doorway's zone (any drift
    takes it in); every robust plan that moves a box keeps the margin it states, and
    robust S-NAMO still reaches both goals."""
    from snamo import load_scenario
    from snamo.world.push_model import PushModel as PM

    s = load_scenario()
    model = PM.builtin()
    opts = SimOptions(diagnose=False, push_noise=1.0)
    plain = Simulation(s, "snamo", 0, opts).run()
    robust = Simulation(s, "snamo:robust=true", 0, opts).run()
    assert all(g.reached for g in robust.report.goals)
    zones = shapely.union_all([z.polygon for z in s.world.taboo_zones])

    def ends(run):
        for rec in run.trace.plans:
            p = rec.plan
            if p.found and p.obstacle_id is not None and p.follow_up is None:
                start = run.trace.steps[max(rec.step - 1, 0)].known[p.obstacle_id].polygon
                ux, uy = p.action.direction
                d = p.push_distance
                end = shapely.transform(start, lambda c, d=d, ux=ux, uy=uy: c + (ux * d, uy * d))
                n = model.for_class(run.truth.obstacles[p.obstacle_id].cls)
                yield p, end.distance(zones), _margin(start, d, n.drift, n.turn_deg, 1.0)

    flush = [(c, sigma) for p, c, sigma in ends(plain) if c < sigma]
    assert flush  # plain S-NAMO puts a box within one sigma of a zone
    kept = list(ends(robust))
    assert kept
    for p, clearance, sigma in kept:
        assert p.margin_k is not None and p.margin_k > 0.0
        assert clearance >= p.margin_k * sigma - 1e-3 - 1e-9
