"""Run metrics: per goal and per run, written as ``report.json``.

The keys listed in :data:`GOAL_KEYS` are a contract (other tools rely on
them); see ``docs/report.md`` for the schema.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from collections.abc import Callable

    from snamo.scenario.model import Scenario
    from snamo.sim.options import SimOptions
    from snamo.world.knowledge import Knowledge
    from snamo.world.world import World

#: Per-goal keys that every report has, summed in ``totals`` (``reached`` as a count).
GOAL_KEYS = (
    "reached",
    "transit_length",
    "push_length",
    "pushes",
    "obstacles_moved",
    "taboo_intrusions",
    "observations",
    "replans",
    "planning_time_s",
    "steps",
    "placement_cost",
    "wall_clearance",
)

SCHEMA_VERSION = "snamo-report/1"

#: Per-goal keys of people (issue 22), summed in ``totals`` except ``min_human_distance``
#: (the least over the goals; null without people).
HUMAN_KEYS = (
    "min_human_distance",
    "personal_space_intrusions",
    "personal_space_time_s",
    "human_wait_s",
    "pass_requests",
)


#: The failure classes of an unreached goal (``GoalReport.failure_class``, docs/report.md):
#: all but ``deadlock`` decided by :mod:`snamo.sim.diagnose` after the goal; ``deadlock``
#: during a run of several robots (robots of a wait-for cycle none of which can reach a
#: place off the others' paths).
FAILURE_CLASSES = (
    "unreachable",
    "needs_more_moves",
    "no_plan",
    "stuck",
    "social",
    "knowledge",
    "people",
    "budget",
    "deadlock",
)


@dataclass
class MovedObstacle:
    id: str
    displacement: float  # metres between the footprint's start and end centroids
    dx: float
    dy: float
    #: Social placement cost (m^2-weighted, snamo.social) and distance to the nearest wall
    #: or fixed obstacle (m) at its pose at the end of the goal, on the true static map.
    placement_cost: float = 0.0
    wall_clearance: float = 0.0


@dataclass
class TabooEnd:
    """A moved obstacle that ends a goal in a taboo zone (issue 23; defined exactly in
    :mod:`snamo.sim.taboo_ends` and docs/report.md)."""

    id: str
    zones: list[str]
    area: float  # m² of its true footprint inside zones
    depth: float  # m: shortest translation that takes it out of its deepest zone
    planned_clearance: float  # m from its last planned end placement to the nearest zone
    expected_drift: float  # m: std of the lateral drift the model expects over that push
    foreseeable: bool  # planned_clearance <= expected_drift
    cause: str  # "planned" (the planned placement intrudes) or "execution"


@dataclass
class GoalReport:
    index: int
    goal: list[float]  # [x, y, yaw_deg]
    reached: bool = False
    failure: str | None = None
    #: Why the goal was not reached, decided after the run (docs/report.md): one of
    #: :data:`FAILURE_CLASSES`; None when reached.
    failure_class: str | None = None
    #: The checks behind ``failure_class`` (each a bool, or None when not run).
    diagnosis: dict[str, Any] | None = None
    transit_length: float = 0.0
    push_length: float = 0.0
    #: Degrees the robot turned holding an obstacle (rotations of ``stilman``'s transfers).
    push_rotation_deg: float = 0.0
    pushes: int = 0
    failed_pushes: int = 0
    obstacles_moved: int = 0
    moved: list[MovedObstacle] = field(default_factory=list)
    #: Sums over ``moved`` of their placement_cost and wall_clearance.
    placement_cost: float = 0.0
    wall_clearance: float = 0.0
    taboo_intrusions: int = 0
    taboo_intrusion_area: float = 0.0
    taboo_intruders: list[str] = field(default_factory=list)
    observations: int = 0
    #: Unidentified obstacles the robot knows it can never identify (so unmovable).
    unidentifiable: list[str] = field(default_factory=list)
    plans: int = 0
    replans: int = 0
    replan_reasons: dict[str, int] = field(default_factory=dict)
    planning_time_s: float = 0.0
    first_plan_time_s: float = 0.0
    plans_timed_out: int = 0
    #: Grid cells expanded by this goal's plans (what ``expansion_budget`` bounds).
    expansions: int = 0
    steps: int = 0
    sim_time_s: float = 0.0
    wall_time_s: float = 0.0
    #: Several robots (zero for one): steps spent waiting for others, conflicts found by
    #: kind (snamo.sim.multi.CONFLICT_KINDS), evasions (stepping aside) and their length.
    wait_steps: int = 0
    conflicts: dict[str, int] = field(default_factory=dict)
    evasions: int = 0
    evasion_length: float = 0.0
    #: People (issue 22; docs/report.md): the least surface-to-surface distance between
    #: the robot and a person over the goal (m, after each step; None without people),
    #: entries into a person's personal space (:mod:`snamo.people.proxemics`; entering
    #: two people's spaces at once counts two), the time spent in someone's personal
    #: space, the time waited because of people, the requests to let the robot pass.
    min_human_distance: float | None = None
    personal_space_intrusions: int = 0
    #: Of those, the entries the person made: the robot's disc where it was before the
    #: step (or at the goal's start) already overlaps the person's space after it.
    personal_space_intrusions_by_person: int = 0
    personal_space_time_s: float = 0.0
    human_wait_s: float = 0.0
    pass_requests: int = 0
    #: Noisy pushes (issue 23, docs/report.md "Pushes that can go wrong"): slips (the
    #: obstacle left the contact), contact corrections (steps re-centred on the pushed
    #: edge), re-plans because the obstacle drifted beyond the tolerance, the largest
    #: drift seen (m), and every moved obstacle ending the goal in a taboo zone.
    push_slips: int = 0
    drift_corrections: int = 0
    drift_replans: int = 0
    max_drift: float = 0.0
    taboo_ends: list[TabooEnd] = field(default_factory=list)

    def close(
        self,
        start_poly: dict[str, Any],
        moved_ids: list[str],
        moved_ever: set[str],
        truth: World,
        knowledge: Knowledge,
        measure: Callable[[Any], tuple[float, float]],
        intrusion_area: Callable[[Any], float],
    ) -> None:
        """At the goal's end: what its pushes moved (from ``start_poly``, measured on the
        truth by ``measure``: placement cost and wall clearance), the obstacles in taboo
        zones now, and the obstacles it could not identify."""
        for oid in moved_ids:
            a = start_poly[oid].centroid
            b = truth.obstacles[oid].polygon.centroid
            cost, clearance = measure(truth.obstacles[oid].polygon)
            self.moved.append(
                MovedObstacle(oid, a.distance(b), b.x - a.x, b.y - a.y, cost, clearance)
            )
            self.placement_cost += cost
            self.wall_clearance += clearance
        self.obstacles_moved = len(moved_ids)
        for oid in sorted(moved_ever):
            area = intrusion_area(truth.obstacles[oid].polygon)
            if area > 0.0:
                self.taboo_intrusions += 1
                self.taboo_intrusion_area += area
                self.taboo_intruders.append(oid)
        self.unidentifiable = sorted(
            i for i, o in knowledge.obstacles.items() if o.unidentifiable and o.cls is None
        )

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class RunReport:
    planner: dict[str, Any]
    scenario: dict[str, Any]
    seed: int
    goals: list[GoalReport] = field(default_factory=list)
    wall_time_s: float = 0.0
    snamo_version: str = ""
    #: Every simulator option that changes the run's behaviour (docs/report.md).
    options: dict[str, Any] = field(default_factory=dict)
    #: Wall time per activity: planning, sensing, safety (invariant checks), validity.
    timings: dict[str, float] = field(default_factory=dict)

    @classmethod
    def start(
        cls, planner: str, config: object, s: Scenario, seed: int, options: dict[str, Any]
    ) -> RunReport:
        """The report of a run starting (goals still empty); ``config``: the planner's."""
        from snamo import __version__

        info: dict[str, object] = {"name": planner}
        if config is not None:
            info.update({k: plain(v) for k, v in vars(config).items()})
        where = {
            "name": s.name,
            "source": str(s.source) if s.source else None,
            "resolution": s.resolution,
            "obstacles": len(s.world.obstacles),
            "goals": len(s.robot.goals),
            "humans": len(s.humans),
        }
        return cls(info, where, seed, snamo_version=__version__, options=options)

    def totals(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for key in GOAL_KEYS:
            values = [getattr(g, key) for g in self.goals]
            out[key] = sum(int(v) for v in values) if key == "reached" else sum(values)
        out["goals"] = len(self.goals)
        out["failed_pushes"] = sum(g.failed_pushes for g in self.goals)
        # Taboo intrusions are a state, not a flow: the run's are those at its end (the last
        # goal's), so that the run table, compare.json and compare.png count the same thing.
        last = self.goals[-1] if self.goals else None
        out["taboo_intrusions"] = last.taboo_intrusions if last else 0
        out["taboo_intrusion_area"] = last.taboo_intrusion_area if last else 0.0
        out["taboo_intruders"] = list(last.taboo_intruders) if last else []
        out["plans"] = sum(g.plans for g in self.goals)
        reasons: dict[str, int] = {}
        for g in self.goals:
            for r, n in g.replan_reasons.items():
                reasons[r] = reasons.get(r, 0) + n
        out["replan_reasons"] = reasons
        out["sim_time_s"] = sum(g.sim_time_s for g in self.goals)
        classes: dict[str, int] = {}
        for g in self.goals:
            if g.failure_class is not None:
                classes[g.failure_class] = classes.get(g.failure_class, 0) + 1
        out["failure_classes"] = classes
        out["wait_steps"] = sum(g.wait_steps for g in self.goals)
        out["conflicts"] = _sum_counts(g.conflicts for g in self.goals)
        out["evasions"] = sum(g.evasions for g in self.goals)
        out["evasion_length"] = sum(g.evasion_length for g in self.goals)
        out.update(human_totals([_human_values(g) for g in self.goals]))
        return out

    def to_dict(self) -> dict[str, Any]:
        return {
            "schema": SCHEMA_VERSION,
            "snamo_version": self.snamo_version,
            "planner": self.planner,
            "scenario": self.scenario,
            "seed": self.seed,
            "options": self.options,
            "goals": [g.to_dict() for g in self.goals],
            "totals": self.totals(),
            "wall_time_s": self.wall_time_s,
            "timings_s": self.timings,
        }


def _human_values(g: GoalReport) -> dict[str, Any]:
    return {k: getattr(g, k) for k in HUMAN_KEYS}


def human_totals(parts: list[dict[str, Any]]) -> dict[str, Any]:
    """The :data:`HUMAN_KEYS` of several goals (or runs) together: the least distance
    (None if no part had people), the sum of the others."""
    dists = [p["min_human_distance"] for p in parts if p.get("min_human_distance") is not None]
    out: dict[str, Any] = {"min_human_distance": min(dists) if dists else None}
    for k in HUMAN_KEYS[1:]:
        out[k] = sum(p.get(k, 0) for p in parts)
    return out


class PeopleMeter:
    """The people metrics of one robot's goals (:data:`HUMAN_KEYS`), fed after every
    step with the robot's disc and the people as they are (:meth:`observe`)."""

    def __init__(self, personal_space_m: float, front_time_s: float) -> None:
        self.personal_space_m = personal_space_m
        self.front_time_s = front_time_s
        self._inside: set[str] = set()
        self._last: tuple[float, float] | None = None

    def start_goal(self) -> None:
        self._inside = set()  # (where the robot was stays: the last goal's end)

    def observe(
        self, rep: GoalReport, x: float, y: float, radius: float, humans: Any, dt: float
    ) -> None:
        """After a step of ``dt`` seconds: the robot at (x, y) with these people."""
        from snamo.people.proxemics import personal_space_intrusion

        if not humans:
            return
        inside = set()
        for h in humans:
            d = math.hypot(x - h.x, y - h.y) - radius - h.radius
            if rep.min_human_distance is None or d < rep.min_human_distance:
                rep.min_human_distance = d
            if personal_space_intrusion(
                (x, y), radius, h, self.personal_space_m, self.front_time_s
            ):
                inside.add(h.id)
        entered = inside - self._inside
        rep.personal_space_intrusions += len(entered)
        before = self._last if self._last is not None else (x, y)
        for h in humans:
            if h.id in entered and personal_space_intrusion(
                before, radius, h, self.personal_space_m, self.front_time_s
            ):
                rep.personal_space_intrusions_by_person += 1
        if inside:
            rep.personal_space_time_s += dt
        self._inside = inside
        self._last = (x, y)


def _sum_counts(counts: Iterable[dict[str, int]]) -> dict[str, int]:
    out: dict[str, int] = {}
    for c in counts:
        for k, n in c.items():
            out[k] = out.get(k, 0) + n
    return dict(sorted(out.items()))


@dataclass
class MultiRunReport:
    """The report of a run with several robots: each robot's own report (today's goal
    fields and totals) and the fleet's totals and coordination figures."""

    scenario: dict[str, Any]
    seed: int
    robots: list[tuple[str, RunReport]]  # (robot id, its report), in priority order
    dt: float  # seconds per step
    coordination: dict[str, Any] = field(default_factory=dict)  # the settings used
    #: Coordination events by kind (conflict kinds, wait, replan, deadlock, evade, ...).
    events: dict[str, int] = field(default_factory=dict)
    #: Step at which each robot ended its last goal (id -> step).
    finish_steps: dict[str, int] = field(default_factory=dict)
    deadlocks_found: int = 0
    deadlocks_resolved: int = 0
    #: Length of each deadlock's cycle, in the order found.
    deadlock_cycles: list[int] = field(default_factory=list)
    ticks: int = 0
    wall_time_s: float = 0.0
    snamo_version: str = ""
    options: dict[str, Any] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)

    def totals(self) -> dict[str, Any]:
        per = [r.totals() for _, r in self.robots]
        out: dict[str, Any] = {"robots": len(self.robots)}
        for key in (*GOAL_KEYS, "goals", "failed_pushes", "plans", "sim_time_s", "wait_steps"):
            out[key] = sum(t[key] for t in per)
        out["evasions"] = sum(t["evasions"] for t in per)
        out["evasion_length"] = sum(t["evasion_length"] for t in per)
        out["taboo_intrusions"] = max((t["taboo_intrusions"] for t in per), default=0)
        out["taboo_intruders"] = sorted({i for t in per for i in t["taboo_intruders"]})
        out["replan_reasons"] = _sum_counts(t["replan_reasons"] for t in per)
        out["failure_classes"] = _sum_counts(t["failure_classes"] for t in per)
        out["conflicts"] = _sum_counts(t["conflicts"] for t in per)
        finish = [self.finish_steps.get(i, self.ticks) * self.dt for i, _ in self.robots]
        out["makespan_s"] = max(finish, default=0.0)
        out["sum_of_times_s"] = sum(finish)
        out["wait_time_s"] = out["wait_steps"] * self.dt
        out.update(human_totals(per))
        out["deadlocks_found"] = self.deadlocks_found
        out["deadlocks_resolved"] = self.deadlocks_resolved
        out["ticks"] = self.ticks
        return out

    def to_dict(self) -> dict[str, Any]:
        robots = []
        for rid, r in self.robots:
            robots.append(
                {
                    "id": rid,
                    "planner": r.planner,
                    "goals": [g.to_dict() for g in r.goals],
                    "totals": r.totals(),
                    "finish_time_s": self.finish_steps.get(rid, self.ticks) * self.dt,
                    "wait_time_s": r.totals()["wait_steps"] * self.dt,
                    "timings_s": r.timings,
                }
            )
        return {
            "schema": SCHEMA_VERSION,
            "snamo_version": self.snamo_version,
            "scenario": self.scenario,
            "seed": self.seed,
            "dt": self.dt,
            "options": self.options,
            "coordination": self.coordination,
            "robots": robots,
            "totals": self.totals(),
            "events": dict(sorted(self.events.items())),
            "deadlock_cycles": list(self.deadlock_cycles),
            "wall_time_s": self.wall_time_s,
            "timings_s": self.timings,
        }


def plain(v: object) -> object:
    """A JSON-ready value: bool, int, float, str or None as is, anything else as its str."""
    return v if v is None or isinstance(v, bool | int | float | str) else str(v)


def run_options(
    o: SimOptions,
    scenario: Scenario,
    step_length: float,
    planner_spec: str,
    overrides: dict[str, object],
) -> dict[str, Any]:
    """The report header's ``options``: every option that changes a run's behaviour."""
    from snamo.world.push_model import effective_model

    _, noise = effective_model(scenario.push_model, o.push_noise)
    out: dict[str, Any] = {
        "knows": scenario.robot.knows,
        "occlusion": o.occlusion,
        "ask_to_pass": bool(getattr(scenario.robot, "ask_to_pass", False)),
        "step_length": step_length,
        "rotation_step_deg": math.degrees(o.rotation_step),
        "speed": o.speed,
        "max_steps_per_goal": o.max_steps_per_goal,
        "max_plans_per_goal": o.max_plans_per_goal,
        "planner_spec": planner_spec,
        "planner_overrides": {k: plain(v) for k, v in overrides.items()},
    }
    if noise > 0.0:  # exact pushes keep today's header
        out["push_noise"] = noise
        out["drift_tolerance"] = o.drift_tolerance
    if o.executor != "kinematic":  # so does the kinematic executor
        out["executor"] = o.executor
    if not o.diagnose:  # goals not reached keep a null failure class (--no-diagnose)
        out["diagnose"] = False
    return out
