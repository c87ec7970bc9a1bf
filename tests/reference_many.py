"""An independent reference of plans moving several obstacles (tests only).

Built on :func:`reference_planner.reference_plan` (which imports nothing from
snamo): every move its exhaustive enumeration makes (every candidate, edge, push
or pull, every length in push steps, with the same step checks, taboo rule and
costs) is tried as a first move; the rest is the reference again in the world
with that obstacle moved there, from where the move ended: no longer a candidate
(each obstacle moved at most once), or, with ``again`` (snamo's ``move_again``),
still one (a later move may push it again, in any direction). Exhaustive over that move space, which
holds every plan snamo's many-move planner can make: its plans can cost no less,
and it can find none where this finds none.

:func:`reference_many` answers as snamo's ``max_moves`` planner does: the cheapest
plan among those with the fewest moves (one move if any, else two, ...), and, for
the cost check, the cheapest plan of at most ``n`` moves. Best-first with the
admissible bound ``c0 + c1 + push_cost * d + |q_sim - q_goal|``; exponential, so
for small worlds only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from reference_planner import RefObstacle, RefPlan, RefWorld, reference_plan


@dataclass(frozen=True)
class ManyPlan:
    """``moves``: obstacles moved by the fewest-moves plan (0 for transit, -1: none);
    ``cost``: its cost; ``least``: the least cost of any plan of at most ``n`` moves."""

    moves: int
    cost: float
    least: float

    @property
    def found(self) -> bool:
        return self.moves >= 0


def _moved(world: RefWorld, index: int, vertices: object, again: bool) -> RefWorld:
    """``world`` with obstacle ``index`` at ``vertices``, no longer a candidate unless
    ``again`` (a later move may push it again)."""
    obs = list(world.obstacles)
    o = obs[index]
    coords = tuple(tuple(map(float, c)) for c in vertices.exterior.coords)  # type: ignore[attr-defined]
    obs[index] = RefObstacle(o.id, coords, o.cls, o.blacklisted if again else True)
    return replace(world, obstacles=tuple(obs))


#: One-move answers already computed in a :func:`reference_many` call, by world and start:
#: the plan and every move of its enumeration (depth ``k`` repeats depth ``k - 1``'s).
Memo = dict[tuple[RefWorld, tuple[float, float]], tuple[RefPlan, list]]


def _one(
    world: RefWorld, start: tuple[float, float], goal: tuple[float, float], memo: Memo
) -> tuple[RefPlan, list]:
    key = (world, (float(start[0]), float(start[1])))
    if key not in memo:
        firsts: list = []
        memo[key] = (reference_plan(world, start, goal, firsts), firsts)
    return memo[key]


def _least(
    world: RefWorld,
    start: tuple[float, float],
    goal: tuple[float, float],
    n: int,
    bound: float,
    again: bool,
    memo: Memo | None = None,
) -> float:
    """The least cost (below ``bound``, else inf) of a plan of at most ``n`` moves."""
    memo = {} if memo is None else memo
    one, firsts = _one(world, start, goal, memo)
    best = min(bound, one.cost)
    if n < 2:
        return best if best < bound else math.inf
    for p in firsts:  # sorted by bound
        if p.bound >= best:
            break
        head = p.c01 + world.push_cost * p.distance
        w2 = _moved(world, p.obstacle, p.moved, again)
        rest = _least(w2, p.q_sim, goal, n - 1, best - head, again, memo)
        if head + rest < best:
            best = head + rest
    return best if best < bound else math.inf


def reference_many(
    world: RefWorld,
    start: tuple[float, float],
    goal: tuple[float, float],
    n: int,
    again: bool = False,
) -> ManyPlan:
    """The fewest-moves plan of at most ``n`` moves and the least cost of any (module
    doc); ``again``: a later move may push an obstacle an earlier one moved (snamo's
    ``move_again``), else each obstacle is moved at most once."""
    memo: Memo = {}
    one = _one(world, start, goal, memo)[0]
    least = _least(world, start, goal, n, math.inf, again, memo)
    if one.found:
        return ManyPlan(0 if one.obstacle is None else 1, one.cost, least)
    for k in range(2, n + 1):
        c = least if k == n else _least(world, start, goal, k, math.inf, again, memo)
        if math.isfinite(c):
            return ManyPlan(k, c, least)
    return ManyPlan(-1, math.inf, least)
