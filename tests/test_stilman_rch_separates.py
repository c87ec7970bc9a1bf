"""The RCH names the obstacle that separates the robot from where it must go, not one
whose corner its path cuts on the way (``RCH_SEPARATES``): moving the latter opens
nothing (Stilman's RCH: the obstacle between the robot's free-space component and the
next one)."""

from __future__ import annotations

from collections import deque

import numpy as np

from snamo.planners.stilman.rch import rch


def _world() -> tuple[np.ndarray, np.ndarray]:
    """20 x 9 cells: a block A (owner 0) on the straight line from the robot, in open
    floor; a wall at x = 12 whose one door (y = 4) the obstacle B (owner 1) fills."""
    weight = np.ones((9, 20))
    owner = np.full((9, 20), -1, dtype=np.int64)
    owner[3:6, 5:7] = 0
    weight[3:6, 5:7] = 1.05  # crossing A costs a little more than floor: the path cuts it
    weight[:, 12] = np.inf
    weight[4, 12] = 5.0
    owner[4, 12] = 1
    return weight, owner


def _reached(weight: np.ndarray, owner: np.ndarray, start: tuple[int, int]) -> np.ndarray:
    """Plain BFS (8-connected, no corner cutting) over the free cells from ``start``."""
    ny, nx = weight.shape
    free = np.isfinite(weight) & (owner < 0)
    seen = np.zeros_like(free)
    seen[start[1], start[0]] = True
    todo = deque([start])
    while todo:
        x, y = todo.popleft()
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                u, v = x + dx, y + dy
                if (dx or dy) and 0 <= u < nx and 0 <= v < ny and free[v, u] and not seen[v, u]:
                    if dx and dy and not (free[y, u] and free[v, x]):
                        continue
                    seen[v, u] = True
                    todo.append((u, v))
    return seen


def test_the_obstacle_named_is_the_one_between_the_components() -> None:
    weight, owner = _world()
    start, goal = (1, 4), (18, 4)
    cut = rch(weight, owner, start, goal, 0.05)
    assert cut is not None and cut.obstacle == 0  # the path crosses A first
    hit = rch(weight, owner, start, goal, 0.05, _reached(weight, owner, start))
    assert hit is not None and hit.obstacle == 1
    assert hit.target == (13, 4)
    assert {tuple(c) for c in hit.crossed} == {(12, 4)}


def test_nothing_separates_when_the_path_only_cuts_corners() -> None:
    weight, owner = _world()
    weight[:, 12], owner[4, 12] = 1.0, -1  # no wall: everything reached
    start, goal = (1, 4), (18, 4)
    assert rch(weight, owner, start, goal, 0.05) is not None
    assert rch(weight, owner, start, goal, 0.05, _reached(weight, owner, start)) is None


def test_a_goal_inside_the_obstacle_is_still_its_target() -> None:
    weight, owner = _world()
    owner[3:6, 15:18], weight[3:6, 15:18] = 2, 3.0  # C covers the goal beyond the door
    start, goal = (1, 4), (16, 4)
    hit = rch(weight, owner, start, goal, 0.05, _reached(weight, owner, start))
    assert hit is not None and hit.obstacle == 1  # first the door
