"""Simulation: sensors, execution (make-and-execute-plan), metrics and traces."""

from __future__ import annotations

from typing import Any

__all__ = [
    "MultiRunResult",
    "MultiSimulation",
    "PromiseViolation",
    "RunResult",
    "SafetyViolation",
    "SimOptions",
    "Simulation",
    "run_multi",
    "run_scenario",
]

_MULTI = {"MultiRunResult", "MultiSimulation", "run_multi"}


def __getattr__(name: str) -> Any:  # lazy: importing snamo.sim does no work
    if name == "PromiseViolation":
        from snamo.sim.promises import PromiseViolation

        return PromiseViolation
    if name in _MULTI or name == "run_scenario":
        from snamo.sim import multi

        return getattr(multi, name)
    if name in __all__:
        from snamo.sim import simulator

        return getattr(simulator, name)
    raise AttributeError(name)
