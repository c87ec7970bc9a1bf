"""The one stepping loop: every robot, one step per tick, in priority order.

A run of one robot and a run of several are the same loop. People (a scenario's
``humans:``) walk once per tick, before the robots step (``each_tick``). Each robot is a
generator that takes one step (a move, a rotation, a push or a wait) per
``next``; the loop gives it the global tick first, so that the robot's trace
records its steps with the tick as their index (with one robot the tick is the
step count). What several robots need more (sharing obstacle moves, the
safety invariant between robots) comes in through ``before``/``after``.
"""

from __future__ import annotations

from collections.abc import Callable, Generator, Sequence
from typing import Any, Protocol

Machine = Generator[None, None, None]


class Ticked(Protocol):
    id: str

    def set_tick(self, tick: int) -> None: ...


def tick_limit(robots: Sequence[Any]) -> int:
    """Ticks within which a run always ends: every goal ends by itself (reached, failed,
    or its step or plan limit: a wait is a step), and a parked robot only steps aside
    while another one waits for it. Reaching it is a bug, said loudly."""
    n = sum(a.options.max_steps_per_goal * max(1, len(a.scenario.robot.goals)) for a in robots)
    return 1000 + 2 * n


class Lockstep:
    """Robots in lock-step. ``limit``: ticks after which a run still going is a bug."""

    def __init__(self, robots: Sequence[Ticked], limit: int) -> None:
        self.robots = list(robots)
        self.limit = limit
        self.tick = 0
        self.machines: dict[str, Machine | None] = {}

    def start(self, rid: str, machine: Machine) -> None:
        """Give robot ``rid`` a machine (also again, to a robot whose machine ended)."""
        self.machines[rid] = machine

    def idle(self, rid: str) -> bool:
        return self.machines.get(rid) is None

    def run(
        self,
        before: Callable[[Any], Any] | None = None,
        after: Callable[[Any, Any], None] | None = None,
        progress: Callable[[int], None] | None = None,
        each_tick: Callable[[int], None] | None = None,
    ) -> int:
        """Tick until every machine ended; ``before(robot)`` is called before each step
        and its value handed to ``after(robot, value)`` after it; ``each_tick(tick)`` at
        the start of every tick, before the robots (the people walk: see
        :mod:`snamo.people.crowd`, "Who is responsible for a contact"). Returns the
        ticks."""
        while any(m is not None for m in self.machines.values()):
            if self.tick >= self.limit:
                alive = sorted(i for i, m in self.machines.items() if m is not None)
                msg = f"internal error: {', '.join(alive)} still running after {self.limit} ticks"
                raise RuntimeError(msg)
            if each_tick is not None:
                each_tick(self.tick)
            for r in self.robots:
                m = self.machines.get(r.id)
                if m is None:
                    continue
                r.set_tick(self.tick)
                token = before(r) if before is not None else None
                try:
                    next(m)
                except StopIteration:
                    self.machines[r.id] = None
                if after is not None:
                    after(r, token)
            self.tick += 1
            if progress is not None:
                progress(self.tick)
        return self.tick
