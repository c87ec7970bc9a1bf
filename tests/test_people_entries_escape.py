"""benchmarks/people_entries.py's ideal robot (``escape``, issue 22): could a robot that
knew a person's walk have kept out of their personal space? Hand-computed corridors and
rooms, and its soundness against robot paths that the metric's own rule says keep out."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from types import SimpleNamespace
from typing import Any

from hypothesis import example, given, settings
from hypothesis import strategies as st
from shapely.geometry import box

from snamo.people.proxemics import personal_space_intrusion
from snamo.people.state import HumanState

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
import people_entries

R = 0.2  # the robot's radius
CELL = 0.05  # its step (m) at 0.5 m/s every 0.1 s
DT = 0.1
SPACE, FRONT = 0.45, 1.0  # people's defaults


def walker(x: float, y: float, vx: float, vy: float, radius: float = 0.25) -> HumanState:
    return HumanState("h", (x, y), (vx, vy), radius, math.atan2(vy, vx) if vx or vy else 0.0)


def steps_of(robot: tuple[float, float], people: list[list[HumanState]]) -> list[Any]:
    """One step per entry of ``people`` (the people then); the robot stays at ``robot``
    (only the first step's pose matters to ``escape``)."""
    pose = SimpleNamespace(x=robot[0], y=robot[1])
    return [
        SimpleNamespace(t=k * DT, goal=0, pose=pose, humans=tuple(hs), truth={})
        for k, hs in enumerate(people)
    ]


def straight(x0: float, y: float, v: float, walk_s: float, stand_s: float) -> list[list[Any]]:
    """A walker along y from x0 at v m/s for walk_s seconds, then standing."""
    n, m = round(walk_s / DT), round(stand_s / DT)
    walking = [[walker(x0 + v * k * DT, y, v, 0.0)] for k in range(n + 1)]
    x_end = x0 + v * n * DT
    return walking + [[walker(x_end, y, 0.0, 0.0)] for _ in range(m)]


def wall(x0: float, y0: float, x1: float, y1: float) -> Any:
    return SimpleNamespace(polygon=box(x0, y0, x1, y1))


def corridor(closed_at: float) -> list[Any]:
    """A corridor 0.5 m wide along y 1 (the robot's centre between y 0.95 and 1.05, in
    a 10 m x 4 m world), closed at x ``closed_at`` (a wall below it)."""
    walls = [wall(0, 0, 10, 0.75), wall(0, 1.25, 10, 4)]
    return walls + ([wall(0, 0, closed_at, 4)] if closed_at > 0 else [])


def test_fleeing_down_a_corridor_from_a_faster_walker() -> None:
    """The robot at x 4.0 in a long corridor, a walker from x 7.0 at 1 m/s coming down
    it. Their space reaches 0.25 + 0.45 + 1.0 m ahead of their centre, 1.9 m to the
    robot's centre: 1.1 m of margin, which the walker closes at 0.5 m/s against the
    robot fleeing at its 0.5 m/s: the space catches it after 2.2 s (2.3 s in the ideal
    robot's cells, whose first centre is at x 4.025 and which may come 0.035 m nearer).
    A walker who stops after 2.0 s is avoidable, one who walks 2.5 s is not. Closed at x
    3.0 (the robot's centre beyond 3.2, 3.165 for the ideal robot), a walk of 1.5 s (to
    x 5.5: the robot must be below 3.6) is avoidable, one of 2.0 s (to x 5.0: below
    3.1) is not; the same 3 m nearer the world's edge, which closes it as the wall
    did."""
    bounds = (0.0, 0.0, 10.0, 4.0)

    def escapes(walls: list[Any], walk_s: float, shift: float = 0.0) -> bool:
        """Both robots agree here (the driven one's thresholds are 2.18 s, 3.21 m and
        0.21 m: its lattice points start 1.25 cm off the robot's centre)."""
        steps = steps_of((4.0 - shift, 1.0), straight(7.0 - shift, 1.0, -1.0, walk_s, 1.0))
        n = len(steps) - 1
        args = (steps, 0, n, "h", walls, bounds, R, CELL, SPACE, FRONT)
        outer = people_entries.escape(*args, outer=True)
        assert people_entries.escape(*args, outer=False) == outer
        return outer

    assert escapes(corridor(0.0), 2.0)
    assert not escapes(corridor(0.0), 2.5)
    assert escapes(corridor(3.0), 1.5)
    assert not escapes(corridor(3.0), 2.0)
    assert escapes(corridor(0.0), 1.5, shift=3.0)
    assert not escapes(corridor(0.0), 2.0, shift=3.0)


def both(steps: list[Any], walls: list[Any], bounds: tuple[float, ...]) -> tuple[bool, bool]:
    """(the outer bound keeps out, the driven robot keeps out) over all of ``steps``."""
    args = (steps, 0, len(steps) - 1, "h", walls, bounds, R, CELL, SPACE, FRONT)
    return people_entries.escape(*args, outer=True), people_entries.escape(*args, outer=False)


def test_in_an_open_room_the_robot_steps_aside() -> None:
    """The walker in a 6 m x 6 m room, coming straight at the robot from 4 m away, on to
    x 1.0: beside them their space reaches only 0.9 m (centre to centre), and the robot
    walking straight across their way stays ahead of their front lobe (at 1.5 s it is
    0.75 m aside, 2.6 m from them, outside the 1.8 m their space then reaches there):
    avoidable, by both robots."""
    steps = steps_of((1.0, 3.0), straight(5.0, 3.0, -1.0, 4.0, 1.0))
    assert both(steps, [], (0.0, 0.0, 6.0, 6.0)) == (True, True)


def test_other_peoples_bodies_block_the_ideal_robot_too() -> None:
    """The walker of the open room, and a wall behind the robot (its centre beyond x
    0.945 in the outer bound's cells): three people standing round the robot, 0.5 m from
    its centre (above, below, and between it and the walker, who walks through them:
    their paths are given), leave it a pocket (the gaps between them are 0.35 m from
    both, less than a body and the robot's radius): it cannot step aside, and the
    walker's space reaches 1.9 m ahead: unavoidable, even for the outer bound. Without
    them: avoidable, by both."""
    walls = [wall(0, 0, 0.78, 6)]
    walk = straight(5.0, 3.0, -1.0, 4.0, 1.0)
    standing = [HumanState(q, xy, (0.0, 0.0), 0.25, 0.0)
                for q, xy in (("a", (1.0, 3.5)), ("b", (1.0, 2.5)), ("c", (1.5, 3.0)))]  # fmt: skip
    bounds = (0.0, 0.0, 6.0, 6.0)
    assert both(steps_of((1.0, 3.0), [[*hs, *standing] for hs in walk]), walls, bounds) == (
        False,
        False,
    )
    assert both(steps_of((1.0, 3.0), walk), walls, bounds) == (True, True)


def test_a_robot_the_metric_keeps_out_by_a_hair_is_avoidable() -> None:
    """The robot standing against the room's lower edge (its centre at y 0.2125, a point
    of the driven robot's lattice) while a walker passes along y = 0.2125 + d at 1 m/s,
    d the least offset (found by bisection on the metric's own rule,
    ``personal_space_intrusion``) at which the standing robot stays out at every step,
    plus 1 mm: staying put keeps out, so both robots keep out (the outer bound cuts a
    cell only when all of it is inside; the driven robot may stay on its point)."""
    at = (3.0125, 0.2125)

    def path(d: float) -> list[list[HumanState]]:
        return [[walker(0.5 + 0.1 * k, at[1] + d, 1.0, 0.0)] for k in range(51)]

    def out(d: float) -> bool:
        return not any(personal_space_intrusion(at, R, hs[0], SPACE, FRONT) for hs in path(d))

    lo, hi = 0.5, 2.0
    assert not out(lo) and out(hi)
    for _ in range(30):
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if out(mid) else (mid, hi)
    assert both(steps_of(at, path(hi + 1e-3)), [], (0.0, 0.0, 6.0, 6.0)) == (True, True)


@settings(max_examples=80, deadline=None)
@given(
    start=st.tuples(st.floats(1.0, 5.0), st.floats(1.0, 5.0)),
    person=st.tuples(st.floats(0.5, 5.5), st.floats(0.5, 5.5)),
    v=st.tuples(st.floats(-1.3, 1.3), st.floats(-1.3, 1.3)),
    moves=st.lists(st.tuples(st.floats(-math.pi, math.pi), st.floats(0.0, 1.0)), min_size=5,
                   max_size=30),
)  # fmt: skip
@example(start=(1.0, 3.0), person=(2.6, 3.0), v=(-1.0, 0.0), moves=[(math.pi / 2, 1.0)] * 10)
def test_a_path_that_keeps_out_is_never_called_unavoidable(
    start: tuple[float, float],
    person: tuple[float, float],
    v: tuple[float, float],
    moves: list[tuple[float, float]],
) -> None:
    """Soundness of the outer bound: a robot path of steps no longer than the cell that
    the metric's own rule (``personal_space_intrusion``) keeps out of a walker's space at
    every step, and inside the room, means the outer bound keeps out too."""
    x, y = start
    path = [(x, y)]
    for a, f in moves:
        x, y = x + CELL * f * math.cos(a), y + CELL * f * math.sin(a)
        path.append((x, y))
    people = [[walker(person[0] + v[0] * k * DT, person[1] + v[1] * k * DT, *v)]
              for k in range(len(path))]  # fmt: skip
    inside_room = all(R <= px <= 6.0 - R and R <= py <= 6.0 - R for px, py in path)
    out = all(
        not personal_space_intrusion(p, R, hs[0], SPACE, FRONT)
        for p, hs in zip(path[1:], people[1:], strict=True)
    )
    if not (inside_room and out):
        return
    steps = steps_of(start, people)
    assert people_entries.escape(
        steps, 0, len(steps) - 1, "h", [], (0.0, 0.0, 6.0, 6.0), R, CELL, SPACE, FRONT
    )


def driven_reference(
    start: tuple[float, float], people: list[list[HumanState]], size: float, step: float
) -> set[tuple[float, float]]:
    """A plain reference for the driven robot: the points of a lattice of ``step / 2``
    in a ``size`` square room, from the start to those at most ``step`` away, then from
    point to point at most ``step`` apart, each kept only where the robot's body is in
    the room and the metric's rule keeps it out of the walker's space: where it can be
    at the last step."""
    c = step / 2
    n = round(size / c)
    pts = [((i + 0.5) * c, (j + 0.5) * c) for i in range(n) for j in range(n)]
    pts = [q for q in pts if R <= q[0] <= size - R and R <= q[1] <= size - R]
    can = {q for q in pts if math.dist(q, start) <= step}
    for k, hs in enumerate(people[1:]):
        if k:
            can = {q for q in pts if any(math.dist(q, p) <= step + 1e-9 for p in can)}
        can = {q for q in can if not personal_space_intrusion(q, R, hs[0], SPACE, FRONT)}
        if not can:
            break
    return can


@settings(max_examples=25, deadline=None)
@given(
    start=st.tuples(st.floats(0.3, 1.7), st.floats(0.3, 1.7)),
    person=st.tuples(st.floats(-1.0, 3.0), st.floats(-1.0, 3.0)),
    v=st.tuples(st.floats(-1.5, 1.5), st.floats(-1.5, 1.5)),
    ticks=st.integers(2, 8),
)
@example(start=(0.5, 1.0), person=(2.9, 1.0), v=(-1.5, 0.0), ticks=8)
def test_the_driven_robot_against_a_plain_reference(
    start: tuple[float, float], person: tuple[float, float], v: tuple[float, float], ticks: int
) -> None:
    """``kept_out(outer=False)``, where the driven robot can be at the last step,
    against :func:`driven_reference` in a 2 m room, a walker at constant velocity, steps
    of 0.2 m (a coarse lattice, for the reference's speed); and the driven robot never
    keeps out where the outer bound does not."""
    step = 0.2
    people = [[walker(person[0] + v[0] * k * DT, person[1] + v[1] * k * DT, *v)]
              for k in range(ticks + 1)]  # fmt: skip
    steps = steps_of(start, people)
    args = (steps, 0, ticks, "h", [], (0.0, 0.0, 2.0, 2.0), R, step, SPACE, FRONT)
    gx, gy, can = people_entries.kept_out(*args, outer=False)
    got = {(round(float(x), 9), round(float(y), 9)) for x, y in zip(gx[can], gy[can], strict=True)}
    want = {(round(x, 9), round(y, 9)) for x, y in driven_reference(start, people, 2.0, step)}
    assert got == want
    assert not got or people_entries.escape(*args, outer=True)


def test_last_change_names_a_start_a_stop_a_turn_and_a_change_of_pace() -> None:
    """A person standing 2 s, walking east (0.3 s at 0.4 m/s, then 1.2 s at 1 m/s: a
    start, the speeding up within 1 s of the stop), turning north for 1 s, then
    stopping: seen at each phase's end, their last change is a start 1.1 s before (the
    first step at 1 m/s is 12 steps back), a turn 0.9 s before, a stop 0.4 s before; a
    person who walks the same way for the whole 10 s before has none; one who speeds up
    from 0.4 to 1 m/s after walking 2 s changed pace."""
    stand = [walker(1.0, 1.0, 0.0, 0.0)] * 20
    east = [walker(1.0 + 0.04 * k, 1.0, 0.4, 0.0) for k in range(3)]
    east += [walker(1.12 + 0.1 * k, 1.0, 1.0, 0.0) for k in range(12)]
    north = [walker(2.5, 1.0 + 0.1 * k, 0.0, 1.0) for k in range(10)]
    stop = [walker(2.5, 2.0, 0.0, 0.0)] * 5
    steps = steps_of((0.0, 0.0), [[h] for h in [*stand, *east, *north, *stop]])
    n_east, n_north = 20 + 14, 20 + 15 + 9
    assert people_entries.last_change(steps, n_east, "h", DT) == ("started", 1.1)
    assert people_entries.last_change(steps, n_north, "h", DT) == ("turned", 0.9)
    assert people_entries.last_change(steps, len(steps) - 1, "h", DT) == ("stopped", 0.4)
    long = steps_of((0.0, 0.0), [[walker(0.1 * k, 1.0, 1.0, 0.0)] for k in range(150)])
    assert people_entries.last_change(long, 149, "h", DT) == ("none", None)
    slow = [walker(0.04 * k, 1.0, 0.4, 0.0) for k in range(20)]
    fast = [walker(0.8 + 0.1 * k, 1.0, 1.0, 0.0) for k in range(10)]
    pace = steps_of((0.0, 0.0), [[h] for h in [*slow, *fast]])
    assert people_entries.last_change(pace, 29, "h", DT) == ("changed pace", 0.9)
