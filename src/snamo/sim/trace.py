"""The run trace: every step's robot pose, the pushed obstacle, knowledge
changes and the current plan. Kept in memory (pictures and ROS 2 logs are made
from it) and written as JSON Lines on request.

Snapshots share immutable polygons with the simulation, so keeping one per
step is cheap: a step stores references, not copies.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from shapely.geometry import Polygon

from snamo.geometry import Pose
from snamo.people.state import HumanState
from snamo.planners.plan import Component, Plan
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
    humans: tuple[HumanState, ...] = ()  # the people at this step (truth; id order)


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
    _snap: dict[str, KnownObstacle] = field(default_factory=dict, repr=False, compare=False)
    _snap_version: int = field(default=-1, repr=False, compare=False)

    def record(self, *fields: Any, humans: tuple[HumanState, ...] = ()) -> None:
        """Append a step: :class:`Step`'s fields up to ``truth``, then the robot's
        knowledge (its obstacles snapshotted once per knowledge version, its walls' ids),
        then ``events`` and ``reached``; ``humans``: the people then."""
        *head, k, events, reached = fields
        if k.version != self._snap_version:
            self._snap, self._snap_version = dict(k.obstacles), k.version
        self.steps.append(Step(*head, self._snap, tuple(k.walls), events, reached, humans))

    def records(self) -> Iterator[dict[str, Any]]:
        """The trace as JSON-ready records, in the order of ``trace.jsonl``: a header,
        then plan and step records (a plan just before the step it was made at)."""
        yield {
            "type": "header",
            "format": TRACE_FORMAT,
            "scenario": self.scenario,
            "planner": self.planner,
            "seed": self.seed,
            "dt": self.dt,
            "options": self.options,
        }
        plans = iter(self.plans)
        nxt = next(plans, None)
        prev: Step | None = None
        for s in self.steps:
            while nxt is not None and nxt.step <= s.index:
                yield _plan_record(nxt)
                nxt = next(plans, None)
            yield _step_record(s, prev)
            prev = s
        while nxt is not None:
            yield _plan_record(nxt)
            nxt = next(plans, None)

    def write_jsonl(self, path: Path) -> Path:
        """Write the trace as JSON Lines (:meth:`records`, one a line)."""
        path = Path(path)
        tmp = path.with_suffix(path.suffix + ".part")
        with tmp.open("w", encoding="utf-8") as f:
            for rec in self.records():
                f.write(json.dumps(rec) + "\n")
        tmp.replace(path)
        return path


def read_jsonl(path: Path) -> list[dict[str, Any]]:
    """The records of a ``trace.jsonl`` file (:meth:`Trace.records`), in order.

    Raises ``ValueError`` naming the file and line for what is not a trace."""
    out: list[dict[str, Any]] = []
    with Path(path).open(encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            if not line.strip():
                continue
            try:
                rec = json.loads(line)
            except json.JSONDecodeError as e:
                raise ValueError(f"{path}, line {n}: not JSON ({e.msg})") from None
            if not isinstance(rec, dict) or "type" not in rec:
                raise ValueError(f"{path}, line {n}: not a trace record (no 'type')")
            if n == 1 and (rec["type"] != "header" or rec.get("format") != TRACE_FORMAT):
                raise ValueError(
                    f"{path}, line 1: not a snamo trace (expected a header of format "
                    f"{TRACE_FORMAT!r})"
                )
            out.append(rec)
    if not out:
        raise ValueError(f"{path}: empty file, not a snamo trace")
    return out


def _coords(p: Polygon) -> list[list[float]]:
    return np.round(np.asarray(p.exterior.coords)[:-1], 6).tolist()


def _component_record(c: Component) -> dict[str, Any]:
    """A plan component; a transfer (``stilman``) also has the robot's heading at each
    point (``yaws_deg``): between two points it translates or turns holding it."""
    out: dict[str, Any] = {
        "kind": c.kind.value,
        "length": c.length,
        "points": np.round(c.points, 4).tolist(),
    }
    if c.yaws is not None:
        out["yaws_deg"] = np.round(np.degrees(c.yaws), 3).tolist()
    return out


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
            **({"chained": list(p.action.chained)} if p.action.chained else {}),
        },
        "reason": p.reason,
        "timed_out": p.timed_out,
        "looks_at": p.looks_at,
        "components": [_component_record(c) for c in p.components],
        "stats": {
            "astar_calls": p.stats.astar_calls,
            "obstacles_evaluated": p.stats.obstacles_evaluated,
            "expansions": p.stats.expansions,
            "planning_time_s": p.stats.planning_time_s,
        },
    }


def _step_record(s: Step, prev: Step | None) -> dict[str, Any]:
    prev_known = None if prev is None else prev.known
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
    if prev is None or prev.known_walls != s.known_walls:  # (since snamo 0.1: trace viewers)
        rec["known_walls"] = list(s.known_walls)
    if s.reached:
        rec["reached"] = list(s.reached)
    if s.humans:  # people (issue 22): centre, velocity, radius, heading, activity
        rec["humans"] = [
            {
                "id": h.id,
                "xy": [round(h.x, 6), round(h.y, 6)],
                "v": [round(h.velocity[0], 6), round(h.velocity[1], 6)],
                "radius": h.radius,
                "heading": round(h.heading, 6),
                "activity": h.activity.value,
            }
            for h in s.humans
        ]
    return rec
