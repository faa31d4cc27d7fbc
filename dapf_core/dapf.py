"""The DAPF descent (Fig. 2): roll down the potential grid, escaping local minima, to the goal.

From the start's node the robot moves to the lowest of its 8 neighbours. At a local minimum
(no lower unvisited neighbour) it takes "the next lowest point": the lowest unvisited node
next to any visited one. Visited marks are the memory that makes this terminate and complete
on the grid: every reachable node is visited at most once, so the goal is reached whenever
the grid connects it, and the walk fills a trap's basin in order of potential, then spills
over its lowest rim. Each uphill episode counts as one escaped local minimum, recorded with
its position. The path is the chain of nodes by which each one was first reached.
"""

from __future__ import annotations

import heapq
import time

import numpy as np
from scipy import ndimage

from .budget import UNLIMITED, Budget
from .field import Field, FieldParams, compute_field, make_grid, rule_dh
from .freespace import FreeSpace
from .portals import grid_portals, route_passages
from .result import PlanResult, found_path, not_found
from .scenario import Scenario
from .visibility import VisibilityGraph

_NODES_BEFORE_ROW = 24  # nodes of a row evaluated one by one before the row is computed whole


def attach_node(field: Field, free_space: FreeSpace, point) -> tuple[int, int] | None:
    """The nearest free node joined to `point` by a free segment (None if none is near)."""
    xs, ys = field.xs, field.ys
    dx, dy = field.spacing
    px, py = float(point[0]), float(point[1])
    for reach in (2, 4, 8):
        j0, j1 = max(0, int((px - xs[0]) / dx) - reach), min(len(xs), int((px - xs[0]) / dx) + reach + 2)
        i0, i1 = max(0, int((py - ys[0]) / dy) - reach), min(len(ys), int((py - ys[0]) / dy) + reach + 2)
        ii, jj = np.nonzero(~field.blocked[i0:i1, j0:j1])
        if not len(ii):
            continue
        ii, jj = ii + i0, jj + j0
        dist = np.hypot(xs[jj] - px, ys[ii] - py)
        order = np.argsort(dist, kind="stable")[:64]
        cand = np.column_stack([xs[jj[order]], ys[ii[order]]])
        ok = free_space.segments_free(np.repeat([[px, py]], len(cand), axis=0), cand)
        if ok.any():
            k = order[int(np.argmax(ok))]
            return int(ii[k]), int(jj[k])
    return None


def descend(
    field: Field, start: tuple[int, int], goal: tuple[int, int], budget: Budget = UNLIMITED, portals=(),
):
    """Best-first descent with memory; returns (node path or None, minima positions, visited).

    `portals` ((node a, node b, via points), see portals.py) are extra neighbour pairs.
    """
    ny, nx = field.shape
    width = nx + 2  # a blocked border of one node removes all bounds checks
    across: dict[int, list[int]] = {}
    for (ai, aj), (bi, bj), _ in portals:
        a, b = (ai + 1) * width + aj + 1, (bi + 1) * width + bj + 1
        across.setdefault(a, []).append(b)
        across.setdefault(b, []).append(a)
    inf = float("inf")
    border = [inf] * width
    # Potentials by node while a row is touched a few times, then the whole row as a list:
    # a walk across the grid costs a few nodes per row, a basin filled costs its rows.
    rows: list[list[float] | None] = [border] + [None] * ny + [border]
    touched = [0] * (ny + 2)
    at_node = field.node_value()

    def value(node: int) -> float:
        i = node // width
        row = rows[i]
        if row is not None:
            return row[node - i * width]
        touched[i] += 1
        if touched[i] > _NODES_BEFORE_ROW:
            row = rows[i] = [inf, *field.rows(i - 1, i)[0].tolist(), inf]
            return row[node - i * width]
        j = node - i * width - 1
        return at_node(i - 1, j) if 0 <= j < nx else inf

    s = (start[0] + 1) * width + start[1] + 1
    g = (goal[0] + 1) * width + goal[1] + 1
    if value(s) == inf or value(g) == inf:
        return None, [], 0
    offsets = (1, -1, width, -width, width + 1, width - 1, -width + 1, -width - 1)
    parent = {s: -1}  # every node seen: pushed once (free) or never (blocked)
    heap = [(value(s), s)]
    minima: list[int] = []
    last_value = heap[0][0]
    last_node = s
    descending = True
    visited = 0
    while heap:
        here, u = heapq.heappop(heap)
        visited += 1
        if not visited & 4095:
            budget.check()
        if here > last_value and descending:
            minima.append(last_node)  # stuck: no lower neighbour left, climb out
            descending = False
        elif here < last_value:
            descending = True
        last_value, last_node = here, u
        if u == g:
            break
        for off in offsets:
            w = u + off
            if w not in parent:
                parent[w] = u
                v = value(w)
                if v != inf:
                    heapq.heappush(heap, (v, w))
        if across and u in across:
            for w in across[u]:
                if w not in parent:
                    parent[w] = u
                    heapq.heappush(heap, (value(w), w))
    else:
        return None, [], visited
    chain = []
    u = g
    while u != -1:
        chain.append(u)
        u = parent[u]
    chain.reverse()
    nodes = np.array([(c // width - 1, c % width - 1) for c in chain], dtype=np.int64)
    minima_nodes = np.array([(c // width - 1, c % width - 1) for c in minima], dtype=np.int64).reshape(-1, 2)
    return nodes, minima_nodes, visited


def _through_passages(points: np.ndarray, nodes: np.ndarray, passages) -> np.ndarray:
    """Grid path points with a passage's via points inserted wherever the walk crossed one."""
    if not passages or len(nodes) < 2:
        return points
    via: dict = {}
    for a, b, p in passages:
        via.setdefault((a, b), p)
        via.setdefault((b, a), p[::-1])
    out = [points[0]]
    for k in range(1, len(nodes)):
        step = (tuple(nodes[k - 1].tolist()), tuple(nodes[k].tolist()))
        out.extend(via.get(step, ()))
        out.append(points[k])
    return np.array(out, dtype=float)


def dapf_plan(
    scenario: Scenario, free_space: FreeSpace, params: FieldParams, memo: dict | None = None,
    budget: Budget = UNLIMITED,
) -> tuple[PlanResult, Field | None]:
    """Field + descent on one grid, with passages (portals.py) where it does not resolve a neck.

    Neck portals join the two sides of every neck; if start and goal are still apart (or one
    has no node in sight), passages along the free space's own shortest
    route join the grid parts it visits, so DAPF finds a path whenever the free space connects
    start and goal. `memo` (a dict kept while the obstacles stay the same) reuses grids,
    portals, obstacle terms and the route's visibility graph.
    """
    t0 = time.perf_counter()
    start, goal = scenario.start, scenario.goal
    if not free_space.connected(start, goal):
        return not_found("goal is not reachable from start", time.perf_counter() - t0, local_minima=0), None
    if tuple(start) == tuple(goal):  # already there: no grid, no walk
        return found_path(np.array([start, goal], dtype=float), time.perf_counter() - t0, local_minima=0, minima=[]), None
    memo = memo if memo is not None else {}
    dh_key = ("dh", params.dh, params.max_cells)
    dh, why = memo[dh_key] if dh_key in memo else rule_dh(scenario, free_space, params)
    memo[dh_key] = (dh, why)
    budget.check()
    grid = memo.get(("grid", dh))
    if grid is None:
        grid = make_grid(scenario, free_space, dh)
        labels, _ = ndimage.label(~grid[2], structure=np.ones((3, 3)))
        grid = memo[("grid", dh)] = (*grid, labels)
    xs, ys, blocked, labels = grid
    probe = Field(xs, ys, blocked, {})
    s_node = attach_node(probe, free_space, start)
    g_node = attach_node(probe, free_space, goal)
    if ("portals", dh) not in memo:  # every neck: the descent may take one where it likes
        memo[("portals", dh)] = grid_portals(xs, ys, blocked, labels, free_space, budget.check)
    passages, labels = memo[("portals", dh)]
    lead_in = lead_out = np.zeros((0, 2))
    routed = bool(s_node is None or g_node is None or labels[s_node] != labels[g_node])
    if routed:  # still apart: follow the free space's own route through whatever necks it takes
        route = _route(free_space, memo, start, goal, budget)
        more, labels, (s_node, g_node), (lead_in, lead_out) = route_passages(
            xs, ys, blocked, labels, free_space, route, (s_node, g_node), budget.check,
        )
        passages = [*passages, *more]
        if s_node is None or g_node is None:  # no grid node sees any of it: the route is the path
            return found_path(route, time.perf_counter() - t0, local_minima=0, minima=[], visited=0,
                              params={"dh": dh, "dh_rule": why, "grid": [len(xs), len(ys)]}, routed=True), None
    assert s_node is not None and g_node is not None  # attached, or joined through the route
    attractor = (float(xs[g_node[1]]), float(ys[g_node[0]]))
    repeller = (float(xs[s_node[1]]), float(ys[s_node[0]]))
    field = compute_field(
        scenario, free_space, params, dh, dh_rule=why, grid=(xs, ys, blocked), attractor=attractor, repeller=repeller,
        memo=memo,
    )
    budget.check()
    nodes, minima, visited = descend(field, s_node, g_node, budget, passages)
    if nodes is None:  # cannot happen: the labels say the passages join them
        return not_found("the grid and its passages do not join start and goal", time.perf_counter() - t0,
                         local_minima=0, params=field.used), field
    walk = _through_passages(field.node_xy(nodes), nodes, passages)
    path = np.vstack([start, lead_in, walk, lead_out, goal])
    stats = {
        "local_minima": int(len(minima)),
        "minima": field.node_xy(minima).tolist() if len(minima) else [],
        "visited": int(visited),
        "params": field.used,
        "routed": routed,
    }
    return found_path(path, time.perf_counter() - t0, **stats), field


def _route(free_space: FreeSpace, memo: dict, start, goal, budget: Budget) -> np.ndarray:
    """The exact shortest free path start -> goal (the visibility graph and the last route
    kept in `memo`: the descent from the goal reuses the start's, reversed)."""
    key = (tuple(map(float, start)), tuple(map(float, goal)))
    if memo.get("route", (None,))[0] == key:
        return memo["route"][1]
    if memo.get("route", (None,))[0] == key[::-1]:
        return memo["route"][1][::-1].copy()
    graph = memo.get("route_graph")
    if graph is None:
        graph = memo["route_graph"] = VisibilityGraph(free_space)
    result = graph.shortest_path(start, goal, budget)
    if not result.found:  # the free space connects them (checked): the VG is exact
        raise RuntimeError(f"no visibility route between connected points: {result.reason}")
    memo["route"] = (key, result.path)
    return result.path
