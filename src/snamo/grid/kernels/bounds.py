"""Window minima of cost fields and the lower bounds of list E (notes §4-§5).

A field's minimum over the 5x5 cells around a point stands for the cost from any
exact point attached to one of them; :func:`action_bounds_kernel` reads two such
minima per push step to bound every plan of many actions at once (the planner's list
E keys, :mod:`snamo.planners.wu_levihn`).

Self-contained (see :mod:`snamo.grid.kernels`): the kernels here call only kernels of
this module and read only names defined here. :data:`SIGNATURES` gives each kernel its
one type signature: the planner's fields are C-contiguous float32 arrays (a field that
is one value broadcast, a timed-out search's, never reaches a kernel: the wrappers
answer for it).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def window_min_kernel(field, xs, ys, radius, out):
    """``out[i]`` = min of ``field`` over the cells within ``radius`` (Chebyshev) of
    ``(xs[i], ys[i])``, the window clipped to the grid (= ``minimum_filter`` with
    ``mode="nearest"`` at those cells), without a grid-sized array."""
    for i in range(xs.shape[0]):
        out[i] = window_min_at(field, xs[i], ys[i], radius)


@njit(cache=True)
def window_min_at(field, x, y, radius):
    """:func:`window_min_kernel` at one cell ``(x, y)``, as a float (no array argument
    built per call: the planner asks for one cell per simulated push step)."""
    ny, nx = field.shape
    m = math.inf
    for yy in range(max(y - radius, 0), min(y + radius, ny - 1) + 1):
        for xx in range(max(x - radius, 0), min(x + radius, nx - 1) + 1):
            v = field[yy, xx]
            if v < m:
                m = v
    return m


@njit(cache=True)
def action_bounds_kernel(
    robot_field, goal_field, qx, qy, ux, uy, step, kmax, xmin, ymin, res,
    gx, gy, push_cost, start_offset, slack, cap, out,
):  # fmt: skip
    """Admissible lower bounds of the plans of many actions, from two cost fields.

    Action ``i`` approaches ``(qx[i], qy[i])`` and pushes along ``(ux[i], uy[i])``
    in steps ``k * step[i]``, ``k = 1..kmax[i]``. Its plans cost at least
    ``c1 + push_cost * k * step + c3`` where ``c1 >= start_offset + min`` of the field
    from the robot over the 5x5 cells around ``q`` (the cell ``c1`` attaches to is
    among them) and ``c3 >= max(|q_sim - goal|, min of goal_field over the 5x5 cells
    around q_sim - slack)`` (the goal field is made without every candidate). A step
    whose window is unreachable ends no plan. ``out[i]`` is the least bound over the
    steps, or inf; steps stop once ``c1 + push`` alone reaches ``cap`` (a bound at
    or above ``cap`` prunes the action anyway, so ``out[i] >= cap`` is all it says).
    """
    ny, nx = robot_field.shape
    for i in range(qx.shape[0]):
        fx = min(max((qx[i] - xmin) / res, 0.0), nx - 1.0)
        fy = min(max((qy[i] - ymin) / res, 0.0), ny - 1.0)
        c1 = start_offset + window_min_at(robot_field, math.floor(fx), math.floor(fy), 2)
        best = math.inf
        if c1 < cap:
            for k in range(1, kmax[i] + 1):
                dist = k * step[i]
                push = push_cost * dist
                if c1 + push >= min(best, cap):
                    break  # later steps only cost more
                sx = qx[i] + ux[i] * dist
                sy = qy[i] + uy[i] * dist
                fx = min(max((sx - xmin) / res, 0.0), nx - 1.0)
                fy = min(max((sy - ymin) / res, 0.0), ny - 1.0)
                lb = window_min_at(goal_field, math.floor(fx), math.floor(fy), 2)
                if lb == math.inf:
                    continue
                c3 = max(math.hypot(sx - gx, sy - gy), lb - slack)
                if c1 + push + c3 < best:
                    best = c1 + push + c3
        out[i] = best


# ----------------------------------------------------------------------------------------


#: Every kernel of this module and its argument types, callees before their callers.
SIGNATURES: dict[str, str] = {
    "window_min_at": "(float32[:, ::1], int64, int64, int64)",
    "window_min_kernel": "(float32[:, ::1], int64[::1], int64[::1], int64, float64[::1])",
    "action_bounds_kernel": "(float32[:, ::1], float32[:, ::1], float64[::1], float64[::1],"
    " float64[::1], float64[::1], float64[::1], int64[::1], float64, float64, float64,"
    " float64, float64, float64, float64, float64, float64, float64[::1])",
}

#: Kernels called by kernels above and from Python too (the warm-up loads these and the
#: kernels no kernel calls: :func:`snamo.sim.warmup.entries`).
CALLED_FROM_PYTHON: tuple[str, ...] = ("window_min_at",)


# ----------------------------------------------------------------------------------------
# Python wrappers
# ----------------------------------------------------------------------------------------


def constant_value(field: np.ndarray) -> float | None:
    """The value of a field that is one value broadcast over the grid (a timed-out
    search's :func:`~snamo.grid.search.inf_field`), else None."""
    if field.size and all(s == 0 for s in field.strides):
        return float(field.flat[0])
    return None


def kernel_field(field: np.ndarray) -> np.ndarray:
    """``field`` as a C-contiguous array: the field itself when it is one (the
    planner's float32 fields are: the type of :data:`SIGNATURES`), else a copy."""
    if type(field) is np.ndarray and field.flags.c_contiguous:
        return field
    return np.ascontiguousarray(field)


def action_bounds(
    robot_field: np.ndarray,
    goal_field: np.ndarray,
    qx: np.ndarray,
    qy: np.ndarray,
    ux: np.ndarray,
    uy: np.ndarray,
    step: np.ndarray,
    kmax: np.ndarray,
    xmin: float,
    ymin: float,
    res: float,
    gx: float,
    gy: float,
    push_cost: float,
    start_offset: float,
    slack: float,
    cap: float,
    out: np.ndarray,
) -> None:
    """:func:`action_bounds_kernel` with its inputs coerced (one type signature); a
    field that is inf everywhere (a timed-out search) bounds every action by inf."""
    inf = math.inf
    if constant_value(robot_field) == inf or constant_value(goal_field) == inf:
        out[:] = inf
        return
    f64 = np.float64

    def vec(a: np.ndarray, dtype: type = f64) -> np.ndarray:
        return np.ascontiguousarray(a, dtype=dtype).reshape(-1)

    action_bounds_kernel(
        kernel_field(robot_field), kernel_field(goal_field), vec(qx), vec(qy), vec(ux),
        vec(uy), vec(step), vec(kmax, np.int64), float(xmin), float(ymin), float(res),
        float(gx), float(gy), float(push_cost), float(start_offset), float(slack), float(cap),
        out,
    )  # fmt: skip
