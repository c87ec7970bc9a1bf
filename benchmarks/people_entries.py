"""Every personal-space entry of a run, one by one: who made it and why (issue 22).

Run ``python benchmarks/people_entries.py --seeds 4 --people 5 --planners snamo`` (the
jobs of ``bench_people.py``, the same worlds, step limit and expansion bound) for a
table of each entry of the robot's disc into someone's personal space: when, whose
space, who moved (the robot, or the person: the metric's rule, ``PeopleMeter``), what
the robot was doing (its action and the guard's last event), whether the person stood
or walked, and, for an entry the robot made, whether its plan was a *pass* of someone
standing in the way for good (the plan's ``blocked_by`` names them, after a "...:
passing" event of the goal), how long it stayed inside, how near it came, and the
**most clearance the passage allowed**: the largest surface distance to that person
at which the robot's disc could still have got from where it was before the entry to
where it was when it left their space, in the true world of that step (walls and
obstacles where they stood, the other people's bodies), found by bisection on the
connectivity of the free space (``max_clearance``). Below the personal space
(``personal_space_m``, 0.45 m by default), no way round that person kept out of their
space without moving an obstacle; above it, the entry was avoidable.

The entries are recomputed from the run's trace by the meter's own rule (the robot's
disc after a step against each person's outline, :func:`~snamo.people.proxemics.
personal_space_intrusion`; an entry the person made: the robot where it stood before
that step was already inside), and checked against the report's counts.
``--json FILE`` writes the entries.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections import Counter
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import shapely
from shapely.geometry import Point, box

from snamo.people.proxemics import personal_space_intrusion
from snamo.planners.config import EXPANSION_BUDGET_ENV
from snamo.sim.simulator import SimOptions, Simulation

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_people  # the benchmark's worlds, step limit and bound

#: Below this speed (m/s) a person counts as standing (``proxemics.STANDING_SPEED``).
STANDING_SPEED = 0.05
#: Bisection steps of :func:`max_clearance` (0.45 m / 2**12: 0.1 mm).
BISECT = 12
#: Events that say nothing of what the robot does (sensing, the crowd's own moves).
QUIET = ("saw person", "seen ", "identified", "unidentifiable", "push of ")
QUIET_END = ("walking", "waiting", "aside", "standing", "(stuck)")


@dataclass(frozen=True)
class Entry:
    step: int
    t: float
    goal: int
    person: str
    by_person: bool  # the person's move (the robot was inside from where it stood)
    person_walking: bool
    action: str  # the robot's action at the step ("transit", "rotate", "wait", "push", ...)
    event: str  # the guard's last event of the goal before the entry ("" if none)
    kind: str  # "person" (by the person), "pass", or the robot's action otherwise
    inside_s: float  # seconds inside that person's space from the entry on
    least_m: float  # least surface distance robot-person while inside
    max_clearance_m: float | None  # robot-made only: the passage's most clearance


def _quiet(e: str) -> bool:
    return e.startswith(QUIET) or e.endswith(QUIET_END)


def _person(step: Any, pid: str) -> Any:
    return next(h for h in step.humans if h.id == pid)


def max_clearance(
    step: Any, walls: list[Any], bounds: tuple[float, float, float, float], radius: float,
    pid: str, a: tuple[float, float], b: tuple[float, float], upper: float,
) -> float:  # fmt: skip
    """The largest surface distance (up to ``upper``) to person ``pid`` at which a disc
    of ``radius`` gets from ``a`` to ``b`` in the true world of ``step`` (its walls and
    obstacles, the other people's bodies): bisection on whether ``a`` and ``b`` lie in
    one piece of the free space less the disc round that person. ``upper`` when even
    that leaves a way (then the entry was avoidable)."""
    h = _person(step, pid)
    solid = shapely.union_all([w.polygon for w in walls] + list(step.truth.values()))
    x0, y0, x1, y1 = bounds
    free = box(x0 + radius, y0 + radius, x1 - radius, y1 - radius).difference(
        solid.buffer(radius, quad_segs=16)
    )
    bodies = [Point(o.x, o.y).buffer(o.radius + radius, 32) for o in step.humans if o.id != pid]
    if bodies:
        free = free.difference(shapely.union_all(bodies))
    pa, pb = Point(a), Point(b)

    def joined(d: float) -> bool:
        f = free.difference(Point(h.x, h.y).buffer(h.radius + radius + d, 64))
        parts = getattr(f, "geoms", [f])
        return any(p.distance(pa) < 1e-6 and p.distance(pb) < 1e-6 for p in parts)

    if joined(upper):
        return upper
    lo, hi = 0.0, upper
    if not joined(lo):
        return 0.0
    for _ in range(BISECT):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if joined(mid) else (lo, mid)
    return lo


def entries(sim: Simulation, trace: Any) -> list[Entry]:
    """The personal-space entries of a finished one-robot run with a recorded trace."""
    people = sim.scenario.people
    ps, ft, r = people.personal_space_m, people.front_time_s, sim.radius
    steps = [s for s in trace.steps if s.action != "idle"]  # the meter sees stepped states
    walls = list(sim.truth.walls)
    out: list[Entry] = []
    inside: set[str] = set()
    last: tuple[float, float] | None = None
    goal = -1
    event, passing = "", False
    for i, s in enumerate(steps):
        if s.goal != goal:
            goal, inside, event, passing = s.goal, set(), "", False
        xy = (s.pose.x, s.pose.y)
        now = {h.id for h in s.humans if personal_space_intrusion(xy, r, h, ps, ft)}
        before = last if last is not None else xy
        for pid in sorted(now - inside):
            h = _person(s, pid)
            by_person = personal_space_intrusion(before, r, h, ps, ft)
            j = i
            while j + 1 < len(steps) and steps[j + 1].goal == goal:
                q = steps[j + 1]
                if not personal_space_intrusion((q.pose.x, q.pose.y), r, _person(q, pid), ps, ft):
                    break
                j += 1
            least = min(
                math.hypot(q.pose.x - _person(q, pid).x, q.pose.y - _person(q, pid).y)
                - r - _person(q, pid).radius
                for q in steps[i : j + 1]
            )  # fmt: skip
            plan = trace.plans[s.plan].plan if 0 <= s.plan < len(trace.plans) else None
            kind = "person" if by_person else s.action
            clear = None
            if not by_person:
                if passing and plan is not None and pid in plan.blocked_by:
                    kind = "pass"
                after = steps[min(j + 1, len(steps) - 1)].pose
                clear = max_clearance(
                    s, walls, sim.truth.bounds, r, pid, before, (after.x, after.y), ps
                )
            out.append(
                Entry(
                    s.index,
                    round(s.t, 3),
                    goal,
                    pid,
                    by_person,
                    math.hypot(*h.velocity) >= STANDING_SPEED,
                    s.action,
                    next((e for e in reversed(s.events) if not _quiet(e)), event),
                    kind,
                    round((j - i + 1) * sim.dt, 3),
                    round(least, 4),
                    None if clear is None else round(clear, 4),
                )
            )
        for e in s.events:
            if not _quiet(e):
                event = e
                passing = passing or e.endswith("passing")
        inside, last = now, xy
    return out


def run_job(seed: int, humans: int, spec: str) -> tuple[dict[str, Any], list[Entry]]:
    """One ``bench_people.py`` job with its trace recorded: its counts and entries."""
    s = bench_people.world(seed, humans)
    if spec.endswith("+ask"):
        import dataclasses

        spec = spec.removesuffix("+ask")
        s = dataclasses.replace(
            s, robots=tuple(dataclasses.replace(r, ask_to_pass=True) for r in s.robots)
        )
    opts = SimOptions(record_trace=True, max_steps_per_goal=bench_people.MAX_STEPS)
    sim = Simulation(s, spec, 0, opts)
    res = sim.run()
    got = entries(sim, res.trace)
    goals = res.report.goals
    counts = {
        "reached": sum(g.reached for g in goals),
        "goals": len(goals),
        "intrusions": sum(g.personal_space_intrusions for g in goals),
        "intrusions_by_person": sum(g.personal_space_intrusions_by_person for g in goals),
    }
    mine = (len(got), sum(e.by_person for e in got))
    if mine != (counts["intrusions"], counts["intrusions_by_person"]):
        raise RuntimeError(f"entries {mine} do not match the report's counts {counts}")
    return counts, got


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0", help="comma-separated world seeds")
    ap.add_argument("--people", default="5", help="comma-separated people counts")
    ap.add_argument("--planners", default="snamo", help="comma-separated planner specs")
    ap.add_argument("--json", type=Path, help="write the entries to this file")
    a = ap.parse_args(argv)
    os.environ.setdefault(EXPANSION_BUDGET_ENV, str(bench_people.EXPANSION_BUDGET))
    rows = []
    for k in (int(x) for x in a.people.split(",")):
        for spec in a.planners.split(","):
            for seed in (int(x) for x in a.seeds.split(",")):
                counts, got = run_job(seed, k, spec)
                print(
                    f"seed {seed}, {k} people, {spec}: {counts['reached']}/{counts['goals']}, "
                    f"{counts['intrusions']} ({counts['intrusions_by_person']}) entries; "
                    f"{dict(Counter(e.kind for e in got))}"
                )
                for e in got:
                    c = "" if e.max_clearance_m is None else f", passage {e.max_clearance_m:.3f} m"
                    print(
                        f"  {e.t:7.1f} s goal {e.goal + 1} {e.person} "
                        f"({'walking' if e.person_walking else 'standing'}): {e.kind}, "
                        f"robot {e.action}, inside {e.inside_s:.1f} s, least {e.least_m:.3f} m"
                        f"{c}; last event: {e.event or '-'}"
                    )
                rows.append(
                    {"seed": seed, "humans": k, "planner": spec, **counts,
                     "entries": [asdict(e) for e in got]}
                )  # fmt: skip
    if a.json:
        a.json.write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
