"""The planner against an independent reference (tests/reference_planner.py).

On small random worlds (:func:`random_worlds.small_world`: 4 x 3 m at 0.1 m,
0-6 obstacles, pullable, push-only and off-white-list classes, long obstacles,
taboo zones beside doorways) and several states of knowledge, the planner's
one-move plan must cost what the reference's exhaustive enumeration costs:

- with the opening filter off, found/not-found agree and the costs agree within
  :data:`COST_TOL`;
- with it on (the default: a filter that may lose plans), the planner never does
  better than the optimum: ``cost >= reference - COST_TOL``, and it finds nothing
  the reference does not;
- with it on, against the reference with its own check-new-opening
  (:class:`reference_planner.RefOpening`, written from the notes): both
  directions, the planner is never beaten by the filtered reference beyond
  :data:`COST_TOL` and claims no plan the filtered reference says impossible, and
  the filtered reference never beats the planner either (same filter, same plans).

:data:`COST_TOL` is 0.1 mm, far below one grid step. Both sides discretise the
same way (same inflation, moves, attachment rule with the same tie-break, push
steps), so on these random worlds the costs agree to float precision (the
planner's cost fields are float32). What the rules leave open, a point exactly on
a cell border attaching to either of two cells (up to one grid step of cost), has
probability zero here; hand-made worlds with round coordinates compare within one
grid step instead (test_planner_scenarios). A tolerance of one step would hide
real defects: the planner before the fix of defect 3 reported some ``c1`` 0.06 m
shorter than the shortest path.

Profiles (tests/conftest.py): 25 worlds per test in CI, derandomized; run
``SNAMO_HYPOTHESIS=explore`` for 500 random ones. Failures found so far are
``@example`` rows below.
"""

from __future__ import annotations

import math

import shapely
from hypothesis import example, given, settings
from hypothesis import strategies as st

from random_worlds import small_world
from reference_planner import RefOpening, RefPlan, reference_for
from snamo.geometry import Pose
from snamo.planners import make_planner
from snamo.planners.plan import Plan
from snamo.scenario.model import Scenario
from snamo.world.knowledge import Knowledge, KnownObstacle
from snamo.world.world import Obstacle, Wall
from worlds import knowledge_of, make_scenario, rect

#: States of knowledge: all identified, geometry known but no class, walls only, and a
#: per-obstacle mix (absent / unidentified / identified / blacklisted).
KNOWS = ("everything", "unidentified", "walls", "mixed")
COST_TOL = 1e-4


def knowledge_for(s: Scenario, knows: str, seed: int) -> Knowledge:
    k = Knowledge.seeded(s.world, "walls", s.robot.movable_classes, s.robot.push_only_classes)
    # One planning call on a fixed state of knowledge: the paper's planner, without the
    # look before a push into a taboo zone (snamo.planners.lookahead, a run-time rule).
    k.knew_every_obstacle = True
    for i, o in enumerate(s.world.obstacles.values()):
        state = {"everything": 2, "unidentified": 1, "walls": 0}.get(knows, (seed >> i) % 4)
        if state:
            cls = o.cls if state >= 2 else None
            k.obstacles[o.id] = KnownObstacle(o.id, o.polygon, cls, True, state == 3)
    return k


def both(
    seed: int, n: int, knows: str, name: str, spec: str, opening_filter: bool = False
) -> tuple[Plan, RefPlan, Scenario]:
    s = small_world(seed, n)
    k = knowledge_for(s, knows, seed)
    plan = make_planner(spec, s).make_plan(k, s.robot.start, s.robot.goals[0])
    ref = reference_for(s, k, social=name == "snamo", opening_filter=opening_filter)
    return plan, ref, s


def describe(seed: int, n: int, knows: str, spec: str, plan: Plan, ref: RefPlan) -> str:
    return f"small_world({seed}, {n}), knows={knows}, {spec}: planner {plan} vs {ref}"


#: 25 worlds per test under the ``ci`` profile (plus the examples), 500 with ``explore``.
ORACLE = settings(max_examples=max(1, settings.default.max_examples // 4))
WORLDS = dict(seed=st.integers(0, 2**20), n=st.integers(0, 6), knows=st.sampled_from(KNOWS))


@ORACLE
@given(name=st.sampled_from(("namo", "snamo")), **WORLDS)
# Found by exploring (both planners): c3's goal cell taken from the grid without the
# moved obstacle, lost when the obstacle covers it (a cheaper plan missed, or none found).
@example(name="namo", seed=527305, n=3, knows="everything")
@example(name="snamo", seed=205894, n=5, knows="mixed")
@example(name="snamo", seed=191439, n=2, knows="unidentified")
@example(name="namo", seed=910685, n=3, knows="everything")
# Pulls and observation detours (PULLS, LOOKS: the random examples reach neither).
@example(name="namo", seed=679126, n=2, knows="everything")
@example(name="snamo", seed=504706, n=1, knows="everything")
@example(name="snamo", seed=504706, n=1, knows="mixed")
@example(name="snamo", seed=101263, n=1, knows="unidentified")
@example(name="snamo", seed=197405, n=3, knows="unidentified")
@example(name="snamo", seed=197405, n=3, knows="mixed")
def test_cost_equals_reference_without_opening_filter(
    name: str, seed: int, n: int, knows: str
) -> None:
    spec = f"{name}:opening_filter=false"
    plan, ref, _ = both(seed, n, knows, name, spec)
    msg = describe(seed, n, knows, spec, plan, ref)
    assert plan.found == ref.found, msg
    if ref.found:
        assert abs(plan.cost - ref.cost) <= COST_TOL, msg


@ORACLE
@given(name=st.sampled_from(("namo", "snamo")), **WORLDS)
@example(name="namo", seed=679126, n=2, knows="everything")
@example(name="snamo", seed=504706, n=1, knows="mixed")
@example(name="snamo", seed=101263, n=1, knows="unidentified")
@example(name="snamo", seed=197405, n=3, knows="mixed")
def test_opening_filter_never_beats_the_reference(name: str, seed: int, n: int, knows: str) -> None:
    plan, ref, _ = both(seed, n, knows, name, name)
    msg = describe(seed, n, knows, name, plan, ref)
    assert ref.found or not plan.found, msg
    if plan.found:
        assert plan.cost >= ref.cost - COST_TOL, msg
    if ref.found and ref.obstacle is None:
        assert plan.found and math.isclose(plan.cost, ref.cost, abs_tol=COST_TOL), msg


@ORACLE
@given(name=st.sampled_from(("namo", "snamo")), **WORLDS)
@example(name="namo", seed=679126, n=2, knows="everything")
@example(name="snamo", seed=504706, n=1, knows="mixed")
@example(name="snamo", seed=101263, n=1, knows="unidentified")
@example(name="snamo", seed=197405, n=3, knows="mixed")
# Worlds where the filter decides (FILTERED): it loses the optimum, or every plan.
@example(name="namo", seed=493228, n=5, knows="mixed")
@example(name="namo", seed=153497, n=4, knows="unidentified")
@example(name="snamo", seed=880733, n=1, knows="unidentified")
@example(name="namo", seed=844310, n=3, knows="mixed")
@example(name="snamo", seed=57056, n=6, knows="unidentified")
def test_opening_filter_agrees_with_the_reference_filter_both_ways(
    name: str, seed: int, n: int, knows: str
) -> None:
    """The default setting (opening filter on) against the reference with its own
    check-new-opening: neither finds a plan the other says impossible, and neither
    beats the other beyond :data:`COST_TOL`."""
    plan, ref, _ = both(seed, n, knows, name, name, opening_filter=True)
    msg = describe(seed, n, knows, f"{name} (reference filtered)", plan, ref)
    assert plan.found == ref.found, msg
    if ref.found:
        assert plan.cost <= ref.cost + COST_TOL, msg  # not beaten by the reference
        assert plan.cost >= ref.cost - COST_TOL, msg  # no cheaper plan than it allows


#: Worlds whose best one-move plan (opening filter off) is a pull, or goes through an
#: observation detour ``c0`` (an unidentified obstacle seen from neither ``q_r`` nor
#: ``q_manip``): found by exploring, checked above as ``@example`` rows.
PULLS = [("namo", 679126, 2, "everything"), ("snamo", 504706, 1, "everything"),
         ("snamo", 504706, 1, "mixed")]  # fmt: skip
LOOKS = [("snamo", 101263, 1, "unidentified"), ("snamo", 197405, 3, "unidentified"),
         ("snamo", 197405, 3, "mixed")]  # fmt: skip


#: Worlds where check-new-opening changes the optimum (a pull, a detour, a transit
#: plan instead, no plan at all): found by exploring, ``@example`` rows above.
FILTERED = [("namo", 493228, 5, "mixed"), ("namo", 153497, 4, "unidentified"),
            ("snamo", 880733, 1, "unidentified"), ("namo", 844310, 3, "mixed"),
            ("snamo", 57056, 6, "unidentified")]  # fmt: skip


def test_the_filter_examples_are_decided_by_the_filter() -> None:
    """On the FILTERED worlds the filtered reference's optimum differs from the
    unfiltered one, so the two-way comparison does test the filter (a change of the
    world generator that loses them fails here)."""
    for name, seed, n, knows in FILTERED:
        s = small_world(seed, n)
        k = knowledge_for(s, knows, seed)
        free = reference_for(s, k, social=name == "snamo")
        filtered = reference_for(s, k, social=name == "snamo", opening_filter=True)
        assert free.found and (not filtered.found or filtered.cost > free.cost + 1e-3), (
            name, seed, n, knows, str(free), str(filtered),
        )  # fmt: skip


def test_the_oracle_reaches_pulls_and_observation_detours() -> None:
    """The oracle's examples do compare pulls and detours (so that they keep doing so:
    a change of the world generator or of the planner that loses them fails here)."""
    from snamo.planners.plan import Kind

    for name, seed, n, knows in PULLS:
        plan, ref, _ = both(seed, n, knows, name, f"{name}:opening_filter=false")
        assert ref.mode == "pull" and plan.action is not None and plan.action.mode == "pull"
        assert abs(plan.cost - ref.cost) <= COST_TOL
    for name, seed, n, knows in LOOKS:
        plan, ref, _ = both(seed, n, knows, name, f"{name}:opening_filter=false")
        c0 = plan.component(Kind.OBSERVATION)
        assert c0 is not None and c0.cost > 0.05, describe(seed, n, knows, name, plan, ref)
        assert abs(plan.cost - ref.cost) <= COST_TOL


def test_the_opening_filters_open_space_fix_where_it_matters() -> None:
    """check-new-opening's open-space fix (notes, section 5, rule 3): an obstacle with no
    blocking area before (no entity within 2r) cannot be judged, so every move is worth
    a ``c3``. It matters only where a gap wider than 2r still blocks the robot in the
    grid (its free band, 3 cm, holds no cell centre): here a box in a 1.3 m corridor,
    0.43 m from either wall (2r = 0.4 m), the corridor's only way east. The box must be
    pushed out of the corridor, and wherever the robot can then pass it, it stands
    within 2r of a pillar in front of the mouth: a blocking area after, none before,
    which rule 5 alone reads as "no opening". With the fix, the filtered planner finds
    the plan the filter-off planner and the filtered reference find (the same cost);
    without it, none."""
    walls = [
        Wall("s", rect(1.5, 0.0, 4.0, 1.0)),
        Wall("n", rect(1.5, 2.3, 4.0, 3.3)),
        Wall("pillar", rect(5.1, 1.3, 5.4, 2.0)),
    ]
    box = Obstacle("b", "box", rect(2.0, 1.43, 2.6, 1.87))
    s = make_scenario(
        (7.0, 3.3), walls, [box], [], start=Pose(0.8, 1.65, 0.0),
        goals=(Pose(6.3, 1.65, 0.0),), radius=0.2, algorithm="namo",
    )  # fmt: skip
    k = knowledge_of(s)
    goal = s.robot.goals[0]
    others = [w.polygon for w in s.world.walls]
    check = RefOpening(box.polygon, others, goal.xy, s.robot.radius)
    assert not check.before  # open space: no blocking area before
    plan = make_planner("namo", s).make_plan(k, s.robot.start, goal)
    off = make_planner("namo:opening_filter=false", s).make_plan(k, s.robot.start, goal)
    ref = reference_for(s, k, social=False, opening_filter=True)
    assert off.found and off.obstacle_id == "b"  # no way east without moving the box
    assert ref.found and abs(ref.cost - off.cost) < COST_TOL
    assert plan.found and plan.obstacle_id == "b", plan
    assert abs(plan.cost - ref.cost) < COST_TOL
    assert plan.action is not None
    ux, uy = plan.action.direction
    d = plan.push_distance
    end = shapely.transform(box.polygon, lambda c: c + (ux * d, uy * d))
    assert check.blocking_areas(end) and check(end)  # near the pillar, judged open
