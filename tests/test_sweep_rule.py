"""One swept-footprint rule for the planner and the executor (issue 19, item 4).

The planner's push simulation and the simulator's execution decide whether a push
meets something by the same function (:mod:`snamo.world.sweep`). So, with complete
knowledge of a static world, every push a planner plans is carried out to its end:
the executor never stops it (a stopped push blacklists its obstacle for nothing).
"""

from __future__ import annotations

import numpy as np
import shapely
from hypothesis import example, given, settings
from hypothesis import strategies as st

from random_worlds import small_world
from snamo.geometry import CONTACT_TOL
from snamo.sim.simulator import SimOptions, Simulation
from snamo.world.sweep import shrunk_vertices, swept_footprint, swept_hulls

OPTS = SimOptions(diagnose=False, record_trace=False, max_plans_per_goal=5)
PLANNERS = ("namo", "snamo", "namo:opening_filter=false", "snamo:opening_filter=false")


@settings(max_examples=2 * settings.default.max_examples)
@given(
    seed=st.integers(0, 2**20),
    n=st.integers(1, 6),
    radius=st.floats(0.15, 0.25),
    planner=st.sampled_from(PLANNERS),
)
# Before the rule was shared: the planner swept the shrunk footprint, the executor
# shrank the swept hull (stricter near corners), and stopped these pushes 1.4 mm into
# another obstacle and 2.45 mm into a wall.
@example(seed=5120, n=3, radius=0.2, planner="snamo:opening_filter=false")
@example(seed=781, n=4, radius=0.15, planner="namo")
@example(seed=781, n=4, radius=0.15, planner="snamo")
def test_no_planned_push_is_stopped_by_the_executor(
    seed: int, n: int, radius: float, planner: str
) -> None:
    """Complete knowledge, a static world: the first plan runs to the goal as planned."""
    s = small_world(seed, n, radius=radius)
    sim = Simulation(s, planner, options=OPTS)
    res = sim.run()
    g = res.report.goals[0]
    why = (seed, n, radius, planner, g.failure)
    assert g.failed_pushes == 0, why
    first = res.trace.plans[0].plan
    if first.found:  # nothing to learn: one plan, carried out to the goal
        assert g.reached and g.plans == 1, why
        assert g.pushes == (1 if first.obstacle_id is not None else 0), why


def _convex(rng: np.random.Generator) -> shapely.Polygon:
    pts = rng.uniform(-0.3, 0.3, size=(int(rng.integers(3, 9)), 2))
    return shapely.convex_hull(shapely.multipoints(pts))


@settings(max_examples=settings.default.max_examples)
@given(seed=st.integers(0, 2**20), parts=st.integers(2, 7))
def test_the_sweep_of_a_push_is_the_union_of_the_sweeps_of_its_steps(seed: int, parts: int) -> None:
    """Why one rule suffices: a push checked in the planner's unit steps and executed in
    the simulator's (other) steps meets exactly the same things. Checked against an
    independent construction: the shrunk footprint (every edge moved in by the
    tolerance) at many instants of the move, and the hull of both ends."""
    rng = np.random.default_rng(seed)
    poly = _convex(rng)
    if poly.area < 1e-3:
        return
    d = rng.uniform(-1.0, 1.0, size=2)
    whole = swept_footprint(poly, *d)
    cuts = np.sort(rng.uniform(0.0, 1.0, size=parts - 1))
    ts = np.concatenate([[0.0], cuts, [1.0]])
    v = shrunk_vertices(poly)
    pieces = swept_hulls(v, ts[:-1, None] * d, ts[1:, None] * d)
    union = shapely.union_all(pieces)
    assert union.symmetric_difference(whole).area < 1e-9
    # Independent: the footprint shrunk by the tolerance, at 200 instants, lies in the
    # sweep; and the sweep lies within the tolerance of the unshrunk footprint's sweep.
    shrunk = poly.buffer(-CONTACT_TOL, join_style="mitre")
    for t in np.linspace(0.0, 1.0, 200):
        at = shapely.affinity.translate(shrunk, *(t * d))
        assert at.difference(whole).area < 1e-12
    full = shapely.convex_hull(shapely.union(poly, shapely.affinity.translate(poly, *d)))
    assert whole.within(full.buffer(1e-9))


def test_a_corner_passing_under_a_wall_is_judged_as_at_rest() -> None:
    """A triangle (apex angle 53 degrees) pushed along under a wall that comes 1.5 mm
    below its apex. At rest, the safety invariant's rule (the footprint shrunk by the
    tolerance meets nothing: the apex goes down 2.2 mm) says it is free at every
    instant of the move, so the move is free. Shrinking the swept hull instead (the
    executor's former rule) moved the top edge down by only 1 mm: it met the wall."""
    tri = shapely.Polygon([(0.0, 0.0), (0.4, 0.0), (0.2, 0.4)])
    wall = shapely.box(-1.0, 0.4 - 0.0015, 1.0, 0.6)
    for t in np.linspace(0.0, 0.5, 51):
        at = shapely.affinity.translate(tri, t, 0.0).buffer(-CONTACT_TOL, join_style="mitre")
        assert not at.intersects(wall)
    assert not swept_footprint(tri, 0.5, 0.0).intersects(wall)
    old = shapely.convex_hull(shapely.union(tri, shapely.affinity.translate(tri, 0.5, 0.0))).buffer(
        -CONTACT_TOL, join_style="mitre"
    )
    assert old.intersects(wall)
