"""Giving way to walkers (issue 22): where the robot will be against where the people it
has seen will be, over the next seconds, and a spot to wait at off their way.

People walk at about 1 m/s, the robot at 0.5 m/s, and a walker's personal space reaches
further in front of them (:mod:`snamo.people.proxemics`, the one definition). So a robot
that only stops before it *enters* someone's space is walked into: it waits, or steps
aside, where the walker is going. This module looks ahead instead:

- :func:`samples`: each seen person's predicted positions every :data:`TICK_S` over the
  horizon (:func:`snamo.people.predict.predict`: constant velocity from the last
  sighting, stopped at known walls);
- :func:`margins`: how far (m) robot discs at given places at those times are outside
  each person's personal space (negative: inside): the disc's distance to the outline
  polygon the intrusion metric uses (a walker's front lobe bulges towards a disc beside
  it: the gap along the line of centres would over-state the margin there);
- :func:`planned_positions`: where the robot will be at those times if it follows its
  motions (moves at its speed, rotations in place at the rotation step);
- :func:`refuge`: the spot, within :data:`REFUGE_M` of grid path, that the robot can
  reach and stay at with the largest margin against every predicted space (first
  reaching at least :data:`SAFE_M`, then the shortest way): what a careful robot does
  when a walker comes its way in a corridor or a door: it gets out of the predicted
  track early, and waits there outside personal space. When no spot keeps out and
  everyone predicted walks, the course inside their spaces at the fewest sample times
  comes first (then the largest margin): a walker's space passes by, and a robot that
  backs off along their way, farthest out at every moment, is overtaken slowly and
  stays inside longest, where one that steps across their way is inside briefly
  (seed 9 of the people benchmark with 5 people, asking: 12 entries before, 2). A
  standing person's space does not pass: beside them the largest margin alone, as
  before.

Pure geometry on numpy arrays; the guard (:mod:`snamo.sim.people_guard`) decides.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from snamo.people.predict import Prediction
from snamo.people.proxemics import STANDING_SPEED, outline_points

#: Sampling of the look-ahead (seconds).
TICK_S = 0.2
#: A place is comfortable when the robot's disc is this far (m) outside every predicted
#: personal space (the metric counts an overlap beyond the contact tolerance).
SAFE_M = 0.05
#: A robot disc this near (m) a walker's largest reach gets the exact margin (the
#: radial estimate is off only where the front lobe is near, beside it).
EXACT_WITHIN_M = 1.0
#: Farthest the robot goes for a refuge (metres of grid path).
REFUGE_M = 2.5
#: A refuge must beat staying put by this much (m) of margin to be worth the walk.
BETTER_M = 0.02


@dataclass(frozen=True)
class Samples:
    """The people's predicted positions at ``times`` (``(k,)``): ``xy`` ``(n, k, 2)``,
    their velocities ``v`` ``(n, 2)`` and radii ``radius`` ``(n,)``, ids in order."""

    ids: tuple[str, ...]
    times: np.ndarray
    xy: np.ndarray
    v: np.ndarray
    radius: np.ndarray

    @property
    def walking(self) -> np.ndarray:
        return np.hypot(self.v[:, 0], self.v[:, 1]) >= STANDING_SPEED


def samples(preds: Sequence[Prediction], horizon_s: float, tick_s: float = TICK_S) -> Samples:
    """The predictions ``preds`` resampled every ``tick_s`` over ``horizon_s``."""
    k = max(1, math.ceil(horizon_s / tick_s - 1e-9))
    times = np.linspace(0.0, k * tick_s, k + 1)
    n = len(preds)
    xy = np.empty((n, k + 1, 2))
    for i, p in enumerate(preds):
        xy[i, :, 0] = np.interp(times, p.times, p.points[:, 0])
        xy[i, :, 1] = np.interp(times, p.times, p.points[:, 1])
    v = np.asarray([p.velocity for p in preds], dtype=np.float64).reshape(n, 2)
    r = np.asarray([p.radius for p in preds], dtype=np.float64)
    return Samples(tuple(p.id for p in preds), times, xy, v, r)


def margins(
    robot: np.ndarray, radius: float, s: Samples, personal_space_m: float, front_time_s: float
) -> np.ndarray:
    """``(n, m, k)`` margins (m) of robot discs of ``radius`` at ``robot`` (``(m, k, 2)``:
    ``m`` candidate courses, each a place per sample time; or ``(k, 2)``, one course) out
    of each person's personal space at those times (negative: inside): the distance
    from the disc to the space's outline as the metric measures it
    (:func:`snamo.people.proxemics.personal_space_polygon`, the one definition), where
    it matters (:func:`outline_margins`); the radial estimate (:func:`radial_margins`)
    elsewhere and for a disc whose centre is inside."""
    r = np.asarray(robot, dtype=np.float64)
    if r.ndim == 2:
        r = r[None]
    radial = radial_margins(r, radius, s, personal_space_m, front_time_s)
    return outline_margins(r, radius, s, personal_space_m, front_time_s, radial)


def radial_margins(
    r: np.ndarray, radius: float, s: Samples, personal_space_m: float, front_time_s: float
) -> np.ndarray:
    """``(n, m, k)``: the surface distance less the space's reach towards the robot's
    centre (proxemics.extent: ``personal_space_m + front_time_s * speed * max(0, cos
    phi)^2``). Exact for a person standing (a round space); for a walker an upper bound:
    a disc beside the front lobe is nearer the lobe than along the line of centres."""
    speed = np.hypot(s.v[:, 0], s.v[:, 1])
    moving = speed >= STANDING_SPEED
    hx = np.where(moving, s.v[:, 0] / np.maximum(speed, 1e-12), 1.0)
    hy = np.where(moving, s.v[:, 1] / np.maximum(speed, 1e-12), 0.0)
    lobe = np.where(moving, front_time_s * speed, 0.0)
    dx = r[None, :, :, 0] - s.xy[:, None, :, 0]  # (n, m, k)
    dy = r[None, :, :, 1] - s.xy[:, None, :, 1]
    d = np.hypot(dx, dy)
    c = (dx * hx[:, None, None] + dy * hy[:, None, None]) / np.maximum(d, 1e-12)
    reach = personal_space_m + lobe[:, None, None] * np.maximum(c, 0.0) ** 2
    return d - s.radius[:, None, None] - radius - reach  # type: ignore[no-any-return]


def outline_margins(
    r: np.ndarray,
    radius: float,
    s: Samples,
    personal_space_m: float,
    front_time_s: float,
    radial: np.ndarray,
) -> np.ndarray:
    """``radial`` (:func:`radial_margins`) made exact for the walkers: where a robot
    disc outside a walker's space comes within :data:`EXACT_WITHIN_M` of it, its margin
    is its distance to the outline polygon less its radius (the intrusion metric's
    test), never more than the radial estimate."""
    out = radial.copy()
    speed = np.hypot(s.v[:, 0], s.v[:, 1])
    for i in np.nonzero(speed >= STANDING_SPEED)[0]:
        lobe = front_time_s * speed[i]
        # beyond the outline's largest reach by more than this the margin is not close
        dx = r[..., 0] - s.xy[i][None, :, 0]
        dy = r[..., 1] - s.xy[i][None, :, 1]
        near = (radial[i] > -radius) & (
            np.hypot(dx, dy) - s.radius[i] - personal_space_m - lobe - radius < EXACT_WITHIN_M
        )
        if not near.any():
            continue
        heading = math.atan2(s.v[i, 1], s.v[i, 0])
        ax, ay = outline_points(
            float(s.radius[i]), heading, float(speed[i]), personal_space_m, front_time_s
        ).T  # the metric's outline vertices, person-centred
        ex, ey = np.roll(ax, -1) - ax, np.roll(ay, -1) - ay
        qx, qy = dx[near][:, None] - ax[None, :], dy[near][:, None] - ay[None, :]
        t = np.clip((qx * ex + qy * ey) / (ex * ex + ey * ey), 0.0, 1.0)
        gap = np.hypot(qx - t * ex, qy - t * ey).min(axis=1) - radius
        out[i][near] = np.minimum(out[i][near], gap)
    return out


def least(m: np.ndarray) -> float:
    """The least of margins ``m`` (:func:`margins`) after now (the first sample is where
    everyone is: what the robot can still change starts after it)."""
    return float(m[..., 1:].min()) if m.shape[-1] > 1 else float(m.min())


def planned_positions(
    x: float,
    y: float,
    yaw: float,
    motions: Sequence[Any],
    times: np.ndarray,
    speed: float,
    rotation_rate: float,
) -> np.ndarray:
    """``(k, 2)``: where the robot is at ``times`` (seconds from now) if it follows
    ``motions`` from (x, y, yaw) (moves and pushes at ``speed`` m/s, rotations and turns
    in place at ``rotation_rate`` rad/s; held at the last motion's end)."""
    ts = [0.0]
    pts = [(x, y)]
    t = 0.0
    horizon = float(times[-1])
    for m in motions:
        if t > horizon:
            break
        if m.op in ("rotate", "turn"):
            d = abs(math.remainder(m.yaw - yaw, 2.0 * math.pi))
            t += d / max(rotation_rate, 1e-9)
            yaw = m.yaw
        else:
            t += math.hypot(m.x - x, m.y - y) / max(speed, 1e-9)
            x, y = m.x, m.y
        ts.append(t)
        pts.append((x, y))
    a = np.asarray(pts)
    tt = np.asarray(ts)
    return np.stack([np.interp(times, tt, a[:, 0]), np.interp(times, tt, a[:, 1])], axis=1)


def course(path: np.ndarray, times: np.ndarray, speed: float) -> np.ndarray:
    """``(k, 2)``: positions at ``times`` along the polyline ``path`` (``(p, 2)``) at
    ``speed``, held at its end."""
    seg = np.hypot(*np.diff(path, axis=0).T) if len(path) > 1 else np.zeros(0)
    t = np.concatenate([[0.0], np.cumsum(seg)]) / max(speed, 1e-9)
    return np.stack([np.interp(times, t, path[:, 0]), np.interp(times, t, path[:, 1])], axis=1)


def geodesic(free: np.ndarray, start: tuple[int, int], limit_cells: float) -> np.ndarray:
    """Grid path lengths (in cells, 8-connected, diagonal sqrt 2) from ``start`` (row,
    col) over the ``free`` cells of a window, up to ``limit_cells`` (inf beyond)."""
    h, w = free.shape
    dist = np.full((h + 2, w + 2), np.inf)
    ok = np.zeros((h + 2, w + 2), bool)
    ok[1:-1, 1:-1] = free
    dist[start[0] + 1, start[1] + 1] = 0.0
    steps = [(dr, dc, math.hypot(dr, dc)) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if dr or dc]
    for _ in range(int(limit_cells * 1.5) + 2):
        best = dist.copy()
        for dr, dc, c in steps:
            shifted = np.full_like(dist, np.inf)
            src = dist[max(0, -dr) : h + 2 - max(0, dr), max(0, -dc) : w + 2 - max(0, dc)]
            shifted[max(0, dr) : h + 2 - max(0, -dr), max(0, dc) : w + 2 - max(0, -dc)] = src + c
            np.minimum(best, shifted, out=best)
        best[~ok] = np.inf
        best[best > limit_cells] = np.inf
        if np.array_equal(best, dist):
            break
        dist = best
    return dist[1:-1, 1:-1]


def descend(dist: np.ndarray, cell: tuple[int, int]) -> list[tuple[int, int]]:
    """The grid path from ``cell`` down ``dist`` to its 0 (start), cells in order from the
    start."""
    out = [cell]
    r, c = cell
    h, w = dist.shape
    while dist[r, c] > 0.0:
        best, nxt = dist[r, c], None
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                rr, cc = r + dr, c + dc
                if (dr or dc) and 0 <= rr < h and 0 <= cc < w and dist[rr, cc] < best - 1e-12:
                    best, nxt = dist[rr, cc], (rr, cc)
        if nxt is None:
            break
        r, c = nxt
        out.append(nxt)
    return out[::-1]


@dataclass(frozen=True)
class Refuge:
    """A spot to give way at: the robot's path to it (``(p, 2)``, from where it stands),
    and the least margin (m) of that course against the predicted spaces."""

    path: np.ndarray
    margin: float
    #: among walkers only (:func:`refuge`): the course's sample times after now inside
    #: someone's predicted space (0 otherwise)
    inside: int = 0


def inside_samples(m: np.ndarray) -> np.ndarray:
    """``(m,)``: per course of margins ``m`` (``(n, m, k)``), the sample times after now
    at which it is inside someone's space (margin below 0)."""
    return (m[:, :, 1:] < 0.0).any(axis=0).sum(axis=1)  # type: ignore[no-any-return]


def refuge(
    occ: np.ndarray,
    frame: Any,
    xy: tuple[float, float],
    radius: float,
    s: Samples,
    personal_space_m: float,
    front_time_s: float,
    speed: float,
    clear: Any,
    stay: float,
) -> Refuge | None:
    """The best spot within :data:`REFUGE_M` (module doc) on the free cells of ``occ``
    (the planner's inflated grid, robot centres), reached by a grid path whose
    straight pieces ``clear(ax, ay, bx, by)`` accepts (the exact check); None when no
    spot beats staying put (margin ``stay``) by :data:`BETTER_M`."""
    res = float(frame.resolution)
    lim = REFUGE_M / res
    ix, iy = frame.world_to_cell(*xy)
    w = math.ceil(lim) + 1
    ix0, iy0 = max(0, ix - w), max(0, iy - w)
    ix1, iy1 = min(frame.nx, ix + w + 1), min(frame.ny, iy + w + 1)
    free = occ[iy0:iy1, ix0:ix1] == 0
    start = (iy - iy0, ix - ix0)
    free[start] = True  # the robot stands there (touching may put it on an inflated cell)
    dist = geodesic(free, start, lim)
    rows, cols = np.nonzero(np.isfinite(dist))
    if len(rows) == 0:
        return None
    stride = max(1, round(0.1 / res))  # candidates every 10 cm
    keep = ((rows - start[0]) % stride == 0) & ((cols - start[1]) % stride == 0)
    rows, cols = rows[keep], cols[keep]
    gx = frame.xmin + (cols + ix0 + 0.5) * res
    gy = frame.ymin + (rows + iy0 + 0.5) * res
    length = dist[rows, cols] * res
    # approximate courses: straight towards the spot, at the grid path's pace
    frac = np.clip(
        (s.times[None, :] * speed) / np.maximum(length[:, None], 1e-9), 0.0, 1.0
    )  # (m, k)
    cx = xy[0] + (gx[:, None] - xy[0]) * frac
    cy = xy[1] + (gy[:, None] - xy[1]) * frac
    each = margins(np.stack([cx, cy], axis=-1), radius, s, personal_space_m, front_time_s)
    worst = each[:, :, 1:].min(axis=(0, 2))
    ok = worst >= SAFE_M
    # safe spots first, the nearest of them; else the largest margin, and among walkers
    # only, first the course inside their predicted spaces at the fewest sample times
    # (module doc): one that backs off along a walker's way stays in it the longest
    timed = bool(s.walking.all())
    order = np.lexsort((length, -np.minimum(worst, SAFE_M)))
    if not ok.any():
        order = np.lexsort((-worst, inside_samples(each) * timed))
    best: Refuge | None = None
    for j in order[:8]:
        if worst[j] <= stay + BETTER_M:
            continue
        cells = descend(dist, (int(rows[j]), int(cols[j])))
        pts = np.asarray(
            [
                (frame.xmin + (c + ix0 + 0.5) * res, frame.ymin + (r + iy0 + 0.5) * res)
                for r, c in cells
            ]
        )
        pts[0] = xy
        path = _pulled(pts, clear)
        if path is None:
            continue
        exact = margins(course(path, s.times, speed), radius, s, personal_space_m, front_time_s)
        got = Refuge(path, least(exact), int(inside_samples(exact)[0]) * timed)
        if got.margin <= stay + BETTER_M:
            continue
        if best is None or (got.inside, -got.margin) < (best.inside, -best.margin):
            best = got
        if got.margin >= SAFE_M:
            break
    return best


def _pulled(pts: np.ndarray, clear: Any) -> np.ndarray | None:
    """The polyline ``pts`` with corners cut where ``clear`` accepts the straight piece
    (greedy string pulling); None when a piece of the cell path itself is not clear."""
    out = [pts[0]]
    i = 0
    n = len(pts)
    while i < n - 1:
        j = n - 1
        while j > i + 1 and not clear(*out[-1], *pts[j]):
            j -= 1
        if not clear(*out[-1], *pts[j]):
            return None
        out.append(pts[j])
        i = j
    return np.asarray(out)
