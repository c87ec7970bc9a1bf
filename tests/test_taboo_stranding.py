"""A box is never stranded in a taboo zone (issue 19, item 5)."""

from __future__ import annotations

from snamo import load_scenario
from snamo.sim.simulator import SimOptions, run_scenario

NO_DIAG = SimOptions(diagnose=False)


def test_a_step_limit_in_the_middle_of_a_push_finishes_the_push() -> None:
    """S-NAMO's first push of the two-room world takes its box out of the bottom doorway
    zone. A step limit that falls while the box is still in the zone lets the push end
    (bounded: its remaining steps) before the goal stops: the box is left out of the
    zone, as planned, and the goal fails on its limit."""
    s = load_scenario()
    full = run_scenario(s, "snamo", options=NO_DIAG)
    steps = [st for st in full.trace.steps if st.goal == 0 and st.action != "idle"]
    pushing = [i for i, st in enumerate(steps) if st.pushed is not None]
    first, last = pushing[0], pushing[-1]
    assert last - first > 6
    for limit in (first + 1, (first + last) // 2, last):
        res = run_scenario(s, "snamo", options=SimOptions(diagnose=False, max_steps_per_goal=limit))
        g = res.report.goals[0]
        assert not g.reached and g.failure == f"step limit ({limit}) reached"
        assert g.steps == last + 1  # the push's last step, not one more
        assert g.taboo_intrusions == 0 and g.taboo_intrusion_area == 0.0, limit
        oid = steps[first].pushed
        assert res.truth.obstacles[oid].polygon.equals_exact(steps[last].truth[oid], 1e-9)
