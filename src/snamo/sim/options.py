"""The options of a simulated run (the same for one robot or several)."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class SimOptions:
    step_length: float | None = None  # metres per step; None = the grid resolution
    rotation_step: float = math.radians(22.5)  # radians per step when turning in place
    speed: float = 0.5  # m/s, converts steps into simulation time
    occlusion: bool = False  # sensors: walls and obstacles hide what is behind them
    max_steps_per_goal: int = 20_000
    max_plans_per_goal: int = 200
    record_trace: bool = True
    #: Give every unreached goal a failure class (a few planning calls on the truth).
    diagnose: bool = True
    #: How a held obstacle responds to the robot (:mod:`snamo.sim.executor`):
    #: ``kinematic`` (exactly with the robot) or ``physics`` (pymunk).
    executor: str = "kinematic"
    #: Scale of the push model (issue 23, ``--push-noise``; :mod:`snamo.world.push_model`):
    #: 0 exact pushes, 1 the scenario's ``push_model:`` (or the built-in one); None: 1
    #: when the scenario has a model, else 0.
    push_noise: float | None = None
    #: Closed loop: re-plan when the pushed obstacle, as the robot senses it, is farther
    #: than this (metres, any vertex) from where the plan puts it at that point of the push.
    drift_tolerance: float = 0.15
    #: Closed loop: steer a pushed obstacle back square to its planned push by pushing
    #: off its centre (:mod:`snamo.sim.steering`); False: only re-centre on its edge.
    steering: bool = True
