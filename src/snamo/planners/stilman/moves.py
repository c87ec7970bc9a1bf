"""A select-connect move: the approach to the grasp, the transfer and its action.

Under S-NAMO's social movability no obstacle is pushed before the semantic sensor has
identified it (the paper's observation detour, ``c0``): neither the one the robot
grasps nor one a chain push pushes ahead of it (issue 21). The robot reaches the grasp
of an unidentified held obstacle through the detour found when its grasps were costed
(:meth:`StilmanPlanner._manip`); a transfer whose chain push pushes an unidentified
body ahead (a candidate of the social rules, as the held one: white-listed once seen)
goes through the detour that sees that body whole: the last configuration of the transit
to the grasp that sees it (:func:`~snamo.planners.social.get_last_look_q`), else the one
minimising ``|c0| + |c1|`` (:func:`~snamo.planners.social.compute_c0_c1`). The simulator
re-plans once the body is identified (a body found not white-listed is then not pushed
ahead: the new plan does without it), and never starts a push while a body it may push
ahead is not identified (:func:`snamo.sim.validity.not_pushable`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from shapely import affinity
from shapely.geometry import Polygon

from snamo.geometry import Pose, wrap_angle
from snamo.planners.actions import ccw_vertices
from snamo.planners.lookahead import entry_distance, look_target, needs_look
from snamo.planners.plan import Action, Component, Kind
from snamo.planners.social import Observation, compute_c0_c1, get_last_look_q, get_qL, sees_whole
from snamo.planners.stilman.manip import Transfer
from snamo.planners.transit import transit
from snamo.world.knowledge import Knowledge, KnownObstacle

if TYPE_CHECKING:
    from snamo.planners.context import ExactIndex, GridWorld
    from snamo.planners.social import TabooLayer
    from snamo.scenario.model import SensorSpec


@dataclass(frozen=True)
class PlacementRule:
    """What the look before a risky push needs (:mod:`snamo.planners.lookahead`, the
    rule the executor applies at every push step, ``validity.entering_unobserved``):
    the call's taboo zones, the geometric sensor, the planning resolution and the
    distance between the poses where the robot senses while it pushes."""

    taboo: TabooLayer
    sensor: SensorSpec
    spacing: float
    step: float


@dataclass(frozen=True)
class Move:
    """One move of a plan: the approach (``c0``, the observation detour of an
    unidentified obstacle, then ``c1``), the transfer and the grasp's action."""

    obstacle_id: str
    c1: Component
    transfer: Transfer
    action: Action
    c0: Component | None = None


def look_at(
    gw: GridWorld,
    sensor: SensorSpec,
    index: ExactIndex,
    q: Pose,
    verts: np.ndarray,
    grasp: Pose,
    field: np.ndarray,
) -> Observation | None:
    """S-NAMO's observation detour on the way from ``q`` to ``grasp``, seeing the
    obstacle ``verts`` whole: the last configuration of the transit to it that sees it,
    else the one minimising ``|c0| + |c1|`` (``field``: the cost field from ``q``; the
    grid holds SC's node). None: no configuration sees it whole."""
    c1 = transit(gw.grid, gw.search, q.xy, grasp.xy, Kind.TRANSIT, grasp.yaw,
                 clear=index.segment_clear)  # fmt: skip
    if c1 is None:
        return None
    look = get_last_look_q(c1, verts, sensor)
    if look is None:
        look = compute_c0_c1(
            gw.grid, gw.search, verts, sensor, q.xy, grasp.xy, grasp.yaw, field, math.inf,
            index.segment_clear,
        )  # fmt: skip
    return look


class Identify:
    """Does an observation detour from the robot at ``q`` (an SC node: ``gw``'s grid
    holds it, ``field`` is the cost field from ``q``) see an obstacle whole? The look of
    :func:`look_at` exists for any grasp the robot reaches exactly then: ``q`` itself
    sees it, or a configuration the robot reaches does (a cell of
    :func:`~snamo.planners.social.get_qL` of finite cost; the grasp is reached too, so
    :func:`~snamo.planners.social.compute_c0_c1` finds the pair). Asked once per body
    per node (cached): a chain push pushes an unidentified body ahead only if the
    answer is yes (:func:`.chain.chain_world`)."""

    def __init__(self, gw: GridWorld, sensor: SensorSpec, q: Pose, field: np.ndarray) -> None:
        self.gw, self.sensor, self.q, self.field = gw, sensor, q, field
        self._seen: dict[str, bool] = {}

    def __call__(self, body: KnownObstacle) -> bool:
        hit = self._seen.get(body.id)
        if hit is None:
            verts = ccw_vertices(body.polygon)
            ok, _ = sees_whole(np.array([self.q.xy], dtype=np.float64), verts, self.sensor)
            hit = bool(ok[0])
            if not hit:
                cells, _ = get_qL(self.gw.grid, verts, self.sensor)
                hit = bool(np.isfinite(self.field[cells[:, 1], cells[:, 0]]).any())
            self._seen[body.id] = hit
        return hit


def push_segments(t: Transfer, polygon: Polygon) -> list[tuple[Polygon, float, float, Pose]]:
    """The translations of transfer ``t`` as the executor runs them (consecutive poses
    of one heading: one push, ``sim.motion``): per translation, the held obstacle's
    footprint where it starts (``polygon`` carried rigidly, its turns about the robot's
    centre), its displacement and the robot's pose there."""
    out: list[tuple[Polygon, float, float, Pose]] = []
    poses, poly, i = t.poses, polygon, 0
    while i < len(poses) - 1:
        a, j = poses[i], i
        while j + 1 < len(poses) and abs(wrap_angle(poses[j + 1].yaw - a.yaw)) <= 1e-9:
            j += 1
        if j == i:  # a turn in place holding the obstacle
            b = poses[i + 1]
            poly = affinity.rotate(poly, wrap_angle(b.yaw - a.yaw), (a.x, a.y), use_radians=True)
            poly = affinity.translate(poly, b.x - a.x, b.y - a.y)
            i += 1
            continue
        dx, dy = poses[j].x - a.x, poses[j].y - a.y
        if math.hypot(dx, dy) > 1e-9:
            out.append((poly, dx, dy, a))
        poly, i = affinity.translate(poly, dx, dy), j
    return out


def unobserved_ends(
    k: Knowledge, rule: PlacementRule, o: KnownObstacle, t: Transfer
) -> tuple[np.ndarray | None, bool]:
    """The points of ``t``'s end placements the robot will not have observed when a
    translation of it carries ``o`` into a taboo zone it is not in
    (:func:`~snamo.planners.lookahead.needs_look` per translation, from the looks made
    so far and the poses where it senses along that translation), or None; and whether
    the executor would stop ``t`` at once (``unobserved placement`` before any new
    sight: its first motion a translation whose first step enters a zone, the robot
    standing where it senses from)."""
    missing, at_once = [], False
    for n, (poly, dx, dy, a) in enumerate(push_segments(t, o.polygon)):
        pose = (a.x, a.y, a.yaw)
        m = needs_look(k, rule.taboo, rule.sensor, poly, dx, dy, rule.spacing, pose, rule.step)
        if m is not None:
            missing.append(m)
            if n == 0 and a == t.poses[0]:
                at_once = entry_distance(rule.taboo, poly, dx, dy, rule.step) == 0.0
    return (np.concatenate(missing) if missing else None), at_once


def unidentified_ahead(k: Knowledge, t: Transfer) -> KnownObstacle | None:
    """The first body ``t``'s chain push pushes ahead that is not identified, if any."""
    for cid in t.chained_ids:
        b = k.obstacles.get(cid)
        if b is not None and b.cls is None:
            return b
    return None


def move_of(
    gw: GridWorld,
    sensor: SensorSpec,
    social_movability: bool,
    push_step: float,
    held_look: Observation | None,
    index: ExactIndex,
    k: Knowledge,
    q: Pose,
    o: KnownObstacle,
    t: Transfer,
    field: np.ndarray,
    placement: PlacementRule | None = None,
) -> Move | None:
    """The move of transfer ``t`` of ``o`` from the robot at ``q`` (module doc;
    ``held_look``: the detour to the grasp found for an unidentified ``o``). None: no
    approach (or no detour seeing a body that must be identified first). With
    ``placement`` (S-NAMO's placement rule, the plan's first move), a transfer that
    would carry ``o`` into a taboo zone over unobserved space goes through a look
    (``c0``) from which the geometric cone holds those points whole, as the one-move
    planner's push does. With none, the move as it is (the executor stops the push at
    the zone, and the re-plan knows what the robot saw on its way there), unless the
    executor would refuse its first step: then no move (it would only be planned
    again from where it stands, knowing no more)."""
    g = t.grasp
    c0: Component | None = None
    look = held_look if social_movability and o.cls is None else None
    if look is None and social_movability:
        body = unidentified_ahead(k, t)
        if body is not None:
            look = look_at(gw, sensor, index, q, ccw_vertices(body.polygon), g.pose, field)
            if look is None:
                return None  # never pushed ahead before it is identified
    if look is None and placement is not None:
        missing, at_once = unobserved_ends(k, placement, o, t)
        if missing is not None:
            target = look_target(missing, placement.spacing)
            look = compute_c0_c1(gw.grid, gw.search, target, placement.sensor, q.xy, g.pose.xy,
                                 g.pose.yaw, field, math.inf, index.segment_clear)  # fmt: skip
            if look is None and at_once:
                return None  # refused at its first step, the robot seeing nothing new
            # Else, with no look, the move as it is: the executor stops the push at the
            # zone, and the re-plan knows what the robot saw on its way there.
    if look is not None:
        c0, c1 = look.c0, look.c1
    else:
        c1 = transit(gw.grid, gw.search, q.xy, g.pose.xy, Kind.TRANSIT, g.pose.yaw,
                     clear=index.segment_clear)  # fmt: skip
    if c1 is None:
        return None
    first = next((b for a, b in zip(t.poses, t.poses[1:], strict=False) if a.xy != b.xy), None)
    mode = "push"
    if first is not None:
        c, s_ = math.cos(g.pose.yaw), math.sin(g.pose.yaw)
        along = (first.x - t.poses[0].x) * c + (first.y - t.poses[0].y) * s_
        mode = "push" if along >= 0.0 else "pull"
    nx, ny = g.normal
    direction = (nx, ny) if mode == "push" else (-nx, -ny)
    action = Action(o.id, g.edge, mode, direction, g.pose, push_step, t.chained_ids)
    return Move(o.id, c1, t, action, c0)
