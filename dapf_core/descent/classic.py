"""The classic potential field: steepest descent with no memory, the contrast DAPF is built on.

The textbook method: from the start, move to the lowest of the 8 neighbours while one is lower;
stop where none is (a local minimum). It descends exactly DAPF's potential, on DAPF's grid:
V_total = K_g r_g + K_r / r_r + sum K_o / r_o (eqs. 1-4, the same preset and gains, r_g measured
from the goal's grid node; evaluated node by node as the walk goes), so what tells the two
apart is the memory that lets DAPF climb out of a basin (dapf.py), and DAPF's portals through
necks narrower than the grid, which the classic walk does not take. Where the attraction and the repulsion
balance in front of an obstacle (a U, an L, the gap between two squares) the walk stops:
found false, with the stuck point. When it reaches the goal's node the path ends exactly at
the goal, like every other planner's.

Every move is collision-free by the grid's construction: a node is blocked when its closed cell
footprint touches an obstacle, so a step between two free 8-neighbours stays in free space, and
start and goal attach to their nodes by exactly free segments (`attach_node`).
"""

from __future__ import annotations

import time

import numpy as np
from numba import njit

from ..budget import UNLIMITED, Budget
from ..field.potential import Field
from ..geometry.freespace import FreeSpace
from ..result import PlanResult, found_path, not_found
from ..scenarios.scenario import Scenario
from .dapf import attach_node
from .walk import node_value


@njit(cache=True, nogil=True)
def _steepest(blocked, term, has_term, xs, ys, k_g, gx, gy, k_r, sx, sy, clamp, width, s, g, out):
    """The classic walk (`dapf_core.reference.classic_walk`), compiled, on the descent's padded grid: nodes go
    into `out`; returns how many. Neighbours E, W, N, S, then the diagonals (the reference's EIGHT), a move only when strictly lower."""
    offsets = (1, -1, width, -width, width + 1, width - 1, -width + 1, -width - 1)
    u = s
    here = node_value(blocked, term, has_term, xs, ys, k_g, gx, gy, k_r, sx, sy, clamp, width, u)
    out[0] = u
    n = 1
    while u != g and n < len(out):
        best, low = u, here
        for off in offsets:
            v = node_value(blocked, term, has_term, xs, ys, k_g, gx, gy, k_r, sx, sy, clamp, width, u + off)
            if v < low:
                best, low = u + off, v
        if best == u:
            break
        u, here = best, low
        out[n] = u
        n += 1
    return n


def compiled_walk(field: Field, start: tuple[int, int], goal: tuple[int, int]) -> tuple[np.ndarray, bool]:
    """The classic walk from node `start`: the reference's nodes in the same order (tested), compiled.
    The potential falls at every step, so the walk ends within the grid's node count."""
    ny, nx = field.shape
    width = nx + 2
    term = field.obstacle_term if field.obstacle_term is not None else np.zeros((0, 0))
    out = np.empty(ny * nx + 1, dtype=np.int64)
    n = _steepest(np.ascontiguousarray(field.blocked), np.ascontiguousarray(term, dtype=np.float64),
                  field.obstacle_term is not None, np.ascontiguousarray(field.xs, dtype=np.float64),
                  np.ascontiguousarray(field.ys, dtype=np.float64), *field.attractor, *field.repeller, width,
                  (start[0] + 1) * width + start[1] + 1, (goal[0] + 1) * width + goal[1] + 1, out)
    chain = out[:n]
    nodes = np.column_stack([chain // width - 1, chain % width - 1])
    return nodes, bool(nodes[-1, 0] == goal[0] and nodes[-1, 1] == goal[1])


def classic_plan(scenario: Scenario, free_space: FreeSpace, field: Field | None, budget: Budget = UNLIMITED) -> PlanResult:
    """Steepest descent on `field` (DAPF's grid and potential for `scenario`) from start to goal.

    Found: the path start, the nodes walked, goal, with `stats` steps. Stalled: found false with
    `stats` stuck_at [x, y] (the local minimum's node), steps, and walk (the points from the start
    to it), reason "stuck in a local minimum at (x, y)". `seconds` is the descent alone: the
    field is DAPF's. No field (None) is only fine when start and goal coincide.
    """
    t0 = time.perf_counter()
    start, goal = scenario.start, scenario.goal
    if tuple(start) == tuple(goal):
        return found_path(np.array([start, goal], dtype=float), time.perf_counter() - t0, steps=0)
    if field is None:
        return not_found("no potential field to descend", time.perf_counter() - t0, steps=0)
    s_node = attach_node(field, free_space, start)
    g_node = attach_node(field, free_space, goal)
    if s_node is None or g_node is None:
        return not_found("no free grid node is visible from the start or goal", time.perf_counter() - t0, steps=0)
    budget.check()
    nodes, reached = compiled_walk(field, s_node, g_node)
    points = field.node_xy(nodes)
    steps = len(nodes) - 1
    if reached:
        return found_path(np.vstack([start, points, goal]), time.perf_counter() - t0, steps=steps)
    x, y = (float(v) for v in points[-1])
    walk = np.vstack([start, points])
    return not_found(f"stuck in a local minimum at ({x:.1f}, {y:.1f})", time.perf_counter() - t0,
                     stuck_at=[x, y], steps=steps, walk=walk.tolist())
