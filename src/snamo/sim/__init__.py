"""Simulation: sensors, execution (make-and-execute-plan), metrics and traces."""

from __future__ import annotations

from typing import Any

__all__ = [
    "PromiseViolation",
    "RunResult",
    "SafetyViolation",
    "SimOptions",
    "Simulation",
    "run_scenario",
]


def __getattr__(name: str) -> Any:  # lazy: importing snamo.sim does no work
    if name == "PromiseViolation":
        from snamo.sim.promises import PromiseViolation

        return PromiseViolation
    if name in __all__:
        from snamo.sim import simulator

        return getattr(simulator, name)
    raise AttributeError(name)
