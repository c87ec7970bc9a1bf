"""The run trace: every step's robot pose, the pushed obstacle, knowledge
changes and the current plan. Kept in memory (pictures and ROS 2 logs are made
from it) and written as JSON Lines on request.

Snapshots share immutable polygons with the simulation, so keeping one per
step is cheap: a step stores references, not copies.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from shapely.geometry import Polygon

from snamo.geometry import Pose
from snamo.planners.plan import Plan
from snamo.world.knowledge import KnownObstacle

TRACE_FORMAT = "snamo-trace/1"


@dataclass(frozen=True)
class PlanRecord:
    """A plan as made during the run, with when and why."""

    index: int
    goal: int
    step: int
    reason: str  # why a plan was made: "start", "new obstacle", ...
    plan: Plan


@dataclass(frozen=True)
class Step:
    """State after one execution step."""

    index: int
    goal: int
    t: float  # simulation time, seconds
    pose: Pose
    action: str  # "rotate", "transit", "push", "pull", "failed-push", "blocked", "idle"
    component: str | None  # plan component being executed ("c0".."c3")
    plan: int  # index into Trace.plans, -1 if none
    pushed: str | None  # id of the obstacle moved this step
    truth: dict[str, Polygon]  # true obstacle footprints (shared references)
    known: dict[str, KnownObstacle]  # the robot's obstacles (shared references)
    known_walls: tuple[str, ...]
    events: tuple[str, ...] = ()
    reached: tuple[int, ...] = ()  # goals reached so far


@dataclass
class Trace:
    scenario: str
    planner: str
    seed: int
    dt: float
    steps: list[Step] = field(default_factory=list)
    plans: list[PlanRecord] = field(default_factory=list)
    #: The run's behaviour-changing options (as in the report header).
    options: dict[str, Any] = field(default_factory=dict)

    def write_jsonl(self, path: Path) -> Path:
        """Write the trace as JSON Lines: a header, then plan and step records in order."""
        path = Path(path)
        tmp = path.with_suffix(path.suffix + ".part")
        with tmp.open("w", encoding="utf-8") as f:
            header = {
                "type": "header",
                "format": TRACE_FORMAT,
                "scenario": self.scenario,
                "planner": self.planner,
                "seed": self.seed,
                "dt": self.dt,
                "options": self.options,
            }
            f.write(json.dumps(header) + "\n")
            plans = iter(self.plans)
            nxt = next(plans, None)
            prev_known: dict[str, KnownObstacle] | None = None
            for s in self.steps:
                while nxt is not None and nxt.step <= s.index:
                    f.write(json.dumps(_plan_record(nxt)) + "\n")
                    nxt = next(plans, None)
                f.write(json.dumps(_step_record(s, prev_known)) + "\n")
                prev_known = s.known
            while nxt is not None:
                f.write(json.dumps(_plan_record(nxt)) + "\n")
                nxt = next(plans, None)
        tmp.replace(path)
        return path


def _coords(p: Polygon) -> list[list[float]]:
    return np.round(np.asarray(p.exterior.coords)[:-1], 6).tolist()


def _plan_record(r: PlanRecord) -> dict[str, Any]:
    p = r.plan
    return {
        "type": "plan",
        "index": r.index,
        "goal": r.goal,
        "step": r.step,
        "why": r.reason,
        "found": p.found,
        "cost": p.cost if p.found else None,
        "breakdown": p.breakdown,
        "obstacle": p.obstacle_id,
        "action": None
        if p.action is None
        else {
            "mode": p.action.mode,
            "edge": p.action.edge,
            "direction": list(p.action.direction),
            "distance": p.push_distance,
        },
        "reason": p.reason,
        "timed_out": p.timed_out,
        "components": [
            {"kind": c.kind.value, "length": c.length, "points": np.round(c.points, 4).tolist()}
            for c in p.components
        ],
        "stats": {
            "astar_calls": p.stats.astar_calls,
            "obstacles_evaluated": p.stats.obstacles_evaluated,
            "expansions": p.stats.expansions,
            "planning_time_s": p.stats.planning_time_s,
        },
    }


def _step_record(s: Step, prev_known: dict[str, KnownObstacle] | None) -> dict[str, Any]:
    rec: dict[str, Any] = {
        "type": "step",
        "index": s.index,
        "goal": s.goal,
        "t": round(s.t, 6),
        "pose": [round(s.pose.x, 6), round(s.pose.y, 6), round(s.pose.yaw, 6)],
        "action": s.action,
        "component": s.component,
        "plan": s.plan,
    }
    if s.pushed is not None:
        rec["pushed"] = {"id": s.pushed, "polygon": _coords(s.truth[s.pushed])}
    if s.events:
        rec["events"] = list(s.events)
    if prev_known is not s.known:  # knowledge changed this step: write the changes
        changes = []
        for oid, o in s.known.items():
            if prev_known is None or prev_known.get(oid) is not o:
                changes.append(
                    {
                        "id": oid,
                        "polygon": _coords(o.polygon),
                        "class": o.cls,
                        "complete": o.complete,
                        "blacklisted": o.blacklisted,
                        "unidentifiable": o.unidentifiable,
                    }
                )
        rec["knowledge"] = changes
    if s.reached:
        rec["reached"] = list(s.reached)
    return rec
