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

Whoever made it, each entry is also put to an **ideal robot** (:func:`escape`): one
that knows where that person will walk and moves in any direction at the robot's pace
without turning. Starting where the robot was when it saw them, can it keep out of that
person's space (the metric's rule, at every step) until :data:`AFTER_S` after the robot
left it, among the walls, obstacles and other people's bodies of the run (each person
alone: keeping out of one person's space may take it into another's)? The set of
places it can be in is grown by a step at every step of the run and cut by that
person's space, twice over:

- the **outer bound**: cells of one step, a robot anywhere in a cell, grown by one
  cell (diagonals too: faster than any robot) and cut only where the whole cell is
  inside: when even this set runs empty, no robot of that pace could have kept out
  without the person walking otherwise (their path is the run's, which a robot
  elsewhere might have changed): ``unavoidable``;
- a **robot the executor could drive**: points half a step apart, from each to those
  at most a step away, cut where the metric puts its centre inside: when this one
  keeps out, the entry was ``avoidable``;
- in between (the outer bound keeps out, the driven robot does not): ``borderline``.

It is asked with two kinds of knowledge:

- ``foresight``: knowing the person's whole path from the robot's first sighting of
  them in the :data:`LOOKBACK_S` before the entry (a perfect predictor of people);
- ``constant``: knowing it only from the first sighting since their last change of
  motion (from the step after which their velocity stays within :data:`SAME_MOTION`
  m/s of what it is at the entry: what a constant-velocity prediction, the robot's,
  can know).

Each says ``avoidable``, ``borderline``, ``unavoidable`` (also when the robot first saw
that motion at the entry's step itself) or ``unseen`` (not seen in that time: the
robot's sensors face elsewhere), with the seconds before the entry of that first
sighting.
The person's last change of motion is named too (``change``: ``started`` from standing,
``stopped``, ``turned``, ``changed pace``, ``none`` in :data:`LOOKBACK_S`), with how long
before the entry it was; the totals at the end count the entries people made that the
constant-velocity robot could not avoid by that change.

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

import numpy as np
import shapely
from scipy import ndimage
from shapely.geometry import Point, box

from snamo.geometry import CONTACT_TOL
from snamo.people.proxemics import personal_space_intrusion, personal_space_polygon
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
#: The ideal robot (:func:`escape`) knows a person's path at most this long (s) before
#: the entry, or (``constant``) since their velocity last differed from the entry's by
#: more than this (m/s),
LOOKBACK_S = 10.0
SAME_MOTION = 0.25
#: and must keep out of their space until this long (s) after the robot left it.
AFTER_S = 1.0
#: A change of motion is a start when the person stood this long (s) before it, a turn
#: when their heading changed by more than this (radians), else a change of pace.
STARTED_S = 1.0
TURNED_RAD = math.radians(30.0)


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
    #: the ideal robot's verdicts (module doc, :func:`escape`): "avoidable",
    #: "borderline", "unavoidable" or "unseen", knowing the person's path from the first sighting in
    #: LOOKBACK_S (foresight) or since their last change of motion (constant), and
    #: how many seconds before the entry that sighting was (None: unseen)
    foresight: str
    foresight_s: float | None
    constant: str
    constant_s: float | None
    #: the person's last change of motion before the entry (within LOOKBACK_S):
    #: "started" (from standing), "stopped", "turned", "changed pace", or "none"
    change: str
    change_s: float | None  # how long before the entry it was (None: none)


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


def _since(steps: list[Any], i: int, pid: str, dt: float, same: float | None) -> int:
    """The first step of ``steps[: i + 1]`` (same goal, at most :data:`LOOKBACK_S`
    back) from which person ``pid`` moves within ``same`` m/s of their velocity at step
    ``i`` (None: any motion)."""
    vx, vy = _person(steps[i], pid).velocity
    k = i
    while k > 0 and steps[k - 1].goal == steps[i].goal and (i - k + 1) * dt <= LOOKBACK_S:
        ux, uy = _person(steps[k - 1], pid).velocity
        if same is not None and math.hypot(ux - vx, uy - vy) > same:
            break
        k -= 1
    return k


def last_change(steps: list[Any], i: int, pid: str, dt: float) -> tuple[str, float | None]:
    """What person ``pid``'s last change of motion before ``steps[i]`` was (the step
    :func:`_since` finds, at :data:`SAME_MOTION`): "stopped"; "started" (standing in the
    :data:`STARTED_S` before it); "turned" (heading by more than :data:`TURNED_RAD`);
    "changed pace"; "none" within :data:`LOOKBACK_S` (or the goal); and how long before
    the entry."""
    k = _since(steps, i, pid, dt, SAME_MOTION)
    if k == 0 or steps[k - 1].goal != steps[i].goal or (i - k + 1) * dt > LOOKBACK_S:
        return "none", None
    h0, h1 = _person(steps[k - 1], pid), _person(steps[k], pid)
    stood = any(
        _person(q, pid).speed < STANDING_SPEED
        for q in steps[max(0, k - round(STARTED_S / dt)) : k]
        if q.goal == steps[i].goal
    )
    if h1.speed < STANDING_SPEED:
        kind = "stopped"
    elif stood:
        kind = "started"  # from a stop, speeding up since
    else:
        a0 = math.atan2(h0.velocity[1], h0.velocity[0])
        a1 = math.atan2(h1.velocity[1], h1.velocity[0])
        turn = abs(math.remainder(a1 - a0, math.tau))
        kind = "turned" if turn > TURNED_RAD else "changed pace"
    return kind, round((i - k) * dt, 3)


def foresee(
    sim: Simulation, steps: list[Any], i: int, end: int, pid: str, walls: list[Any],
    seen: dict[str, list[float]] | None, same: float | None,
) -> tuple[str, float | None]:  # fmt: skip
    """The ideal robot's verdict on the entry at ``steps[i]`` into ``pid``'s space
    (module doc), kept out until ``steps[end]``, knowing the person's path from their
    first sighting since :func:`_since` (``same``), and how long before the entry that
    sighting was. ``seen``: :func:`sightings` (None: seen at every step)."""
    k = _since(steps, i, pid, sim.dt, same)
    if seen is not None:
        at = {round(q / sim.dt) for q in seen.get(pid, ())}
        k = next((q for q in range(k, i + 1) if round(steps[q].t / sim.dt) in at), -1)
    if k < 0:
        return "unseen", None
    known = round((i - k) * sim.dt, 3)
    if k == i:
        return "unavoidable", known  # seen at the entry's step: no step left to act
    people = sim.scenario.people
    args = (steps, k, end, pid, walls, sim.truth.bounds, sim.radius, sim.step_length,
            people.personal_space_m, people.front_time_s)  # fmt: skip
    if not escape(*args, outer=True):
        return "unavoidable", known
    return ("avoidable" if escape(*args, outer=False) else "borderline"), known


def escape(
    steps: list[Any], k0: int, end: int, pid: str, walls: list[Any],
    bounds: tuple[float, float, float, float], radius: float, step: float,
    personal_space_m: float, front_time_s: float, *, outer: bool = True,
) -> bool:  # fmt: skip
    """Can an ideal robot keep out (:func:`kept_out`: where it can be at the end)?"""
    args = (steps, k0, end, pid, walls, bounds, radius, step, personal_space_m, front_time_s)
    return bool(kept_out(*args, outer=outer)[2].any())


def kept_out(
    steps: list[Any], k0: int, end: int, pid: str, walls: list[Any],
    bounds: tuple[float, float, float, float], radius: float, step: float,
    personal_space_m: float, front_time_s: float, *, outer: bool = True,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Where an ideal robot (module doc) that is at ``steps[k0]``'s pose, moving at most
    ``step`` (m) a step, can be at ``steps[end]`` having kept out of person ``pid``'s
    space at every step since: ``(x, y, can)``, the grid's points and a mask of them
    (all False once the set runs empty).

    ``outer``: the bound no robot beats (cells of ``step``, a robot anywhere in a cell,
    grown by one cell a step, diagonals too, cut only where the whole cell is inside):
    when its set runs empty, no robot could keep out. Else the robot on a lattice of
    ``step / 2`` that moves from point to point at most ``step`` away and is cut where
    the metric's own rule puts its centre inside (walls, bodies: overlap): when its set
    does not run empty, that robot, which the executor could drive, keeps out."""
    cell = step if outer else step / 2
    slack = cell * math.sqrt(0.5) if outer else 0.0  # cut when all of the cell is inside
    x0, y0, x1, y1 = bounds
    nx, ny = max(1, math.ceil((x1 - x0) / cell)), max(1, math.ceil((y1 - y0) / cell))
    gx, gy = np.meshgrid(x0 + (np.arange(nx) + 0.5) * cell, y0 + (np.arange(ny) + 0.5) * cell)
    pts = shapely.points(gx, gy)  # (ny, nx)
    solid = shapely.union_all([w.polygon for w in walls] + list(steps[k0].truth.values()))
    edge = np.minimum(np.minimum(gx - x0, x1 - gx), np.minimum(gy - y0, y1 - gy))
    fixed = edge < radius - slack
    if not solid.is_empty:
        fixed |= shapely.distance(pts, solid) < radius - slack
    p = steps[k0].pose
    if outer:  # the cell it is in, and one cell on
        grow = np.ones((3, 3), bool)
        row = min(max(int((p.y - y0) / cell), 0), ny - 1)
        col = min(max(int((p.x - x0) / cell), 0), nx - 1)
        can = np.zeros(gx.shape, bool)
        can[row, col] = True
        can = ndimage.binary_dilation(can, grow)
    else:  # the lattice points a step away, then steps between them (2 points)
        o = np.arange(-2, 3)
        grow = (o[:, None] ** 2 + o[None, :] ** 2) <= 4
        can = np.hypot(gx - p.x, gy - p.y) <= step
    tol = CONTACT_TOL if not outer else CONTACT_TOL + slack
    for k, s in enumerate(steps[k0 + 1 : end + 1]):
        if k:
            can = ndimage.binary_dilation(can, grow)
        can &= ~fixed
        for h in s.humans:
            d = np.hypot(gx - h.x, gy - h.y)
            if h.id != pid:
                can &= d >= h.radius + radius - slack
                continue
            near = can & (d < h.radius + personal_space_m + front_time_s * h.speed + radius)
            space = personal_space_polygon(h, personal_space_m, front_time_s)
            can[near] = shapely.distance(pts[near], space) >= radius - tol
        if not can.any():
            break
    return gx, gy, can


def entries(sim: Simulation, trace: Any, seen: dict[str, list[float]] | None = None) -> list[Entry]:
    """The personal-space entries of a finished one-robot run with a recorded trace;
    ``seen``: the times each person was seen at (:func:`sightings`; None: as if the
    robot had seen everyone at every step)."""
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
            end = min(j + 1 + round(AFTER_S / sim.dt), len(steps) - 1)
            while steps[end].goal != goal:
                end -= 1
            ahead = foresee(sim, steps, i, end, pid, walls, seen, None)
            cv = foresee(sim, steps, i, end, pid, walls, seen, SAME_MOTION)
            change = last_change(steps, i, pid, sim.dt)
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
                    *ahead,
                    *cv,
                    *change,
                )
            )
        for e in s.events:
            if not _quiet(e):
                event = e
                passing = passing or e.endswith("passing")
        inside, last = now, xy
    return out


def sightings(sim: Simulation) -> dict[str, list[float]]:
    """Record, as ``sim`` runs, the times its sensors see each person at (they put
    each sighting into the robot's knowledge, ``Knowledge.see_human``)."""
    out: dict[str, list[float]] = {}
    see = sim.knowledge.see_human

    def record(h: Any) -> None:
        out.setdefault(h.id, []).append(h.time_s)
        see(h)

    sim.knowledge.see_human = record
    return out


def _verdict(v: str, s: float | None) -> str:
    return v if s is None else f"{v} (seen {s:.1f} s before)"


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
    seen = sightings(sim)
    res = sim.run()
    got = entries(sim, res.trace, seen)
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
                    c += f"; ideal robot: {_verdict(e.foresight, e.foresight_s)} with foresight"
                    c += f", {_verdict(e.constant, e.constant_s)} at constant velocity"
                    if e.change_s is not None:
                        c += f" (they {e.change} {e.change_s:.1f} s before)"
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
    every = [e for row in rows for e in row["entries"]]
    for who, mine in (("the person", True), ("the robot", False)):
        pairs = Counter((e["foresight"], e["constant"]) for e in every if e["by_person"] is mine)
        if pairs:
            print(f"entries by {who}, ideal robot with foresight / at constant velocity:")
            for (f, c), n in sorted(pairs.items()):
                print(f"  {n:4d}  {f} / {c}")
    late = Counter(e["change"] for e in every if e["by_person"] and e["constant"] == "unavoidable")
    if late:
        print(f"entries by the person unavoidable at constant velocity, by change: {dict(late)}")
    if a.json:
        a.json.write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
