"""The rows of a job (:mod:`snamo.batch.results` has the table: columns, encoding,
reading and writing): world facts, planner settings, one row per (robot, goal) of a
report with the run's totals, or the one row of a job that did not finish."""

from __future__ import annotations

import json
from dataclasses import asdict
from typing import TYPE_CHECKING, Any

from snamo.batch.results import COLUMN_NAMES, STATUSES, SWITCH_COLUMNS, Row

if TYPE_CHECKING:
    from snamo.batch.jobs import Job
    from snamo.scenario.model import Scenario
    from snamo.sim.report import GoalReport, MultiRunReport, RunReport

__all__ = ["make_rows", "report_goals", "run_values", "scenario_facts", "settings_values"]


def scenario_facts(s: Scenario) -> Row:
    """World facts of a scenario, as row values (``goals``: of all its robots)."""
    from snamo.grid.frame import GridFrame

    w = s.world
    movable = s.robot.movable_classes
    return {
        "scenario_name": s.name,
        "obstacles": len(w.obstacles),
        "movable_obstacles": sum(o.cls in movable for o in w.obstacles.values()),
        "walls": len(w.walls),
        "taboo_zones": len(w.taboo_zones),
        "goals": sum(len(r.goals) for r in s.robots),
        "robots": len(s.robots),
        "humans": len(s.humans),
        "world_width": w.width,
        "world_height": w.height,
        "world_area_m2": w.width * w.height,
        "resolution": s.resolution,
        "grid_cells": GridFrame.cells_for(w.bounds, s.resolution),
    }


def settings_values(config: dict[str, Any]) -> Row:
    """Row values of a planner configuration (PlannerConfig fields as a dict)."""
    row: Row = {k: config.get(k) for k in ("push_cost", "push_step", "time_budget_s")}
    row.update({k: config.get(k) for k in SWITCH_COLUMNS})
    scalars = {k: v for k, v in config.items() if isinstance(v, bool | int | float | str)}
    row["planner_settings"] = json.dumps(scalars, sort_keys=True)
    return row


def _goal_values(g: GoalReport, push_cost: float | None) -> Row:
    cost = None if push_cost is None else g.transit_length + push_cost * g.push_length
    return {
        "goal_index": g.index,
        "goal_x": g.goal[0],
        "goal_y": g.goal[1],
        "goal_yaw_deg": g.goal[2],
        "reached": g.reached,
        "failure": g.failure,
        "failure_class": g.failure_class,
        "diagnosis": None if g.diagnosis is None else json.dumps(g.diagnosis, sort_keys=True),
        "transit_length": g.transit_length,
        "push_length": g.push_length,
        "push_rotation_deg": g.push_rotation_deg,
        "path_cost": cost,
        "pushes": g.pushes,
        "failed_pushes": g.failed_pushes,
        "obstacles_moved": g.obstacles_moved,
        "moved_ids": ";".join(m.id for m in g.moved),
        "taboo_intrusions": g.taboo_intrusions,
        "taboo_intrusion_area": g.taboo_intrusion_area,
        "taboo_intruders": ";".join(g.taboo_intruders),
        "placement_cost": g.placement_cost,
        "wall_clearance": g.wall_clearance,
        "observations": g.observations,
        "unidentifiable": ";".join(g.unidentifiable),
        "plans": g.plans,
        "replans": g.replans,
        "replan_reasons": json.dumps(g.replan_reasons, sort_keys=True),
        "planning_time_s": g.planning_time_s,
        "first_plan_time_s": g.first_plan_time_s,
        "plans_timed_out": g.plans_timed_out,
        "expansions": g.expansions,
        "steps": g.steps,
        "sim_time_s": g.sim_time_s,
        "wait_steps": g.wait_steps,
        "conflicts": sum(g.conflicts.values()),
        "conflict_kinds": json.dumps(g.conflicts, sort_keys=True),
        "evasions": g.evasions,
        "evasion_length": g.evasion_length,
        "min_human_distance": g.min_human_distance,
        "personal_space_intrusions": g.personal_space_intrusions,
        "personal_space_intrusions_by_person": g.personal_space_intrusions_by_person,
        "personal_space_time_s": g.personal_space_time_s,
        "human_wait_s": g.human_wait_s,
        "pass_requests": g.pass_requests,
        "push_slips": g.push_slips,
        "drift_corrections": g.drift_corrections,
        "drift_replans": g.drift_replans,
        "max_drift": g.max_drift,
        "taboo_ends": len(g.taboo_ends),
        "taboo_end_depth": max((t.depth for t in g.taboo_ends), default=0.0),
        "taboo_ends_foreseeable": sum(t.foreseeable for t in g.taboo_ends),
        "taboo_ends_detail": json.dumps([asdict(t) for t in g.taboo_ends], sort_keys=True),
        "goal_wall_time_s": g.wall_time_s,
    }


def run_values(report: RunReport | MultiRunReport) -> Row:
    """The run's totals over all its robots (one robot: its goals' simulated time, no
    waiting, no deadlock), the same on every row of the job."""
    t = report.totals()
    if "makespan_s" not in t:  # one robot
        return {
            "makespan_s": t["sim_time_s"],
            "sum_of_times_s": t["sim_time_s"],
            "wait_time_s": 0.0,
            "deadlocks_found": 0,
            "deadlocks_resolved": 0,
        }
    keys = ("makespan_s", "sum_of_times_s", "wait_time_s", "deadlocks_found", "deadlocks_resolved")
    return {k: t[k] for k in keys}


def report_goals(report: RunReport | MultiRunReport) -> list[tuple[str, GoalReport]]:
    """(robot id, goal report) of every goal of a run, robot after robot."""
    if hasattr(report, "robots"):
        return [(rid, g) for rid, r in report.robots for g in r.goals]
    return [("robot_0", g) for g in report.goals]


def make_rows(
    job: Job,
    status: str,
    *,
    error: str | None = None,
    report: RunReport | MultiRunReport | None = None,
    facts: Row | None = None,
    settings: Row | None = None,
    job_timeout_s: float | None = None,
    wall_time_s: float | None = None,
    host: str = "",
    worker_pid: int | None = None,
    started_at: str = "",
    retries: int = 0,
) -> list[Row]:
    """The rows of one job: one per (robot, goal) when ``status`` is ``ok``, else one."""
    from snamo import __version__

    if status not in STATUSES:
        raise ValueError(f"unknown job status {status!r}")
    base: Row = dict.fromkeys(COLUMN_NAMES)
    base.update(
        {
            "job_key": job.key,
            "scenario_path": job.scenario_path,
            "scenario_sha256": job.scenario_sha256,
            "planner": job.planner,
            "seed": job.seed,
            "status": status,
            "error": error,
            "overrides": json.dumps(dict(job.settings.overrides), sort_keys=True)
            if job.settings.overrides
            else None,
            "occlusion": job.settings.occlusion,
            "executor": job.settings.executor,
            "diagnose": job.settings.diagnose,
            "max_steps_per_goal": job.settings.max_steps_per_goal,
            "max_plans_per_goal": job.settings.max_plans_per_goal,
            "push_noise": job.settings.push_noise,
            "drift_tolerance": job.settings.drift_tolerance,
            "job_timeout_s": job_timeout_s,
            "job_wall_time_s": wall_time_s,
            "snamo_version": __version__,
            "host": host,
            "worker_pid": worker_pid,
            "started_at": started_at,
            "retries": retries,
        }
    )
    base.update(facts or {})
    base.update(settings or {})
    goals = report_goals(report) if report is not None else []
    if status != "ok" or not goals:
        if status == "ok":  # a scenario always has a goal; keep the invariant regardless
            base["status"], base["error"] = "error", "the run produced no goal report"
        base["job_rows"] = 1
        return [base]
    assert report is not None
    base["push_noise"] = float(report.options.get("push_noise", 0.0))  # the effective scale
    push_cost = base.get("push_cost")
    base.update(run_values(report))
    rows = []
    for rid, g in goals:
        row = dict(base)
        row.update(_goal_values(g, push_cost))
        row["robot_id"] = rid
        row["job_rows"] = len(goals)
        rows.append(row)
    return rows
