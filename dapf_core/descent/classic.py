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

_OFFSETS = ((0, 1), (0, -1), (1, 0), (-1, 0), (1, 1), (1, -1), (-1, 1), (-1, -1))


def steepest_moves(potential: np.ndarray) -> np.ndarray:
    """(ny, nx) potential (+inf where blocked) -> (ny, nx) int64: the flat index of each node's
    lowest 8-neighbour when that one is strictly lower than the node, else -1 (a local minimum,
    or a blocked node). Ties go to the first neighbour in a fixed order (E, W, N, S, diagonals)."""
    ny, nx = potential.shape
    padded = np.full((ny + 2, nx + 2), np.inf)
    padded[1:-1, 1:-1] = potential
    # The node itself first: argmin keeps the first of equal values, so a neighbour is taken
    # only when strictly lower.
    around = np.stack([padded[1 + di : ny + 1 + di, 1 + dj : nx + 1 + dj] for di, dj in ((0, 0), *_OFFSETS)])
    pick = np.argmin(around, axis=0)
    step = np.array([0, *(di * nx + dj for di, dj in _OFFSETS)], dtype=np.int64)
    target = np.arange(ny * nx, dtype=np.int64).reshape(ny, nx) + step[pick]
    target[(pick == 0) | ~np.isfinite(potential)] = -1
    return target


def tile_moves(field: Field, ti: int, tj: int, size: int) -> tuple[int, int, np.ndarray]:
    """`steepest_moves` of the nodes of tile (ti, tj) (size x size nodes), as global flat indices.

    The potential is evaluated on the tile and a one-node rim (`Field.sample`), so the walk pays
    for the nodes near it, not for the whole grid. Returns (first row, first column, moves).
    """
    ny, nx = field.shape
    i0, j0 = ti * size, tj * size
    i1, j1 = min(i0 + size, ny), min(j0 + size, nx)
    r0, c0 = max(i0 - 1, 0), max(j0 - 1, 0)
    rows, cols = np.arange(r0, min(i1 + 1, ny)), np.arange(c0, min(j1 + 1, nx))
    local = steepest_moves(field.sample(rows, cols))[i0 - r0 : i1 - r0, j0 - c0 : j1 - c0]
    width = len(cols)
    moves = np.where(local < 0, -1, (local // width + r0) * nx + local % width + c0)
    return i0, j0, moves


def steepest_walk(
    field: Field, start: tuple[int, int], goal: tuple[int, int], budget: Budget = UNLIMITED, tile: int = 32,
) -> tuple[np.ndarray, bool]:
    """Steepest descent on `field` from node `start`; returns (the (k, 2) nodes walked, start
    first, and whether the walk reached `goal`). It stops at the goal or where no neighbour is
    lower. The potential falls strictly at every step, so no node repeats; the walk is also
    capped at the number of nodes. Moves are worked out a tile at a time, as the walk enters it."""
    ny, nx = field.shape
    tiles: dict[tuple[int, int], tuple[int, int, np.ndarray]] = {}
    u, g = start[0] * nx + start[1], goal[0] * nx + goal[1]
    chain = [u]
    for step in range(1, ny * nx + 1):
        if u == g:
            break
        if not step & 1023:
            budget.check()
        i, j = divmod(u, nx)
        key = (i // tile, j // tile)
        if key not in tiles:
            tiles[key] = tile_moves(field, key[0], key[1], tile)
        i0, j0, moves = tiles[key]
        u = int(moves[i - i0, j - j0])
        if u < 0:
            break
        chain.append(u)
    nodes = np.array(chain, dtype=np.int64)
    return np.column_stack([nodes // nx, nodes % nx]), chain[-1] == g


@njit(cache=True, nogil=True)
def _steepest(blocked, term, has_term, xs, ys, k_g, gx, gy, k_r, sx, sy, clamp, width, s, g, out):
    """The walk of `steepest_walk`, compiled, on the descent's padded grid (dapf.descend): nodes go
    into `out`; returns how many. Neighbours in _OFFSETS' order, a move only when strictly lower."""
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
    """`steepest_walk`, compiled: the same nodes in the same order (tested), for the app's drags.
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
